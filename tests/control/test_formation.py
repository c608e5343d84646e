"""Tests of the leader and follower heading-rate controllers, thesis §6.3, eqs. (6.36)-(6.46)
(control.formation)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.control.formation import (
    MIN_COURSE_RATE_GAIN, follower_heading_rate, follower_heading_rate_u, follower_relative_motion,
    formation_course_rate, formation_course_rate_u, formation_lyapunov, formation_lyapunov_rate,
    formation_lyapunov_rate_u, formation_lyapunov_u, formation_spacing_airspeed, leader_course_rate_saturated,
    leader_course_rate_saturated_u, leader_course_rate_sliding, leader_course_rate_sliding_u,
    leader_heading_rate, leader_heading_rate_u, saturated_follower_heading_rate,
    saturated_follower_heading_rate_u)
from standoff.guidance.temporal_phase import orbit_period, orbit_relative_speed, temporal_phase_table
from standoff.models.kinematics import course_rate_gain

PI = math.pi
HYP = settings(max_examples=150, deadline=None)
V1, VI, W1, WMAX, MU, DW, K1 = 8.0, 20.0, 0.1, 0.5, 50.0, 5.0, 5.0      # Table 6.1
angle = st.floats(-20.0, 20.0)
coord = st.floats(-1e5, 1e5)


def test_leader_laws_6_36_and_6_38_by_hand_with_wrapped_error():
    # chi_1 = 3.0, chi_1^d = -3.0: wrapped error 6 - 2 pi = -0.2832 -> turn positive (+w_1^0),
    # the short way across the +-pi cut (unwrapped, 6.0 > 0 would turn the long way).
    assert leader_course_rate_sliding(3.0, -3.0, W1) == pytest.approx(W1)
    assert leader_course_rate_saturated(3.0, -3.0, W1, MU) == pytest.approx(W1)
    # error 0.01 rad: sat(50 * 0.01) = 0.5 -> -0.05 rad/s
    assert leader_course_rate_saturated(0.51, 0.5, W1, MU) == pytest.approx(-0.05)
    assert leader_course_rate_sliding(0.5, 0.5, W1) == 0.0
    # u_1 = chi_1'/lambda_u (6.28): lambda = 0.8 -> -0.05/0.8; lambda = 0.2 is floored at 1/2
    assert leader_heading_rate(0.51, 0.5, 0.8, W1, MU, WMAX) == pytest.approx(-0.0625)
    assert leader_heading_rate(0.51, 0.5, 0.2, W1, MU, WMAX) == pytest.approx(-0.1)
    assert leader_heading_rate(0.51, 0.5, -3.0, W1, MU, 0.05) == pytest.approx(-0.05)
    assert MIN_COURSE_RATE_GAIN == 0.5


def _chi(psi_i, psi_1):
    return math.atan2(VI * math.sin(psi_i) - V1 * math.sin(psi_1),
                      VI * math.cos(psi_i) - V1 * math.cos(psi_1))


def test_heading_rate_6_41_produces_the_requested_course_rate():
    # psi_i' of (6.41) and psi_1' = u_1 must give d chi_i/dt = chi_i' (central differences of
    # chi_i = atan2(v_i sin psi_i - v_1 sin psi_1, ...)); also equal to (6.41) as printed.
    rng = np.random.default_rng(7)
    for _ in range(500):
        psi_i, psi_1 = rng.uniform(-PI, PI, 2)
        c = rng.uniform(-1, 1)
        u1 = rng.uniform(-0.2, 0.2)
        w = follower_heading_rate(c, VI, psi_i, V1, psi_1, u1)
        h = 1e-6
        d = (_chi(psi_i + h * w, psi_1 + h * u1) - _chi(psi_i - h * w, psi_1 - h * u1)) / (2 * h)
        assert d == pytest.approx(c, abs=1e-6)
        chi = _chi(psi_i, psi_1)
        vi1 = math.hypot(VI * math.cos(psi_i) - V1 * math.cos(psi_1),
                         VI * math.sin(psi_i) - V1 * math.sin(psi_1))
        printed = (vi1 * c + V1 * u1 * math.cos(chi - psi_1)) / (VI * math.cos(chi - psi_i))
        assert w == pytest.approx(printed, rel=1e-9, abs=1e-12)
        assert follower_relative_motion(VI, psi_i, V1, psi_1) == pytest.approx((vi1, chi))


def test_course_rate_6_42_and_lyapunov_6_46_by_hand():
    # on the orbit: follower at leader + r_c (sin chi, -cos chi) -> V = 0, s = 0, chi' = v_i1 / r_c
    rc, chi = 100.0, 0.7
    x, y = rc * math.sin(chi), -rc * math.cos(chi)
    assert formation_lyapunov(x, y, chi, rc) == pytest.approx(0.0, abs=1e-20)
    assert formation_course_rate(x, y, chi, 12.0, rc, DW, K1) == pytest.approx(0.12)
    # (x, y) = (100, 0), chi = 0: V = 100^2 + 100^2; s = 100 -> chi' = (12 + 5 tanh(500))/100 = 0.17
    assert formation_lyapunov(100.0, 0.0, 0.0, rc) == pytest.approx(2e4)
    assert formation_course_rate(100.0, 0.0, 0.0, 12.0, rc, DW, K1) == pytest.approx(0.17)
    assert formation_lyapunov_rate(100.0, 0.0, 0.0, DW, K1) == pytest.approx(-2 * 5 * 100 * 1.0)


def test_lyapunov_rate_along_the_unsaturated_closed_loop():
    # dV/dt by central differences along the kinematics with psi_i' from (6.41)-(6.42) equals
    # -2 delta_w s tanh(k_1 s) <= 0 (after (6.46)), whatever the leader's heading rate u_1.
    rng = np.random.default_rng(9)
    rc = 100.0
    checked = 0
    for _ in range(400):
        x, y = rng.uniform(-300, 300, 2)
        psi_i, psi_1 = rng.uniform(-PI, PI, 2)
        u1 = rng.uniform(-0.2, 0.2)
        vi1, chi = follower_relative_motion(VI, psi_i, V1, psi_1)
        w = follower_heading_rate(formation_course_rate(x, y, chi, vi1, rc, DW, K1), VI, psi_i, V1,
                                  psi_1, u1)

        def v_at(h):
            xx = x + h * (VI * math.cos(psi_i) - V1 * math.cos(psi_1))
            yy = y + h * (VI * math.sin(psi_i) - V1 * math.sin(psi_1))
            return formation_lyapunov(xx, yy, _chi(psi_i + h * w, psi_1 + h * u1), rc)

        h = 1e-5
        dv = (v_at(h) - v_at(-h)) / (2 * h)
        want = formation_lyapunov_rate(x, y, chi, DW, K1)
        assert dv == pytest.approx(want, rel=1e-5, abs=1e-4)
        assert want <= 0.0
        checked += 1
    assert checked == 400


def test_circular_orbit_feasibility_under_w_max():
    # On the orbit (s = 0) with u_1 = 0, (6.41)-(6.42) need psi_i' = v_i1^2 / (r_c v_i) ... at
    # psi_i - psi_1 = pi: v_i1 = 28, psi_i' = 28^2 / (20 r_c) = 39.2 / r_c: 0.392 rad/s at
    # r_c = 100 (< w_max = 0.5) but 0.784 at r_c = 50 (> w_max): scenario three is infeasible.
    for rc, want in ((100.0, 0.392), (50.0, 0.784)):
        vi1, chi = follower_relative_motion(VI, PI, V1, 0.0)
        c = formation_course_rate(rc * math.sin(chi), -rc * math.cos(chi), chi, vi1, rc, DW, K1)
        assert follower_heading_rate(c, VI, PI, V1, 0.0, 0.0) == pytest.approx(want, rel=1e-12)


@HYP
@given(x=coord, y=coord, psi_i=angle, psi_1=angle, u1=st.floats(-10, 10),
       rc=st.floats(1.0, 1e4), zero=st.booleans())
def test_follower_controller_is_finite_and_bounded(x, y, psi_i, psi_1, u1, rc, zero):
    if zero:                       # follower exactly on the leader
        x = y = 0.0
    u = saturated_follower_heading_rate(x, y, VI, psi_i, V1, psi_1, u1, rc, DW, K1, WMAX)
    assert math.isfinite(u) and abs(u) <= WMAX
    # also if the assumption v_i > v_1 is broken (denominator floored)
    u = saturated_follower_heading_rate(x, y, V1, psi_i, VI, psi_1, u1, rc, DW, K1, WMAX)
    assert math.isfinite(u) and abs(u) <= WMAX


@HYP
@given(chi=angle, chi_d=angle, psi=angle, sx=st.floats(-50, 50), sy=st.floats(-50, 50))
def test_leader_controller_is_finite_for_any_velocity_estimate(chi, chi_d, psi, sx, sy):
    # including estimates ||v_s_hat|| >= v_1, where lambda_u vanishes or turns negative
    lam = course_rate_gain(V1, psi, sx, sy)
    u = leader_heading_rate(chi, chi_d, lam, W1, MU, WMAX)
    assert math.isfinite(u) and abs(u) <= min(W1 / MIN_COURSE_RATE_GAIN, WMAX) + 1e-15


def test_ufunc_twins_equal_loops():
    rng = np.random.default_rng(4)
    a, b, c, d = rng.uniform(-4, 4, (4, 3, 5))
    x, y = rng.uniform(-200, 200, (2, 3, 5))
    lam = rng.uniform(0.1, 3, (3, 5))
    np.testing.assert_array_equal(leader_course_rate_sliding_u(a, b, W1),
                                  np.vectorize(leader_course_rate_sliding)(a, b, W1))
    np.testing.assert_array_equal(leader_course_rate_saturated_u(a, b, W1, MU),
                                  np.vectorize(leader_course_rate_saturated)(a, b, W1, MU))
    np.testing.assert_array_equal(leader_heading_rate_u(a, b, lam, W1, MU, WMAX),
                                  np.vectorize(leader_heading_rate)(a, b, lam, W1, MU, WMAX))
    np.testing.assert_array_equal(formation_course_rate_u(x, y, a, 15.0, 100.0, DW, K1),
                                  np.vectorize(formation_course_rate)(x, y, a, 15.0, 100.0, DW, K1))
    np.testing.assert_array_equal(follower_heading_rate_u(c, VI, a, V1, b, d * 0.05),
                                  np.vectorize(follower_heading_rate)(c, VI, a, V1, b, d * 0.05))
    np.testing.assert_array_equal(
        saturated_follower_heading_rate_u(x, y, VI, a, V1, b, d * 0.05, 100.0, DW, K1, WMAX),
        np.vectorize(saturated_follower_heading_rate)(x, y, VI, a, V1, b, d * 0.05, 100.0, DW, K1,
                                                      WMAX))
    np.testing.assert_array_equal(formation_lyapunov_u(x, y, a, 100.0),
                                  np.vectorize(formation_lyapunov)(x, y, a, 100.0))
    np.testing.assert_array_equal(formation_lyapunov_rate_u(x, y, a, DW, K1),
                                  np.vectorize(formation_lyapunov_rate)(x, y, a, DW, K1))


# --------------------------------------------------------------------------- spacing (ours)
RC = 100.0


def _orbit_point(theta, psi_1):
    """Position on the orbit r_c around the leader [m], clock angle theta measured from psi_1."""
    return RC * math.cos(theta + psi_1), RC * math.sin(theta + psi_1)


def _angle_after(theta0, seconds):
    """Clock angle reached from theta0 after ``seconds`` on the orbit (leader straight along x,
    follower at v_i): theta' = v_rd(theta) / r_c, integrated by scipy, not by the table."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda t, th: [orbit_relative_speed(th[0], VI, V1, 0.0) / RC], (0.0, seconds),
                    [theta0], rtol=1e-12, atol=1e-12)
    return sol.y[0, -1]


