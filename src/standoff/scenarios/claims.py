"""Evaluate a scenario's claims (data in its file) against measured metrics, and check them
against the scenario kind's metric schema when the file loads."""

import difflib
import operator
import re
from dataclasses import dataclass

from .metrics import COMPLETED, Metric, metric_at, metric_schema
from .registry import shipped

_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
        "==": operator.eq, "!=": operator.ne}
#: The check of every claim of a failed run (non-finite state, no step simulated).
RUN_FAILED = "not measurable (run failed)"


@dataclass(frozen=True)
class ClaimResult:
    """A claim, its measured value, the threshold it was held to, and the verdict."""

    scenario: str
    text: str
    source: str
    check: str
    measured: object
    threshold: object
    holds: bool
    note: str

    @property
    def verdict(self):
        """'pass', 'not measurable (run failed)' or 'not reproduced'."""
        if self.holds:
            return "pass"
        return RUN_FAILED if self.check.endswith(RUN_FAILED) else "not reproduced"

    @property
    def outcome(self):
        """The verdict on a run other than the scenario as written (``--set``), which reproduces
        nothing: 'holds', 'does not hold', 'not measurable (run failed)' or 'not measurable'
        (the run has no such metric: another law's has no Lemma 3.3 ratio)."""
        if self.holds:
            return "holds"
        if self.check.endswith(RUN_FAILED):
            return RUN_FAILED
        return "not measurable" if self.measured is None else "does not hold"


def _leaf_paths(schema, prefix=""):
    """Every valid metric path of a schema (for did-you-mean hints)."""
    if isinstance(schema, dict):
        for k, v in schema.items():
            yield from _leaf_paths(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(schema, list):
        for i, v in enumerate(schema):
            yield from _leaf_paths(v, f"{prefix}[{i}]")
    else:
        yield prefix


def _path_problem(schema, path):
    """Why ``path`` names no metric leaf of ``schema`` (None if it does); the leaf's Metric."""
    try:
        leaf = metric_at(schema, path)
    except (KeyError, IndexError, TypeError):
        hint = difflib.get_close_matches(path, list(_leaf_paths(schema)), n=1, cutoff=0.6)
        return (f"'{path}' is not a metric of this scenario"
                + (f" (did you mean '{hint[0]}'?)" if hint else "")), None
    if not isinstance(leaf, Metric):
        n = len(leaf) if isinstance(leaf, list) else 0
        what = f"an array of {n} values (index it, e.g. '{path}[0]')" if isinstance(leaf, list) \
            else "a table of metrics"
        return f"'{path}' names {what}, not one metric", None
    return None, leaf


_REFERENCE = re.compile(r"[A-Za-z0-9_.\-]+:[A-Za-z_][A-Za-z0-9_.\[\]]*")


def claim_problems(scenario):
    """One line per claim whose metric path, value or reference does not fit the metric schema
    of the scenario's kind (``metrics.metric_schema``, every key a setting of this scenario may
    write): a misspelt path, a number compared with a text
    metric or the reverse, a claim with neither a value nor a reference, a reference to no
    shipped scenario."""
    schema = metric_schema(scenario, every=True)
    out = []
    for k, c in enumerate(scenario.claims):
        where = f"claims[{k}]"
        problem, leaf = _path_problem(schema, c.metric)
        if problem is not None:
            out.append(f"{where}.metric: {problem}")
            continue
        if c.reference is not None:
            if leaf.kind != "number":
                out.append(f"{where}.reference: '{c.metric}' is text; a reference compares numbers")
            elif c.value is not None:
                out.append(f"{where}: has both a value and a reference; give one")
            elif _REFERENCE.fullmatch(c.reference) is None:
                out.append(f"{where}.reference: {c.reference[:60]!r} is not 'scenario_id:metric_path'")
            elif c.reference.partition(":")[0] not in shipped():
                out.append(f"{where}.reference: no shipped scenario "
                           f"'{c.reference.partition(':')[0][:60]}' (see standoff list)")
        elif c.value is None:
            out.append(f"{where}: needs a value (or a reference) to compare '{c.metric}' with")
        elif leaf.kind == "number" and (isinstance(c.value, bool) or not isinstance(c.value, float)):
            out.append(f"{where}.value: {c.value!r} is not a number (metric '{c.metric}' is a number)")
        elif leaf.kind == "text" and not isinstance(c.value, str):
            out.append(f"{where}.value: {c.value!r} is not a text (metric '{c.metric}' is a text)")
        elif leaf.kind == "text" and c.op not in ("==", "!="):
            out.append(f"{where}.op: '{c.op}' does not compare texts (use == or !=)")
    return out


def evaluate(scenario, metrics, others=None):
    """ClaimResults for every claim of ``scenario``; ``others`` maps id -> metrics of other
    scenarios (for claims with a ``reference``). On a failed run (``metrics["status"]`` is not
    "completed") every claim's check is "not measurable (run failed)"."""
    failed = metrics.get("status") != COMPLETED
    out = []
    for c in scenario.claims:
        if failed:
            out.append(ClaimResult(scenario.id, c.text, c.source, f"{c.metric}: {RUN_FAILED}",
                                   None, None, False, c.note))
            continue
        try:
            measured = metric_at(metrics, c.metric)
            if c.reference is not None:
                sid, _, path = c.reference.partition(":")
                threshold = c.factor * metric_at((others or {})[sid], path)
                check = f"{c.metric} {c.op} {c.factor:g} x {c.reference}"
            else:
                threshold = c.value
                check = f"{c.metric} {c.op} {c.value}"
            holds = measured is not None and threshold is not None and bool(_OPS[c.op](measured, threshold))
        except (KeyError, IndexError, TypeError) as err:
            measured, threshold, holds = None, None, False
            check = f"{c.metric}: not measurable ({err})"
        out.append(ClaimResult(scenario.id, c.text, c.source, check, measured, threshold, holds, c.note))
    return out
