"""The engine compiles in only the optional parts a batch uses (simulation/features.py): a run's
result must not depend on which parts its batch compiled in."""

import numba as nb
import numpy as np
import pytest

from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.simulation.config import replace


def _groups(features):
    return {g for g in tk.PART_GROUPS if set(g) <= features.names}


def test_batch_features_are_the_groups_some_run_uses():
    sc = load_scenario("ch3.s1", ["duration=1.0"])
    p = tk.parameter_row(sc)[None]
    none = np.zeros((1, 0, tk.D_COUNT))
    # (3.8) with |T| < v0: Lemma 3.3's ratio, and the running statistics unless left out
    assert _groups(tk.batch_features(p, none)) == {("decay",), ("stats",)}
    p[:, tk.P_STATS] = 0.0
    assert _groups(tk.batch_features(p, none)) == {("decay",)}
    noisy = replace(sc, {"noise.position_noise_std": 2.0})
    mixed = np.stack([tk.parameter_row(sc), tk.parameter_row(noisy)])
    noise_group = ("noise", "uncertainty", "dropout", "hold", "loss")
    assert noise_group in _groups(tk.batch_features(mixed, none))
    assert "world" in tk.batch_features(p, np.zeros((1, 3, tk.D_COUNT))).names


def test_a_run_is_the_same_in_a_batch_that_compiles_more_parts():
    # GIVEN a noiseless run alone (no noise part compiled in) and the same run beside a noisy,
    # observer-estimating run (both parts compiled in): the noiseless run must be bit-identical
    sc = load_scenario("ch3.s1", ["duration=30.0"])
    other = replace(sc, {"noise.position_noise_std": 3.0, "estimation.mode": "observer"})
    alone = tk.simulate_tracking(sc, record=False, seeds=np.array([7]))
    both = tk.simulate_tracking(sc, poses=np.repeat(tk.initial_poses(sc)[None], 2, axis=0),
                                configs=[sc, other], record=False, seeds=np.array([7, 8]))
    for name, value in alone.final.items():
        assert np.array_equal(value[0], both.final[name][0]), name
    for name, value in alone.metrics.items():
        assert np.array_equal(value[0], both.metrics[name][0], equal_nan=True), name
    # and the noisy run did fly its own parts: its course differs
    assert not np.array_equal(both.final["x_r"][1], both.final["x_r"][0])


def _ring(sc, n):
    x0, y0 = sc.uavs[0].position
    a = 2.0 * np.pi * np.arange(n) / n
    return np.stack([x0 * np.cos(a), y0 + x0 * np.sin(a), sc.uavs[0].heading + a], axis=-1)[:, None]


def test_lockstep_lanes_give_every_run_the_bits_it_has_alone():
    # GIVEN LANES + 3 single-UAV runs (a full block and one of 3), each with its own gain and
    # target velocity, one of them starting non-finite: every run must equal itself run alone,
    # and the same runs in reverse order (other lanes, other blocks), bit for bit
    sc = load_scenario("ch3.s1", ["duration=20.0"])
    n = tk.LANES + 3
    configs = [replace(sc, {"control.laws.saturated.gain": 0.1 + 0.02 * b,
                            "world.target_velocity": (5.0 + 0.3 * b, 1.0)}) for b in range(n)]
    poses = _ring(sc, n)
    poses[4, 0, 0] = np.nan
    assert tk.lane_eligible(np.stack([tk.parameter_row(c) for c in configs]))
    batch = tk.simulate_tracking(sc, poses=poses, configs=configs, record=False)
    rev = tk.simulate_tracking(sc, poses=poses[::-1], configs=configs[::-1], record=False)
    assert batch.status[4] == 1 and (batch.status == 1).sum() == 1
    for b in range(n):
        one = tk.simulate_tracking(sc, poses=poses[b:b + 1], configs=configs[b:b + 1], record=False)
        assert one.status[0] == batch.status[b] == rev.status[n - 1 - b]
        for got in (batch, rev):
            k = b if got is batch else n - 1 - b
            for name, value in one.final.items():
                assert np.array_equal(value[0], got.final[name][k], equal_nan=True), (b, name)
            for name, value in one.metrics.items():
                assert np.array_equal(value[0], got.metrics[name][k], equal_nan=True), (b, name)
    assert batch.failure[4]["time_s"] == rev.failure[n - 1 - 4]["time_s"]


