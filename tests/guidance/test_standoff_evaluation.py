"""course_error_and_rate: (3.1), (3.4), (3.5)/(3.6) from position and velocity, one arctangent.

It must give the numbers of the angle forms (course_error of desired_course, desired_course_rate),
which the compiled simulator no longer calls on its hot path, to rounding.
"""

import math

from hypothesis import given, strategies as st

from standoff.guidance.standoff import (approach_angle, approach_rotation, course_error,
                                        course_error_and_rate, desired_course, desired_course_rate)
from standoff.numerics import R_EPSILON

RD = 400.0


@given(st.floats(0.0, 1e5), st.floats(1.0, 5000.0))
def test_approach_rotation_is_cos_sin_of_phi(r, rd):
    c, s = approach_rotation(r, rd)
    phi = approach_angle(r, rd)
    assert math.isclose(c, math.cos(phi), abs_tol=1e-12) and math.isclose(s, math.sin(phi), abs_tol=1e-12)


@given(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(-math.pi, math.pi), st.floats(0.1, 60.0))
def test_equals_the_angle_forms(x, y, chi, vr):
    # GIVEN a relative position and a relative velocity v_r (cos chi, sin chi)
    vx, vy = vr * math.cos(chi), vr * math.sin(chi)
    chi_e, rate = course_error_and_rate(x, y, vx, vy, RD)
    # THEN chi_e = <chi - chi_d> of (3.4) with (3.1), and chi_d' is (3.5) at that chi_e
    expected = course_error(chi, desired_course(x, y, chi, RD))
    assert -math.pi <= chi_e < math.pi
    assert abs(math.remainder(chi_e - expected, 2 * math.pi)) < 1e-9
    r = math.hypot(x, y)
    assert math.isclose(rate, desired_course_rate(r, vr, expected, RD), rel_tol=1e-7,
                        abs_tol=1e-9 * vr / max(r, R_EPSILON))


def test_on_top_of_the_target():
    # (3.1) at r = 0: theta = chi, so chi_e = 0; (3.6): chi_d' = 4 v_r / r_d = 4 * 5 / 400
    chi_e, rate = course_error_and_rate(0.0, 0.0, 3.0, 4.0, RD)
    assert chi_e == 0.0 and rate == 4 * 5.0 / RD


def test_on_the_orbit_flying_the_orbit():
    # GIVEN r = r_d at theta = 0 and the relative velocity along +y (chi = pi/2 = theta + phi)
    # THEN chi_e = 0 and (3.5) = v_r / r_d (phi = pi/2: sin(pi/2) + 1 * cos(pi/2) = 1)
    chi_e, rate = course_error_and_rate(RD, 0.0, 0.0, 20.0, RD)
    assert abs(chi_e) < 1e-15 and math.isclose(rate, 20.0 / RD, rel_tol=1e-15)
