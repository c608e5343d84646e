"""Saturated heading-rate controller (3.8) and the bound of Lemma 3.1."""

import math

import numpy as np
from hypothesis import given, strategies as st

from standoff.analysis.tracking import relative_speed_ratio_bound, required_heading_rate
from standoff.control.heading_rate import saturated_heading_rate, saturated_heading_rate_u
from standoff.models.kinematics import course_rate_gain_u, relative_speed_u


@given(st.floats(-math.pi, math.pi), st.floats(-10, 10), st.floats(0.5, 3), st.floats(0.01, 2),
       st.floats(0.01, 2))
def test_never_exceeds_w_max(chi_e, ff, lam, k, w):
    assert abs(saturated_heading_rate(chi_e, ff, lam, k, w)) <= w


def test_unsaturated_is_feedback_plus_feedforward():
    # w = -k chi_e + chi_d'/lambda_u: -0.2*0.1 + 0.04/0.8 = 0.03
    assert math.isclose(saturated_heading_rate(0.1, 0.04, 0.8, 0.2, 0.5), 0.03, rel_tol=1e-12)
    # saturated: -0.2*(-3) + 0 = 0.6 > 0.5 -> 0.5
    assert saturated_heading_rate(-3.0, 0.0, 1.0, 0.2, 0.5) == 0.5


def test_lemma_3_1_on_a_dense_heading_grid():
    # Lemma 3.1: v_r / lambda_u(psi) <= (v0 + T_v)^2 / v0 for every heading, with equality at
    # the heading opposite to T (xi = -1)
    psi = np.linspace(-math.pi, math.pi, 200001)
    for v0, tx, ty in [(20, 7, 5), (20, 0, 0), (20, -19, 0.5), (30, 3, -12)]:
        tv = math.hypot(tx, ty)
        ratio = relative_speed_u(v0, psi, tx, ty) / course_rate_gain_u(v0, psi, tx, ty)
        bound = relative_speed_ratio_bound(v0, tv)
        assert ratio.max() <= bound * (1 + 1e-12)
        assert ratio.max() >= bound * (1 - 1e-6)


def test_feasibility_condition_of_table_3_1():
    # (3.7) at Table 3.1: 4 (20 + sqrt(74))^2 / (20 * 400) = 0.4088... <= w_max = 0.5
    assert math.isclose(required_heading_rate(20.0, math.hypot(7, 5), 400.0),
                        4 * (20 + math.sqrt(74)) ** 2 / 8000, rel_tol=1e-12)
    assert required_heading_rate(20.0, math.hypot(7, 5), 400.0) < 0.5
    # Table 5.1, T = (6, 0): 4 * 26^2 / 8000 = 0.338 > 0.2 (violated; docs/notes.md)
    assert math.isclose(required_heading_rate(20.0, 6.0, 400.0), 0.338, rel_tol=1e-12)


def test_ufunc_twin_equals_loop():
    rng = np.random.default_rng(1)
    a = rng.uniform(-3, 3, (5, 40))
    got = saturated_heading_rate_u(a[0], a[1], np.abs(a[2]) + 0.5, 0.2, 0.5)
    assert np.array_equal(got, [saturated_heading_rate(a[0, i], a[1, i], abs(a[2, i]) + 0.5, 0.2, 0.5)
                                for i in range(40)])
