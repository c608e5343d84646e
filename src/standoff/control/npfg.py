"""PX4's NPFG loiter as a heading law: Stastny & Siegwart, "On Flying Backwards: Preventing
Run-away of Small, Low-speed, Fixed-wing UAVs in Strong Winds", IROS 2019; PX4-Autopilot
src/lib/npfg/npfg.cpp (NPFG::navigateLoiter, NPFG::guideToPath). Written from those descriptions.

The loiter circle of radius r_d about the target is flown counter-clockwise in the target's frame
(``target_frame``): position (x_r, y_r), ground velocity g = v e_psi - T_hat, wind w = -T_hat,
air velocity g - w = v e_psi. One evaluation, every step named after PX4's helper:

    e_b   = |g| T_c,  T_c = zeta P                      track-error boundary
    eta_l = pi/2 (1 - min(|e| / e_b, 1))^2              look-ahead angle
    b     = cos(eta_l) e_e + sin(eta_l) t               bearing (e_e: unit vector towards the track)
    a_ref = wind-triangle air velocity of length v whose ground velocity lies along b, or,
            where no such one exists (excess wind), the mitigation v (sqrt(|w|^2 - v^2) b - w)/|.|
    a     = k_p v sin(angle(v e_psi, a_ref)) + f f_t sin^2(eta_l) a_ff,   k_p = 4 pi zeta / P
    u     = a / v

with f and f_t the bearing feasibilities (on the bearing and on the track) and a_ff the curvature
feed-forward. P is the user's period adapted to its stability bounds first (NPFG_LB_PERIOD,
NPFG_UB_PERIOD, PX4 NPFG::adaptPeriod, in the order of PX4's guideToPath: the adapted period sets
k_p, T_c and e_b of the same evaluation). The airspeed is not this law's to choose (the airspeed
law owns v), so PX4's nominal and maximum airspeeds are both v and its airspeed-increment logic
(minimum ground speed, track keeping, wind-excess regulation) has nothing to increment:
refAirVelocity then reduces to the two cases above.
"""

import math
from collections import namedtuple
from typing import Annotated

import numba as nb
from pydantic import Field

from ..numerics import hypot, poly_sin, poly_sincos
from .law import HeadingLaw, LawParams, NonNegativeReal, PositiveReal
from .target_frame import (MIN_RADIUS, cross2, heading_rate_of_lateral_acceleration,
                           target_frame_velocities)

#: Small number bigger than machine epsilon (PX4 npfg.hpp NPFG_EPSILON).
NPFG_EPSILON = 1e-6
#: Width of the bearing-feasibility transition (PX4 npfg.hpp AIRSPEED_BUFFER) [m/s].
AIRSPEED_BUFFER = 1.5
#: Below this distance to the centre the radial direction is taken from the ground velocity
#: (PX4 NPFG::navigateLoiter) [m].
CENTRE_DISTANCE = 0.1
#: Below this ground speed near the centre the radial direction is +x (PX4
#: NPFG::navigateLoiter) [m/s].
CENTRE_GROUND_SPEED = 0.1
#: Ground speed below which the track-error boundary is blended to a floor (PX4
#: NPFG::trackErrorBound) [m/s].
MIN_BOUND_GROUND_SPEED = 1.0


#: A damping ratio in (0, 1], as PX4's NPFG::setDamping constrains it.
DampingRatio = Annotated[float, Field(strict=True, gt=0, le=1, allow_inf_nan=False)]


class NpfgParams(LawParams):
    """[control.laws.npfg]: PX4's NPFG parameters with their defaults."""

    period: PositiveReal = 10.0     # P, NPFG_PERIOD [s]
    damping: DampingRatio = 0.7     # zeta, NPFG_DAMPING [-]
    lower_bound_period: Annotated[bool, Field(strict=True)] = True    # NPFG_LB_PERIOD
    upper_bound_period: Annotated[bool, Field(strict=True)] = True    # NPFG_UB_PERIOD (needs LB)
    roll_time_constant: NonNegativeReal = 0.5    # tau, NPFG_ROLL_TC [s]; 0 disables the bounds
    period_safety_factor: Annotated[float, Field(strict=True, ge=1, allow_inf_nan=False)] = 1.5
    # ^ NPFG_PERIOD_SF [-], multiplies the lower bound


