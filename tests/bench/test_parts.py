"""benchmarks/parts.py calls the engine's private step functions by position, so a change of
their arguments breaks it without breaking the engine (it did: ``phase`` in 71edacb). Here it
runs on a small block, its step is the sum it names and its laws part gives the law's
commands; its times are not asserted."""

import json
import math
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "parts.py"


def test_the_parts_benchmark_runs_and_its_step_is_the_sum_of_its_parts():
    out = subprocess.run([sys.executable, str(SCRIPT), "--rows", "8", "--reps", "5",
                          "--no-decay"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    got = json.loads(out.stdout)
    ns = got["ns_per_lane"]
    assert set(ns) == {"sincos", "laws", "rates", "stage", "record", "metrics", "rk4_and_guard"}
    assert all(math.isfinite(v) and v > 0.0 for v in ns.values())
    step = 4 * ns["stage"] + ns["record"] + ns["metrics"] + ns["rk4_and_guard"]
    assert math.isclose(got["step_ns_per_lane"], step, rel_tol=1e-12)
    assert got["rows"] == 8 and "decay" not in got["features"]
    # its laws part computes (3.8) on the block's own observations: the commands that
    # HeadingLaw.evaluate gives on them (arguments passed out of place would differ)
    assert got["laws_max_abs_difference_rad"] == 0.0
