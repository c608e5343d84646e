"""The wind of a tracking run varying in time: [world.turbulence], [world.gust], [world.wind_drift].

`wind_disturbance` samples dW(t_k) = W(t_k) - W_0 at every step of one run, W_0 being
[world] wind_velocity: the drift and the gust are deterministic (models/turbulence.py); the
Dryden turbulence is drawn from the run's own generator, seeded by its run seed and
TURBULENCE_STREAM only, so a run's turbulence does not depend on its batch nor on the kernel's
other draws. The filters and the distance flown into a gust use the nominal airspeed v0.
"""

import math
from functools import lru_cache

import numba as nb
import numpy as np

from ..models.turbulence import (DRYDEN_STATES, discrete_gust, drifting_wind, dryden_series,
                                 turbulence_in_frame)

#: Second word of the turbulence generator's seed [run seed, TURBULENCE_STREAM]: its own stream.
TURBULENCE_STREAM = 13


@nb.njit(cache=True, error_model="numpy")
def _deterministic_series(w0x, w0y, drift, turn_rate, ramp_rate, gust, airspeed, start_time,
                          amplitude, length, direction, hold, dt, n_steps):
    """dW (n_steps + 1, 2) [m/s] at t_k = k dt: the drift's (``drift``), plus the gust's."""
    out = np.zeros((n_steps + 1, 2))
    for k in range(n_steps + 1):
        tk = dt * k
        if drift:
            wx, wy = drifting_wind(tk, w0x, w0y, turn_rate, ramp_rate)
            out[k, 0], out[k, 1] = wx - w0x, wy - w0y
        if gust:
            gx, gy = discrete_gust(tk, airspeed, start_time, amplitude, length, direction, hold)
            out[k, 0] += gx
            out[k, 1] += gy
    return out


@lru_cache(maxsize=8)
def _deterministic_part(world, airspeed, dt, n_steps):
    """dW of the drift and the gust at t_k = k dt, (n_steps + 1, 2) [m/s]; computed once per
    (world, v0, dt, n_steps) and shared by the runs of a batch (read-only)."""
    d, g = world.wind_drift, world.gust
    drift = (d.turn_rate, d.ramp_rate) if d is not None else (0.0, 0.0)
    gust = (g.start_time, g.amplitude, g.length, g.direction) if g is not None else (0, 0, 1, 0)
    w0x, w0y = world.wind_velocity
    out = _deterministic_series(float(w0x), float(w0y), d is not None, *map(float, drift),
                                g is not None, float(airspeed), *map(float, gust),
                                g is not None and g.hold, float(dt), int(n_steps))
    out.flags.writeable = False
    return out


def turbulence_axis(world):
    """Direction of the turbulence u axis [rad]: `axis_direction`, else the mean wind's (+x if
    there is none)."""
    if world.turbulence.axis_direction is not None:
        return world.turbulence.axis_direction
    wx, wy = world.wind_velocity
    return math.atan2(wy, wx) if (wx, wy) != (0.0, 0.0) else 0.0


def wind_disturbance(world, airspeed, dt, n_steps, run_seed):
    """dW (n_steps + 1, 2) [m/s] of one run at t_k = k dt: drift + gust + Dryden turbulence.

    world: a ``WorldSpec`` with ``varying_wind``; airspeed v0 [m/s]; run_seed: the run's seed.
    """
    out = _deterministic_part(world, float(airspeed), float(dt), int(n_steps)).copy()
    if world.turbulence is not None:
        f = world.turbulence.filters(airspeed, dt)
        rng = np.random.default_rng([int(run_seed), TURBULENCE_STREAM])
        noise = rng.standard_normal((n_steps + 1, 1, DRYDEN_STATES))
        uv = dryden_series(noise, f.transition, f.noise_factor, f.output, f.initial_factor)[:, 0]
        wx, wy = turbulence_in_frame(uv[:, 0], uv[:, 1], turbulence_axis(world))
        out[:, 0] += wx
        out[:, 1] += wy
    return out
