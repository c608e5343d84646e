"""Guidance law (3.1)-(3.6): thesis properties, not the code's own numbers."""

import math

import numpy as np
from hypothesis import given, strategies as st

from standoff.guidance.standoff import (approach_angle, desired_course, desired_course_rate,
                                        desired_course_rate_u, desired_course_u,
                                        lyapunov_distance_rate)

RD = 400.0


def test_desired_course_limits():
    # GIVEN (3.1): phi -> 0 at r -> 0 (away from the target), phi -> pi at r -> inf (towards it)
    assert desired_course(1e-3, 0.0, 0.0, RD) < 1e-5
    assert abs(abs(desired_course(1e9, 0.0, 0.0, RD)) - math.pi) < 1e-6
    # on the orbit phi = pi/2: chi_d = theta + pi/2 (counter-clockwise orbit)
    assert abs(desired_course(0.0, -RD, 0.0, RD) - 0.0) < 1e-12


def test_r_zero_takes_the_current_course():
    # (3.1): theta = chi at r = 0, so chi_d = chi and chi_e = 0
    for chi in (-3.0, -1.0, 0.5, 3.1):
        assert math.isclose(desired_course(0.0, 0.0, chi, RD), chi, rel_tol=0, abs_tol=1e-15)


def test_course_rate_at_r_zero_is_eq_3_6():
    # (3.6): 4 v_r / r_d
    assert desired_course_rate(0.0, 20.0, 0.7, RD) == 4 * 20.0 / RD


def test_course_rate_is_continuous_at_r_zero_when_aligned():
    # (3.5) with chi_e = 0 is (3.11): 4 v_r r_d^3 / (r^2 + r_d^2)^2 -> (3.6) as r -> 0
    for r in (1e-6, 1.0, 50.0, 400.0, 3000.0):
        expected = 4 * 20.0 * RD ** 3 / (r * r + RD * RD) ** 2
        assert math.isclose(desired_course_rate(r, 20.0, 0.0, RD), expected, rel_tol=1e-9)


@given(st.floats(1.0, 5000.0), st.floats(-math.pi, math.pi))
def test_course_rate_matches_derivative_of_guidance(r, theta):
    # (3.5) is d chi_d / dt along (2.6): check against a finite difference of (3.1) along a
    # straight relative path with course chi, speed v_r (chi fixed: chi' = 0 here)
    vr, chi = 17.0, theta + 2.0
    x, y = r * math.cos(theta), r * math.sin(theta)
    h = 1e-4
    f = lambda s: desired_course(x + vr * math.cos(chi) * s, y + vr * math.sin(chi) * s, chi, RD)
    fd = math.remainder(f(h) - f(-h), 2 * math.pi) / (2 * h)
    chi_e = math.remainder(chi - f(0.0), 2 * math.pi)
    assert math.isclose(desired_course_rate(r, vr, chi_e, RD), fd, rel_tol=1e-4, abs_tol=1e-7)


@given(st.floats(0.0, 1e5), st.floats(0.0, 40.0))
def test_lyapunov_rate_nonpositive(r, vr):
    # (3.3): V' <= 0 along the guidance law
    assert lyapunov_distance_rate(r, vr, RD) <= 0.0


@given(st.floats(1.0, 5000.0), st.floats(-math.pi, math.pi), st.floats(0.5, 40.0))
def test_lyapunov_rate_equals_chain_rule(r, theta, vr):
    # V' = 2 (r - r_d) r' with r' = v_r cos(chi_d - theta) = v_r cos(phi), eq. (2.7)
    expected = 2 * (r - RD) * vr * math.cos(approach_angle(r, RD))
    assert math.isclose(lyapunov_distance_rate(r, vr, RD), expected, rel_tol=1e-9, abs_tol=1e-9)


def test_ufunc_twins_equal_loops():
    rng = np.random.default_rng(0)
    x, y, c = rng.normal(0, 500, 50), rng.normal(0, 500, 50), rng.uniform(-3, 3, 50)
    assert np.array_equal(desired_course_u(x, y, c, RD), [desired_course(*a, RD) for a in zip(x, y, c)])
    r, v = np.abs(x), np.abs(y) / 10
    assert np.array_equal(desired_course_rate_u(r, v, c, RD),
                          [desired_course_rate(*a, RD) for a in zip(r, v, c)])
