"""Heading-rate controllers of the leader and the followers, thesis §6.3, eqs. (6.36)-(6.46).

Symbols: w_1^0 -> ``leader_course_rate`` [rad/s], mu -> ``saturation_slope`` [1/rad],
w_max -> ``max_heading_rate`` [rad/s], r_c -> ``formation_radius`` [m], delta_w ->
``rate_margin`` [m/s], k_1 -> ``gain`` [1/m], v_1 / v_i -> leader / follower airspeed [m/s],
psi_1 / psi_i -> headings [rad], u_1 -> the leader's (applied) heading rate [rad/s].

How chi_i of (6.40) is evaluated. chi_i is not a state of its own: it is the direction of the
follower's *current* velocity relative to the leader,
chi_i = atan2(v_i sin psi_i - v_1 sin psi_1, v_i cos psi_i - v_1 cos psi_1), and v_i1 its
magnitude -- the ch. 2 relative course and speed with the leader's velocity as the moving
"target" (``follower_relative_motion``). It therefore depends on both headings. The law (6.42)
prescribes the rate chi_i'; differentiating v_i e(psi_i) - v_1 e(psi_1) = v_i1 e(chi_i) and
projecting on e(chi_i + pi/2) gives the heading rate (6.41) that produces that chi_i' given
the leader's actual heading rate u_1. When |psi_i'| is cut at w_max the prescribed chi_i' is
not achieved, and V of (6.46) may grow.

Spacing (ours, not in the thesis): ``formation_spacing_airspeed`` spaces the followers evenly in
temporal phase with chapter 5's (5.4), (5.6) and (5.9), the leader playing the moving target
(docs/ch6.md, "Formation spacing"). (6.41) is used as printed with the varying airspeed: it omits
the v_i' term, small while the airspeed follows the slowly varying Delta tau_i.
"""

import math

import numba as nb

from ..guidance.temporal_phase import separation_error, temporal_phase
from ..models.kinematics import relative_velocity
from ..numerics import EPSILON, sat, saturate, sign, ufunc_twin, wrap_to_pi
from .airspeed import follower_airspeed as separation_airspeed

#: lambda_u of (2.6)/(6.31) is >= 1/2 whenever ||v_s_hat|| < v_1 (§2.2:
#: lambda_u - 1/2 = (v^2 - |T|^2) / (2 v_r^2)). u_1 = chi_1' / lambda_u uses
#: max(lambda_u, MIN_COURSE_RATE_GAIN): identical under Assumption 6.2, and finite with the
#: sign of chi_1' kept when an estimate ||v_s_hat|| >= v_1 makes lambda_u vanish or change sign.
MIN_COURSE_RATE_GAIN = 0.5

_F8_2 = "float64(float64,float64)"
_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"
_F8_5 = "float64(float64,float64,float64,float64,float64)"
_F8_6 = "float64(float64,float64,float64,float64,float64,float64)"
_F8_7 = "float64(float64,float64,float64,float64,float64,float64,float64)"
_F8_11 = "float64(" + ",".join(["float64"] * 11) + ")"


# --------------------------------------------------------------------------- leader (6.36)-(6.38)
@nb.njit(cache=True, error_model="numpy")
def leader_course_rate_sliding(relative_course_, desired_relative_course_, leader_course_rate):
    """Sliding-mode relative-course rate (6.36): chi_1' = -w_1^0 sgn(chi_1 - chi_1^d) [rad/s].

    The course error is wrapped to [-pi, pi) (the thesis leaves it unwrapped; unwrapped, a
    desired course across the +-pi cut would send the leader the long way round). sgn(0) = 0.
    """
    return -leader_course_rate * sign(wrap_to_pi(relative_course_ - desired_relative_course_))


@nb.njit(cache=True, error_model="numpy")
def leader_course_rate_saturated(relative_course_, desired_relative_course_, leader_course_rate,
                                 saturation_slope):
    """Continuous relative-course rate (6.38): chi_1' = -w_1^0 sat(mu (chi_1 - chi_1^d)) [rad/s].

    Course error wrapped to [-pi, pi) as in (6.36); |chi_1'| <= w_1^0.
    """
    e = wrap_to_pi(relative_course_ - desired_relative_course_)
    return -leader_course_rate * sat(saturation_slope * e)


@nb.njit(cache=True, error_model="numpy")
def leader_heading_rate(relative_course_, desired_relative_course_, course_rate_gain_,
                        leader_course_rate, saturation_slope, max_heading_rate):
    """Leader heading rate u_1 = chi_1' / lambda_u (6.28) with chi_1' of (6.38), cut at w_max.

    ``course_rate_gain_`` lambda_u of (6.31), floored at MIN_COURSE_RATE_GAIN (module
    constant); |u_1| <= min(w_1^0 / lambda_u, w_max) [rad/s].
    """
    chi_rate = leader_course_rate_saturated(relative_course_, desired_relative_course_,
                                            leader_course_rate, saturation_slope)
    return saturate(chi_rate / max(course_rate_gain_, MIN_COURSE_RATE_GAIN), max_heading_rate)


