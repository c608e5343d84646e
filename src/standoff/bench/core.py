"""Side-by-side benchmark on the ch3.s1 closed loop: standoff laws (3.1), (3.5), (3.8), known T.

Three integrators of the same closed loop, in one process:

* ``ours``: ``simulation.tracking.simulate_tracking`` (compiled batched RK4, ``record=False``);
* ``numpy_rk4``: classical RK4 vectorized over runs with NumPy, the right-hand side built from the
  laws' broadcasting twins (``desired_course_u``, ``desired_course_rate_u``,
  ``saturated_heading_rate_u``, ...: the same scalar kernels);
* ``solve_ivp``: scipy RK45, rtol = atol = 1e-8, one call per run, right-hand side in plain
  ``math`` (scalar), with the laws evaluated at every stage like ours.

Agreement: ours vs NumPy RK4 is the same method on the same arithmetic, so the final states
agree to round-off (~1e-9 m); vs RK45 the heading-rate saturation (a switching right-hand side)
limits the adaptive method's accuracy, so the difference is measured and reported, not assumed.
"""

import math
import resource
import time
import tracemalloc

import numpy as np

from ..guidance.standoff import desired_course_rate_u, desired_course_u
from ..control.heading_rate import saturated_heading_rate_u
from ..models.kinematics import course_rate_gain_u, relative_course_u, relative_speed_u
from ..numerics import wrap_to_pi_u
from ..scenarios.registry import load_scenario
from ..simulation import tracking as tk


def ch3_problem():
    """(config, parameters dict) of ch3.s1 (Table 3.1, start (10, 0) m, heading pi/2)."""
    sc = load_scenario("ch3.s1")
    tx, ty = sc.world.moving_target_velocity
    p = {"v0": sc.uav.airspeed, "w_max": sc.uav.max_heading_rate, "rd": sc.guidance.standoff_radius,
         "k": sc.control.law_params.gain, "tx": tx, "ty": ty, "dt": sc.dt, "n_steps": sc.n_steps}
    return sc, p


def poses_ring(n, sc):
    """n starts: the scenario's start rotated about the target by 2 pi i / n (heading too)."""
    x0, y0 = sc.uavs[0].position
    a = 2.0 * math.pi * np.arange(n) / n
    psi = sc.uavs[0].heading + a
    return np.stack([x0 * np.cos(a) - y0 * np.sin(a), x0 * np.sin(a) + y0 * np.cos(a), psi],
                    axis=-1)[:, None, :]


def run_ours(sc, poses):
    """Final (x, y, psi) (B, 3) by the compiled kernel."""
    res = tk.simulate_tracking(sc, poses=poses, record=False)
    return np.stack([res.final[k][:, 0] for k in ("x_r", "y_r", "heading")], axis=-1)


def _numpy_rates(s, p):
    x, y, psi = s[:, 0], s[:, 1], s[:, 2]
    v, tx, ty, rd = p["v0"], p["tx"], p["ty"], p["rd"]
    vr = relative_speed_u(v, psi, tx, ty)
    chi = relative_course_u(v, psi, tx, ty)
    chi_e = wrap_to_pi_u(chi - desired_course_u(x, y, chi, rd))
    chi_d_rate = desired_course_rate_u(np.hypot(x, y), vr, chi_e, rd)
    u = saturated_heading_rate_u(chi_e, chi_d_rate, course_rate_gain_u(v, psi, tx, ty), p["k"],
                                 p["w_max"])
    return np.stack([v * np.cos(psi) - tx, v * np.sin(psi) - ty, np.clip(u, -p["w_max"], p["w_max"])],
                    axis=1)


