"""Target motions against their analytic solutions, and Singer 1970's closed forms."""

import math
from decimal import Decimal, getcontext

import numba as nb
import numpy as np
import pytest

from standoff.models import target_motion as tm
from standoff.models.gauss_markov import linear_gaussian_step, white_noise


def test_turning_target_stays_on_its_circle_and_closes_it_after_one_period():
    # GIVEN v = (5, 0) m/s, omega = 0.1 rad/s: centre (0, 50), radius 50 m, period 20 pi s
    n = 628
    dt = 20 * math.pi / n
    s = (0.0, 0.0, 5.0, 0.0)
    for _ in range(n):
        s = tm.constant_turn_step(*s, 0.1, dt)
        assert math.hypot(s[0], s[1] - 50.0) == pytest.approx(50.0, rel=1e-12)
        assert math.hypot(s[2], s[3]) == pytest.approx(5.0, rel=1e-13)
    assert s == pytest.approx((0.0, 0.0, 5.0, 0.0), abs=1e-9)


def test_zero_turn_rate_is_the_straight_line_and_small_turns_match_the_series():
    straight = tm.constant_velocity_step(1.0, 2.0, 3.0, -4.0, 0.5)
    assert tm.constant_turn_step(1.0, 2.0, 3.0, -4.0, 0.0, 0.5) == straight
    # omega dt = a = 1e-6: sin(a) / omega = dt (1 - a^2 / 6), (1 - cos a) / omega = dt a / 2 (1 - a^2 / 12)
    dt, a = 0.5, 1e-6
    s, c1 = dt * (1 - a * a / 6), dt * a / 2 * (1 - a * a / 12)
    x, y, _, _ = tm.constant_turn_step(0.0, 0.0, 3.0, -4.0, a / dt, dt)
    assert (x, y) == pytest.approx((s * 3.0 + c1 * 4.0, c1 * 3.0 - s * 4.0), rel=1e-14)


def _singer_closed_form(alpha, sigma, dt):
    """Singer 1970: the transition matrix and q_ij (times 2 alpha sigma^2) in closed form.

    Evaluated in 50-digit decimals: in doubles, q11 ~ (alpha dt)^5 / alpha^5 loses 4 digits to
    cancellation at alpha dt = 0.005.
    """
    getcontext().prec = 50
    alpha, sigma, dt = Decimal(alpha), Decimal(sigma), Decimal(dt)
    at = alpha * dt
    e, e2 = (-at).exp(), (-2 * at).exp()
    phi = [[1, dt, (at - 1 + e) / alpha ** 2], [0, 1, (1 - e) / alpha], [0, 0, e]]
    q11 = (1 - e2 + 2 * at + 2 * at ** 3 / 3 - 2 * at ** 2 - 4 * at * e) / (2 * alpha ** 5)
    q12 = (e2 + 1 - 2 * e + 2 * at * e - 2 * at + at ** 2) / (2 * alpha ** 4)
    q13 = (1 - e2 - 2 * at * e) / (2 * alpha ** 3)
    q22 = (4 * e - 3 - e2 + 2 * at) / (2 * alpha ** 3)
    q23 = (e2 + 1 - 2 * e) / (2 * alpha ** 2)
    q33 = (1 - e2) / (2 * alpha)
    k = 2 * alpha * sigma ** 2
    q = [[k * q11, k * q12, k * q13], [k * q12, k * q22, k * q23], [k * q13, k * q23, k * q33]]
    return np.array(phi, dtype=np.float64), np.array(q, dtype=np.float64)


