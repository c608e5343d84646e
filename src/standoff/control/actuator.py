"""Roll and airspeed dynamics between a law's commands and the kinematics (2.1).

Every heading-rate law's command u_c becomes a bank command through one map,
phi_c = atan(V u_c / g) limited to the bank limit (`bank_command`); the bank follows it with a
first-order response and a roll-rate limit (`first_order_lag_rate`, or the exact step
`first_order_lag_step`); the heading rate is the coordinated turn's psi' = g tan(phi) / V
(`coordinated_turn_rate`). The airspeed follows its command with the same first-order response,
without a rate limit. Sources: the level coordinated turn (lift balances weight,
L cos(phi) = m g, and its horizontal part turns the velocity, L sin(phi) = m V psi'; e.g. Beard &
McLain, "Small Unmanned Aircraft", 2012, ch. 9); the roll channel as a first-order lag with
roll-rate and bank limits, the limits PX4's fixed-wing attitude controller applies.

Relation to the thesis's heading-rate lag psi'' = k5 (psi'_c - psi') of §3.4.2: for small bank
angles without the limits, psi' ~ g phi / V, phi_c ~ V psi'_c / g, and the lag on phi gives
psi'' = (psi'_c - psi') / tau, i.e. k5 = 1 / roll_time_constant. roll_time_constant = 0 with no
rate limit is the ideal response psi' = psi'_c (within the bank limit).
Every function is a Numba scalar kernel; the ``*_u`` twins broadcast over arrays.
Symbols: phi -> ``bank`` [rad], tau -> ``time_constant`` [s], p_max -> ``max_rate``, g ->
``STANDARD_GRAVITY`` [m/s^2], V -> ``airspeed`` [m/s].
"""

import math

import numba as nb

from ..numerics import saturate, sign, ufunc_twin

#: Standard acceleration of gravity g [m/s^2] (ISO 80000-3).
STANDARD_GRAVITY = 9.80665

_F8_2 = "float64(float64,float64)"
_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"
_F8_5 = "float64(float64,float64,float64,float64,float64)"


@nb.njit(cache=True, error_model="numpy")
def coordinated_turn_rate(bank, airspeed):
    """Level coordinated turn psi' = g tan(phi) / V [rad/s]: L sin(phi) = m V psi', L cos(phi) = m g.

    bank phi in (-pi/2, pi/2) [rad], airspeed V > 0 [m/s].
    """
    return STANDARD_GRAVITY * math.tan(bank) / airspeed


@nb.njit(cache=True, error_model="numpy")
def bank_command(heading_rate_command, airspeed, max_bank):
    """phi_c = atan(V psi'_c / g) limited to [-phi_max, phi_max] [rad]: the inverse of the
    coordinated turn, the one map from every law's heading-rate command to a bank command.

    max_bank phi_max in (0, pi/2) [rad]; at the limit the turn rate is g tan(phi_max) / V.
    """
    return saturate(math.atan(airspeed * heading_rate_command / STANDARD_GRAVITY), max_bank)


@nb.njit(cache=True, error_model="numpy")
def first_order_lag_rate(value, command, time_constant, max_rate):
    """x' = sat((x_c - x) / tau, p_max): first-order response with a rate limit.

    time_constant tau > 0 [s]; max_rate p_max > 0 (math.inf: no limit) [unit of x per s]. The
    bank angle (roll_time_constant, max_roll_rate) and the airspeed (airspeed_time_constant,
    no limit) use it as their rate in an ODE integrator; tau = 0 is the ideal response x = x_c,
    which has no rate, and is taken by `first_order_lag_step`.
    """
    return saturate((command - value) / time_constant, max_rate)


@nb.njit(cache=True, error_model="numpy")
def first_order_lag_step(value, command, time_constant, max_rate, dt):
    """Exact x(t + dt) of x' = sat((x_c - x) / tau, p_max) for x_c held over the step dt [s].

    With e = x_c - x: while |e| > tau p_max the rate is limited and |e| falls linearly at p_max;
    once |e| <= tau p_max it decays as e^{-t / tau}. tau = 0: x moves at p_max straight to x_c
    (ideal, x = x_c, when p_max = math.inf). dt > 0.
    """
    e = command - value
    if time_constant == 0.0:
        travel = max_rate * dt
        return command if abs(e) <= travel else value + sign(e) * travel
    knee = time_constant * max_rate              # |e| below which the rate is not limited
    if abs(e) <= knee:
        return command - e * math.exp(-dt / time_constant)
    limited = (abs(e) - knee) / max_rate         # time spent at the rate limit [s]
    if dt <= limited:
        return value + sign(e) * max_rate * dt
    return command - sign(e) * knee * math.exp(-(dt - limited) / time_constant)


coordinated_turn_rate_u = ufunc_twin(coordinated_turn_rate, _F8_2)
bank_command_u = ufunc_twin(bank_command, _F8_3)
first_order_lag_rate_u = ufunc_twin(first_order_lag_rate, _F8_4)
first_order_lag_step_u = ufunc_twin(first_order_lag_step, _F8_5)
