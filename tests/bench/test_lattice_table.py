"""``standoff bench --lattice``'s text: a row per peer with its ratio to the C reference."""

import json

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
           "numpy_rk4_steps_per_s": 1e5, "load_average": (0.5, 1.0, 1.25)}
    if c_reference:
        out["tail_error_relative_difference"] = 2e-12
    if previous:
        out["previous"] = {"kernel": [row(2e6, threads=1), row(4e6, threads=2)],
                           "whole_process": row(3e6), "commit": "0123456789abcdef0123"}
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
    assert lines[-1].endswith("C reference: 2e-12 relative")


def test_another_commit_has_its_own_rows_and_the_ratios_to_it():
    lines = lattice_table(_out(previous=True))
    assert _row(lines, "0123456789ab kernel, 2 threads")[-4:] == ["4e+06", "7.500", "2.00", "1.5"]
    assert _row(lines, "0123456789ab standoff mc")[-4:] == ["3e+06", "10.000", "1.50", "1.5"]
    assert lines[-1] == ("  this tree over 0123456789ab: kernel 2.000, 2.500 (1, 2 threads), "
                         "whole process 2.000")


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
