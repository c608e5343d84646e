"""``standoff mc``: batch-size independence, a NaN run reported while the others finish,
SIGINT leaves only complete files and ``--resume`` completes with identical results, input
validation with one line per problem."""

import csv
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from _signals import default_sigint

from standoff.cli import main
from standoff.report.montecarlo import run_campaign
from standoff.scenarios.registry import load_scenario

# ch3.s2 has position noise and a random velocity uncertainty: every run draws from its seed,
# so a seed attached to the wrong run would change its numbers.
SHORT = ["duration=20.0"]


def _initial(path, n, nan_row=None, seed=3):
    rng = np.random.default_rng(seed)
    lines = ["x,y,psi"]
    for k in range(n):
        x, y = (float(v) for v in rng.uniform(-900.0, 900.0, 2))
        psi = float(rng.uniform(-np.pi, np.pi))
        lines.append(("nan" if k == nan_row else repr(x)) + f",{y!r},{psi!r}")
    path.write_text("\n".join(lines) + "\n")
    return path


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _leftovers(folder):
    return [p for p in folder.rglob("*") if p.name.startswith(".tmp-")]


def test_results_do_not_depend_on_batch_size(tmp_path):
    # GIVEN 7 noisy runs, WHEN run in batches of 7, 3 and 1, THEN runs.csv is byte-identical.
    sc = load_scenario("ch3.s2", SHORT)
    init = _initial(tmp_path / "init.csv", 7)
    texts = []
    for bs in (7, 3, 1):
        out = tmp_path / f"bs{bs}"
        path, n, n_fail = run_campaign(sc, init, out, batch_size=bs, log=lambda m: None)
        assert (n, n_fail) == (7, 0)
        assert len(list((out / "parts").glob("batch_*.csv"))) == -(-7 // bs)
        texts.append(path.read_bytes())
    assert texts[0] == texts[1] == texts[2]
    rows = _rows(tmp_path / "bs7" / "runs.csv")
    # and the runs differ from one another (the seeds and starts are really per run)
    assert len({r["uavs[0].min_distance_m"] for r in rows}) == 7


def test_nan_initial_state_is_reported_and_the_others_finish(tmp_path, capsys):
    # GIVEN 6 runs, run 2 starting at x = nan, WHEN the campaign runs, THEN run 2's row says
    # "non-finite state" at t = dt for UAV 0, and the 5 others completed with finite metrics
    # equal to those of the same runs without the bad row in their batch.
    init = _initial(tmp_path / "init.csv", 6, nan_row=2)
    code = main(["mc", "ch3.s2", "--initial", str(init), "--out", str(tmp_path / "o"),
                 "--batch-size", "4"] + sum((["--set", s] for s in SHORT), []))
    err = capsys.readouterr().err
    assert code == 3                                      # EXIT_RUN_FAILED: a run failed
    rows = _rows(tmp_path / "o" / "runs.csv")
    assert [r["status"] for r in rows] == ["completed"] * 2 + ["non-finite state"] + ["completed"] * 3
    bad = rows[2]
    assert float(bad["fail_time_s"]) == pytest.approx(0.01) and bad["fail_uav"] == "0"
    assert bad["uavs[0].min_distance_m"] == ""            # no metrics claimed for a failed run
    assert "run 2: non-finite state at t = 0.01 s, UAV 0" in err
    for r in rows[:2] + rows[3:]:
        assert np.isfinite(float(r["uavs[0].final_distance_error_m"]))
    clean = _initial(tmp_path / "clean.csv", 6)           # same draws, without the nan
    run_campaign(load_scenario("ch3.s2", SHORT), clean, tmp_path / "c", batch_size=6,
                 log=lambda m: None)
    ref = _rows(tmp_path / "c" / "runs.csv")
    for k in (0, 1, 3, 4, 5):
        assert rows[k] == ref[k]


def test_multi_uav_campaign_and_nonfinite_uav_named(tmp_path):
    # GIVEN a 3-UAV ch5 scenario and 2 runs (rows grouped by 'run'), run 1's third UAV at
    # y = inf, THEN run 0 completes with metrics for uavs[0..2] and run 1 fails naming UAV 2.
    sc = load_scenario("ch5.s1", ["duration=5.0"])
    assert sc.uav_count == 3
    lines = ["run,x,y,psi"]
    for run in (0, 1):
        for i in range(3):
            th = -2.0 * np.pi * i / 3.0
            y = "inf" if (run, i) == (1, 2) else repr(float(500.0 * np.sin(th)))
            lines.append(f"{run},{float(500.0 * np.cos(th))!r},{y},1.0")
    (tmp_path / "init.csv").write_text("\n".join(lines) + "\n")
    path, n, n_fail = run_campaign(sc, tmp_path / "init.csv", tmp_path / "o", batch_size=5,
                                   log=lambda m: None)
    rows = _rows(path)
    assert (n, n_fail) == (2, 1)
    assert rows[0]["status"] == "completed" and rows[0]["uavs[2].min_distance_m"] != ""
    assert rows[1]["status"] == "non-finite state" and rows[1]["fail_uav"] == "2"


# 150 000 steps a batch (~50 ms): the 40 batches must outlast the poll below by far
CAMPAIGN = ["ch3.s2", "--batch-size", "1", "--set", "duration=1500.0"]
N_SIGINT = 40


def test_sigint_leaves_complete_parts_and_resume_matches(tmp_path):
    # GIVEN a 40-batch campaign in a subprocess, WHEN SIGINT arrives after a few batches,
    # THEN it exits 130 leaving only complete part files (no .tmp-*, no runs.csv);
    # WHEN resumed, THEN runs.csv equals that of an uninterrupted campaign (other batch size).
    init = _initial(tmp_path / "init.csv", N_SIGINT)
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "standoff.cli", "mc", CAMPAIGN[0], "--initial", str(init),
           "--out", str(out), *CAMPAIGN[1:]]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list((out / "parts").glob("batch_*.csv"))) >= 3:
            break
        time.sleep(0.01)
    if proc.poll() is not None:
        _, err = proc.communicate()
        pytest.fail(f"the campaign ended (exit {proc.returncode}) before it could be "
                    f"interrupted: {err[-2000:]}")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    parts = sorted((out / "parts").glob("batch_*.csv"))
    assert 3 <= len(parts) < N_SIGINT
    assert _leftovers(out) == [] and not (out / "runs.csv").exists()
    for p in parts:                                    # every part present is complete
        assert len(p.read_text().splitlines()) == 2
    mtimes = {p.name: p.stat().st_mtime_ns for p in parts}
    # resume in-process (same arguments + --resume)
    code = main(["mc", CAMPAIGN[0], "--initial", str(init), "--out", str(out), *CAMPAIGN[1:],
                 "--resume"])
    assert code == 0
    assert {p.name: p.stat().st_mtime_ns for p in parts} == mtimes   # finished batches skipped
    assert len(list((out / "parts").glob("batch_*.csv"))) == N_SIGINT
    ref = tmp_path / "ref"
    run_campaign(load_scenario("ch3.s2", ["duration=1500.0"]), init, ref, batch_size=16,
                 log=lambda m: None)
    assert (out / "runs.csv").read_bytes() == (ref / "runs.csv").read_bytes()
    assert _leftovers(out) == []


