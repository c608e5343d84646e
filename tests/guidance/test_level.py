"""Tests of the leader's level-tracking guidance, thesis §6.3.1, eqs. (6.28)-(6.35)
(guidance.level)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.guidance.level import (
    desired_relative_course, desired_relative_course_u, heading_for_relative_course,
    heading_for_relative_course_u, leader_relative_motion, level_error_bound, level_error_bound_u,
    level_lyapunov, level_lyapunov_u)
from standoff.models.fields import FIELD_TANH, field_gradient, field_value, tanh_field_params

PI = math.pi
HYP = settings(max_examples=150, deadline=None)
FD = 600.0                                  # f_d, Table 6.1
finite = st.floats(-1e6, 1e6)


def test_guidance_6_32_by_hand():
    # G = (1, 0) (source to the east):
    # f_1 = f_d: 2 atan(1) = pi/2 -> chi^d = 0 - pi + pi/2 = -pi/2 (along the level, source on the left)
    assert desired_relative_course(1.0, 0.0, FD, FD) == pytest.approx(-PI / 2)
    # f_1 -> 0+: 2 atan(inf) = pi -> chi^d = 0, straight up the gradient; f_1 = 0 is that limit
    assert desired_relative_course(1.0, 0.0, 1e-12, FD) == pytest.approx(0.0, abs=1e-12)
    assert desired_relative_course(1.0, 0.0, 0.0, FD) == pytest.approx(0.0, abs=1e-15)
    # f_1 >> f_d: 2 atan(0) = 0 -> chi^d = -pi, away from the source
    assert abs(desired_relative_course(1.0, 0.0, 1e15, FD)) == pytest.approx(PI, abs=1e-11)
    # G = (0, 2), f_1 = 600 sqrt(3) (tan(pi/6) = f_d/f_1): pi/2 - pi + pi/3 = -pi/6
    assert desired_relative_course(0.0, 2.0, FD * math.sqrt(3), FD) == pytest.approx(-PI / 6)


@HYP
@given(gx=finite, gy=finite, f1=st.floats(1e-9, 1e9))
def test_guidance_equals_the_thesis_formula_for_positive_readings(gx, gy, f1):
    want = math.atan2(gy, gx) - PI + 2 * math.atan(FD / f1)          # (6.32) as printed
    got = desired_relative_course(gx, gy, f1, FD)
    assert -PI <= got < PI
    assert abs(math.remainder(got - want, 2 * PI)) < 1e-9


@HYP
@given(gx=finite, gy=finite, f1=finite)
def test_guidance_is_finite_everywhere(gx, gy, f1):
    # including G = 0, f_1 = 0, f_1 < 0 (noisy reading), f_1 >= f_max
    assert math.isfinite(desired_relative_course(gx, gy, f1, FD))
    assert math.isfinite(desired_relative_course(0.0, 0.0, f1, FD))


def test_guidance_is_continuous_through_a_zero_reading():
    # the atan2 form continues through f_1 = 0 instead of jumping by 2 pi as atan(f_d / f_1) does
    a = desired_relative_course(0.3, -0.4, 1e-9, FD)
    b = desired_relative_course(0.3, -0.4, -1e-9, FD)
    assert abs(math.remainder(a - b, 2 * PI)) < 1e-10


def test_leader_relative_motion_equals_eqs_6_29_to_6_31():
    rng = np.random.default_rng(5)
    for _ in range(200):
        v, psi = 8.0, rng.uniform(-PI, PI)
        sx, sy = rng.uniform(-5, 5, 2)
        vr = math.sqrt(v * v + sx * sx + sy * sy - 2 * v * (sx * math.cos(psi) + sy * math.sin(psi)))
        chi = math.atan2(v * math.sin(psi) - sy, v * math.cos(psi) - sx)
        lam = (v * v - v * (sx * math.cos(psi) + sy * math.sin(psi))) / vr ** 2
        assert leader_relative_motion(v, psi, sx, sy) == pytest.approx((vr, chi, lam), rel=1e-10)
        if math.hypot(sx, sy) < v:
            assert lam >= 0.5 - 1e-12
            # heading_for_relative_course inverts (6.30)
            back = heading_for_relative_course(chi, v, sx, sy)
            assert abs(math.remainder(back - psi, 2 * PI)) < 1e-9


def test_lyapunov_6_33_decreases_with_exact_estimates():
    # (6.34) with Delta G = 0, Delta v_s = 0: the velocity relative to the source is
    # v_1r e(chi^d), so V_2' = (f_1 - f_d) grad f . v_1r e(chi^d) <= 0 everywhere.
    p = tanh_field_params(800.0, 1 / 1600, 1.0)
    rng = np.random.default_rng(11)
    for _ in range(2000):
        dx, dy = rng.uniform(-2000, 2000, 2)
        f1 = field_value(FIELD_TANH, p, dx, dy)
        gx, gy = field_gradient(FIELD_TANH, p, dx, dy)
        chi = desired_relative_course(gx, gy, f1, FD)
        v2_rate = (f1 - FD) * (gx * math.cos(chi) + gy * math.sin(chi)) * 5.0
        assert v2_rate <= 1e-12
        # and the rate matches the closed form of (6.34): -(f_1 - f_d) v ||grad f|| (f_1^2 - f_d^2)/(f_1^2 + f_d^2)
        closed = -(f1 - FD) * 5.0 * math.hypot(gx, gy) * (f1 ** 2 - FD ** 2) / (f1 ** 2 + FD ** 2)
        assert v2_rate == pytest.approx(closed, rel=1e-9, abs=1e-9)


def test_level_error_bound_by_hand():
    # exact estimates: the region collapses to {0}
    assert level_error_bound(610.0, FD, 0.47, 0.47, 0.0, 0.0, 8.0) == 0.0
    # f_1 = f_d = 600, ||grad f|| = ||G|| = 0.5, ||Delta G|| = 0.01, ||Delta v|| = 0.1, v_1r = 8:
    # [8 (0 + 2*600^2) 0.01 + 0.1 * 0.5 * 2*600^2] / (8 * 0.5 * 1200) = (57600 + 36000)/4800 = 19.5
    assert level_error_bound(FD, FD, 0.5, 0.5, 0.01, 0.1, 8.0) == pytest.approx(19.5)
    assert level_error_bound(FD, FD, 0.0, 0.5, 0.01, 0.1, 8.0) == math.inf
    assert level_lyapunov(610.0, FD) == pytest.approx(50.0)


def test_ufunc_twins_equal_loops():
    rng = np.random.default_rng(2)
    gx, gy = rng.normal(size=(2, 5, 4))
    f1 = rng.uniform(-10, 900, (5, 4))
    np.testing.assert_array_equal(desired_relative_course_u(gx, gy, f1, FD),
                                  np.vectorize(desired_relative_course)(gx, gy, f1, FD))
    chi = rng.uniform(-PI, PI, (5, 4))
    np.testing.assert_array_equal(heading_for_relative_course_u(chi, 8.0, 2.0, 4.0),
                                  np.vectorize(heading_for_relative_course)(chi, 8.0, 2.0, 4.0))
    args = [f1, FD, np.abs(gx), np.abs(gy), np.abs(gx) * 0.1, np.abs(gy), 8.0]
    np.testing.assert_array_equal(level_error_bound_u(*args),
                                  np.vectorize(level_error_bound)(*args))
    np.testing.assert_array_equal(level_lyapunov_u(f1, FD), np.vectorize(level_lyapunov)(f1, FD))
