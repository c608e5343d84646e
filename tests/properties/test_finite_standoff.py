"""guidance.standoff (3.1)-(3.6): finite at r = 0 (the switch to (3.6)), at r just above and
below R_EPSILON, for chi_e = +-pi and v_r = 0; chi_d and chi_e always in [-pi, pi)."""

import math

from _domain import PI, angles, distances, floats, speeds
from hypothesis import given

from standoff.guidance.standoff import (approach_angle, course_error, desired_course,
                                        desired_course_rate, lyapunov_distance,
                                        lyapunov_distance_rate)
from standoff.numerics import R_EPSILON

RD = floats(1.0, 5000.0, [1.0, 400.0, 5000.0])
XY = floats(-1e5, 1e5, [0.0, -0.0, 1e-300, R_EPSILON, -R_EPSILON, 0.5 * R_EPSILON])


@given(XY, XY, angles(), RD)
def test_desired_course_and_error_wrapped(x, y, chi, rd):
    chi_d = desired_course(x, y, chi, rd)
    assert math.isfinite(chi_d) and -PI <= chi_d < PI
    e = course_error(chi, chi_d)
    assert math.isfinite(e) and -PI <= e < PI


@given(angles(), RD)
def test_on_top_of_the_target_the_error_is_zero(chi, rd):
    # r = 0: theta := chi, phi = 0, so chi_d = <chi> and chi_e = 0 (3.1).
    assert abs(course_error(chi, desired_course(0.0, 0.0, chi, rd))) <= 1e-13


@given(distances(), speeds(), floats(-PI, PI, [PI, -PI, 0.0]), RD)
def test_desired_course_rate_finite(r, vr, chi_e, rd):
    rate = desired_course_rate(r, vr, chi_e, rd)
    assert math.isfinite(rate)
    # |(3.5)| <= 2 v_r / r, and (3.6) = 4 v_r / r_d below R_EPSILON
    bound = 4.0 * vr / rd if r < R_EPSILON else 2.0 * vr / r
    assert abs(rate) <= bound * (1 + 1e-12) + 1e-300


@given(distances(), speeds(), RD)
def test_lyapunov_finite_and_rate_nonpositive(r, vr, rd):
    assert math.isfinite(lyapunov_distance(r, rd))
    vdot = lyapunov_distance_rate(r, vr, rd)
    assert math.isfinite(vdot) and vdot <= 0.0
    assert 0.0 <= approach_angle(r, rd) < PI
