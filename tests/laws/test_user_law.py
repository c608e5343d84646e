"""A user's law from outside the package: docs/laws.md's tutorial is examples/custom_law.py and it
flies from any working directory through run and mc; law files that do not fit are one line."""

import json
import math
import shutil
from pathlib import Path

import pytest

from standoff.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "custom_law.py"


def test_tutorial_shows_the_example_file():
    doc = (ROOT / "docs" / "laws.md").read_text()
    block = doc.split("```python\n", 1)[1].split("```", 1)[0]
    source = EXAMPLE.read_text()
    assert block == source[source.index("import math"):]


def test_copied_law_flies_from_another_directory(tmp_path, monkeypatch, capsys):
    # GIVEN the example copied to a folder outside the repository, run from a third folder
    law_dir = tmp_path / "x"
    law_dir.mkdir()
    shutil.copy(EXAMPLE, law_dir)
    monkeypatch.chdir(tmp_path)
    code = main(["run", "ch3.s1", "--set", f'control.heading_law="{law_dir / "custom_law.py"}:LAW"',
                 "--set", "duration=120.0", "--no-plots", "--out", str(tmp_path / "out")])
    assert code == 0
    m = json.loads((tmp_path / "out" / "metrics.json").read_text())["uavs"][0]
    # THEN it converges near the orbit: within 5 % of r_d = 400 m over the last 20 % (the law
    # has no T feed-forward, so an offset of a few metres remains against the moving target)
    assert m["final_distance_error_m"] < 0.05 * 400.0
    assert math.isfinite(m["control_effort_rad2_s"])
    # AND ch3.s1's claims, written for (3.8), are checked on this run, not "reproduced": the
    # overrides named, the 0.5 m claim as the metric says, (3.8)'s Lemma 3.3 ratio not measurable
    out = capsys.readouterr().out
    assert "claims of ch3.s1 as written, checked on this run with control.heading_law=" in out
    assert "[pass]" not in out and "[not reproduced]" not in out
    converged = next(line for line in out.splitlines() if "final_distance_error_m < 0.5" in line)
    assert converged.startswith("  [holds]" if m["final_distance_error_m"] < 0.5 else "  [does not hold]")
    assert "[not measurable] the actual convergence rate" in out


def test_user_law_in_mc(tmp_path, capsys):
    starts = tmp_path / "starts.csv"
    starts.write_text("x,y,psi\n10.0,0.0,1.57\n900.0,-300.0,0.0\n")
    code = main(["mc", "ch3.s1", "--initial", str(starts), "--out", str(tmp_path / "mc"),
                 "--set", f'control.heading_law="{EXAMPLE}:LAW"', "--set", "duration=60.0"])
    assert code == 0
    rows = (tmp_path / "mc" / "runs.csv").read_text().splitlines()
    assert len(rows) == 3 and all("completed" in r for r in rows[1:])


BAD_FILES = {
    "raises.py": ("raise RuntimeError('boom')\n", "importing"),
    "empty.py": ("X = 1\n", "defines no 'LAW'"),
    "wrong.py": ("LAW = 3\n", "not a standoff HeadingLaw"),
    "shape.py": ("import numba as nb\nfrom standoff.control.law import HeadingLaw\n"
                 "@nb.njit\ndef f(obs, prm):\n    return (1.0, 2.0)\n"
                 "LAW = HeadingLaw(name='shape', command=f)\n", "does not fit the interface"),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_law_file_is_one_line(tmp_path, capsys, name):
    text, words = BAD_FILES[name]
    (tmp_path / name).write_text(text)
    code = main(["check", "ch3.s1", "--set", f'control.heading_law="{tmp_path / name}:LAW"'])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and words in err[0], err
    assert "Traceback" not in err[0]
