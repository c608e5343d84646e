"""Tests of the cooperative airspeed laws (5.8)-(5.9) and Assumption 5.2, thesis §5.2."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from standoff.control.airspeed import (
    ABOVE_MIN_AIRSPEED, BELOW_MAX_AIRSPEED, FASTER_THAN_TARGET, MARGIN_POSITIVE,
    airspeed_assumption_violations, follower_airspeed, follower_airspeed_u, leader_airspeed,
    leader_airspeed_u)

PI = math.pi
V0, DV, R_D = 20.0, 5.0, 400.0        # Table 5.1
HYP = settings(max_examples=80, deadline=None)


def test_leader_flies_nominal_airspeed():
    assert leader_airspeed(20.0) == 20.0                              # (5.8)
    np.testing.assert_array_equal(leader_airspeed_u(np.array([15.0, 20.0])), [15.0, 20.0])


def test_follower_worked_examples():
    # on the orbit r_{i-1} = r_i = r_d the ratio is 1: v = 20 + 5 (pi/2) / pi = 22.5
    assert follower_airspeed(V0, DV, PI / 2, R_D, R_D, R_D) == pytest.approx(22.5, abs=1e-13)
    # lagging by -pi/4 slows down (Remark 5.7): 20 - 5/4 = 18.75
    assert follower_airspeed(V0, DV, -PI / 4, R_D, R_D, R_D) == pytest.approx(18.75, abs=1e-13)
    # r_{i-1} = r_d, r_i = 2 r_d: ratio (1 + 1) / (1 + 4) = 0.4; v = 20 + 5 * 1 * 0.4 = 22
    assert follower_airspeed(V0, DV, PI, R_D, 2 * R_D, R_D) == pytest.approx(22.0, abs=1e-13)
    # leader on top of the target, follower on the orbit: ratio r_d^2 / r_d^2 = 1
    assert follower_airspeed(V0, DV, PI, 0.0, R_D, R_D) == pytest.approx(25.0, abs=1e-13)


def test_follower_inside_the_orbit_can_exceed_the_margin():
    # r_{i-1} = 0, r_i = r_d / 2: ratio r_d^2 / (r_d^2 / 4) = 4; v = 20 + 5 * 4 = 40 > v0 + Dv.
    # This is why Remark 5.7 assumes r_i > r_d; (2.2) is enforced by constrain_inputs.
    assert follower_airspeed(V0, DV, PI, 0.0, R_D / 2, R_D) == pytest.approx(40.0, abs=1e-12)


@HYP
@given(v0=st.floats(5.0, 60.0), dv=st.floats(0.0, 20.0), err=st.floats(-PI, PI),
       ra=st.floats(0.0, 1e5), excess=st.floats(0.0, 1e5), rd=st.floats(1.0, 2e3))
def test_follower_within_margin_outside_the_orbit(v0, dv, err, ra, excess, rd):
    # r_i >= r_d  =>  r_{i-1}^2 + r_i^2 >= r_{i-1}^2 + r_d^2  =>  ratio <= 1  =>  |v - v0| <= Dv
    v = follower_airspeed(v0, dv, err, ra, rd + excess, rd)
    assert abs(v - v0) <= dv * (1.0 + 1e-12)
    assert follower_airspeed(v0, dv, 0.0, ra, rd + excess, rd) == v0        # Delta tau = 0


@HYP
@given(v0=st.floats(-1e3, 1e3), dv=st.floats(-1e3, 1e3), err=st.floats(-1e3, 1e3),
       ra=st.floats(0.0, 1e6), rs=st.floats(0.0, 1e6), rd=st.floats(0.0, 1e4))
def test_follower_finite_over_the_whole_domain(v0, dv, err, ra, rs, rd):
    assert math.isfinite(follower_airspeed(v0, dv, err, ra, rs, rd))


def test_follower_finite_when_both_on_top_of_the_target():
    assert math.isfinite(follower_airspeed(V0, DV, 1.0, 0.0, 0.0, R_D))


def test_follower_ufunc_equals_loop():
    rng = np.random.default_rng(3)
    args = [rng.uniform(10, 30, (4, 3)), 5.0, rng.uniform(-PI, PI, (4, 3)),
            rng.uniform(0, 900, (4, 3)), rng.uniform(0, 900, (4, 3)), 400.0]
    loop = np.vectorize(follower_airspeed)(*args)
    np.testing.assert_array_equal(follower_airspeed_u(*args), loop)


# ---------------------------------------------------------------- Assumption 5.2
def test_assumption_holds_for_table_5_1():
    # v0 = 20, Dv = 5, |T| = 6, with v_min = 10, v_max = 30 (not in Table 5.1):
    # 15 > 6, 10 + 5 <= 20 <= 30 - 5.
    assert airspeed_assumption_violations(20.0, 5.0, 10.0, 30.0, 6.0, 0.0) == ()
    # boundaries of the non-strict inequalities are allowed: v_min + Dv = v0 = v_max - Dv
    assert airspeed_assumption_violations(20.0, 5.0, 15.0, 25.0, 6.0, 0.0) == ()


@pytest.mark.parametrize("args, expected", [
    ((20.0, 0.0, 10.0, 30.0, 6.0, 0.0), (MARGIN_POSITIVE,)),
    ((20.0, 5.0, 10.0, 30.0, 9.0, 12.0), (FASTER_THAN_TARGET,)),   # |T| = 15 = v0 - Dv
    ((20.0, 5.0, 16.0, 30.0, 6.0, 0.0), (ABOVE_MIN_AIRSPEED,)),
    ((20.0, 5.0, 10.0, 24.0, 6.0, 0.0), (BELOW_MAX_AIRSPEED,)),
    ((20.0, 15.0, 10.0, 30.0, 6.0, 0.0), (FASTER_THAN_TARGET, ABOVE_MIN_AIRSPEED,
                                          BELOW_MAX_AIRSPEED)),
])
def test_assumption_violations_named(args, expected):
    assert airspeed_assumption_violations(*args) == expected
