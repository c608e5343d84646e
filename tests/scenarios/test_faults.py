"""Fault scenarios (scenarios/data/faults/*.toml): every claim holds, and the faults do what
they say in the signals (dropout holds the measurement, the stale estimate holds T_hat, the
lost UAV is frozen and the chain re-links to tau_d = 2 pi / N_initial)."""

import math

import numpy as np
import pytest

from standoff.scenarios.claims import evaluate
from standoff.scenarios.registry import shipped

FAULTS = sorted(s for s in shipped() if s.startswith("faults."))


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


def test_fault_scenarios_are_shipped():
    assert {"faults.ch3_dropout", "faults.ch3_noise_burst", "faults.ch3_stale_estimate",
            "faults.ch5_uav_loss"} <= set(FAULTS)


#: Claims measured not to hold, each with its analysis in the claim's note (docs/reliability.md).
NOT_REPRODUCED = set()


@pytest.mark.parametrize("sid", FAULTS)
def test_fault_claims_hold(scenario_run, sid):
    srun = scenario_run(sid)
    assert srun.metrics["status"] == "completed"
    sc = srun.scenario
    refs = {c.reference.partition(":")[0] for c in sc.claims if c.reference}
    others = {r: scenario_run(r).metrics for r in refs}
    results = evaluate(sc, srun.metrics, others)
    assert len(results) >= 3
    bad = [(c.check, c.measured) for c, spec in zip(results, sc.claims)
           if not c.holds and (sid, spec.metric) not in NOT_REPRODUCED]
    assert not bad, bad
    for c, spec in zip(results, sc.claims):
        if (sid, spec.metric) in NOT_REPRODUCED:
            assert not c.holds and c.measured is not None and spec.note


def test_stale_estimate_holds_t_hat(scenario_run):
    # GIVEN the observer frozen over [0, 60) s from phi_hat = 0, THEN T_hat = 0 exactly there,
    # and it moves (towards T = (7, 5)) right after.
    res = scenario_run("faults.ch3_stale_estimate").result
    t = res.t
    tx = res["velocity_estimate_x"][:, 0, 0]
    assert np.all(tx[t < 60.0 - 1e-9] == 0.0)
    assert tx[np.searchsorted(t, 61.0)] > 0.0
    # the fault-free observer has moved well before 60 s
    free = scenario_run("ch3.s3b").result
    assert abs(free["velocity_estimate_x"][np.searchsorted(free.t, 30.0), 0, 0]) > 0.5


def test_dropout_changes_only_the_dropout_window(scenario_run):
    # Before the dropout the faulted run equals ch3.s1 to the bit; during it, they differ.
    f = scenario_run("faults.ch3_dropout").result
    ref = scenario_run("ch3.s1").result
    before = f.t < 150.0
    assert np.array_equal(f["distance"][before], ref["distance"][before])
    k = np.searchsorted(f.t, 160.0)
    assert abs(f["distance"][k, 0, 0] - ref["distance"][k, 0, 0]) > 1.0


def test_uav_loss_relinks_to_the_initial_tau_d(scenario_run):
    # GIVEN 4 UAVs (tau_d = pi/2) and UAV index 1 lost at 300 s, THEN UAV 1 is frozen, and at
    # the end the active chain 0 -> 2 -> 3 is spaced pi/2, pi/2 with a gap of pi back to the
    # leader (tau_d is not re-computed for N = 3, so it is not 2 pi / 3).
    srun = scenario_run("faults.ch5_uav_loss")
    res = srun.result
    active = res["active"][:, 0, :]
    after = res.t >= 300.0
    assert np.all(active[after, 1] == 0.0) and np.all(active[:, [0, 2, 3]] == 1.0)
    x = res["x_r"][after, 0, 1]
    assert np.all(x == x[0])                                   # lost UAV frozen
    tau = res["temporal_phase"][-1, 0, :]
    gaps = np.abs(_wrap([tau[0] - tau[2], tau[2] - tau[3], tau[3] - tau[0]]))
    assert gaps == pytest.approx([math.pi / 2, math.pi / 2, math.pi], abs=1e-3)
    assert srun.scenario.desired_separation == pytest.approx(math.pi / 2)