def run_numpy_rk4(p, poses):
    """Final (x, y, psi) (B, 3) by RK4 vectorized over runs with NumPy."""
    s = np.array(poses[:, 0, :], dtype=float)
    dt = p["dt"]
    for _ in range(p["n_steps"]):
        k1 = _numpy_rates(s, p)
        k2 = _numpy_rates(s + 0.5 * dt * k1, p)
        k3 = _numpy_rates(s + 0.5 * dt * k2, p)
        k4 = _numpy_rates(s + dt * k3, p)
        s += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return s


def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _scalar_rhs(p):
    v, tx, ty, rd, k, w = p["v0"], p["tx"], p["ty"], p["rd"], p["k"], p["w_max"]

    def rhs(t, s):
        x, y, psi = s
        c, sn = math.cos(psi), math.sin(psi)
        vx, vy = v * c - tx, v * sn - ty
        vr = math.hypot(vx, vy)
        chi = math.atan2(vy, vx)
        r = math.hypot(x, y)
        if r < 1e-9:                                   # (3.1) and (3.6) at r = 0
            chi_e, chi_d_rate = 0.0, 4.0 * vr / rd
        else:
            phi = 2.0 * math.atan(r / rd)
            chi_e = _wrap(chi - _wrap(math.atan2(y, x) + phi))
            a = chi_e + phi
            chi_d_rate = vr / r * (math.sin(a) + math.sin(phi) * math.cos(a))
        lam = (v * v - v * (tx * c + ty * sn)) / max(vr * vr, 1e-18)
        u = min(max(-k * chi_e + chi_d_rate / lam, -w), w)   # (3.8)
        return [vx, vy, u]
    return rhs


def run_solve_ivp(p, poses):
    """Final (x, y, psi) (B, 3) by scipy RK45 (rtol = atol = 1e-8), one call per run."""
    from scipy.integrate import solve_ivp

    rhs = _scalar_rhs(p)
    t_end = p["n_steps"] * p["dt"]
    out = np.empty((poses.shape[0], 3))
    nfev = 0
    for b in range(poses.shape[0]):
        sol = solve_ivp(rhs, (0.0, t_end), poses[b, 0], method="RK45", rtol=1e-8, atol=1e-8)
        out[b] = sol.y[:, -1]
        nfev += sol.nfev
    return out, nfev


def _timed(fn, *args):
    """(fn(*args), wall [s], peak Python allocation [bytes]) of one call under ``tracemalloc``,
    which slows Python's allocations: a single run's set-up by ~10 %, a batch's kernel not."""
    tracemalloc.start()
    t0 = time.perf_counter()
    out = fn(*args)
    wall = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return out, wall, peak


def _wall(fn, *args):
    """(fn(*args), wall [s]) of one call, untraced."""
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def _position_error(a, b):
    return float(np.max(np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])))


def bench_single(sc, p, repeats=21):
    """One ch3.s1 run (30 000 steps) after warm-up: the three integrators. Ours is the median
    of ``repeats`` untraced calls; its peak allocation that of one more, traced."""
    poses = tk.initial_poses(sc)[None]
    run_ours(sc, poses)                                  # warm-up (compile / cache load)
    _, _, peak_ours = _timed(run_ours, sc, poses)
    walls = []
    for _ in range(repeats):
        ours, w = _wall(run_ours, sc, poses)
        walls.append(w)
    t_ours = float(np.median(walls))
    np_out, t_np, peak_np = _timed(run_numpy_rk4, p, poses)
    (ivp, nfev), t_ivp, peak_ivp = _timed(run_solve_ivp, p, poses)
    steps = p["n_steps"]
    return {"workload": "ch3.s1 single run", "runs": 1, "steps_per_run": steps,
            "ours_s": t_ours, "numpy_rk4_s": t_np, "solve_ivp_s": t_ivp,
            "ours_steps_per_s": steps / t_ours, "numpy_steps_per_s": steps / t_np,
            "solve_ivp_nfev": nfev, "ratio_ours_over_solve_ivp": t_ours / t_ivp,
            "ratio_ours_over_numpy": t_ours / t_np,
            "peak_python_alloc_bytes": {"ours": peak_ours, "numpy_rk4": peak_np, "solve_ivp": peak_ivp},
            "max_position_diff_ours_vs_numpy_rk4_m": _position_error(ours, np_out),
            "max_position_diff_ours_vs_solve_ivp_m": _position_error(ours, ivp)}


