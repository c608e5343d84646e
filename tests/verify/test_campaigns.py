"""Verification campaigns at small N: three outcomes per case, horizons from the theory, every
proven claim without a violated case, every campaign's mutation reported violated, one known slow
case per campaign not violated; cases do not depend on batching; replay commands reproduce the
case; Dask gives the same results as one process (a real 2-worker LocalCluster)."""

import ast
import dataclasses
import json
import math
import shlex
from pathlib import Path

import numpy as np
import pytest

import standoff.verify
from standoff import campaign as cp
from standoff.cli import main
from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.verify import campaigns as vc

SMALL = {"thm3.1": 6, "lem3.4": 6, "lem3.3": 6, "obs3.3": 4, "ch4.safe": 4, "ch4.exit": 4,
         "ch4.optimal": 4, "thm5.1": 2, "region3.7": 8, "faults.leader_loss": 2}
#: Cases run with each campaign's mutation (seed 3); the first ones already show the violation.
MUTATION_RUNS = {"thm3.1": 2, "lem3.4": 6, "lem3.3": 2, "obs3.3": 2, "ch4.safe": 2,
                 "ch4.exit": 2, "ch4.optimal": 2, "thm5.1": 1, "region3.7": 4, "ch6.region": 1,
                 "faults.leader_loss": 1}
#: The Theorem 5.1 case of issue 15: seed 7, case 18, n = 3, |T| = 0.108 m/s, K = 0.0040 1/s;
#: at the old horizon n x 500 s = 1500 s, |Delta tau_3| was still 0.082 rad.
THM51_SLOW = (7, 18)


def _replay_sets(cmd):
    """(scenario, [KEY=VALUE, ...]) of a ``standoff run`` replay command."""
    words = shlex.split(cmd)
    assert words[:2] == ["standoff", "run"]
    return words[2], [w for w in words[3:] if w != "--set"]


def _case(campaign, seed, index):
    case = cp.case_at(cp.draw_cases(campaign, seed, index, index + 1), 0)
    return dict(case, _horizon_factor=1.0, _mutation=[])


@pytest.mark.parametrize("cid", sorted(SMALL))
def test_campaign_small_n(cid):
    # GIVEN a campaign WHEN run at small N THEN every case has one of the three outcomes, no
    # proven claim has a violated case, and the worst case's replay is a valid override list
    c = vc.CAMPAIGNS[cid]
    r = cp.run_campaign(c, runs=SMALL[cid], seed=3, progress=False)
    assert r.cases == SMALL[cid] and r.held + r.violated + r.inconclusive == r.cases
    assert {"margin", "violated", "horizon_s", "horizon_factor"} <= set(r.columns)
    if c.proven:
        assert r.violated == 0, (cid, r.worst_case, r.worst_margin)
    scenario, sets = _replay_sets(r.replay)
    load_scenario(scenario, sets)


@pytest.mark.parametrize("cid", sorted(MUTATION_RUNS))
def test_mutation_is_reported_violated(cid):
    # GIVEN the campaign's deliberately wrong law or gain (simulated; the claim's bounds and
    # horizons unchanged) THEN at least one case is a counterexample
    c = vc.CAMPAIGNS[cid]
    r = cp.run_campaign(c, runs=MUTATION_RUNS[cid], seed=3, progress=False, mutation=c.mutation)
    assert r.violated >= 1, (cid, r.columns)
    assert r.worst_outcome == cp.VIOLATED and c.mutation[0] in r.replay


def _longest(horizon):
    """Seed 0, case among the first chunk with the longest derived horizon (by ``horizon``)."""
    def pick(c):
        cases = cp.draw_cases(c, 0, 0, cp.CHUNK_SIZE)
        cases["_horizon_factor"] = np.ones(cp.CHUNK_SIZE)
        return 0, int(np.argmax(horizon(cases)))
    return pick


