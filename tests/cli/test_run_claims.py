"""``standoff run``'s claim lines: a claim that compares with another scenario runs that one
too, and a run with ``--set`` says its claims are checked on a scenario they were not written for."""

import json

from standoff.cli import main


def test_a_claim_against_another_scenario_runs_it(tmp_path, capsys):
    # GIVEN ch3.s3a, whose claim compares its error with 10 x ch3.s3b's
    assert main(["run", "ch3.s3b", "--no-plots", "--out", str(tmp_path / "b")]) == 0
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())["uavs"][0]["final_distance_error_m"]
    capsys.readouterr()
    # WHEN it runs alone
    assert main(["run", "ch3.s3a", "--no-plots", "--out", str(tmp_path / "a")]) == 0
    a = json.loads((tmp_path / "a" / "metrics.json").read_text())["uavs"][0]["final_distance_error_m"]
    # THEN ch3.s3b runs too, and the claim is checked against its own run's metric, as the
    # thesis states it (s3a's error far above s3b's); before, it printed "not reproduced"
    captured = capsys.readouterr()
    assert "running ch3.s3b too, as shipped: a claim of ch3.s3a compares with it" in captured.err
    line = next(x for x in captured.out.splitlines() if "x ch3.s3b:" in x)
    assert a > 10 * b and line.startswith("  [pass]") and f"measured {a!r}" in line


def test_a_run_with_overrides_names_them_above_its_claims(tmp_path, capsys):
    assert main(["run", "ch3.s1", "--set", "duration=100.0", "--set", "control.laws.saturated.gain=0.5",
                 "--no-plots", "--out", str(tmp_path / "o")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == "  claims of ch3.s1 as written, checked on this run with duration=100.0, control.laws.saturated.gain=0.5:"
    words = [x.split("]")[0] + "]" for x in lines[2:]]
    assert len(words) == 4 and set(words) <= {"  [holds]", "  [does not hold]", "  [not measurable]"}


def test_a_run_as_written_says_pass_or_not_reproduced(tmp_path, capsys):
    assert main(["run", "ch3.s1", "--no-plots", "--out", str(tmp_path / "p")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 5 and all(x.startswith("  [pass]") for x in lines[1:])


def test_overrides_that_leave_the_scenario_as_written_check_its_claims_as_written(tmp_path, capsys):
    # GIVEN ch3.s1's own duration (300 s) and law given with --set
    assert main(["run", "ch3.s1", "--set", "duration=300", "--set", 'control.heading_law="saturated"',
                 "--no-plots", "--out", str(tmp_path / "w")]) == 0
    captured = capsys.readouterr()
    # THEN the claims are the shipped scenario's verdicts, and a line says why
    lines = captured.out.splitlines()
    assert len(lines) == 5 and all(x.startswith("  [pass]") for x in lines[1:])
    assert ("standoff: note: duration=300, control.heading_law=\"saturated\" leaves ch3.s1 as "
            "written: its claims are checked as written") in captured.err
