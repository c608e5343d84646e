"""Target motion: one compiled step of the target's position and velocity per motion.

Motions (`[target] motion`, models/world_config.py): constant velocity, constant turn rate,
Singer's random manoeuvres, a waypoint route, stop-and-go, and an evasive target that turns away
from the UAV. Each step is exact for its motion model over the step dt (no integration error),
takes and returns the state explicitly, and takes its random draws from the caller.
Symbols: (x, y) [m], (v_x, v_y) [m/s] inertial (docs/conventions.md), omega -> ``turn_rate``
[rad/s], sigma_a -> ``acceleration_std`` [m/s^2], tau_m -> ``maneuver_time_constant`` [s].
Speed limit: the motions with a set speed are refused above ``max_speed`` when validated; the
Singer step, whose speed is random, scales its velocity down to it (`limit_speed`).
"""

import math

import numba as nb
import numpy as np

from ..numerics import saturate, wrap_to_pi
from .gauss_markov import exact_discretization, linear_gaussian_step3


@nb.njit(cache=True, error_model="numpy")
def limit_speed(vx, vy, max_speed):
    """(v_x, v_y) scaled down to |v| <= max_speed [m/s] (math.inf: no limit); direction kept."""
    speed = math.hypot(vx, vy)
    if speed <= max_speed:
        return vx, vy
    k = max_speed / speed
    return k * vx, k * vy


@nb.njit(cache=True, error_model="numpy")
def constant_velocity_step(x, y, vx, vy, dt):
    """Constant velocity: (x + v_x dt, y + v_y dt, v_x, v_y)."""
    return x + vx * dt, y + vy * dt, vx, vy


@nb.njit(cache=True, error_model="numpy")
def constant_turn_step(x, y, vx, vy, turn_rate, dt):
    """Exact constant-turn-rate step: the velocity rotates by omega dt, the target on its circle.

    v(t) = R(omega t) v_0, so p(dt) = p_0 + [[s, -c'], [c', s]] v_0 with s = sin(omega dt) / omega,
    c' = (1 - cos(omega dt)) / omega (the coordinated-turn model of target tracking,
    Bar-Shalom, Li & Kirubarajan 2001, ch. 11). turn_rate omega [rad/s], counter-clockwise
    positive. 1 - cos is evaluated as 2 sin^2(omega dt / 2), exact to rounding for any small
    turn; omega = 0 is the straight line.
    """
    if turn_rate == 0.0:
        return constant_velocity_step(x, y, vx, vy, dt)
    a = turn_rate * dt
    sa, ca = math.sin(a), math.cos(a)
    s = sa / turn_rate
    c1 = 2.0 * math.sin(0.5 * a) ** 2 / turn_rate
    return (x + s * vx - c1 * vy, y + c1 * vx + s * vy,
            ca * vx - sa * vy, sa * vx + ca * vy)


def singer_discretization(acceleration_std, maneuver_time_constant, dt):
    """(Phi, G) of Singer's manoeuvre model per axis, exact for the step dt (Singer 1970).

    Singer, "Estimating optimal tracking filter performance for manned maneuvering targets",
    IEEE Trans. AES-6(4), 1970: the acceleration is a first-order Markov process
    a' = -alpha a + w, alpha = 1 / tau_m, with E[w(t) w(s)] = 2 alpha sigma_a^2 delta(t - s), so its
    stationary variance is sigma_a^2; position and velocity integrate it. Phi is Singer's
    transition matrix, G a factor of his discrete noise covariance Q (both from Van Loan's
    integral, models/gauss_markov.py). Returns two (3, 3) for the state (p, v, a).
    """
    alpha = 1.0 / maneuver_time_constant
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -alpha]])
    return exact_discretization(a, [0.0, 0.0, 1.0], 2.0 * alpha * acceleration_std ** 2, dt)


@nb.njit(cache=True, error_model="numpy")
def singer_step(state, noise, transition, noise_factor, max_speed, out):
    """One exact Singer step (Singer 1970) of both axes, then the speed limit.

    state, out: (6,) = (x, v_x, a_x, y, v_y, a_y) [m, m/s, m/s^2], distinct arrays; noise: (6,)
    N(0, 1) draws from the caller; (Phi, G) of `singer_discretization`. A stationary start
    draws a_x, a_y ~ N(0, sigma_a^2). Each axis is one `linear_gaussian_step3`.
    """
    s, n = state, noise
    x, vx, out[2] = linear_gaussian_step3(s[0], s[1], s[2], n[0], n[1], n[2], transition,
                                          noise_factor)
    y, vy, out[5] = linear_gaussian_step3(s[3], s[4], s[5], n[3], n[4], n[5], transition,
                                          noise_factor)
    out[0], out[3] = x, y
    out[1], out[4] = limit_speed(vx, vy, max_speed)