#: One known slow case per campaign: the longest derived horizon of seed 0's first chunk, the
#: issue's thm5.1 case, or where the horizon is fixed the worst case of the default campaign
#: (seed 0, measured: obs3.3 case 104, |T_hat - T| = 1e-13 m/s; ch4.safe 99, |r - r_d| = 0.16 m;
#: ch4.exit 0, 8.98 s exposed, one exit; ch4.optimal 13, 1.860 s against the optimum 1.857 s).
#: ch6.region's is in test_ch6_campaign.py; faults.leader_loss has a fixed horizon and no
#: inconclusive outcome.
SLOW = {"thm3.1": _longest(vc._ch3_horizon), "region3.7": _longest(vc._ch3_horizon),
        "lem3.4": _longest(vc._lem34_horizon), "lem3.3": _longest(vc._lem33_horizon),
        "thm5.1": lambda c: THM51_SLOW, "obs3.3": lambda c: (0, 104),
        "ch4.safe": lambda c: (0, 99), "ch4.exit": lambda c: (0, 0),
        "ch4.optimal": lambda c: (0, 13)}


@pytest.mark.parametrize("cid", sorted(SLOW))
def test_known_slow_case_is_not_violated(cid):
    c = vc.CAMPAIGNS[cid]
    seed, index = SLOW[cid](c)
    cols = cp.run_batch(c, seed, [index])
    if c.extendable:
        cp.extend_inconclusive(c, seed, cols)
    assert cp.outcomes(cols)[0] in (cp.HELD, cp.INCONCLUSIVE), (cid, index, cols)


def test_issue_thm51_case_is_held_when_replayed():
    # GIVEN the issue's case: K = 0.0040 1/s, n = 3: pi Q(2, K t) = 0.05 at K t = 6.10, so
    # t_env = 1533 s and the horizon 2 t_env + 300 s = 3366 -> 3400 s
    seed, index = THM51_SLOW
    case = _case(vc.THM51, seed, index)
    assert case["n"] == 3 and math.hypot(case["tx"], case["ty"]) == pytest.approx(0.108, abs=1e-3)
    scenario, sets = _replay_sets(vc.THM51.replay(case))
    sc = load_scenario(scenario, sets)
    assert sc.duration == 3400.0
    # WHEN replayed as a single run THEN it is held: the late |Delta tau| is below 0.05 rad and
    # equal to the campaign's column to the bit
    late = vc.tracking_outputs(tk.simulate_tracking(sc, record=False))["final_temporal_separation_error_rad"]
    cols = cp.run_batch(vc.THM51, seed, [index])
    assert late[0, 1:].max() == cols["late_separation_error_rad"][0] < vc.SEPARATION_TOL
    assert cp.outcomes(cols)[0] == cp.HELD


def test_case_configs_give_the_former_parameter_rows():
    # GIVEN thm3.1 cases WHEN each case's validated configuration is built THEN the kernel gets
    # the row the campaign used to write column by column: T and the assumed T, w_max, and
    # k2 = min(k/2, (v0 - |T|)/r_d) = min(0.1, (20 - |T|)/400) recomputed
    cases = cp.draw_cases(vc.THM31, 3, 0, 16)
    base = load_scenario("ch3.s1", [vc._NO_WIND])
    for i in range(16):
        tx, ty = cases["tx"][i], cases["ty"][i]
        want = tk.parameter_row(base)
        want[[tk.P_TX, tk.P_TY, tk.P_TX_ASSUMED, tk.P_TY_ASSUMED]] = tx, ty, tx, ty
        want[tk.P_MAX_HEADING_RATE] = cases["w_max"][i]
        want[tk.P_DECAY_RATE] = min(0.1, (20.0 - math.hypot(tx, ty)) / 400.0)
        np.testing.assert_array_equal(tk.parameter_row(vc._case_config(base, cases, i)), want)


def _toy_campaign():
    """Cases decay as error(H) = e0 e^(-rate H), H = 100 s x factor; held iff error <= 1."""
    def draw(rng, n):
        return {"e0": np.resize([10.0, 10.0, 10.0, 100.0], n),
                "rate": np.resize([0.05, 0.015, 0.0, 0.008], n)}

    def evaluate(cases):
        h = 100.0 * cases["_horizon_factor"]
        err = cases["e0"] * np.exp(-cases["rate"] * h)
        return {"margin": 1.0 - err, "violated": np.zeros(h.size), "horizon_s": h}

    return cp.Campaign(id="toy", statement="toy", proven=True, distribution="", held_definition="",
                       violated_definition="", horizon_rule="", draw=draw, evaluate=evaluate,
                       replay=lambda case: "", mutation=(), mutation_note="")


