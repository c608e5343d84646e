"""models.kinematics: finite over the whole domain, including v_r = 0 (|T| = v, heading along
T, the singular point of (2.6)) and r = 0 in the polar form (2.7)."""

import math

from _domain import PI, angles, distances, floats, speeds
from hypothesis import assume, given

from standoff.models.kinematics import (constrain_inputs, course_rate_gain, heading_rate_lag,
                                        polar_rates, relative_course, relative_rates,
                                        relative_speed, unicycle_rates)


@given(floats(-1e3, 1e3), floats(-1e3, 1e3), speeds(0.1, 20.0), speeds(20.0, 40.0),
       speeds(0.0, 2.0))
def test_constrain_inputs_within_limits(v, u, v_lo, v_hi, w):
    cv, cu = constrain_inputs(v, u, v_lo, v_hi, w)
    assert v_lo <= cv <= v_hi and -w <= cu <= w


@given(speeds(1.0, 40.0), angles(), floats(-60.0, 60.0), floats(-60.0, 60.0))
def test_relative_motion_finite(v, psi, tx, ty):
    vr = relative_speed(v, psi, tx, ty)
    chi = relative_course(v, psi, tx, ty)
    lam = course_rate_gain(v, psi, tx, ty)
    assert math.isfinite(vr) and vr >= 0.0
    assert math.isfinite(chi) and -PI <= chi <= PI
    assert math.isfinite(lam)
    assert all(math.isfinite(x) for x in relative_rates(v, psi, 0.1, tx, ty))
    assert all(math.isfinite(x) for x in unicycle_rates(v, psi, 0.1, tx, ty))


@given(speeds(1.0, 40.0), angles(), floats(0.0, 0.999, [0.0, 0.999]))
def test_course_rate_gain_at_least_half_when_slower(v, psi, ratio):
    # |T| < v: lambda_u >= 1/2 (thesis §2.2), up to rounding.
    tx, ty = ratio * v * math.cos(1.0), ratio * v * math.sin(1.0)
    assert course_rate_gain(v, psi, tx, ty) >= 0.5 - 1e-9


@given(speeds(1.0, 40.0), angles())
def test_course_rate_gain_finite_at_vr_zero(v, alpha):
    # GIVEN |T| = v and the heading along T, v_r = 0 exactly; THEN lambda_u is finite (0 by
    # the V_EPSILON guard: the numerator vanishes with v_r^2).
    tx, ty = v * math.cos(alpha), v * math.sin(alpha)
    lam = course_rate_gain(v, alpha, tx, ty)
    assert math.isfinite(lam)
    assert math.isfinite(relative_course(v, alpha, tx, ty))


@given(speeds(), angles(), angles(), distances())
def test_polar_rates_finite_at_r_zero(vr, chi, theta, r):
    dr, dtheta = polar_rates(vr, chi, theta, r)
    assert math.isfinite(dr) and abs(dr) <= vr + 1e-12
    assume(vr < 1e3)
    assert math.isfinite(dtheta)


@given(floats(-10, 10), floats(-10, 10), floats(0, 100))
def test_heading_rate_lag_finite(uc, u, k5):
    assert math.isfinite(heading_rate_lag(uc, u, k5))
