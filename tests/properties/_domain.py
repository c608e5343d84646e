"""Hypothesis strategies shared by the finite-everywhere tests: each domain plus its singular
points (r = 0, chi_e = +-pi, v_r -> 0, angles at the wrap, tiny and huge magnitudes)."""

import math

import numpy as np
from hypothesis import strategies as st

PI = math.pi
BELOW_MINUS_PI = float(np.nextafter(-PI, -4.0))   # wrap_to_pi's rounding corner
ANGLE_SINGULAR = [0.0, -0.0, PI, -PI, BELOW_MINUS_PI, float(np.nextafter(PI, 4.0)), 2 * PI,
                  -2 * PI, 3 * PI, -3 * PI, 1e-300, -1e-300]


def floats(lo, hi, singular=()):
    """Finite floats in [lo, hi], with the listed singular values drawn often."""
    base = st.floats(lo, hi, allow_nan=False, allow_infinity=False)
    return st.one_of(st.sampled_from(list(singular)), base) if singular else base


def angles(limit=50.0):
    return floats(-limit, limit, ANGLE_SINGULAR)


def distances(hi=1e5):
    return floats(0.0, hi, [0.0, 5e-324, 1e-300, 1e-12, 1e-9, 1.0000001e-9, 1e-6, hi])


def speeds(lo=0.0, hi=60.0):
    return floats(lo, hi, [lo, hi] + ([1e-12] if lo <= 1e-12 else []))


def positives(lo, hi):
    return floats(lo, hi, [lo, hi])
