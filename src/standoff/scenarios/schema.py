"""Scenario files: TOML data validated into frozen types, loaded and saved losslessly.

A scenario file is a simulation config (``TrackingConfig`` or ``SeekingScenarioConfig``) plus
metadata: ``id``, ``title``, ``description``, the thesis ``figures`` it regenerates and the
``claims`` its text makes, each with a check on a metric. Files are data only: nothing in
them is evaluated, imported or unpickled.
"""

import difflib
import math
import tomllib
from pathlib import Path
from typing import Annotated, Literal

import tomli_w
from pydantic import Field, ValidationError

from ..fileio import atomic_write_bytes
from ..simulation.config import Strict, TrackingConfig


class ScenarioError(ValueError):
    """A scenario file or override is invalid; ``str()`` is one line per problem."""


class Figure(Strict):
    """A figure the scenario regenerates: thesis number, caption, plot kind."""

    id: str                                  # thesis number, e.g. "3.5"; "x.*" for our own
    caption: str
    plot: str                                # a plot kind of standoff.report.figures.PLOTS


class Claim(Strict):
    """A claim of the thesis's text about the scenario, and the check that tests it.

    The check is ``metric op value`` or, with ``reference``, ``metric op factor * reference``
    where reference names another scenario's metric as ``"ch6.s1:level_error_rms"``.
    """

    text: str                                # the thesis's words
    source: str                              # where: section, figure
    metric: str                              # path into metrics.json, e.g. "uavs[0].settle_time_s"
    op: Literal["<", "<=", ">", ">=", "==", "!="]
    value: float | bool | str | None = None
    reference: str | None = None
    factor: Annotated[float, Field(allow_inf_nan=False)] = 1.0
    note: str = ""                           # analysis shown when the claim is not reproduced


class Meta(Strict):
    """Metadata shared by every scenario kind."""

    id: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.\-]+$")]
    title: str
    description: str = ""
    figures: list[Figure] = []
    claims: list[Claim] = []


class TrackingScenario(TrackingConfig, Meta):
    """A chapter 3-5 scenario: a ``TrackingConfig`` with its metadata."""

    kind: Literal["tracking"] = "tracking"


SCENARIO_KINDS = {"tracking": TrackingScenario}


def register_kind(name, model):
    """Make scenario kind ``name`` (the file's ``kind`` key) load into pydantic ``model``."""
    SCENARIO_KINDS[name] = model


def _loc(loc):
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part not in SCENARIO_KINDS:  # pydantic's union-tag level
            out += ("." if out else "") + str(part)
    return out or "<file>"


def _fields_at(model, loc):
    """Field names of the model at ``loc`` (for did-you-mean hints)."""
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        ann = model.model_fields.get(part)
        if ann is None:
            return []
        typ = ann.annotation
        for cand in getattr(typ, "__args__", (typ,)):
            cand = getattr(cand, "__args__", (cand,))[0] if getattr(cand, "__origin__", None) is list else cand
            if isinstance(cand, type) and hasattr(cand, "model_fields"):
                model = cand
                break
        else:
            return []
    return list(model.model_fields)


def format_errors(err, model):
    """One line per pydantic error: ``path: value is not ... (rule)``."""
    lines = []
    for e in err.errors():
        path = _loc(e["loc"])
        if e["type"] == "extra_forbidden":
            key = str(e["loc"][-1])
            hint = difflib.get_close_matches(key, _fields_at(model, e["loc"]), n=1, cutoff=0.5)
            where = _loc(e["loc"][:-1])
            lines.append(f"{where}: unknown key '{key}'" + (f" (did you mean '{hint[0]}'?)" if hint else ""))
        elif e["type"] == "missing":
            lines.append(f"{path}: required key missing")
        else:
            msg = e["msg"].removeprefix("Value error, ")
            val = e.get("input")
            shown = "" if isinstance(val, dict | list) or val is None else f"{val!r} "
            lines.append(f"{path}: {shown}{msg}".replace("Input should be", "is not"))
    return "\n".join(lines)


def validate(data, source="<data>"):
    """Validate a scenario mapping into its frozen type; raises ``ScenarioError``."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: a scenario is a TOML table, got {type(data).__name__}")
    kind = data.get("kind", "tracking")
    model = SCENARIO_KINDS.get(kind)
    if model is None:
        raise ScenarioError(f"{source}: kind: '{kind}' is not one of {sorted(SCENARIO_KINDS)}")
    try:
        return model.model_validate(data)
    except ValidationError as err:
        lines = format_errors(err, model).splitlines()
        raise ScenarioError("\n".join(f"{source}: {ln}" for ln in lines)) from None


def read_toml(path):
    """Parse a TOML file into a dict; every failure is a one-line ``ScenarioError``."""
    path = Path(path)
    if not path.exists():
        raise ScenarioError(f"{path}: no such file")
    if path.is_dir():
        raise ScenarioError(f"{path}: is a directory, expected a .toml scenario file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {err.start}); scenario files are UTF-8 TOML") from None
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read ({err.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: malformed TOML: {err}") from None


def load(path, overrides=()):
    """Load and validate a scenario file, applying ``key=value`` overrides first."""
    data = read_toml(path)
    for item in overrides:
        apply_override(data, item)
    return validate(data, source=str(path))


def dump(scenario):
    """The scenario as a plain mapping for TOML (``None`` fields omitted)."""
    return scenario.model_dump(mode="json", exclude_none=True)


def save(scenario, path):
    """Write ``scenario`` as TOML at ``path`` atomically; ``load(save(s))`` equals ``s``."""
    atomic_write_bytes(Path(path), tomli_w.dumps(dump(scenario)).encode("utf-8"))


def _parse_value(text):
    """A ``--set`` value: any TOML value (number, bool, string, array), else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_override(data, item):
    """Apply one ``dotted.key=value`` override (list items as ``uavs[1].heading``) in place."""
    if "=" not in item:
        raise ScenarioError(f"--set {item}: expected key=value, e.g. uav.max_heading_rate=0.3")
    key, text = item.split("=", 1)
    parts = []
    for part in key.strip().split("."):
        name, _, rest = part.partition("[")
        if not name:
            raise ScenarioError(f"--set {item}: empty key")
        parts.append(name)
        for idx in rest.rstrip("]").split("][") if rest else []:
            if not idx.isdigit():
                raise ScenarioError(f"--set {item}: index '{idx}' is not a whole number")
            parts.append(int(idx))
    node = data
    for here, nxt in zip(parts[:-1], parts[1:]):
        if isinstance(here, int):
            if not isinstance(node, list) or here >= len(node):
                raise ScenarioError(f"--set {item}: index {here} is out of range")
            node = node[here]
        else:
            node = node.setdefault(here, [] if isinstance(nxt, int) else {})
    last = parts[-1]
    value = _parse_value(text.strip())
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(f"--set {item}: {value} is not a finite number")
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ScenarioError(f"--set {item}: index {last} is out of range")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise ScenarioError(f"--set {item}: '{key}' does not name a table key")
