"""Classical fixed-step fourth-order Runge-Kutta, the one integrator of every simulator.

A closed loop supplies ``rhs(state, ...) -> d state/dt`` on arrays of shape (N, S) (UAVs by
state components); these helpers do the stage arithmetic in place, without allocating.
"""

import numba as nb


@nb.njit(cache=True)
def rk4_stage(state, slope, h, out, columns=None):
    """out = state + h * slope (the argument of the next RK4 stage).

    ``columns`` (int array): only these state components, the ones with non-zero rates; the
    other columns of ``out`` are left as they are (the caller keeps them equal to ``state``).
    Default: all.
    """
    if columns is None:
        for i in range(state.shape[0]):
            for j in range(state.shape[1]):
                out[i, j] = state[i, j] + h * slope[i, j]
    else:
        for i in range(state.shape[0]):
            for c in range(columns.shape[0]):
                j = columns[c]
                out[i, j] = state[i, j] + h * slope[i, j]


@nb.njit(cache=True)
def rk4_update(state, k1, k2, k3, k4, dt, columns=None):
    """state += dt/6 (k1 + 2 k2 + 2 k3 + k4), in place (only ``columns`` if given, as in
    ``rk4_stage``: the other components have zero rates and stay as they are)."""
    c = dt / 6.0
    if columns is None:
        for i in range(state.shape[0]):
            for j in range(state.shape[1]):
                state[i, j] += c * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])
    else:
        for i in range(state.shape[0]):
            for m in range(columns.shape[0]):
                j = columns[m]
                state[i, j] += c * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])


@nb.njit(cache=True)
def all_finite(state):
    """True when every entry of ``state`` is finite (the simulators' non-finite guard)."""
    for i in range(state.shape[0]):
        for j in range(state.shape[1]):
            v = state[i, j]
            if not (v - v == 0.0):
                return False
    return True
