"""``standoff bench``'s text: a line per integrator with figures derived from its row, and the
single run timed without ``tracemalloc``."""

import tracemalloc

import numpy as np

from standoff.bench import core


def _batch():
    """1 000 runs x 30 000 steps: ours 3 s, NumPy 300 s on all, solve_ivp 15 s on 10."""
    return {"workload": "1000 ch3 runs", "runs": 1000, "steps_per_run": 30000, "ours_s": 3.0,
            "numpy_rk4_runs": 1000, "numpy_rk4_s": 300.0, "solve_ivp_runs": 10,
            "solve_ivp_s": 15.0, "solve_ivp_extrapolated_s": 1500.0,
            "max_position_diff_ours_vs_numpy_rk4_m": 2e-9,
            "max_position_diff_ours_vs_solve_ivp_m": 4e-3,
            "peak_python_alloc_bytes": {"ours": 5e6, "numpy_rk4": 4e7}}


def _line(lines, label):
    return next(ln for ln in lines if ln.strip().startswith(label)).split()


def test_each_integrator_is_a_line_of_runs_seconds_rate_and_time_over_ours():
    lines = core.row_lines(_batch())
    assert lines[0] == "1000 ch3 runs x 30000 steps"
    # runs, seconds, steps/s (runs x 30 000 / seconds), time a run over ours' 3 ms, difference
    assert _line(lines, "standoff")[-5:] == ["1000", "3", "1e+07", "1", "-"]
    assert _line(lines, "NumPy")[-5:] == ["1000", "300", "1e+05", "100", "2e-09"]
    assert _line(lines, "solve_ivp (")[-5:] == ["10", "15", "-", "500", "0.004"]   # 1.5 s a run
    assert "  solve_ivp on all 1000 runs, extrapolated: 1500 s" in lines
    assert lines[-1] == "  peak Python allocation: standoff 5 MB, NumPy 40 MB"


def test_a_peer_not_measured_has_no_line():
    row = {k: v for k, v in _batch().items() if not k.startswith("solve_ivp")}
    assert not any("solve_ivp" in ln for ln in core.row_lines(row))


def test_campaign_and_dask_rows():
    dask = {"workload": "Dask overhead, lem3.3 x 4096", "single_s": 2.0, "dask_s": 2.5,
            "overhead": 0.25, "identical": False}
    assert core.row_lines(dask) == ["Dask overhead, lem3.3 x 4096: one process 2 s, a 2-worker "
                                    "cluster 2.5 s (overhead 25 %); columns DIFFERENT"]
    camp = {"workload": "default verification campaign", "wall_s": 100.0,
            "claims": {"lem3.3": {"cases": 256, "held": 250, "violated": 1, "inconclusive": 5,
                                  "elapsed_s": None}}}
    assert _line(core.row_lines(camp), "lem3.3") == ["lem3.3", "256", "250", "1", "5", "-"]


def test_the_single_run_is_timed_untraced_and_its_allocation_traced_once(monkeypatch):
    traced = []

    def fake_ours(sc, poses):
        traced.append(tracemalloc.is_tracing())
        return np.zeros((1, 3))

    monkeypatch.setattr(core, "run_ours", fake_ours)
    monkeypatch.setattr(core, "run_numpy_rk4", lambda p, poses: np.zeros((1, 3)))
    monkeypatch.setattr(core, "run_solve_ivp", lambda p, poses: (np.zeros((1, 3)), 7))
    sc, p = core.ch3_problem()
    row = core.bench_single(sc, p, repeats=4)
    assert traced == [False, True, False, False, False, False]    # warm-up, peak, 4 timed
    assert row["solve_ivp_nfev"] == 7 and row["max_position_diff_ours_vs_numpy_rk4_m"] == 0.0