def bench_batch(sc, p, n_runs, numpy_runs=None, ivp_runs=10):
    """n_runs ch3 runs by ours; the peers on ``numpy_runs`` / ``ivp_runs`` of them (rates
    extrapolated linearly to n_runs, stated as such)."""
    poses = poses_ring(n_runs, sc)
    ours, t_ours, peak = _timed(run_ours, sc, poses)
    steps = p["n_steps"]
    row = {"workload": f"{n_runs} ch3 runs", "runs": n_runs, "steps_per_run": steps,
           "ours_s": t_ours, "ours_steps_per_s": n_runs * steps / t_ours,
           "peak_python_alloc_bytes": {"ours": peak}}
    if numpy_runs:
        sub = poses[:numpy_runs]
        np_out, t_np, peak_np = _timed(run_numpy_rk4, p, sub)
        row |= {"numpy_rk4_runs": numpy_runs, "numpy_rk4_s": t_np,
                "numpy_steps_per_s": numpy_runs * steps / t_np,
                "max_position_diff_ours_vs_numpy_rk4_m": _position_error(ours[:numpy_runs], np_out)}
        row["peak_python_alloc_bytes"]["numpy_rk4"] = peak_np
    if ivp_runs:
        sub = poses[:ivp_runs]
        (ivp, _), t_ivp, _ = _timed(run_solve_ivp, p, sub)
        row |= {"solve_ivp_runs": ivp_runs, "solve_ivp_s": t_ivp,
                "solve_ivp_extrapolated_s": t_ivp * n_runs / ivp_runs,
                "max_position_diff_ours_vs_solve_ivp_m": _position_error(ours[:ivp_runs], ivp)}
    return row


def bench_default_campaign():
    """Wall time of the default verification campaign (all claims, default N, this process)."""
    from ..verify.records import run_claims

    t0 = time.perf_counter()
    records = run_claims([], progress=False, log=lambda *a: None)
    return {"workload": "default verification campaign", "wall_s": time.perf_counter() - t0,
            "claims": {k: {"cases": r["cases"], "held": r["held"], "violated": r["violated"],
                           "inconclusive": r["inconclusive"], "elapsed_s": r.get("elapsed_s")}
                       for k, r in records.items()}}


def bench_dask_overhead(runs=2048):
    """lem3.3 campaign: one process (2 Numba threads) vs a 2-worker LocalCluster (1 thread each),
    the cluster started before timing; identical columns asserted."""
    from distributed import Client, LocalCluster

    from ..campaign import run_campaign
    from ..verify.campaigns import LEM33

    run_campaign(LEM33, runs=8, progress=False)
    single = run_campaign(LEM33, runs=runs, seed=1, progress=False)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
    client = Client(cluster)
    try:
        run_campaign(LEM33, runs=8, progress=False, client=client)     # workers load the cache
        dist = run_campaign(LEM33, runs=runs, seed=1, progress=False, client=client)
    finally:
        client.close()
        cluster.close()
    same = all(np.array_equal(single.columns[k], dist.columns[k]) for k in single.columns)
    return {"workload": f"Dask overhead, lem3.3 x {runs}", "single_s": single.elapsed_s,
            "dask_s": dist.elapsed_s, "overhead": dist.elapsed_s / single.elapsed_s - 1.0,
            "identical": same}


