"""course_error_and_rate: (3.1), (3.4), (3.5)/(3.6) from position and velocity, one arctangent.

It must give the numbers of the angle forms (course_error of desired_course, desired_course_rate),
which the compiled simulator no longer calls on its hot path, to rounding.
"""

import math

import numpy as np
from hypothesis import given, strategies as st

from standoff.guidance.standoff import (approach_angle, approach_rotation, course_error,
                                        course_error_and_rate, course_error_half_tangent,
                                        desired_course, desired_course_rate)
from standoff.numerics import R_EPSILON, half_open, poly_atan2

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


def _branch_forms(x, y, vx, vy, rd):
    """course_error_and_rate and course_error_half_tangent as branches (the forms before the
    selects), from the same compiled pieces."""
    r = math.sqrt(x * x + y * y)
    if r < R_EPSILON:
        return 0.0, 4.0 * math.sqrt(vx * vx + vy * vy) / rd, 0.0
    cos_phi, sin_phi = approach_rotation(r, rd)
    radial, tangential = x * vx + y * vy, x * vy - y * vx
    s, c = tangential * cos_phi - radial * sin_phi, radial * cos_phi + tangential * sin_phi
    rho = math.sqrt(s * s + c * c)
    if c >= 0.0:
        half = abs(s) / (rho + c) if rho > 0.0 else 0.0
    else:
        half = (rho - c) / abs(s) if s != 0.0 else math.inf
    return half_open(poly_atan2(s, c)), (tangential + sin_phi * radial) / (r * r), half


def test_the_selects_give_the_bits_of_the_branches():
    # one root and one division for both sides of the r = 0 switch: the same operations on the
    # same operands as the branch taken, so the same bits, at the switch's edge too
    rng = np.random.default_rng(7)
    n = 20000
    scale = 10.0 ** rng.uniform(-12, 4, (n, 1))
    x, y = (rng.standard_normal((n, 2)) * scale).T
    edge = R_EPSILON * (1.0 + rng.integers(-8, 9, 2000) * 2.0 ** -52)   # r within 8 ulp of it
    x, y = np.r_[x, edge, 0.0, -0.0], np.r_[y, np.zeros(2000), 0.0, 0.0]
    vx, vy = rng.uniform(-40.0, 40.0, (2, x.size))
    for i in range(x.size):
        args = (float(x[i]), float(y[i]), float(vx[i]), float(vy[i]), RD)
        expected = _branch_forms(*args)
        got = (*course_error_and_rate(*args), course_error_half_tangent(*args))
        assert [v.hex() for v in got] == [v.hex() for v in expected], args
