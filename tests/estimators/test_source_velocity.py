"""Tests of the adaptive source-velocity observer (6.16)/(6.21) and the bounds (6.22), (6.27),
thesis §6.2.2 (estimators.source_velocity). The observer is integrated here by an RK4 written
in the test, independent of the simulator."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.estimators.source_velocity import (
    DEFAULT_LINEAR_GAIN, DEFAULT_SIGN_GAIN, observer_lyapunov, observer_lyapunov_u,
    observer_rates, sign_gain_requirement, sign_gain_requirement_u, velocity_error_bound,
    velocity_error_bound_u)

HYP = settings(max_examples=100, deadline=None)
VS = np.array([2.0, 4.0])          # Table 6.1
finite = st.floats(-1e6, 1e6)


def test_observer_rates_by_hand():
    # G = (0.4, 0.1), leader velocity (8, 0), v_hat = 0, f_1 = 600, f_hat = 590, L = 1, k = 0.4:
    # Delta f = 10; f_hat' = 0.4*8 + 0.1*0 + 1*10 + 0.4*1 = 13.6; v_hat' = -10 (0.4, 0.1).
    assert observer_rates(8.0, 0.0, 600.0, 0.4, 0.1, 590.0, 0.0, 0.0, 1.0, 0.4) == pytest.approx(
        (13.6, -4.0, -1.0))
    # Delta f = 0: sgn(0) = 0, no adaptation.
    assert observer_rates(8.0, 0.0, 600.0, 0.4, 0.1, 600.0, 1.0, 2.0, 1.0, 0.4) == pytest.approx(
        (0.4 * 7 + 0.1 * -2, 0.0, 0.0))
    assert DEFAULT_SIGN_GAIN == 0.4 and DEFAULT_LINEAR_GAIN > 0


def _circling_leader(t):
    """Leader circling the moving source at 100 m with the source-relative speed 8 m/s."""
    w = 8.0 / 100.0
    rs = VS * t
    rel = 100.0 * np.array([math.cos(w * t), math.sin(w * t)])
    vel = VS + 8.0 * np.array([-math.sin(w * t), math.cos(w * t)])
    return rs + rel, vel, rs


def _quadratic_reading(r1, rs, h=-4e-3):
    d = r1 - rs
    return 800.0 + 0.5 * h * (d @ d), h * d        # f, exact gradient


def _integrate_observer(sign_gain, linear_gain, t_end, dt=0.01, v0=(0.0, 0.0), gradient_error=0.0):
    r1, v1, rs = _circling_leader(0.0)
    z = np.array([_quadratic_reading(r1, rs)[0], *v0])

    def rate(t, z):
        r1, v1, rs = _circling_leader(t)
        f, g = _quadratic_reading(r1, rs)
        g = g * (1.0 + gradient_error)
        return np.array(observer_rates(v1[0], v1[1], f, g[0], g[1], z[0], z[1], z[2],
                                       linear_gain, sign_gain))

    out = [(0.0, z.copy())]
    t = 0.0
    for _ in range(int(round(t_end / dt))):
        k1 = rate(t, z)
        k2 = rate(t + dt / 2, z + dt / 2 * k1)
        k3 = rate(t + dt / 2, z + dt / 2 * k2)
        k4 = rate(t + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        out.append((t, z.copy()))
    return out


def test_exact_gradient_without_sign_term_converges_to_true_velocity():
    # Delta G = 0, k = 0: V_1' = -L Delta f^2 (6.23) and the rotating gradient (|G| = 0.4,
    # rotating at w = 0.08 rad/s) excites both velocity components, so v_hat -> v_s. The
    # component across G decays at about w^2 L / |G|^2 = 0.04 /s (time-scale separation).
    traj = _integrate_observer(0.0, DEFAULT_LINEAR_GAIN, 400.0, dt=0.02)
    v_hat = traj[-1][1][1:]
    assert np.linalg.norm(v_hat - VS) < 1e-2


def test_lyapunov_6_18_non_increasing_with_exact_gradient():
    # With Delta G = 0 and k = 0.4: V_1' = -L Delta f^2 - k |Delta f| <= 0 (6.23).
    traj = _integrate_observer(0.4, DEFAULT_LINEAR_GAIN, 100.0, dt=0.01, v0=(-1.0, 1.0))
    v1 = []
    for t, z in traj:
        r1, _, rs = _circling_leader(t)
        f = _quadratic_reading(r1, rs)[0]
        v1.append(observer_lyapunov(f - z[0], VS[0] - z[1], VS[1] - z[2]))
    v1 = np.array(v1)
    # sgn chatters with amplitude ~ k dt in Delta f: allow that rounding, nothing more
    assert np.all(np.diff(v1) <= 1e-6 * v1[0])
    assert v1[-1] < v1[0]


def test_sign_term_leaves_a_dead_zone_in_the_velocity_estimate():
    # A finding about (6.16) with constant k: once the sliding mode holds Delta f = 0, the
    # adaptation (6.21) stops; any Delta v with |G . Delta v| < k is never corrected. Here
    # |G| = 0.4 and v_hat(0) = v_s + 0.3 (1, 1)/sqrt(2) gives |G . Delta v| <= 0.12 < k = 0.4.
    dv0 = 0.3 / math.sqrt(2) * np.ones(2)
    traj_k = _integrate_observer(0.4, DEFAULT_LINEAR_GAIN, 200.0, dt=0.02, v0=tuple(VS + dv0))
    traj_0 = _integrate_observer(0.0, DEFAULT_LINEAR_GAIN, 200.0, dt=0.02, v0=tuple(VS + dv0))
    err_k = np.linalg.norm(traj_k[-1][1][1:] - VS)
    err_0 = np.linalg.norm(traj_0[-1][1][1:] - VS)
    assert err_k > 0.15                 # at least half of the initial 0.3 m/s remains
    assert err_0 < 0.05                 # without the sign term it converges


def test_bounds_6_22_and_6_27_by_hand():
    # ||Delta G|| = 0.02, v_1 = 8, ||v_s|| = sqrt(20): k >= 0.02 * (8 + 4.4721) = 0.249443;
    # (6.27) with min ||G|| = 0.4: 2 * 0.249443 / 0.4 = 1.247214.
    speed = math.hypot(2.0, 4.0)
    assert sign_gain_requirement(0.02, 8.0, speed) == pytest.approx(0.02 * (8 + math.sqrt(20)))
    assert velocity_error_bound(0.02, 8.0, speed, 0.4) == pytest.approx(
        2 * 0.02 * (8 + math.sqrt(20)) / 0.4)
    assert velocity_error_bound(0.02, 8.0, speed, 0.0) == math.inf


@HYP
@given(vx=finite, vy=finite, f1=finite, gx=finite, gy=finite, fh=finite, sx=finite, sy=finite,
       lg=st.floats(0, 100), k=st.floats(0, 100))
def test_observer_rates_are_finite(vx, vy, f1, gx, gy, fh, sx, sy, lg, k):
    assert all(math.isfinite(v) for v in observer_rates(vx, vy, f1, gx, gy, fh, sx, sy, lg, k))


def test_ufunc_twins_equal_loops():
    rng = np.random.default_rng(3)
    a, b, c = rng.normal(size=(3, 4, 6))
    np.testing.assert_array_equal(observer_lyapunov_u(a, b, c),
                                  np.vectorize(observer_lyapunov)(a, b, c))
    e, v, s = np.abs(rng.normal(size=(3, 4, 6)))
    np.testing.assert_array_equal(sign_gain_requirement_u(e, v, s),
                                  np.vectorize(sign_gain_requirement)(e, v, s))
    g = np.abs(rng.normal(size=(4, 6)))
    g[0, 0] = 0.0
    np.testing.assert_array_equal(velocity_error_bound_u(e, v, s, g),
                                  np.vectorize(velocity_error_bound)(e, v, s, g))
