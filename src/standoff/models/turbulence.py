"""Wind disturbances: Dryden turbulence, the discrete 1 - cos gust, a slowly drifting mean wind.

Sources: MIL-F-8785C, "Flying qualities of piloted airplanes" (1980), its low-altitude
disturbance model (altitude h < 1000 ft) with the Dryden form of the spectra, and its discrete
gust; MIL-HDBK-1797 repeats both. The standard writes them in feet; the code takes and returns SI.

Frozen field: a UAV at airspeed V meets the spatial frequency Omega [rad/m] at the temporal
frequency omega = V Omega [rad/s]. Symbols: sigma_u = sigma_v -> ``intensity`` [m/s],
L_u = L_v -> ``scale_length`` [m], W20 -> ``wind_speed_at_6m`` [m/s], V -> ``airspeed`` [m/s].
Choices (docs/world.md): horizontal components only (u along the turbulence axis, v to its
left), the filters discretized exactly for the fixed step at the nominal airspeed.
"""

import functools
import math
from typing import NamedTuple

import numba as nb
import numpy as np

from .gauss_markov import exact_discretization, linear_gaussian_step3, stationary_covariance

FOOT = 0.3048                   # [m]
KNOT = 1852.0 / 3600.0          # [m/s]
#: Validity of the low-altitude model, 10 ft < h < 1000 ft [m].
LOW_ALTITUDE_RANGE = (10.0 * FOOT, 1000.0 * FOOT)
#: W20 of each probability-of-exceedance level of the low-altitude model [m/s]
#: (MIL-F-8785C: light 15 kt, moderate 30 kt, severe 45 kt).
WIND_SPEED_AT_6M = {"light": 15.0 * KNOT, "moderate": 30.0 * KNOT, "severe": 45.0 * KNOT}
#: Dryden filter state: one for u (first order), two for v (second order).
DRYDEN_STATES = 3


def _altitude_factor(altitude):
    """0.177 + 0.000823 h, h in feet: the common factor of the low-altitude L_u and sigma_u."""
    return 0.177 + 0.000823 * (np.asarray(altitude, dtype=np.float64) / FOOT)


def low_altitude_scale_length(altitude):
    """L_u = L_v = h / (0.177 + 0.000823 h)^1.2 [m], h in feet: MIL-F-8785C low-altitude model.

    altitude h [m] within LOW_ALTITUDE_RANGE; broadcasts.
    """
    return np.asarray(altitude, dtype=np.float64) / _altitude_factor(altitude) ** 1.2


def low_altitude_intensity(altitude, wind_speed_at_6m):
    """sigma_u = sigma_v = 0.1 W20 / (0.177 + 0.000823 h)^0.4 [m/s]: MIL-F-8785C low altitude.

    sigma_w = 0.1 W20 and sigma_u / sigma_w = sigma_v / sigma_w = (0.177 + 0.000823 h)^-0.4,
    h in feet. altitude [m], wind_speed_at_6m W20 [m/s]; broadcasts.
    """
    return 0.1 * np.asarray(wind_speed_at_6m, dtype=np.float64) / _altitude_factor(altitude) ** 0.4


def longitudinal_spectrum(spatial_frequency, intensity, scale_length):
    """Phi_u(Omega) = sigma^2 (2 L / pi) / (1 + (L Omega)^2): Dryden form, MIL-F-8785C.

    One-sided in Omega [rad/m] (its integral over [0, inf) is sigma^2) [m^3/s^2].
    """
    lw = scale_length * np.asarray(spatial_frequency, dtype=np.float64)
    return intensity ** 2 * (2.0 * scale_length / math.pi) / (1.0 + lw * lw)


def lateral_spectrum(spatial_frequency, intensity, scale_length):
    """Phi_v(Omega) = sigma^2 (L / pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2: Dryden, MIL-F-8785C.

    One-sided in Omega [rad/m] (its integral over [0, inf) is sigma^2) [m^3/s^2].
    """
    lw2 = (scale_length * np.asarray(spatial_frequency, dtype=np.float64)) ** 2
    return intensity ** 2 * (scale_length / math.pi) * (1.0 + 3.0 * lw2) / (1.0 + lw2) ** 2


