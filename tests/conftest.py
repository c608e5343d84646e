"""Shared fixtures: the shipped ch3 scenarios and a cache of their runs (one per process)."""

import os
from functools import cache

import pytest

from standoff.scenarios.registry import load_scenario
from standoff.scenarios.runner import run

# One compilation of the tracking engine per law (simulation/tracking.py, ``compiled_features``):
# the suite is mostly compilation. test_features.py checks the bits against the production
# compilations, which compile in only what a batch uses.
os.environ.setdefault("STANDOFF_COMPILE_ALL_PARTS", "1")


@cache
def _run(sid):
    return run(load_scenario(sid))


@pytest.fixture(scope="session")
def scenario_run():
    """scenario_run(id) -> ScenarioRun of a shipped scenario, simulated once per process."""
    return _run

from hypothesis import settings  # noqa: E402

# Kernels load from Numba's cache on first call and the CI machine is shared: no per-example
# deadline (a slow first call is not a failure of the law), the example counts stay.
settings.register_profile("standoff", deadline=None)
settings.load_profile("standoff")
