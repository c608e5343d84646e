"""[sensors] in the tracking engine: the laws see GNSS - target track, sampled, delayed, held."""

import numpy as np
import pytest

from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk

# ch3.s1 at dt = 0.01 s, 30 s; 5 Hz channels with 0.2 s latency (issue 13's world.ch3_turbulence)
SHORT = ["duration=30.0"]
DELAYED = ["sensors.gnss_rate_hz=5.0", "sensors.gnss_latency_s=0.2",
           "sensors.target_rate_hz=5.0", "sensors.target_latency_s=0.2"]


def _run(*sets):
    return tk.simulate_tracking(load_scenario("ch3.s1", SHORT + list(sets)))


def test_ideal_sensors_see_the_true_relative_position():
    # no rates: both channels deliver every step, no latency: (x_r + x_t) - x_t = x_r to
    # rounding, measured once per step: the run of laws sampled every step (100 Hz) and held
    ideal, plain = _run("sensors.gnss_noise_std=0.0"), _run("control.control_rate_hz=100.0")
    np.testing.assert_allclose(ideal["measured_x_r"], ideal["x_r"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(ideal["distance"], plain["distance"], rtol=1e-9)


def _delayed_truth(res, signal, uav=0):
    """The true signal at the sample instant t_k = 0.2 floor((t - 0.2) / 0.2) s of each t >= 0.2 s."""
    t = res.t
    k = np.flatnonzero(t >= 0.2)
    sample_time = 0.2 * np.floor((t[k] - 0.2) / 0.2 + 1e-9)
    return k, res[signal][np.rint(sample_time / 0.01).astype(int), 0, uav]


def test_delayed_sensors_deliver_the_relative_position_one_latency_earlier():
    # samples at t_k = 0.2 k s, delivered at t_k + 0.2 s and held: from 0.2 s on, the measured
    # x_r at t equals the true x_r at the last t_k with t_k + 0.2 <= t
    res = _run(*DELAYED)
    for sig, true in (("measured_x_r", "x_r"), ("measured_y_r", "y_r")):
        k, delayed = _delayed_truth(res, true)
        np.testing.assert_allclose(res[sig][k, 0, 0], delayed, rtol=0, atol=1e-9)
    assert np.all(res["measured_x_r"][res.t < 0.2, 0, 0] == res["x_r"][0, 0, 0])   # held start


def test_each_uav_measures_its_own_delayed_position():
    # GIVEN three UAVs (ch5.s1) with the delayed channels THEN every UAV's measured x_r, y_r is
    # its own true one a latency earlier (each UAV has its own GNSS and target-track buffers)
    res = tk.simulate_tracking(load_scenario("ch5.s1", SHORT + DELAYED + ["record_rate_hz=100.0"]))
    for uav in range(3):
        for sig, true in (("measured_x_r", "x_r"), ("measured_y_r", "y_r")):
            k, delayed = _delayed_truth(res, true, uav)
            np.testing.assert_allclose(res[sig][k, 0, uav], delayed, rtol=0, atol=1e-9)


def test_sensor_noise_is_seeded_per_run_with_its_std():
    # 2 m on the target track only: measured - delayed truth is that noise, one draw per
    # sample (150 samples in 30 s: the std is known to ~6 %)
    sets = DELAYED + ["sensors.target_noise_std=2.0"]
    a, b = _run(*sets), _run(*sets)
    assert np.array_equal(a["measured_x_r"], b["measured_x_r"])
    k, delayed = _delayed_truth(a, "x_r")
    err = np.unique(a["measured_x_r"][k, 0, 0] - delayed)
    assert err.size > 100 and 1.6 < np.std(err) < 2.4


@pytest.mark.parametrize("sets, match", [
    (["sensors.gnss_latency_s=30.0"], "shorter than the duration"),
    (["sensors.gnss_rate_hz=200.0"], "above the step rate"),
    (["sensors.target_rate_hz=5.0", "noise.position_noise_std=1.0"], "leave"),
])
def test_inconsistent_sensor_tables_are_refused(sets, match):
    with pytest.raises(ValueError, match=match):
        load_scenario("ch3.s1", SHORT + sets)
