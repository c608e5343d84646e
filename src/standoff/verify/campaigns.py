"""The verification campaigns: one per theorem, lemma or invariant of the thesis, plus the
empirical convergence region beyond (3.7).

Each campaign is a ``standoff.campaign.Campaign``; its docstring-level documentation is the
``distribution`` and ``held_definition`` strings (shown in ``verification.json`` and the report).
Cases are simulated through the compiled kernels with ``record=False``; every case's replay
command (``standoff run <scenario> --set ...``) rebuilds the same configuration, so the kernel
receives the same parameter row and start bit for bit (tested in tests/verify).

Shared ch.3 family (Table 3.1 except where drawn): v0 = 20 m/s, r_d = 400 m, k = 0.2 1/s,
w_max ~ U[0.3, 1.0] rad/s, |T| ~ U[0, min(0.6 v0, T_feas(w_max))) with
T_feas = sqrt(w_max v0 r_d / 4) - v0 (so (3.7) holds; asserted with
``analysis.tracking.feasibility_margin``), direction of T ~ U[-pi, pi); start r0 = 0 exactly with
probability 1/16, else r0 ~ U[0, 5000] m; clock angle and heading ~ U[-pi, pi).
"""

import math
import shlex

import numpy as np

from ..analysis.tracking import course_error_decay_rate, distance_upper_bound, feasibility_margin
from ..campaign import Campaign, fmt
from ..estimators.target_velocity import bounded_estimate_u
from ..guidance.adversarial import classify_state_u, min_turn_radius, safe_radius
from ..guidance.standoff import desired_course_u
from ..models.kinematics import relative_course_u
from ..numerics import wrap_to_pi_u
from ..scenarios.registry import load_scenario
from ..simulation import tracking as tk

V0, RD, GAIN = 20.0, 400.0, 0.2
R0_MAX = 5000.0
#: thm3.1 / region3.7 thresholds at the end of the run.
DISTANCE_TOL = 1.0          # |r - r_d| [m]
COURSE_TOL = 1e-3           # |chi_e| [rad]
#: Horizon: 300 s after the time the slowest approach (v0 - |T|) needs to cover r0 - r_d,
#: rounded up to DURATION_STEP; 300 s is not enough from r0 = 5 km (up to 575 s of approach).
BASE_DURATION, DURATION_STEP = 300.0, 50.0
BOUND_RTOL = 1e-12          # lem3.4: max r <= r_sup (1 + BOUND_RTOL) (r_sup = r0 is attained at t = 0)
DECAY_TOL = 1e-6            # lem3.3: M_DECAY_RATIO <= 1 + DECAY_TOL
OBSERVER_TOL = 0.05         # obs3.3: |T_hat - T| [m/s] at 300 s (ch3.s3b's claim threshold)
T_STAR = 10.0               # obs3.3 bound T* [m/s], Table 3.1
CH4 = {"v0": 20.0, "w_max": 0.2, "r_d": 400.0, "r_t": 300.0}     # Table 4.1
CH4_DISTANCE_TOL = 4.0      # ch4: |r - r_d| <= 1 % r_d at 300 s [m]
SEPARATION_TOL = 5e-2       # thm5.1: max over followers of the mean |Delta tau_i| over the last 20 % [rad]

_NO_WIND = "world.wind_velocity=[0.0, 0.0]"


# --- helpers ---------------------------------------------------------------------------------

def _command(scenario, sets):
    return "standoff run " + scenario + "".join(f" --set {shlex.quote(s)}" for s in sets)


def _vec(a, b):
    return f"[{fmt(a)}, {fmt(b)}]"


def _load(scenario, sets):
    return load_scenario(scenario, list(sets))


def _feasible_speed(w_max, v0=V0, rd=RD):
    """Largest |T| allowed by (3.7) for this w_max [m/s]: sqrt(w_max v0 r_d / 4) - v0."""
    return np.sqrt(w_max * v0 * rd / 4.0) - v0


def _draw_start(rng, n, r_max=R0_MAX, zero_fraction=1.0 / 16.0, r_min=0.0):
    r0 = rng.uniform(r_min, r_max, n)
    if zero_fraction > 0.0:
        r0 = np.where(rng.uniform(0.0, 1.0, n) < zero_fraction, 0.0, r0)
    th = rng.uniform(-math.pi, math.pi, n)
    psi = rng.uniform(-math.pi, math.pi, n)
    return {"x": r0 * np.cos(th), "y": r0 * np.sin(th), "psi": psi, "r0": r0}


def _draw_ch3_family(rng, n, r_min=0.0, zero_fraction=1.0 / 16.0):
    w = rng.uniform(0.3, 1.0, n)
    speed = rng.uniform(0.0, 1.0, n) * np.minimum(0.6 * V0, _feasible_speed(w))
    ang = rng.uniform(-math.pi, math.pi, n)
    cases = {"w_max": w, "tx": speed * np.cos(ang), "ty": speed * np.sin(ang)}
    cases.update(_draw_start(rng, n, zero_fraction=zero_fraction, r_min=r_min))
    assert np.all(feasibility_margin(w, V0, np.hypot(cases["tx"], cases["ty"]), RD) >= 0.0)
    return cases


def _approach_duration(r0, speed, base=BASE_DURATION):
    extra = np.maximum(np.asarray(r0) - RD, 0.0) / (V0 - np.asarray(speed))
    return base + DURATION_STEP * np.ceil(extra / DURATION_STEP)


