"""Classical fixed-step fourth-order Runge-Kutta, the one integrator of every simulator, and the
other pieces every kernel shares (non-finite stop, run seeds).

A closed loop supplies ``rhs(state, ...) -> d state/dt`` on 2-D arrays; these helpers do the
stage arithmetic in place, without allocating. They are inlined into the step loop: as five
calls a step they took 120 ns of a single run's step, against 63 inlined (1 row; 256 lanes: 6.1
against 5.9 ns a lane). Without ``components`` every entry is integrated (any layout:
seeking.py's (N, S)); with ``components`` the arrays are (S, rows), component by row
(tracking.py's blocks), and only those components are.
"""

import numba as nb
import numpy as np


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def rk4_stage(state, slope, h, out, components=None):
    """out = state + h * slope (the argument of the next RK4 stage).

    ``components`` (int array): only these rows of the (S, rows) arrays, the state components
    with non-zero rates; the others of ``out`` are left as they are (the caller keeps them
    equal to ``state``). Default: all.
    """
    if components is None:
        for i in range(state.shape[0]):
            for j in range(state.shape[1]):
                out[i, j] = state[i, j] + h * slope[i, j]
    else:
        for c in range(components.shape[0]):
            i = components[c]
            for j in range(state.shape[1]):
                out[i, j] = state[i, j] + h * slope[i, j]


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def rk4_update(state, k1, k2, k3, k4, dt, components=None):
    """state += dt/6 (k1 + 2 k2 + 2 k3 + k4), in place (only ``components`` if given, as in
    ``rk4_stage``: the other components have zero rates and stay as they are)."""
    c = dt / 6.0
    if components is None:
        for i in range(state.shape[0]):
            for j in range(state.shape[1]):
                state[i, j] += c * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])
    else:
        for m in range(components.shape[0]):
            i = components[m]
            for j in range(state.shape[1]):
                state[i, j] += c * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def all_finite(state, components=None):
    """True when every entry of ``state`` is finite (the simulators' non-finite guard; only the
    rows ``components`` of (S, rows) arrays if given, as in ``rk4_stage``: the others do not
    change): one pass without an early exit, which LLVM vectorizes (the guard runs every step)."""
    ok = True
    for c in range(state.shape[0] if components is None else components.shape[0]):
        i = c if components is None else components[c]
        for j in range(state.shape[1]):
            v = state[i, j]
            ok &= v - v == 0.0
    return ok


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def report_nonfinite(state, t, fail):
    """The non-finite stop of every kernel: ``fail`` = (t [s], first UAV whose state row holds a
    NaN or inf); returns ``RunStatus.NON_FINITE`` (1)."""
    fail[0] = t
    for i in range(state.shape[0]):
        for j in range(state.shape[1]):
            if not (state[i, j] - state[i, j] == 0.0):
                fail[1] = i
                return 1
    return 1


def run_seeds(seed, n_runs):
    """Per-run kernel seeds (n_runs,) int64 from ``SeedSequence(seed).spawn(n_runs)``: child b
    depends on (seed, b) only, so run b gets the same seed in any batch."""
    return np.array([c.generate_state(1, np.uint32)[0]
                     for c in np.random.SeedSequence(seed).spawn(n_runs)], dtype=np.int64)
