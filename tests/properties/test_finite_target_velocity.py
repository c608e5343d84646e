"""estimators.target_velocity (3.25)-(3.31): |T_hat| < T* for any parameter (incl. +-inf),
observer rates finite, the Lyapunov function finite and above its bound (3.31) even for large
parameters (no cosh overflow)."""

import math

import numpy as np
import pytest
from _domain import angles, floats, speeds
from hypothesis import given

from standoff.estimators.target_velocity import (bounded_estimate, observer_lyapunov,
                                                 observer_rates, velocity_to_parameter)

PHI = floats(-1e6, 1e6, [0.0, 710.0, -710.0, 1e6])
POS = floats(-1e5, 1e5, [0.0])
TSTAR = floats(0.1, 100.0)


@given(floats(-1e308, 1e308, [0.0, 1e308]), TSTAR)
def test_estimate_bounded(phi, tstar):
    t = bounded_estimate(phi, tstar)
    assert math.isfinite(t) and abs(t) <= tstar
    assert abs(bounded_estimate(math.inf, tstar)) == tstar


@given(speeds(1.0, 40.0), angles(), POS, POS, POS, POS, PHI, PHI, floats(0.0, 10.0),
       floats(0.0, 10.0), floats(0.0, 1.0), TSTAR)
def test_observer_rates_finite(v, psi, xm, ym, xh, yh, px, py, k3, k4, g, tstar):
    tx, ty = bounded_estimate(px, tstar), bounded_estimate(py, tstar)
    assert all(math.isfinite(r) for r in observer_rates(v, math.cos(psi), math.sin(psi), xm, ym,
                                                         xh, yh, tx, ty, k3, k4, g))


@given(POS, POS, PHI, PHI, floats(-5.0, 5.0), floats(-5.0, 5.0), floats(1e-3, 1.0), TSTAR)
def test_lyapunov_finite_and_bounded_below(ex, ey, pxh, pyh, px, py, g, tstar):
    V = observer_lyapunov(ex, ey, pxh, pyh, px, py, g, tstar)
    assert np.isfinite(V)
    assert V >= -2.0 * tstar * math.log(2.0) / g * (1 + 1e-9) - 1e-9   # (3.31)


def test_velocity_to_parameter_domain():
    with pytest.raises(ValueError, match="T\\* = 10"):
        velocity_to_parameter([10.0, 0.0], 10.0)
    assert np.all(np.isfinite(velocity_to_parameter([9.999, -9.999], 10.0)))