def test_recorded_lane_runs_equal_single_runs():
    sc = load_scenario("ch3.s1", ["duration=5.0"])
    poses = _ring(sc, 3)
    batch = tk.simulate_tracking(sc, poses=poses)
    for b in range(3):
        one = tk.simulate_tracking(sc, poses=poses[b:b + 1])
        for name, sig in one.signals.items():
            assert np.array_equal(sig.values[:, 0], batch.signals[name].values[:, b]), name


@pytest.mark.parametrize("threads", [1, 2, 3, 8])
def test_lane_blocks_split_the_runs_on_whole_vectors_and_keep_every_thread_busy(threads):
    w = tk.LANE_WIDTH
    assert tk.lane_blocks(0, threads) == 0
    for n in range(1, 600):
        blocks = tk.lane_blocks(n, threads)
        bounds = [tk.block_bounds(k, blocks, n, True) for k in range(blocks)]
        sizes = np.array([b1 - b0 for b0, b1 in bounds])
        assert bounds[0][0] == 0 and bounds[-1][1] == n                     # in order, all runs
        assert all(a[1] == b[0] for a, b in zip(bounds, bounds[1:]))
        assert sizes.min() >= 1 and sizes.max() <= tk.LANES + w
        even = -(-n // blocks)                                  # the even split's largest block
        if n >= w * blocks:                  # whole vectors: only the last block has a remainder
            assert all(b1 % w == 0 for _, b1 in bounds[:-1])
            assert sizes.max() <= -(-even // w) * w           # never more than even, padded
        else:
            assert sizes.max() - sizes.min() <= 1
        if n >= threads:                                            # every thread has blocks,
            assert blocks % threads == 0                            # as many each
    assert [tk.block_bounds(k, 4, 1000, True) for k in range(4)] == [
        (0, 248), (248, 496), (496, 744), (744, 1000)]              # not 250 + 250 + 250 + 250
    assert [tk.block_bounds(k, 3, 3, False) for k in range(3)] == [(0, 1), (1, 2), (2, 3)]


def test_lane_rows_pad_three_or_more_scalar_rows_to_a_whole_vector():
    w = tk.LANE_WIDTH
    assert [tk.lane_rows(n) for n in (1, 2, 3, 7, 8, 9, 10, 11, 250, 251, 256)] == [
        1, 2, w, w, w, 9, 10, 2 * w, 250, 256, 256]


@pytest.mark.parametrize("threads", [1, 2])
def test_padded_rows_change_no_bit_of_the_runs_kept(threads):
    # GIVEN 11 runs whose last starts non-finite, and 3 runs: on 1 thread one lane block each,
    # padded to 16 and 8 rows (copies of the last run); on 2 threads blocks of 6 + 5 (both
    # padded to 8) and 2 + 1 (not padded). THEN every run equals itself run alone
    sc = load_scenario("ch3.s1", ["duration=10.0"])
    if nb.config.NUMBA_NUM_THREADS < threads:
        pytest.skip(f"this machine gives Numba {nb.config.NUMBA_NUM_THREADS} thread(s)")
    nb.set_num_threads(threads)
    try:
        for n in (11, 3):
            poses = _ring(sc, n)
            if n == 11:
                poses[-1, 0, 1] = np.nan
            batch = tk.simulate_tracking(sc, poses=poses, record=False)
            assert list(batch.status) == [0] * (n - 1) + [1 if n == 11 else 0]
            for b in range(n):
                one = tk.simulate_tracking(sc, poses=poses[b:b + 1], record=False)
                assert one.status[0] == batch.status[b]
                for name, value in one.metrics.items():
                    assert np.array_equal(value[0], batch.metrics[name][b], equal_nan=True), name
                for name, value in one.final.items():
                    assert np.array_equal(value[0], batch.final[name][b], equal_nan=True), name
    finally:
        nb.set_num_threads(nb.config.NUMBA_NUM_THREADS)


@pytest.mark.parametrize("sid, sets, stats", [
    # lanes, the decay group only, without the running statistics (as the campaigns run it)
    ("ch3.s1", ["duration=20.0"], False),
    ("ch5.s1", ["duration=20.0", 'control.airspeed_law="constant"'], True),   # 3 UAVs
    ("world.ch3_turbulence", ["duration=20.0"], True),           # the world and sensor groups
])
def test_compiling_every_part_in_changes_no_bit(monkeypatch, sid, sets, stats):
    # GIVEN a batch compiled with only the parts it uses (production) and with every part
    # (STANDOFF_COMPILE_ALL_PARTS=1, the test suite's setting): bit-identical results
    sc = load_scenario(sid, sets)
    poses = np.repeat(tk.initial_poses(sc)[None], 3, axis=0)
    poses[1:, :, 2] += np.array([0.4, -1.1])[:, None]
    got = {}
    for flag in ("0", "1"):
        monkeypatch.setenv("STANDOFF_COMPILE_ALL_PARTS", flag)
        got[flag] = tk.simulate_tracking(sc, poses=poses, running_stats=stats)
    assert tk.batch_features(tk.parameter_row(sc)[None],
                             np.zeros((1, 0, tk.D_COUNT))).names < tk.ALL_PARTS.names
    for name, value in got["0"].final.items():
        assert np.array_equal(value, got["1"].final[name], equal_nan=True), name
    for name, value in got["0"].metrics.items():
        assert np.array_equal(value, got["1"].metrics[name], equal_nan=True), name
    for name, sig in got["0"].signals.items():
        assert np.array_equal(sig.values, got["1"].signals[name].values, equal_nan=True), name


def test_leaving_out_the_decay_metric_keeps_every_other_metric_bit_for_bit():
    # GIVEN ch3.s1 runs of (3.8) with |T| < v0 (Lemma 3.3's decay metric on) from a ring of
    # starts, once with the metric and once without (decay_metric=False compiles it out)
    sc = load_scenario("ch3.s1", ["duration=20.0"])
    poses = _ring(sc, 11)
    params = np.tile(tk.parameter_row(sc), (11, 1))
    rows = params.copy()
    on = tk.simulate_tracking(sc, poses=poses, params=params, record=False)
    off = tk.simulate_tracking(sc, poses=poses, params=params, record=False, decay_metric=False)
    assert "decay" in tk.batch_features(params, np.zeros((11, 0, tk.D_COUNT))).names
    # THEN the ratio is NaN without it and measured (<= 1 + 1e-6, Lemma 3.3) with it, and every
    # other metric and final state has the same bits; the caller's parameter rows are untouched
    assert np.isnan(off.metrics["lemma33_decay_ratio_max"]).all()
    assert (on.metrics["lemma33_decay_ratio_max"] > 0.0).all()
    assert (on.metrics["lemma33_decay_ratio_max"] <= 1.0 + 1e-6).all()
    for name, value in on.metrics.items():
        if name != "lemma33_decay_ratio_max":
            assert np.array_equal(value, off.metrics[name], equal_nan=True), name
    for name, value in on.final.items():
        assert np.array_equal(value, off.final[name]), name
    assert np.array_equal(params, rows)


@pytest.mark.parametrize("sid, sets, n_runs", [
    ("ch3.s1", ["duration=20.0"], 11),                     # one lane block
    ("ch5.s1", ["duration=20.0"], 2),                      # 3 UAVs, temporal separation
    ("ch4.s1", ["duration=40.0"], 2),                      # the threat zone's metrics
])
def test_leaving_out_the_running_stats_keeps_every_other_metric_bit_for_bit(sid, sets, n_runs):
    # GIVEN runs with and without the running statistics (running_stats=False, as the
    # campaigns run the claims that read only final values)
    sc = load_scenario(sid, sets)
    poses = np.repeat(tk.initial_poses(sc)[None], n_runs, axis=0)
    poses[:, :, 2] += np.linspace(-1.5, 1.5, n_runs)[:, None]
    on = tk.simulate_tracking(sc, poses=poses, record=False)
    off = tk.simulate_tracking(sc, poses=poses, record=False, running_stats=False)
    # THEN the metrics of STATS_METRICS are NaN without them and measured with them, and
    # every other metric (final errors, steps, settle time, threat zone, separation) and the
    # final state have the same bits
    stats = {"final_distance_error_m", "saturated_fraction", "min_distance_m", "max_distance_m",
             "min_airspeed_m_s", "max_airspeed_m_s", "control_effort_rad2_s"}
    for name in stats:
        assert np.isnan(off.metrics[name]).all() and np.isfinite(on.metrics[name]).all(), name
    assert (on.metrics["min_distance_m"] <= on.metrics["max_distance_m"]).all()
    for name, value in on.metrics.items():
        if name not in stats:
            assert np.array_equal(value, off.metrics[name], equal_nan=True), name
    for name, value in on.final.items():
        assert np.array_equal(value, off.final[name]), name
    # AND the option, not the caller's rows, decides: rows that say "left out" still keep them
    rows = np.tile(tk.parameter_row(sc), (n_runs, 1))
    rows[:, tk.P_STATS] = 0.0
    kept = tk.simulate_tracking(sc, poses=poses, params=rows, record=False)
    assert np.array_equal(kept.metrics["min_distance_m"], on.metrics["min_distance_m"])


def _lane_runs_equal_single_runs(sc, configs, poses, seeds):
    params = np.stack([tk.parameter_row(c) for c in configs])
    assert tk.lane_eligible(params)
    batch = tk.simulate_tracking(sc, poses=poses, configs=configs, seeds=seeds, record=False)
    for b in range(len(configs)):
        one = tk.simulate_tracking(sc, poses=poses[b:b + 1], configs=configs[b:b + 1],
                                   seeds=seeds[b:b + 1], record=False)
        for name, value in list(one.metrics.items()) + list(one.final.items()):
            got = batch.metrics.get(name, batch.final.get(name))
            assert np.array_equal(value[0], got[b], equal_nan=True), (b, name)
    return batch


def _noisy(b):
    return {"noise.position_noise_std": 0.7 * (b % 3), "noise.velocity_uncertainty": 0.5 * (b % 4)}


def _sensed(b):
    return {"sensors.target_noise_std": 1.0 + b % 3, "sensors.gnss_noise_std": 0.5 * (b % 2),
            "sensors.target_latency_s": 0.1 * (b % 4), "noise.velocity_uncertainty": 0.5 * (b % 4)}


def _fleeing(b):
    return {**_noisy(b), "target.max_turn_rate": 0.05 + 0.02 * (b % 5)}


@pytest.mark.parametrize("sid, window, keep_sensors, changes", [
    ("ch3.s4", None, True, _noisy),                           # noise + dT + the observer
    ("faults.ch3_noise_burst", "noise_burst", True, _noisy),  # a burst's gain, per row
    ("faults.ch3_dropout", "dropout", True, _noisy),          # one window, noise in it
    ("world.ch3_turbulence", None, True, _sensed),  # a Dryden series and sensor buffers per run
    ("world.ch3_turbulence", None, False, _noisy),            # the series alone
    ("world.ch3_evasive", None, True, _fleeing),              # a target a lane, its own rate
])
def test_lanes_drawing_noise_give_every_run_the_bits_it_has_alone(sid, window, keep_sensors,
                                                                   changes):
    # GIVEN LANES + 3 runs of a scenario with random draws, each with its own seed, noise levels
    # and velocity uncertainty: each lane draws from its run's stream, so each run must equal
    # itself run alone (one stream, the path of Numba's np.random), bit for bit
    moved = [f"faults.{window}.start=5.0", f"faults.{window}.end=9.0"] if window else []
    sc = load_scenario(sid, ["duration=15.0", *moved])
    sc = sc if keep_sensors else sc.model_copy(update={"sensors": None})
    n = tk.LANES + 3
    configs = [replace(sc, changes(b)) for b in range(n)]
    seeds = np.arange(n, dtype=np.int64) * 7919 + 3
    poses = _ring(sc, n)
    batch = _lane_runs_equal_single_runs(sc, configs, poses, seeds)
    # and run 5 does draw: with another seed it flies another course
    other = tk.simulate_tracking(sc, poses=poses[5:6], configs=configs[5:6], seeds=seeds[:1],
                                 record=False)
    assert other.final["x_r"][0, 0] != batch.final["x_r"][5, 0]


def _formation_ring(sc, n):
    """n runs of the scenario's UAVs, the formation turned by 2 pi b / n about the target."""
    x, y, psi = tk.initial_poses(sc).T
    a = 2.0 * np.pi * np.arange(n)[:, None] / n
    return np.stack([x * np.cos(a) - y * np.sin(a), x * np.sin(a) + y * np.cos(a), psi + a],
                    axis=-1)


def _evading_noisy(b):
    return {**_noisy(b), "target": {"motion": "evasive", "velocity": [3.0 + 0.1 * b, 0.0],
                                    "max_turn_rate": 0.05 + 0.02 * (b % 5)}}


def _sensed_formation(b):
    return {"sensors": {"gnss_rate_hz": 5.0 + b % 3, "gnss_noise_std": 0.5 * (b % 2),
                        "target_noise_std": 1.0 + b % 3, "target_latency_s": 0.1 * (b % 4)},
            "noise.velocity_uncertainty": 0.5 * (b % 4)}


def _losing_a_uav(b):
    return {"faults.uav_loss": {"uav": b % 3, "time": 2.0 + 0.1 * b} if b % 4 else None,
            "noise.position_noise_std": 0.5 * (b % 3)}


@pytest.mark.parametrize("changes", [
    lambda b: {"control.laws.saturated.gain": 0.1 + 0.01 * b,
               "world.target_velocity": (0.2 * (b % 7), 0.1 * (b % 3))},
    _noisy,              # each run's draws, UAV after UAV, from its own stream
    _sensed_formation,   # sensor buffers per UAV, their noise from the run's stream
    _evading_noisy,      # a target a run, fleeing the nearest of its run's UAVs
    _losing_a_uav,       # a UAV a run lost at its own time, or none: the chain re-links
])
def test_lanes_of_multi_uav_runs_give_every_run_the_bits_it_has_alone(changes):
    # GIVEN 90 runs of ch5.s1 (3 UAVs, temporal separation: a follower reads the UAV ahead of
    # it), each with its own parameters, in lane blocks of many runs (270 rows), and in reverse
    # order (other blocks); UAV 1 of run 7 starts non-finite. THEN every run equals itself run
    # alone, bit for bit, and run 7 stops alone, at the time and UAV it stops alone
    sc = load_scenario("ch5.s1", ["duration=12.0"])
    n = 90
    configs = [replace(sc, changes(b)) for b in range(n)]
    params = np.stack([tk.parameter_row(c) for c in configs])
    assert tk.lane_eligible(params) and tk.lane_blocks(n, 1, 3) == 2
    seeds = np.arange(n, dtype=np.int64) * 104729 + 11
    poses = _formation_ring(sc, n)
    poses[7, 1, 0] = np.nan
    batch = tk.simulate_tracking(sc, poses=poses, configs=configs, seeds=seeds, record=False)
    rev = tk.simulate_tracking(sc, poses=poses[::-1], configs=configs[::-1], seeds=seeds[::-1],
                               record=False)
    assert list(np.flatnonzero(batch.status)) == [7]
    for b in range(n):
        one = tk.simulate_tracking(sc, poses=poses[b:b + 1], configs=configs[b:b + 1],
                                   seeds=seeds[b:b + 1], record=False)
        for got, k in ((batch, b), (rev, n - 1 - b)):
            assert got.status[k] == one.status[0], b
            if one.status[0]:
                assert [got.failure[k][f] for f in ("uav", "time_s")] == [
                    one.failure[0][f] for f in ("uav", "time_s")], b
            for name, value in list(one.metrics.items()) + list(one.final.items()):
                have = got.metrics.get(name, got.final.get(name))
                assert np.array_equal(value[0], have[k], equal_nan=True), (b, name)
    assert batch.failure[7]["uav"] == 1
    assert np.all(batch.metrics["steps"][7] == 1)       # all its UAVs stop after its first step
    # and the followers do adjust their airspeeds to the UAV ahead (the coupling is exercised)
    ok = batch.status == 0
    m = batch.metrics
    assert np.all(m["max_airspeed_m_s"][ok, 1:] > m["min_airspeed_m_s"][ok, 1:])
    if changes is _losing_a_uav:    # a lost UAV counts its steps until its loss, the others all
        for b in np.flatnonzero(ok):
            expected = np.full(3, float(sc.n_steps))
            if (loss := configs[b].faults.uav_loss) is not None:
                expected[loss.uav] = loss.time / sc.dt
            assert np.all(np.abs(m["steps"][b] - expected) <= 1.0), b


@pytest.mark.parametrize("change", [
    {"control.control_rate_hz": 20.0},               # another hold
    {"faults.dropout": {"start": 0.3, "end": 0.4}},  # another dropout window
    {"sensors": {"gnss_rate_hz": 5.0}},              # sensors on in one run
    {"target": {"motion": "evasive", "velocity": [4.0, 0.0], "max_turn_rate": 0.1}},
])
def test_a_batch_whose_runs_decide_a_step_apart_is_not_laned(change):
    # A block takes its step's decisions (hold, dropout, sensors and an evasive target on or
    # off) from its first run: runs that differ there each run alone. Runs that all make the
    # same decision are laned.
    sc = load_scenario("ch3.s1", ["duration=1.0"])
    rows = np.stack([tk.parameter_row(sc), tk.parameter_row(replace(sc, change))])
    assert tk.lane_eligible(rows[[0, 0]])
    assert not tk.lane_eligible(rows)
    assert tk.lane_eligible(rows[[1, 1]])


def test_a_uav_loss_is_per_run_so_runs_with_and_without_one_are_laned():
    sc = load_scenario("ch3.s1", ["duration=1.0"])
    lost = replace(sc, {"faults.uav_loss": {"uav": 0, "time": 0.5}})
    assert tk.lane_eligible(np.stack([tk.parameter_row(sc), tk.parameter_row(lost)]))