# --------------------------------------------------------------------------- followers (6.39)-(6.46)
@nb.njit(cache=True, error_model="numpy")
def follower_relative_velocity(follower_airspeed, cos_follower, sin_follower, leader_airspeed,
                               cos_leader, sin_leader):
    """v_i e(psi_i) - v_1 e(psi_1), the velocity of (6.40) relative to the leader [m/s], from
    the headings' cosines and sines (a simulator evaluates them once a stage)."""
    return relative_velocity(follower_airspeed, cos_follower, sin_follower,
                             leader_airspeed * cos_leader, leader_airspeed * sin_leader)


@nb.njit(cache=True, error_model="numpy")
def follower_relative_motion(follower_airspeed, follower_heading, leader_airspeed, leader_heading):
    """(v_i1 [m/s], chi_i [rad]) of (6.40) from the current velocities (module docstring)."""
    vx, vy = follower_relative_velocity(follower_airspeed, math.cos(follower_heading),
                                        math.sin(follower_heading), leader_airspeed,
                                        math.cos(leader_heading), math.sin(leader_heading))
    return math.hypot(vx, vy), math.atan2(vy, vx)


@nb.njit(cache=True, error_model="numpy")
def formation_course_rate(relative_x, relative_y, relative_course_, relative_speed_,
                          formation_radius, rate_margin, gain):
    """Follower relative-course rate (6.42) [rad/s].

    chi_i' = [v_i1 + delta_w tanh(k_1 (x_i1 cos chi_i + y_i1 sin chi_i))] / r_c, with
    (x_i1, y_i1) = follower minus leader [m] (6.39). Finite for r_c > 0.
    """
    s = relative_x * math.cos(relative_course_) + relative_y * math.sin(relative_course_)
    return (relative_speed_ + rate_margin * math.tanh(gain * s)) / formation_radius


@nb.njit(cache=True, error_model="numpy")
def follower_heading_rate(course_rate, follower_airspeed, follower_heading, leader_airspeed,
                          leader_heading, leader_heading_rate_):
    """Heading rate (6.41) producing the relative-course rate ``course_rate`` [rad/s].

    psi_i' = [v_i1 chi_i' + v_1 u_1 cos(chi_i - psi_1)] / (v_i cos(chi_i - psi_i)), evaluated
    without chi_i through v_i1 cos(chi_i - psi_1) = v_i cos(psi_i - psi_1) - v_1 and
    v_i1 cos(chi_i - psi_i) = v_i - v_1 cos(psi_i - psi_1):

    psi_i' = [v_i1^2 chi_i' + v_1 u_1 (v_i cos d - v_1)] / (v_i (v_i - v_1 cos d)),
    d = psi_i - psi_1. For v_i > v_1 (§6.3.2) the denominator is >= v_i (v_i - v_1) > 0; it is
    floored at EPSILON otherwise (finite, then cut at w_max by the caller).
    """
    d = follower_heading - leader_heading
    cd = math.cos(d)
    vi = follower_airspeed
    v1 = leader_airspeed
    vi1_sq = vi * vi + v1 * v1 - 2.0 * vi * v1 * cd
    den = max(vi * (vi - v1 * cd), EPSILON)
    return (vi1_sq * course_rate + v1 * leader_heading_rate_ * (vi * cd - v1)) / den


@nb.njit(cache=True, error_model="numpy")
def follower_law(relative_x, relative_y, relative_speed_, relative_course_, follower_airspeed,
                 follower_heading, leader_airspeed, leader_heading, leader_heading_rate_,
                 formation_radius, rate_margin, gain, max_heading_rate):
    """Follower controller from v_i1 and chi_i of (6.40): chi_i' of (6.42) mapped by (6.41),
    cut at w_max [rad/s]."""
    chi_rate = formation_course_rate(relative_x, relative_y, relative_course_, relative_speed_,
                                     formation_radius, rate_margin, gain)
    return saturate(follower_heading_rate(chi_rate, follower_airspeed, follower_heading,
                                          leader_airspeed, leader_heading, leader_heading_rate_),
                    max_heading_rate)


@nb.njit(cache=True, error_model="numpy")
def saturated_follower_heading_rate(relative_x, relative_y, follower_airspeed, follower_heading,
                                    leader_airspeed, leader_heading, leader_heading_rate_,
                                    formation_radius, rate_margin, gain, max_heading_rate):
    """Follower controller: chi_i' of (6.42) mapped by (6.41), cut at w_max [rad/s].

    chi_i, v_i1 from the current headings (``follower_relative_motion``); u_1 is the leader's
    applied heading rate.
    """
    vi1, chi = follower_relative_motion(follower_airspeed, follower_heading, leader_airspeed,
                                        leader_heading)
    return follower_law(relative_x, relative_y, vi1, chi, follower_airspeed, follower_heading,
                        leader_airspeed, leader_heading, leader_heading_rate_, formation_radius,
                        rate_margin, gain, max_heading_rate)


