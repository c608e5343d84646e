"""LLVM vectorizes the engine's lane loops (docs/performance.md, "SIMD across the lanes"): the
(3.8) command and the rates of a row, looped over the rows of a (component, row) block,
compile to packed double arithmetic. Compiled here without the cache (inspection needs it)."""

import re

import llvmlite.binding as llb
import numba as nb
import numpy as np
import pytest

from standoff.control.registry import heading_law
from standoff.simulation import tracking as tk
from standoff.simulation.features import Features

AVX2 = "+avx2" in llb.get_host_cpu_features().flatten()
PACKED = re.compile(r"\bv(?:mul|add|sub|div)pd\s[^\n]*%ymm")


def _lane_loop(row_function):
    """A loop over the rows of a lane block calling ``row_function``, compiled afresh."""
    if row_function == "commands":
        def loop(F, st, meas, cs, p, tables, runs, law, lp, cmd, env, out):
            for i in range(st.shape[1]):
                tk._commands(F, st, meas, cs, p, tables, runs, 0.0, law, lp, cmd, i)
    else:
        def loop(F, st, meas, cs, p, tables, runs, law, lp, cmd, env, out):
            for i in range(st.shape[1]):
                tk._rates(F, st, meas, cs, cmd, p, 0.0, env, out, i)
    return nb.njit(error_model="numpy", _nrt=False)(loop)


@pytest.mark.skipif(not AVX2, reason="the host CPU has no AVX2 (no 4-double vectors to find)")
@pytest.mark.parametrize("row_function", ["commands", "rates"])
def test_the_lane_loops_of_the_saturated_law_compile_to_packed_arithmetic(row_function):
    n = 16
    law = heading_law("saturated")
    args = (Features(["decay"]), np.zeros((tk.S_COUNT, n)), np.ones((2, n)),
            np.ones((2, n)), np.ones((tk.P_COUNT, n)), np.zeros((n, 1)),
            np.zeros(n, dtype=np.int64), law, np.full((n, 1), 0.2), np.ones((tk.C_COUNT, n)),
            np.zeros((tk.E_COUNT, n)), np.zeros((tk.S_COUNT, n)))
    loop = _lane_loop(row_function)
    loop(*args)
    asm = loop.inspect_asm(loop.signatures[0])
    assert len(PACKED.findall(asm)) >= 4, f"the {row_function} loop is not vectorized"
