"""The lattice workload of the throughput issue, side by side with a scalar C reference.

1 000 ch3.s1 runs x 300 s at dt 0.01 s (3e7 UAV-RK4 steps) from the lattice
x = -2000 + 4000 ((37 i) mod 1000) / 1000, y = -2000 + 4000 ((91 i) mod 1000) / 1000,
psi = -pi + 2 pi ((53 i) mod 997) / 997, measured in one run of the bench as:

* ``c_reference``: benchmarks/ch3_reference.c (the same closed loop, scalar, one core), built
  with the system's C compiler at -O3 -march=native;
* ``kernel``: ``simulate_tracking`` after a warm-up, with 1 and 2 Numba threads, in a fresh
  process (``bench/lattice_kernel.py``), as the commit's of ``previous``;
* ``whole_process``: ``standoff mc ch3.s1 --initial lattice.csv --set duration=300`` as a
  subprocess, start-up, compilation cache load and runs.csv included, with the package's
  bytecode written first (``worktree.byte_compile``), as a regular install has it;
* ``start_up``: the same command for one step (duration = dt), and the whole process's rate
  less it: what the whole process costs besides the steps, and the rate of the rest;
* ``numpy_rk4``: the NumPy peer of ``bench.core`` on a subset, extrapolated per step;
* ``previous`` (with ``against``, a commit of this checkout): the kernel rows, the whole
  process and its start-up of that commit, from a git worktree (``bench.worktree``), in the
  same run.

With ``rounds`` > 1 (3 with ``against``) the C reference, this package and the commit run in
turn, in alternating order, and each row is the fastest of its rounds.

Agreement: the mean over runs of the tail distance error (final_distance_error_m, the last 20 %)
of each against the C reference.
"""

import contextlib
import csv
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import lattice_kernel, worktree
from .lattice_kernel import lattice_poses, lattice_scenario

REFERENCE_C = Path(__file__).resolve().parents[3] / "benchmarks" / "ch3_reference.c"


def _build_c_reference(workdir):
    """The C reference's executable, or None without a C compiler."""
    cc = shutil.which(os.environ.get("CC", "cc"))
    if cc is None or not REFERENCE_C.exists():
        return None
    exe = workdir / "ch3_reference"
    subprocess.run([cc, "-O3", "-march=native", "-o", str(exe), str(REFERENCE_C), "-lm"], check=True)
    return exe


def _c_reference(exe, sc, n_runs):
    """steps/s, seconds and mean tail error [m] of the C reference on ``n_runs`` lattice runs."""
    tx, ty = sc.world.moving_target_velocity
    args = [sc.uav.airspeed, sc.uav.max_heading_rate, sc.guidance.standoff_radius,
            sc.control.law_params.gain, tx, ty, sc.dt, sc.n_steps, n_runs]
    out = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, check=True)
    runs, steps, secs, err = out.stdout.split()
    return {"steps_per_s": int(steps) / float(secs), "seconds": float(secs),
            "mean_tail_error_m": float(err)}


def _lattice_csv(poses, workdir):
    """The lattice's starts as ``standoff mc``'s initial-state CSV in ``workdir``."""
    path = workdir / "lattice.csv"
    if not path.exists():
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["x", "y", "psi"])
            w.writerows(poses[:, 0, :].tolist())
    return path


def _mc_seconds(path, out, duration, tree):
    """Wall time [s] of ``standoff mc ch3.s1 --initial path --set duration=D --out out`` as a
    subprocess, of this package or of ``tree``'s sources."""
    args = ["-m", "standoff.cli", "mc", "ch3.s1", "--initial", str(path), "--set",
            f"duration={duration!r}", "--out", str(out)]
    t0 = time.perf_counter()
    worktree.run_python(tree, args)
    return time.perf_counter() - t0


def _whole_process(sc, poses, workdir, name, tree=None):
    """``standoff mc`` of the lattice into ``workdir / name``, of this package or of
    ``tree``'s sources."""
    out = workdir / name
    secs = _mc_seconds(_lattice_csv(poses, workdir), out, sc.duration, tree)
    with open(out / "runs.csv") as f:
        errs = [float(r["uavs[0].final_distance_error_m"]) for r in csv.DictReader(f)]
    return {"steps_per_s": poses.shape[0] * sc.n_steps / secs, "seconds": secs,
            "mean_tail_error_m": float(np.mean(errs))}


