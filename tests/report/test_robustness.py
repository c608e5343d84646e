"""The report's Robustness section: its panels run and its words come from the measured rows."""

import csv

import pytest

import standoff.report.robustness as rob
from standoff.report.baselines import available_laws


@pytest.fixture
def small(monkeypatch):
    # two runs per law and case, two cases per panel: the section's wiring, not its statistics
    monkeypatch.setattr(rob, "RUNS", 2)
    monkeypatch.setattr(rob, "DURATION", 20.0)
    monkeypatch.setattr(rob, "PANELS", tuple(rob.Panel(p.name, p.title, p.cases[-2:], p.ordered)
                                             for p in rob.PANELS))


@pytest.mark.filterwarnings("ignore::standoff.scenarios.runner.AssumptionWarning")
def test_section_has_every_panel_and_quotes_its_tables(small, tmp_path, capsys):
    md, page = rob.robustness_section(tmp_path, None)
    laws, _ = available_laws()
    done = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("robustness: ")]
    assert len(done) == 2 * len(rob.PANELS)                 # a line as each case ends
    assert done[-1].startswith(f"robustness: {rob.PANELS[-1].name}, {rob.PANELS[-1].cases[-1][0]}: "
                               f"{len(laws)} laws x 2 runs, ")
    for panel in rob.PANELS:
        assert f"### {panel.title}" in md
        assert (tmp_path / "robustness" / f"{panel.name}.png").stat().st_size > 10_000
    # the closing note quotes, per law, the first turbulence level past 5 % r_d = 20 m, read
    # from that case's comparison.csv (severe is case_1 of the shortened panel)
    note = md.split("Closing note", 1)[1]
    for law in laws:
        assert f"- **{law}**: " in note
    medians = {}
    for k, level in enumerate(("moderate", "severe")):
        with open(tmp_path / "robustness" / "turbulence" / f"case_{k}" / "comparison.csv") as f:
            for r in csv.DictReader(f):
                medians.setdefault(r["law"], []).append((level, r[rob.MEDIAN]))
    for law in laws:
        line = next(ln for ln in note.splitlines() if ln.startswith(f"- **{law}**: median "))
        median_part = line.split(";")[0]
        first = next(((lv, v) for lv, v in medians[law] if float(v) > 20.0), None)
        if first is None:
            assert "none up to severe" in median_part
        else:
            assert f"at {first[0]} ({first[1]} m)" in median_part
    assert md.count("small-distance-error claim") == 2 * len(rob.PANELS)    # median and p95
    assert "<h2>Robustness</h2>" in page and "<table>" in page


def test_claim_line_reads_the_thesis_row():
    rows = lambda v: [{"law": "thesis", rob.MEDIAN: v}]     # noqa: E731
    ordered = rob.Panel("t", "t", (), ordered=True)
    line = rob.claim_line(ordered, [("none", rows(1.0)), ("light", rows(3.0)),
                                    ("moderate", rows(25.0))], 20.0)
    assert "holds up to light" in line and "stops holding at moderate (25 m)" in line
    assert "every case" in rob.claim_line(ordered, [("none", rows(1.0))], 20.0)
    assert rob.first_exceeding([("none", rows(1.0)), ("light", rows(21.0))], "thesis", 20.0) == \
        ("light", 21.0)
    assert rob.first_exceeding([("none", rows(1.0))], "thesis", 20.0) == (None, None)
    p95 = [("a", [{"law": "thesis", rob.MEDIAN: 1.0, rob.P95: 30.0}])]
    assert rob.first_exceeding(p95, "thesis", 20.0, rob.P95) == ("a", 30.0)
    line = rob.claim_line(rob.Panel("t", "t", (), ordered=False), p95, 20.0, rob.P95)
    assert "95th-percentile run" in line and "does not hold in a (30 m)" in line


def test_reproduce_registers_the_section_and_skip_robustness_leaves_it_out():
    from standoff.cli import build_parser
    from standoff.report import reproduce

    assert (rob.robustness_section, "skip_robustness") in reproduce._EXTRA_SECTIONS
    parser = build_parser()
    assert parser.parse_args(["reproduce", "--skip-robustness"]).skip_robustness
    assert not parser.parse_args(["reproduce"]).skip_robustness
