"""analysis.tracking (3.7), Lemmas 3.1-3.4: finite on their domains, including chi_e0 = +-pi
for the envelope and r0 just above r_d for r_sup; outside the domain a ValueError names it."""

import math

import numpy as np
import pytest
from _domain import PI, floats
from hypothesis import given

from standoff.analysis.tracking import (course_error_decay_rate, course_error_envelope,
                                        distance_upper_bound, feasibility_margin,
                                        feasibility_warnings, relative_speed_ratio_bound,
                                        required_heading_rate)

V0 = floats(1.0, 40.0)
RD = floats(10.0, 2000.0)


@given(V0, floats(0.0, 100.0, [0.0]), RD, floats(0.01, 2.0))
def test_feasibility_finite(v0, tv, rd, w):
    assert math.isfinite(relative_speed_ratio_bound(v0, tv))
    assert math.isfinite(required_heading_rate(v0, tv, rd))
    assert math.isfinite(feasibility_margin(w, v0, tv, rd))
    assert isinstance(feasibility_warnings(w, v0, tv, rd), list)


@given(floats(-PI, PI, [PI, -PI, 0.0]), floats(0.0, 1e4, [0.0]), floats(1e-6, 1.0))
def test_envelope_finite_in_range(chi_e0, t, k2):
    e = course_error_envelope(chi_e0, t, k2)
    assert np.isfinite(e) and 0.0 <= e <= PI
    assert e <= abs(chi_e0) + 1e-12 or abs(chi_e0) >= PI - 1e-12


@given(V0, floats(0.0, 0.99), RD, floats(0.01, 1.0))
def test_decay_rate_positive_when_slower(v0, ratio, rd, k):
    assert course_error_decay_rate(k, v0, ratio * v0, rd) > 0.0


@given(floats(1e-12, 3.0), floats(-PI + 1e-9, PI - 1e-9, [0.0, 1e-300]), V0, floats(0.0, 0.99),
       RD)
def test_distance_bound_finite_above_r_d(excess, chi_e0, v0, ratio, rd):
    r0 = rd * (1.0 + excess)
    k2 = course_error_decay_rate(0.2, v0, ratio * v0, rd)
    r_sup = distance_upper_bound(r0, chi_e0, v0, ratio * v0, rd, k2)
    assert math.isfinite(r_sup) and r_sup >= r0


def test_distance_bound_domain_named():
    with pytest.raises(ValueError, match="r0 > r_d"):
        distance_upper_bound(400.0, 0.3, 20.0, 8.6, 400.0, 0.05)
    with pytest.raises(ValueError, match="chi_e0 in"):
        distance_upper_bound(500.0, PI, 20.0, 8.6, 400.0, 0.05)


def test_distance_bound_one_ulp_above_r_d():
    # r0 = nextafter(r_d): tan(phi0/2 - pi/4) ~ 1e-16, r_sup large but finite.
    r0 = float(np.nextafter(400.0, 500.0))
    assert math.isfinite(distance_upper_bound(r0, 0.3, 20.0, 8.6, 400.0, 0.05))


def test_distance_bound_zero_decay_rate_is_a_named_error():
    with pytest.raises(ValueError):
        distance_upper_bound(500.0, 0.3, 20.0, 20.0, 400.0, 0.0)