def test_resume_refuses_another_campaign(tmp_path, capsys):
    init = _initial(tmp_path / "init.csv", 3)
    base = ["mc", "ch3.s2", "--initial", str(init), "--out", str(tmp_path / "o"), "--set",
            "duration=2.0"]
    assert main(base) == 0
    capsys.readouterr()
    assert main(base + ["--set", "uav.max_heading_rate=0.3", "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another campaign" in err and "scenario_sha256" in err
    assert main(base) == 2                                    # non-empty, no --force/--resume
    assert "not empty" in capsys.readouterr().err
    assert main(base + ["--force"]) == 0
    assert main(["mc", "ch3.s2", "--initial", str(init), "--out", str(tmp_path / "new"),
                 "--resume"]) == 2
    assert "nothing to resume" in capsys.readouterr().err


BAD_CSV = [
    ("missing-column", "x,y\n1,2\n", ["missing column 'psi'"]),
    ("unknown-column", "x,y,psi,z\n1,2,3,4\n", ["unknown column 'z'"]),
    ("not-a-number", "x,y,psi\n1,2,3\n1,abc,3\n", ["row 3, column y: 'abc' is not a number"]),
    ("short-row", "x,y,psi\n1,2\n", ["row 2: 2 fields, the header has 3"]),
    ("empty", "", ["empty"]),
    ("header-only", "x,y,psi\n", ["no data rows"]),
    ("duplicate-column", "x,y,psi,x\n1,2,3,4\n", ["column 'x' appears twice"]),
    ("bad-run-id", "run,x,y,psi\n-1,1,2,3\n", ["row 2, column run: '-1'"]),
]


@pytest.mark.parametrize("case, text, needles", BAD_CSV, ids=[c[0] for c in BAD_CSV])
def test_bad_initial_csv(tmp_path, capsys, case, text, needles):
    (tmp_path / "i.csv").write_text(text)
    code = main(["mc", "ch3.s1", "--initial", str(tmp_path / "i.csv"), "--out",
                 str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert len(err.splitlines()) == 1 and err.startswith("standoff: error: ")
    for n in needles:
        assert n in err
    assert not (tmp_path / "o").exists()


def test_multi_uav_csv_needs_run_and_n_rows(tmp_path, capsys):
    (tmp_path / "a.csv").write_text("x,y,psi\n1,2,3\n")
    assert main(["mc", "ch5.s1", "--initial", str(tmp_path / "a.csv"), "--out",
                 str(tmp_path / "o")]) == 2
    assert "missing column 'run'" in capsys.readouterr().err
    (tmp_path / "b.csv").write_text("run,x,y,psi\n0,1,2,3\n0,1,2,3\n1,1,2,3\n1,1,2,3\n1,1,2,3\n")
    assert main(["mc", "ch5.s1", "--initial", str(tmp_path / "b.csv"), "--out",
                 str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (f"standoff: error: {tmp_path / 'b.csv'}: run 0: 2 row(s), the scenario "
                           "has 3 UAV(s)")


def test_missing_initial_file_and_bad_batch_size(tmp_path, capsys):
    assert main(["mc", "ch3.s1", "--initial", str(tmp_path / "no.csv"), "--out",
                 str(tmp_path / "o")]) == 2
    assert "no such file" in capsys.readouterr().err
    _initial(tmp_path / "i.csv", 2)
    assert main(["mc", "ch3.s1", "--initial", str(tmp_path / "i.csv"), "--out",
                 str(tmp_path / "o"), "--batch-size", "0"]) == 2
    assert "--batch-size: 0 is not >= 1" in capsys.readouterr().err
    assert not os.path.exists(tmp_path / "o")


def test_batch_seeds_equal_the_run_seeds():
    # mc computes each batch's seeds alone (memory); they are the simulator's run_seeds exactly.
    from standoff.report.montecarlo import batch_seeds
    from standoff.simulation.tracking import run_seeds

    assert np.array_equal(batch_seeds(7, 3, 11), run_seeds(7, 11)[3:11])
    assert np.array_equal(batch_seeds(0, 0, 5), run_seeds(0, 5))