def _ch3_sets(case, duration, extra=()):
    return [_NO_WIND, f"world.target_velocity={_vec(case['tx'], case['ty'])}",
            f"uav.max_heading_rate={fmt(case['w_max'])}", f"duration={fmt(duration)}",
            *extra, f"uavs[0].position={_vec(case['x'], case['y'])}",
            f"uavs[0].heading={fmt(case['psi'])}"]


def simulate_cases(scenario, base_sets, cases, durations, columns, n_uavs=1):
    """Simulate the cases of one campaign batch; returns (metrics (B, N, M_COUNT),
    final state (B, N, S_COUNT)) in case order.

    ``scenario`` + ``base_sets``: the common configuration (``load_scenario``); ``durations``
    (B,) [s]: cases are grouped by duration, one kernel call per group; ``columns``
    {P_* index: (B,) values}: per-case parameter columns; the per-case starts are
    ``cases["x"], cases["y"], cases["psi"]`` ((B,) or (B, N)). The decay rate k2 of Lemma 3.3 is
    recomputed per case from the case's T, as ``parameter_row`` would. ``cases["_param_overrides"]``
    (optional) {P_* index: value} is applied last.
    """
    base = _load(scenario, base_sets)
    b = len(durations)
    params = np.tile(tk.parameter_row(base), (b, 1))
    for col, values in columns.items():
        params[:, col] = values
    if base.control.heading_law == "saturated":
        for i in range(b):
            speed = math.hypot(params[i, tk.P_TX], params[i, tk.P_TY])
            params[i, tk.P_DECAY_RATE] = (course_error_decay_rate(
                params[i, tk.P_GAIN], params[i, tk.P_AIRSPEED], speed, params[i, tk.P_STANDOFF_RADIUS])
                if speed < params[i, tk.P_AIRSPEED] else 0.0)
    for col, value in cases.get("_param_overrides", {}).items():
        params[:, int(col)] = value
    poses = np.stack([np.asarray(cases["x"], float).reshape(b, n_uavs),
                      np.asarray(cases["y"], float).reshape(b, n_uavs),
                      np.asarray(cases["psi"], float).reshape(b, n_uavs)], axis=-1)
    seed = tk.run_seeds(base.seed, 1)[0]
    metrics = np.empty((b, n_uavs, tk.M_COUNT))
    final = np.empty((b, n_uavs, tk.S_COUNT))
    durations = np.asarray(durations, float)
    for d in np.unique(durations):
        idx = np.flatnonzero(durations == d)
        cfg = base.model_copy(update={"duration": float(d)})
        res = tk.simulate_tracking(cfg, poses=poses[idx], params=params[idx], record=False,
                                   seeds=np.full(idx.size, seed, dtype=np.int64))
        metrics[idx] = res.metrics["raw"]
        final[idx] = res.metrics["final_state"]
    return metrics, final


def _known_t_columns(cases):
    return {tk.P_TX: cases["tx"], tk.P_TY: cases["ty"], tk.P_TX_ASSUMED: cases["tx"],
            tk.P_TY_ASSUMED: cases["ty"], tk.P_MAX_HEADING_RATE: cases["w_max"]}


def _convergence_margin(m):
    """1 - max(|r - r_d| / DISTANCE_TOL, |chi_e| / COURSE_TOL) at the end (>= 0: converged)."""
    return 1.0 - np.maximum(m[:, 0, tk.M_FINAL_DISTANCE_ERROR] / DISTANCE_TOL,
                            m[:, 0, tk.M_FINAL_COURSE_ERROR] / COURSE_TOL)


# --- thm3.1 ----------------------------------------------------------------------------------

def _thm31_evaluate(cases):
    d = _approach_duration(cases["r0"], np.hypot(cases["tx"], cases["ty"]))
    m, _ = simulate_cases("ch3.s1", [_NO_WIND], cases, d, _known_t_columns(cases))
    return {"margin": _convergence_margin(m), "duration_s": d,
            "final_distance_error_m": m[:, 0, tk.M_FINAL_DISTANCE_ERROR],
            "final_course_error_rad": m[:, 0, tk.M_FINAL_COURSE_ERROR]}


def _thm31_replay(case):
    d = float(_approach_duration(case["r0"], math.hypot(case["tx"], case["ty"])))
    return _command("ch3.s1", _ch3_sets(case, d))


THM31 = Campaign(
    id="thm3.1",
    statement="Theorem 3.1: under (3.7) and |T| < v0, the saturated controller (3.8) with "
              "guidance (3.1) drives r -> r_d and chi_e -> 0 from any start (r0 = 0 included, "
              "Remark 3.8)",
    proven=True,
    distribution="ch.3 family (module docstring): w_max ~ U[0.3, 1] rad/s, |T| ~ U[0, "
                 "min(12, T_feas(w_max))) m/s in a uniform direction, r0 = 0 w.p. 1/16 else "
                 "U[0, 5000] m, clock angle and heading U[-pi, pi); v0 = 20, r_d = 400, k = 0.2; "
                 "dt = 0.01 s, horizon 300 s + (r0 - r_d)+ / (v0 - |T|) rounded up to 50 s",
    held_definition=f"at the end |r - r_d| <= {DISTANCE_TOL} m and |chi_e| <= {COURSE_TOL} rad; "
                    "margin = 1 - max(|r - r_d| / 1 m, |chi_e| / 1e-3 rad)",
    draw=_draw_ch3_family, evaluate=_thm31_evaluate, replay=_thm31_replay, default_runs=512)


# --- lem3.4 ----------------------------------------------------------------------------------

