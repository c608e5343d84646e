"""Saturated heading-rate controller of thesis §3.2.2, eq. (3.8)."""

import numba as nb

from ..numerics import saturate

_F8_5 = "float64(float64,float64,float64,float64,float64)"


@nb.njit(cache=True)
def unsaturated_heading_rate(course_error_, desired_course_rate_, course_rate_gain_, gain):
    """w = -k chi_e + chi_d' / lambda_u(psi) of eq. (3.8) [rad/s]: feedback plus feedforward."""
    return -gain * course_error_ + desired_course_rate_ / course_rate_gain_


@nb.njit(cache=True)
def saturated_heading_rate(course_error_, desired_course_rate_, course_rate_gain_, gain,
                           max_heading_rate):
    """Saturated heading-rate controller, eq. (3.8) [rad/s].

    u = w if |w| <= w_max, sgn(w) w_max otherwise, with w = -k chi_e + chi_d' / lambda_u.
    ``gain`` is k > 0 [1/s]; lambda_u >= 1/2 whenever |T| < v0 (§2.2).
    """
    w = unsaturated_heading_rate(course_error_, desired_course_rate_, course_rate_gain_, gain)
    return saturate(w, max_heading_rate)


saturated_heading_rate_u = nb.vectorize([_F8_5], cache=True)(saturated_heading_rate)
