"""[target] in the tracking engine: the true target motion against its analytic path."""

import math

import numpy as np
import pytest

from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk

# ch3.s1: nominal target velocity (2, 3) m/s (what the laws assume), 40 s
SHORT = ["duration=40.0"]


def _run(*sets):
    return tk.simulate_tracking(load_scenario("ch3.s1", SHORT + list(sets)))


def test_a_constant_target_at_the_nominal_velocity_changes_nothing():
    base, same = _run(), _run('target.motion="constant"', "target.velocity=[2.0, 3.0]")
    np.testing.assert_allclose(same["distance"], base["distance"], rtol=1e-12)


def test_turning_target_flies_its_circle_exactly_at_every_step():
    # v0 = (2, 3) m/s turning at 0.05 rad/s from the origin: centre (-60, 40), radius 72.1 m
    res = _run('target.motion="turning"', "target.velocity=[2.0, 3.0]", "target.turn_rate=0.05")
    x, y = res["target_x"][:, 0, 0], res["target_y"][:, 0, 0]
    np.testing.assert_allclose(np.hypot(x + 60.0, y - 40.0), math.hypot(60.0, 40.0), rtol=1e-9)
    # p - c = (60, -40) at t = 0, rotated by a = 0.05 * 40 = 2 rad after 40 s
    a = 2.0
    end = (-60.0 + 60.0 * math.cos(a) + 40.0 * math.sin(a),
           40.0 + 60.0 * math.sin(a) - 40.0 * math.cos(a))
    final = (res.final["target_x"][0, 0], res.final["target_y"][0, 0])
    assert final == pytest.approx(end, rel=1e-9)


def test_stop_and_go_target_covers_its_moving_time():
    # (2, 3) m/s for 10 s, stopped 5 s: in 40 s it moves 10 + 10 + 10 = 30 s (0-10, 15-25, 30-40)
    res = _run('target.motion="stop_and_go"', "target.velocity=[2.0, 3.0]", "target.go_time=10.0",
               "target.stop_time=5.0")
    assert (res.final["target_x"][0, 0], res.final["target_y"][0, 0]) == pytest.approx((60.0, 90.0))


def test_waypoint_target_reaches_its_route_position():
    # 200 m east then north at 5 m/s: after 40 s (200 m) it is at the corner (200, 0)
    res = _run('target.motion="waypoints"', "target.speed=5.0",
               "target.waypoints=[[0.0, 0.0], [200.0, 0.0], [200.0, 500.0]]")
    assert (res.final["target_x"][0, 0], res.final["target_y"][0, 0]) == pytest.approx(
        (200.0, 0.0), abs=1e-9)


def test_singer_target_is_seeded_and_within_its_speed_limit():
    sets = ['target.motion="singer"', "target.velocity=[2.0, 3.0]", "target.acceleration_std=1.0",
            "target.maneuver_time_constant=10.0", "target.max_speed=6.0"]
    a, b = _run(*sets), _run(*sets)
    assert np.array_equal(a["target_x"], b["target_x"])
    # the limit holds at the step ends; the mean velocity over a step (what the engine flies)
    # may exceed it by |a| dt / 2, at most 4 sigma_a * 0.01 / 2 = 0.02 m/s
    v = np.hypot(a["velocity_x"] + (-5.0), a["velocity_y"] + (-2.0))   # T + W = target velocity
    assert 5.9 < v.max() <= 6.02 and not np.allclose(a["target_x"], _run()["target_x"])


EVASIVE = ['target.motion="evasive"', "target.velocity=[2.0, 3.0]"]


def _target_path(res, b=0):
    """(t, target positions (T, 2), UAV inertial positions (T, 2)) of run b."""
    p = np.stack([res["target_x"][:, b, 0], res["target_y"][:, b, 0]], axis=1)
    uav = p + np.stack([res["x_r"][:, b, 0], res["y_r"][:, b, 0]], axis=1)
    return res.t, p, uav


def test_evasive_target_keeps_its_speed_and_turns_within_its_limit():
    res = _run(*EVASIVE, "target.max_turn_rate=0.2")
    t, p, _ = _target_path(res)
    dt, step = np.diff(t), np.diff(p, axis=0)
    speed = np.hypot(step[:, 0], step[:, 1]) / dt          # chords of arcs: 1 - (w dt)^2 / 24
    np.testing.assert_allclose(speed, math.hypot(2.0, 3.0), rtol=1e-6)
    heading = np.unwrap(np.arctan2(step[:, 1], step[:, 0]))
    turn = np.abs(np.diff(heading)) / dt[1:]
    assert turn.max() <= 0.2 * (1 + 1e-6) and turn.max() > 0.19     # it turns, at its limit