def _initial_course_error(cases):
    chi = relative_course_u(V0, cases["psi"], cases["tx"], cases["ty"])
    return wrap_to_pi_u(chi - desired_course_u(cases["x"], cases["y"], chi, RD))


def _lem34_draw(rng, n):
    return _draw_ch3_family(rng, n, r_min=RD + 1e-6, zero_fraction=0.0)


def _lem34_evaluate(cases):
    b = cases["x"].shape[0]
    m, _ = simulate_cases("ch3.s1", [_NO_WIND], cases, np.full(b, BASE_DURATION),
                          _known_t_columns(cases))
    chi_e0 = _initial_course_error(cases)
    speed = np.hypot(cases["tx"], cases["ty"])
    r0 = np.hypot(cases["x"], cases["y"])   # the start the kernel sees
    r_sup = np.array([distance_upper_bound(r0[i], chi_e0[i], V0, speed[i], RD,
                                           course_error_decay_rate(GAIN, V0, speed[i], RD))
                      for i in range(b)])
    r_max = m[:, 0, tk.M_MAX_DISTANCE]
    return {"margin": (r_sup * (1.0 + BOUND_RTOL) - r_max) / r_sup, "r_sup_m": r_sup, "max_distance_m": r_max,
            "chi_e0_rad": chi_e0}


def _fixed_replay(duration):
    def replay(case):
        return _command("ch3.s1", _ch3_sets(case, duration))
    return replay


def _lem34_replay(case):
    return _command("ch3.s1", _ch3_sets(case, BASE_DURATION))


LEM34 = Campaign(
    id="lem3.4",
    statement="Lemma 3.4: for chi_e0 in (-pi, pi) and r0 > r_d, the distance stays below "
              "r_sup = r0 + (v0 + |T|)/k2 ln|tan(chi_e0/2) / tan(phi0/2 - pi/4)| (3.22)",
    proven=True,
    distribution="ch.3 family with r0 ~ U(r_d, 5000] m (the lemma assumes r0 > r_d); 300 s "
                 "(the maximum of r is reached while |chi_e| decays, long before)",
    held_definition="max over every RK4 step of r <= r_sup (1 + 1e-12) (analysis.tracking."
                    "distance_upper_bound, k2 = min(k/2, (v0 - |T|)/r_d); r_sup = r0 is attained "
                    "at t = 0 when the log term is <= 0); margin = (r_sup (1 + 1e-12) - max r) / r_sup",
    draw=_lem34_draw, evaluate=_lem34_evaluate, replay=_lem34_replay, default_runs=512)


# --- lem3.3 ----------------------------------------------------------------------------------

LEM33_DURATION = 100.0


def _lem33_draw(rng, n):
    return _draw_ch3_family(rng, n, zero_fraction=0.0)


def _lem33_evaluate(cases):
    b = cases["x"].shape[0]
    m, _ = simulate_cases("ch3.s1", [_NO_WIND], cases, np.full(b, LEM33_DURATION),
                          _known_t_columns(cases))
    ratio = m[:, 0, tk.M_DECAY_RATIO]
    return {"margin": 1.0 + DECAY_TOL - ratio, "decay_ratio": ratio}


def _lem33_replay(case):
    return _command("ch3.s1", _ch3_sets(case, LEM33_DURATION))


LEM33 = Campaign(
    id="lem3.3",
    statement="Lemma 3.3: |tan(chi_e/2)| <= |tan(chi_e0/2)| exp(-k2 t) (3.19), k2 = min(k/2, k1)",
    proven=True,
    distribution="ch.3 family without the r0 = 0 cases (there chi_e0 = 0 up to round-off and "
                 "the ratio divides by |tan(chi_e0/2)| ~ 1e-16; Lemma 3.2 needs r > 0); 100 s (after that |chi_e| is at round-off, ~1e-15, and exp(k2 t) "
                 "amplifies round-off, not the law)",
    held_definition=f"max_t |tan(chi_e/2)| e^(k2 t) / |tan(chi_e0/2)| (M_DECAY_RATIO) <= 1 + "
                    f"{DECAY_TOL:g}; margin = 1 + {DECAY_TOL:g} - ratio",
    draw=_lem33_draw, evaluate=_lem33_evaluate, replay=_lem33_replay, default_runs=512)


# --- obs3.3 ----------------------------------------------------------------------------------

OBS_W_MAX = 0.6   # (3.7) holds for every estimate the observer can produce: |T_hat| <= sqrt(2) T*
OBS_SETS = [_NO_WIND, f"uav.max_heading_rate={OBS_W_MAX}"]


def _obs_draw(rng, n):
    cases = {"tx": rng.uniform(-0.9 * T_STAR, 0.9 * T_STAR, n),
             "ty": rng.uniform(-0.9 * T_STAR, 0.9 * T_STAR, n)}
    cases.update(_draw_start(rng, n, r_max=2000.0))
    return cases


def _obs_evaluate(cases):
    b = cases["x"].shape[0]
    cols = {tk.P_TX: cases["tx"], tk.P_TY: cases["ty"]}
    _, final = simulate_cases("ch3.s3b", OBS_SETS, cases, np.full(b, BASE_DURATION), cols)
    ex = bounded_estimate_u(final[:, 0, tk.S_PHIX], T_STAR) - cases["tx"]
    ey = bounded_estimate_u(final[:, 0, tk.S_PHIY], T_STAR) - cases["ty"]
    err = np.hypot(ex, ey)
    return {"margin": 1.0 - err / OBSERVER_TOL, "estimate_error_m_s": err}