@pytest.mark.parametrize("tau_m, dt", [(20.0, 0.1), (5.0, 1.0), (1.0, 2.0)])
def test_singer_discretization_matches_singers_closed_form(tau_m, dt):
    phi, g = tm.singer_discretization(1.5, tau_m, dt)
    phi_ref, q_ref = _singer_closed_form(1 / tau_m, 1.5, dt)
    np.testing.assert_allclose(phi, phi_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(g @ g.T, q_ref, rtol=1e-9)


@nb.njit(cache=True)
def _singer_runs(state0, noise, phi, g, max_speed):
    n_steps, n_runs = noise.shape[0], noise.shape[1]
    out = np.empty((n_steps + 1, n_runs, 6))
    out[0] = state0
    for b in range(n_runs):
        for k in range(n_steps):
            tm.singer_step(out[k, b], noise[k, b], phi, g, max_speed, out[k + 1, b])
    return out


@pytest.fixture(scope="module")
def singer_ensemble():
    # 20 000 runs from rest with a stationary acceleration a(0) ~ N(0, sigma_a^2)
    sigma, tau_m, dt, n_runs = 2.0, 5.0, 0.5, 20_000
    phi, g = tm.singer_discretization(sigma, tau_m, dt)
    state0 = np.zeros((n_runs, 6))
    state0[:, [2, 5]] = sigma * np.random.default_rng(3).standard_normal((n_runs, 2))
    runs = _singer_runs(state0, white_noise(5, n_runs, 60, 6), phi, g, math.inf)
    return sigma, tau_m, dt, runs


def test_singer_acceleration_variance_is_stationary(singer_ensemble):
    sigma, _, _, runs = singer_ensemble
    # relative std of a variance estimate over 40 000 samples: sqrt(2 / 40 000) = 0.7 %
    var = runs[:, :, [2, 5]].reshape(runs.shape[0], -1).var(axis=1)
    np.testing.assert_allclose(var, sigma ** 2, rtol=0.04)


def test_singer_velocity_variance_grows_as_the_integrated_markov_acceleration(singer_ensemble):
    # var v(t) = int int sigma^2 e^{-alpha |s1 - s2|} = 2 sigma^2 / alpha^2 (alpha t - 1 + e^{-alpha t})
    sigma, tau_m, dt, runs = singer_ensemble
    alpha = 1 / tau_m
    t = dt * np.arange(runs.shape[0])
    expected = 2 * sigma ** 2 / alpha ** 2 * (alpha * t - 1 + np.exp(-alpha * t))
    var = runs[:, :, [1, 4]].reshape(runs.shape[0], -1).var(axis=1)
    np.testing.assert_allclose(var[1:], expected[1:], rtol=0.04)


def test_singer_speed_limit_holds():
    phi, g = tm.singer_discretization(3.0, 10.0, 0.5)
    runs = _singer_runs(np.zeros((50, 6)), white_noise(9, 50, 400, 6), phi, g, 4.0)
    speed = np.hypot(runs[..., 1], runs[..., 4])
    assert speed.max() <= 4.0 * (1 + 1e-14) and speed.max() > 3.9


def test_limit_speed_keeps_the_direction():
    assert tm.limit_speed(6.0, 8.0, 5.0) == pytest.approx((3.0, 4.0), rel=1e-15)
    assert tm.limit_speed(6.0, 8.0, math.inf) == (6.0, 8.0)


SQUARE = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])


def _route(loop, n_steps, dt=0.7, speed=10.0):
    x, y, leg, states = 0.0, 0.0, 1, []
    for _ in range(n_steps):
        x, y, vx, vy, leg = tm.waypoint_step(x, y, leg, SQUARE, speed, loop, dt)
        states.append((x, y, vx, vy, leg))
    return np.array(states)


def test_waypoints_visited_in_order_at_the_set_speed_then_stop():
    # the open route is 300 m long: 42 steps of 7 m, then the last 6 m within step 43
    s = _route(False, 60)
    legs = s[:, 4]
    assert np.all(np.diff(legs) >= 0) and set(legs) == {1, 2, 3, 4}
    # arc length flown: 7 m per step until the end (each step on the polyline, corners cut
    # exactly: the path length between consecutive positions is the Manhattan distance here)
    path = np.abs(np.diff(np.vstack([[0.0, 0.0], s[:, :2]]), axis=0)).sum(axis=1)
    np.testing.assert_allclose(path[:42], 7.0, rtol=1e-12)
    assert s[-1, :2] == pytest.approx(SQUARE[-1]) and np.all(s[42:, 2:4] == 0)
    assert np.allclose(np.hypot(s[:42, 2], s[:42, 3]), 10.0)


def test_looped_route_heads_back_to_the_first_waypoint():
    # the loop is 400 m: after 58 steps of 7 m (406 m) the target is 6 m along the first leg
    s = _route(True, 58)
    assert s[-1, 4] == 1 and s[-1, :2] == pytest.approx((6.0, 0.0), abs=1e-9)


