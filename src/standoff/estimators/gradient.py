"""Least-squares field gradient at the leader and its error analysis, thesis §6.2.1, (6.1)-(6.14).

Layout: arrays of length n hold one formation, index 0 the leader (r_1), 1..n-1 the
followers (r_2..r_n). Positions [m], readings f [fu], gradients [fu/m], Hessians [fu/m^2].

The estimate (6.4) G = (P^T P)^(-1) P^T (f_i - f_1) is solved through the closed-form 2x2
normal equations. Its conditioning is computed without cancellation: by Cauchy-Binet,

    det(P^T P) = sum_{i<j} (P_i x P_j)^2,

which for the circular formation (6.8) is r_c^4 F(theta), F of (6.9); the eigenvalues of
P^T P follow from its trace and this determinant.

Fallback when P^T P is singular or ill-conditioned (collinear or coincident UAVs, eq. (6.11)'s
theta_2 - theta_3 in {0, pi}): the estimator holds no state, so it does not hold a previous
estimate; it returns the **minimum-norm least-squares solution** G = P^+ (f_i - f_1), with
P^T P replaced by its rank-1 truncation when rcond = lambda_min / lambda_max <
``GRADIENT_RCOND_MIN`` (status ``GRADIENT_ILL_CONDITIONED``): the gradient component along the
line of the UAVs, none across it. When all followers coincide with the leader (lambda_max <
``GRADIENT_DEGENERATE_SCALE``), G = 0 (status ``GRADIENT_DEGENERATE``). Never NaN for finite input.
"""

import math

import numba as nb
import numpy as np

from ..numerics import R_EPSILON, gufunc_twin

#: Status of a gradient estimate: ok; ill-conditioned (the rank-1 solution); degenerate
#: (followers coincident with the leader).
GRADIENT_OK = 0
GRADIENT_ILL_CONDITIONED = 1
GRADIENT_DEGENERATE = 2
#: Reciprocal condition number lambda_min/lambda_max of P^T P below which the rank-1
#: minimum-norm solution is used: at 1e-8 the LS solution would amplify reading errors by
#: 1e4 across the formation's thin direction, far beyond any useful estimate.
GRADIENT_RCOND_MIN = 1e-8
#: lambda_max(P^T P) [m^2] below which the followers are taken as coincident with the leader.
GRADIENT_DEGENERATE_SCALE = R_EPSILON * R_EPSILON


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _normal_equations(x, y, f):
    """(a, b, c, p, q, det) with P^T P = [[a, b], [b, c]], P^T df = (p, q), det by Cauchy-Binet."""
    n = x.shape[0]
    a = 0.0
    b = 0.0
    c = 0.0
    p = 0.0
    q = 0.0
    det = 0.0
    for i in range(1, n):
        xi = x[i] - x[0]
        yi = y[i] - y[0]
        di = f[i] - f[0]
        a += xi * xi
        b += xi * yi
        c += yi * yi
        p += xi * di
        q += yi * di
        for j in range(i + 1, n):
            cross = xi * (y[j] - y[0]) - (x[j] - x[0]) * yi
            det += cross * cross
    return a, b, c, p, q, det


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def least_squares_gradient(x, y, f):
    """Least-squares gradient at the leader, eqs. (6.2)-(6.4).

    G = (P^T P)^(-1) P^T col(f_2 - f_1, ..., f_n - f_1), P = rows (x_i - x_1, y_i - y_1) (6.3).

    Parameters: ``x, y`` (n,) positions [m], ``f`` (n,) readings [fu]; index 0 = leader, n >= 3
    for a full-rank P (fewer UAVs give the rank-1 / degenerate fallback).
    Returns ``(G_x, G_y, rcond, status)``: the estimate [fu/m], the reciprocal condition
    number lambda_min/lambda_max of P^T P in [0, 1] (1 = isotropic formation, 0 = collinear)
    and a ``GRADIENT_*`` status; see the module docstring for the fallback.
    """
    a, b, c, p, q, det = _normal_equations(x, y, f)
    half_tr = 0.5 * (a + c)
    lam_max = half_tr + math.hypot(0.5 * (a - c), b)
    if not (lam_max >= GRADIENT_DEGENERATE_SCALE):
        # coincident UAVs (or NaN input): no information on the gradient
        if lam_max != lam_max:
            return math.nan, math.nan, math.nan, GRADIENT_DEGENERATE
        return 0.0, 0.0, 0.0, GRADIENT_DEGENERATE
    lam_min = det / lam_max
    rcond = lam_min / lam_max
    if rcond < GRADIENT_RCOND_MIN:
        # rank-1 minimum-norm solution along the principal direction e of P^T P
        phi = 0.5 * math.atan2(2.0 * b, a - c)
        ex = math.cos(phi)
        ey = math.sin(phi)
        g = (ex * p + ey * q) / lam_max
        return g * ex, g * ey, rcond, GRADIENT_ILL_CONDITIONED
    return (c * p - b * q) / det, (a * q - b * p) / det, rcond, GRADIENT_OK


