"""LLVM vectorizes the engine's lane loops (docs/performance.md, "SIMD across the lanes"): the
commands of the built-in laws and the rates of a row, looped over the rows of a (component, row)
block, compile to packed double arithmetic. Compiled here without the cache (inspection needs it)."""

import re

import llvmlite.binding as llb
import numba as nb
import numpy as np
import pytest

from standoff.simulation import tracking as tk
from standoff.simulation.conformance import PACKED_ARITHMETIC, packed_instructions
from standoff.simulation.features import Features

AVX2 = "+avx2" in llb.get_host_cpu_features().flatten()
PACKED = re.compile(PACKED_ARITHMETIC)


def _rates_loop(st, meas, cs, p, cmd, env, out, F):
    """The rates of every row of a lane block (compiled afresh below)."""
    for i in range(st.shape[1]):
        tk._rates(F, st, meas, cs, cmd, p, 0.0, env, out, i)


#: The built-in laws whose commands vectorize. bang_bang (4.4) and smoothed (4.14) call libm's
#: atan2 and acos (guidance.adversarial), whose results are chapter 4's shipped metrics: scalar.
VECTOR_LAWS = ["saturated", "npfg", "l1", "lvf", "gvf"]


EXAMPLE_LAW = "examples/custom_law.py:LAW"   # libm's asin, atan2 and hypot: docs/laws.md's first law


@pytest.fixture(scope="module")
def packed():
    """conformance.packed_instructions of the built-in laws and the example, in one process."""
    return packed_instructions(*VECTOR_LAWS, EXAMPLE_LAW)


@pytest.mark.skipif(not AVX2, reason="the host CPU has no AVX2 (no 4- or 8-double vectors to find)")
@pytest.mark.parametrize("law", VECTOR_LAWS)
def test_every_vectorizable_law_runs_packed_for_any_parameter_count(packed, law):
    # with LLVM's run-time stride versioning off: a loop vectorized only for stride 1 (a
    # (rows, K) table's row, K >= 2) would count 0
    assert packed[law] >= 4, f"the commands loop of {law} is not vectorized"


@pytest.mark.skipif(not AVX2, reason="the host CPU has no AVX2 (no 4- or 8-double vectors to find)")
def test_the_count_is_zero_for_the_example_law_of_libm_calls(packed):
    assert packed[EXAMPLE_LAW] == 0


@pytest.mark.skipif(not AVX2, reason="the host CPU has no AVX2 (no 4- or 8-double vectors to find)")
def test_the_count_is_zero_for_parameters_read_with_a_run_time_stride():
    assert packed_instructions("gvf", table="rows") == {"gvf": 0}


@pytest.mark.skipif(not AVX2, reason="the host CPU has no AVX2 (no 4- or 8-double vectors to find)")
def test_the_rates_loop_compiles_to_packed_arithmetic():
    n = 16
    loop = nb.njit(error_model="numpy", _nrt=False)(_rates_loop)
    loop(np.zeros((tk.S_COUNT, n)), np.ones((2, n)), np.ones((2, n)), np.ones((tk.P_COUNT, n)),
         np.ones((tk.C_COUNT, n)), np.zeros((tk.E_COUNT, n)), np.zeros((tk.S_COUNT, n)),
         Features(["decay"]))
    asm = loop.inspect_asm(loop.signatures[0])
    assert len(PACKED.findall(asm)) >= 4, "the rates loop is not vectorized"


def _signals_loop(F, state, meas, cs, cmd, p, tables, runs, env, half, sig, tan_half0, growth,
                  alive, m):
    """One step's signals and metrics of a block (``_record`` and ``_update_metrics``)."""
    tk._record(F, state, meas, cs, cmd, p, tables, runs, 0.0, 0.01, env, False, False, half, sig)
    tk._update_metrics(F, sig, half, p, 0.0, 0.01, True, False, tan_half0, growth, alive, m)


@pytest.mark.skipif(not AVX2, reason="the host CPU has no AVX2 (no 4- or 8-double vectors to find)")
def test_the_signal_and_metric_loops_compile_to_packed_arithmetic():
    # the distance (numerics.hypot, so a packed square root) and every metric fold of a step
    n = 16
    loop = nb.njit(error_model="numpy", _nrt=False)(_signals_loop)
    loop(Features(["decay"]), np.ones((tk.S_COUNT, n)), np.ones((2, n)), np.ones((2, n)),
         np.ones((tk.C_COUNT, n)), np.ones((tk.P_COUNT, n)), np.zeros((n, 1)),
         np.zeros(n, dtype=np.int64), np.zeros((tk.E_COUNT, n)), np.zeros(n),
         np.zeros((tk.R_COUNT, n)), np.ones(n), np.ones(n), np.ones(n, dtype=np.bool_),
         np.zeros((tk.M_COUNT, n)))
    asm = loop.inspect_asm(loop.signatures[0])
    assert re.search(r"\bvsqrtpd\s[^\n]*%[yz]mm", asm), "the distance loop is not vectorized"
    folds = re.findall(r"\bv(?:add|min|max|blendv)pd\s[^\n]*%[yz]mm", asm)
    assert len(folds) >= 20, f"the metric loops are not vectorized ({len(folds)} packed folds)"
