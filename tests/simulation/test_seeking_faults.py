"""Leader loss in the chapter-6 closed loop (simulation.seeking, faults.ch6_leader_loss): the run
is bit-identical to the fault-free one before the loss; afterwards UAV 0 is frozen, UAV 1 leads
at v_1 with the same laws, the others re-form around it; the scenario's claims hold (the level-error recovery only with the
followers spaced); batch = loop."""

import math

import numpy as np
import pytest

from standoff.scenarios.claims import evaluate
from standoff.scenarios.registry import load_scenario
from standoff.simulation import seeking as sk

POSITIONS = np.array([(500, 600), (600, 700), (600, 600), (650, 500), (700, 500)], float)  # §6.4
HEADINGS = np.full(5, -3 * math.pi / 4)
T_LOSS = 60.0


def _config(loss=T_LOSS, **kw):
    faults = None if loss is None else sk.SeekingFaults(leader_loss=sk.LeaderLoss(time=loss))
    return sk.SeekingConfig(duration=120.0, faults=faults, **kw)


@pytest.mark.parametrize("noise", [0.0, 2.0])
def test_identical_to_the_fault_free_run_before_the_loss(noise):
    # GIVEN the same config, start and seed with and without faults.leader_loss at 60 s
    # THEN every recorded signal is bit-identical for t < 60 s, and differs afterwards.
    free = sk.simulate_seeking(_config(None, measurement_noise_std=noise), POSITIONS, HEADINGS,
                               seed=4, record_every=10)
    lost = sk.simulate_seeking(_config(measurement_noise_std=noise), POSITIONS, HEADINGS,
                               seed=4, record_every=10)
    before = free.t < T_LOSS
    assert before.sum() == 600
    for name in free.signals:
        assert np.array_equal(free[name][before], lost[name][before], equal_nan=True), name
    assert not np.array_equal(free["position"][~before], lost["position"][~before])
    assert np.all(np.isnan(free.metrics["level_error_rms_pre_fault"]))
    assert np.all(np.isfinite(lost.metrics["level_error_rms_pre_fault"]))


def test_old_leader_frozen_new_leader_flies_v1_and_leads():
    res = sk.simulate_seeking(_config(), POSITIONS, HEADINGS, seed=0, record_every=1)
    after = res.t >= T_LOSS
    k0 = int(np.argmax(after))
    # UAV 0: position and heading frozen at their value at the loss, airspeed 0, role lost
    assert np.all(res["position"][after, 0, 0] == res["position"][k0, 0, 0])
    assert np.all(res["heading"][after, 0, 0] == res["heading"][k0, 0, 0])
    assert np.all(res["airspeed"][after, 0, 0] == 0.0)
    assert np.all(res["role"][after, 0, 0] == sk.ROLE_LOST)
    # UAV 1 leads at v_1 = 8 m/s: its speed from the positions is 8 m/s, up to the RK4 chord
    assert np.all(res["leader_index"][after, 0, 0] == sk.SUCCESSOR)
    assert np.all(res["airspeed"][after, 0, 1] == 8.0)
    assert np.all(res["airspeed"][~after, 0, 1] == 20.0)
    step = np.diff(res["position"][after, 0, 1], axis=0)
    speed = np.hypot(step[:, 0], step[:, 1]) / res.dt
    assert speed == pytest.approx(8.0, rel=1e-4)
    # leader signals follow the acting leader; UAV 1 is no longer a follower
    np.testing.assert_array_equal(res["leader_position"][after, 0, 0], res["position"][after, 0, 1])
    np.testing.assert_array_equal(res["leader_field_value"][after, 0, 0],
                                  res["field_value"][after, 0, 1])
    assert np.all(np.isnan(res["leader_follower_distance"][after, 0, 0]))
    assert np.all(np.isfinite(res["leader_follower_distance"][after, 0, 1:]))
    # the followers measure their distance to UAV 1
    d = np.hypot(*(res["position"][after, 0, 2] - res["position"][after, 0, 1]).T)
    np.testing.assert_allclose(res["leader_follower_distance"][after, 0, 1], d, rtol=1e-12)
    # observer hand-over: v_s_hat continuous, f_hat restarted at UAV 1's reading
    v = res["source_velocity_estimate"][:, 0, 0]
    # (one step's change across the hand-over is of the size of the step before: no jump)
    assert np.hypot(*(v[k0] - v[k0 - 1])) < 2.0 * np.hypot(*(v[k0 - 1] - v[k0 - 2])) + 1e-6
    assert res["field_estimate"][k0, 0, 0] == res["field_value"][k0, 0, 1]