def test_three_outcomes_with_reruns_and_stall():
    # GIVEN errors (1 - margin) e0 e^(-rate H) at H = 100, 200, 400 s, held iff <= 1:
    # e0 = 10, rate 0.05: 0.067 at 100 s, held. rate 0.015: 2.23, then 0.498 at 200 s: held at 2x.
    # rate 0: 10 at every H, stalled (10 > 0.5 x 10) at the first re-run: violated.
    # e0 = 100, rate 0.008: 44.9, 20.2 (<= 0.5 x 44.9), 4.08 (<= 0.5 x 20.2): inconclusive at 4x
    r = cp.run_campaign(_toy_campaign(), runs=4, progress=False)
    assert list(r.outcomes) == [cp.HELD, cp.HELD, cp.VIOLATED, cp.INCONCLUSIVE]
    assert list(r.columns["horizon_factor"]) == [1.0, 2.0, 2.0, 4.0]
    assert r.columns["violated"][2] == cp.VIOLATION_STALLED
    assert r.worst_index == 2 and r.worst_outcome == cp.VIOLATED
    assert (r.held, r.violated, r.inconclusive) == (2, 1, 1)


def test_the_bar_moves_within_a_batch(monkeypatch):
    # GIVEN a campaign whose simulation reports its cases in three kernel calls, the last one
    # over-reporting, in batches of 5 (8 cases: 5 + 3)
    import tqdm

    updates = []

    class Bar:
        def __init__(self, **kwargs):
            self.total = kwargs["total"]

        def update(self, n):
            updates.append(n)

        def close(self):
            pass

    monkeypatch.setattr(tqdm, "tqdm", Bar)
    toy = _toy_campaign()

    def evaluate(cases):
        for n in (2, 1, 10):
            cp.cases_done(n)
        return toy.evaluate(cases)

    c = dataclasses.replace(toy, evaluate=evaluate, extendable=False)
    cp.run_campaign(c, runs=8, batch_size=5, progress=True)
    # THEN the bar moves after each call, never past a batch's size, and ends at the total;
    # outside a campaign the report is a no-op
    assert updates == [2, 1, 2, 0, 2, 1, 0, 0]
    assert sum(updates) == 8
    cp.cases_done(3)
    assert len(updates) == 8


def test_horizon_groups_side_by_side_give_the_bits_of_one_call_at_a_time(monkeypatch):
    # GIVEN thm3.1's cases, whose horizons differ (a kernel call each), simulated on 2 threads
    # (the groups side by side, one thread each) and on 1 (one call after the other)
    import numba as nb
    import tqdm

    if nb.config.NUMBA_NUM_THREADS < 2:
        pytest.skip(f"this machine gives Numba {nb.config.NUMBA_NUM_THREADS} thread(s)")
    updates = []

    class Bar:
        def __init__(self, **kwargs):
            pass

        def update(self, n):
            updates.append(n)

        def close(self):
            pass

    monkeypatch.setattr(tqdm, "tqdm", Bar)
    nb.set_num_threads(2)
    try:
        both = cp.run_campaign(vc.THM31, runs=8, seed=11, progress=True)
        nb.set_num_threads(1)
        one = cp.run_campaign(vc.THM31, runs=8, seed=11, progress=False)
    finally:
        nb.set_num_threads(nb.config.NUMBA_NUM_THREADS)
    # THEN every column is bit-identical, and the bar moved once a group, from the workers'
    # results (a worker thread does not see the campaign's bar), to the total
    assert len(np.unique(both.columns["horizon_s"])) > 2
    for k in one.columns:
        np.testing.assert_array_equal(one.columns[k], both.columns[k])
    assert len(updates) > 2 and sum(updates) == 8


def test_an_error_in_one_horizon_group_cancels_the_groups_not_started():
    # GIVEN 8 horizon groups on 2 threads, the costliest (first) of which fails at once
    import threading
    import time

    import numba as nb

    if nb.config.NUMBA_NUM_THREADS < 2:
        pytest.skip(f"this machine gives Numba {nb.config.NUMBA_NUM_THREADS} thread(s)")
    started, lock = [], threading.Lock()

    def simulate(d, idx):
        with lock:
            started.append(d)
        if d == 8.0:
            raise RuntimeError("group 8 failed")
        time.sleep(1.0)      # long beside the main thread's cancel, so that the bound holds
        return None, None

    nb.set_num_threads(2)
    try:
        with pytest.raises(RuntimeError, match="group 8"):
            list(vc._horizon_groups(simulate, np.arange(1.0, 9.0), 1))
    finally:
        nb.set_num_threads(nb.config.NUMBA_NUM_THREADS)
    # THEN the error comes out, and the groups still queued never ran
    assert started[0] == 8.0 and len(started) <= 4