@nb.njit(cache=True, error_model="numpy")
def waypoint_step(x, y, leg, waypoints, speed, loop, dt):
    """Follow a route at constant speed: (x, y, v_x, v_y, leg) after the step dt [s].

    waypoints: (n, 2) [m], n >= 2; leg: index of the waypoint being approached (1 at the start,
    from waypoints[0]). The target covers exactly speed dt [m] along the polyline, passing
    the waypoints it reaches within the step. At the last waypoint it stops (leg = n,
    velocity 0), or with `loop` heads back to waypoints[0]. Consecutive waypoints must differ
    (validated). With `loop`, whole laps of the closed route are dropped first (they end where
    they start), so the loop below passes each leg at most about once even when the legs are
    below the rounding of speed dt (it would not end otherwise).
    """
    n = waypoints.shape[0]
    remaining = speed * dt
    if loop and leg < n:
        lap = 0.0                                   # the closed route's length
        for j in range(n):
            lap += math.hypot(waypoints[(j + 1) % n, 0] - waypoints[j, 0],
                              waypoints[(j + 1) % n, 1] - waypoints[j, 1])
        if lap > 0.0 and remaining >= lap:
            remaining %= lap
    while leg < n:
        dx, dy = waypoints[leg, 0] - x, waypoints[leg, 1] - y
        dist = math.hypot(dx, dy)
        if dist > remaining:
            ux, uy = dx / dist, dy / dist
            return x + remaining * ux, y + remaining * uy, speed * ux, speed * uy, leg
        x, y = waypoints[leg, 0], waypoints[leg, 1]
        remaining -= dist
        leg = 0 if (loop and leg == n - 1) else leg + 1
    return x, y, 0.0, 0.0, leg


@nb.njit(cache=True, error_model="numpy")
def moving_time(time, go_time, stop_time):
    """Time spent moving in [0, t] [s] for a cycle of go_time moving then stop_time stopped."""
    period = go_time + stop_time
    cycles = math.floor(time / period)
    return cycles * go_time + min(time - cycles * period, go_time)


@nb.njit(cache=True, error_model="numpy")
def stop_and_go_step(x, y, vx, vy, go_time, stop_time, time, dt):
    """Stop-and-go: velocity (v_x, v_y) for go_time, 0 for stop_time, repeating from t = 0.

    Exact: the displacement over [t, t + dt] is v times the moving time in it (`moving_time`).
    Returns (x, y, v_x', v_y') with the velocity at t + dt (0 while stopped).
    """
    moved = moving_time(time + dt, go_time, stop_time) - moving_time(time, go_time, stop_time)
    going = (time + dt) % (go_time + stop_time) < go_time
    return x + moved * vx, y + moved * vy, (vx if going else 0.0), (vy if going else 0.0)


@nb.njit(cache=True, error_model="numpy")
def evasive_turn_rate(x, y, vx, vy, uav_x, uav_y, max_turn_rate, dt):
    """Turn rate [rad/s] of a target fleeing the UAV: toward the bearing away from it, limited.

    omega = sat(<theta_away - psi_T> / dt, omega_max), theta_away = atan2(y - y_uav, x - x_uav),
    psi_T = atan2(v_y, v_x): the largest turn within max_turn_rate that does not overshoot the
    away bearing in one step. Target on the UAV (bearing undefined): theta_away = 0 (+x).
    """
    away = math.atan2(y - uav_y, x - uav_x)
    return saturate(wrap_to_pi(away - math.atan2(vy, vx)) / dt, max_turn_rate)


@nb.njit(cache=True, error_model="numpy")
def evasive_step(x, y, vx, vy, uav_x, uav_y, max_turn_rate, dt):
    """Evasive target: a `constant_turn_step` at the `evasive_turn_rate`; its speed is kept."""
    w = evasive_turn_rate(x, y, vx, vy, uav_x, uav_y, max_turn_rate, dt)
    return constant_turn_step(x, y, vx, vy, w, dt)