def test_leader_loss_needs_four_uavs_and_a_time_inside_the_run():
    with pytest.raises(ValueError, match="N >= 4"):
        sk.simulate_seeking(_config(), POSITIONS[:3], HEADINGS[:3], record_every=0)
    with pytest.raises(ValueError, match="leader_loss"):
        _config(loss=500.0)


def test_batch_equals_loop_with_the_fault():
    # Three runs with different headings and noise, batched, equal each run alone (same seed).
    rng = np.random.default_rng(7)
    heads = rng.uniform(-math.pi, math.pi, (3, 5))
    cfg = _config(measurement_noise_std=1.0)
    seeds = sk.run_seeds(11, 3)
    batch = sk.simulate_seeking(cfg, POSITIONS, heads, record_every=50, seeds=seeds)
    for b in range(3):
        one = sk.simulate_seeking(cfg, POSITIONS, heads[b], record_every=50, seeds=seeds[b:b + 1])
        for name in batch.signals:
            assert np.array_equal(batch[name][:, b], one[name][:, 0], equal_nan=True), name
        for name, value in batch.metrics.items():
            assert np.array_equal(value[b], one.metrics[name][0], equal_nan=True), name


def test_scenario_recovers_after_the_loss(scenario_run):
    # GIVEN faults.ch6_leader_loss (spaced followers, loss at 2000 s of 4000 s) THEN: the old
    # leader is frozen, UAV 2 flies v_1 = 8 m/s and leads to the end, the three others are
    # followers again, every claim holds, among them the level-error recovery ratio < 1.
    srun = scenario_run("faults.ch6_leader_loss")
    m = srun.metrics
    assert m["status"] == "completed"
    assert m["lost_leader_displacement_m"] == 0.0
    assert m["new_leader_airspeed_range_m_s"] == [8.0, 8.0]
    assert m["final_leader_index"] == 1
    assert [u["role"] for u in m["uavs"]] == ["lost", "leader", "follower", "follower", "follower"]
    assert m["formation_radius_error_m"][0] is None
    verdicts = {c.check: c for c in evaluate(srun.scenario, m)}
    assert "level_error_recovery_ratio < 1.0" in verdicts
    assert all(c.holds for c in verdicts.values()), [c.check for c in verdicts.values()
                                                     if not c.holds]
    # the ratio is the quotient of the two RMS values, each computed by the kernel
    assert m["level_error_recovery_ratio"] == pytest.approx(
        m["level_error_rms_late"] / m["level_error_rms_pre_fault"], rel=1e-12)


def test_without_spacing_the_recovery_fails(scenario_run):
    # GIVEN the same file with the followers not spaced (the thesis's formation) THEN the three
    # followers bunch and the new leader does NOT return under its pre-fault level error: the
    # spacing is what makes the re-formation work (the claim's note).
    from standoff.scenarios.runner import run

    m = run(load_scenario("faults.ch6_leader_loss", ["formation_spacing_margin=0.0"]),
            record=False).metrics
    assert m["level_error_recovery_ratio"] > 1.0


def test_scenario_validation_one_line_each():
    with pytest.raises(Exception, match="not < duration"):
        load_scenario("faults.ch6_leader_loss", ["faults.leader_loss.time=4000.0"])
    with pytest.raises(Exception, match="at least 4 uavs"):
        load_scenario("faults.ch6_leader_loss", [
            "uavs=[{position = [0.0, 0.0], heading = 0.0}, {position = [100.0, 0.0], heading = 0.0},"
            " {position = [0.0, 100.0], heading = 0.0}]"])
    with pytest.raises(Exception, match="tme"):
        load_scenario("faults.ch6_leader_loss", ["faults.leader_loss.tme=3.0"])
