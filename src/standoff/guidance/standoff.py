"""Standoff-tracking guidance law of thesis §3.2.1, eqs. (3.1)-(3.6).

Symbols: r -> ``distance`` [m], theta -> ``clock_angle`` [rad], r_d -> ``standoff_radius``
[m], phi = 2 arctan(r / r_d) [rad], chi_d -> ``desired_course`` [rad],
chi_e -> ``course_error`` [rad], v_r -> ``relative_speed`` [m/s].
"""

import math

import numba as nb

from ..numerics import R2_EPSILON, R_EPSILON, half_open, poly_atan2, ufunc_twin, wrap_to_pi

_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def approach_angle(distance, standoff_radius):
    """phi = 2 arctan(r / r_d) of eq. (3.1) [rad]; 0 on top of the target, pi/2 on the orbit."""
    return 2.0 * math.atan(distance / standoff_radius)


@nb.njit(cache=True, error_model="numpy")
def approach_rotation(distance, standoff_radius):
    """(cos phi, sin phi) of the approach angle phi = 2 arctan(r / r_d) of (3.1), without trigonometry.

    phi is the argument of (r_d + i r)^2 = (r_d^2 - r^2) + i 2 r r_d, so
    cos phi = (r_d^2 - r^2) / (r^2 + r_d^2) and sin phi = 2 r r_d / (r^2 + r_d^2)  [-]
    (finite for r < 1e154 m).
    """
    r, rd = distance, standoff_radius
    den = r * r + rd * rd
    return (rd * rd - r * r) / den, 2.0 * r * rd / den


@nb.njit(cache=True, error_model="numpy")
def desired_course(x_r, y_r, course, standoff_radius):
    """Guidance law (3.1): chi_d = <theta + phi> [rad].

    theta = arctan2(y_r, x_r) if r > 0, and theta = chi (the current relative course)
    at r = 0 (r < R_EPSILON), as (3.1) defines; so chi_e = 0 on top of the target.
    Evaluated as one arctangent: theta + phi is the argument of (x_r, y_r) rotated by phi
    (``approach_rotation``).
    """
    r = math.hypot(x_r, y_r)
    if r < R_EPSILON:
        return wrap_to_pi(course)
    cos_phi, sin_phi = approach_rotation(r, standoff_radius)
    return wrap_to_pi(math.atan2(y_r * cos_phi + x_r * sin_phi, x_r * cos_phi - y_r * sin_phi))


@nb.njit(cache=True, error_model="numpy")
def course_error(course, desired_course_):
    """Relative course error (3.4): chi_e = <chi - chi_d> in [-pi, pi) [rad]."""
    return wrap_to_pi(course - desired_course_)


@nb.njit(cache=True, error_model="numpy")
def _orbit_course_rate(distance, radial, tangential, sin_phi):
    """(3.5) from r v_r cos(chi - theta) (``radial``) and r v_r sin(chi - theta) (``tangential``).

    chi_e + phi = chi - theta, so (3.5) = (v_r / r) [sin(chi - theta) + sin phi cos(chi - theta)]
    = (tangential + sin phi radial) / r^2 [rad/s].
    """
    return (tangential + sin_phi * radial) / (distance * distance)


