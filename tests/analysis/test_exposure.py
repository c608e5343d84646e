"""Tests of the §4.3.3 minimum-exposure check: closed-form arc time, integrations, searches."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.analysis.exposure import (
    EXPOSURE_TOLERANCE, arc_exposure_time, arc_exposure_time_u, arc_turn_direction,
    exposure_margin, min_exposure_search, min_exposure_transcription)
from standoff.control.bang_bang import bang_bang_heading_rate_u
from standoff.guidance.adversarial import (
    adversarial_desired_heading_u, min_turn_radius, safe_radius, threat_angle, threat_angle_u)

PI = math.pi
V0, W, R_D, R_T = 20.0, 0.2, 400.0, 300.0      # Table 4.1, r_m = 100 m
R_M = 100.0
HYP = settings(max_examples=150, deadline=None)


# ---------------------------------------------------------------- independent integrators

def _arc_step(x, y, psi, u, v, h):
    """Exact step of (2.1) with constant u (written here, independently of the package)."""
    turning = np.abs(u) > 0.0
    us = np.where(turning, u, 1.0)
    xn = np.where(turning, x + v / us * (np.sin(psi + u * h) - np.sin(psi)),
                  x + v * h * np.cos(psi))
    yn = np.where(turning, y - v / us * (np.cos(psi + u * h) - np.cos(psi)),
                  y + v * h * np.sin(psi))
    return xn, yn, psi + u * h


def _rk4_step(x, y, psi, u, v, h):
    """Classical RK4 step of (2.1): x' = v cos psi, y' = v sin psi, psi' = u."""
    def f(p):
        return v * np.cos(p), v * np.sin(p)
    k1 = f(psi)
    k2 = f(psi + 0.5 * h * u)
    k3 = k2
    k4 = f(psi + h * u)
    return (x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
            y + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]), psi + h * u)


def _time_inside(r_hist, dt, r_t):
    """Time with r < r_t from a sampled history (T, B), crossings located by linear
    interpolation of r between samples."""
    a, b = r_hist[:-1], r_hist[1:]
    ina, inb = a < r_t, b < r_t
    frac = np.where(ina & inb, 1.0, 0.0)
    cross = ina != inb
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (r_t - a) / (b - a)          # where the segment meets r_t
    frac = np.where(cross & ina, s, frac)         # leaving: inside for the first part
    frac = np.where(cross & inb, 1.0 - s, frac)   # entering: inside for the last part
    return dt * frac.sum(axis=0)


def _first_exit_constant_u(r0, g0, u, v, t_max, dt=1e-3):
    """First time r >= r_t flying constant u (RK4 of (2.1)) from (r0, 0), psi = pi - gamma0,
    a boundary entry being inside right after t = 0. Vectorized over the inputs."""
    x, y, psi = np.array(r0, float), np.zeros_like(r0, dtype=float), PI - np.asarray(g0, float)
    t_exit = np.full(x.shape, np.inf)
    r_prev = np.hypot(x, y)
    for k in range(int(t_max / dt)):
        x, y, psi = _rk4_step(x, y, psi, u, v, dt)
        r = np.hypot(x, y)
        hit = (r >= R_T) & (r_prev < R_T) & np.isinf(t_exit)
        s = (R_T - r_prev) / np.where(hit, r - r_prev, 1.0)
        t_exit = np.where(hit, (k + s) * dt, t_exit)
        r_prev = r
        if np.isfinite(t_exit).all():
            break
    return t_exit


def _closed_loop_exposure(x0, y0, psi0, t_final, dt=1e-3):
    """Exposure time of the closed loop (2.1) + (4.4) + (4.2): control held over each step
    (zero-order hold), exact constant-u steps; returns (exposure, min r)."""
    x, y, psi = np.array(x0, float), np.array(y0, float), np.array(psi0, float)
    rs = [np.hypot(x, y)]
    for _ in range(int(t_final / dt)):
        g = threat_angle_u(x, y, psi)
        psi_d = adversarial_desired_heading_u(x, y, R_D, psi)
        u = bang_bang_heading_rate_u(g, np.hypot(x, y), psi, psi_d, R_T, W)
        x, y, psi = _arc_step(x, y, psi, u, V0, dt)
        rs.append(np.hypot(x, y))
    rs = np.array(rs)
    return _time_inside(rs, dt, R_T), rs.min(axis=0)


