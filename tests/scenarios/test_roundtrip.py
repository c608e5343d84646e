"""Scenario files are data, saved losslessly: ``save(load(f))`` has the content of ``f``.

Parametrised over every shipped scenario found at collection time (ch3 ... ch6 as they land).
"""

import ast
import tomllib
from pathlib import Path

import pytest

from standoff.scenarios import schema
from standoff.scenarios.registry import DATA
from standoff.scenarios.schema import ScenarioError, load, save

FILES = sorted(DATA.rglob("*.toml"))


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(DATA)) for p in FILES])
def test_save_load_round_trip(tmp_path, path):
    # GIVEN a shipped file, WHEN loaded and saved, THEN the saved TOML parses to the same
    # mapping as the original (same keys, same values: defaults are not added), and loading
    # it again gives an equal frozen scenario.
    scenario = load(path)
    out = tmp_path / path.name
    save(scenario, out)
    assert tomllib.loads(out.read_text("utf-8")) == tomllib.loads(path.read_text("utf-8"))
    assert load(out) == scenario


def test_round_trip_after_override(tmp_path):
    path = DATA / "ch3" / "s1.toml"
    scenario = load(path, ["uav.max_heading_rate=0.3", "uavs[0].heading=0"])
    save(scenario, tmp_path / "o.toml")
    again = load(tmp_path / "o.toml")
    assert again == scenario and again.uav.max_heading_rate == 0.3 and again.uavs[0].heading == 0.0


def test_save_is_atomic_on_failure(tmp_path, monkeypatch):
    # GIVEN an existing file, WHEN serialisation fails half-way, THEN the old file is intact
    # and no temporary file is left.
    path = DATA / "ch3" / "s1.toml"
    out = tmp_path / "s.toml"
    out.write_text("old")
    monkeypatch.setattr(schema.tomli_w, "dumps", lambda d: (_ for _ in ()).throw(OSError("disk")))
    with pytest.raises(OSError):
        save(load(path), out)
    assert out.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["s.toml"]


def test_schema_module_executes_nothing_from_files():
    # Scenario files are data only: the loader uses tomllib and pydantic; no eval, exec,
    # pickle, import or yaml anywhere in the scenarios layer.
    src = Path(schema.__file__).parent
    for f in src.glob("*.py"):
        tree = ast.parse(f.read_text())
        names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
        attrs = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
        mods = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)
                for a in (n.names if isinstance(n, ast.Import) else [ast.alias(n.module or "")])}
        assert not names & {"eval", "exec", "__import__", "compile"}, f
        assert not attrs & {"import_module", "loads_pickle"}, f
        assert not mods & {"pickle", "marshal", "yaml", "importlib", "dill", "shelve"}, f


def test_file_cannot_smuggle_code(tmp_path):
    # A string that looks like code stays a string, and a key that looks like a dunder is an
    # unknown key.
    text = (DATA / "ch3" / "s1.toml").read_text()
    text = text.replace('title = "', 'title = "__import__(\'os\').system(\'touch pwned\') ', 1)
    (tmp_path / "s.toml").write_text(text + '\n__class__ = "x"\n')
    with pytest.raises(ScenarioError, match="unknown key '__class__'"):
        load(tmp_path / "s.toml")
    assert not (tmp_path / "pwned").exists()


@pytest.mark.parametrize("bad", ["../../x", "/etc/x", ".hidden", "a/b", "a\\b", "", "x" * 65])
def test_figure_id_cannot_leave_out(bad):
    # A figure id names an output file: anything that could leave --out is refused by the
    # Figure model, before any path is built.
    from pydantic import ValidationError

    with pytest.raises(ValidationError):
        schema.Figure(id=bad, caption="c", plot="distance")


def test_inside_refuses_escaping_names(tmp_path):
    from standoff.fileio import OutputError, inside

    assert inside(tmp_path, "fig3_5.png") == (tmp_path / "fig3_5.png").resolve()
    for bad in ["../x", "/etc/passwd", "a/../../x"]:
        with pytest.raises(OutputError, match="leaves the output directory"):
            inside(tmp_path, bad)