@nb.njit(cache=True, error_model="numpy")
def formation_lyapunov(relative_x, relative_y, relative_course_, formation_radius):
    """V = (x_i1 - r_c sin chi_i)^2 + (y_i1 + r_c cos chi_i)^2, eq. (6.46) [m^2].

    The squared distance from the leader to the centre c_i (6.43) the follower turns about;
    V = 0 on the circular orbit of radius r_c around the leader (counter-clockwise).
    """
    a = relative_x - formation_radius * math.sin(relative_course_)
    b = relative_y + formation_radius * math.cos(relative_course_)
    return a * a + b * b


@nb.njit(cache=True, error_model="numpy")
def formation_lyapunov_rate(relative_x, relative_y, relative_course_, rate_margin, gain):
    """V' = -2 delta_w s tanh(k_1 s) <= 0, s = x_i1 cos chi_i + y_i1 sin chi_i (after (6.46))
    [m^2/s]; the rate of V along the unsaturated closed loop (6.41)-(6.42)."""
    s = relative_x * math.cos(relative_course_) + relative_y * math.sin(relative_course_)
    return -2.0 * rate_margin * s * math.tanh(gain * s)


# --------------------------------------------------------------------------- spacing (ours, after ch. 5)
@nb.njit(cache=True, error_model="numpy", _nrt=False)
def formation_temporal_phase(relative_x, relative_y, leader_heading, table):
    """Temporal phase (5.4) of a follower on its orbit around the leader [rad] (ours).

    Chapter 5's moving target is here the leader: in the frame turned by psi_1 its velocity is
    T = (v_1, 0), so the clock angle is theta = atan2(y_i1, x_i1) - psi_1 and ``table`` is
    ``temporal_phase_table(r_c, v_i, v_1, 0)`` (the orbit of (6.42) is counter-clockwise, like
    (5.2)'s). Exact for a leader flying straight; the leader's own turn rate (|u_1| <= w_1^0 /
    lambda_u) makes it an approximation.
    """
    return temporal_phase(math.atan2(relative_y, relative_x) - leader_heading, table)


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def formation_spacing_airspeed(ahead_x, ahead_y, relative_x, relative_y, leader_heading, table,
                               desired_separation, nominal_airspeed, airspeed_margin,
                               formation_radius):
    """Follower airspeed spacing the formation evenly in temporal phase (ours): (5.9) with the
    separation error (5.6) of the phases ``formation_temporal_phase`` around the leader.

    (ahead_x, ahead_y) and (relative_x, relative_y) [m] are the follower ahead and this one
    relative to the leader, tau_d = ``desired_separation`` [rad] (2 pi / number of followers),
    v = ``nominal_airspeed`` [m/s], Delta v = ``airspeed_margin`` [m/s], r_d = r_c. Returns
    (v_i command [m/s], not clamped: the caller applies (2.2); Delta tau_i [rad]).
    """
    return spacing_airspeed(formation_temporal_phase(ahead_x, ahead_y, leader_heading, table),
                            formation_temporal_phase(relative_x, relative_y, leader_heading, table),
                            math.hypot(ahead_x, ahead_y), math.hypot(relative_x, relative_y),
                            desired_separation, nominal_airspeed, airspeed_margin,
                            formation_radius)


@nb.njit(cache=True, error_model="numpy")
def spacing_airspeed(ahead_phase, phase, ahead_distance, distance, desired_separation,
                     nominal_airspeed, airspeed_margin, formation_radius):
    """``formation_spacing_airspeed`` ((5.9) with the separation error (5.6)) from the two
    followers' temporal phases (``formation_temporal_phase``) [rad] and distances to the leader
    [m] (a simulator evaluates each follower's once a stage). Returns (v_i command [m/s],
    Delta tau_i [rad])."""
    dtau = separation_error(ahead_phase, phase, desired_separation)
    v = separation_airspeed(nominal_airspeed, airspeed_margin, dtau, ahead_distance, distance,
                            formation_radius)
    return v, dtau


leader_course_rate_sliding_u = ufunc_twin(leader_course_rate_sliding, _F8_3)
leader_course_rate_saturated_u = ufunc_twin(leader_course_rate_saturated, _F8_4)
leader_heading_rate_u = ufunc_twin(leader_heading_rate, _F8_6)
formation_course_rate_u = ufunc_twin(formation_course_rate, _F8_7)
follower_heading_rate_u = ufunc_twin(follower_heading_rate, _F8_6)
saturated_follower_heading_rate_u = ufunc_twin(saturated_follower_heading_rate, _F8_11)
formation_lyapunov_u = ufunc_twin(formation_lyapunov, _F8_4)
formation_lyapunov_rate_u = ufunc_twin(formation_lyapunov_rate, _F8_5)