# ---------------------------------------------------------------- closed form

def test_head_on_entry_worked_example():
    # gamma0 = 0 on the boundary: right turn, centre (r_t, r_m) seen from the entry point; the
    # exit is its mirror image about the line target-centre, so the arc subtends
    # pi - 2 arctan(r_m / r_t) = 2 arctan(r_t / r_m): T = 2 arctan(3) / 0.2 = 12.49046 s
    assert arc_exposure_time(R_T, 0.0, V0, W, R_T) == pytest.approx(12.4904577, abs=1e-6)
    assert arc_turn_direction(0.0) == -1.0       # right turn (§4.3.3's choice at gamma0 = 0)
    assert arc_turn_direction(-0.1) == 1.0       # target on the right: left turn
    assert arc_turn_direction(PI) == 1.0         # gamma = pi is -pi


def _boundary_formula(g0, r_m=R_M, r_t=R_T, w=W):
    """Hand-derived boundary entry: the arc subtends 2 mu at its centre, with
    tan mu = r_t cos gamma0 / (r_m + r_t sin|gamma0|) (triangle target-centre-entry)."""
    return 2.0 / w * math.atan2(r_t * math.cos(g0), r_m + r_t * math.sin(abs(g0)))


@pytest.mark.parametrize("g0", [-1.5, -1.0, -0.3, -1e-3, 0.0, 0.2, 0.8, 1.4, 1.57])
def test_boundary_entry_matches_hand_derived_formula(g0):
    assert arc_exposure_time(R_T, g0, V0, W, R_T) == pytest.approx(_boundary_formula(g0),
                                                                   rel=1e-12, abs=1e-9)


def test_boundary_entry_matches_rk4_integration_of_2_1():
    # 24 random boundary entries, three parameter sets (r_m < r_t, = r_t, > r_t); RK4 with
    # dt = 1 ms, exit located by linear interpolation (error << 1e-5 s)
    rng = np.random.default_rng(4)
    for v0, w in ((20.0, 0.2), (30.0, 0.1), (40.0, 0.05)):
        g0 = rng.uniform(-PI / 2, PI / 2, 8)
        u = np.array([arc_turn_direction(g) for g in g0]) * w
        closed = arc_exposure_time_u(R_T, g0, v0, w, R_T)
        integrated = _first_exit_constant_u(np.full(8, R_T), g0, u, v0, closed.max() + 1.0)
        np.testing.assert_allclose(integrated, closed, atol=1e-5)


def test_exposure_shrinks_with_the_entry_angle():
    # §4.3.3: "The larger |gamma| is, the shorter the exposure time is."
    g = np.linspace(0.0, PI / 2, 200)
    t_right = arc_exposure_time_u(R_T, g, V0, W, R_T)
    t_left = arc_exposure_time_u(R_T, -g, V0, W, R_T)
    assert (np.diff(t_right) < 0).all() and (np.diff(t_left) < 0).all()
    assert t_right[-1] == 0.0                           # |gamma0| = pi/2: tangent, C2
    np.testing.assert_allclose(t_left[1:], t_right[1:], rtol=1e-12)   # mirror symmetry


def test_interior_and_outside_states_match_the_closed_loop_4_4():
    # deep and shallow interior states (some turn onto the radial line and fly straight out,
    # where (4.4) slides), r0 = 0, and the thesis's scenario-two start (outside, in C3).
    # Zero-order hold at dt = 1 ms: the switching instant is off by < dt -> tolerance 5 ms.
    r0 = np.array([50.0, 200.0, 200.0, 150.0, 280.0, 0.0, math.hypot(300, 20)])
    g0 = np.array([-0.2, -2.5, 2.9, 2.5, 0.4, 1.0, threat_angle(300.0, 20.0, 3 * PI / 4)])
    psi0 = PI - g0
    exposure, _ = _closed_loop_exposure(r0, np.zeros_like(r0), psi0, 40.0)
    closed = arc_exposure_time_u(r0, g0, V0, W, R_T)
    np.testing.assert_allclose(exposure, closed, atol=5e-3)
    # scenario two: 2 mu / w_max with d_c = 381.65 m, cos mu = 0.86017 -> 5.352 s
    assert closed[-1] == pytest.approx(5.3523, abs=1e-4)


