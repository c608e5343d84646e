"""Tests of the bang-bang heading-rate controller (4.4) and its smoothed form (4.14)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.control.bang_bang import (
    bang_bang_heading_rate, bang_bang_heading_rate_u, heading_error, heading_error_u,
    smoothed_heading_rate, smoothed_heading_rate_u, tracking_feedforward_rate,
    tracking_feedforward_rate_u)
from standoff.guidance.standoff import desired_course_rate

PI = math.pi
V0, W, R_D, R_T, EPS = 20.0, 0.2, 400.0, 300.0, 0.1    # Table 4.1
HYP = settings(max_examples=150, deadline=None)


def bb(gamma, r, psi, psi_d):
    return bang_bang_heading_rate(gamma, r, psi, psi_d, R_T, W)


def smooth(gamma, r, psi, psi_d, eps=EPS):
    return smoothed_heading_rate(gamma, r, psi, psi_d, V0, R_D, R_T, W, eps)


# ---------------------------------------------------------------- (4.4), case by case

def test_target_on_the_right_turns_left_everywhere():
    # -pi <= gamma < 0 -> +w_max, inside or outside the zone, whatever psi_d
    for r in (0.0, 150.0, R_T, 500.0):
        for g in (-PI, -1.0, -1e-300):
            assert bb(g, r, 0.0, -1.0) == W
            assert bb(g, r, 0.0, 1.0) == W


def test_gamma_pi_is_treated_as_minus_pi():
    assert bb(PI, 150.0, 0.0, 0.0) == W
    assert bb(PI, 500.0, 0.0, -1.0) == W


def test_inside_zone_with_target_on_the_left_turns_right():
    # 0 <= gamma < pi and r < r_t -> -w_max whatever psi_d
    for g in (0.0, 1.0, PI - 1e-9):
        assert bb(g, 0.0, 0.0, 2.0) == -W
        assert bb(g, np.nextafter(R_T, 0.0), 0.0, 2.0) == -W


def test_outside_zone_steers_toward_psi_d():
    # 0 <= gamma < pi and r >= r_t (r = r_t included) -> sgn(psi_d - psi) w_max
    for r in (R_T, 350.0, 1e4):
        assert bb(0.5, r, 0.0, 1.0) == W        # psi_d ahead to the left
        assert bb(0.5, r, 0.0, -1.0) == -W      # to the right
        assert bb(0.0, r, 1.0, 1.0) == 0.0      # aligned: sgn(0) = 0


def test_heading_difference_is_wrapped():
    # psi = 3.0, psi_d = -3.0: raw psi_d - psi = -6.0 (turn right the long way);
    # wrapped psi_e = <3 - (-3)> = 6 - 2 pi = -0.283 < 0 -> psi_d is 0.283 rad to the left
    assert heading_error(3.0, -3.0) == pytest.approx(6.0 - 2 * PI, abs=1e-15)
    assert bb(0.5, 350.0, 3.0, -3.0) == W
    # and the mirror case
    assert bb(0.5, 350.0, -3.0, 3.0) == -W


def test_antipodal_error_turns_left():
    # psi_e = <psi - psi_d> = -pi exactly (4.6) -> psi_e in [-pi, 0) -> +w_max (Lemma 4.1 split)
    assert heading_error(0.0, PI) == -PI
    assert bb(0.5, 350.0, 0.0, PI) == W
    assert bb(0.5, 350.0, PI, 0.0) == W


# ---------------------------------------------------------------- (4.14)

def test_feedforward_equals_the_chapter_3_rate_with_zero_error():
    # 4 v0 r_d^3 / (r_d^2 + r^2)^2 = (3.5) with chi_e = 0 and v_r = v0; on the orbit v0 / r_d
    assert tracking_feedforward_rate(R_D, V0, R_D) == pytest.approx(V0 / R_D, rel=1e-15)
    assert tracking_feedforward_rate(0.0, V0, R_D) == pytest.approx(4 * V0 / R_D, rel=1e-15)
    for r in (1.0, 100.0, 400.0, 2500.0):
        assert tracking_feedforward_rate(r, V0, R_D) == pytest.approx(
            desired_course_rate(r, V0, 0.0, R_D), rel=1e-12)


def test_on_the_orbit_with_zero_error_gives_the_tracking_rate():
    # §4.4: u = 4 v0 r_d^3 / (r_d^2 + r^2)^2; at r = r_d: 4 * 20 * 400^3 / (2 * 400^2)^2
    #   = 20 / 400 = 0.05 rad/s
    assert smooth(0.5, R_D, 1.0, 1.0) == pytest.approx(0.05, rel=1e-14)
    for r in (R_T, 350.0, 400.0, 800.0, 5000.0):
        expected = 4 * V0 * R_D ** 3 / (R_D ** 2 + r ** 2) ** 2
        assert smooth(1.0, r, -2.0, -2.0) == pytest.approx(expected, rel=1e-14)


def test_inside_boundary_layer_interpolates():
    # r = r_d: f = 0.25; psi_d - psi = +0.05 (half the layer): g = 0.5 * 1.25 + 0.25 = 0.875
    assert smooth(0.5, R_D, 0.0, 0.05) == pytest.approx(0.875 * W, rel=1e-12)
    # psi_d - psi = -0.05: g = -0.625 + 0.25 = -0.375
    assert smooth(0.5, R_D, 0.0, -0.05) == pytest.approx(-0.375 * W, rel=1e-12)


@HYP
@given(st.floats(-PI, PI), st.floats(0.0, 1e4), st.floats(-PI, PI), st.floats(-PI, PI))
def test_smoothed_equals_bang_bang_outside_the_boundary_layer(gamma, r, psi, psi_d):
    e = heading_error(psi, psi_d)
    if gamma < 0.0 or r < R_T or abs(e) >= EPS:
        # cases 1 and 3 always; case 2 when |psi_e| >= eps (inner sat = +-1: g = 1 + 2f or -1)
        assert smooth(gamma, r, psi, psi_d) == bb(gamma, r, psi, psi_d)
    else:
        # inside the layer the smoothed rate lies between the two bangs and has the sign of g
        assert -W <= smooth(gamma, r, psi, psi_d) <= W


@HYP
@given(st.one_of(st.floats(-PI, PI), st.sampled_from([-PI, PI, 0.0])),
       st.one_of(st.floats(0.0, 1e5), st.sampled_from([0.0, R_T])),
       st.floats(-50.0, 50.0), st.floats(-PI, PI),
       st.one_of(st.floats(0.0, 1.0), st.just(0.0)))
def test_rates_are_finite_and_within_limits(gamma, r, psi, psi_d, eps):
    for u in (bb(gamma, r, psi, psi_d), smooth(gamma, r, psi, psi_d, eps)):
        assert math.isfinite(u) and abs(u) <= W
    assert -PI <= heading_error(psi, psi_d) < PI


@HYP
@given(st.lists(st.tuples(st.floats(-PI, PI), st.floats(0.0, 1e4), st.floats(-10.0, 10.0),
                          st.floats(-PI, PI)), min_size=1, max_size=20))
def test_ufunc_twins_equal_a_loop_over_the_kernel(rows):
    g, r, psi, psi_d = (np.array(c) for c in zip(*rows))
    np.testing.assert_array_equal(bang_bang_heading_rate_u(g, r, psi, psi_d, R_T, W),
                                  [bb(*row) for row in rows])
    np.testing.assert_array_equal(smoothed_heading_rate_u(g, r, psi, psi_d, V0, R_D, R_T, W, EPS),
                                  [smooth(*row) for row in rows])
    np.testing.assert_array_equal(heading_error_u(psi, psi_d),
                                  [heading_error(a, b) for a, b in zip(psi, psi_d)])
    np.testing.assert_array_equal(tracking_feedforward_rate_u(r, V0, R_D),
                                  [tracking_feedforward_rate(ri, V0, R_D) for ri in r])