def test_evasive_target_flies_away_from_the_uav():
    # a fast turn (1 rad/s) keeps the target's course on the bearing away from the UAV at every
    # step once it has turned (the UAV moves around it at ~0.05 rad/s)
    res = _run(*EVASIVE, "target.max_turn_rate=1.0")
    t, p, uav = _target_path(res)
    v = np.diff(p, axis=0)
    away = (p - uav)[:-1]
    cos = np.sum(v * away, axis=1) / (np.hypot(*v.T) * np.hypot(*away.T))
    assert cos[t[:-1] > 10.0].min() > 0.99
    assert cos[0] < 0.0                                   # it started toward the UAV's side


def test_evasive_target_that_cannot_turn_is_the_constant_target():
    slow = _run(*EVASIVE, "target.max_turn_rate=1e-12")
    const = _run('target.motion="constant"', "target.velocity=[2.0, 3.0]")
    np.testing.assert_allclose(slow["distance"], const["distance"], rtol=1e-9)


def test_evasive_target_is_batch_invariant():
    sc = load_scenario("ch3.s1", SHORT + EVASIVE + ["target.max_turn_rate=0.2"])
    poses = np.repeat(tk.initial_poses(sc)[None], 3, axis=0)
    poses[:, 0, 0] += np.array([0.0, 150.0, -300.0])       # three different starts
    seeds = tk.run_seeds(sc.seed, 3)
    batch = tk.simulate_tracking(sc, poses=poses, seeds=seeds)
    alone = tk.simulate_tracking(sc, poses=poses[1:2], seeds=seeds[1:2])
    for name in ("target_x", "target_y", "distance", "heading"):
        assert np.array_equal(alone[name][:, 0], batch[name][:, 1]), name
    assert not np.array_equal(batch["target_x"][:, 0], batch["target_x"][:, 1])
    for name, value in alone.metrics.items():
        assert np.array_equal(value[0], batch.metrics[name][1], equal_nan=True), name


def _positions_step_by_step(target, dt, n_steps, run_seed):
    """The motion's exact step functions called one at a time from Python (the compiled paths'
    reference): positions (n_steps + 1, 2) [m]."""
    from standoff.models import target_motion as tm
    from standoff.simulation.target import TARGET_STREAM

    p = np.empty((n_steps + 1, 2))
    if target.motion == "waypoints":
        (x, y), leg = target.waypoints[0], 1
        for k in range(n_steps + 1):
            p[k] = x, y
            x, y, _, _, leg = tm.waypoint_step(x, y, leg, target.route, target.speed, target.loop,
                                               dt)
        return p
    (x, y), (vx, vy) = target.position, target.velocity
    if target.motion == "singer":
        phi, g = target.discretization(dt)
        rng = np.random.default_rng([run_seed, TARGET_STREAM])
        state = np.array([x, vx, 0.0, y, vy, 0.0])
        state[[2, 5]] = target.acceleration_std * rng.standard_normal(2)
        nxt = np.empty(6)
        for k in range(n_steps + 1):
            p[k] = state[0], state[3]
            tm.singer_step(state, rng.standard_normal(6), phi, g, target.speed_limit, nxt)
            state, nxt = nxt, state
        return p
    for k in range(n_steps + 1):
        p[k] = x, y
        if target.motion == "constant":
            x, y, vx, vy = tm.constant_velocity_step(x, y, vx, vy, dt)
        elif target.motion == "turning":
            x, y, vx, vy = tm.constant_turn_step(x, y, vx, vy, target.turn_rate, dt)
        else:
            x, y, _, _ = tm.stop_and_go_step(x, y, vx, vy, target.go_time, target.stop_time,
                                             k * dt, dt)
    return p


@pytest.mark.parametrize("sets", [
    ['target.motion="constant"', "target.velocity=[2.0, 3.0]"],
    ['target.motion="turning"', "target.velocity=[2.0, 3.0]", "target.turn_rate=0.05"],
    ['target.motion="stop_and_go"', "target.velocity=[2.0, 3.0]", "target.go_time=3.0",
     "target.stop_time=1.5"],
    ['target.motion="waypoints"', "target.speed=3.6", "target.loop=true",
     "target.waypoints=[[0.0, 0.0], [30.0, 45.0], [60.0, 0.0]]"],
    ['target.motion="singer"', "target.velocity=[2.0, 3.0]", "target.acceleration_std=0.5",
     "target.maneuver_time_constant=20.0", "target.max_speed=4.0"]],
    ids=["constant", "turning", "stop_and_go", "waypoints", "singer"])
def test_the_compiled_paths_are_the_steps_called_one_by_one(sets):
    # GIVEN a target motion over 40 s (every leg of the looped route flown, a few go/stop
    # phases), THEN its series is the one its step functions give called from Python, bit for
    # bit (the Singer draws: 6 a step from the run's own generator)
    from standoff.simulation.target import _positions

    sc = load_scenario("ch3.s1", SHORT + sets)
    got = _positions(sc.target, sc.dt, sc.n_steps + 1, 12345)
    assert np.array_equal(got, _positions_step_by_step(sc.target, sc.dt, sc.n_steps + 1, 12345))