@nb.njit(cache=True, error_model="numpy")
def desired_course_rate(distance, relative_speed, course_error_, standoff_radius):
    """Desired relative course rate, eq. (3.5) for r > 0 and eq. (3.6) at r = 0 [rad/s].

    chi_d' = (v_r / r) [sin(chi_e + phi) + sin(phi) cos(chi_e + phi)]   (3.5)
    chi_d' = 4 v_r / r_d                                                 (3.6), r < R_EPSILON.
    (3.5) tends to (3.6) as r -> 0 with chi_e = 0; with chi_e != 0 it grows like 1/r and is
    bounded by the R_EPSILON switch (the heading-rate law saturates it anyway).
    sin phi and cos phi are algebraic (``approach_rotation``); sin, cos of chi_e + phi by the
    angle-sum formulas.
    """
    if distance < R_EPSILON:
        return 4.0 * relative_speed / standoff_radius
    r = distance
    cos_phi, sin_phi = approach_rotation(r, standoff_radius)
    sin_e = math.sin(course_error_)
    cos_e = math.cos(course_error_)
    sin_a = sin_e * cos_phi + cos_e * sin_phi          # sin(chi_e + phi)
    cos_a = cos_e * cos_phi - sin_e * sin_phi          # cos(chi_e + phi)
    rv = r * relative_speed
    return _orbit_course_rate(r, rv * cos_a, rv * sin_a, sin_phi)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def course_error_and_rate(x_r, y_r, v_x, v_y, standoff_radius):
    """chi_e of (3.4) with chi_d of (3.1), and chi_d' of (3.5)/(3.6), from the relative
    position (x_r, y_r) [m] and the relative velocity (v_x, v_y) = v_r (cos chi, sin chi) [m/s].

    Returns (chi_e [rad] in [-pi, pi), chi_d' [rad/s]): the same quantities as
    ``course_error(chi, desired_course(x_r, y_r, chi, r_d))`` and
    ``desired_course_rate(r, v_r, chi_e, r_d)``, evaluated with one arctangent and no
    sine or cosine: with a = chi - theta,
    r v_r cos a = x_r v_x + y_r v_y and r v_r sin a = x_r v_y - y_r v_x, so
    chi_e = <a - phi> is the argument of (cos a, sin a) rotated by -phi, and
    chi_e + phi = a in (3.5). At r = 0 (r < R_EPSILON): theta = chi, chi_e = 0, and (3.6).
    r = sqrt(x_r^2 + y_r^2) and v_r = sqrt(v_x^2 + v_y^2) (not hypot, a libm call: the hot path
    of the simulators, whose lane loops it would keep from vectorizing; finite for
    |x_r|, |y_r|, |v_x|, |v_y| < 1e154).
    In a loop over lanes both sides of the r = 0 switch are computed (selects), so the switch
    shares the one root and the one division: r = 0 is decided on r^2 (``R2_EPSILON``), the
    root is v_r there and r elsewhere, and (3.6)'s 4 v_r / r_d and (3.5)'s quotient are one
    quotient of selected operands; the same operations on the same operands as each branch
    alone, hence the same bits.
    """
    rr = x_r * x_r + y_r * y_r
    centre = rr < R2_EPSILON                            # r < R_EPSILON
    root = math.sqrt(v_x * v_x + v_y * v_y if centre else rr)     # v_r at r = 0, else r
    radial, tangential, sin_phi, s, c = _course_error_terms(x_r, y_r, v_x, v_y, root,
                                                            standoff_radius)
    rate = ((4.0 * root if centre else tangential + sin_phi * radial)          # (3.6) | (3.5)
            / (standoff_radius if centre else root * root))
    return (0.0 if centre else half_open(poly_atan2(s, c))), rate


@nb.njit(cache=True, error_model="numpy")
def _course_error_terms(x_r, y_r, v_x, v_y, distance, standoff_radius):
    """(r v_r cos a, r v_r sin a, sin phi, s, c) at r = ``distance``, with a = chi - theta and
    chi_e = atan2(s, c) (``course_error_and_rate``); meaningful for r >= R_EPSILON."""
    cos_phi, sin_phi = approach_rotation(distance, standoff_radius)
    radial = x_r * v_x + y_r * v_y                     # r v_r cos(chi - theta)
    tangential = x_r * v_y - y_r * v_x                 # r v_r sin(chi - theta)
    return (radial, tangential, sin_phi, tangential * cos_phi - radial * sin_phi,
            radial * cos_phi + tangential * sin_phi)


@nb.njit(cache=True, error_model="numpy")
def course_error_half_tangent(x_r, y_r, v_x, v_y, standoff_radius):
    """|tan(chi_e / 2)| of (3.4) without trigonometry [-]: with chi_e = atan2(s, c) and
    rho = sqrt(s^2 + c^2), tan(chi_e / 2) = s / (rho + c) = (rho - c) / s (the half-angle
    identities; the first form for c >= 0, the second for c < 0, each free of cancellation).
    0 at r = 0 (chi_e = 0 there, (3.1)); inf at chi_e = pi exactly. The quantity of Lemma 3.3.
    The two forms are one quotient of selected operands (one division in a lane loop)."""
    rr = x_r * x_r + y_r * y_r
    _, _, _, s, c = _course_error_terms(x_r, y_r, v_x, v_y, math.sqrt(rr), standoff_radius)
    centre = rr < R2_EPSILON                            # r < R_EPSILON: chi_e = 0
    s = 0.0 if centre else s
    c = 1.0 if centre else c
    rho = math.sqrt(s * s + c * c)
    ahead = c >= 0.0
    q = (abs(s) if ahead else rho - c) / (rho + c if ahead else abs(s))
    return (q if rho > 0.0 else 0.0) if ahead else (q if s != 0.0 else math.inf)


@nb.njit(cache=True, error_model="numpy")
def lyapunov_distance(distance, standoff_radius):
    """Lyapunov function (3.2): V = (r - r_d)^2 [m^2]."""
    return (distance - standoff_radius) ** 2


@nb.njit(cache=True, error_model="numpy")
def lyapunov_distance_rate(distance, relative_speed, standoff_radius):
    """V' along the guidance law, eq. (3.3): -2 v_r (r - r_d)^2 (r + r_d) / (r^2 + r_d^2) [m^2/s]."""
    r, rd = distance, standoff_radius
    return -2.0 * relative_speed * (r - rd) ** 2 * (r + rd) / (r * r + rd * rd)


desired_course_u = ufunc_twin(desired_course, _F8_4)
desired_course_rate_u = ufunc_twin(desired_course_rate, _F8_4)
lyapunov_distance_rate_u = ufunc_twin(lyapunov_distance_rate, _F8_3)