def test_a_step_longer_than_the_loop_drops_whole_laps():
    # a 1 m square: 12.5 m from the first waypoint is 3 laps and 0.5 m along the first leg
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    x, y, vx, vy, leg = tm.waypoint_step(0.0, 0.0, 1, sq, 12.5, True, 1.0)
    assert (x, y, leg) == pytest.approx((0.5, 0.0, 1)) and (vx, vy) == pytest.approx((12.5, 0.0))
    # legs far below the rounding of speed dt (found by hypothesis as a hang): it ends, on the route
    tiny = np.array([[0.0, 0.0], [1e-300, 0.0]])
    x, y, _, _, leg = tm.waypoint_step(0.0, 0.0, 1, tiny, 1.0, True, 1.0)
    assert 0.0 <= x <= 1e-300 and y == 0.0 and leg in (0, 1)


def test_stop_and_go_moves_only_while_going():
    # 2 m/s for 10 s, stopped 5 s: x(t) = 2 (10 floor(t / 15) + min(t mod 15, 10));
    # steps of 0.3 s straddle the switches
    x, y, vx = 0.0, 0.0, 2.0
    for k in range(100):
        x, y, vxk, _ = tm.stop_and_go_step(x, y, vx, 0.0, 10.0, 5.0, 0.3 * k, 0.3)
        t = 0.3 * (k + 1)
        assert x == pytest.approx(2 * (10 * (t // 15) + min(t % 15, 10)), abs=1e-9)
        assert vxk == (2.0 if t % 15 < 10 else 0.0)
    assert x == pytest.approx(40.0, abs=1e-9)      # t = 30 s: two full cycles


def test_evasive_target_turns_away_at_its_max_rate_then_flees():
    # GIVEN the UAV at the origin, the target at (100, 0) heading at it at 5 m/s, 0.2 rad/s:
    # turning by pi takes 15.7 s; afterwards it runs straight away, distance growing at 5 m/s
    dt, w_max = 0.1, 0.2
    s = (100.0, 0.0, -5.0, 0.0)
    heading = [math.atan2(s[3], s[2])]
    dist = [100.0]
    for _ in range(400):
        s = tm.evasive_step(*s, 0.0, 0.0, w_max, dt)
        heading.append(math.atan2(s[3], s[2]))
        dist.append(math.hypot(s[0], s[1]))
    turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))
    assert turn.max() <= w_max * dt * (1 + 1e-12)
    assert math.hypot(s[2], s[3]) == pytest.approx(5.0, rel=1e-12)
    assert math.atan2(s[3], s[2]) == pytest.approx(math.atan2(s[1], s[0]), abs=1e-9)
    assert dist[-1] - dist[-2] == pytest.approx(5.0 * dt, rel=1e-9)


def test_singer_step_has_the_bits_of_the_general_gauss_markov_step_on_each_axis():
    # singer_step sums each axis on scalars (linear_gaussian_step3); step by step through the
    # general (3,) step of each axis, then the compiled speed limit, the states are the same, bit
    # for bit (Python's math.hypot is not libm's: it can differ by an ulp)
    phi, g = tm.singer_discretization(2.0, 5.0, 0.5)
    rng = np.random.default_rng(11)
    for max_speed in (math.inf, 3.0):           # 3 m/s: the limit scales most steps here
        state, out, limited = np.array([10.0, 2.5, 0.3, -4.0, 1.5, -0.2]), np.empty(6), 0
        for _ in range(300):
            noise = rng.standard_normal(6)
            expected = np.empty(6)
            for axis in (slice(0, 3), slice(3, 6)):
                linear_gaussian_step(state[axis], noise[axis], phi, g, expected[axis])
            limited += math.hypot(expected[1], expected[4]) > max_speed
            expected[1], expected[4] = tm.limit_speed(expected[1], expected[4], max_speed)
            tm.singer_step(state, noise, phi, g, max_speed, out)
            assert np.array_equal(out, expected)
            state = out.copy()
        assert limited > (100 if max_speed < math.inf else -1)