def _start_up(sc, poses, workdir, name, tree=None):
    """The same command for one step (duration = dt): what the whole process costs besides its
    steps (interpreter, imports, the kernels' cache load, runs.csv)."""
    secs = _mc_seconds(_lattice_csv(poses, workdir), workdir / name, sc.dt, tree)
    return {"steps_per_s": poses.shape[0] / secs, "seconds": secs}


def _process_rows(sc, poses, workdir, name, tree=None):
    """The whole process and its start-up."""
    return {"whole_process": _whole_process(sc, poses, workdir, name, tree),
            "start_up": _start_up(sc, poses, workdir, name + "_step", tree)}


def _kernel_rows(tree, n_runs):
    """``bench/lattice_kernel.py``'s rows in a fresh process, on ``tree``'s sources or, with
    None, this package's: both sides of a comparison are measured alike."""
    out = worktree.run_python(tree, ["-P", lattice_kernel.__file__, str(n_runs)])
    return json.loads(out.stdout.strip().splitlines()[-1])


def _ours(sc, poses, workdir, name):
    """This package's kernel rows and whole process."""
    return {"kernel": _kernel_rows(None, poses.shape[0]),
            **_process_rows(sc, poses, workdir, name)}


def _previous(rev, tree, commit, sc, poses, workdir, name):
    """The kernel rows and the whole process of commit ``rev`` checked out at ``tree``."""
    try:
        kernel = _kernel_rows(tree, poses.shape[0])
        process = _process_rows(sc, poses, workdir, name, tree)
    except subprocess.CalledProcessError as err:
        raise InputError(f"--against {rev}: the lattice workload does not run on {commit[:12]}: "
                         f"{worktree.last_error_line(err)}") from None
    return {"kernel": kernel, **process}


def _fastest(samples):
    """Over the rounds, per row the sample of most steps/s: the least disturbed on a shared
    machine. A sample is a row (a dict with ``steps_per_s``), a list of rows or a dict of them."""
    first = samples[0]
    if isinstance(first, list):
        return [_fastest(list(rows)) for rows in zip(*samples)]
    if "steps_per_s" in first:
        return max(samples, key=lambda row: row["steps_per_s"])
    return {key: _fastest([s[key] for s in samples]) for key in first}


def _start_up_rows(side, n_runs, n_steps):
    """A side's start-up row, and the steps/s of its whole process less that start-up (the
    fastest of each over the rounds): the rate of what the whole process adds to it."""
    whole, start = side["whole_process"], side["start_up"]
    return {"start_up": start, "whole_process_less_start_up_steps_per_s":
            n_runs * (n_steps - 1) / (whole["seconds"] - start["seconds"])}


def bench_lattice(n_runs=1000, numpy_runs=20, against=None, rounds=None):
    """The lattice workload, every peer; a dict of rows and ratios. ``against``: a commit of this
    checkout measured side by side (its kernel and whole process, from a git worktree), in
    ``rounds`` rounds (default 3 with ``against``, else 1) in alternating order, the C reference
    in each: each row is the fastest of its rounds."""
    from .core import ch3_problem, run_numpy_rk4

    sc = lattice_scenario()
    poses = lattice_poses(n_runs)
    rounds = rounds or (3 if against else 1)
    other = worktree.worktree(against) if against else contextlib.nullcontext()
    with tempfile.TemporaryDirectory() as tmp, other as checked_out:
        workdir = Path(tmp)
        worktree.byte_compile(None)
        if against:
            worktree.byte_compile(checked_out[0])
        exe = _build_c_reference(workdir)
        sides = [("ours", lambda name: _ours(sc, poses, workdir, name))]
        if exe is not None:
            sides.append(("c_reference", lambda name: _c_reference(exe, sc, n_runs)))
        if against:
            sides.append(("previous", lambda name: _previous(against, *checked_out, sc, poses,
                                                             workdir, name)))
        samples = {side: [] for side, _ in sides}
        for r in range(rounds):
            for side, run in sides[::1 if r % 2 == 0 else -1]:
                samples[side].append(run(f"mc_{side}_{r}"))
        best = {side: _fastest(runs) for side, runs in samples.items()}
    kernel, whole = best["ours"]["kernel"], best["ours"]["whole_process"]
    c_ref = best.get("c_reference")
    _, p = ch3_problem()
    t0 = time.perf_counter()
    run_numpy_rk4(p, poses[:numpy_runs])
    numpy_rate = numpy_runs * p["n_steps"] / (time.perf_counter() - t0)
    out = {"workload": f"lattice, {n_runs} ch3.s1 runs x {sc.n_steps} steps", "rounds": rounds,
           "c_reference": c_ref, "kernel": kernel, "whole_process": whole,
           **_start_up_rows(best["ours"], n_runs, sc.n_steps),
           "numpy_rk4_steps_per_s": numpy_rate, "load_average": os.getloadavg()}
    if c_ref is not None:
        out["whole_process_over_c"] = whole["steps_per_s"] / c_ref["steps_per_s"]
        out["kernel_over_c"] = kernel[-1]["steps_per_s"] / c_ref["steps_per_s"]
        out["tail_error_relative_difference"] = abs(whole["mean_tail_error_m"]
                                                    / c_ref["mean_tail_error_m"] - 1.0)
    if against:
        previous = dict(best["previous"], **_start_up_rows(best["previous"], n_runs, sc.n_steps),
                        rev=against, commit=checked_out[1])
        out["previous"] = previous
        out["kernel_over_previous"] = [k["steps_per_s"] / q["steps_per_s"]
                                       for k, q in zip(kernel, previous["kernel"])]
        out["whole_process_over_previous"] = (whole["steps_per_s"]
                                              / previous["whole_process"]["steps_per_s"])
    return out


