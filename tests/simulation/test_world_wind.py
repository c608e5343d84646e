"""A wind varying in time in the tracking engine: [world.turbulence], [world.gust], [world.wind_drift]."""

import numpy as np
import pytest

from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.simulation.wind import wind_disturbance

# ch3.s1: v0 = 20 m/s, target velocity (2, 3), wind (-5, -2) m/s; 40 s keeps the test short
SHORT = ["duration=40.0"]
DRYDEN = ["world.turbulence.model=\"dryden\"", "world.turbulence.wind_speed_at_6m=15.0",
          "world.turbulence.altitude=100.0"]


def _poses(sc, n):
    return np.repeat(tk.initial_poses(sc)[None], n, axis=0)


def test_a_still_drift_changes_nothing_bit_for_bit():
    # [world.wind_drift] with zero rates takes the varying-wind path with dW = 0: the metrics
    # and final state equal those of the constant wind exactly
    base = tk.simulate_tracking(load_scenario("ch3.s1", SHORT), record=False)
    still = tk.simulate_tracking(load_scenario("ch3.s1", SHORT + ["world.wind_drift.turn_rate=0.0"]),
                                 record=False)
    for name, value in base.metrics.items():
        assert np.array_equal(value, still.metrics[name], equal_nan=True), name
    for name, value in base.final.items():
        assert np.array_equal(value, still.final[name]), name


@pytest.fixture(scope="module")
def turbulent():
    sc = load_scenario("ch3.s1", SHORT + DRYDEN)
    seeds = tk.run_seeds(sc.seed, 3)
    return sc, seeds, tk.simulate_tracking(sc, poses=_poses(sc, 3), seeds=seeds)


def test_the_uav_feels_the_sampled_turbulence(turbulent):
    # recorded wind = [world] wind + dW of wind_disturbance for the run's own seed, every step
    sc, seeds, res = turbulent
    for b in range(3):
        dw = wind_disturbance(sc.world, sc.uav.airspeed, sc.dt, sc.n_steps, seeds[b])
        felt = np.stack([res["wind_x"][:, b, 0], res["wind_y"][:, b, 0]], axis=1)
        np.testing.assert_array_equal(felt, np.asarray(sc.world.wind_velocity) + dw[::sc.record_every])
    assert not np.array_equal(res["wind_x"][:, 0], res["wind_x"][:, 1])    # runs differ


def test_turbulence_is_bit_identical_whatever_the_batch_size(turbulent):
    sc, seeds, res = turbulent
    alone = tk.simulate_tracking(sc, poses=_poses(sc, 1), seeds=seeds[1:2])
    for name in ("wind_x", "distance", "heading"):
        assert np.array_equal(alone[name][:, 0], res[name][:, 1]), name
    for name, value in alone.metrics.items():
        assert np.array_equal(value[0], res.metrics[name][1], equal_nan=True), name


def test_the_target_moves_with_its_own_velocity_in_any_wind(turbulent):
    # T = target - W: the gusts change T and W together, the target's inertial motion stays
    # (2, 3) m/s x 40 s = (80, 120) m
    _, _, res = turbulent
    assert res.final["target_x"] == pytest.approx(80.0, rel=1e-9)
    assert res.final["target_y"] == pytest.approx(120.0, rel=1e-9)


def test_a_held_gust_reaches_its_amplitude():
    # 3 m/s along +y from t = 10 s over 100 m at 20 m/s: the peak is met at t = 15 s, then held
    sc = load_scenario("ch3.s1", SHORT + ["world.gust.amplitude=3.0", "world.gust.length=100.0",
                                          "world.gust.start_time=10.0",
                                          "world.gust.direction=1.5707963267948966"])
    res = tk.simulate_tracking(sc)
    wy = res["wind_y"][:, 0, 0]
    assert wy[res.t < 10.0] == pytest.approx(-2.0) and wy[res.t >= 15.0] == pytest.approx(1.0)


@pytest.mark.parametrize("sets", [
    ["world.gust.amplitude=3.0", "world.gust.length=100.0", "world.gust.start_time=10.0",
     "world.wind_drift.turn_rate=0.001", "world.wind_drift.ramp_rate=0.01"],
    ["world.gust.amplitude=3.0", "world.gust.length=100.0", "world.gust.hold=false"],
    ["world.wind_drift.turn_rate=0.002"]], ids=["both", "gust", "drift"])
def test_the_drift_and_gust_series_is_their_functions_called_at_each_step(sets):
    # GIVEN a drifting mean wind and a gust, THEN the run's dW is drifting_wind(t_k) - W_0 plus
    # discrete_gust(t_k) at t_k = k dt, called one step at a time from Python, bit for bit
    from standoff.models.turbulence import discrete_gust, drifting_wind

    sc = load_scenario("ch3.s1", SHORT + sets)
    w0x, w0y = sc.world.wind_velocity
    d, g = sc.world.wind_drift, sc.world.gust
    expected = np.zeros((sc.n_steps + 1, 2))
    for k, t in enumerate(sc.dt * np.arange(sc.n_steps + 1)):
        if d is not None:
            wx, wy = drifting_wind(t, w0x, w0y, d.turn_rate, d.ramp_rate)
            expected[k] = wx - w0x, wy - w0y
        if g is not None:
            expected[k] += discrete_gust(t, sc.uav.airspeed, g.start_time, g.amplitude, g.length,
                                         g.direction, g.hold)
    got = wind_disturbance(sc.world, sc.uav.airspeed, sc.dt, sc.n_steps, 7)
    assert np.array_equal(got, expected) and np.abs(expected).max() > 0.1     # not all zero
