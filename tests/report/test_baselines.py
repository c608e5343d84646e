"""The report's Baselines section: its campaigns run and its words come from the measured rows."""

import csv

import pytest

import standoff.report.baselines as baselines


@pytest.fixture
def small(monkeypatch):
    # one run per law and per point: the section's wiring, not its statistics
    monkeypatch.setattr(baselines, "RUNS", 1)
    monkeypatch.setattr(baselines, "SWEEP_RUNS", 1)
    monkeypatch.setattr(baselines, "THESIS_SCENARIOS", ("ch3.s1", "ch4.s1"))
    monkeypatch.setattr(baselines, "SPEED_RATIOS", (0.0, 1.2))
    monkeypatch.setattr(baselines, "OVERRIDES", ("duration=20.0",))


# w_max below (3.7) and |T| = 1.2 v0 warn, as they should
@pytest.mark.filterwarnings("ignore::standoff.scenarios.runner.AssumptionWarning")
def test_section_has_the_three_campaigns_and_quotes_the_measured_table(small, tmp_path, capsys):
    md, page = baselines.baselines_section(tmp_path, None)
    # a line as each campaign ends: (i) 2 scenarios, (ii) 2 speed ratios and 2 w_max
    done = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("baselines: ")]
    assert [ln.split(",")[0] for ln in done] == ["baselines: ch3.s1", "baselines: ch4.s1",
                                                 "baselines: speed_0", "baselines: speed_1.2",
                                                 "baselines: wmax_0.95", "baselines: wmax_1.05"]
    for heading in ("### (i)", "### (ii)", "### (iii)", "### Where each law is best"):
        assert heading in md
    laws, missing = baselines.available_laws()
    assert laws[0] == "thesis" and set(laws) | set(missing) == set(baselines.WANTED_LAWS)
    # the closing note's numbers are those of (i)'s comparison.csv for ch3.s1
    with open(tmp_path / "baselines" / "ch3.s1" / "comparison.csv") as f:
        rows = {r["law"]: r for r in csv.DictReader(f)}
    note = md.split("Closing note", 1)[1]
    for column in ("settle_time_median_s", "final_distance_error_median_m"):
        if f"`{column}`" in note:
            assert f"({rows['thesis'][column]})" in note
    # one row per speed ratio, 'converged/runs, error m' per law: |T| = 1.2 v0 is flown too
    sweep = [ln for ln in md.splitlines() if ln.startswith("| \\|T\\|/v0 = ")]
    assert len(sweep) == 2
    assert all(ln.count("/1, ") == len(laws) for ln in sweep)
    assert (tmp_path / "baselines" / "speed_sweep.png").stat().st_size > 0
    assert "<h2>Baselines</h2>" in page and "<table>" in page
    assert '<a href="baselines/ch3.s1/compare.gif">' in page
    # the markdown's emphasis, code and lists are HTML, not literal marks
    assert "<strong>ch3.s1</strong>" in page and "<code>converged</code>" in page
    assert "**" not in page and "<li>" in page