def test_wilson_interval():
    # 5/10: centre 0.5, half-width 1.96 sqrt(0.025 + 0.0096) / 1.384 = 0.2634
    assert cp.wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    # 0/10: centre = half-width = 0.192 / 1.384 = 0.1388 (upper bound 0.2775, lower 0)
    assert cp.wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)


@pytest.mark.parametrize("margins", [
    1.0 - 1e-12 * np.arange(64),           # thm3.1 at 64 cases: every case holds by ~1
    np.array([-3.0, -2.5, 0.5]),           # violations
    np.zeros(5),                           # all on the threshold
])
def test_the_margin_histogram_keeps_the_threshold_on_its_axis_and_every_case_in_a_bin(margins):
    from standoff.verify.records import margin_bin_edges

    edges = margin_bin_edges(margins)
    counts, _ = np.histogram(margins, bins=edges)
    assert edges[0] <= 0.0 <= edges[-1] and edges[-1] > edges[0]
    assert counts.sum() == margins.size and 10 <= counts.size <= 60
    if margins.min() > 0.5:     # margins that all but coincide: one bar 1/60 of the axis wide
        assert counts[-1] == margins.size and edges[-1] - edges[-2] == pytest.approx(1 / 60)


def test_margins_far_from_the_threshold_keep_their_own_bins():
    # ch4.optimal at 100 cases: margins in [0.015, 0.03] s get 10 bins of their own width
    from standoff.verify.records import margin_bin_edges

    margins = np.linspace(0.015, 0.03, 100)
    edges = margin_bin_edges(margins)
    assert edges[0] == 0.0 and edges[-1] == pytest.approx(0.03)
    assert np.diff(edges) == pytest.approx(np.full(20, 0.0015))


