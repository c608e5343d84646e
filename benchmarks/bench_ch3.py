"""Benchmark the ch3.s1 closed loop: ours vs scipy solve_ivp vs NumPy RK4.

    .venv/bin/python benchmarks/bench_ch3.py [--quick] [--json]
"""

import argparse
import json

from standoff.bench.core import run_all

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    out = run_all(quick=a.quick, log=(lambda *x: None) if a.json else print)
    if a.json:
        print(json.dumps(out, indent=2, default=float))