def test_scenario_one_start_is_never_exposed():
    # §4.4.1: from (300, 20) m heading 3 pi / 2 (in C2) the UAV does not enter the zone
    exposure, r_min = _closed_loop_exposure(np.array([300.0]), np.array([20.0]),
                                            np.array([3 * PI / 2]), 60.0)
    assert exposure[0] == 0.0 and r_min[0] >= R_T
    assert arc_exposure_time(math.hypot(300, 20), threat_angle(300.0, 20.0, 3 * PI / 2),
                             V0, W, R_T) == 0.0


@st.composite
def exposure_domain(draw):
    v0, w, r_t = draw(st.floats(1.0, 60.0)), draw(st.floats(1e-3, 2.0)), draw(st.floats(1.0, 1e4))
    r_s = safe_radius(r_t, min_turn_radius(v0, w))
    r0 = draw(st.one_of(st.floats(0.0, 1.5 * r_s), st.sampled_from([0.0, r_t, r_s])))
    g0 = draw(st.one_of(st.floats(-PI, PI), st.sampled_from([-PI, PI, 0.0, PI / 2, -PI / 2])))
    return r0, g0, v0, w, r_t


@HYP
@given(exposure_domain())
def test_arc_exposure_time_is_finite_and_bounded(case):
    r0, g0, v0, w, r_t = case
    t = arc_exposure_time(r0, g0, v0, w, r_t)
    assert math.isfinite(t) and t >= 0.0
    # never longer than half a turn plus crossing the zone radially (turn to the radial line
    # takes < pi / w_max since gamma' <= -w_max there, then at most r_t / v0 straight)
    assert t <= PI / w + r_t / v0 + 1e-9


@HYP
@given(st.lists(st.tuples(st.floats(0.0, 400.0), st.floats(-PI, PI)), min_size=1, max_size=20))
def test_ufunc_twin_equals_a_loop_over_the_kernel(rows):
    r0, g0 = (np.array(c) for c in zip(*rows))
    np.testing.assert_array_equal(arc_exposure_time_u(r0, g0, V0, W, R_T),
                                  [arc_exposure_time(a, b, V0, W, R_T) for a, b in rows])


# ---------------------------------------------------------------- searches

def _replay(profile, r0, g0):
    """Fly the profile with this file's own exact steps; return r at its end."""
    x, y, psi = np.array([r0]), np.array([0.0]), np.array([PI - g0])
    for u, d in zip(profile.heading_rates, profile.durations):
        x, y, psi = _arc_step(x, y, psi, np.array([u]), V0, d)
    return float(np.hypot(x, y)[0])


def _random_entry_states(rng, n):
    """Entries in E on or inside the boundary: half on r = r_t with |gamma0| < pi/2, half
    uniform over the zone's area with any gamma0; parameters drawn so that r_m / r_t spans
    0.1 .. 10."""
    cases = []
    for i in range(n):
        v0, w, r_t = rng.uniform(10, 40), rng.uniform(0.05, 0.5), rng.uniform(100, 600)
        if i % 2 == 0:
            r0, g0 = r_t, rng.uniform(-PI / 2, PI / 2)
        else:
            r0, g0 = r_t * math.sqrt(rng.uniform()), rng.uniform(-PI, PI)
        cases.append((r0, g0, v0, w, r_t))
    return cases


def test_search_finds_nothing_shorter_than_the_arc_on_120_random_entries():
    rng = np.random.default_rng(20240611)
    margins = []
    for r0, g0, v0, w, r_t in _random_entry_states(rng, 120):
        res = min_exposure_search(r0, g0, v0, w, r_t, max_switches=3, seed=rng)
        margins.append(res.margin)
        assert res.arc_is_optimal, (r0, g0, v0, w, r_t, res)
        assert sum(res.best.durations) == pytest.approx(res.best.exposure_time, abs=1e-9)
        assert all(abs(u) <= w for u in res.best.heading_rates)
    margins = np.array(margins)
    assert margins.min() >= -EXPOSURE_TOLERANCE


