"""Paparazzi guiding vector field (GVF) on a circle: a baseline law of issue 12.

Source: Paparazzi UAV, ``sw/airborne/modules/guidance/gvf/gvf.c`` (``gvf_control_2D``) and
``trajectories/gvf_ellipse.c`` (a circle is the ellipse a = b = r, alpha = 0, which is how
Paparazzi flies a GVF circle), after Kapitanyuk, Proskurnikov & Cao, "A guiding vector-field
algorithm for path-following control of nonholonomic mobile robots", IEEE TCST 26(4), 2018.
Written from the algorithm as restated in each docstring, in our frame (x, y, heading
counter-clockwise from x); Paparazzi's course is measured from north, which changes the angle,
not the vectors.

- Level set: e = phi(p) = (x^2 + y^2) / r^2 - 1 (dimensionless; > 0 outside the circle),
  gradient n = 2 p / r^2 [1/m], Hessian H = (2 / r^2) I [1/m^2].
- Field: p_d' = s E n - k_e e n, E = [[0, 1], [-1, 0]] (Paparazzi's tangent (n_y, -n_x)), with
  s = +1 clockwise (Paparazzi's default) and s = -1 counter-clockwise: every law of standoff flies
  counter-clockwise (the engine mirrors for "cw"), so s = -1 here (``COUNTER_CLOCKWISE``).
- Course-rate law: omega = omega_d + k_n (m x m_d), m the unit course (ground-velocity direction),
  m_d = p_d' / |p_d'|, omega_d the turn rate of m_d along the ground velocity p'.
- Output: Paparazzi commands the coordinated-turn bank atan(omega V_g / g), i.e. the lateral
  acceleration a = omega V_g with V_g the ground speed; u = a / v.

Moving target (the convention shared by the baselines, docs/baselines.md): the circle is in the
target's frame; p = (x_r, y_r), the "ground velocity" is the relative velocity v e_psi - T_hat.

Singular points: r = 0 (n = 0, p_d' = 0: no direction): m_d = 0 and omega_d = 0 by the guard of
``unit_guiding_vector``/``guiding_turn_rate``, so omega = 0 and the UAV flies straight out of the
centre. v_r = 0 (|T| = v0, heading along T): the course is undefined, m = 0, a = omega |v_r| = 0.
"""

import numba as nb

from ..models.kinematics import relative_velocity
from ..numerics import EPSILON, V_EPSILON, hypot
from .law import HeadingLaw, LawParams, PositiveReal
from .target_frame import heading_rate_of_lateral_acceleration

