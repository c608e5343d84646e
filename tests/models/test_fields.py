"""Tests of the chapter-6 scalar fields: closed-form gradient/Hessian against finite differences,
hand-worked values of the §6.4 field, and finiteness at the source (models.fields)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.models.fields import (
    FIELD_GAUSSIAN, FIELD_QUADRATIC, FIELD_TANH, field_gradient, field_hessian,
    field_hessian_eigenvalues, field_kind_id, field_value, gaussian_field_params,
    gaussian_field_value, gaussian_field_value_u, quadratic_field_params, quadratic_field_value,
    quadratic_field_value_u, tanh_field_params, tanh_field_value, tanh_field_value_u)

HYP = settings(max_examples=80, deadline=None)
F_MAX, ALPHA = 800.0, 1.0 / 1600.0     # Table 6.1

FIELDS = [
    ("tanh beta=1 (Table 6.1)", FIELD_TANH, tanh_field_params(F_MAX, ALPHA, 1.0)),
    ("tanh beta=0.5", FIELD_TANH, tanh_field_params(F_MAX, 0.02, 0.5)),
    ("tanh beta=1.5", FIELD_TANH, tanh_field_params(F_MAX, 1e-4, 1.5)),
    ("tanh beta=2", FIELD_TANH, tanh_field_params(F_MAX, 2e-6, 2.0)),
    ("tanh beta=3", FIELD_TANH, tanh_field_params(F_MAX, 5e-9, 3.0)),
    ("gaussian", FIELD_GAUSSIAN, gaussian_field_params(F_MAX, 400.0)),
    ("quadratic", FIELD_QUADRATIC, quadratic_field_params(F_MAX, -1e-3, 3e-4, -2e-3)),
]
POINTS = [(300.0, 200.0), (-450.0, 120.0), (20.0, -35.0), (700.0, -650.0), (-5.0, -900.0)]


@pytest.mark.parametrize("label,kind,params", FIELDS, ids=[f[0] for f in FIELDS])
def test_gradient_and_hessian_match_central_differences(label, kind, params):
    # GIVEN points away from the source WHEN differencing f and grad f with h = 1e-3 m
    # THEN the closed forms agree to the O(h^2) truncation error.
    h = 1e-3
    for dx, dy in POINTS:
        gx, gy = field_gradient(kind, params, dx, dy)
        fd_gx = (field_value(kind, params, dx + h, dy) - field_value(kind, params, dx - h, dy)) / (2 * h)
        fd_gy = (field_value(kind, params, dx, dy + h) - field_value(kind, params, dx, dy - h)) / (2 * h)
        scale = max(abs(gx), abs(gy), 1e-9)
        assert fd_gx == pytest.approx(gx, abs=1e-6 * scale + 1e-9)
        assert fd_gy == pytest.approx(gy, abs=1e-6 * scale + 1e-9)
        hxx, hxy, hyy = field_hessian(kind, params, dx, dy)
        gxp, gyp = field_gradient(kind, params, dx + h, dy)
        gxm, gym = field_gradient(kind, params, dx - h, dy)
        gxq, gyq = field_gradient(kind, params, dx, dy + h)
        gxr, gyr = field_gradient(kind, params, dx, dy - h)
        hscale = max(abs(hxx), abs(hxy), abs(hyy), 1e-12)
        assert (gxp - gxm) / (2 * h) == pytest.approx(hxx, abs=1e-5 * hscale)
        assert (gyp - gym) / (2 * h) == pytest.approx(hxy, abs=1e-5 * hscale)
        assert (gxq - gxr) / (2 * h) == pytest.approx(hxy, abs=1e-5 * hscale)
        assert (gyq - gyr) / (2 * h) == pytest.approx(hyy, abs=1e-5 * hscale)


def test_tanh_field_on_the_desired_level_by_hand():
    # GIVEN Table 6.1's field and r = 1600 artanh(1/4) = 408.66 m
    # THEN f = 800 (1 - 1/4) = 600 = f_d; |grad f| = f_max alpha sech^2 = 0.5 (1 - 1/16) = 0.46875
    # pointing at the source; Hessian eigenvalues: radial g'' = 2 f_max alpha^2 sech^2 tanh
    # = 2 * 800 / 1600^2 * 0.9375 * 0.25 = 1.46484375e-4 > 0 and tangential g'/r = -0.46875 / r.
    p = tanh_field_params(F_MAX, ALPHA, 1.0)
    r = 1600.0 * math.atanh(0.25)
    assert field_value(FIELD_TANH, p, 0.0, r) == pytest.approx(600.0, rel=1e-14)
    gx, gy = field_gradient(FIELD_TANH, p, 0.0, r)
    assert gx == pytest.approx(0.0, abs=1e-15)
    assert gy == pytest.approx(-0.46875, rel=1e-13)
    lo, hi = field_hessian_eigenvalues(FIELD_TANH, p, r / math.sqrt(2), r / math.sqrt(2))
    assert hi == pytest.approx(1.46484375e-4, rel=1e-10)
    assert lo == pytest.approx(-0.46875 / r, rel=1e-10)


def test_tanh_field_violates_assumption_6_3_away_from_the_source():
    # Radial eigenvalue 2 f_max alpha^2 sech^2(alpha r) tanh(alpha r) > 0 for every r > 0 (beta = 1):
    # the Hessian is never negative definite, contrary to Assumption 6.3.
    p = tanh_field_params(F_MAX, ALPHA, 1.0)
    for r in np.linspace(1.0, 5000.0, 50):
        lo, hi = field_hessian_eigenvalues(FIELD_TANH, p, r, 0.0)
        s = ALPHA * r
        assert hi == pytest.approx(2 * F_MAX * ALPHA ** 2 * np.tanh(s) / np.cosh(s) ** 2, rel=1e-9)
        assert hi > 0.0 > lo


def test_fields_peak_at_the_source_and_decrease_with_distance():
    # Assumption 6.1 for the radial fields: f(0) = f_max, f strictly decreasing in r.
    for _, kind, params in FIELDS[:-1]:
        assert field_value(kind, params, 0.0, 0.0) == pytest.approx(F_MAX, rel=1e-15)
        vals = [field_value(kind, params, r * 0.6, r * 0.8) for r in np.linspace(0.0, 2000.0, 41)]
        assert np.all(np.diff(vals) < 0)


def test_values_at_the_source_by_hand():
    # beta = 2: H(0) = -2 f_max alpha I (exact limit); Gaussian: H(0) = -f_max / sigma^2 I.
    p2 = tanh_field_params(F_MAX, 2e-6, 2.0)
    hxx, hxy, hyy = field_hessian(FIELD_TANH, p2, 0.0, 0.0)
    assert (hxx, hxy, hyy) == pytest.approx((-2 * F_MAX * 2e-6, 0.0, -2 * F_MAX * 2e-6), rel=1e-9)
    pg = gaussian_field_params(F_MAX, 400.0)
    assert field_hessian(FIELD_GAUSSIAN, pg, 0.0, 0.0) == pytest.approx(
        (-F_MAX / 400.0 ** 2, 0.0, -F_MAX / 400.0 ** 2))
    for beta in (0.3, 1.0, 1.5):
        assert field_gradient(FIELD_TANH, tanh_field_params(F_MAX, ALPHA, beta), 0.0, 0.0) == (0.0, 0.0)


@HYP
@given(dx=st.floats(-1e6, 1e6), dy=st.floats(-1e6, 1e6), beta=st.floats(0.05, 4.0),
       alpha=st.floats(1e-8, 1.0), tiny=st.booleans())
def test_tanh_field_is_finite_everywhere_including_the_source(dx, dy, beta, alpha, tiny):
    if tiny:                      # the source exactly under the UAV, or within 1e-12 m of it
        dx, dy = dx * 1e-18, dy * 1e-18
    p = tanh_field_params(F_MAX, alpha, beta)
    vals = (field_value(FIELD_TANH, p, dx, dy),) + field_gradient(FIELD_TANH, p, dx, dy) \
        + field_hessian(FIELD_TANH, p, dx, dy)
    assert all(math.isfinite(v) for v in vals)
    assert 0.0 <= vals[0] <= F_MAX


def test_ufunc_twins_equal_loops_over_the_scalar_kernels():
    rng = np.random.default_rng(1)
    dx = rng.uniform(-2000, 2000, (7, 5))
    dy = rng.uniform(-2000, 2000, (7, 5))
    beta = rng.uniform(0.2, 3.0, (7, 5))
    got = tanh_field_value_u(F_MAX, ALPHA, beta, dx, dy)
    want = np.array([[tanh_field_value(F_MAX, ALPHA, beta[i, j], dx[i, j], dy[i, j])
                      for j in range(5)] for i in range(7)])
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(
        gaussian_field_value_u(F_MAX, 300.0, dx, dy),
        np.vectorize(lambda a, b: gaussian_field_value(F_MAX, 300.0, a, b))(dx, dy))
    np.testing.assert_array_equal(
        quadratic_field_value_u(F_MAX, -1e-3, 2e-4, -3e-3, dx, dy),
        np.vectorize(lambda a, b: quadratic_field_value(F_MAX, -1e-3, 2e-4, -3e-3, a, b))(dx, dy))


def test_unknown_kind_is_nan_in_the_kernel_and_an_error_in_python():
    p = tanh_field_params(F_MAX, ALPHA, 1.0)
    assert math.isnan(field_value(7, p, 1.0, 2.0))
    assert all(math.isnan(v) for v in field_gradient(7, p, 1.0, 2.0))
    with pytest.raises(ValueError):
        field_kind_id("sinc")
    with pytest.raises(ValueError):
        tanh_field_params(F_MAX, -1.0, 1.0)


@pytest.mark.parametrize("beta", [1.0, 0.5, 2.0])
def test_tanh_field_equals_its_closed_form_with_libm_pow_bit_for_bit(beta):
    """The kernel skips pow for the exponents 1 and 0 (beta = 1, Table 6.1): the value and the
    gradient equal f_max 2e/(1+e), e = exp(-2 alpha r^beta), and g'(r)/r (dx, dy) evaluated here
    with libm's pow (CPython's math.pow) and hypot (NumPy's; CPython's math.hypot is its own),
    bit for bit."""
    p = tanh_field_params(F_MAX, ALPHA, beta)
    rng = np.random.default_rng(3)
    for r in [2.0 ** k for k in range(-30, 31)] + list(rng.uniform(0.0, 1e4, 200)):
        assert math.pow(r, 1.0) == r and math.pow(r, 0.0) == 1.0   # what the kernel assumes
    for dx, dy in rng.uniform(-3000.0, 3000.0, (200, 2)):
        r = float(np.hypot(dx, dy))
        e = math.exp(-2.0 * (ALPHA * math.pow(r, beta)))
        sech2 = 4.0 * e / ((1.0 + e) * (1.0 + e))
        c = -F_MAX * ALPHA * beta * math.pow(r, beta - 1.0) * sech2 / r
        assert field_value(FIELD_TANH, p, dx, dy) == F_MAX * (2.0 * e / (1.0 + e))
        assert field_gradient(FIELD_TANH, p, dx, dy) == (c * dx, c * dy)