class DrydenDiscretization(NamedTuple):
    """The Dryden forming filters sampled exactly at a fixed step (built by `dryden_filters`).

    State x = (x_u, x_v1, x_v2); u = output[0] @ x, v = output[1] @ x [m/s].
    """

    transition: np.ndarray       # Phi = e^{A dt}, (3, 3)
    noise_factor: np.ndarray     # G, G G^T = Q_d, (3, 3); multiplies N(0, I) draws
    output: np.ndarray           # C, (2, 3) [m/s per state unit]
    initial_factor: np.ndarray   # Cholesky factor of the stationary covariance, (3, 3)
    dt: float                    # [s]


def dryden_state_space(intensity, scale_length, airspeed):
    """(A, B, q, C) of the Dryden forming filters (MIL-F-8785C), time constant tau = L / V.

    u: H_u(s) = sigma sqrt(2 L / (pi V)) / (1 + tau s), realised x_u' = (w_u - x_u) / tau,
    u = x_u, with white w_u of intensity q_u = 2 sigma^2 tau.
    v: H_v(s) = sigma sqrt(L / (pi V)) (1 + sqrt(3) tau s) / (1 + tau s)^2, realised in
    controllable form x_v1' = x_v2, x_v2' = -x_v1 / tau^2 - 2 x_v2 / tau + w_v,
    v = (x_v1 + sqrt(3) tau x_v2) / tau^2, with q_v = sigma^2 tau.
    Intensity q of white w (E[w(t) w(s)] = q delta(t - s)) gives the output the one-sided PSD
    q |G(j omega)|^2 / pi, equal to Phi(omega / V) / V: the spectra above in time.
    """
    tau = scale_length / airspeed
    a = np.array([[-1.0 / tau, 0.0, 0.0],
                  [0.0, 0.0, 1.0],
                  [0.0, -1.0 / tau ** 2, -2.0 / tau]])
    b = np.array([[1.0 / tau, 0.0], [0.0, 0.0], [0.0, 1.0]])
    q = np.diag([2.0 * intensity ** 2 * tau, intensity ** 2 * tau])
    c = np.array([[1.0, 0.0, 0.0], [0.0, 1.0 / tau ** 2, math.sqrt(3.0) / tau]])
    return a, b, q, c


@functools.lru_cache(maxsize=64)
def dryden_filters(intensity, scale_length, airspeed, dt):
    """The horizontal Dryden forming filters (MIL-F-8785C) discretized exactly for the step dt.

    Built once at setup (Van Loan's method, models/gauss_markov.py); the compiled
    `dryden_step` then only multiplies. The u block is the exact AR(1)
    x[k+1] = e^{-V dt / L} x[k] + sigma sqrt(1 - e^{-2 V dt / L}) n[k].
    intensity sigma [m/s] (0 gives a zero process), scale_length L [m], airspeed V [m/s], dt [s].
    Computed once per set of arguments and shared (the runs of a batch have the same): its
    arrays are read-only.
    """
    a, b, q, c = dryden_state_space(1.0, scale_length, airspeed)   # G and P0 are linear in sigma
    phi, g = exact_discretization(a, b, q, dt)
    p0 = np.linalg.cholesky(stationary_covariance(a, b, q))
    filters = DrydenDiscretization(phi, intensity * g, c, intensity * p0, float(dt))
    for array in (filters.transition, filters.noise_factor, filters.output,
                  filters.initial_factor):
        array.flags.writeable = False
    return filters


@nb.njit(cache=True, error_model="numpy")
def dryden_step(x0, x1, x2, n0, n1, n2, transition, noise_factor, output):
    """One exact step of the Dryden filters (MIL-F-8785C): x[k+1] = Phi x[k] + G n[k].

    State x = (x0, x1, x2), N(0, 1) draws (n0, n1, n2) from the caller; matrices of
    `dryden_filters`. Returns (x[k+1], u, v [m/s] at step k + 1). The state's step is
    `gauss_markov.linear_gaussian_step3` and u = C_0 . x, v = C_1 . x are summed from 0, on
    scalars: the bits of `linear_gaussian_step` without its arrays (0.06 against 0.58 ms for
    10 001 steps).
    """
    y, z1, z2 = linear_gaussian_step3(x0, x1, x2, n0, n1, n2, transition, noise_factor)
    c = output
    u = 0.0 + c[0, 0] * y + c[0, 1] * z1 + c[0, 2] * z2
    v = 0.0 + c[1, 0] * y + c[1, 1] * z1 + c[1, 2] * z2
    return y, z1, z2, u, v


