"""ArduPilot's L1 loiter as a heading law: AP_L1_Control::update_loiter
(ArduPilot libraries/AP_L1_Control/AP_L1_Control.cpp; L1 logic of Park, Deyst & How, "A New
Nonlinear Guidance Logic for Trajectory Tracking", AIAA GNC 2004, with ArduPilot's PD circle
tracking). Written from that description.

The loiter circle of radius R = r_d about the target is flown counter-clockwise in the target's
frame (``target_frame``): position p = (x_r, y_r), ground velocity g = v e_psi - T_hat (the L1
law uses no wind). With u = p / |p|, V = max(|g|, 1 m/s), omega = 2 pi / P:

    capture: Nu = sat_{pi/2}(atan2(u x g, -g . u)),  a_cap = 4 zeta^2 V^2 / L1 sin(Nu),
             L1 = zeta P V / pi                       (L1 guidance towards the centre)
    circle:  a_circ = omega^2 (r - R) + 2 zeta omega (g . u) + (u x g)^2 / max(R/2, r)
             (PD on the radial error plus the centripetal demand of the tangential speed)
    switch:  a = a_cap if r > R and a_cap < a_circ, else a_circ
    u_cmd = a / v

ArduPilot's ``_prevent_indecision`` (a memory of the last Nu against a sign flip when flying
away from the centre) needs state that this law does not keep; it is left out
(docs/baselines.md). The loiter radius is not scaled with EAS2TAS (sea level, NAVL1_LIM_BANK 0).
"""

import math

import numba as nb

from ..numerics import hypot, poly_atan2, poly_sin
from .law import HeadingLaw, LawParams, PositiveReal
from .target_frame import (MIN_RADIUS, cross2, heading_rate_of_lateral_acceleration,
                           target_frame_velocities)

#: Floor of the ground speed in the L1 distance and gain (AP_L1_Control::update_loiter) [m/s].
MIN_GROUND_SPEED = 1.0
#: Below this distance to the centre the radial direction is taken from the ground velocity
#: (AP_L1_Control::update_loiter) [m].
CENTRE_DISTANCE = 0.1
#: Below this ground speed near the centre the radial direction is the heading's
#: (AP_L1_Control::update_loiter) [m/s].
CENTRE_GROUND_SPEED = 0.1


