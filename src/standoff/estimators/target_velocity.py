"""Bounded adaptive observer of the moving-target velocity, thesis §3.3, eqs. (3.25)-(3.31).

State (per UAV): (x_hat, y_hat) [m], the observer's relative position, and
(phi_x_hat, phi_y_hat) [-], the tanh parameters of the estimate. Gains: k3, k4 [1/s]
-> ``position_gain_x/y``, gamma [1/(m s)] -> ``adaptation_gain``, T* [m/s] -> ``velocity_bound``.
"""

import math

import numba as nb
import numpy as np
from ..numerics import poly_tanh, ufunc_twin

_F8_2 = "float64(float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def bounded_estimate(phi_hat, velocity_bound):
    """Estimate parameterisation (3.26): T_hat = T* tanh(phi_hat) [m/s]; |T_hat| <= T* always.

    tanh is ``numerics.poly_tanh`` (<= 2 ulp), not libm's: in the engine's lane loops a libm
    call runs once per lane, and this runs at every RK4 stage of an observer run."""
    return velocity_bound * poly_tanh(phi_hat)


@nb.njit(cache=True, error_model="numpy")
def observer_rates(airspeed, cos_heading, sin_heading, x_meas, y_meas, x_hat, y_hat, estimate_x,
                   estimate_y, position_gain_x, position_gain_y, adaptation_gain):
    """Observer (3.27) with the update laws (3.28).

    x_hat' = v cos psi - T_hat_x + k3 (x_r - x_hat),  phi_x_hat' = -gamma (x_r - x_hat),
    and likewise in y with k4. ``cos_heading, sin_heading`` are cos psi, sin psi (the caller's:
    the engine has them from the stage's ``poly_sincos``); ``x_meas, y_meas`` is the (possibly
    noisy) measured relative position; ``estimate_x, estimate_y`` is T_hat, the bounded estimate
    (3.26) of the observer's phi_hat, which the caller has for its laws too. Returns (x_hat',
    y_hat', phi_x_hat', phi_y_hat').
    """
    ex = x_meas - x_hat
    ey = y_meas - y_hat
    return (airspeed * cos_heading - estimate_x + position_gain_x * ex,
            airspeed * sin_heading - estimate_y + position_gain_y * ey,
            -adaptation_gain * ex,
            -adaptation_gain * ey)


def observer_lyapunov(x_err, y_err, phi_x_hat, phi_y_hat, phi_x, phi_y, adaptation_gain,
                      velocity_bound):
    """Observer Lyapunov function (3.29) (NumPy, broadcasting).

    V = (x~^2 + y~^2)/2 + (T*/gamma) sum_{x,y}(log cosh phi_hat - phi_hat tanh phi);
    bounded below by -2 T* log(2) / gamma, eq. (3.31).
    """
    def logcosh(a):
        a = np.abs(a)
        return a + np.log1p(np.exp(-2.0 * a)) - math.log(2.0)

    return (0.5 * (x_err ** 2 + y_err ** 2)
            + velocity_bound / adaptation_gain
            * (logcosh(phi_x_hat) - phi_x_hat * np.tanh(phi_x)
               + logcosh(phi_y_hat) - phi_y_hat * np.tanh(phi_y)))


def velocity_to_parameter(velocity, velocity_bound):
    """Inverse of (3.25): phi = artanh(T / T*); requires |T| < T* (raises ValueError)."""
    v = np.asarray(velocity, dtype=float)
    if np.any(np.abs(v) >= velocity_bound):
        raise ValueError(f"moving target velocity {v.tolist()} m/s must satisfy |T_x|, |T_y| < "
                         f"T* = {velocity_bound} m/s (eq. 3.25)")
    return np.arctanh(v / velocity_bound)


bounded_estimate_u = ufunc_twin(bounded_estimate, _F8_2)
