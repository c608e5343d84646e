"""Side by side: this tree against another commit (a git worktree), in alternating processes.

    .venv/bin/python benchmarks/ab.py REV [--repeats 5] [--runs 1000] [--threads N] [--scenario ID]
                                          [--set KEY=VALUE ...]

Each round runs every workload once in each tree (fresh process, kernels from the cache, one
warm-up call first), alternating the order; the report gives per-workload medians and the
ratio this / REV. On a shared, noisy machine only the ratio of interleaved medians means much.
Wall and CPU (process) time are both reported: under load the CPU time of a single-threaded run
is the steadier figure. Workloads, of ``--scenario`` (default ch3.s1) with its ``--set``
overrides: one run (ch3.s1: 30 000 RK4 steps, in process); ``--runs`` runs in one batch (the
scenario's starts, each UAV's moved on a ring: x0 cos a, y0 + x0 sin a, psi0 + a), counted in
UAV-RK4-steps; in this tree only: the same single run flying ``benchmarks/outside_law.py:LAW``,
(3.8) defined outside the package.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from standoff.bench.worktree import last_error_line, run_python, worktree

ROOT = Path(__file__).resolve().parents[1]

PROBE = r"""
import json, sys, time, math
import numpy as np
from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
law, runs, scenario, sets = sys.argv[1], int(sys.argv[2]), sys.argv[3], json.loads(sys.argv[4])
sets = sets + ([] if law == "builtin" else [f'control.heading_law="{law}"'])
sc = load_scenario(scenario, sets)
x0, y0, psi0 = tk.initial_poses(sc).T
a = 2.0 * math.pi * np.arange(runs)[:, None] / runs
ring = np.stack([x0 * np.cos(a), y0 + x0 * np.sin(a), psi0 + a], axis=-1)   # (runs, N, 3)
one = ring[:1]
tk.simulate_tracking(sc, poses=one, record=False)                  # warm-up: load the kernel
t, c = [], []
for _ in range(5):
    t0, c0 = time.perf_counter(), time.process_time()
    tk.simulate_tracking(sc, poses=one, record=False)
    t.append(time.perf_counter() - t0); c.append(time.process_time() - c0)
out = {"single_ms": 1e3 * min(t), "single_cpu_ms": 1e3 * min(c)}
if runs > 1:
    t0, c0 = time.perf_counter(), time.process_time()
    tk.simulate_tracking(sc, poses=ring, record=False)
    steps = ring.shape[0] * ring.shape[1] * sc.n_steps
    out["batch_steps_per_s"] = steps / (time.perf_counter() - t0)
    out["batch_steps_per_cpu_s"] = steps / (time.process_time() - c0)
print(json.dumps(out))
"""


def _probe(tree, law, runs, threads, scenario, sets):
    try:
        out = run_python(tree, ["-c", PROBE, law, str(runs), scenario, json.dumps(sets)], threads)
    except subprocess.CalledProcessError as err:
        sys.exit(f"ab.py: the workload does not run on {tree}: {last_error_line(err)}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rev")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=0, help="Numba threads (default: all)")
    ap.add_argument("--scenario", default="ch3.s1", help="shipped scenario id")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override, as standoff run's --set (repeatable)")
    a = ap.parse_args()
    with worktree(a.rev) as (other, _):
        res = {"this": [], "other": [], "outside_law": []}
        for k in range(a.repeats):
            order = [("this", ROOT), ("other", other)][:: 1 if k % 2 == 0 else -1]
            for name, tree in order:
                res[name].append(_probe(tree, "builtin", a.runs, a.threads, a.scenario, a.sets))
            res["outside_law"].append(_probe(ROOT, str(ROOT / "benchmarks" / "outside_law.py")
                                             + ":LAW", 1, a.threads, a.scenario, a.sets))
    med = {name: {key: statistics.median(r[key] for r in rows) for key in rows[0]}
           for name, rows in res.items()}
    report = {"rev": a.rev, "scenario": a.scenario, "sets": a.sets, "repeats": a.repeats,
              "runs": a.runs, "threads": a.threads or "all",
              "median": med,
              "single_ratio_this_over_rev": med["this"]["single_ms"] / med["other"]["single_ms"],
              "batch_throughput_ratio_this_over_rev": (med["this"]["batch_steps_per_s"]
                                                      / med["other"]["batch_steps_per_s"]),
              "single_cpu_ratio_this_over_rev": (med["this"]["single_cpu_ms"]
                                                 / med["other"]["single_cpu_ms"]),
              "batch_cpu_throughput_ratio_this_over_rev": (med["this"]["batch_steps_per_cpu_s"]
                                                          / med["other"]["batch_steps_per_cpu_s"]),
              "outside_over_builtin_single": med["outside_law"]["single_ms"] / med["this"]["single_ms"],
              "outside_over_builtin_single_cpu": (med["outside_law"]["single_cpu_ms"]
                                                  / med["this"]["single_cpu_ms"]),
              "load_average": os.getloadavg()}
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
