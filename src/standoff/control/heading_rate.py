"""Saturated heading-rate controller of thesis §3.2.2, eq. (3.8), and its registered law."""

import math

import numba as nb

from ..guidance.standoff import course_error_and_rate
from ..models.kinematics import relative_velocity_and_gain
from ..numerics import EPSILON, saturate, ufunc_twin
from .law import HeadingLaw, LawParams, PositiveReal

_F8_5 = "float64(float64,float64,float64,float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def guarded_course_rate_gain(course_rate_gain_):
    """lambda_u kept away from 0 by EPSILON, sign kept (+EPSILON at 0) [-].

    lambda_u = 0 only where the relative speed v_r vanishes (|T| = v0, heading along T), the
    singular point of (2.6); there chi_d' = 0 too and the feedforward chi_d'/lambda_u would be
    0/0. With the guard it is 0 when chi_d' = 0 and huge (so u saturates at sgn w_max) otherwise.
    """
    if abs(course_rate_gain_) < EPSILON:
        return math.copysign(EPSILON, course_rate_gain_)
    return course_rate_gain_


@nb.njit(cache=True, error_model="numpy")
def unsaturated_heading_rate(course_error_, desired_course_rate_, course_rate_gain_, gain):
    """w = -k chi_e + chi_d' / lambda_u(psi) of eq. (3.8) [rad/s]: feedback plus feedforward.

    lambda_u passes through ``guarded_course_rate_gain`` (finite at v_r = 0).
    """
    return -gain * course_error_ + desired_course_rate_ / guarded_course_rate_gain(course_rate_gain_)


@nb.njit(cache=True, error_model="numpy")
def saturated_heading_rate(course_error_, desired_course_rate_, course_rate_gain_, gain,
                           max_heading_rate):
    """Saturated heading-rate controller, eq. (3.8) [rad/s].

    u = w if |w| <= w_max, sgn(w) w_max otherwise, with w = -k chi_e + chi_d' / lambda_u.
    ``gain`` is k > 0 [1/s]; lambda_u >= 1/2 whenever |T| < v0 (§2.2).
    """
    w = unsaturated_heading_rate(course_error_, desired_course_rate_, course_rate_gain_, gain)
    return saturate(w, max_heading_rate)


saturated_heading_rate_u = ufunc_twin(saturated_heading_rate, _F8_5)


class SaturatedParams(LawParams):
    """[control.laws.saturated] of (3.8)."""

    gain: PositiveReal = 0.2                # k [1/s], Table 3.1


@nb.njit(cache=True, error_model="numpy")
def saturated_command(obs, prm):
    """(3.8) on an ``Observation``: chi_e of (3.4) and chi_d' of (3.5) from the measured relative
    position and the relative velocity v e_psi - T_hat of (2.5), u = sat(-k chi_e + chi_d'/lambda_u)
    [rad/s]; ``prm`` = (k,)."""
    vx, vy, lam = relative_velocity_and_gain(obs.airspeed, obs.cos_heading, obs.sin_heading,
                                             obs.velocity_x, obs.velocity_y)
    chi_e, chi_d_rate = course_error_and_rate(obs.x_r, obs.y_r, vx, vy, obs.standoff_radius)
    return saturated_heading_rate(chi_e, chi_d_rate, lam, prm[0], obs.max_heading_rate)


LAW = HeadingLaw(name="saturated", command=saturated_command, params=SaturatedParams,
                 equation="(3.8)", description="the thesis's saturated heading-rate law (ch. 3)")
