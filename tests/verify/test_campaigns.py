"""Verification campaigns at small N: every campaign runs and its proven claim holds; a broken
law is caught; cases do not depend on batching; replay commands reproduce the worst case; Dask
gives the same results as one process (a real 2-worker LocalCluster)."""

import dataclasses
import json
import shlex

import numpy as np
import pytest

from standoff import campaign as cp
from standoff.cli import main
from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.verify import campaigns as vc

SMALL = {"thm3.1": 6, "lem3.4": 6, "lem3.3": 6, "obs3.3": 4, "ch4.safe": 4, "ch4.exit": 4,
         "ch4.optimal": 4, "thm5.1": 2, "region3.7": 8, "faults.leader_loss": 2}


def _replay_sets(cmd):
    """(scenario, [KEY=VALUE, ...]) of a ``standoff run`` replay command."""
    words = shlex.split(cmd)
    assert words[:2] == ["standoff", "run"]
    return words[2], [w for w in words[3:] if w != "--set"]


@pytest.mark.parametrize("cid", sorted(SMALL))
def test_campaign_small_n(cid):
    # GIVEN a campaign WHEN run at small N THEN every proven claim holds in every case and the
    # worst case's replay command is a valid scenario override list
    c = vc.CAMPAIGNS[cid]
    r = cp.run_campaign(c, runs=SMALL[cid], seed=3, progress=False)
    assert r.cases == SMALL[cid]
    assert set(r.columns) >= {"margin"}
    if c.proven:
        assert r.held == r.cases, (cid, r.worst_case, r.worst_margin)
    scenario, sets = _replay_sets(r.replay)
    load_scenario(scenario, sets)


def test_unavailable_campaign_is_reported():
    c = dataclasses.replace(vc.THM31, unavailable="needs a kernel this build lacks")
    with pytest.raises(ValueError, match="unavailable"):
        cp.run_campaign(c, runs=1, progress=False)


def test_broken_law_is_caught():
    # GIVEN (3.8) with the sign of k flipped (P_GAIN = -0.2: positive feedback on chi_e)
    # THEN thm3.1 reports cases that do not converge
    r = cp.run_campaign(vc.THM31, runs=6, seed=3, progress=False, param_overrides={tk.P_GAIN: -0.2})
    assert r.held < r.cases


def test_case_draws_do_not_depend_on_batching():
    whole = cp.draw_cases(vc.THM31, 7, 0, 600)
    parts = [cp.draw_cases(vc.THM31, 7, a, b) for a, b in ((0, 1), (1, 300), (300, 600))]
    for k in whole:
        np.testing.assert_array_equal(whole[k], np.concatenate([p[k] for p in parts]))
    a = cp.run_campaign(vc.LEM33, runs=6, seed=5, batch_size=6, progress=False)
    b = cp.run_campaign(vc.LEM33, runs=6, seed=5, batch_size=4, progress=False)
    np.testing.assert_array_equal(a.columns["margin"], b.columns["margin"])


def test_replay_reproduces_worst_case_exactly():
    # GIVEN the worst thm3.1 case WHEN its replay command is simulated on its own
    # THEN the final errors are bit-identical to the campaign's
    r = cp.run_campaign(vc.THM31, runs=4, seed=11, progress=False)
    scenario, sets = _replay_sets(r.replay)
    res = tk.simulate_tracking(load_scenario(scenario, sets), record=False)
    m = res.metrics["raw"]
    assert vc._convergence_margin(m)[0] == r.worst_margin
    assert m[0, 0, tk.M_FINAL_DISTANCE_ERROR] == r.columns["final_distance_error_m"][r.worst_index]


def test_replay_reproduces_thm51_case():
    r = cp.run_campaign(vc.THM51, runs=1, seed=2, progress=False)
    scenario, sets = _replay_sets(r.replay)
    res = tk.simulate_tracking(load_scenario(scenario, sets), record=False)
    m = res.metrics["raw"][0]
    late = (m[1:, tk.M_LATE_SEPARATION_ERROR] / np.maximum(m[1:, tk.M_LATE_STEPS], 1.0)).max()
    assert late == r.columns["late_separation_error_rad"][0]


def test_dask_local_cluster_matches_single_process():
    distributed = pytest.importorskip("distributed")
    single = cp.run_campaign(vc.LEM33, runs=6, seed=9, batch_size=3, progress=False)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        dist = cp.run_campaign(vc.LEM33, runs=6, seed=9, batch_size=3, progress=False, client=client)
    finally:
        client.close()
        cluster.close()
    for k in single.columns:
        np.testing.assert_array_equal(single.columns[k], dist.columns[k])
    assert dist.worst_index == single.worst_index and dist.replay == single.replay


def test_verify_cli_writes_json(tmp_path, capsys):
    rc = main(["verify", "ch4.optimal", "--runs", "2", "--out", str(tmp_path)])
    assert rc == 0
    data = json.loads((tmp_path / "verification.json").read_text())
    rec = data["claims"]["ch4.optimal"]
    assert {"statement", "proven", "cases", "held", "worst", "replay"} <= set(rec)
    assert rec["cases"] == 2 and (tmp_path / rec["histogram"]).exists()


@pytest.mark.parametrize("argv", [["verify", "nope"], ["verify", "--runs", "0"],
                                  ["verify", "--runs", "x"]])
def test_verify_cli_bad_input(argv, capsys):
    with pytest.raises(SystemExit) as e:
        raise SystemExit(main(argv))
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("standoff: error:")