#: NPFG's parameters inside the compiled kernels: the row of NpfgParams, fields in its order.
NpfgTuning = namedtuple("NpfgTuning", list(NpfgParams.model_fields))


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def npfg_tuning(prm):
    """The NpfgTuning of a parameter row ``prm`` (NpfgParams().row()); flags are 0.0 / 1.0."""
    return NpfgTuning(prm[0], prm[1], prm[2], prm[3], prm[4], prm[5])


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def proportional_gain(period, damping):
    """k_p = 4 pi zeta / P [rad/s] (PX4 NPFG::pGain)."""
    return 4.0 * math.pi * damping / period


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def time_constant(period, damping):
    """T_c = P zeta [s] (PX4 NPFG::timeConst)."""
    return period * damping


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def wind_factor(airspeed, wind_speed):
    """f_w = 2 (1 - sqrt(1 - min(|w| / v, 1))) [-], 2 when |w| > v (PX4 NPFG::windFactor)."""
    if wind_speed > airspeed or airspeed < NPFG_EPSILON:
        return 2.0
    return 2.0 * (1.0 - math.sqrt(1.0 - min(1.0, wind_speed / airspeed)))


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def period_lower_bound(air_turn_rate, wind_factor_, feasibility_on_track, damping,
                       roll_time_constant):
    """Marginally stable period with a first-order roll delay tau [s] (PX4
    NPFG::periodLowerBound): pi tau / zeta on a straight path, in still air or for zeta < 0.5;
    otherwise 4 pi tau zeta blended towards pi tau / zeta as the on-track feasibility f_t drops."""
    straight = math.pi * roll_time_constant / damping
    if air_turn_rate * wind_factor_ < NPFG_EPSILON or damping < 0.5:
        return straight
    curved = 4.0 * math.pi * roll_time_constant * damping
    return curved * feasibility_on_track + (1.0 - feasibility_on_track) * straight


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def period_upper_bound(air_turn_rate, wind_factor_, feasibility_on_track, damping):
    """Track-keeping period bound 4 pi zeta / (omega_air f_w f_t) [s], omega_air = |kappa| v,
    inf where the product vanishes (PX4 NPFG::periodUpperBound)."""
    denominator = air_turn_rate * wind_factor_ * feasibility_on_track
    if air_turn_rate * wind_factor_ > NPFG_EPSILON and denominator > 0.0:
        return 4.0 * math.pi * damping / denominator
    return math.inf


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def adapted_period(ground_speed, airspeed, wind_speed, track_error, curvature,
                   feasibility_on_track, tuning):
    """The user's period P adapted to its stability bounds [s] (PX4 NPFG::adaptPeriod).

    With the bounds enabled and tau > 0: the lower bound (times the safety factor) of the
    curved path is ramped in from that of a straight path with the track proximity p computed
    with the straight-path bound's time constant; P is raised to it. With the upper bound also
    enabled and P above it, P moves towards max(lower, upper) by p.
    """
    period = tuning.period
    if not (tuning.lower_bound_period > 0.0 and tuning.roll_time_constant > NPFG_EPSILON):
        return period
    air_turn_rate = abs(curvature * airspeed)
    f_w = wind_factor(airspeed, wind_speed)
    lower_straight = tuning.period_safety_factor * period_lower_bound(
        0.0, f_w, feasibility_on_track, tuning.damping, tuning.roll_time_constant)
    lower_curved = tuning.period_safety_factor * period_lower_bound(
        air_turn_rate, f_w, feasibility_on_track, tuning.damping, tuning.roll_time_constant)
    bound = track_error_bound(ground_speed, time_constant(lower_straight, tuning.damping))
    proximity = track_proximity(look_ahead_angle(normalized_track_error(track_error, bound)))
    lower = lower_curved * proximity + (1.0 - proximity) * lower_straight
    period = max(lower, period)
    if tuning.upper_bound_period > 0.0:
        upper = period_upper_bound(air_turn_rate, f_w, feasibility_on_track, tuning.damping)
        if math.isfinite(upper) and period > upper:
            period = max(lower, upper) * proximity + (1.0 - proximity) * period
    return period


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def track_error_bound(ground_speed, time_constant_):
    """e_b = |g| T_c [m], and 0.5 T_c (|g|^2 + 1) below |g| = 1 m/s, which keeps e_b >= T_c / 2
    (PX4 NPFG::trackErrorBound; Stastny & Siegwart 2019, §III: it grows with ground speed)."""
    if ground_speed > MIN_BOUND_GROUND_SPEED:
        return ground_speed * time_constant_
    return 0.5 * time_constant_ * (ground_speed * ground_speed + 1.0)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def normalized_track_error(track_error, track_error_bound_):
    """|e| / e_b clamped to [0, 1] [-] (PX4 NPFG::normalizedTrackError)."""
    return min(max(track_error / track_error_bound_, 0.0), 1.0)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def look_ahead_angle(normalized_track_error_):
    """eta_l = pi/2 (e_n - 1)^2 [rad]: pi/2 (along the track) on it, 0 (straight at it) at and
    beyond the boundary (PX4 NPFG::lookAheadAngle)."""
    return 0.5 * math.pi * (normalized_track_error_ - 1.0) ** 2


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def track_proximity(look_ahead_angle_):
    """sin^2(eta_l) [-]: 1 on the track, 0 beyond the boundary (PX4 NPFG::trackProximity)."""
    return poly_sin(look_ahead_angle_) ** 2


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def bearing_vector(tangent_x, tangent_y, look_ahead_angle_, signed_track_error):
    """b = cos(eta_l) e_e + sin(eta_l) t [-]: e_e the unit normal pointing back to the track,
    -sgn(e) n with n = t rotated +pi/2 and sgn(0) = +1 (PX4 NPFG::bearingVec)."""
    towards = -1.0 if signed_track_error >= 0.0 else 1.0
    ex, ey = -towards * tangent_y, towards * tangent_x
    s, c = poly_sincos(look_ahead_angle_)
    return c * ex + s * tangent_x, c * ey + s * tangent_y


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def bearing_feasibility(wind_cross_bearing, wind_dot_bearing, airspeed, wind_speed):
    """Continuous bearing feasibility f in [0, 1] [-] (PX4 NPFG::bearingFeasibility).

    f = sin^2(pi/2 sat01((v - w_perp) / AIRSPEED_BUFFER)) with w_perp = |w x b| when the wind
    has no head-on component along b (w . b >= 0), and w_perp = |w| otherwise: 1 when the
    airspeed exceeds the cross-wind by the buffer, 0 when the cross-wind reaches the airspeed.
    """
    w_perp = wind_speed if wind_dot_bearing < 0.0 else abs(wind_cross_bearing)
    x = min(max((airspeed - w_perp) / AIRSPEED_BUFFER, 0.0), 1.0)
    return poly_sin(0.5 * math.pi * x) ** 2


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def bearing_is_feasible(wind_cross_bearing, wind_dot_bearing, airspeed, wind_speed):
    """True when some air velocity of length v gives a ground velocity along +b: |w x b| < v and
    (w . b > 0 or |w| < v) (PX4 NPFG::bearingIsFeasible)."""
    return abs(wind_cross_bearing) < airspeed and (wind_dot_bearing > 0.0 or wind_speed < airspeed)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def airspeed_along_bearing(airspeed, wind_cross_bearing):
    """sqrt(v^2 - (w x b)^2) [m/s], the air velocity's component along b in the wind triangle
    (0 where the cross-wind exceeds v) (PX4 NPFG::projectAirspOnBearing)."""
    return math.sqrt(max(airspeed * airspeed - wind_cross_bearing * wind_cross_bearing, 0.0))


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def wind_triangle(wind_cross_bearing, airspeed_dot_bearing, bearing_x, bearing_y):
    """Air velocity a = (a . b) b + (w x b) n with n = b rotated +pi/2 [m/s]: b x a = w x b
    cancels b x w, so a + w lies along b (PX4 NPFG::solveWindTriangle)."""
    return (airspeed_dot_bearing * bearing_x - wind_cross_bearing * bearing_y,
            wind_cross_bearing * bearing_x + airspeed_dot_bearing * bearing_y)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def infeasible_air_velocity_reference(wind_x, wind_y, bearing_x, bearing_y, wind_speed, airspeed):
    """Excess-wind mitigation a = v (sqrt(|w|^2 - v^2) b - w) / |.| [m/s] (PX4
    NPFG::infeasibleAirVelRef; Stastny & Siegwart 2019, §III-C), used where the bearing is
    infeasible (|w| >= v): it always has a component into the wind, a . (-w) >=
    v |w| (|w| - sqrt(|w|^2 - v^2)) / |.| > 0, so the UAV turns upwind and limits its run-away.
    The zero vector only at v = 0 (then a = 0)."""
    along = math.sqrt(max(wind_speed * wind_speed - airspeed * airspeed, 0.0))
    ax, ay = along * bearing_x - wind_x, along * bearing_y - wind_y
    norm = hypot(ax, ay)
    if norm < NPFG_EPSILON:
        return 0.0, 0.0
    return airspeed * ax / norm, airspeed * ay / norm


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def air_velocity_reference(wind_x, wind_y, bearing_x, bearing_y, airspeed, wind_speed):
    """Air-velocity reference of length v [m/s] (PX4 NPFG::refAirVelocity with nominal =
    maximum airspeed = v): the wind triangle where the bearing is feasible, the excess-wind
    mitigation where it is not."""
    w_cross_b = cross2(wind_x, wind_y, bearing_x, bearing_y)
    w_dot_b = wind_x * bearing_x + wind_y * bearing_y
    if bearing_is_feasible(w_cross_b, w_dot_b, airspeed, wind_speed):
        return wind_triangle(w_cross_b, airspeed_along_bearing(airspeed, w_cross_b),
                             bearing_x, bearing_y)
    return infeasible_air_velocity_reference(wind_x, wind_y, bearing_x, bearing_y, wind_speed,
                                             airspeed)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def lateral_acceleration_feedback(air_x, air_y, ref_x, ref_y, airspeed, proportional_gain_):
    """k_p (a x a_ref) / |a_ref| = k_p v sin(heading error) [m/s^2], held at +-k_p v beyond a
    heading error of pi/2, sign of the cross product (PX4 NPFG::lateralAccel)."""
    cross = cross2(air_x, air_y, ref_x, ref_y)
    if air_x * ref_x + air_y * ref_y < 0.0:
        return proportional_gain_ * (-airspeed if cross < 0.0 else airspeed)
    return proportional_gain_ * cross / max(hypot(ref_x, ref_y), NPFG_EPSILON)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def lateral_acceleration_feedforward(tangent_x, tangent_y, ground_x, ground_y, wind_dot_tangent,
                                     wind_cross_tangent, airspeed, signed_track_error, curvature):
    """Curvature feed-forward a_ff = v (1 + (w . t) / (a . t)) kappa_p max(g . t, 0) [m/s^2]
    (PX4 NPFG::lateralAccelFF).

    kappa_p = kappa / max(1 - kappa e, kappa MIN_RADIUS) is the curvature of the concentric circle
    through the UAV (1/r for a loiter of radius R with e = R - r), a . t = sqrt(v^2 - (w x t)^2)
    the air velocity along t on the track (guarded by NPFG_EPSILON). On the circle in a constant
    wind, ground velocity along t, it is exactly v psi' of the turn that keeps the course on the
    circle: v (g . t / a . t) |g| / r.
    """
    path_curvature = curvature / max(1.0 - curvature * signed_track_error, curvature * MIN_RADIUS)
    along = max(ground_x * tangent_x + ground_y * tangent_y, 0.0)
    speed_ratio = 1.0 + wind_dot_tangent / max(airspeed_along_bearing(airspeed, wind_cross_tangent),
                                               NPFG_EPSILON)
    return airspeed * speed_ratio * path_curvature * along


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def loiter_track(x_r, y_r, ground_x, ground_y, radius):
    """(t_x, t_y, e): unit tangent of the counter-clockwise circle at the closest point and the
    signed track error e = R - r [-, -, m] (PX4 NPFG::navigateLoiter, loiter direction +1: in
    this x-y frame, counter-clockwise). Within CENTRE_DISTANCE of the centre the radial direction
    is that of the ground velocity, or +x if the UAV is nearly still there."""
    r = hypot(x_r, y_r)
    if r >= CENTRE_DISTANCE:
        cx, cy = x_r / r, y_r / r
    else:
        speed = hypot(ground_x, ground_y)
        if speed >= CENTRE_GROUND_SPEED:
            cx, cy = ground_x / speed, ground_y / speed
        else:
            cx, cy = 1.0, 0.0
    return -cy, cx, radius - r


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def npfg_lateral_acceleration(x_r, y_r, ground_x, ground_y, wind_x, wind_y, standoff_radius,
                              tuning):
    """NPFG lateral acceleration for the counter-clockwise loiter of radius r_d about the origin
    [m/s^2] (PX4 NPFG::navigateLoiter + NPFG::guideToPath; Stastny & Siegwart 2019).

    a = lateral_acceleration_feedback + f f_t sin^2(eta_l) lateral_acceleration_feedforward,
    with the module docstring's steps; position [m], ground and wind velocity [m/s],
    ``tuning`` an NpfgTuning. Air velocity = ground - wind.
    """
    radius = max(standoff_radius, MIN_RADIUS)
    tx, ty, e = loiter_track(x_r, y_r, ground_x, ground_y, radius)
    air_x, air_y = ground_x - wind_x, ground_y - wind_y
    airspeed = hypot(air_x, air_y)
    wind_speed = hypot(wind_x, wind_y)
    ground_speed = hypot(ground_x, ground_y)

    w_cross_t = cross2(wind_x, wind_y, tx, ty)
    w_dot_t = wind_x * tx + wind_y * ty
    feasibility_on_track = bearing_feasibility(w_cross_t, w_dot_t, airspeed, wind_speed)
    period = adapted_period(ground_speed, airspeed, wind_speed, abs(e), 1.0 / radius,
                            feasibility_on_track, tuning)

    bound = track_error_bound(ground_speed, time_constant(period, tuning.damping))
    eta_l = look_ahead_angle(normalized_track_error(abs(e), bound))
    bx, by = bearing_vector(tx, ty, eta_l, e)
    feasibility = bearing_feasibility(cross2(wind_x, wind_y, bx, by), wind_x * bx + wind_y * by,
                                      airspeed, wind_speed)

    ref_x, ref_y = air_velocity_reference(wind_x, wind_y, bx, by, airspeed, wind_speed)
    feedback = lateral_acceleration_feedback(air_x, air_y, ref_x, ref_y, airspeed,
                                             proportional_gain(period, tuning.damping))
    feedforward = lateral_acceleration_feedforward(tx, ty, ground_x, ground_y, w_dot_t, w_cross_t,
                                                   airspeed, e, 1.0 / radius)
    return feedback + feasibility * feasibility_on_track * track_proximity(eta_l) * feedforward


@nb.njit(cache=True, error_model="numpy")
def npfg_command(obs, prm):
    """NPFG on an ``Observation``: the loiter of radius r_d in the target's frame
    (``target_frame``), u = a / v [rad/s]; ``prm`` = NpfgParams().row()."""
    gx, gy, wx, wy = target_frame_velocities(obs.airspeed, obs.cos_heading, obs.sin_heading,
                                             obs.velocity_x, obs.velocity_y)
    a = npfg_lateral_acceleration(obs.x_r, obs.y_r, gx, gy, wx, wy, obs.standoff_radius,
                                  npfg_tuning(prm))
    return heading_rate_of_lateral_acceleration(a, obs.airspeed)


LAW = HeadingLaw(name="npfg", command=npfg_command, params=NpfgParams,
                 equation="Stastny & Siegwart 2019; PX4 npfg.cpp NPFG::navigateLoiter",
                 description="PX4's nonlinear path-following guidance (NPFG), loiter mode")