@nb.njit(cache=True, error_model="numpy")
def dryden_series(noise, transition, noise_factor, output, initial_factor):
    """Batched driver: (u, v) of B independent Dryden runs, (T, B, 2) [m/s].

    noise: (T, B, 3) N(0, 1) draws, time-major (`gauss_markov.white_noise`); step 0 draws the
    stationary initial state (x = 0, Phi = 0, G = the initial factor), each later step is one
    `dryden_step`. Run b reads only noise[:, b], so its sequence does not depend on the batch.
    """
    n_steps, n_runs = noise.shape[0], noise.shape[1]
    out = np.empty((n_steps, n_runs, 2))
    none = np.zeros((DRYDEN_STATES, DRYDEN_STATES))
    for b in range(n_runs):
        x0, x1, x2, out[0, b, 0], out[0, b, 1] = dryden_step(
            0.0, 0.0, 0.0, noise[0, b, 0], noise[0, b, 1], noise[0, b, 2], none, initial_factor,
            output)
        for k in range(1, n_steps):
            x0, x1, x2, out[k, b, 0], out[k, b, 1] = dryden_step(
                x0, x1, x2, noise[k, b, 0], noise[k, b, 1], noise[k, b, 2], transition,
                noise_factor, output)
    return out


def sample_dryden(filters, n_steps, rng):
    """Reference sampler in plain NumPy: (u, v), each (n_steps,) [m/s], stationary from k = 0.

    The same process as `dryden_series` for one run, written independently for the tests.
    """
    x = filters.initial_factor @ rng.standard_normal(DRYDEN_STATES)
    out = np.empty((n_steps, 2))
    out[0] = filters.output @ x
    for k in range(1, n_steps):
        x = filters.transition @ x + filters.noise_factor @ rng.standard_normal(DRYDEN_STATES)
        out[k] = filters.output @ x
    return out[:, 0], out[:, 1]


@nb.njit(cache=True, error_model="numpy")
def turbulence_in_frame(longitudinal, lateral, axis_direction):
    """(W_x, W_y) [m/s] of turbulence components (u, v) on an axis at angle axis_direction [rad].

    u along the axis, v 90 deg to its left: the rotation of (u, v) by the axis angle. The
    low-altitude model aligns the axis with the mean wind (MIL-F-8785C).
    """
    c, s = math.cos(axis_direction), math.sin(axis_direction)
    return c * longitudinal - s * lateral, s * longitudinal + c * lateral


@nb.njit(cache=True, error_model="numpy")
def discrete_gust_profile(distance, amplitude, length, hold):
    """Discrete gust (MIL-F-8785C): V_m / 2 (1 - cos(pi x / d_m)) for 0 <= x <= d_m [m/s].

    distance x [m] flown into the gust, amplitude V_m [m/s], length d_m [m] (the distance to
    the peak). Before the gust (x < 0): 0. After the peak: V_m if hold (the standard's shape),
    else the cosine continues back to 0 at x = 2 d_m and stays there (a 1 - cos pulse).
    """
    if distance <= 0.0:
        return 0.0
    if distance >= length and hold:
        return amplitude
    if distance >= 2.0 * length:
        return 0.0
    return 0.5 * amplitude * (1.0 - math.cos(math.pi * distance / length))


@nb.njit(cache=True, error_model="numpy")
def discrete_gust(time, airspeed, start_time, amplitude, length, direction, hold):
    """(W_x, W_y) [m/s] of a discrete gust (MIL-F-8785C) met at start_time [s] and flown at V.

    The distance flown into the frozen gust is x = V (t - t_0); the gust blows along
    `direction` [rad] with the `discrete_gust_profile` magnitude.
    """
    m = discrete_gust_profile(airspeed * (time - start_time), amplitude, length, hold)
    return m * math.cos(direction), m * math.sin(direction)


@nb.njit(cache=True, error_model="numpy")
def drifting_wind(time, wind_x, wind_y, turn_rate, ramp_rate):
    """(W_x, W_y) [m/s]: a mean wind that turns at turn_rate [rad/s] and ramps at ramp_rate [m/s^2].

    Direction theta_0 + omega t and speed max(|W_0| + a t, 0) from the wind W_0 = (wind_x,
    wind_y) at t = 0. A zero W_0 has no direction: it ramps along +x, turning from there.
    """
    speed0 = math.hypot(wind_x, wind_y)
    heading0 = math.atan2(wind_y, wind_x) if speed0 > 0.0 else 0.0
    speed = max(speed0 + ramp_rate * time, 0.0)
    heading = heading0 + turn_rate * time
    return speed * math.cos(heading), speed * math.sin(heading)
