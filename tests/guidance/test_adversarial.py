"""Tests of the chapter-4 threat geometry, state sets (Definition 4.2) and guidance (4.2)."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from standoff.guidance.adversarial import (
    SET_C1, SET_C2, SET_C3, THREAT_INSIDE_ORBIT, TURN_RATE_TRACKS_ORBIT,
    adversarial_assumptions, adversarial_desired_heading, adversarial_desired_heading_u,
    classify_state, classify_state_u, clock_angle, critical_threat_angle,
    critical_threat_angle_u, min_turn_radius, min_turn_radius_u, safe_radius, safe_radius_u,
    threat_angle, threat_angle_u)
from standoff.numerics import wrap_to_pi

PI = math.pi
V0, W_MAX, R_D, R_T = 20.0, 0.2, 400.0, 300.0       # Table 4.1
X0, Y0 = 300.0, 20.0                                # §4.4.1 / §4.4.2 start position
HYP = settings(max_examples=150, deadline=None)


# ---------------------------------------------------------------- thesis's printed numbers

def test_min_turn_radius_table_4_1():
    # r_m = v0 / w_max = 20 / 0.2 = 100 m
    assert min_turn_radius(V0, W_MAX) == pytest.approx(100.0, rel=1e-15)


def test_safe_radius_scenario_one_prints_387_m():
    # r_s = (300^2 + 2 * 100 * 300)^(1/2) = 150000^(1/2) = 387.298 m; thesis prints 387 m
    r_s = safe_radius(R_T, min_turn_radius(V0, W_MAX))
    assert round(r_s) == 387
    assert r_s == pytest.approx(387.2983346, abs=1e-6)
    # (4.3): r_s^2 + r_m^2 = (r_m + r_t)^2
    assert r_s ** 2 + 100.0 ** 2 == pytest.approx((100.0 + R_T) ** 2, rel=1e-14)


def test_critical_threat_angle_scenario_one_prints_1_44_rad():
    # r0 = (300^2 + 20^2)^(1/2) = 300.666 m;
    # (r_m^2 + r0^2 - (r_m + r_t)^2) / (2 r_m r0) = (10000 + 90400 - 160000) / 60133.2
    #   = -0.991133; arccos(-0.991133) - pi/2 = 3.008327 - 1.570796 = 1.437531 -> "1.44 rad"
    g_d = critical_threat_angle(math.hypot(X0, Y0), R_T, 100.0)
    assert round(g_d, 2) == 1.44
    assert g_d == pytest.approx(1.437531, abs=2e-6)


def test_threat_angle_scenario_one_follows_the_formula_sign():
    # theta = atan2(20, 300) = 0.0665682; gamma = <theta + pi - 3pi/2> = theta - pi/2 = -1.504228.
    # The thesis prints gamma0 = 1.504 rad (the magnitude); the formula of §4.2.3 gives the
    # minus sign (the target is on the UAV's right: it heads south, the target is west).
    g0 = threat_angle(X0, Y0, 3.0 * PI / 2.0)
    assert g0 == pytest.approx(-1.504228, abs=1e-6)
    assert round(abs(g0), 3) == 1.504


def test_threat_angle_scenario_two():
    # gamma = <theta + pi - 3pi/4> = 0.0665682 + 0.7853982 = 0.8519663 rad; thesis prints 0.8522
    g0 = threat_angle(X0, Y0, 3.0 * PI / 4.0)
    assert g0 == pytest.approx(0.8520, abs=5e-5)
    assert g0 == pytest.approx(0.8519663, abs=1e-7)


def test_initial_sets_of_the_two_scenarios():
    r0, r_m = math.hypot(X0, Y0), min_turn_radius(V0, W_MAX)
    # S1: |gamma0| = 1.504 >= gamma_d = 1.438 and r_t <= r0 <= r_s -> C2 (§4.4.1)
    assert classify_state(r0, threat_angle(X0, Y0, 3 * PI / 2), R_T, r_m) == SET_C2
    # S2: |gamma0| = 0.852 < 1.438 -> C3 (§4.4.2)
    assert classify_state(r0, threat_angle(X0, Y0, 3 * PI / 4), R_T, r_m) == SET_C3


def test_table_4_1_satisfies_the_assumptions():
    # r_t = 300 < r_d = 400; w_max = 0.2 >= 4 * 20 / 400 = 0.2 (equality)
    assert adversarial_assumptions(V0, W_MAX, R_D, R_T) == []


def test_assumption_violations_are_named():
    assert adversarial_assumptions(V0, W_MAX, R_D, 450.0) == [THREAT_INSIDE_ORBIT]
    assert adversarial_assumptions(V0, W_MAX, R_D, 400.0) == [THREAT_INSIDE_ORBIT]   # r_t = r_d
    # 4 * 20 / 300 = 0.2667 > 0.2
    assert adversarial_assumptions(V0, W_MAX, 300.0, 250.0) == [TURN_RATE_TRACKS_ORBIT]
    assert adversarial_assumptions(V0, 0.1, R_D, 500.0) == [THREAT_INSIDE_ORBIT,
                                                            TURN_RATE_TRACKS_ORBIT]
    with pytest.raises(ValueError):
        adversarial_assumptions(V0, 0.0, R_D, R_T)
    with pytest.raises(ValueError):
        adversarial_assumptions(math.nan, W_MAX, R_D, R_T)


# ---------------------------------------------------------------- exact boundaries

# r_t = 300, r_m = 1200: r_s^2 = 90000 + 720000 = 810000, r_s = 900 exactly in floating point
RT_EX, RM_EX, RS_EX = 300.0, 1200.0, 900.0


def test_critical_angle_end_points():
    assert safe_radius(RT_EX, RM_EX) == RS_EX
    assert critical_threat_angle(RT_EX, RT_EX, RM_EX) == PI / 2      # argument -1
    assert critical_threat_angle(RS_EX, RT_EX, RM_EX) == 0.0         # argument 0
    assert critical_threat_angle(0.0, RT_EX, RM_EX) == PI / 2        # r = 0: clipped
    assert critical_threat_angle(100.0, RT_EX, RM_EX) == PI / 2      # inside the zone
    # argument +1 at r = r_t + 2 r_m = 2700: gamma_d = -pi/2, and beyond
    assert critical_threat_angle(2700.0, RT_EX, RM_EX) == pytest.approx(-PI / 2, abs=1e-7)
    assert critical_threat_angle(1e6, RT_EX, RM_EX) == -PI / 2
    # Table 4.1: r_s = 387.298 (not exactly representable) still maps to gamma_d = 0
    assert critical_threat_angle(safe_radius(R_T, 100.0), R_T, 100.0) == 0.0


def test_classification_on_the_boundaries():
    nxt = np.nextafter
    # r = r_s belongs to C2 for every gamma (gamma_d(r_s) = 0, |gamma| >= 0); just above -> C1
    for g in (-PI, -1.0, 0.0, 1e-300, 2.0, PI):
        assert classify_state(RS_EX, g, RT_EX, RM_EX) == SET_C2
        assert classify_state(nxt(RS_EX, 1e9), g, RT_EX, RM_EX) == SET_C1
    # r = r_t: C2 iff |gamma| >= pi/2
    assert classify_state(RT_EX, PI / 2, RT_EX, RM_EX) == SET_C2
    assert classify_state(RT_EX, -PI / 2, RT_EX, RM_EX) == SET_C2
    assert classify_state(RT_EX, nxt(PI / 2, 0.0), RT_EX, RM_EX) == SET_C3
    assert classify_state(RT_EX, -PI, RT_EX, RM_EX) == SET_C2
    # r < r_t: C3 whatever the heading, r = 0 included
    for g in (-PI, 0.0, PI / 2, PI):
        assert classify_state(nxt(RT_EX, 0.0), g, RT_EX, RM_EX) == SET_C3
        assert classify_state(0.0, g, RT_EX, RM_EX) == SET_C3


def test_threat_angle_geometry_and_singular_point():
    # UAV east of the target heading west: flying straight at it -> gamma = 0
    assert threat_angle(100.0, 0.0, PI) == 0.0
    # heading north at (100, 0): target (west) on the left -> +pi/2
    assert threat_angle(100.0, 0.0, PI / 2) == pytest.approx(PI / 2, abs=1e-15)
    # heading east, straight away: -pi (the [-pi, pi) representative)
    assert threat_angle(100.0, 0.0, 0.0) == -PI
    # r = 0: theta := psi, so gamma = <pi> = -pi for any heading
    for psi in (-PI, 0.0, 1.0, 4.0):
        assert threat_angle(0.0, 0.0, psi) == -PI
        assert clock_angle(0.0, 0.0, psi) == wrap_to_pi(psi)


def test_desired_heading_guidance_4_2():
    # on the orbit r = r_d: phi = 2 arctan(1) = pi/2, psi_d = theta + pi/2 (counter-clockwise)
    assert adversarial_desired_heading(R_D, 0.0, R_D, 0.0) == pytest.approx(PI / 2, abs=1e-15)
    assert adversarial_desired_heading(0.0, R_D, R_D, 0.0) == pytest.approx(-PI, abs=1e-15)
    # r = r_d / sqrt(3): phi = 2 * pi/6 = pi/3
    assert adversarial_desired_heading(R_D / math.sqrt(3), 0.0, R_D, 0.0) == pytest.approx(
        PI / 3, abs=1e-14)
    # far away psi_d -> theta + pi (points at the target)
    assert abs(math.remainder(adversarial_desired_heading(1e9, 0.0, R_D, 0.0) - PI, 2 * PI)) < 1e-6
    # r = 0: psi_d = <psi>, zero heading error (rule of (3.1))
    assert adversarial_desired_heading(0.0, 0.0, R_D, 1.25) == pytest.approx(1.25, abs=1e-15)


# ---------------------------------------------------------------- properties

radii = st.floats(1.0, 1e4)
angles = st.one_of(st.floats(-PI, PI), st.sampled_from([-PI, PI, 0.0, -0.0]))
coords = st.one_of(st.floats(-1e5, 1e5), st.just(0.0))
headings = st.floats(-50.0, 50.0)


@st.composite
def distance_cases(draw):
    """(r, r_t, r_m) with r hitting 0, r_t and r_s exactly as often as the open range."""
    r_t, r_m = draw(radii), draw(st.floats(1e-2, 1e4))
    r_s = safe_radius(r_t, r_m)
    r = draw(st.one_of(st.floats(0.0, 3.0 * r_s), st.sampled_from([0.0, r_t, r_s])))
    return r, r_t, r_m


@HYP
@given(distance_cases(), angles)
def test_every_function_is_finite_on_its_domain(case, gamma):
    r, r_t, r_m = case
    assert math.isfinite(safe_radius(r_t, r_m))
    g_d = critical_threat_angle(r, r_t, r_m)
    assert -PI / 2 <= g_d <= PI / 2
    assert classify_state(r, gamma, r_t, r_m) in (SET_C1, SET_C2, SET_C3)


@HYP
@given(coords, coords, headings, radii)
def test_angles_finite_and_wrapped(x, y, psi, r_d):
    g = threat_angle(x, y, psi)
    assert -PI <= g < PI
    psi_d = adversarial_desired_heading(x, y, r_d, psi)
    assert -PI <= psi_d <= PI


@HYP
@given(st.floats(0.1, 100.0), st.floats(1e-3, 10.0))
def test_min_turn_radius_finite(v0, w_max):
    assert min_turn_radius(v0, w_max) == pytest.approx(v0 / w_max, rel=1e-15)
    assert math.isfinite(min_turn_radius(v0, 0.0))


def _definition_4_2(r, gamma, r_t, r_m):
    """Independent re-implementation of Definition 4.2 by the tangent-circle picture of
    Fig. 4.3: from r_t <= r <= r_s the state is safe iff the turn away from the target clears
    the zone, i.e. its centre is >= r_m + r_t from the target, d_c^2 = r^2 + r_m^2 +
    2 r r_m sin|gamma| (law of cosines, angle pi/2 + |gamma|), or |gamma| >= pi/2 (gamma_d <=
    pi/2 there). r > r_s is tested on squares, without a square root."""
    if r * r > r_t * r_t + 2.0 * r_m * r_t:
        return 1
    if r >= r_t and (abs(gamma) >= PI / 2
                     or r * r + r_m * r_m + 2 * r * r_m * math.sin(abs(gamma)) >= (r_m + r_t) ** 2):
        return 2
    return 3


@HYP
@given(distance_cases(), angles)
def test_classify_agrees_with_independent_definition(case, gamma):
    r, r_t, r_m = case
    r_s = safe_radius(r_t, r_m)
    # stay off the boundaries, where the two formulas round differently (exact boundary
    # cases are tested above)
    assume(abs(r - r_s) > 1e-9 * r_s and abs(r - r_t) > 1e-9 * r_t)
    if r_t < r < r_s:
        assume(abs(abs(gamma) - critical_threat_angle(r, r_t, r_m)) > 1e-7)
    assert classify_state(r, gamma, r_t, r_m) == _definition_4_2(r, gamma, r_t, r_m)


def test_classify_agrees_on_a_dense_grid():
    # Table 4.1, r in [0, 450] m x gamma in [-pi, pi]: every cell off the boundaries agrees
    r_m = 100.0
    for r in np.linspace(0.0, 450.0, 181):
        for g in np.linspace(-PI, PI, 97):
            if abs(r - R_T) < 1e-9:
                continue
            assert classify_state(r, g, R_T, r_m) == _definition_4_2(r, g, R_T, r_m), (r, g)


@HYP
@given(st.lists(st.tuples(coords, coords, headings), min_size=1, max_size=20),
       radii, st.floats(1e-2, 1e4))
def test_ufunc_twins_equal_a_loop_over_the_kernel(rows, r_t, r_m):
    x, y, psi = (np.array(c) for c in zip(*rows))
    r = np.hypot(x, y)
    g = threat_angle_u(x, y, psi)
    np.testing.assert_array_equal(g, [threat_angle(*row) for row in rows])
    np.testing.assert_array_equal(
        critical_threat_angle_u(r, r_t, r_m), [critical_threat_angle(ri, r_t, r_m) for ri in r])
    np.testing.assert_array_equal(
        classify_state_u(r, g, r_t, r_m),
        [classify_state(ri, gi, r_t, r_m) for ri, gi in zip(r, g)])
    np.testing.assert_array_equal(
        adversarial_desired_heading_u(x, y, R_D, psi),
        [adversarial_desired_heading(xi, yi, R_D, pi) for xi, yi, pi in zip(x, y, psi)])
    np.testing.assert_array_equal(safe_radius_u(r, r_m), [safe_radius(ri, r_m) for ri in r])
    np.testing.assert_array_equal(min_turn_radius_u(r, r_m), [min_turn_radius(ri, r_m) for ri in r])