def _obs_replay(case):
    return _command("ch3.s3b", OBS_SETS + [
        f"world.target_velocity={_vec(case['tx'], case['ty'])}",
        f"uavs[0].position={_vec(case['x'], case['y'])}", f"uavs[0].heading={fmt(case['psi'])}"])


OBS33 = Campaign(
    id="obs3.3",
    statement="§3.3: the bounded adaptive observer (3.25)-(3.28) gives T_hat -> T for constant "
              "T with |T_x|, |T_y| <= T*",
    proven=True,
    distribution="T_x, T_y ~ U(-0.9 T*, 0.9 T*) m/s, T* = 10 (Table 3.1), k3 = k4 = 0.5, "
                 "gamma = 0.05, T_hat(0) = 0; w_max = 0.6 rad/s so (3.7) holds for any |T_hat| "
                 "<= sqrt(2) T*; r0 ~ U[0, 2000] m (0 w.p. 1/16), clock angle, heading U[-pi, pi);"
                 " 300 s",
    held_definition=f"|T_hat - T| <= {OBSERVER_TOL} m/s at 300 s; margin = 1 - |T_hat - T| / "
                    f"{OBSERVER_TOL} m/s (convergence is asymptotic: the threshold is the "
                    "ch3.s3b claim's)",
    draw=_obs_draw, evaluate=_obs_evaluate, replay=_obs_replay, default_runs=256)


# --- ch4 -------------------------------------------------------------------------------------

CH4_SETS = [_NO_WIND, "world.target_velocity=[0.0, 0.0]", 'control.heading_law="bang_bang"',
            f"control.threat_radius={CH4['r_t']}", f"uav.max_heading_rate={CH4['w_max']}"]
_R_M = min_turn_radius(CH4["v0"], CH4["w_max"])
_R_S = safe_radius(CH4["r_t"], _R_M)


def _ch4_draw(rng, n, sets, r_lo, r_hi):
    """n states (r, gamma) in ``sets`` by rejection from r ~ U[r_lo, r_hi], gamma ~ U[-pi, pi)."""
    k = 16 * n
    r = rng.uniform(r_lo, r_hi, k)
    gamma = rng.uniform(-math.pi, math.pi, k)
    th = rng.uniform(-math.pi, math.pi, k)
    keep = np.flatnonzero(np.isin(classify_state_u(r, gamma, CH4["r_t"], _R_M), sets))[:n]
    if keep.size < n:
        raise RuntimeError("ch4 rejection sampling: too few accepted states")
    r, gamma, th = r[keep], gamma[keep], th[keep]
    psi = wrap_to_pi_u(th + math.pi - gamma)   # gamma = <theta + pi - psi>
    return {"x": r * np.cos(th), "y": r * np.sin(th), "psi": psi, "r0": r, "gamma0": gamma}


def _ch4_safe_draw(rng, n):
    return _ch4_draw(rng, n, [1, 2], CH4["r_t"], 2000.0)


def _ch4_exit_draw(rng, n):
    return _ch4_draw(rng, n, [3], 0.0, _R_S)


def _ch4_sim(cases):
    b = cases["x"].shape[0]
    m, _ = simulate_cases("ch3.s1", CH4_SETS, cases, np.full(b, BASE_DURATION), {})
    return m[:, 0]


def _ch4_safe_evaluate(cases):
    m = _ch4_sim(cases)
    ok = (m[:, tk.M_ENTRIES] == 0) & (m[:, tk.M_EXPOSURE_TIME] == 0.0)
    conv = 1.0 - m[:, tk.M_FINAL_DISTANCE_ERROR] / CH4_DISTANCE_TOL
    return {"margin": np.where(ok, conv, -1.0 - m[:, tk.M_EXPOSURE_TIME]),
            "exposure_time_s": m[:, tk.M_EXPOSURE_TIME], "entries": m[:, tk.M_ENTRIES]}


def _ch4_exit_evaluate(cases):
    m = _ch4_sim(cases)
    inside = cases["r0"] < CH4["r_t"]
    ent, ex = m[:, tk.M_ENTRIES], m[:, tk.M_EXITS]
    ok = np.where(inside, (ent == 0) & (ex == 1), (ent <= 1) & (ex == ent))
    conv = 1.0 - m[:, tk.M_FINAL_DISTANCE_ERROR] / CH4_DISTANCE_TOL
    return {"margin": np.where(ok, conv, -(ent + ex)), "entries": ent, "exits": ex,
            "exposure_time_s": m[:, tk.M_EXPOSURE_TIME]}


def _ch4_replay(case):
    return _command("ch3.s1", CH4_SETS + [f"duration={BASE_DURATION}",
                                          f"uavs[0].position={_vec(case['x'], case['y'])}",
                                          f"uavs[0].heading={fmt(case['psi'])}"])


_CH4_HELD = (f"(exposure time 0 and no entry) and |r - r_d| <= {CH4_DISTANCE_TOL} m at 300 s; "
             "margin = 1 - |r - r_d| / 4 m when safe, -(1 + exposure time [s]) otherwise")
CH4_SAFE = Campaign(
    id="ch4.safe",
    statement="§4.3.2: from the safe set S = C1 U C2 the bang-bang law (4.4) never enters the "
              "threat zone and converges to the orbit",
    proven=True,
    distribution="Table 4.1 (v0 = 20, w_max = 0.2, r_d = 400, r_t = 300, stationary target); "
                 "(r, gamma) uniform on [r_t, 2000] m x [-pi, pi) conditioned on S (rejection, "
                 "guidance.adversarial.classify_state), clock angle U[-pi, pi); 300 s",
    held_definition=_CH4_HELD, draw=_ch4_safe_draw, evaluate=_ch4_safe_evaluate,
    replay=_ch4_replay, default_runs=256)

