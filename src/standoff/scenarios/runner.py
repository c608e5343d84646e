"""Run a validated scenario: assumption warnings, simulation, metrics, claims."""

import warnings
from dataclasses import dataclass

from ..analysis.tracking import feasibility_warnings
from .budget import DEFAULT_BUDGET_BYTES, check_recording
from .claims import evaluate
from .metrics import COMPLETED, scenario_metrics
from .registry import load_scenario


def _simulate_tracking(scenario, record=True):
    from ..simulation.tracking import simulate_tracking   # compiled kernel: loaded when run

    return simulate_tracking(scenario, record=record)


_RUNNERS = {"tracking": _simulate_tracking}
_WARNING_CHECKS = []


class AssumptionWarning(UserWarning):
    """A law is run outside the region where the thesis proves it."""


def register_runner(kind, simulate, check=None):
    """Register ``simulate(scenario) -> SimulationResult`` for a scenario kind, and optionally
    ``check(scenario) -> list[str]`` naming violated assumptions."""
    _RUNNERS[kind] = simulate
    if check is not None:
        _WARNING_CHECKS.append((kind, check))


def tracking_assumptions(sc):
    """Violated assumptions of a tracking scenario (chapter 3: |T| < v0, (3.7))."""
    tx, ty = sc.world.moving_target_velocity
    speed = (tx * tx + ty * ty) ** 0.5
    law_speed = 0.0 if sc.estimation.mode == "zero" else speed
    thesis = sc.control.law.name == "saturated"
    out = []
    if thesis:
        out += feasibility_warnings(sc.uav.max_heading_rate, sc.uav.airspeed, law_speed,
                                    sc.guidance.standoff_radius)
    if speed >= sc.uav.airspeed and not (thesis and law_speed == speed):
        out.append(f"|T| = |target - wind| = {speed:.4g} m/s >= v0 = {sc.uav.airspeed:.4g} m/s "
                   "(§2.2: excess wind or a fast target; no law can hold the orbit)")
    return out


_WARNING_CHECKS.append(("tracking", tracking_assumptions))


def assumption_warnings(scenario):
    """Messages naming every violated assumption of the scenario's laws."""
    return [msg for kind, check in _WARNING_CHECKS if kind == scenario.kind for msg in check(scenario)]


@dataclass(frozen=True)
class ScenarioRun:
    """A scenario, its simulation result, metrics and claim results."""

    scenario: object
    result: object
    metrics: dict
    warnings: list

    @property
    def failed(self):
        """True when the run stopped on the non-finite guard or simulated no step."""
        return self.metrics["status"] != COMPLETED

    @property
    def failure(self):
        """``metrics.run_failure`` of the run (which run, UAV, when, state), or None."""
        return self.metrics.get("failure")


def run(scenario, record=True, recording_budget=DEFAULT_BUDGET_BYTES):
    """Simulate ``scenario`` (warning, naming them, about violated assumptions; it still runs).

    With ``record``, the recording's size is checked against ``recording_budget`` [bytes]
    first (``budget.check_recording``: a ``ScenarioError`` before anything is allocated).
    """
    if record:
        check_recording(scenario, recording_budget)
    msgs = assumption_warnings(scenario)
    for msg in msgs:
        warnings.warn(f"{scenario.id}: {msg}", AssumptionWarning, stacklevel=2)
    result = _RUNNERS[scenario.kind](scenario, record=record)
    return ScenarioRun(scenario, result, scenario_metrics(scenario, result), msgs)


def claims(scenario_run, others=None):
    """Evaluate the scenario's claims on its metrics."""
    return evaluate(scenario_run.scenario, scenario_run.metrics, others)


def referenced(scenario):
    """Ids of the scenarios whose metrics a claim of ``scenario`` compares with (``reference``)."""
    return sorted({c.reference.partition(":")[0] for c in scenario.claims if c.reference})


def reference_metrics(scenario):
    """id -> metrics of each shipped scenario a claim of ``scenario`` compares with, each run as
    ``standoff reproduce`` runs it (recorded, its own assumption warnings not repeated)."""
    out = {}
    for sid in referenced(scenario):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AssumptionWarning)
            out[sid] = run(load_scenario(sid)).metrics
    return out
