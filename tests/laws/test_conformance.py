"""Every registered heading law, and the example user law, passes the conformance checks; a
deliberately broken law fails them."""

import math
from pathlib import Path

import numba as nb
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from standoff.control.law import COMMAND_SIGNATURE, HeadingLaw, Observation
from standoff.control.registry import HEADING_LAWS, heading_law
from standoff.scenarios.registry import load_scenario
from standoff.simulation.conformance import (check_law, closed_loop_problems, observation_samples,
                                             pointwise_problems)

EXAMPLE = str(Path(__file__).resolve().parents[2] / "examples" / "custom_law.py") + ":LAW"
LAWS = sorted(HEADING_LAWS) + [EXAMPLE]


@pytest.mark.parametrize("spec", LAWS)
def test_every_law_conforms(spec):
    assert check_law(spec, load_scenario("ch3.s1")) == []


_real = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@pytest.mark.parametrize("spec", LAWS)
@given(x=_real, y=_real, psi=st.floats(-20.0, 20.0), v=st.floats(0.5, 100.0),
       tx=st.floats(-300.0, 300.0), ty=st.floats(-300.0, 300.0), rd=st.floats(1.0, 1e4),
       w=st.floats(1e-3, 5.0))
def test_finite_everywhere(spec, x, y, psi, v, tx, ty, rd, w):
    # hypothesis over the whole domain, |T| >= v (excess wind) included
    law = heading_law(spec)
    u = law.command(Observation(x, y, psi, math.cos(psi), math.sin(psi), v, tx, ty, 0.0, rd, w,
                                0.5 * rd), law.params().row())
    assert math.isfinite(u)


@nb.njit(COMMAND_SIGNATURE)
def _nan_at_the_target(obs, prm):
    # the thesis's law would be fine here; this one divides by r without a guard
    return obs.standoff_radius / math.hypot(obs.x_r, obs.y_r) - 1.0 if obs.x_r != 0.0 else math.nan


BROKEN = HeadingLaw(name="broken", command=_nan_at_the_target, orbit=True)


def test_a_broken_law_fails_conformance():
    # GIVEN a law that returns NaN at r = 0 THEN the pointwise check names it
    problems = pointwise_problems(BROKEN, observation_samples(n=50))
    assert any(p.startswith("finite:") for p in problems), problems


def test_a_law_off_its_orbit_fails_the_orbit_check(monkeypatch):
    # GIVEN a law that ignores the orbit's turn rate (u = 0: straight flight) declared as an
    # orbit law THEN the orbit check fails (a straight line leaves r_d at once)
    @nb.njit(COMMAND_SIGNATURE)
    def straight(obs, prm):
        return 0.0

    monkeypatch.setitem(HEADING_LAWS, "straight", HeadingLaw(name="straight", command=straight))
    problems = closed_loop_problems("straight", load_scenario("ch3.s1"))
    assert any(p.startswith("orbit:") for p in problems), problems


def test_compile_gives_the_overload_a_call_from_python_uses():
    # GIVEN a command without a signature in its decorator, as the built-in laws' are
    @nb.njit
    def scaled(obs, prm):
        return prm[0] * obs.x_r

    law = HeadingLaw(name="scaled", command=scaled)
    assert scaled.signatures == []
    law.compile()
    # THEN a call from Python with an Observation and a row runs it, compiling nothing more
    assert scaled(Observation(*([3.0] * 12)), np.array([2.0])) == 6.0
    assert scaled.signatures == [COMMAND_SIGNATURE.args]


def test_compile_is_a_no_op_for_a_command_compiled_with_its_signature():
    law = HeadingLaw(name="nan_somewhere", command=_nan_at_the_target)
    law.compile()
    assert _nan_at_the_target.signatures == [COMMAND_SIGNATURE.args]