CH4_EXIT = Campaign(
    id="ch4.exit",
    statement="§4.3.2-4.3.3: from the exposure set E = C3 the law (4.4) leaves the threat zone "
              "once and never re-enters, then converges to the orbit",
    proven=True,
    distribution="Table 4.1; (r, gamma) uniform on [0, r_s] m x [-pi, pi) conditioned on C3 "
                 "(r_s = sqrt(r_t^2 + 2 r_m r_t) = 387 m), clock angle U[-pi, pi); 300 s",
    held_definition=f"start inside (r0 < r_t): 0 entries and 1 exit; start outside: entries <= 1 "
                    f"and exits = entries; and |r - r_d| <= {CH4_DISTANCE_TOL} m at 300 s; margin "
                    "= 1 - |r - r_d| / 4 m, or -(entries + exits) if the crossing count fails",
    draw=_ch4_exit_draw, evaluate=_ch4_exit_evaluate, replay=_ch4_replay, default_runs=256)


# --- ch4 exposure vs the numerical optimum ---------------------------------------------------

def _ch4_opt_draw(rng, n):
    gamma = rng.uniform(-0.5 * math.pi, 0.5 * math.pi, n)
    th = rng.uniform(-math.pi, math.pi, n)
    r = np.full(n, CH4["r_t"])
    return {"x": r * np.cos(th), "y": r * np.sin(th), "psi": wrap_to_pi_u(th + math.pi - gamma),
            "r0": r, "gamma0": gamma}


def _ch4_opt_evaluate(cases):
    from ..analysis.exposure import min_exposure_search

    m = _ch4_sim(cases)
    sim = m[:, tk.M_EXPOSURE_TIME]
    opt = np.array([min_exposure_search(CH4["r_t"], g, CH4["v0"], CH4["w_max"], CH4["r_t"]
                                        ).best.exposure_time for g in cases["gamma0"]])
    dt = 0.01
    return {"margin": opt + 2.0 * dt - sim, "controller_exposure_s": sim, "optimum_s": opt}


CH4_OPT = Campaign(
    id="ch4.optimal",
    statement="§4.3.3: from an entry state on the threat boundary, the exposure time of (4.4) "
              "equals the minimum over admissible heading-rate profiles (Pontryagin argument)",
    proven=True,
    distribution="Table 4.1; entry states r0 = r_t, gamma0 ~ U(-pi/2, pi/2) (heading inward), "
                 "clock angle U[-pi, pi); optimum by analysis.exposure.min_exposure_search "
                 "(bang/coast profiles with up to its default switches); 300 s",
    held_definition="simulated exposure (steps with r < r_t, times dt = 0.01 s) <= searched "
                    "optimum + 2 dt; margin = optimum + 2 dt - controller exposure [s]",
    draw=_ch4_opt_draw, evaluate=_ch4_opt_evaluate, replay=_ch4_replay, default_runs=64,
    max_runs=5000, margin_label="optimum + 2 dt - controller exposure [s]")


# --- thm5.1 ----------------------------------------------------------------------------------

CH5 = {"v0": 20.0, "dv": 5.0, "w_max": 1.0}
THM51_SECONDS_PER_UAV = 500.0   # horizon n x 500 s: the phase errors decay slowly (n = 9: ~4000 s)
CH5_SETS = [_NO_WIND, 'control.airspeed_law="temporal_separation"',
            f"control.airspeed_margin={CH5['dv']}", f"uav.max_heading_rate={CH5['w_max']}",
            f"uav.min_airspeed={CH5['v0'] - CH5['dv']}", f"uav.max_airspeed={CH5['v0'] + CH5['dv']}"]
N_MAX = 10


def _thm51_draw(rng, n):
    n_uav = rng.integers(2, N_MAX + 1, n)
    speed = rng.uniform(0.0, 0.8 * (CH5["v0"] - CH5["dv"]), n)
    ang = rng.uniform(-math.pi, math.pi, n)
    r = rng.uniform(0.5 * RD, 2.0 * RD, (n, N_MAX))
    th = rng.uniform(-math.pi, math.pi, (n, N_MAX))
    return {"n": n_uav, "tx": speed * np.cos(ang), "ty": speed * np.sin(ang),
            "x": r * np.cos(th), "y": r * np.sin(th)}


def _thm51_evaluate(cases):
    b = cases["n"].shape[0]
    margin = np.empty(b)
    err = np.empty(b)
    for n_uav in np.unique(cases["n"]):
        idx = np.flatnonzero(cases["n"] == n_uav)
        x = cases["x"][idx, :n_uav]
        y = cases["y"][idx, :n_uav]
        tx, ty = cases["tx"][idx], cases["ty"][idx]
        psi = tk.aligned_heading(x, y, CH5["v0"], RD, tx[:, None], ty[:, None])
        sub = {"x": x, "y": y, "psi": psi, **{k: v for k, v in cases.items() if k.startswith("_")}}
        duration = THM51_SECONDS_PER_UAV * int(n_uav)
        base = CH5_SETS + [f"n_uavs={int(n_uav)}", f"duration={fmt(duration)}"]
        cols = {tk.P_TX: tx, tk.P_TY: ty, tk.P_TX_ASSUMED: tx, tk.P_TY_ASSUMED: ty,
                tk.P_SEPARATION: np.full(idx.size, 2.0 * math.pi / n_uav)}
        m, _ = simulate_cases("ch3.s1", base, sub, np.full(idx.size, duration), cols,
                              n_uavs=int(n_uav))
        late = m[:, 1:, tk.M_LATE_SEPARATION_ERROR] / np.maximum(m[:, 1:, tk.M_LATE_STEPS], 1.0)
        err[idx] = late.max(axis=1)
        margin[idx] = 1.0 - err[idx] / SEPARATION_TOL
    return {"margin": margin, "late_separation_error_rad": err, "n_uavs": cases["n"].astype(float)}