def run_all(quick=False, log=print):
    """Every workload; returns a dict (the --json output)."""
    sc, p = ch3_problem()
    info = machine()
    log(f"ch3.s1 closed loop, (3.1), (3.5), (3.8) with Table 3.1's parameters; "
        f"{info['nproc']} CPUs, {info['cpu']}")
    rows = []
    measures = [lambda: bench_single(sc, p),
                lambda: bench_batch(sc, p, 1000, numpy_runs=1000, ivp_runs=10)]
    if not quick:
        measures.append(lambda: bench_batch(sc, p, 100_000, numpy_runs=None, ivp_runs=0))
    measures.append(lambda: bench_dask_overhead(1024 if quick else 4096))
    if not quick:
        measures.append(bench_default_campaign)
    for measure in measures:
        rows.append(measure())
        for line in row_lines(rows[-1]):
            log(line)
    return {"date": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "machine": info, "rows": rows,
            "max_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


def machine():
    """nproc and CPU model."""
    import os

    model = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"nproc": os.cpu_count(), "cpu": model}


#: (row key, name, method) of each integrator.
_PEERS = (("ours", "standoff", "compiled RK4"), ("numpy_rk4", "NumPy", "RK4"),
          ("solve_ivp", "solve_ivp", "RK45, tol 1e-8"))


def _integrator_lines(row):
    """A single-run or batch row: a line per integrator measured (runs, seconds, RK4 steps/s,
    its time per run over ours, its largest final position difference from ours)."""
    steps, runs = row["steps_per_run"], row["runs"]
    per_run = row["ours_s"] / runs
    w = max(len(f"{name} ({method})") for _, name, method in _PEERS)
    lines = [f"{row['workload']} x {steps} steps",
             f"  {'':{w}s} {'runs':>6s} {'seconds':>9s} {'steps/s':>9s} {'t / ours':>8s}  "
             "max |position - ours| [m]"]
    for key, name, method in _PEERS:
        label = f"{name} ({method})"
        if f"{key}_s" not in row:
            continue
        n = row.get(f"{key}_runs", runs)
        secs = row[f"{key}_s"]
        rate = f"{n * steps / secs:9.3g}" if key != "solve_ivp" else f"{'-':>9s}"
        diff = row.get(f"max_position_diff_ours_vs_{key}_m")
        lines.append(f"  {label:{w}s} {n:6d} {secs:9.4g} {rate} {secs / n / per_run:8.3g}  "
                     + ("-" if diff is None else f"{diff:.2g}"))
    if "solve_ivp_extrapolated_s" in row:
        lines.append(f"  solve_ivp on all {runs} runs, extrapolated: "
                     f"{row['solve_ivp_extrapolated_s']:.4g} s")
    if "solve_ivp_nfev" in row:
        lines.append(f"  solve_ivp's right-hand-side evaluations: {row['solve_ivp_nfev']} "
                     f"(RK4: {4 * steps})")
    peak = row["peak_python_alloc_bytes"]
    lines.append("  peak Python allocation: " + ", ".join(
        f"{name} {peak[key] / 1e6:.3g} MB" for key, name, _ in _PEERS if key in peak))
    return lines


def row_lines(row):
    """One workload of ``run_all`` as text lines (printed as each is measured)."""
    if "ours_s" in row:
        return _integrator_lines(row)
    if "dask_s" in row:
        return [f"{row['workload']}: one process {row['single_s']:.3g} s, a 2-worker cluster "
                f"{row['dask_s']:.3g} s (overhead {100 * row['overhead']:.0f} %); columns "
                + ("identical" if row["identical"] else "DIFFERENT")]
    lines = [f"{row['workload']}: {row['wall_s']:.4g} s",
             f"  {'claim':12s} {'cases':>7s} {'held':>7s} {'violated':>8s} "
             f"{'inconclusive':>12s} {'seconds':>8s}"]
    for claim, c in row["claims"].items():
        secs = "-" if c["elapsed_s"] is None else f"{c['elapsed_s']:.3g}"
        lines.append(f"  {claim:12s} {c['cases']:7d} {c['held']:7d} {c['violated']:8d} "
                     f"{c['inconclusive']:12d} {secs:>8s}")
    return lines
