"""Exact discretization of linear systems driven by white noise (Gauss-Markov processes).

A continuous model x' = A x + B w, with w white of intensity q (E[w(t) w(s)] = q delta(t - s)),
sampled every dt is exactly the discrete process x[k+1] = Phi x[k] + G n[k] with n[k] ~ N(0, I),
Phi = e^{A dt} and G G^T = Q_d = int_0^dt e^{A s} B q B^T e^{A^T s} ds. The matrices are computed
once in Python at setup (`exact_discretization`, Van Loan 1978); the compiled step
(`linear_gaussian_step`, and `linear_gaussian_step3` on the scalars of a 3-state process) only
multiplies. The Dryden forming filters (models/turbulence.py) and the Singer target
(models/target_motion.py) use both.
"""

import numba as nb
import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov


def exact_discretization(a, b, intensity, dt):
    """(Phi, G): transition e^{A dt} and a factor G G^T = Q_d of the discrete noise covariance.

    Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23(3), 1978:
    expm(dt [[-A, B q B^T], [0, A^T]]) = [[., Phi^-1 Q_d], [0, Phi^T]]. G is the lower Cholesky
    factor of Q_d, or its symmetric square root when Q_d is only semi-definite (numerically
    singular, e.g. a noise entering one state of several at a small dt).
    a: (n, n) [1/s], b: (n,) or (n, m), intensity: scalar or (m, m), dt [s]. Returns two (n, n).
    """
    a = np.atleast_2d(np.asarray(a, dtype=np.float64))
    n = a.shape[0]
    b = np.asarray(b, dtype=np.float64).reshape(n, -1)
    bqb = b @ np.atleast_2d(intensity) @ b.T
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n], m[:n, n:], m[n:, n:] = -a, bqb, a.T
    e = expm(m * dt)
    phi = e[n:, n:].T
    q_d = phi @ e[:n, n:]
    q_d = 0.5 * (q_d + q_d.T)
    try:
        g = np.linalg.cholesky(q_d)
    except np.linalg.LinAlgError:
        w, v = np.linalg.eigh(q_d)
        g = v @ np.diag(np.sqrt(np.clip(w, 0.0, None))) @ v.T
    return np.ascontiguousarray(phi), np.ascontiguousarray(g)


def stationary_covariance(a, b, intensity):
    """P with A P + P A^T + B q B^T = 0: the stationary covariance of a stable x' = A x + B w.

    Used to draw the initial state, so that a sampled process is stationary from k = 0.
    Returns (n, n).
    """
    a = np.atleast_2d(np.asarray(a, dtype=np.float64))
    b = np.asarray(b, dtype=np.float64).reshape(a.shape[0], -1)
    p = solve_continuous_lyapunov(a, -(b @ np.atleast_2d(intensity) @ b.T))
    return 0.5 * (p + p.T)


@nb.njit(cache=True, error_model="numpy")
def linear_gaussian_step(state, noise, transition, noise_factor, out):
    """out = Phi state + G noise: one exact step of a sampled Gauss-Markov process.

    state, noise, out: (n,) (noise ~ N(0, I), drawn by the caller); transition Phi and
    noise_factor G: (n, n) from `exact_discretization`; `out` must not be `state` (no copy is
    made). With state = 0 and G the Cholesky factor of `stationary_covariance`, it draws a
    stationary initial state.
    """
    n = state.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += transition[i, j] * state[j] + noise_factor[i, j] * noise[j]
        out[i] = acc


@nb.njit(cache=True, error_model="numpy", inline="always")
def _row3(t, g, i, x0, x1, x2, n0, n1, n2):
    """Row i of Phi x + G n, summed as `linear_gaussian_step` sums it: 0 + sum_j (...), j in
    order."""
    return (0.0 + (t[i, 0] * x0 + g[i, 0] * n0) + (t[i, 1] * x1 + g[i, 1] * n1)
            + (t[i, 2] * x2 + g[i, 2] * n2))


@nb.njit(cache=True, error_model="numpy")
def linear_gaussian_step3(x0, x1, x2, n0, n1, n2, transition, noise_factor):
    """`linear_gaussian_step` of a 3-state process on scalars: x[k+1] = Phi x[k] + G n[k] with
    the same sums in the same order, so the same bits, without its (3,) arrays (whose views
    cost a compiled loop most of its time). Returns x[k+1] as three floats."""
    t, g = transition, noise_factor
    return (_row3(t, g, 0, x0, x1, x2, n0, n1, n2), _row3(t, g, 1, x0, x1, x2, n0, n1, n2),
            _row3(t, g, 2, x0, x1, x2, n0, n1, n2))


def white_noise(seed, n_runs, n_steps, n_channels):
    """Standard normal draws (n_steps, n_runs, n_channels), time-major, one generator per run.

    Run b draws from ``numpy.random.SeedSequence(seed).spawn(n_runs)[b]`` (docs/conventions.md,
    Randomness): its sequence does not depend on how many runs share the batch.
    """
    out = np.empty((n_steps, n_runs, n_channels))
    for b, child in enumerate(np.random.SeedSequence(seed).spawn(n_runs)):
        out[:, b, :] = np.random.default_rng(child).standard_normal((n_steps, n_channels))
    return out
