"""Fixed-wing UAV kinematics and relative motion, thesis chapter 2.

Symbols (thesis -> code): v -> ``airspeed`` [m/s], psi -> ``heading`` [rad],
u -> ``heading_rate`` [rad/s], (T_x, T_y) -> ``moving_target_velocity`` [m/s]
(target velocity minus wind, §2.2), v_r -> ``relative_speed`` [m/s],
chi -> ``relative_course`` [rad], lambda_u -> ``course_rate_gain`` [-].

Every function is a Numba scalar kernel; the ``*_u`` twins broadcast over arrays.
"""

import math

import numba as nb

from ..numerics import EPSILON, V_EPSILON, saturate, ufunc_twin

_F8_4 = "float64(float64,float64,float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def constrain_inputs(airspeed, heading_rate, min_airspeed, max_airspeed, max_heading_rate):
    """Input constraints (2.2): 0 < v_min <= v <= v_max and |u| <= w_max.

    The one place where the limits act on the vehicle: every simulator passes the
    commanded (v, u) through here before integrating (2.1).
    Returns ``(v, u)`` in [m/s], [rad/s].
    """
    v = min(max(airspeed, min_airspeed), max_airspeed)
    return v, saturate(heading_rate, max_heading_rate)


@nb.njit(cache=True, error_model="numpy")
def unicycle_rates(airspeed, heading, heading_rate, wind_x, wind_y):
    """Kinematics (2.1) with wind, eq. (2.4): (x', y', psi') in [m/s], [rad/s].

    With the inertial position, (x', y') = (v cos psi + W_x, v sin psi + W_y).
    """
    vx, vy = unicycle_velocity(airspeed, math.cos(heading), math.sin(heading), wind_x, wind_y)
    return vx, vy, heading_rate


@nb.njit(cache=True, error_model="numpy")
def unicycle_velocity(airspeed, cos_heading, sin_heading, wind_x, wind_y):
    """(x', y') of (2.4), v (cos psi, sin psi) + W [m/s], from cos psi and sin psi evaluated
    once by the caller."""
    return airspeed * cos_heading + wind_x, airspeed * sin_heading + wind_y


@nb.njit(cache=True, error_model="numpy")
def relative_velocity(airspeed, cos_heading, sin_heading, tx, ty):
    """Relative velocity of (2.5): (x_r', y_r') = (v cos psi - T_x, v sin psi - T_y) [m/s].

    Takes cos psi and sin psi, evaluated once by the caller (the compiled simulators share
    them between the laws and the rates of one RK4 stage).
    """
    return airspeed * cos_heading - tx, airspeed * sin_heading - ty


@nb.njit(cache=True, error_model="numpy")
def relative_velocity_and_gain(airspeed, cos_heading, sin_heading, tx, ty):
    """(v_x, v_y, lambda_u): the relative velocity (2.5) and lambda_u of (2.6) [m/s, m/s, -].

    lambda_u = (v^2 - v (T_x cos psi + T_y sin psi)) / v_r^2 with v_r^2 = v_x^2 + v_y^2
    (guarded with V_EPSILON^2), from cos psi and sin psi evaluated by the caller.
    """
    vx, vy = relative_velocity(airspeed, cos_heading, sin_heading, tx, ty)
    lam = ((airspeed * airspeed - airspeed * (tx * cos_heading + ty * sin_heading))
           / max(vx * vx + vy * vy, V_EPSILON * V_EPSILON))
    return vx, vy, lam


@nb.njit(cache=True, error_model="numpy")
def relative_rates(airspeed, heading, heading_rate, tx, ty):
    """Relative motion (2.5): x_r' = v cos psi - T_x, y_r' = v sin psi - T_y, psi' = u."""
    vx, vy = relative_velocity(airspeed, math.cos(heading), math.sin(heading), tx, ty)
    return vx, vy, heading_rate


@nb.njit(cache=True, error_model="numpy")
def relative_motion(airspeed, heading, tx, ty):
    """(v_r, chi, lambda_u) of eq. (2.6) from one evaluation of cos psi, sin psi.

    ``relative_speed``, ``relative_course`` and ``course_rate_gain`` are the single-output
    views of the same formulas; ``relative_velocity_and_gain`` is the form without the root
    and the arctangent.
    """
    vx, vy, lam = relative_velocity_and_gain(airspeed, math.cos(heading), math.sin(heading), tx, ty)
    return math.hypot(vx, vy), math.atan2(vy, vx), lam


@nb.njit(cache=True, error_model="numpy")
def relative_speed(airspeed, heading, tx, ty):
    """Relative speed v_r of eq. (2.6) [m/s].

    v_r = (v^2 + T_x^2 + T_y^2 - 2 v (T_x cos psi + T_y sin psi))^(1/2), computed as
    the norm of (v cos psi - T_x, v sin psi - T_y), which is the same and never
    takes the root of a rounding-negative number.
    """
    return math.hypot(airspeed * math.cos(heading) - tx, airspeed * math.sin(heading) - ty)


@nb.njit(cache=True, error_model="numpy")
def relative_course(airspeed, heading, tx, ty):
    """Relative course chi = arctan2(v sin psi - T_y, v cos psi - T_x), eq. (2.6) [rad]."""
    return math.atan2(airspeed * math.sin(heading) - ty, airspeed * math.cos(heading) - tx)


@nb.njit(cache=True, error_model="numpy")
def course_rate_gain(airspeed, heading, tx, ty):
    """lambda_u(psi) = (v^2 - v (T_x cos psi + T_y sin psi)) / v_r^2, eq. (2.6) [-].

    chi' = lambda_u u. For |T| < v it is >= 1/2 (thesis §2.2). At v_r -> 0 (only
    possible when |T| = v) the ratio is guarded with V_EPSILON and stays finite.
    """
    return relative_motion(airspeed, heading, tx, ty)[2]


@nb.njit(cache=True, error_model="numpy")
def polar_rates(relative_speed_, relative_course_, clock_angle, distance):
    """Polar form (2.7): (r', theta') = (v_r cos(chi - theta), v_r sin(chi - theta) / r).

    ``theta'`` is guarded at r = 0 with EPSILON. Units [m/s], [rad/s].
    """
    d = relative_course_ - clock_angle
    return (relative_speed_ * math.cos(d),
            relative_speed_ * math.sin(d) / max(distance, EPSILON))


@nb.njit(cache=True, error_model="numpy")
def heading_rate_lag(commanded_rate, heading_rate, lag_gain):
    """First-order heading-rate actuator of §3.4.2: psi'' = k5 (psi'_c - psi') [rad/s^2]."""
    return lag_gain * (commanded_rate - heading_rate)


relative_speed_u = ufunc_twin(relative_speed, _F8_4)
relative_course_u = ufunc_twin(relative_course, _F8_4)
course_rate_gain_u = ufunc_twin(course_rate_gain, _F8_4)
