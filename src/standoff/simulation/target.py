"""The target's own motion in a tracking run ([target], models/target_motion.py), as a series.

The laws assume [world] target_velocity (their nominal T); the truth is the [target] motion.
`target_velocity_change` steps the motion exactly over each RK4 step and returns, per step, its
mean velocity over the step (displacement / dt) minus the nominal velocity: integrated by the
engine, the target's position is then exact at every step. The Singer draws come from the run's
own generator, seeded by its run seed and TARGET_STREAM. Reactive motions (evasive) need the
UAV's position inside the kernel and are not simulated here.
"""

import numba as nb
import numpy as np

from ..models.target_motion import (constant_turn_step, constant_velocity_step, singer_step,
                                    stop_and_go_step, waypoint_step)

#: Second word of the Singer generator's seed [run seed, TARGET_STREAM]: its own stream.
TARGET_STREAM = 17


_CONSTANT, _TURNING, _STOP_AND_GO = 0, 1, 2


@nb.njit(cache=True, error_model="numpy")
def _kinematic_path(motion, x, y, vx, vy, turn_rate, go_time, stop_time, dt, n_steps):
    """Positions (n_steps + 1, 2) [m] of a constant, turning or stop-and-go target (``motion``
    one of _CONSTANT, _TURNING, _STOP_AND_GO), one exact step after another."""
    p = np.empty((n_steps + 1, 2))
    for k in range(n_steps + 1):
        p[k, 0], p[k, 1] = x, y
        if motion == _CONSTANT:
            x, y, vx, vy = constant_velocity_step(x, y, vx, vy, dt)
        elif motion == _TURNING:
            x, y, vx, vy = constant_turn_step(x, y, vx, vy, turn_rate, dt)
        else:   # the going velocity is fixed, the step knows the phase
            x, y, _, _ = stop_and_go_step(x, y, vx, vy, go_time, stop_time, k * dt, dt)
    return p


@nb.njit(cache=True, error_model="numpy")
def _waypoint_path(x, y, route, speed, loop, dt, n_steps):
    """Positions (n_steps + 1, 2) [m] along ``route`` from (x, y), one `waypoint_step` a step."""
    p = np.empty((n_steps + 1, 2))
    leg = 1
    for k in range(n_steps + 1):
        p[k, 0], p[k, 1] = x, y
        x, y, _, _, leg = waypoint_step(x, y, leg, route, speed, loop, dt)
    return p


@nb.njit(cache=True, error_model="numpy")
def _singer_path(state, noise, transition, noise_factor, max_speed, n_steps):
    """Positions (n_steps + 1, 2) [m] of a Singer target from ``state`` (6,), one `singer_step`
    a step with the draws ``noise[k]`` (n_steps + 1, 6)."""
    p = np.empty((n_steps + 1, 2))
    nxt = np.empty(6)
    for k in range(n_steps + 1):
        p[k, 0], p[k, 1] = state[0], state[3]
        singer_step(state, noise[k], transition, noise_factor, max_speed, nxt)
        state, nxt = nxt, state
    return p


def _positions(target, dt, n_steps, run_seed):
    """Target positions at t_k = k dt, (n_steps + 1, 2) [m], from the motion's exact steps (a
    compiled loop each: from Python, a step's call took about 1 us, 10-40 ms for a run of 10 000
    steps)."""
    if target.motion == "waypoints":
        x, y = target.waypoints[0]
        return _waypoint_path(float(x), float(y), target.route, float(target.speed),
                              bool(target.loop), float(dt), int(n_steps))
    x, y = target.position
    vx, vy = target.velocity
    if target.motion == "singer":
        phi, g = target.discretization(dt)
        rng = np.random.default_rng([int(run_seed), TARGET_STREAM])
        state = np.array([x, vx, 0.0, y, vy, 0.0])
        state[[2, 5]] = target.acceleration_std * rng.standard_normal(2)   # stationary a(0)
        noise = rng.standard_normal((n_steps + 1, 6))     # the draws of 6 a step, in one call
        return _singer_path(state, noise, phi, g, float(target.speed_limit), int(n_steps))
    if target.motion == "turning":
        motion = (_TURNING, target.turn_rate, 0.0, 0.0)
    elif target.motion == "stop_and_go":
        motion = (_STOP_AND_GO, 0.0, target.go_time, target.stop_time)
    else:
        motion = (_CONSTANT, 0.0, 0.0, 0.0)
    return _kinematic_path(motion[0], float(x), float(y), float(vx), float(vy),
                           *map(float, motion[1:]), float(dt), int(n_steps))


def target_velocity_change(target, nominal_velocity, dt, n_steps, run_seed):
    """dV (n_steps + 1, 2) [m/s]: the mean velocity over [t_k, t_k+1] minus the nominal one.

    One step beyond the run is taken so that the last row is the velocity after the last step.
    """
    p = _positions(target, dt, n_steps + 1, run_seed)
    return np.diff(p, axis=0) / dt - np.asarray(nominal_velocity, dtype=np.float64)
