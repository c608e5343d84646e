"""``standoff bench --lattice``'s text: a row per peer with its ratio to the C reference."""

import json
import os
import shutil

import pytest

import standoff.bench.lattice as lattice
from standoff.bench.lattice import lattice_table
from standoff.cli import main


def _out(c_reference=True, previous=False):
    """A bench_lattice result with round numbers: C 2e6 steps/s, the kernel 4e6 and 1e7 on 1
    and 2 threads, the whole process 6e6 (3e7 steps each)."""
    def row(rate, **kw):
        return {"steps_per_s": rate, "seconds": 3e7 / rate, "mean_tail_error_m": 1.5, **kw}

    out = {"workload": "lattice, 1000 ch3.s1 runs x 30000 steps", "rounds": 3,
           "c_reference": row(2e6) if c_reference else None,
           "kernel": [row(4e6, threads=1), row(1e7, threads=2)], "whole_process": row(6e6),
           "start_up": {"steps_per_s": 1e3, "seconds": 1.0},
           "whole_process_less_start_up_steps_per_s": 7.5e6,
           "numpy_rk4_steps_per_s": 1e5, "load_average": (0.5, 1.0, 1.25)}
    if c_reference:
        out["tail_error_relative_difference"] = 2e-12
    if previous:
        out["previous"] = {"kernel": [row(2e6, threads=1), row(4e6, threads=2)],
                           "whole_process": row(3e6), "start_up": {"seconds": 2.0},
                           "whole_process_less_start_up_steps_per_s": 3.75e6,
                           "commit": "0123456789abcdef0123"}
        out["kernel_over_previous"], out["whole_process_over_previous"] = [2.0, 2.5], 2.0
    return out


def _row(lines, label):
    return next(ln for ln in lines if ln.strip().startswith(label)).split()


def test_each_peer_is_a_row_with_its_ratio_to_the_c_reference():
    lines = lattice_table(_out())
    assert "fastest of 3 round(s)" in lines[0] and "load average 0.50 1.00 1.25" in lines[0]
    # steps/s, seconds (3e7 steps at that rate), x C (rate / 2e6), mean tail error
    assert _row(lines, "C reference")[-4:] == ["2e+06", "15.000", "1.00", "1.5"]
    assert _row(lines, "kernel, 1 thread")[-4:] == ["4e+06", "7.500", "2.00", "1.5"]
    assert _row(lines, "kernel, 2 threads")[-4:] == ["1e+07", "3.000", "5.00", "1.5"]
    assert _row(lines, "standoff mc")[-4:] == ["6e+06", "5.000", "3.00", "1.5"]
    assert _row(lines, "NumPy RK4")[-4:] == ["1e+05", "-", "0.05", "-"]
    assert "  kernel scaling, 2 threads over 1: 2.50x" in lines           # 1e7 / 4e6
    assert ("  start-up, standoff mc of one step: 1.000 s; the whole process less it: "
            "7.5e+06 steps/s") in lines
    assert lines[-1].endswith("C reference: 2e-12 relative")


def test_another_commit_has_its_own_rows_and_the_ratios_to_it():
    lines = lattice_table(_out(previous=True))
    assert _row(lines, "0123456789ab kernel, 2 threads")[-4:] == ["4e+06", "7.500", "2.00", "1.5"]
    assert _row(lines, "0123456789ab standoff mc")[-4:] == ["3e+06", "10.000", "1.50", "1.5"]
    assert lines[-1] == ("  this tree over 0123456789ab: kernel 2.000, 2.500 (1, 2 threads), "
                         "whole process 2.000")
    assert ("  0123456789ab start-up, standoff mc of one step: 2.000 s; the whole process less "
            "it: 3.75e+06 steps/s") in lines


def test_the_rate_less_the_start_up_counts_the_steps_after_the_one_step():
    # 1 000 runs x 30 000 steps in 5 s, one step of them in 1 s: 29 999 000 steps in 4 s
    side = {"whole_process": {"seconds": 5.0}, "start_up": {"steps_per_s": 1e3, "seconds": 1.0}}
    rows = lattice._start_up_rows(side, 1000, 30000)
    assert rows["start_up"] is side["start_up"]
    assert rows["whole_process_less_start_up_steps_per_s"] == 1000 * 29999 / 4.0


def test_without_a_c_compiler_the_ratios_are_left_out_and_it_says_so():
    lines = lattice_table(_out(c_reference=False))
    assert not any(ln.strip().startswith("C reference") for ln in lines)
    assert _row(lines, "kernel, 2 threads")[-4:] == ["1e+07", "3.000", "-", "1.5"]
    assert lines[-1].startswith("  no C compiler")


def test_the_command_prints_the_table_or_with_json_the_figures(monkeypatch, capsys):
    monkeypatch.setattr(lattice, "bench_lattice", lambda against=None, rounds=None: _out())
    assert main(["bench", "--lattice"]) == 0
    assert capsys.readouterr().out.splitlines() == lattice_table(_out())
    assert main(["bench", "--lattice", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["kernel"][1]["steps_per_s"] == 1e7


@pytest.mark.skipif(shutil.which(os.environ.get("CC", "cc")) is None, reason="no C compiler")
def test_a_small_lattice_agrees_with_the_c_reference():
    out = lattice.bench_lattice(n_runs=8, numpy_runs=1)
    # the C reference (libm, scalar) and the engine: the agreement, with room to spare
    assert out["tail_error_relative_difference"] < 1e-8
    # the same runs in a batch of 8 and in the command's batch: the same bits
    assert {k["mean_tail_error_m"] for k in out["kernel"]} == {
        out["whole_process"]["mean_tail_error_m"]}
