"""What one RK4 step of the tracking engine costs, part by part, on a block of ch3.s1 lanes.

    .venv/bin/python benchmarks/parts.py [--rows 256] [--reps 20000] [--no-decay]

Each part of ``simulation.tracking``'s step (the sin/cos loop, the laws' loop, the rates' loop,
one whole stage, the record, the metrics, three RK4 stages with the update and the finiteness
guard) is called ``--reps`` times in a compiled loop on one block of ``--rows`` lattice starts
(``bench.lattice``), one thread, with ch3.s1's parts (the decay metric of Lemma 3.3 on; off
with ``--no-decay``). Prints one JSON object: ns per lane of each part (best of 5) and the
step they add up to, 4 stages + record + metrics + RK4, to set against
``standoff bench --lattice``'s kernel rate, and the largest difference of the laws part's
commands from the law's own (``HeadingLaw.evaluate`` on the same observations: 0). The
inputs repeat, so a part runs with its data in cache and at its throughput, not at the latency
of a chain of steps.
"""

import argparse
import json
import time

import numba as nb
import numpy as np

from standoff.bench.lattice_kernel import lattice_poses
from standoff.numerics import poly_sincos
from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.simulation.rk4 import all_finite, rk4_stage, rk4_update


@nb.njit(error_model="numpy")
def _sincos(st, cs, reps):
    for r in range(reps):
        for i in range(st.shape[1]):
            cs[1, i], cs[0, i] = poly_sincos(st[tk.S_PSI, i] + r * 1e-9)


@nb.njit(error_model="numpy")
def _laws(F, st, meas, cs, that, phase, p, runs, law, lp, cmd, reps):
    for r in range(reps):
        for i in range(st.shape[1]):
            tk._commands(F, st, meas, cs, that, phase, p, runs, 0.0, law, lp, cmd, i)


@nb.njit(error_model="numpy")
def _rates(F, st, meas, cs, cmd, p, env, out, reps):
    for r in range(reps):
        for i in range(st.shape[1]):
            tk._rates(F, st, meas, cs, cmd, p, 0.0, env, out, i)


@nb.njit(error_model="numpy")
def _stage(F, st, meas, noise, cs, that, phase, p, tables, runs, env, law, lp, cmd, out, reps):
    for r in range(reps):
        tk._closed_loop(F, st, meas, noise, cs, that, phase, p, tables, runs, 0.0, env, False, True,
                        law, lp, cmd, out)


@nb.njit(error_model="numpy")
def _record(F, st, meas, cs, cmd, p, tables, runs, env, half, sig, reps):
    for r in range(reps):
        tk._record(F, st, meas, cs, cmd, p, tables, runs, 0.0, 0.01, env, False, False, half, sig)


@nb.njit(error_model="numpy")
def _metrics(F, sig, half, p, tan_half0, growth, alive, m, reps):
    for r in range(reps):
        tk._update_metrics(F, sig, half, p, 1.0, 0.01, True, False, tan_half0, growth, alive, m)


@nb.njit(error_model="numpy")
def _rk4(st, k1, k2, k3, k4, tmp, active, reps):
    ok = True
    for r in range(reps):
        for s in range(3):
            rk4_stage(st, k1, 0.005, tmp, active)
        rk4_update(tmp, k1, k2, k3, k4, 1e-30, active)
        ok &= all_finite(tmp, active)
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=tk.LANES, help="lanes in the block")
    ap.add_argument("--reps", type=int, default=20000, help="calls of each part per timing")
    ap.add_argument("--no-decay", action="store_true", help="without Lemma 3.3's decay metric")
    a = ap.parse_args()
    n = a.rows
    sc = load_scenario("ch3.s1")
    prm = np.tile(tk.parameter_row(sc), (n, 1))
    if a.no_decay:
        prm[:, tk.P_DECAY_RATE] = 0.0
    F = tk.batch_features(prm, np.zeros((n, 0, tk.D_COUNT)))
    p = np.ascontiguousarray(prm.T)
    law, lp = sc.control.law, np.tile(sc.control.law_params.row()[:, None], (1, n))
    poses = lattice_poses(n)[:, 0, :]
    st = np.zeros((tk.S_COUNT, n))
    st[tk.S_X], st[tk.S_Y], st[tk.S_PSI] = poses.T
    st[tk.S_AIRSPEED] = p[tk.P_AIRSPEED]
    tables, runs = np.zeros((n, 1)), np.arange(n)
    meas, noise, cs, that = st[:2].copy(), np.zeros((2, n)), np.empty((2, n)), np.empty((2, n))
    phase = np.empty((2, n))
    cmd, env = np.empty((tk.C_COUNT, n)), np.zeros((tk.E_COUNT, n))
    env[tk.E_TX], env[tk.E_TY] = p[tk.P_TX], p[tk.P_TY]
    sig, m = np.zeros((tk.R_COUNT, n)), np.zeros((tk.M_COUNT, n))
    half, growth, tan_half0 = np.zeros(n), np.ones(n), np.ones(n)
    alive = np.ones(n, dtype=np.bool_)
    active = np.array([tk.S_X, tk.S_Y, tk.S_PSI, tk.S_TGTX, tk.S_TGTY])
    k1, k2, k3, k4, out = (np.zeros_like(st) for _ in range(5))
    tmp = st.copy()
    nb.set_num_threads(1)
    parts = {
        "sincos": (_sincos, (st, cs)),
        "laws": (_laws, (F, st, meas, cs, that, phase, p, runs, law, lp, cmd)),
        "rates": (_rates, (F, st, meas, cs, cmd, p, env, out)),
        "stage": (_stage, (F, st, meas, noise, cs, that, phase, p, tables, runs, env, law, lp, cmd,
                           out)),
        "record": (_record, (F, st, meas, cs, cmd, p, tables, runs, env, half, sig)),
        "metrics": (_metrics, (F, sig, half, p, tan_half0, growth, alive, m)),
        "rk4_and_guard": (_rk4, (st, k1, k2, k3, k4, tmp, active)),
    }
    ns = {}
    for name, (f, args) in parts.items():
        f(*args, 2)                                     # compile
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            f(*args, a.reps)
            best = min(best, time.perf_counter() - t0)
        ns[name] = 1e9 * best / (a.reps * n)
    step = 4 * ns["stage"] + ns["record"] + ns["metrics"] + ns["rk4_and_guard"]
    _laws(*parts["laws"][1], 1)         # the laws part's commands, against the law's own
    expected = law.evaluate(lp[:, 0], x_r=meas[0], y_r=meas[1], heading=st[tk.S_PSI],
                            cos_heading=cs[0], sin_heading=cs[1], airspeed=p[tk.P_AIRSPEED],
                            velocity_x=p[tk.P_TX_ASSUMED], velocity_y=p[tk.P_TY_ASSUMED],
                            time=0.0, standoff_radius=p[tk.P_STANDOFF_RADIUS],
                            max_heading_rate=p[tk.P_MAX_HEADING_RATE],
                            threat_radius=p[tk.P_THREAT_RADIUS])
    error = float(np.max(np.abs(cmd[tk.C_HEADING_RATE] - expected)))
    print(json.dumps({"rows": n, "features": sorted(F.names), "ns_per_lane": ns,
                      "step_ns_per_lane": step, "steps_per_s_one_thread": 1e9 / step,
                      "laws_max_abs_difference_rad": error}, indent=2))


if __name__ == "__main__":
    main()
