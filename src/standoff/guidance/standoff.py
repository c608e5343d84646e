"""Standoff-tracking guidance law of thesis §3.2.1, eqs. (3.1)-(3.6).

Symbols: r -> ``distance`` [m], theta -> ``clock_angle`` [rad], r_d -> ``standoff_radius``
[m], phi = 2 arctan(r / r_d) [rad], chi_d -> ``desired_course`` [rad],
chi_e -> ``course_error`` [rad], v_r -> ``relative_speed`` [m/s].
"""

import math

import numba as nb

from ..numerics import R_EPSILON, wrap_to_pi
from ..numerics import ufunc_twin

_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"


@nb.njit(cache=True)
def approach_angle(distance, standoff_radius):
    """phi = 2 arctan(r / r_d) of eq. (3.1) [rad]; 0 on top of the target, pi/2 on the orbit."""
    return 2.0 * math.atan(distance / standoff_radius)


@nb.njit(cache=True)
def desired_course(x_r, y_r, course, standoff_radius):
    """Guidance law (3.1): chi_d = <theta + phi> [rad].

    theta = arctan2(y_r, x_r) if r > 0, and theta = chi (the current relative course)
    at r = 0 (r < R_EPSILON), as (3.1) defines; so chi_e = 0 on top of the target.
    """
    r = math.hypot(x_r, y_r)
    if r < R_EPSILON:
        return wrap_to_pi(course)
    return wrap_to_pi(math.atan2(y_r, x_r) + approach_angle(r, standoff_radius))


@nb.njit(cache=True)
def course_error(course, desired_course_):
    """Relative course error (3.4): chi_e = <chi - chi_d> in [-pi, pi) [rad]."""
    return wrap_to_pi(course - desired_course_)


@nb.njit(cache=True)
def desired_course_rate(distance, relative_speed, course_error_, standoff_radius):
    """Desired relative course rate, eq. (3.5) for r > 0 and eq. (3.6) at r = 0 [rad/s].

    chi_d' = (v_r / r) [sin(chi_e + phi) + sin(phi) cos(chi_e + phi)]   (3.5)
    chi_d' = 4 v_r / r_d                                                 (3.6), r < R_EPSILON.
    (3.5) tends to (3.6) as r -> 0 with chi_e = 0; with chi_e != 0 it grows like 1/r and is
    bounded by the R_EPSILON switch (the heading-rate law saturates it anyway).
    """
    if distance < R_EPSILON:
        return 4.0 * relative_speed / standoff_radius
    r, rd = distance, standoff_radius
    # phi = 2 arctan(r / r_d): sin phi = 2 r r_d / (r^2 + r_d^2), cos phi = (r_d^2 - r^2) / (r^2 + r_d^2)
    den = r * r + rd * rd
    sin_phi = 2.0 * r * rd / den
    cos_phi = (rd * rd - r * r) / den
    sin_e = math.sin(course_error_)
    cos_e = math.cos(course_error_)
    sin_a = sin_e * cos_phi + cos_e * sin_phi          # sin(chi_e + phi)
    cos_a = cos_e * cos_phi - sin_e * sin_phi          # cos(chi_e + phi)
    return relative_speed / r * (sin_a + sin_phi * cos_a)


@nb.njit(cache=True)
def lyapunov_distance(distance, standoff_radius):
    """Lyapunov function (3.2): V = (r - r_d)^2 [m^2]."""
    return (distance - standoff_radius) ** 2


@nb.njit(cache=True)
def lyapunov_distance_rate(distance, relative_speed, standoff_radius):
    """V' along the guidance law, eq. (3.3): -2 v_r (r - r_d)^2 (r + r_d) / (r^2 + r_d^2) [m^2/s]."""
    r, rd = distance, standoff_radius
    return -2.0 * relative_speed * (r - rd) ** 2 * (r + rd) / (r * r + rd * rd)


desired_course_u = ufunc_twin(desired_course, _F8_4)
desired_course_rate_u = ufunc_twin(desired_course_rate, _F8_4)
lyapunov_distance_rate_u = ufunc_twin(lyapunov_distance_rate, _F8_3)
