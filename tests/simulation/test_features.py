"""The engine compiles in only the optional parts a batch uses (simulation/features.py): a run's
result must not depend on which parts its batch compiled in."""

import numpy as np

from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.simulation.config import replace


def _groups(features):
    return {g for g in tk.PART_GROUPS if set(g) <= features.names}


def test_batch_features_are_the_groups_some_run_uses():
    sc = load_scenario("ch3.s1", ["duration=1.0"])
    p = tk.parameter_row(sc)[None]
    none = np.zeros((1, 0, tk.D_COUNT))
    assert _groups(tk.batch_features(p, none)) == {("decay",)}   # (3.8) with |T| < v0: Lemma 3.3
    noisy = replace(sc, {"noise.position_noise_std": 2.0})
    mixed = np.stack([tk.parameter_row(sc), tk.parameter_row(noisy)])
    assert ("noise", "uncertainty", "dropout", "hold", "loss") in _groups(tk.batch_features(mixed, none))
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