def lattice_table(out):
    """``bench_lattice``'s result as text lines: one row per peer (steps/s, seconds, the ratio to
    the C reference measured in the same run, the mean tail error), then the kernel's scaling
    over threads and the agreement."""
    c_ref = out["c_reference"]
    rows = [("C reference (scalar, one core)", c_ref)] if c_ref else []

    def measured(label, side):
        rows.extend((f"{label}kernel, {k['threads']} thread{'s' if k['threads'] > 1 else ''}",
                     k) for k in side["kernel"])
        rows.append((f"{label}standoff mc, whole process", side["whole_process"]))

    measured("", out)
    if "previous" in out:
        measured(f"{out['previous']['commit'][:12]} ", out["previous"])
    rows.append(("NumPy RK4", {"steps_per_s": out["numpy_rk4_steps_per_s"]}))
    load = " ".join(f"{v:.2f}" for v in out["load_average"])
    w = max(len(label) for label, _ in rows)
    lines = [f"{out['workload']}; each row the fastest of {out['rounds']} round(s); "
             f"load average {load}",
             f"  {'':{w}s} {'steps/s':>9s} {'seconds':>8s} {'x C':>6s}  mean tail error [m]"]
    for label, row in rows:
        ratio = f"{row['steps_per_s'] / c_ref['steps_per_s']:6.2f}" if c_ref else f"{'-':>6s}"
        secs = f"{row['seconds']:8.3f}" if "seconds" in row else f"{'-':>8s}"
        error = f"{row['mean_tail_error_m']:.10g}" if "mean_tail_error_m" in row else "-"
        lines.append(f"  {label:{w}s} {row['steps_per_s']:9.3g} {secs} {ratio}  {error}")
    for label, side in [("", out)] + ([(f"{out['previous']['commit'][:12]} ", out["previous"])]
                                      if "previous" in out else []):
        lines.append(f"  {label}start-up, standoff mc of one step: "
                     f"{side['start_up']['seconds']:.3f} s; the whole process less it: "
                     f"{side['whole_process_less_start_up_steps_per_s']:.3g} steps/s")
    one = out["kernel"][0]
    lines += [f"  kernel scaling, {k['threads']} threads over {one['threads']}: "
              f"{k['steps_per_s'] / one['steps_per_s']:.2f}x" for k in out["kernel"][1:]]
    if c_ref:
        lines.append(f"  mean tail error, standoff mc against the C reference: "
                     f"{out['tail_error_relative_difference']:.2g} relative")
    else:
        lines.append("  no C compiler (or no benchmarks/ch3_reference.c): the C reference and the "
                     "ratios to it are left out")
    if "previous" in out:
        threads = ", ".join(str(k["threads"]) for k in out["kernel"])
        lines.append(f"  this tree over {out['previous']['commit'][:12]}: kernel "
                     + ", ".join(f"{r:.3f}" for r in out["kernel_over_previous"])
                     + f" ({threads} threads), whole process "
                     f"{out['whole_process_over_previous']:.3f}")
    return lines
