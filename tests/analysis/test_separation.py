"""Tests of the separation-error analysis, thesis §5.2.3, eq. (5.11), Theorem 5.1."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize

from standoff.analysis.separation import (
    SeparationRate, course_held_separation_gain, course_held_separation_gain_u,
    predicted_separation_rate, separation_gain, separation_gain_u, separation_matrix)
from standoff.control.airspeed import follower_airspeed
from standoff.guidance.temporal_phase import (
    orbit_desired_heading, orbit_period, orbit_relative_speed, separation_error,
    temporal_phase, temporal_phase_table)
from standoff.models.kinematics import relative_speed

PI = math.pi
V0, DV, R_D, T = 20.0, 5.0, 400.0, (6.0, 0.0)      # Table 5.1
HYP = settings(max_examples=40, deadline=None)


def on_orbit(theta, v, v0, tx, ty):
    """(psi_di, v_ri, v_rdi) of a UAV at clock angle theta on the orbit flying v."""
    psi = orbit_desired_heading(theta + PI / 2, v, tx, ty)
    return psi, relative_speed(v, psi, tx, ty), orbit_relative_speed(theta, v0, tx, ty)


def test_gain_without_moving_target():
    # T = 0, v_i = v0: v_r = v_rd = v0, T_tau = 2 pi r_d / v0, so
    # K = 2 Dv (2 v0) / (T_tau v0 2 v0) = 2 Dv / (T_tau v0) = Dv / (pi r_d) = 5 / (400 pi)
    period = 2 * PI * R_D / V0
    k = separation_gain(V0, V0, DV, 0.3, V0, V0, period, 0.0, 0.0)
    assert k == pytest.approx(DV / (PI * R_D), rel=1e-14)
    assert course_held_separation_gain(0.3, V0, DV, period, 0.0, 0.0) == pytest.approx(
        DV / (PI * R_D), rel=1e-14)


@HYP
@given(theta=st.floats(-PI, PI), frac=st.floats(-1.0, 1.0), ratio=st.floats(0.0, 0.7),
       ang=st.floats(-PI, PI))
def test_gain_reproduces_error_dynamics_at_a_common_heading(theta, frac, ratio, ang):
    # (5.10) on the orbit with the leader at v0: Delta tau_i' = -(2 pi / T_tau)(v_ri - v_rdi)/v_rdi.
    # With v_i = v0 + Dv Delta tau / pi (5.9) and v_ri evaluated at the *same* heading psi_rd
    # (Lemma 5.2's setting), this must equal -K_i Delta tau_i exactly.
    tx, ty = ratio * (V0 - DV) * math.cos(ang), ratio * (V0 - DV) * math.sin(ang)
    period = orbit_period(R_D, V0, tx, ty)
    dtau = frac * PI
    v_i = V0 + DV * dtau / PI
    psi_rd = orbit_desired_heading(theta + PI / 2, V0, tx, ty)
    v_rd = relative_speed(V0, psi_rd, tx, ty)
    v_ri = relative_speed(v_i, psi_rd, tx, ty)
    rate = -(2 * PI / period) * (v_ri - v_rd) / v_rd
    k = separation_gain(v_i, V0, DV, psi_rd, v_ri, v_rd, period, tx, ty)
    assert -k * dtau == pytest.approx(rate, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("theta", [-2.5, -0.4, 0.0, 1.1, 2.9])
def test_course_held_gain_is_the_derivative_along_the_held_course(theta):
    # K = (2 Dv / (T_tau v_rd)) d v_r / d v at v0 with chi_d held: central difference of
    # orbit_relative_speed in v (O(h^2) ~ 1e-10 relative).
    period = orbit_period(R_D, V0, *T)
    h = 1e-4
    dvr_dv = (orbit_relative_speed(theta, V0 + h, *T) - orbit_relative_speed(theta, V0 - h, *T)) / (2 * h)
    v_rd = orbit_relative_speed(theta, V0, *T)
    expected = 2 * DV / (period * v_rd) * dvr_dv
    assert course_held_separation_gain(theta, V0, DV, period, *T) == pytest.approx(expected, rel=1e-8)
    # and the thesis's gain (5.11) at v_i = v0 is the fixed-heading derivative instead
    psi = orbit_desired_heading(theta + PI / 2, V0, *T)
    dvr_dv_heading = (relative_speed(V0 + h, psi, *T) - relative_speed(V0 - h, psi, *T)) / (2 * h)
    assert separation_gain(V0, V0, DV, psi, v_rd, v_rd, period, *T) == pytest.approx(
        2 * DV / (period * v_rd) * dvr_dv_heading, rel=1e-8)


@HYP
@given(n=st.integers(2, 6), ratio=st.floats(0.0, 0.99), ang=st.floats(-PI, PI),
       v0=st.floats(10.0, 40.0), dv_frac=st.floats(0.05, 0.6), seed=st.integers(0, 2**31))
def test_matrix_has_positive_diagonal_under_assumption_5_2(n, ratio, ang, v0, dv_frac, seed):
    # GIVEN Assumption 5.2 (v0 - Dv > |T|), UAVs anywhere on the orbit with v_i in [v0 - Dv,
    # v0 + Dv]; WHEN A of (5.11) is built THEN it is lower bidiagonal with K_i > 0 on the
    # diagonal and -K_{i-1} below it, so -A is Hurwitz (eigenvalues = diagonal).
    dv = dv_frac * v0
    t = ratio * (v0 - dv)
    tx, ty = t * math.cos(ang), t * math.sin(ang)
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-PI, PI, n)
    v = rng.uniform(v0 - dv, v0 + dv, n)
    v[0] = v0
    cols = np.array([on_orbit(th, vi, v0, tx, ty) for th, vi in zip(theta, v)])
    period = orbit_period(R_D, v0, tx, ty)
    a = separation_matrix(v, v0, dv, cols[:, 0], cols[:, 1], cols[:, 2], period, tx, ty)
    assert a.shape == (n - 1, n - 1)
    diag = np.diag(a)
    assert np.all(diag > 0.0)
    np.testing.assert_array_equal(np.diag(a, -1), -diag[:-1])
    assert np.count_nonzero(a) == (n - 1) + (n - 2)
    assert np.all(np.linalg.eigvals(a).real > 0.0)


def test_matrix_worked_example_and_batch_equals_loop():
    # three UAVs, T = 0, v = (v0, v0, v0): K_2 = K_3 = Dv / (pi r_d) = k
    # A = [[k, 0], [-k, k]]
    period = 2 * PI * R_D / V0
    k = DV / (PI * R_D)
    ones = np.ones(3)
    a = separation_matrix(V0 * ones, V0, DV, np.zeros(3), V0 * ones, V0 * ones, period, 0.0, 0.0)
    np.testing.assert_allclose(a, [[k, 0.0], [-k, k]], rtol=1e-14)
    rng = np.random.default_rng(2)
    v = rng.uniform(16, 24, (5, 4))
    psi = rng.uniform(-PI, PI, (5, 4))
    vr = rng.uniform(14, 26, (5, 4))
    vrd = rng.uniform(14, 26, (5, 4))
    batch = separation_matrix(v, V0, DV, psi, vr, vrd, 130.0, *T)
    for b in range(5):
        np.testing.assert_array_equal(batch[b], separation_matrix(v[b], V0, DV, psi[b], vr[b],
                                                                  vrd[b], 130.0, *T))
    loop = np.vectorize(separation_gain)(v, V0, DV, psi, vr, vrd, 130.0, *T)
    np.testing.assert_array_equal(separation_gain_u(v, V0, DV, psi, vr, vrd, 130.0, *T), loop)
    th = rng.uniform(-PI, PI, (5, 4))
    loop = np.vectorize(course_held_separation_gain)(th, V0, DV, 130.0, *T)
    np.testing.assert_array_equal(course_held_separation_gain_u(th, V0, DV, 130.0, *T), loop)


def test_predicted_rate_without_moving_target():
    r = predicted_separation_rate(V0, DV, R_D, 0.0, 0.0)
    k = DV / (PI * R_D)                       # constant along the orbit when T = 0
    assert isinstance(r, SeparationRate)
    for value in (r.min_gain, r.max_gain, r.clock_angle_mean_gain, r.time_mean_gain,
                  r.course_held_time_mean_gain):
        assert value == pytest.approx(k, rel=1e-12)
    assert r.period == pytest.approx(2 * PI * R_D / V0, rel=1e-13)


def test_predicted_rate_against_independent_quadrature():
    # Closed forms written here: chi = theta + pi/2, T_perp = T_y cos chi - T_x sin chi,
    # T_par = T . e_chi, c = (v0^2 - T_perp^2)^(1/2), v_rd = c - T_par;
    # thesis gain at v0: K = (2 Dv / (T_tau v_rd)) c / v0, course-held: (2 Dv/(T_tau v_rd)) v0 / c.
    tx, ty = T

    def parts(th):
        chi = th + PI / 2
        tp = ty * math.cos(chi) - tx * math.sin(chi)
        c = math.sqrt(V0**2 - tp**2)
        return c, c - (tx * math.cos(chi) + ty * math.sin(chi))

    period = integrate.quad(lambda th: R_D / parts(th)[1], 0, 2 * PI, epsabs=0, epsrel=1e-13)[0]
    k = lambda th: 2 * DV / (period * parts(th)[1]) * parts(th)[0] / V0
    kh = lambda th: 2 * DV / (period * parts(th)[1]) * V0 / parts(th)[0]
    w = lambda th: R_D / parts(th)[1] / period          # dt / T_tau per radian
    r = predicted_separation_rate(V0, DV, R_D, tx, ty)
    assert r.period == pytest.approx(period, rel=1e-11)
    assert r.clock_angle_mean_gain == pytest.approx(
        integrate.quad(k, 0, 2 * PI, epsrel=1e-12)[0] / (2 * PI), rel=1e-10)
    assert r.time_mean_gain == pytest.approx(
        integrate.quad(lambda th: k(th) * w(th), 0, 2 * PI, epsrel=1e-12)[0], rel=1e-10)
    assert r.course_held_time_mean_gain == pytest.approx(
        integrate.quad(lambda th: kh(th) * w(th), 0, 2 * PI, epsrel=1e-12)[0], rel=1e-10)
    grid = np.linspace(0, 2 * PI, 20001)
    ks = np.array([k(th) for th in grid])
    assert r.min_gain == pytest.approx(ks.min(), rel=1e-6)
    assert r.max_gain == pytest.approx(ks.max(), rel=1e-6)


def test_on_orbit_leader_follower_decays_at_the_course_held_rate():
    # Theorem 5.1 on the orbit (t > T_f): leader at v0, follower at (5.9), both with the
    # relative course held (Assumption 5.1), so r theta' = v_r(theta, v) with r = r_d.
    # Small error => Delta tau(t) ~ Delta tau(0) exp(-K_bar t) with K_bar the lap average
    # in time of the course-held gain; the thesis's (fixed-heading) K is 4.5 % slower here,
    # so a 0.5 % tolerance tells the two apart (measured: 0.014 % off).
    tx, ty = T
    td = 2 * PI / 3
    table = temporal_phase_table(R_D, V0, tx, ty)
    rate = predicted_separation_rate(V0, DV, R_D, tx, ty)

    def error(th1, th2):
        return separation_error(temporal_phase(th1, table), temporal_phase(th2, table), td)

    def rhs(t, y):
        v2 = follower_airspeed(V0, DV, error(y[0], y[1]), R_D, R_D, R_D)
        return [orbit_relative_speed(y[0], V0, tx, ty) / R_D,
                orbit_relative_speed(y[1], v2, tx, ty) / R_D]

    th1 = 1.0
    th2 = optimize.brentq(lambda th: error(th1, th) - 0.02, th1 - 2 * PI / 3 - 0.5,
                          th1 - 2 * PI / 3 + 0.1)
    t_end = 3 * rate.period
    sol = integrate.solve_ivp(rhs, (0, t_end), [th1, th2], rtol=1e-10, atol=1e-12)
    measured = -math.log(error(*sol.y[:, -1]) / 0.02) / t_end
    assert measured == pytest.approx(rate.course_held_time_mean_gain, rel=0.005)
    assert abs(measured / rate.time_mean_gain - 1.0) > 0.02