@nb.njit(cache=True, error_model="numpy")
def gradient_error_second_order(x, y, hxx, hxy, hyy):
    """Second-order gradient error (6.7) [fu/m].

    Delta G = (1/2) (P^T P)^(-1) P^T col(r_i1^T H_1 r_i1), H_1 = [[hxx, hxy], [hxy, hyy]] the
    Hessian at the leader [fu/m^2]. It is the least-squares estimate (6.4) applied to the
    readings r_i1^T H_1 r_i1 / 2, so the same fallback applies to singular formations; on a
    quadratic field it is the exact error of (6.4). Returns ``(dG_x, dG_y)``.
    """
    n = x.shape[0]
    qf = np.empty(n)
    qf[0] = 0.0
    for i in range(1, n):
        dx = x[i] - x[0]
        dy = y[i] - y[0]
        qf[i] = 0.5 * (hxx * dx * dx + 2.0 * hxy * dx * dy + hyy * dy * dy)
    gx, gy, _, _ = least_squares_gradient(x, y, qf)
    return gx, gy


@nb.njit(cache=True, error_model="numpy")
def formation_geometry_factor(clock_angles):
    """F(theta) = sum_{i<j} sin^2(theta_i - theta_j), denominator of (6.9)-(6.12) [-].

    ``clock_angles`` (n-1,) are the followers' theta_i [rad]. F = det(sum_i u_i u_i^T) with
    u_i = (cos theta_i, sin theta_i) (Cauchy-Binet), so 0 <= F <= (n-1)^2 / 4, the maximum
    reached for a "tight frame" (sum u_i u_i^T = (n-1)/2 I): spacing pi/2 for two followers,
    pi/3 or 2pi/3 for three (Remark 6.3), pi/2 for four evenly spread. F = 0 iff the
    followers are collinear with the leader.
    """
    m = clock_angles.shape[0]
    total = 0.0
    for i in range(m):
        for j in range(i + 1, m):
            s = math.sin(clock_angles[i] - clock_angles[j])
            total += s * s
    return total


@nb.njit(cache=True, error_model="numpy")
def _clock_angle_moments(clock_angles):
    """(cc, cs, ss) = sums of cos^2, sin cos, sin^2 over the followers: M of (6.9)."""
    cc = 0.0
    cs = 0.0
    ss = 0.0
    for k in range(clock_angles.shape[0]):
        ct = math.cos(clock_angles[k])
        st = math.sin(clock_angles[k])
        cc += ct * ct
        cs += ct * st
        ss += st * st
    return cc, cs, ss


@nb.njit(cache=True, error_model="numpy")
def circular_formation_gradient_error(formation_radius, clock_angles, hxx, hxy, hyy):
    """Error (6.7) of the circular formation (6.8), through (P^T P)^(-1) of (6.9) [fu/m].

    Delta G = r_c / (2 F) adj(M) sum_i u_i (u_i^T H_1 u_i), M = sum_i u_i u_i^T, F = det M:
    linear in r_c (Remark 6.2) and inversely proportional to F (Remark 6.3). ``clock_angles``
    (n-1,) [rad], ``formation_radius`` r_c [m]. Returns (nan, nan) when F = 0 (collinear:
    (6.9) does not exist; use ``gradient_error_second_order`` for the fallback value).
    """
    cc, cs, ss = _clock_angle_moments(clock_angles)
    big_f = formation_geometry_factor(clock_angles)
    if not (big_f > 0.0):
        return math.nan, math.nan
    sx = 0.0
    sy = 0.0
    for k in range(clock_angles.shape[0]):
        ct = math.cos(clock_angles[k])
        st = math.sin(clock_angles[k])
        w = hxx * ct * ct + 2.0 * hxy * ct * st + hyy * st * st
        sx += ct * w
        sy += st * w
    c = formation_radius / (2.0 * big_f)
    return c * (ss * sx - cs * sy), c * (-cs * sx + cc * sy)


@nb.njit(cache=True, error_model="numpy")
def clock_angle_function_norm(clock_angles):
    """||g(theta)|| of (6.10), made explicit here: (1/2) lambda_max(M)^(3/2) sqrt(n-1) [-].

    From Delta G = r_c/(2F) adj(M) U^T w with |w_i| = |u_i^T H u_i| <= delta_1,
    ||adj(M)|| = lambda_max(M) and ||U^T|| = lambda_max(M)^(1/2). Bounded by (n-1)^2/2.
    """
    cc, cs, ss = _clock_angle_moments(clock_angles)
    lam_max = 0.5 * (cc + ss) + math.hypot(0.5 * (cc - ss), cs)
    return 0.5 * lam_max ** 1.5 * math.sqrt(clock_angles.shape[0])


@nb.njit(cache=True, error_model="numpy")
def gradient_error_bound(formation_radius, hessian_bound, clock_angles):
    """Bound (6.10)-(6.12): ||Delta G|| <= r_c delta_1 ||g(theta)|| / F(theta) [fu/m].

    ``hessian_bound`` delta_1 [fu/m^2] bounds the Hessian's eigenvalue magnitudes at the leader
    (Assumption 6.3); ``formation_radius`` r_c [m]; ``clock_angles`` (n-1,) [rad]. +inf when
    F(theta) = 0 (collinear followers: no bound, (6.11)).
    """
    big_f = formation_geometry_factor(clock_angles)
    if not (big_f > 0.0):
        return math.inf
    return formation_radius * hessian_bound * clock_angle_function_norm(clock_angles) / big_f


def _formation_geometry_factor_kernel(clock_angles, out):
    out[0] = formation_geometry_factor(clock_angles)


#: Broadcasting twin of ``formation_geometry_factor`` over leading axes: (..., n-1) -> (...).
formation_geometry_factor_g = gufunc_twin(_formation_geometry_factor_kernel,
                                          "void(float64[:], float64[:])", "(n)->()")