#: Paparazzi's direction s of the tangent s E n: +1 clockwise, -1 counter-clockwise (ours).
COUNTER_CLOCKWISE = -1.0


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def circle_level_set(x, y, radius):
    """(e, n_x, n_y, h): the circle's level-set error e = (x^2 + y^2) / r^2 - 1 [-], its gradient
    n = 2 (x, y) / r^2 [1/m] and Hessian h I, h = 2 / r^2 [1/m^2] (Paparazzi gvf_ellipse_info
    with a = b = r, alpha = 0). x, y [m] relative to the centre, r [m]."""
    r2 = radius * radius
    return (x * x + y * y) / r2 - 1.0, 2.0 * x / r2, 2.0 * y / r2, 2.0 / r2


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def guiding_vector(e, nx, ny, error_gain, direction):
    """p_d' = s E n - k_e e n [1/m] (Paparazzi gvf_control_2D; E n = (n_y, -n_x)).

    Outside the circle (e > 0) the convergence term -k_e e n points inward, inside outward; on
    it (e = 0) p_d' is the tangent, counter-clockwise for s = -1. k_e [-], s = +-1.
    """
    return direction * ny - error_gain * e * nx, -direction * nx - error_gain * e * ny


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def guiding_vector_rate(e, nx, ny, hessian, vx, vy, error_gain, direction):
    """d/dt p_d' along the ground velocity p' = (vx, vy) [1/(m s)] (Paparazzi gvf_control_2D):
    s E H p' - k_e (n . p') n - k_e e H p', with H = h I of the circle (``circle_level_set``)."""
    e_rate = nx * vx + ny * vy                     # e' = n . p'
    hx, hy = hessian * vx, hessian * vy            # H p'
    return (direction * hy - error_gain * (e_rate * nx + e * hx),
            -direction * hx - error_gain * (e_rate * ny + e * hy))


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def guiding_guard(standoff_radius):
    """Guard [1/m] on |p_d'|: EPSILON relative to the scale 1/r of the gradient, so it acts only
    within ~EPSILON r of the centre, where p_d' vanishes."""
    return EPSILON / standoff_radius


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def unit_guiding_vector(pdx, pdy, guard):
    """m_d = p_d' / |p_d'| [-] (Paparazzi gvf_control_2D), |p_d'| guarded by ``guard`` [1/m]
    (m_d = 0 at the centre, where p_d' = 0)."""
    norm = max(hypot(pdx, pdy), guard)
    return pdx / norm, pdy / norm


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def guiding_turn_rate(pdx, pdy, pdx_rate, pdy_rate, guard):
    """omega_d = (p_d' x p_d'') / |p_d'|^2 [rad/s]: the turn rate of m_d (Paparazzi's omega_d
    of gvf_control_2D, written as the rate of the angle of p_d'); |p_d'| guarded by ``guard``."""
    norm2 = max(pdx * pdx + pdy * pdy, guard * guard)
    return (pdx * pdy_rate - pdy * pdx_rate) / norm2


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def gvf_course_rate(course_x, course_y, mdx, mdy, turn_rate, normal_gain):
    """omega = omega_d + k_n (m x m_d) [rad/s] (Paparazzi gvf_control_2D), m the unit course,
    m x m_d = sin of the angle from m to m_d; k_n [1/s]."""
    return turn_rate + normal_gain * (course_x * mdy - course_y * mdx)


class GuidingVectorFieldParams(LawParams):
    """[control.laws.gvf]: Paparazzi's gains (gvf_ellipse.c defaults GVF_ELLIPSE_KE = KN = 1)."""

    error_gain: PositiveReal = 1.0     # k_e [-] on the level-set error e
    normal_gain: PositiveReal = 1.0    # k_n [1/s] on the course alignment


@nb.njit(cache=True, error_model="numpy")
def gvf_command(obs, prm):
    """Paparazzi's GVF circle on an ``Observation``: the circle of radius r_d in the target's
    frame, counter-clockwise, course-rate law omega on the relative velocity, lateral acceleration
    a = omega |v_r|, u = a / v [rad/s]; ``prm`` = (k_e, k_n)."""
    ke, kn = prm[0], prm[1]
    vx, vy = relative_velocity(obs.airspeed, obs.cos_heading, obs.sin_heading,
                               obs.velocity_x, obs.velocity_y)
    ground_speed = hypot(vx, vy)
    speed = max(ground_speed, V_EPSILON)
    e, nx, ny, h = circle_level_set(obs.x_r, obs.y_r, obs.standoff_radius)
    guard = guiding_guard(obs.standoff_radius)
    pdx, pdy = guiding_vector(e, nx, ny, ke, COUNTER_CLOCKWISE)
    pdx_rate, pdy_rate = guiding_vector_rate(e, nx, ny, h, vx, vy, ke, COUNTER_CLOCKWISE)
    mdx, mdy = unit_guiding_vector(pdx, pdy, guard)
    omega = gvf_course_rate(vx / speed, vy / speed, mdx, mdy,
                            guiding_turn_rate(pdx, pdy, pdx_rate, pdy_rate, guard), kn)
    return heading_rate_of_lateral_acceleration(omega * ground_speed, obs.airspeed)


LAW = HeadingLaw(name="gvf", command=gvf_command, params=GuidingVectorFieldParams,
                 equation="Paparazzi gvf_control_2D on gvf_ellipse (a = b = r_d)",
                 description="Paparazzi guiding vector field on the standoff circle (baseline)")