class L1Params(LawParams):
    """[control.laws.l1]: ArduPilot's NAVL1_PERIOD and NAVL1_DAMPING with their defaults."""

    period: PositiveReal = 17.0     # P, NAVL1_PERIOD [s]
    damping: PositiveReal = 0.75    # zeta, NAVL1_DAMPING [-]


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def l1_distance(period, damping, ground_speed):
    """L1 = zeta P V / pi [m] (AP_L1_Control::update_loiter, ``_L1_dist``)."""
    return damping * period * ground_speed / math.pi


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def l1_gain(damping):
    """K_L1 = 4 zeta^2 [-] (AP_L1_Control::update_loiter)."""
    return 4.0 * damping * damping


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def circle_gains(period, damping):
    """(K_x, K_v) = (omega^2, 2 zeta omega) with omega = 2 pi / P [1/s^2, 1/s] of the PD circle
    tracking (AP_L1_Control::update_loiter)."""
    omega = 2.0 * math.pi / period
    return omega * omega, 2.0 * damping * omega


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def radial_unit_vector(x_r, y_r, ground_x, ground_y, cos_heading, sin_heading):
    """u = p / |p| [-]; within CENTRE_DISTANCE of the centre the direction of the ground velocity,
    or of the heading if that is below CENTRE_GROUND_SPEED (AP_L1_Control::update_loiter)."""
    r = hypot(x_r, y_r)
    if r > CENTRE_DISTANCE:
        return x_r / r, y_r / r
    speed = hypot(ground_x, ground_y)
    if speed < CENTRE_GROUND_SPEED:
        return cos_heading, sin_heading
    return ground_x / speed, ground_y / speed


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def capture_acceleration(cross_velocity, inbound_velocity, ground_speed, period, damping):
    """a_cap = K_L1 V^2 / L1 sin(Nu) [m/s^2], Nu = atan2(u x g, -g . u) clamped to +-pi/2: the L1
    law flying to the centre (AP_L1_Control::update_loiter, ``latAccDemCap``)."""
    nu = min(max(poly_atan2(cross_velocity, inbound_velocity), -0.5 * math.pi), 0.5 * math.pi)
    return (l1_gain(damping) * ground_speed * ground_speed
            / l1_distance(period, damping, ground_speed) * poly_sin(nu))


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def circle_acceleration(radial_error, outbound_velocity, tangential_velocity, radius, period,
                        damping):
    """a_circ = K_x (r - R) + K_v (g . u) + v_t^2 / max(R/2, r) [m/s^2], the PD demand floored at
    0 when flying clockwise and outbound (it must not turn the wrong way)
    (AP_L1_Control::update_loiter, ``latAccDemCirc``, loiter direction +1)."""
    kx, kv = circle_gains(period, damping)
    pd = radial_error * kx + outbound_velocity * kv
    if outbound_velocity > 0.0 and tangential_velocity < 0.0:   # ltrackVelCap < 0: outbound
        pd = max(pd, 0.0)
    return pd + tangential_velocity * tangential_velocity / max(0.5 * radius, radius + radial_error)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def l1_loiter_lateral_acceleration(x_r, y_r, ground_x, ground_y, cos_heading, sin_heading,
                                   standoff_radius, period, damping):
    """L1 loiter lateral acceleration for the counter-clockwise circle of radius r_d about the
    origin [m/s^2] (AP_L1_Control::update_loiter): capture while outside the circle and its demand
    is below the circle's, circle tracking otherwise (the switch where the two demands cross).

    Position [m], ground velocity [m/s], heading cos/sin (used only at the centre), P [s], zeta.
    The radius is floored at MIN_RADIUS (ours, as PX4's NPFG: the centripetal term stays finite
    at r_d -> 0).
    """
    radius = max(standoff_radius, MIN_RADIUS)
    ux, uy = radial_unit_vector(x_r, y_r, ground_x, ground_y, cos_heading, sin_heading)
    ground_speed = max(hypot(ground_x, ground_y), MIN_GROUND_SPEED)
    cross_velocity = cross2(ux, uy, ground_x, ground_y)         # tangential (ccw) velocity
    outbound_velocity = ground_x * ux + ground_y * uy
    radial_error = hypot(x_r, y_r) - radius
    capture = capture_acceleration(cross_velocity, -outbound_velocity, ground_speed, period,
                                   damping)
    circle = circle_acceleration(radial_error, outbound_velocity, cross_velocity, radius, period,
                                 damping)
    if radial_error > 0.0 and capture < circle:
        return capture
    return circle


@nb.njit(cache=True, error_model="numpy")
def l1_command(obs, prm):
    """L1 loiter on an ``Observation``: the circle of radius r_d in the target's frame
    (``target_frame``), u = a / v [rad/s]; ``prm`` = (P, zeta)."""
    gx, gy, _, _ = target_frame_velocities(obs.airspeed, obs.cos_heading, obs.sin_heading,
                                           obs.velocity_x, obs.velocity_y)
    a = l1_loiter_lateral_acceleration(obs.x_r, obs.y_r, gx, gy, obs.cos_heading,
                                       obs.sin_heading, obs.standoff_radius, prm[0], prm[1])
    return heading_rate_of_lateral_acceleration(a, obs.airspeed)


LAW = HeadingLaw(name="l1", command=l1_command, params=L1Params,
                 equation="AP_L1_Control::update_loiter (Park, Deyst & How 2004)",
                 description="ArduPilot's L1 loiter: L1 capture, PD circle tracking")