def _thm51_replay(case):
    n = int(case["n"])
    uavs = ", ".join(f"{{position = {_vec(case['x'][i], case['y'][i])}, heading = \"aligned\"}}"
                     for i in range(n))
    return _command("ch3.s1", CH5_SETS + [f"duration={fmt(THM51_SECONDS_PER_UAV * n)}",
                                          f"world.target_velocity={_vec(case['tx'], case['ty'])}",
                                          f"uavs=[{uavs}]"])


THM51 = Campaign(
    id="thm5.1",
    statement="Theorem 5.1: under Assumptions 5.1-5.2 the leader-follower airspeed laws "
              "(5.8)-(5.9) give Delta tau_i -> 0 (equal temporal separation 2 pi / n)",
    proven=True,
    distribution="n ~ U{2..10} UAVs, v0 = 20, Delta v = 5, v in [15, 25] m/s (Assumption 5.2 with"
                 " equality on the airspeed bounds), |T| ~ U[0, 0.8 (v0 - Delta v)) = [0, 12) m/s "
                 "in a uniform direction (v0 - Delta v > |T|), w_max = 1 rad/s, r_d = 400 m; each "
                 "UAV at r ~ U[200, 800] m, clock angle U[-pi, pi), heading aligned with chi_d "
                 "(Assumption 5.1, (5.3)); horizon n x 500 s (convergence is slow: ~4000 s for n = 9)",
    held_definition=f"max over followers of the mean |Delta tau_i| over the last 20 % <= "
                    f"{SEPARATION_TOL} rad; margin = 1 - that / {SEPARATION_TOL} rad",
    draw=_thm51_draw, evaluate=_thm51_evaluate, replay=_thm51_replay, default_runs=8, max_runs=2000)


# --- region3.7 (beyond the proofs) ------------------------------------------------------------

TABLE51_RATIO = 0.2 * 400.0 * 20.0 / (20.0 + 6.0) ** 2   # w_max r_d v0 / (v0 + |T|)^2 = 2.37
REGION_R0_MAX = 2000.0


def region_ratio(max_heading_rate, airspeed, target_speed, standoff_radius):
    """w_max r_d v0 / (v0 + |T|)^2 [-]; (3.7) holds iff it is >= 4."""
    return max_heading_rate * standoff_radius * airspeed / (airspeed + target_speed) ** 2


def _region_draw(rng, n):
    ratio = rng.uniform(0.5, 6.0, n)
    speed = rng.uniform(0.0, 10.0, n)
    ang = rng.uniform(-math.pi, math.pi, n)
    cases = {"ratio": ratio, "w_max": ratio * (V0 + speed) ** 2 / (RD * V0),
             "tx": speed * np.cos(ang), "ty": speed * np.sin(ang)}
    cases.update(_draw_start(rng, n, r_max=REGION_R0_MAX))
    return cases


def _region_evaluate(cases):
    d = _approach_duration(cases["r0"], np.hypot(cases["tx"], cases["ty"]))
    m, _ = simulate_cases("ch3.s1", [_NO_WIND], cases, d, _known_t_columns(cases))
    return {"margin": _convergence_margin(m), "ratio": cases["ratio"], "duration_s": d}


