"""The lattice workload's kernel-only measurement, run as a script in a fresh process by
``standoff bench --lattice``, on this package and, with ``--against REV``, on another commit's
sources: it uses only ``load_scenario`` and ``simulate_tracking``, whose interface every commit
with the lattice bench shares.

    python lattice_kernel.py N_RUNS       # prints a JSON list, one row per thread count
"""

import json
import math
import sys
import time

import numba as nb
import numpy as np

from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk


def lattice_poses(n_runs=1000):
    """(n, 1, 3) starts (x_r [m], y_r [m], psi [rad]) of the lattice."""
    i = np.arange(n_runs)
    return np.stack([-2000.0 + 4000.0 * ((37 * i) % 1000) / 1000.0,
                     -2000.0 + 4000.0 * ((91 * i) % 1000) / 1000.0,
                     -math.pi + 2.0 * math.pi * ((53 * i) % 997) / 997.0], axis=-1)[:, None, :]


def lattice_scenario():
    """ch3.s1 over the workload's 300 s."""
    return load_scenario("ch3.s1", ["duration=300"])


def thread_counts():
    """1 and 2 Numba threads (1 only on a one-core machine)."""
    return sorted({1, min(2, nb.config.NUMBA_NUM_THREADS)})


def measure_kernel(sc, poses, threads):
    """``simulate_tracking`` of ``poses`` in this process on ``threads`` threads, after a
    warm-up (the kernel loaded or compiled): steps/s, seconds and the mean tail error [m]."""
    nb.set_num_threads(threads)
    try:
        tk.simulate_tracking(sc, poses=poses[:8], record=False)
        t0 = time.perf_counter()
        res = tk.simulate_tracking(sc, poses=poses, record=False)
        secs = time.perf_counter() - t0
    finally:
        nb.set_num_threads(nb.config.NUMBA_NUM_THREADS)
    return {"threads": threads, "steps_per_s": poses.shape[0] * sc.n_steps / secs, "seconds": secs,
            "mean_tail_error_m": float(res.metrics["final_distance_error_m"].mean())}


if __name__ == "__main__":
    _sc, _poses = lattice_scenario(), lattice_poses(int(sys.argv[1]))
    print(json.dumps([measure_kernel(_sc, _poses, t) for t in thread_counts()]))