def test_unavailable_campaign_is_reported():
    c = dataclasses.replace(vc.THM31, unavailable="needs a kernel this build lacks")
    with pytest.raises(ValueError, match="unavailable"):
        cp.run_campaign(c, runs=1, progress=False)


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
    out = vc.tracking_outputs(tk.simulate_tracking(load_scenario(scenario, sets), record=False))
    assert vc._convergence_margin(out)[0] == r.worst_margin
    assert out["final_abs_distance_error_m"][0, 0] == r.columns["final_distance_error_m"][r.worst_index]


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
    rc = main(["verify", "ch4.optimal", "region3.7", "--runs", "2", "--out", str(tmp_path)])
    assert rc == 0
    data = json.loads((tmp_path / "verification.json").read_text())
    for cid, rec in data["claims"].items():
        assert {"statement", "proven", "cases", "held", "violated", "inconclusive", "worst",
                "replay", "horizon_rule", "mutation"} <= set(rec)
        assert rec["cases"] == 2 == rec["held"] + rec["violated"] + rec["inconclusive"]
        assert rec["worst"]["outcome"] in ("held", "violated", "inconclusive")
        assert rec["worst"]["reason"].startswith(rec["worst"]["outcome"])
        assert (tmp_path / rec["histogram"]).exists()
    lo, hi = data["claims"]["region3.7"]["held_fraction_wilson95"]
    assert 0.0 <= lo <= data["claims"]["region3.7"]["held_fraction"] <= hi <= 1.0
    assert "held_fraction_wilson95" not in data["claims"]["ch4.optimal"]
    assert capsys.readouterr().out.startswith("ch4.optimal: ")
    assert main(["verify", "lem3.3", "--runs", "2"]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("verify: 1 claim, ")


@pytest.mark.parametrize("argv", [["verify", "nope"], ["verify", "--runs", "0"],
                                  ["verify", "--runs", "x"]])
def test_verify_cli_bad_input(argv, capsys):
    with pytest.raises(SystemExit) as e:
        raise SystemExit(main(argv))
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("standoff: error:")


def _verify_sources():
    return {p.stem: ast.parse(p.read_text()) for p in Path(standoff.verify.__file__).parent.glob("*.py")}


def test_verify_modules_import_no_cycle():
    # every import between verify/ modules, module-level or inside a function, forms no cycle
    trees = _verify_sources()
    graph = {m: {n.module for n in ast.walk(t) if isinstance(n, ast.ImportFrom) and n.level == 1
                 and n.module in trees} for m, t in trees.items()}
    graph = {m: deps | {a.name for n in ast.walk(trees[m]) if isinstance(n, ast.ImportFrom)
                        and n.level == 1 and n.module is None for a in n.names if a.name in trees}
             for m, deps in graph.items()}

    def reaches(a, b, seen=()):
        return any(d == b or (d not in seen and reaches(d, b, seen + (d,))) for d in graph[a])

    assert not [m for m in graph if reaches(m, m)], graph


def test_campaigns_use_no_kernel_layout():
    # no P_* column written, no M_* / S_* index read: configurations in, named results out
    tree = _verify_sources()["campaigns"]
    uses = [n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and n.attr[:2] in ("P_", "M_", "S_")]
    assert uses == []


def test_report_section_shows_the_three_counts(tmp_path):
    # GIVEN two records (one statistical) WHEN the report section is built (in its own process:
    # importing verify.report registers the section for every later `reproduce`)
    # THEN each row gives the counts, the Wilson interval where it applies, the worst case's
    # reason and replay, and a |T| in a statement does not split the markdown cell
    code = """
import pathlib, standoff.verify.report as rp
worst = {"case_index": 3, "outcome": "inconclusive", "margin": -0.5, "reason": "inconclusive: x"}
recs = {"a": {"statement": "|T| < v0", "proven": True, "cases": 4, "held": 3, "violated": 0,
              "inconclusive": 1, "worst": worst, "replay": "standoff run ch3.s1"},
        "b": {"statement": "s", "proven": False, "cases": 10, "held": 5, "violated": 5,
              "inconclusive": 0, "worst": worst, "replay": "standoff run ch3.s1",
              "held_fraction": 0.5, "held_fraction_wilson95": [0.2366, 0.7634]}}
rp.run_claims = lambda *a, **k: recs
md, body = rp.verification_section(pathlib.Path(%r), None)
print(md)
""" % str(tmp_path)
    import subprocess
    import sys

    md = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                        check=True).stdout
    rows = [line for line in md.splitlines() if line.startswith("| a ") or line.startswith("| b ")]
    assert "held 3, violated 0, inconclusive 1 of 4" in rows[0] and "\\|T\\| < v0" in rows[0]
    assert "95 % Wilson [0.237, 0.763]" in rows[1]
    assert all("inconclusive: x" in r and "`standoff run ch3.s1`" in r for r in rows)


def test_verify_with_overrides_says_its_counts_are_of_the_changed_closed_loop(tmp_path, capsys):
    # GIVEN thm3.1 flown with (3.8)'s k cut 40-fold: its mutation, which violates the envelope
    rc = main(["verify", "thm3.1", "--runs", "8", "--set", vc.SLOW_GAIN[0], "--out", str(tmp_path)])
    out = capsys.readouterr().out.splitlines()
    # THEN the violation exits 1, and the first and last lines say that the claim was checked
    # on the changed closed loop, not that the theorem failed
    assert rc == 1
    assert out[0].startswith(f"verify: every case flown with {vc.SLOW_GAIN[0]}; a claim's statement")
    assert out[-2].endswith("; proven claims whose predicate a case violated with the overrides: thm3.1")
    rec = json.loads((tmp_path / "verification.json").read_text())["claims"]["thm3.1"]
    assert rec["overrides"] == [vc.SLOW_GAIN[0]] and rec["violated"] > 0


def test_the_histogram_title_names_the_overrides():
    from standoff.verify.records import histogram_title

    # margins 0.5, 1 and -0.1, none violated: 2 held, 1 inconclusive
    columns = {"margin": np.array([0.5, 1.0, -0.1]), "violated": np.zeros(3)}
    r = cp.CampaignResult(vc.CAMPAIGNS["thm3.1"], 0, columns, 0, {}, "", 0.0)
    with_sets = dataclasses.replace(r, mutation=(vc.SLOW_GAIN[0],))
    assert histogram_title(r) == "thm3.1: 2 held, 0 violated, 1 inconclusive"
    assert histogram_title(with_sets).endswith(f"\nflown with {vc.SLOW_GAIN[0]}")