def _region_plot(columns, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges = np.linspace(0.5, 6.0, 23)
    conv = columns["margin"] >= 0.0
    k = np.clip(np.digitize(columns["ratio"], edges) - 1, 0, len(edges) - 2)
    count = np.bincount(k, minlength=len(edges) - 1)
    prob = np.bincount(k, weights=conv, minlength=len(edges) - 1) / np.maximum(count, 1)
    mid = 0.5 * (edges[1:] + edges[:-1])
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(mid[count > 0], prob[count > 0], "o-", label="empirical P(converged)")
    ax.axvline(4.0, color="k", ls="--", label="(3.7) boundary, ratio = 4")
    ax.axvline(TABLE51_RATIO, color="C3", ls=":", label=f"Table 5.1, ratio = {TABLE51_RATIO:.2f}")
    ax.set_xlabel("w_max r_d v0 / (v0 + |T|)^2 [-]")
    ax.set_ylabel("fraction converged")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"Empirical convergence region ({conv.size} cases)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _region_replay(case):
    return _thm31_replay(case)


REGION37 = Campaign(
    id="region3.7",
    statement="Beyond the proofs: the empirical convergence region of (3.1)+(3.8) when (3.7) "
              "fails (ratio w_max r_d v0 / (v0 + |T|)^2 < 4); held = converged",
    proven=False,
    distribution="ratio ~ U[0.5, 6], |T| ~ U[0, 10] m/s in a uniform direction, w_max = ratio "
                 "(v0 + |T|)^2 / (r_d v0); v0 = 20, r_d = 400, k = 0.2; r0 = 0 w.p. 1/16 else "
                 "U[0, 2000] m, clock angle, heading U[-pi, pi); horizon as thm3.1",
    held_definition="the thm3.1 predicate (|r - r_d| <= 1 m and |chi_e| <= 1e-3 rad at the end)",
    draw=_region_draw, evaluate=_region_evaluate, replay=_region_replay, default_runs=512,
    plot=_region_plot)


# --- ch6 -------------------------------------------------------------------------------------

CH6_SCENARIO = "ch6.s2"     # Table 6.1, r_c = 100 m, observer (6.16)/(6.21), 2000 s, dt = 0.01 s
CH6_SPEED_FRACTION = 0.8    # ||v_s|| ~ v_1 U[0, 0.8): Assumption 6.2 (||v_s|| < v_1) with margin
CH6_R0 = (500.0, 1000.0)    # leader's start distance from the source's start [m]
#: The s2 follower offsets from the leader [m] (§6.4: (600, 700), (600, 600), (650, 500),
#: (700, 500) around the leader at (500, 600)); the formation is translated, not redrawn.
CH6_OFFSETS = ((100.0, 100.0), (100.0, 0.0), (150.0, -100.0), (200.0, -100.0))
CH6_LEVEL_FRACTION = 0.95   # held (i): |f_1 - f_d| inside the region for >= 95 % of the 2nd half


def _simulate_seeking_cases(scenario, cases, positions, columns=None):
    """One batched seeking-kernel call over a campaign's cases (headings ``cases["psi"]``): the
    scenario's parameter row per case with ``columns`` {P_* index: (B,) values} and then the cases'
    ``_param_overrides`` written in, and the seed of the scenario's own run for every case, so the
    replay command reproduces a case exactly. Returns the ``SimulationResult`` (final state only)."""
    from ..simulation import seeking as sk

    base = _load(scenario, [])
    cfg = base.to_config()
    psi = np.asarray(cases["psi"], float)
    b = psi.shape[0]
    params = np.tile(cfg.parameter_row(), (b, 1))
    for col, value in list((columns or {}).items()) + list(cases.get("_param_overrides", {}).items()):
        params[:, int(col)] = value
    seeds = np.full(b, sk.run_seeds(base.seed, 1)[0], dtype=np.int64)
    return sk.simulate_seeking(cfg, positions, psi, record_every=0, params=params, seeds=seeds)


def _ch6_draw(rng, n):
    from ..simulation.seeking import SeekingConfig

    v1 = SeekingConfig.model_fields["leader_airspeed"].default
    speed = v1 * CH6_SPEED_FRACTION * rng.uniform(0.0, 1.0, n)
    ang = rng.uniform(-math.pi, math.pi, n)
    r0 = rng.uniform(CH6_R0[0], CH6_R0[1], n)
    th = rng.uniform(-math.pi, math.pi, n)
    psi = rng.uniform(-math.pi, math.pi, (n, 1 + len(CH6_OFFSETS)))
    off = np.array(((0.0, 0.0),) + CH6_OFFSETS)
    x = r0[:, None] * np.cos(th)[:, None] + off[None, :, 0]
    y = r0[:, None] * np.sin(th)[:, None] + off[None, :, 1]
    return {"vsx": speed * np.cos(ang), "vsy": speed * np.sin(ang), "x": x, "y": y, "psi": psi,
            "r0": r0}


def _ch6_sets(case):
    n = len(case["psi"])
    sets = [f"source_velocity={_vec(case['vsx'], case['vsy'])}"]
    for i in range(n):
        sets += [f"uavs[{i}].position={_vec(case['x'][i], case['y'][i])}",
                 f"uavs[{i}].heading={fmt(case['psi'][i])}"]
    return sets


def _ch6_evaluate(cases):
    from ..simulation import seeking as sk

    pos = np.stack([np.asarray(cases["x"], float), np.asarray(cases["y"], float)], axis=-1)
    res = _simulate_seeking_cases(CH6_SCENARIO, cases, pos, {sk.P_SOURCE_VX: cases["vsx"],
                                                             sk.P_SOURCE_VY: cases["vsy"]})
    m = res.metrics
    level = m["level_error_inside_region_fraction"]
    bound = m["velocity_error_bound"]
    err = m["velocity_error_max"]
    margin = np.minimum(level - CH6_LEVEL_FRACTION, 1.0 - err / bound)
    return {"margin": np.where(res.status == 0, margin, np.nan),
            "level_inside_fraction": level,
            "velocity_error_max_m_s": err, "velocity_bound_m_s": bound,
            "velocity_inside_pointwise_fraction": m["velocity_error_inside_pointwise_bound_fraction"],
            "level_error_rms_fu": m["level_error_rms"],
            "gradient_norm_min": m["gradient_estimate_norm_min"],
            "source_speed_m_s": np.hypot(cases["vsx"], cases["vsy"])}


def _ch6_replay(case):
    return _command(CH6_SCENARIO, _ch6_sets(case))


CH6 = Campaign(
    id="ch6.region",
    statement="§6.3: (i) the level error |f_1 - f_d| stays in the region after (6.35) and (ii) the "
              "source-velocity error obeys (6.27), ||Delta v_s|| <= 2 ||Delta G||_inf (v_1 + "
              "||v_s||) / min ||G||, once the observer (6.16)/(6.21) and the leader laws "
              "(6.32)-(6.38) have converged (second half of the run). The thesis's proofs "
              "assume Assumption 6.3 (-delta_1 <= Lambda(H) <= -delta_2 < 0), which the §6.4 "
              "tanh field violates (lambda_max > 0 everywhere for beta = 1, docs/ch6.md), and "
              "(6.22) k >= ||Delta G||_inf (v_1 + ||v_s||), which k = 0.4 does not meet while the "
              "followers bunch; and the sign term of (6.16) leaves a dead zone (|G . Delta v_s + "
              "Delta G . (r_1' - v_s)| < k is never corrected). Measured (docs/ch6.md): the runs that "
              "fail have ||v_s|| > 0.65 v_1; the observer (6.21), unbounded unlike (3.26), "
              "overshoots to ||v_s_hat|| = 0.88-1.14 v_1 during the approach and the leader, "
              "which steers relative to v_s_hat (6.28)-(6.31), closes slowly (the level is reached "
              "after 1400 s, so the second half still holds the approach) or never: with "
              "||v_s_hat|| = 9.1 m/s > v_1 it chases a faster phantom, drifts away, ||G|| falls to "
              "0.005 fu/m and the dead zone freezes v_s_hat at the wrong value. Not proven for this "
              "field: the thesis's assumptions fail, so a failing case is a finding, not a refutation",
    proven=False,
    distribution="ch6.s2 (Table 6.1: v_1 = 8, v_i = 20 m/s, r_c = 100 m, k = 0.4, L = 1, tanh "
                 "field f_max = 800, alpha = 1/1600, beta = 1, f_d = 600, source from (0, 0), "
                 "v_s_hat(0) = 0, no noise, 2000 s at dt = 0.01 s) with ||v_s|| ~ v_1 U[0, 0.8) "
                 "in a uniform direction (Assumption 6.2); leader start at r0 ~ U[500, 1000] m "
                 "from the source's start, bearing U[-pi, pi); the four followers at the s2 "
                 "offsets from the leader ((100, 100), (100, 0), (150, -100), (200, -100) m); "
                 "every heading U[-pi, pi) independently",
    held_definition=f"(i) fraction of the second-half RK4 steps with |f_1 - f_d| <= "
                    f"guidance.level.level_error_bound(f_1, f_d, ||grad f||, ||G||, ||Delta G||, "
                    f"||Delta v_s||, v_1r) (pointwise, in the kernel) >= {CH6_LEVEL_FRACTION}; and "
                    f"(ii) max over the second half of ||v_s_hat - v_s|| <= (6.27) "
                    f"(estimators.source_velocity.velocity_error_bound) with sup ||Delta G|| and "
                    f"min ||G|| over the second half (the thesis's reading); margin = min(fraction"
                    f" - {CH6_LEVEL_FRACTION}, 1 - max ||Delta v_s|| / bound)",
    draw=_ch6_draw, evaluate=_ch6_evaluate, replay=_ch6_replay, default_runs=24)

# --- faults.leader_loss: the ch6 leader-loss recovery over random headings (ours) ----------------
LOSS_SCENARIO = "faults.ch6_leader_loss"   # spaced followers, k_1 = 0.5, loss at 2000 s of 4000 s


def _loss_draw(rng, n):
    n_uavs = len(_load(LOSS_SCENARIO, []).uavs)
    return {"psi": rng.uniform(-math.pi, math.pi, (n, n_uavs))}


def _loss_sets(case):
    return [f"uavs[{i}].heading={fmt(p)}" for i, p in enumerate(case["psi"])]


def _loss_evaluate(cases):
    res = _simulate_seeking_cases(LOSS_SCENARIO, cases, _load(LOSS_SCENARIO, []).initial_positions())
    m = res.metrics
    ratio = m["level_error_rms_late"] / m["level_error_rms_pre_fault"]
    return {"margin": np.where(res.status == 0, 1.0 - ratio, np.nan),
            "recovery_ratio": ratio,
            "level_error_rms_pre_fault_fu": m["level_error_rms_pre_fault"],
            "level_error_rms_late_fu": m["level_error_rms_late"],
            "separation_error_max_late_rad": np.nanmax(m["separation_error_max_late"], axis=1),
            "gradient_error_mean": m["gradient_error_mean"]}


def _loss_replay(case):
    return _command(LOSS_SCENARIO, _loss_sets(case))


LEADER_LOSS = Campaign(
    id="faults.leader_loss",
    statement="(ours, reliability) after the ch6 leader is lost, the new leader's level error "
              "returns under its pre-fault value: RMS of f_1 - f_d over the last 20 % below its "
              "RMS over [t_loss / 2, t_loss), with the followers spaced in temporal phase "
              "(formation_spacing_margin) and k_1 = 0.5 /m (docs/ch6.md, 'Leader loss'). Not a "
              "theorem: both windows sit at the noise floor of a level error that keeps falling "
              "as v_s_hat converges, so the claim is statistical and a failing case is a finding",
    proven=False,
    distribution="faults.ch6_leader_loss (ch6.s2's five start positions, Delta v = 4 m/s, k_1 = 0.5, "
                 "4000 s at dt = 0.01 s, leader lost at 2000 s) with every initial heading "
                 "U[-pi, pi) independently",
    held_definition="late / pre-fault level-error RMS < 1 (kernel metrics over every step); "
                    "margin = 1 - ratio",
    draw=_loss_draw, evaluate=_loss_evaluate, replay=_loss_replay, default_runs=48)

CAMPAIGNS = {c.id: c for c in (THM31, LEM34, LEM33, OBS33, CH4_SAFE, CH4_EXIT, CH4_OPT, THM51,
                               CH6, REGION37, LEADER_LOSS)}