def test_search_can_beat_a_suboptimal_path():
    # From (120 m, -2.0 rad) a constant left turn leaves the zone only near the far side of
    # its circle (d_c = 215 m, d_c + r_m = 315 m > r_t, exit after ~11.2 s); (4.4) turns onto
    # the radial line (r_rad = 190 m) and flies out straight (one switch, 9.75 s). The search
    # must find that one-switch profile (to tolerance) and beat the constant turn by > 1 s,
    # and with max_switches = 0 it must not.
    r0, g0 = 120.0, -2.0
    constant_turn = float(_first_exit_constant_u(np.array([r0]), np.array([g0]), W, V0, 30.0)[0])
    res = min_exposure_search(r0, g0, V0, W, R_T)
    assert res.best.exposure_time == pytest.approx(res.arc_exposure_time, abs=EXPOSURE_TOLERANCE)
    assert res.best.heading_rates == (W, 0.0)
    assert constant_turn - res.best.exposure_time > 1.0
    res0 = min_exposure_search(r0, g0, V0, W, R_T, max_switches=0)
    assert res0.best.exposure_time == pytest.approx(constant_turn, abs=1e-5)
    # the best profile, replayed by this file's integrator, ends on the boundary
    assert _replay(res.best, r0, g0) == pytest.approx(R_T, abs=1e-6)
    # its one switch is where the turn meets the radial line: heading = bearing from the target
    (t_switch,) = res.best.switch_times
    assert t_switch == res.best.durations[0]
    x, y, psi = _arc_step(np.array([r0]), np.array([0.0]), np.array([PI - g0]), np.array([W]),
                          V0, t_switch)
    off_radial = (psi[0] - math.atan2(y[0], x[0]) + PI) % (2.0 * PI) - PI
    assert abs(off_radial) < W * 10.0 * EXPOSURE_TOLERANCE


def test_search_on_a_boundary_entry_returns_the_single_arc():
    res = min_exposure_search(R_T, 0.3, V0, W, R_T)
    assert res.best.heading_rates == (-W,)                  # right turn, 0 <= gamma0
    assert res.best.exposure_time == pytest.approx(_boundary_formula(0.3), abs=1e-9)
    assert exposure_margin(R_T, 0.3, V0, W, R_T) == pytest.approx(res.margin, abs=1e-12)
    assert _replay(res.best, R_T, 0.3) == pytest.approx(R_T, abs=1e-6)


@pytest.mark.parametrize("r0,g0", [(R_T, -1.0), (R_T, 0.6), (150.0, 2.5), (250.0, 0.1)])
def test_direct_transcription_does_not_beat_the_arc(r0, g0):
    # piecewise-constant |u| <= w_max on 12 steps, SLSQP from u = 0 and from the away turn:
    # an admissible profile, so never below the optimum;
    # the coarse grid costs a little (<= 0.5 %) where the optimum has a switch
    prof = min_exposure_transcription(r0, g0, V0, W, R_T, n_starts=2)
    arc = arc_exposure_time(r0, g0, V0, W, R_T)
    assert prof.exposure_time >= arc - EXPOSURE_TOLERANCE
    assert prof.exposure_time <= arc * 1.005 + 1e-6
    assert all(abs(u) <= W + 1e-12 for u in prof.heading_rates)


def test_entry_outside_the_zone_is_rejected():
    with pytest.raises(ValueError):
        min_exposure_search(R_T + 1.0, 0.0, V0, W, R_T)
    with pytest.raises(ValueError):
        min_exposure_transcription(R_T, 4.0, V0, W, R_T)


def test_transcription_jacobian_matches_finite_differences():
    # the exact Jacobian handed to SLSQP, against central differences (step 1e-6)
    from standoff.analysis.exposure import _grid_node_r2, _grid_node_r2_jacobian
    rates, dt = np.random.default_rng(0).uniform(-W, W, 8), 0.7
    jac = _grid_node_r2_jacobian(250.0, 30.0, 1.0, rates, dt, V0)
    fd = np.empty_like(jac)
    for j in range(9):
        d = np.zeros(9)
        d[j] = 1e-6
        hi = _grid_node_r2(250.0, 30.0, 1.0, rates + d[1:], dt + d[0], V0)
        lo = _grid_node_r2(250.0, 30.0, 1.0, rates - d[1:], dt - d[0], V0)
        fd[:, j] = (hi - lo) / 2e-6
    np.testing.assert_allclose(jac, fd, rtol=1e-6, atol=1e-6 * np.abs(jac).max())
