"""The Lemma 3.3 figures of analysis.tracking: the measured ratio to the bound (3.19) and the
"much faster than this bound" figure of §3.4.1, on exact signals and on ch3.s1."""

import math

import numpy as np
import pytest

from standoff.analysis.tracking import (course_error_decay_ratio,
                                        course_error_ratio_at_bound_fraction)
from standoff.scenarios.metrics import lemma33_decay_rate
from standoff.scenarios.registry import load_scenario
from standoff.scenarios.runner import run
from standoff.simulation.tracking import simulate_tracking

K2 = 0.05
T = np.linspace(0.0, 100.0, 1001)


def _decaying(chi_e0, rate):
    """chi_e(t) with |tan(chi_e/2)| = |tan(chi_e0/2)| e^(-rate t) exactly."""
    return 2.0 * np.arctan(math.tan(0.5 * chi_e0) * np.exp(-rate * T))


def test_error_on_the_bound_gives_one():
    # GIVEN a course error that decays exactly as (3.19) with k2 = 0.05 1/s
    # THEN the max ratio is 1 and at t_b = ln 10 / 0.05 = 46.05 s the error is the bound (1, up
    # to the linear interpolation of an exponential over 0.1 s: (k2 dt)^2 / 8 = 3e-6)
    chi = _decaying(2.5, K2)
    assert course_error_decay_ratio(T, chi, K2) == pytest.approx(1.0, rel=1e-12)
    assert course_error_ratio_at_bound_fraction(T, chi, K2) == pytest.approx(1.0, rel=1e-5)


def test_twice_the_rate_gives_a_tenth():
    # GIVEN decay at 2 k2: at t_b the error is e^(-2 k2 t_b) = 0.01 of its start, the bound 0.1:
    # ratio 0.1; the max ratio (3.19) is 1, attained at t = 0
    chi = _decaying(-1.0, 2.0 * K2)
    assert course_error_ratio_at_bound_fraction(T, chi, K2) == pytest.approx(0.1, rel=1e-4)
    assert course_error_decay_ratio(T, chi, K2) == pytest.approx(1.0, rel=1e-12)


def test_slower_than_the_bound_is_seen():
    # GIVEN decay at k2 / 2: at t_b the error is 10^-0.5 = 0.316 of its start: ratio 3.16;
    # the max ratio is e^(k2 t_end / 2) = e^2.5 = 12.18
    chi = _decaying(1.0, 0.5 * K2)
    assert course_error_ratio_at_bound_fraction(T, chi, K2) == pytest.approx(10 ** 0.5, rel=1e-4)
    assert course_error_decay_ratio(T, chi, K2) == pytest.approx(math.exp(2.5), rel=1e-12)


def test_batch_equals_columns_and_short_horizon_is_nan():
    chi = np.stack([_decaying(2.5, K2), _decaying(-1.0, 2.0 * K2), np.zeros_like(T)], axis=1)
    rates = np.array([K2, K2, K2])
    both = course_error_ratio_at_bound_fraction(T, chi, rates)
    for j in range(2):
        assert both[j] == course_error_ratio_at_bound_fraction(T, chi[:, j], K2)
    assert np.isnan(both[2])                                          # chi_e0 = 0: undefined
    assert np.isnan(course_error_ratio_at_bound_fraction(T, chi[:, 0], 0.01))   # t_b = 230 s > 100 s


def test_an_initial_error_of_round_off_leaves_the_ratios_undefined():
    # GIVEN chi_e0 = 1e-12 rad (a start on the orbit: round-off, below COURSE_ERROR_FLOOR) that
    # then moves by round-off too: the ratios would divide by round-off; they are undefined
    # (NaN), as for chi_e0 = 0. Just above the floor (2e-9 rad, decaying at 2 k2) they are not.
    noise = 1e-12 * np.cos(T)
    assert np.isnan(course_error_decay_ratio(T, noise, K2))
    assert np.isnan(course_error_ratio_at_bound_fraction(T, noise, K2))
    above = _decaying(2e-9, 2.0 * K2)
    assert course_error_ratio_at_bound_fraction(T, above, K2) == pytest.approx(0.1, rel=1e-4)


def test_ch3_s1_is_much_faster_and_a_slow_gain_is_caught():
    # GIVEN ch3.s1 (k2 = (20 - |(7, 5)|) / 400 = 0.0285 1/s, t_b = 80.8 s)
    sc = load_scenario("ch3.s1", [])
    k2 = lemma33_decay_rate(sc)
    assert k2 == pytest.approx((20.0 - math.hypot(7.0, 5.0)) / 400.0, rel=1e-12)
    # THEN the claim's figure is a measured ratio, neither 0 nor 1, far below 0.5
    fig = run(sc).metrics["uavs"][0]["lemma33_ratio_at_bound_tenth"]
    assert 0.0 < fig < 1e-3
    # WHEN the law's gain is cut to k = 0.005 1/s (k / 40) while the bound keeps k2 = 0.0285
    res = simulate_tracking(load_scenario("ch3.s1", ["control.laws.saturated.gain=0.005"]))
    slow = course_error_ratio_at_bound_fraction(res.t, res["course_error"][:, 0, 0], k2)
    # THEN the figure exceeds 0.5 (the claim fails) and the bound (3.19) itself is exceeded
    assert slow > 0.5
    assert course_error_decay_ratio(res.t, res["course_error"][:, 0, 0], k2) > 1.0