@pytest.mark.parametrize("psi_1", [0.0, 1.0, -2.5])
@pytest.mark.parametrize("theta_self", [-2.0, 0.3, 2.9])
def test_spacing_is_zero_one_temporal_separation_apart(psi_1, theta_self):
    # GIVEN a leader flying straight at v_1 with heading psi_1 and two followers on the orbit r_c,
    # the one ahead reached from this one's clock angle in exactly T_tau / 3 (integrated
    # independently), THEN Delta tau = 0 for tau_d = 2 pi / 3 and the command is v_i; a lag
    # (this one 0.2 rad behind that) gives Delta tau > 0 and a faster command (Remark 5.7).
    table = temporal_phase_table(RC, VI, V1, 0.0)
    theta_ahead = _angle_after(theta_self, orbit_period(RC, VI, V1, 0.0) / 3.0)
    ax, ay = _orbit_point(theta_ahead, psi_1)
    sx, sy = _orbit_point(theta_self, psi_1)
    v, dtau = formation_spacing_airspeed(ax, ay, sx, sy, psi_1, table, 2 * PI / 3, VI, 4.0, RC)
    assert abs(dtau) < 1e-9 and v == pytest.approx(VI, abs=1e-8)
    bx, by = _orbit_point(theta_self - 0.2, psi_1)
    v_lag, dtau_lag = formation_spacing_airspeed(ax, ay, bx, by, psi_1, table, 2 * PI / 3, VI,
                                                 4.0, RC)
    assert dtau_lag > 0.1 and VI < v_lag <= VI + 4.0


