"""Level-tracking guidance of the leader UAV, thesis §6.3.1, eqs. (6.28)-(6.35).

Symbols: v_1 -> ``airspeed`` [m/s], psi_1 -> ``heading`` [rad], v_s_hat -> estimated source
velocity [m/s], v_1r -> relative speed [m/s], chi_1 -> relative course [rad], lambda_u -> course
rate gain [-], G -> gradient estimate [fu/m], f_1 -> leader reading [fu], f_d ->
``desired_level`` [fu] (> 0).
"""

import math

import numba as nb

from ..models.kinematics import relative_motion
from ..numerics import ufunc_twin, wrap_to_pi

_F8_4 = "float64(float64,float64,float64,float64)"
_F8_2 = "float64(float64,float64)"
_F8_7 = "float64(float64,float64,float64,float64,float64,float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def leader_relative_motion(airspeed, heading, source_velocity_x, source_velocity_y):
    """Leader motion relative to the source with the *estimated* velocity, (6.28)-(6.31).

    v_1r = ||v_1 (cos psi_1, sin psi_1) - v_s_hat|| (6.29),
    chi_1 = atan2(v_1 sin psi_1 - v_sy_hat, v_1 cos psi_1 - v_sx_hat) (6.30),
    lambda_u = (v_1^2 - v_1 (v_sx_hat cos psi_1 + v_sy_hat sin psi_1)) / v_1r^2 (6.31):
    the ch. 2 relations (2.6) with T = v_s_hat (``models.kinematics``). Returns
    (v_1r [m/s], chi_1 [rad], lambda_u [-]); at v_1r = 0 (only if ||v_s_hat|| = v_1) chi_1 = 0
    and lambda_u is guarded (finite).
    """
    return relative_motion(airspeed, heading, source_velocity_x, source_velocity_y)


@nb.njit(cache=True, error_model="numpy")
def desired_relative_course(gradient_x, gradient_y, leader_reading, desired_level):
    """Level-tracking guidance (6.32): chi_1^d = atan2(G_y, G_x) - pi + 2 atan(f_d / f_1) [rad].

    Computed as wrap(atan2(G_y, G_x) - pi + 2 atan2(f_d, f_1)), equal to (6.32) for f_1 > 0,
    f_d > 0 and wrapped to [-pi, pi). f_1 < f_d steers toward the source (up the gradient),
    f_1 = f_d along the level with the source on the left, f_1 > f_d away from it.
    Singular points: f_1 -> 0+ gives 2 atan -> pi, chi_1^d -> atan2(G_y, G_x) (straight up the
    gradient), and f_1 = 0 is evaluated as that limit, no division; f_1 < 0 (a noisy reading)
    continues continuously (atan2 in (pi/2, pi)) instead of jumping as atan(f_d/f_1) would.
    G = 0 gives atan2(0, 0) = 0: a finite, arbitrary reference direction.
    """
    return wrap_to_pi(math.atan2(gradient_y, gradient_x) - math.pi
                      + 2.0 * math.atan2(desired_level, leader_reading))


@nb.njit(cache=True, error_model="numpy")
def heading_for_relative_course(relative_course_, airspeed, source_velocity_x, source_velocity_y):
    """Heading psi whose relative course (6.30) is ``relative_course_`` [rad].

    Solves v (cos psi, sin psi) = v_r (cos chi, sin chi) + v_s_hat for v_r >= 0:
    v_r = -e.v_s + sqrt((e.v_s)^2 - ||v_s||^2 + v^2), e = (cos chi, sin chi); unique for
    ||v_s_hat|| < v (Assumption 6.2 / Remark 6.4). The discriminant is clamped at 0 otherwise.
    """
    ex = math.cos(relative_course_)
    ey = math.sin(relative_course_)
    ev = ex * source_velocity_x + ey * source_velocity_y
    disc = ev * ev - (source_velocity_x * source_velocity_x
                      + source_velocity_y * source_velocity_y) + airspeed * airspeed
    vr = -ev + math.sqrt(max(disc, 0.0))
    return math.atan2(vr * ey + source_velocity_y, vr * ex + source_velocity_x)


@nb.njit(cache=True, error_model="numpy")
def level_lyapunov(leader_reading, desired_level):
    """V_2 = (f_1 - f_d)^2 / 2, eq. (6.33) [fu^2]."""
    e = leader_reading - desired_level
    return 0.5 * e * e


@nb.njit(cache=True, error_model="numpy")
def level_error_bound(leader_reading, desired_level, gradient_norm, gradient_estimate_norm,
                      gradient_error_norm, velocity_error_norm, relative_speed_):
    """Level-error region after (6.35): |f_1 - f_d| ends in [0, this value] [fu].

    b = [v_1r (|f_1^2 - f_d^2| + 2 f_1 f_d) ||Delta G|| + ||Delta v_s|| ||G|| (f_1^2 + f_d^2)]
        / (v_1r ||grad f|| (f_1 + f_d)),

    with ``gradient_norm`` ||grad f|| and ``gradient_estimate_norm`` ||G|| [fu/m],
    ``gradient_error_norm`` ||Delta G|| [fu/m], ``velocity_error_norm`` ||Delta v_s|| [m/s],
    ``relative_speed_`` v_1r [m/s]; V_2' < 0 of (6.35) outside it. With exact estimates b = 0.
    +inf where the region does not exist (v_1r ||grad f|| (f_1 + f_d) <= 0).
    """
    f1 = leader_reading
    fd = desired_level
    den = relative_speed_ * gradient_norm * (f1 + fd)
    num = (relative_speed_ * (abs(f1 * f1 - fd * fd) + 2.0 * f1 * fd) * gradient_error_norm
           + velocity_error_norm * gradient_estimate_norm * (f1 * f1 + fd * fd))
    if not (den > 0.0):
        return math.inf
    return num / den


desired_relative_course_u = ufunc_twin(desired_relative_course, _F8_4)
heading_for_relative_course_u = ufunc_twin(heading_for_relative_course, _F8_4)
level_lyapunov_u = ufunc_twin(level_lyapunov, _F8_2)
level_error_bound_u = ufunc_twin(level_error_bound, _F8_7)
