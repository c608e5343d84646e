"""The one wrap_to_pi (and wrap_near, its bits without a float modulo) and the one saturate."""

import math

import numba as nb
import numpy as np
from hypothesis import given, strategies as st

from standoff.numerics import (R2_EPSILON, R_EPSILON, half_open, saturate, wrap_near, wrap_to_pi,
                               wrap_to_pi_u)


def _python_wrap(a):
    """(a + pi) mod 2 pi - pi in Python's own float arithmetic, pi as -pi: the reference."""
    w = (a + math.pi) % (2.0 * math.pi) - math.pi
    return -math.pi if w >= math.pi else w


@given(st.floats(-1e6, 1e6))
def test_wrap_is_half_open_and_equivalent(a):
    w = wrap_to_pi(a)
    assert -math.pi <= w < math.pi
    assert abs(math.remainder(w - a, 2 * math.pi)) < 1e-9 * max(1.0, abs(a))


@given(st.floats(-5.0 * math.pi, 5.0 * math.pi, exclude_max=True))
def test_wrap_near_has_the_bits_of_the_float_modulo_within_five_pi(a):
    # a separation error (5.6): two phases in [-pi, pi] less tau_d in (0, 2 pi]
    assert wrap_near(a) == wrap_to_pi(a) == _python_wrap(a)


@given(st.floats(-1e6, 1e6))
def test_wrap_near_beyond_five_pi_is_the_same_angle_in_the_half_open_range(a):
    w = wrap_near(a)
    assert -math.pi <= w < math.pi
    assert abs(math.remainder(w - a, 2 * math.pi)) < 1e-9 * max(1.0, abs(a))
    assert wrap_to_pi(a) == _python_wrap(a)


def test_wrap_near_edges_and_a_loop_without_fmod():
    edges = [k * math.pi for k in range(-5, 5)] + [-0.0, 1e-300, np.nextafter(-math.pi, -4.0)]
    edges += [np.nextafter(a, s) for a in edges for s in (-np.inf, np.inf)]
    for a in edges:
        assert wrap_near(a) == wrap_to_pi(a) == _python_wrap(a), a
    assert all(math.isnan(wrap_near(a)) for a in (math.nan, math.inf, -math.inf))

    def loop(wrap):
        @nb.njit(error_model="numpy")
        def f(x, out):
            for i in range(x.shape[0]):
                out[i] = wrap(x[i])
        f(np.zeros(4), np.zeros(4))
        return next(iter(f.inspect_llvm().values()))
    # LLVM's frem is the float modulo (one fmod call a lane once vectorized)
    assert "frem" in loop(wrap_to_pi) and "frem" not in loop(wrap_near)


def test_wrap_edge_cases():
    assert wrap_to_pi(math.pi) == -math.pi
    assert wrap_to_pi(np.nextafter(-math.pi, -4.0)) < math.pi  # one ulp below -pi
    assert np.all(wrap_to_pi_u(np.array([-math.pi, math.pi, 3 * math.pi])) == -math.pi)


@given(st.floats(-1e9, 1e9), st.floats(0, 1e9))
def test_saturate(x, lim):
    y = saturate(x, lim)
    assert -lim <= y <= lim
    assert y == x or abs(y) == lim


@given(st.floats(-math.pi, math.pi))
def test_half_open_is_the_exact_wrap_of_an_arctangent(a):
    # an angle in [-pi, pi] is itself in [-pi, pi), but pi, which is -pi; wrap_to_pi agrees up
    # to its own rounding of a + pi (half an ulp of 2 pi; just below pi that rounds to -pi)
    h = half_open(a)
    assert -math.pi <= h < math.pi
    assert h == (-math.pi if a == math.pi else a)
    assert abs(math.remainder(h - wrap_to_pi(a), 2 * math.pi)) <= np.spacing(math.pi)


def test_half_open_keeps_what_wrap_to_pi_rounds_away():
    assert half_open(1e-20) == 1e-20 and wrap_to_pi(1e-20) == 0.0
    assert half_open(-0.0) == 0.0 and half_open(math.pi) == -math.pi == half_open(-math.pi)


def test_r2_epsilon_is_the_edge_of_r_epsilon_in_squares():
    # sqrt is correctly rounded, hence monotone: fl(sqrt(s)) < R_EPSILON for every s below the
    # edge and >= R_EPSILON from it on, so deciding r < R_EPSILON on s = r^2 changes nothing
    below = np.nextafter(R2_EPSILON, 0.0)
    assert math.sqrt(below) < R_EPSILON <= math.sqrt(R2_EPSILON)
