"""control.heading_rate (3.8): |u| <= w_max and finite for every finite input, including
lambda_u = 0 (v_r = 0), where the feedforward chi_d'/lambda_u was 0/0 = NaN before the
``guarded_course_rate_gain`` guard (found and fixed here)."""

import math

from _domain import PI, angles, floats, speeds
from hypothesis import given

from standoff.control.heading_rate import (guarded_course_rate_gain, saturated_heading_rate,
                                           unsaturated_heading_rate)
from standoff.guidance.standoff import course_error, desired_course, desired_course_rate
from standoff.models.kinematics import course_rate_gain, relative_course, relative_speed
from standoff.numerics import EPSILON

LAMBDA = floats(-1e6, 1e6, [0.0, -0.0, 1e-300, -1e-300, EPSILON, 0.5, 1.0])


@given(floats(-PI, PI, [PI, -PI]), floats(-1e12, 1e12, [0.0]), LAMBDA, floats(1e-3, 10.0),
       floats(1e-3, 5.0))
def test_saturated_rate_finite_and_bounded(chi_e, chi_d_rate, lam, k, w_max):
    u = saturated_heading_rate(chi_e, chi_d_rate, lam, k, w_max)
    assert math.isfinite(u) and abs(u) <= w_max
    assert math.isfinite(unsaturated_heading_rate(chi_e, chi_d_rate, lam, k))


def test_zero_over_zero_feedforward():
    # GIVEN chi_d' = 0 and lambda_u = 0 (v_r = 0), THEN w = -k chi_e (feedforward 0), not NaN.
    assert unsaturated_heading_rate(0.1, 0.0, 0.0, 0.2) == -0.2 * 0.1
    assert guarded_course_rate_gain(0.0) == EPSILON
    assert guarded_course_rate_gain(-1e-300) == -EPSILON
    assert guarded_course_rate_gain(0.7) == 0.7


@given(speeds(1.0, 40.0), angles(), floats(0.0, 1.0, [0.0, 1.0, 0.999999]), angles(),
       floats(-2e3, 2e3, [0.0]), floats(-2e3, 2e3, [0.0]), floats(50.0, 1000.0))
def test_whole_chain_of_laws_finite(v, psi, ratio, alpha, x, y, rd):
    # The composed law of the simulator: kinematics -> (3.1) -> (3.5)/(3.6) -> (3.8), with
    # |T| up to v (ratio = 1 with alpha = psi is v_r = 0 exactly) and r down to 0.
    tx, ty = ratio * v * math.cos(alpha), ratio * v * math.sin(alpha)
    vr = relative_speed(v, psi, tx, ty)
    chi = relative_course(v, psi, tx, ty)
    chi_e = course_error(chi, desired_course(x, y, chi, rd))
    rate = desired_course_rate(math.hypot(x, y), vr, chi_e, rd)
    u = saturated_heading_rate(chi_e, rate, course_rate_gain(v, psi, tx, ty), 0.2, 0.5)
    assert math.isfinite(u) and abs(u) <= 0.5


def test_vr_zero_exactly():
    # v = |T| = 20 m/s, heading along T: v_r = 0 and chi_d' = 0; lambda_u is rounding noise
    # over V_EPSILON^2 (0 at psi = 0, ~6e4 at psi = 0.3) but finite, so u = -k chi_e.
    v = 20.0
    for psi in (0.0, 0.3):
        tx, ty = v * math.cos(psi), v * math.sin(psi)
        assert relative_speed(v, psi, tx, ty) == 0.0
        lam = course_rate_gain(v, psi, tx, ty)
        assert math.isfinite(lam)
        u = saturated_heading_rate(0.2, desired_course_rate(100.0, 0.0, 0.2, 400.0), lam, 0.2, 0.5)
        assert u == -0.2 * 0.2
