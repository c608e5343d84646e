"""Adaptive observer of the moving-source velocity, thesis §6.2.2, eqs. (6.15)-(6.27).

Observer state (per run): (f_hat [fu], v_sx_hat [m/s], v_sy_hat [m/s]); it lives in the state
the simulator integrates, this module only gives its time derivative.

Gains: k -> ``sign_gain`` [fu/s] (Table 6.1: k = 0.4, held constant as in the thesis;
(6.22) says what it should dominate, see ``sign_gain_requirement``), L -> ``linear_gain`` [1/s].

Choice of L (left open by the thesis). Along the direction of G the error dynamics of
(6.16)-(6.21) with exact G are the linear oscillator

    d(Delta f)/dt = -L Delta f - |G| Delta v_par,   d(Delta v_par)/dt = |G| Delta f,

i.e. s^2 + L s + |G|^2: natural frequency |G| [1/s] (the update law (6.21) has an implicit unit
adaptation gain) and damping ratio L / (2 |G|). For the §6.4 field with Table 6.1
(f_max = 800, alpha = 1/1600, beta = 1), ||grad f|| = f_max alpha sech^2(alpha r) is 0.398 fu/m
at the scenarios' initial leader position (r = 781 m) and 0.469 fu/m on the f_d = 600 level
(r = 409 m). ``DEFAULT_LINEAR_GAIN`` = 1.0 /s gives damping 1.07-1.26: close to the fastest
non-oscillating choice L = 2|G| (poles -0.33 and -0.67 /s on the level, time constant ~3 s),
fast against the ~320 s it takes the leader to circle the level (which is what makes the
component of Delta v_s across G observable), and it passes measurement noise on f_1 to
f_hat' with gain 1 only. A larger L slows the along-G convergence (slow pole -> -|G|^2 / L),
a smaller one makes it oscillate. The component of Delta v_s *across* G is only corrected as
G rotates (rate w, ~0.02 rad/s while circling the level): with time-scale separation it decays
at about w^2 L / |G|^2 (~0.002 /s, a time constant of several hundred seconds). Over 16 random
initial headings of scenarios two/three (2000 s) L = 1 gave the lowest median level error of
L in {0.3, 1, 3, 10} at k = 0.4.

Dead zone (a property of (6.16) with constant k, measured in tests and docs/ch6.md): once the
sliding mode holds Delta f_1 = 0 the adaptation (6.21) stops, so any Delta v_s with
|G . Delta v_s + Delta G . (r_1' - v_s)| < k is never corrected: the residual velocity error is
set by k / ||G|| (~0.85 m/s here) and by the transient history, not only by Delta G as (6.27)
suggests.
"""

import math

import numba as nb

from ..numerics import sign, ufunc_twin

#: k of (6.16), Table 6.1 [fu/s].
DEFAULT_SIGN_GAIN = 0.4
#: L of (6.16), chosen in the module docstring [1/s].
DEFAULT_LINEAR_GAIN = 1.0

_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def observer_rates(leader_velocity_x, leader_velocity_y, leader_reading, gradient_x, gradient_y,
                   f_hat, vsx_hat, vsy_hat, linear_gain, sign_gain):
    """Adaptive observer (6.16) with the update laws (6.21).

    f_hat'    = G_x (x_1' - v_sx_hat) + G_y (y_1' - v_sy_hat) + L Delta f_1 + k sgn(Delta f_1)
    v_sx_hat' = -Delta f_1 G_x,   v_sy_hat' = -Delta f_1 G_y,   Delta f_1 = f_1 - f_hat.

    ``leader_velocity_*`` (x_1', y_1') [m/s] (known to the leader), ``leader_reading`` f_1 [fu]
    (measured), ``gradient_*`` the estimate G of (6.4) [fu/m]. sgn(0) = 0. Returns
    (f_hat' [fu/s], v_sx_hat' [m/s^2], v_sy_hat' [m/s^2]); finite for finite input.
    """
    df = leader_reading - f_hat
    f_hat_rate = (gradient_x * (leader_velocity_x - vsx_hat)
                  + gradient_y * (leader_velocity_y - vsy_hat)
                  + linear_gain * df + sign_gain * sign(df))
    return f_hat_rate, -df * gradient_x, -df * gradient_y


@nb.njit(cache=True, error_model="numpy")
def observer_lyapunov(field_error, velocity_error_x, velocity_error_y):
    """V_1 = (Delta f_1^2 + Delta v_sx^2 + Delta v_sy^2) / 2, eq. (6.18)."""
    return 0.5 * (field_error * field_error + velocity_error_x * velocity_error_x
                  + velocity_error_y * velocity_error_y)


@nb.njit(cache=True, error_model="numpy")
def sign_gain_requirement(gradient_error_sup, leader_airspeed, source_speed):
    """Right-hand side of (6.22): ||Delta G||_inf (v_1 + ||v_s||) [fu/s].

    ``gradient_error_sup`` = sup over time of ||Delta G|| [fu/m] (the thesis's ||.||_inf, a time
    sup-norm). The sign term k sgn(Delta f_1) rejects the gradient error in (6.17) when k is
    at least this value; (6.23) then gives V_1' <= -L Delta f_1^2.
    """
    return gradient_error_sup * (leader_airspeed + source_speed)


@nb.njit(cache=True, error_model="numpy")
def velocity_error_bound(gradient_error_sup, leader_airspeed, source_speed, min_gradient_norm):
    """Bound (6.27): ||Delta v_s|| <= 2 ||Delta G||_inf (v_1 + ||v_s||) / min_S ||G|| [m/s].

    ``min_gradient_norm`` = smallest ||G|| over the region S the leader flies in [fu/m];
    +inf when it is 0 (no bound: the velocity is unobservable where the field is flat).
    """
    if not (min_gradient_norm > 0.0):
        return math.inf
    return 2.0 * gradient_error_sup * (leader_airspeed + source_speed) / min_gradient_norm


observer_lyapunov_u = ufunc_twin(observer_lyapunov, _F8_3)
sign_gain_requirement_u = ufunc_twin(sign_gain_requirement, _F8_3)
velocity_error_bound_u = ufunc_twin(velocity_error_bound, _F8_4)
