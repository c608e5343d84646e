"""Tests of the temporal phase, thesis §5.2.1-§5.2.2, eqs. (5.3)-(5.6).

Expected values are worked out by hand or by an independent closed form of v_rd written
here from the law of cosines, never taken from the code under test.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from standoff.guidance.temporal_phase import (
    DEFAULT_TABLE_SIZE, orbit_desired_heading, orbit_desired_heading_u, orbit_period,
    orbit_relative_speed, orbit_relative_speed_u, separation_error, separation_error_u,
    temporal_phase, temporal_phase_table, temporal_phase_u)
from standoff.models.kinematics import relative_course, relative_speed

PI = math.pi
V0, R_D = 20.0, 400.0          # Table 5.1
HYP = settings(max_examples=60, deadline=None)


def vrd_law_of_cosines(theta, v, tx, ty):
    """Independent v_rd: the airspeed vector is v_r e_chi + T with chi = theta + pi/2, so
    v^2 = v_r^2 + |T|^2 + 2 v_r |T| cos(beta), beta = angle(T) - chi (law of cosines);
    the positive root is v_r = -|T| cos(beta) + (v^2 - |T|^2 sin^2(beta))^(1/2)."""
    t = math.hypot(tx, ty)
    beta = math.atan2(ty, tx) - (theta + PI / 2)
    return -t * math.cos(beta) + math.sqrt(v * v - (t * math.sin(beta)) ** 2)


def tau_reference(theta, v, tx, ty):
    """(5.4) by adaptive quadrature of the closed form, branches written out."""
    f = lambda s: R_D / vrd_law_of_cosines(s, v, tx, ty)
    period = integrate.quad(f, 0.0, 2 * PI, epsabs=0.0, epsrel=1e-13, limit=400)[0]
    upper = theta + 2 * PI if theta < 0.0 else theta
    return 2 * PI / period * integrate.quad(f, 0.0, upper, epsabs=0.0, epsrel=1e-13,
                                            limit=400)[0] - PI


def circular_gap(a, b):
    return abs((a - b + PI) % (2 * PI) - PI)


WINDS = [(6.0, 0.0), (-4.0, 9.0), (0.0, -14.0)]   # |T| = 6 (Table 5.1), 9.85, 14 m/s
TABLES = {w: temporal_phase_table(R_D, V0, *w) for w in WINDS + [(0.0, 0.0)]}


# ----------------------------------------------------------------------------- (5.3)
@HYP
@given(chi=st.floats(-PI, PI), v=st.floats(5.0, 40.0), ratio=st.floats(0.0, 0.95),
       ang=st.floats(-PI, PI))
def test_desired_heading_flies_the_desired_course(chi, v, ratio, ang):
    # GIVEN |T| < v (Lemma 5.1) WHEN psi_d = (5.3) THEN the relative velocity of (2.5)
    # points along chi_d, with positive relative speed.
    tx, ty = ratio * v * math.cos(ang), ratio * v * math.sin(ang)
    psi = orbit_desired_heading(chi, v, tx, ty)
    assert -PI <= psi < PI
    assert circular_gap(relative_course(v, psi, tx, ty), chi) < 1e-9
    along = v * math.cos(psi) * math.cos(chi) + v * math.sin(psi) * math.sin(chi) \
        - (tx * math.cos(chi) + ty * math.sin(chi))
    assert along > 0.0


def test_desired_heading_worked_example():
    # chi_d = pi/2 (north), v = 20, T = (6, 0): arcsin((0 - 6 * 1) / 20) = -0.3047 rad,
    # psi_d = pi/2 - asin(0.3): the UAV crabs west to cancel the eastward T.
    assert orbit_desired_heading(PI / 2, 20.0, 6.0, 0.0) == pytest.approx(PI / 2 - math.asin(0.3),
                                                                          abs=1e-15)
    # T = 0: psi_d = chi_d, wrapped: chi_d = pi -> -pi.
    assert orbit_desired_heading(PI, 20.0, 0.0, 0.0) == -PI


# ------------------------------------------------------------------ v_rd and T_tau
@pytest.mark.parametrize("wind", WINDS)
def test_orbit_relative_speed_matches_law_of_cosines(wind):
    for th in np.linspace(-PI, PI, 37):
        assert orbit_relative_speed(th, V0, *wind) == pytest.approx(
            vrd_law_of_cosines(th, V0, *wind), rel=1e-13)


def test_orbit_relative_speed_worked_example():
    # theta = 0: chi_d = pi/2 (north) with T = (6, 0) perpendicular: v_rd = sqrt(20^2 - 6^2) = 19.08;
    # theta = pi/2: chi_d = pi (west), T along -e_chi: v_rd = 20 + 6 = 26 (head-on into T).
    assert orbit_relative_speed(0.0, 20.0, 6.0, 0.0) == pytest.approx(math.sqrt(364.0), rel=1e-14)
    assert orbit_relative_speed(PI / 2, 20.0, 6.0, 0.0) == pytest.approx(26.0, rel=1e-14)
    assert orbit_relative_speed(-PI / 2, 20.0, 6.0, 0.0) == pytest.approx(14.0, rel=1e-14)


def test_period_without_moving_target_is_circumference_over_airspeed():
    # T = 0: v_rd = v0 everywhere, T_tau = 2 pi r_d / v0 = 2 pi 400 / 20 = 125.66 s.
    assert orbit_period(R_D, V0, 0.0, 0.0) == pytest.approx(2 * PI * R_D / V0, rel=1e-13)


@pytest.mark.parametrize("wind", WINDS)
def test_period_against_independent_quadrature(wind):
    expected = integrate.quad(lambda th: R_D / vrd_law_of_cosines(th, V0, *wind), 0.0, 2 * PI,
                              epsabs=0.0, epsrel=1e-13)[0]
    assert orbit_period(R_D, V0, *wind) == pytest.approx(expected, rel=1e-11)
    # T_tau > 2 pi r_d / v0 when T != 0: the harmonic mean of v_rd is at most its mean, and
    # mean(v_rd) = mean((v0^2 - T_perp^2)^(1/2)) - mean(T_par) = mean(sqrt(...)) - 0 < v0.
    assert orbit_period(R_D, V0, *wind) > 2 * PI * R_D / V0


@pytest.mark.parametrize("bad", [dict(standoff_radius=0.0), dict(airspeed=6.0),
                                 dict(airspeed=5.0)])
def test_period_and_table_reject_infeasible_orbits(bad):
    args = dict(standoff_radius=R_D, airspeed=V0, tx=6.0, ty=0.0) | bad
    with pytest.raises(ValueError):
        orbit_period(**args)
    with pytest.raises(ValueError):
        temporal_phase_table(**args)
    with pytest.raises(ValueError):
        temporal_phase_table(R_D, V0, 6.0, 0.0, n=4096)      # even: theta = 0 not a node


# ---------------------------------------------------------------------------- (5.4)
def test_zero_wind_temporal_phase_is_space_phase_per_branches():
    # T = 0: v_rd = v0, T_tau = 2 pi r_d / v0, so (2 pi / T_tau) int_0^a r_d / v0 = a and
    #   theta in [-pi, 0): tau = (theta + 2 pi) - pi = theta + pi,
    #   theta in [0,  pi): tau = theta - pi.
    table = TABLES[(0.0, 0.0)]
    for th in np.concatenate((np.linspace(-PI, -1e-6, 301), np.linspace(0.0, PI - 1e-6, 301))):
        expected = th + PI if th < 0.0 else th - PI
        assert temporal_phase(th, table) == pytest.approx(expected, abs=1e-9)
    assert temporal_phase(0.0, table) == -PI                   # tau(0) = -pi exactly
    assert temporal_phase(-PI, table) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("wind", WINDS)
def test_temporal_phase_against_independent_quadrature(wind):
    # Accuracy claim of the table: < 1e-9 rad (measured ~1e-13) at random clock angles.
    table = TABLES[wind]
    rng = np.random.default_rng(5)
    for th in rng.uniform(-PI, PI, 40):
        assert circular_gap(temporal_phase(th, table), tau_reference(th, V0, *wind)) < 1e-9


@pytest.mark.parametrize("wind", WINDS + [(0.0, 0.0)])
def test_temporal_phase_monotone_on_each_branch_and_in_range(wind):
    table = TABLES[wind]
    neg = np.linspace(-PI, 0.0, 20001)[:-1]      # [-pi, 0)
    pos = np.linspace(0.0, PI, 20001)[:-1]       # [0, pi)
    for branch in (neg, pos):
        tau = temporal_phase_u(branch, table)
        assert np.all(np.diff(tau) > 0.0)
        assert np.all((tau >= -PI) & (tau < PI))
    # the jump of (5.4) at theta = 0: tau(0-) -> pi, tau(0) = -pi; continuous at +-pi
    assert temporal_phase(-1e-12, table) == pytest.approx(PI, abs=1e-9)
    assert temporal_phase(0.0, table) == -PI
    assert temporal_phase(PI - 1e-12, table) == pytest.approx(temporal_phase(-PI, table), abs=1e-9)
    assert temporal_phase(PI, table) == temporal_phase(-PI, table)   # atan2 may return +pi


@pytest.mark.parametrize("wind", WINDS)
def test_temporal_phase_derivative_is_normalised_inverse_relative_speed(wind):
    # d tau / d theta = (2 pi / T_tau) r_d / v_rd(theta), from (5.4) by the fundamental theorem.
    table = TABLES[wind]
    n = table.size
    h = 2 * PI / (n - 1)
    period = integrate.quad(lambda th: R_D / vrd_law_of_cosines(th, V0, *wind), 0.0, 2 * PI,
                            epsabs=0.0, epsrel=1e-13)[0]
    for k in range(1, n - 1, 97):
        th = -PI + k * h
        slope = 2 * PI / period * R_D / vrd_law_of_cosines(th, V0, *wind)
        # central difference of the table: O(h^2 / 6 tau''') ~ 1e-6
        assert (table[k + 1] - table[k - 1]) / (2 * h) == pytest.approx(slope, abs=1e-5)
        if abs(th) > 1e-3:       # central difference of the kernel, away from the jump at 0
            d = 1e-5
            fd = (temporal_phase(th + d, table) - temporal_phase(th - d, table)) / (2 * d)
            assert fd == pytest.approx(slope, abs=1e-7)


def test_table_is_the_continuous_lift():
    # lift(-pi) = lift(pi) - 2 pi, lift(0) = -pi, strictly increasing, default size
    table = TABLES[(6.0, 0.0)]
    assert table.shape == (DEFAULT_TABLE_SIZE,) and table.dtype == np.float64
    assert table[-1] - table[0] == pytest.approx(2 * PI, abs=1e-12)
    assert table[(table.size - 1) // 2] == -PI
    assert np.all(np.diff(table) > 0.0)


# ---------------------------------------------------------------------------- (5.6)
def test_separation_error_worked_examples():
    td = 2 * PI / 3
    # ahead at -2.0, self at the desired place <-2.0 - 2pi/3> = -4.094 + 2pi = 2.189:
    # the raw difference -2 - 2.189 - 2.094 = -2 pi, wrapped to 0.
    self_tau = -2.0 - td + 2 * PI
    assert separation_error(-2.0, self_tau, td) == pytest.approx(0.0, abs=1e-12)
    # 0.5 rad behind the desired place: error +0.5 (speed up, Remark 5.7)
    assert separation_error(-2.0, self_tau - 0.5, td) == pytest.approx(0.5, abs=1e-12)
    assert separation_error(1.0, 0.0, 0.0) == pytest.approx(1.0, abs=1e-15)
    # antipodal: raw pi wraps to -pi (half-open [-pi, pi))
    assert separation_error(PI / 2, -PI / 2, 0.0) == -PI


@HYP
@given(a=st.floats(-PI, PI), b=st.floats(-PI, PI), d=st.floats(0.0, 2 * PI))
def test_separation_error_range(a, b, d):
    e = separation_error(a, b, d)
    assert -PI <= e < PI
    assert circular_gap(e, a - b - d) < 1e-12


# --------------------------------------------------------------- finiteness, twins
FINITE = st.floats(-1e6, 1e6)


@HYP
@given(chi=FINITE, v=st.floats(0.0, 1e3), tx=FINITE, ty=FINITE, th=st.floats(-1e9, 1e9))
def test_finite_over_the_whole_domain(chi, v, tx, ty, th):
    # includes v = 0 and |T| >= v, where the arcsin argument is clipped
    assert math.isfinite(orbit_desired_heading(chi, v, tx, ty))
    assert math.isfinite(orbit_relative_speed(chi, v, tx, ty))
    tau = temporal_phase(th, TABLES[(-4.0, 9.0)])
    assert math.isfinite(tau) and -PI <= tau < PI
    assert math.isfinite(separation_error(chi, tx, ty))


def test_ufunc_twins_equal_loops_over_the_scalar_kernel():
    rng = np.random.default_rng(11)
    chi = rng.uniform(-4, 4, (3, 5))
    v = rng.uniform(8, 30, (3, 5))
    tx, ty = rng.uniform(-7, 7, (2, 3, 5))
    loop = np.vectorize(orbit_desired_heading)(chi, v, tx, ty)
    np.testing.assert_array_equal(orbit_desired_heading_u(chi, v, tx, ty), loop)
    loop = np.vectorize(orbit_relative_speed)(chi, v, tx, ty)
    np.testing.assert_array_equal(orbit_relative_speed_u(chi, v, tx, ty), loop)
    loop = np.vectorize(separation_error)(chi, v, tx)
    np.testing.assert_array_equal(separation_error_u(chi, v, tx), loop)
    table = TABLES[(6.0, 0.0)]
    loop = np.array([[temporal_phase(c, table) for c in row] for row in chi])
    np.testing.assert_array_equal(temporal_phase_u(chi, table), loop)
    # and the kernel reuses (2.6): v_rd is relative_speed at the (5.3) heading
    assert orbit_relative_speed(0.3, 20.0, 6.0, 0.0) == relative_speed(
        20.0, orbit_desired_heading(0.3 + PI / 2, 20.0, 6.0, 0.0), 6.0, 0.0)