@settings(max_examples=150, deadline=None)
@given(coord, coord, coord, coord, angle)
def test_spacing_airspeed_is_finite(ax, ay, sx, sy, psi_1):
    # singular points included: followers on the leader (0, 0) or on each other
    table = temporal_phase_table(RC, VI, V1, 0.0)
    v, dtau = formation_spacing_airspeed(ax, ay, sx, sy, psi_1, table, PI / 2, VI, 4.0, RC)
    assert math.isfinite(v) and -PI <= dtau < PI


def _follower_offset_after(gain, seconds, offset=10.0, dt=0.01):
    """sqrt(V) of (6.46) after ``seconds`` for a follower started on the circle r_c + offset
    around a leader flying straight (heading 0), RK4 on (2.1) with the controller of (6.41)-(6.42)
    (Table 6.1 but k_1 = ``gain``)."""
    def rates(s):
        u = saturated_follower_heading_rate(s[3] - s[0], s[4] - s[1], VI, s[5], V1, 0.0, 0.0, RC,
                                            DW, gain, WMAX)
        return np.array([V1, 0.0, 0.0, VI * math.cos(s[5]), VI * math.sin(s[5]), u])

    s = np.array([0.0, 0.0, 0.0, 0.0, -(RC + offset), 0.0])   # right of the leader, heading east
    for _ in range(int(round(seconds / dt))):
        a = rates(s)
        b = rates(s + 0.5 * dt * a)
        c = rates(s + 0.5 * dt * b)
        d = rates(s + dt * c)
        s = s + dt / 6.0 * (a + 2 * b + 2 * c + d)
    _, chi = follower_relative_motion(VI, s[5], V1, 0.0)
    return math.sqrt(formation_lyapunov(s[3] - s[0], s[4] - s[1], chi, RC))


def test_concentric_circle_is_a_slow_manifold_not_an_unstable_point():
    # The thesis calls the set V' = 0, V != 0 an unstable equilibrium (after (6.46)). GIVEN a
    # follower 10 m outside r_c on the concentric circle THEN with Table 6.1's k_1 = 5 it stays
    # near such a circle: the centre c_i keeps rotating with the follower and |c_i| decays only as
    # exp(-t <v_i1^2> / (d^2 delta_w k_1)), <v_i1^2> = v_i^2 + v_1^2, d = r_c + 10 (docs/notes.md);
    # with a small gain k_1 = 0.05 /m, c_i -> 0 within 200 s.
    d = RC + 10.0
    predicted = 10.0 * math.exp(-200.0 * (VI ** 2 + V1 ** 2) / (d * d * DW * K1))
    assert _follower_offset_after(K1, 200.0) == pytest.approx(predicted, rel=0.15)
    assert _follower_offset_after(0.05, 200.0) < 0.01
