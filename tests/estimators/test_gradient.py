"""Tests of the least-squares gradient (6.2)-(6.4), its error (6.7) and the circular-formation
analysis (6.8)-(6.14), thesis §6.2.1 (estimators.gradient)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from standoff.estimators.gradient import (
    GRADIENT_DEGENERATE, GRADIENT_ILL_CONDITIONED, GRADIENT_OK, circular_formation_gradient_error,
    clock_angle_function_norm, formation_geometry_factor, formation_geometry_factor_g,
    gradient_error_bound, gradient_error_second_order, least_squares_gradient)
from standoff.models.fields import (FIELD_QUADRATIC, field_gradient, field_value,
                                    quadratic_field_params)

HYP = settings(max_examples=100, deadline=None)
RNG = np.random.default_rng(20240601)


def _random_formation(n, spread=150.0):
    x = RNG.uniform(-1000, 1000) + RNG.uniform(-spread, spread, n)
    y = RNG.uniform(-1000, 1000) + RNG.uniform(-spread, spread, n)
    return x, y


def _random_hessian(bound=1e-3):
    """Symmetric H with eigenvalues in [-bound, bound]."""
    lam = RNG.uniform(-bound, bound, 2)
    a = RNG.uniform(0, math.pi)
    q = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    h = q @ np.diag(lam) @ q.T
    return h[0, 0], h[0, 1], h[1, 1]


def _circle(rc, theta, leader=(300.0, -200.0)):
    """Formation (6.8): leader at the centre, followers at clock angles theta."""
    x = np.r_[leader[0], leader[0] + rc * np.cos(theta)]
    y = np.r_[leader[1], leader[1] + rc * np.sin(theta)]
    return x, y


def test_linear_field_gradient_is_exact_and_equals_numpy_lstsq():
    # f = 5 + 0.3 x - 0.7 y is its own first-order expansion (6.1): G = (0.3, -0.7) exactly.
    for n in (3, 4, 5, 8):
        x, y = _random_formation(n)
        f = 5.0 + 0.3 * x - 0.7 * y
        gx, gy, rcond, status = least_squares_gradient(x, y, f)
        assert status == GRADIENT_OK and 0.0 < rcond <= 1.0
        assert (gx, gy) == pytest.approx((0.3, -0.7), abs=1e-12)
        noisy = f + RNG.normal(0, 1.0, n)
        p = np.c_[x[1:] - x[0], y[1:] - y[0]]
        ref = np.linalg.lstsq(p, noisy[1:] - noisy[0], rcond=None)[0]
        g2 = least_squares_gradient(x, y, noisy)
        assert g2[:2] == pytest.approx(tuple(ref), rel=1e-9, abs=1e-12)


def test_quadratic_field_ls_error_equals_eq_6_7_to_rounding():
    # On f = f_max + (r - r_s)^T H (r - r_s) / 2 the expansion (6.5) is exact, so
    # G - grad f(r_1) = (1/2)(P^T P)^-1 P^T col(r_i1^T H r_i1), eq. (6.7), to rounding.
    for _ in range(200):
        n = int(RNG.integers(3, 7))
        x, y = _random_formation(n)
        h = _random_hessian()
        params = quadratic_field_params(800.0, *h)
        sx, sy = RNG.uniform(-300, 300, 2)
        f = np.array([field_value(FIELD_QUADRATIC, params, xi - sx, yi - sy) for xi, yi in zip(x, y)])
        gx, gy, _, status = least_squares_gradient(x, y, f)
        tgx, tgy = field_gradient(FIELD_QUADRATIC, params, x[0] - sx, y[0] - sy)
        dgx, dgy = gradient_error_second_order(x, y, *h)
        assert status == GRADIENT_OK
        scale = math.hypot(tgx, tgy) + math.hypot(dgx, dgy)
        assert gx - tgx == pytest.approx(dgx, abs=1e-9 * scale)
        assert gy - tgy == pytest.approx(dgy, abs=1e-9 * scale)


def test_circular_closed_form_6_9_matches_6_7_and_is_linear_in_radius():
    # (6.9) substituted in (6.7) equals the general (6.7) on the positions (6.8), and the
    # error is exactly proportional to r_c (Remark 6.2): Delta G(2 r_c) = 2 Delta G(r_c).
    for _ in range(100):
        m = int(RNG.integers(2, 6))
        theta = RNG.uniform(-math.pi, math.pi, m)
        if formation_geometry_factor(theta) < 1e-3:
            continue
        h = _random_hessian()
        rc = RNG.uniform(20, 200)
        closed = circular_formation_gradient_error(rc, theta, *h)
        general = gradient_error_second_order(*_circle(rc, theta), *h)
        assert closed == pytest.approx(general, rel=1e-8, abs=1e-15)
        doubled = circular_formation_gradient_error(2 * rc, theta, *h)
        assert doubled == pytest.approx((2 * closed[0], 2 * closed[1]), rel=1e-12, abs=1e-18)


def test_error_bound_6_10_holds_over_random_formations_and_hessians():
    # ||Delta G|| <= r_c delta_1 ||g(theta)|| / F(theta), with ||g|| <= (n-1)^2 / 2 bounded.
    worst = 0.0
    for _ in range(2000):
        m = int(RNG.integers(2, 6))
        theta = RNG.uniform(-math.pi, math.pi, m)
        delta_1 = 1e-3
        h = _random_hessian(delta_1)
        rc = RNG.uniform(10, 200)
        dgx, dgy = gradient_error_second_order(*_circle(rc, theta), *h)
        bound = gradient_error_bound(rc, delta_1, theta)
        assert math.hypot(dgx, dgy) <= bound * (1 + 1e-9)
        assert clock_angle_function_norm(theta) <= m ** 2 / 2 + 1e-12
        worst = max(worst, math.hypot(dgx, dgy) / bound)
    assert worst > 0.3          # the bound is not vacuous


def test_error_grows_without_bound_as_followers_become_collinear():
    # n = 3, theta_2 = 0, theta_3 = pi - d: worked out from (6.9), Delta G_y ~ r_c h_xx / d as
    # d -> 0, i.e. ||Delta G|| d -> r_c |h_xx| (F = sin^2 d -> 0, (6.11)), and the bound -> inf.
    rc, h = 100.0, (-1e-3, 2e-4, -5e-4)
    for d in (1e-2, 1e-3, 1e-4):
        theta = np.array([0.0, math.pi - d])
        dg = circular_formation_gradient_error(rc, theta, *h)
        assert math.hypot(*dg) * d == pytest.approx(rc * abs(h[0]), rel=2 * d + 1e-6)
    # sin(pi) = 1.2e-16 in floating point: F = 1.5e-32, the bound is astronomically large;
    # coincident followers (F = 0 exactly) have no bound at all.
    assert gradient_error_bound(rc, 1e-3, np.array([0.0, math.pi])) > 1e25
    assert gradient_error_bound(rc, 1e-3, np.array([0.7, 0.7])) == math.inf


def test_remark_6_3_optimal_spacings_maximise_F():
    # Two followers: F = sin^2(theta_23), maximal (= 1) at |theta_23| = pi/2.
    grid = np.linspace(0, math.pi, 100001)
    f2 = formation_geometry_factor_g(np.stack([np.zeros_like(grid), grid], axis=-1))
    assert grid[np.argmax(f2)] == pytest.approx(math.pi / 2, abs=1e-4)
    assert f2.max() == pytest.approx(1.0, abs=1e-12)
    # Three followers: max F = 9/4 at theta_23 = theta_34 = pi/3 or 2 pi/3 (mod pi), (6.13)-(6.14).
    best = []
    for start in RNG.uniform(0, math.pi, (40, 2)):
        res = minimize(lambda a: -formation_geometry_factor(np.array([0.0, a[0], a[0] + a[1]])),
                       start, method="BFGS", options={"gtol": 1e-12})
        best.append((-res.fun, res.x % math.pi))
    fmax = max(b[0] for b in best)
    assert fmax == pytest.approx(9 / 4, abs=1e-10)
    for value, (a23, a34) in best:
        if value > fmax - 1e-9:
            assert min(abs(a23 - math.pi / 3), abs(a23 - 2 * math.pi / 3)) < 1e-4
            assert a34 == pytest.approx(a23, abs=1e-4)
    # The thesis's two optimal spacings, by hand: sin^2(pi/3) * 3 = 9/4.
    assert formation_geometry_factor(np.array([0, math.pi / 3, 2 * math.pi / 3])) == pytest.approx(9 / 4)
    assert formation_geometry_factor(np.array([0, 2 * math.pi / 3, 4 * math.pi / 3])) == pytest.approx(9 / 4)
    # Four followers evenly spread reach the general maximum (n-1)^2/4 = 4.
    assert formation_geometry_factor(np.arange(4) * math.pi / 2) == pytest.approx(4.0)


def test_evenly_spread_formation_is_perfectly_conditioned():
    x, y = _circle(100.0, np.arange(4) * math.pi / 2)
    _, _, rcond, status = least_squares_gradient(x, y, np.zeros(5))
    assert status == GRADIENT_OK and rcond == pytest.approx(1.0, rel=1e-12)


def test_collinear_formation_is_flagged_and_gives_the_minimum_norm_solution():
    # UAVs on the line through the leader with direction (3, 4)/5: P has rank 1; the fallback is
    # the minimum-norm LS solution pinv(P) df, i.e. the gradient component along the line only.
    t = np.array([0.0, 40.0, -25.0, 90.0])
    x, y = 100 + 0.6 * t, -50 + 0.8 * t
    f = 2.0 * x + 1.0 * y        # directional derivative along the line: 2*0.6 + 0.8 = 2.0
    gx, gy, rcond, status = least_squares_gradient(x, y, f)
    assert status == GRADIENT_ILL_CONDITIONED and rcond < 1e-8
    p = np.c_[x[1:] - x[0], y[1:] - y[0]]
    ref = np.linalg.pinv(p) @ (f[1:] - f[0])
    assert (gx, gy) == pytest.approx(tuple(ref), abs=1e-9)
    assert (gx, gy) == pytest.approx((2.0 * 0.6, 2.0 * 0.8), abs=1e-9)


def test_coincident_formation_is_degenerate_with_zero_gradient():
    x = np.full(4, 12.0)
    y = np.full(4, -7.0)
    assert least_squares_gradient(x, y, np.array([1.0, 2.0, 3.0, 4.0])) == (0.0, 0.0, 0.0,
                                                                           GRADIENT_DEGENERATE)
    assert least_squares_gradient(x[:2], y[:2] + np.array([0, 1.0]), np.array([0.0, 1.0]))[3] \
        == GRADIENT_ILL_CONDITIONED        # one follower (n = 2): rank 1


formation_kinds = st.sampled_from(["random", "collinear", "coincident", "two_coincident"])


@HYP
@given(kind=formation_kinds, n=st.integers(1, 6), seed=st.integers(0, 2 ** 31),
       scale=st.floats(1e-6, 1e4))
def test_least_squares_gradient_is_never_nan(kind, n, seed, scale):
    rng = np.random.default_rng(seed)
    if kind == "random":
        x, y = rng.normal(0, scale, n), rng.normal(0, scale, n)
    elif kind == "collinear":
        t = rng.normal(0, scale, n)
        a = rng.uniform(0, math.pi)
        x, y = 5.0 + t * math.cos(a), -3.0 + t * math.sin(a)
    elif kind == "coincident":
        x, y = np.full(n, 3.0), np.full(n, 4.0)
    else:
        x, y = rng.normal(0, scale, n), rng.normal(0, scale, n)
        x[-1], y[-1] = x[0], y[0]
    f = rng.normal(500, 100, n)
    gx, gy, rcond, status = least_squares_gradient(x, y, f)
    assert math.isfinite(gx) and math.isfinite(gy) and 0.0 <= rcond <= 1.0 + 1e-12
    assert status in (GRADIENT_OK, GRADIENT_ILL_CONDITIONED, GRADIENT_DEGENERATE)
    if kind in ("collinear", "coincident") or n < 3:
        assert status != GRADIENT_OK


def test_geometry_factor_gufunc_equals_loop():
    theta = RNG.uniform(-4, 4, (6, 3, 4))
    got = formation_geometry_factor_g(theta)
    want = np.array([[formation_geometry_factor(theta[i, j]) for j in range(3)] for i in range(6)])
    np.testing.assert_array_equal(got, want)
