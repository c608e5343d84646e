"""The scenarios shipped with standoff (scenarios/data/**/*.toml), by id."""

from functools import cache
from pathlib import Path

from .schema import ScenarioError, load, read_toml

DATA = Path(__file__).parent / "data"


@cache
def shipped():
    """id -> path of every shipped scenario, in chapter order."""
    out = {}
    for path in sorted(DATA.rglob("*.toml")):
        sid = read_toml(path).get("id")
        if sid in out:
            raise ScenarioError(f"{path}: id '{sid}' is also used by {out[sid]}")
        out[sid] = path
    return out


def resolve(name):
    """Path of a scenario given its id (``ch3.s1``) or a file path."""
    if name in shipped():
        return shipped()[name]
    path = Path(name)
    if path.suffix == ".toml" or path.exists():
        return path
    raise ScenarioError(f"scenario '{name}': not a shipped id (see 'standoff list') nor a .toml file")


def load_scenario(name, overrides=()):
    """Load a shipped scenario by id, or a file, with ``key=value`` overrides."""
    return load(resolve(name), overrides)
