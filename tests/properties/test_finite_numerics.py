"""numerics: wrap_to_pi lands in [-pi, pi) for every finite angle (incl. the rounding corner
just below -pi, a bug found and fixed here), saturate and sign stay in range."""

import math

import numpy as np
from _domain import BELOW_MINUS_PI, PI, floats
from hypothesis import given
from hypothesis import strategies as st

from standoff.numerics import sat, saturate, saturate_u, sign, wrap_to_pi, wrap_to_pi_u


@given(floats(-1e15, 1e15, [BELOW_MINUS_PI, -PI, PI, 3 * PI, -3 * PI]))
def test_wrap_to_pi_half_open_interval(a):
    w = wrap_to_pi(a)
    assert math.isfinite(w) and -PI <= w < PI
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-6 + 1e-15 * abs(a))


def test_wrap_to_pi_rounding_corner():
    # GIVEN nextafter(-pi, -4) = -pi - 4.4e-16: (a + pi) % 2pi rounds to 2pi, so the unguarded
    # formula returned +pi, outside [-pi, pi). THEN the guard maps it to -pi (same angle).
    assert wrap_to_pi(BELOW_MINUS_PI) == -PI
    xs = -PI - np.linspace(0.0, 1e-12, 100001)
    w = wrap_to_pi_u(xs)
    assert np.all((w >= -PI) & (w < PI))


def test_wrap_to_pi_at_pi_and_non_finite():
    assert wrap_to_pi(PI) == -PI and wrap_to_pi(-PI) == -PI and wrap_to_pi(0.0) == 0.0
    assert math.isnan(wrap_to_pi(math.inf)) and math.isnan(wrap_to_pi(math.nan))


@given(floats(-1e300, 1e300, [0.0, -0.0]), floats(0.0, 1e300, [0.0]))
def test_saturate_in_range(v, lim):
    s = saturate(v, lim)
    assert -lim <= s <= lim and math.isfinite(s)
    assert saturate_u(np.array([v]), lim)[0] == s
    assert -1.0 <= sat(v) <= 1.0


@given(st.floats(allow_nan=False))
def test_sign_values(v):
    assert sign(v) in (-1.0, 0.0, 1.0)
    assert sign(v) == (v > 0) - (v < 0)
