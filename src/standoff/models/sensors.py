"""Sampled sensors: a measurement taken at a fixed rate, delivered after a latency, held.

A channel (GNSS position of the UAV, the target track) samples the true value at
t_k = k / rate_hz (optionally with Gaussian noise), delivers sample k at t_k + latency_s, and
holds the last delivered sample until the next one; deliveries falling in a dropout window are
lost (the held value stays). The samples still in flight wait in a ring buffer that the caller
owns (`sensor_buffers`); `sample_and_hold` is the compiled step. This is the zero-order hold
with a pure transport delay of sampled-data control, y(t) = x(t_k) for
t_k + latency <= t < t_{k+1} + latency.
"""

import math

import numba as nb
import numpy as np

#: Tolerance on the comparisons of time stamps [s]: sampling and delivery instants computed as
#: k / rate and t_k + latency must match an engine time k' dt despite rounding.
TIME_EPSILON = 1e-9
#: Slots of the counter array: samples taken, samples delivered (or lost to a dropout).
TAKEN, DELIVERED = 0, 1


@nb.njit(cache=True, error_model="numpy")
def sensor_capacity(rate_hz, latency_s):
    """Ring-buffer slots needed: the samples of one latency in flight, plus the newest and one spare."""
    return int(math.ceil(latency_s * rate_hz)) + 2


def sensor_buffers(n_channels, rate_hz, latency_s):
    """Fresh caller-owned state of one sensor: (stamps (cap,) [s], values (cap, n), counters (2,)).

    counters[TAKEN] and counters[DELIVERED] count the samples taken and delivered.
    """
    cap = sensor_capacity(rate_hz, latency_s)
    return np.full(cap, np.nan), np.zeros((cap, n_channels)), np.zeros(2, dtype=np.int64)


@nb.njit(cache=True, error_model="numpy")
def in_windows(time, windows):
    """Whether time [s] lies in one of the half-open windows [start, end), windows: (m, 2) [s]."""
    for i in range(windows.shape[0]):
        if windows[i, 0] <= time < windows[i, 1]:
            return True
    return False


@nb.njit(cache=True, error_model="numpy")
def sample_and_hold(time, true_value, noise, stamps, values, counters, held,
                    rate_hz, latency_s, noise_std, dropout):
    """One call of a sampled sensor at engine time t [s]; returns whether `held` was updated.

    Sampling: if t >= k / rate_hz for the next sample k, it is taken at t as
    true_value + noise_std * noise ((n,), noise N(0, 1) from the caller) into the ring buffer
    (stamps, values, counters of `sensor_buffers`). Delivery: every sample with
    t_k + latency_s <= t is delivered in order into held (n,) (caller-initialised, e.g. with
    the true initial value), unless t is in a dropout window ((m, 2) [start, end) [s]), when
    it is lost. The caller calls at every step, dt <= 1 / rate_hz.
    """
    cap = stamps.shape[0]
    k = counters[TAKEN]
    if time >= k / rate_hz - TIME_EPSILON:
        slot = k % cap
        stamps[slot] = time
        for i in range(held.shape[0]):
            values[slot, i] = true_value[i] + noise_std * noise[i]
        counters[TAKEN] = k + 1
    updated = False
    lost = in_windows(time, dropout)
    while (counters[DELIVERED] < counters[TAKEN]
           and stamps[counters[DELIVERED] % cap] + latency_s <= time + TIME_EPSILON):
        if not lost:
            for i in range(held.shape[0]):   # element by element: no temporary array
                held[i] = values[counters[DELIVERED] % cap, i]
            updated = True
        counters[DELIVERED] += 1
    return updated
