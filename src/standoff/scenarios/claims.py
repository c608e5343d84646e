"""Evaluate a scenario's claims (data in its file) against measured metrics."""

import operator
from dataclasses import dataclass

from .metrics import metric_at

_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
        "==": operator.eq, "!=": operator.ne}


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
        """'pass' or 'not reproduced'."""
        return "pass" if self.holds else "not reproduced"


def evaluate(scenario, metrics, others=None):
    """ClaimResults for every claim of ``scenario``; ``others`` maps id -> metrics of other
    scenarios (for claims with a ``reference``)."""
    out = []
    for c in scenario.claims:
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
