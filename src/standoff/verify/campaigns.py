"""The verification campaigns: one per theorem, lemma or invariant of the thesis, plus three
statistical claims beyond the proofs (region3.7, ch6.region, faults.leader_loss).

Each campaign is a ``standoff.campaign.Campaign``; its documentation is the ``distribution``,
``held_definition``, ``violated_definition`` and ``horizon_rule`` strings (shown in
``verification.json`` and the report; the analysis behind them is in docs/verification.md).
Cases are simulated through validated per-case configurations (``model_copy`` of the scenario's
sections) with ``record=False`` where no signal is needed; every case's replay command
(``standoff run <scenario> --set ...``) rebuilds the same configuration, so the kernel receives
the same parameters and start bit for bit (tested in tests/verify). A campaign's ``mutation``
changes the simulated configuration only: the bounds and horizons keep the claim's own values.

Horizons come from the rate the theory gives, times HORIZON_SAFETY, rounded up to
DURATION_STEP: Lemma 3.3's k2 (``analysis.tracking.course_error_decay_rate``) for ch.3, the
separation rate of (5.11) (``analysis.separation.predicted_separation_rate``) for Theorem 5.1;
where the thesis gives no rate (the observer of §3.3, chapter 4, chapter 6) the scenario's own
duration, and inconclusive cases are re-run longer (``campaign.HORIZON_FACTORS``).

Shared ch.3 family (Table 3.1 except where drawn): v0 = 20 m/s, r_d = 400 m, k = 0.2 1/s,
w_max ~ U[0.3, 1.0] rad/s, |T| ~ U[0, min(0.6 v0, T_feas(w_max))) with
T_feas = sqrt(w_max v0 r_d / 4) - v0 (so (3.7) holds; asserted with
``analysis.tracking.feasibility_margin``), direction of T ~ U[-pi, pi); start r0 = 0 exactly with
probability 1/16, else r0 ~ U[0, 5000] m; clock angle and heading ~ U[-pi, pi).
"""

import math
import shlex
from concurrent.futures import ThreadPoolExecutor, as_completed

import numba as nb
import numpy as np
from scipy.special import gammainccinv

from ..analysis.separation import predicted_separation_rate
from ..analysis.tracking import (COURSE_ERROR_FLOOR, course_error_decay_rate,
                                 course_error_decay_ratio, course_error_envelope,
                                 course_error_ratio_at_bound_fraction, distance_upper_bound,
                                 feasibility_margin)
from ..campaign import (VIOLATION_CLAIM, VIOLATION_NONE, VIOLATION_NONFINITE, Campaign,
                        cases_done, fmt)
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
#: Safety factor on every horizon derived from a rate, and the rounding of horizons [s].
HORIZON_SAFETY, DURATION_STEP = 2.0, 50.0
#: Horizon where the thesis gives no rate (ch.3 observer, ch.4) [s]: the scenarios' 300 s.
BASE_DURATION = 300.0
#: |chi_e0| used in horizons is capped here (r0 = 0 can give chi_e0 = pi) [rad].
CHI_E0_MAX = math.pi - 1e-3
ENVELOPE_RTOL = 1e-6        # thm3.1: |chi_e(H)| <= envelope (1 + ENVELOPE_RTOL) + COURSE_ERROR_FLOOR
BOUND_RTOL = 1e-12          # lem3.4: max r <= r_sup (1 + BOUND_RTOL) (r_sup = r0 is attained at t = 0)
DECAY_TOL = 1e-6            # lem3.3: measured ratio <= 1 + DECAY_TOL
LEM33_RECORD_HZ = 2.0       # lem3.3: the course error is recorded at this rate [Hz]
OBSERVER_TOL = 0.05         # obs3.3: |T_hat - T| [m/s] at the horizon (ch3.s3b's claim threshold)
T_STAR = 10.0               # obs3.3 bound T* [m/s], Table 3.1
CH4 = {"v0": 20.0, "w_max": 0.2, "r_d": 400.0, "r_t": 300.0}     # Table 4.1
CH4_DISTANCE_TOL = 4.0      # ch4: |r - r_d| <= 1 % r_d at the horizon [m]
SEPARATION_TOL = 5e-2       # thm5.1: max over followers of the mean |Delta tau_i| over the last 20 % [rad]
THM51_CAPTURE = 300.0       # thm5.1: time allowed for the capture of the orbit before (5.11) applies [s]
#: The mutation of the ch.3 campaigns: the law's k cut 40-fold; bounds keep k = 0.2.
SLOW_GAIN = ("control.laws.saturated.gain=0.005",)
_SLOW_GAIN_NOTE = ("(3.8) with k = 0.005 1/s (k / 40) in the law while the bounds keep k = 0.2: "
                   "the course error decays slower than Lemma 3.3's k2 >= 0.02 1/s")

_NO_WIND = "world.wind_velocity=[0.0, 0.0]"


# --- helpers ---------------------------------------------------------------------------------

def _command(scenario, sets, case):
    sets = list(sets) + list(case["_mutation"])
    return "standoff run " + scenario + "".join(f" --set {shlex.quote(s)}" for s in sets)


def _vec(a, b):
    return f"[{fmt(a)}, {fmt(b)}]"


def _load(scenario, sets):
    return load_scenario(scenario, list(sets))


def _as_batch(case):
    """A replay's case (scalars / lists) as a batch of one, for the horizon rules."""
    return {k: (v if k == "_mutation" else np.asarray(v, dtype=float)[None]) for k, v in case.items()}


def _rounded(horizon):
    """Horizon rounded up to DURATION_STEP [s]."""
    return DURATION_STEP * np.ceil(np.asarray(horizon) / DURATION_STEP)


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


def _ch3_sets(case, duration, extra=()):
    return [_NO_WIND, f"world.target_velocity={_vec(case['tx'], case['ty'])}",
            f"uav.max_heading_rate={fmt(case['w_max'])}", f"duration={fmt(duration)}",
            *extra, f"uavs[0].position={_vec(case['x'], case['y'])}",
            f"uavs[0].heading={fmt(case['psi'])}"]


def tracking_outputs(res):
    """A tracking result's named metrics (``final_abs_distance_error_m``, ``max_distance_m``,
    ``threat_zone_entries``, ...; (B, N) arrays) and its ``status`` (B,)."""
    return dict(res.metrics, status=np.asarray(res.status))


def _case_config(base, cases, i):
    """Case i's configuration: ``base`` with the case's T (``tx``, ``ty``) in [world] and w_max
    in [uav] where the campaign draws them."""
    update = {}
    if "tx" in cases:
        update["world"] = base.world.model_copy(
            update={"target_velocity": (float(cases["tx"][i]), float(cases["ty"][i]))})
    if "w_max" in cases:
        update["uav"] = base.uav.model_copy(update={"max_heading_rate": float(cases["w_max"][i])})
    return base.model_copy(update=update)


def simulate_cases(scenario, base_sets, cases, horizons, n_uavs=1, signals=(),
                   record_rate_hz=None, running_stats=True):
    """Simulate the cases of one campaign batch; returns (outputs, recorded) in case order.

    ``scenario`` + ``base_sets`` + ``cases["_mutation"]``: the common configuration
    (``load_scenario``); each case's configuration is ``_case_config`` of it; ``horizons`` (B,)
    [s]: cases are grouped by horizon, one kernel call per group, the groups shared out over
    ``numba.get_num_threads()`` threads, one thread each (``_horizon_groups``); the starts are
    ``cases["x"], cases["y"], cases["psi"]`` ((B,) or (B, N)); every run has the seed of the
    scenario's own run. outputs: ``tracking_outputs`` of the batch. recorded: None, or the
    ``signals`` recorded at ``record_rate_hz``: {"t": (T,) [s], name: (T, B, N)} on the longest
    horizon's time base, NaN after a shorter case's end. The kernel's Lemma 3.3 ratio is left
    out (``decay_metric``, ~7 % of a step): no campaign reads it, lem3.3 computes its own from
    the recorded course error. ``running_stats`` False leaves out the running statistics too
    (``tk.STATS_METRICS``: late mean error, extremes, saturation, effort; NaN), for a campaign
    that reads none of them.
    """
    base = _load(scenario, list(base_sets) + list(cases["_mutation"]))
    horizons = np.asarray(horizons, float)
    b = horizons.size
    configs = [_case_config(base, cases, i) for i in range(b)]
    poses = np.stack([np.asarray(cases[k], float).reshape(b, n_uavs) for k in ("x", "y", "psi")],
                     axis=-1)
    seed = tk.run_seeds(base.seed, 1)[0]

    def simulate(d, idx):
        cfg = base.model_copy(update={"duration": float(d), "record_rate_hz": record_rate_hz})
        return cfg, tk.simulate_tracking(cfg, poses=poses[idx], record=bool(signals),
                                         seeds=np.full(idx.size, seed, dtype=np.int64),
                                         configs=[configs[i] for i in idx], decay_metric=False,
                                         running_stats=running_stats)

    outputs, recorded = {}, None
    for idx, cfg, res in _horizon_groups(simulate, horizons, n_uavs):
        for k, v in tracking_outputs(res).items():
            outputs.setdefault(k, np.empty((b,) + v.shape[1:]))[idx] = v
        cases_done(idx.size)
        if signals:
            if recorded is None:
                n_rec = int(round(horizons.max() / cfg.dt)) // cfg.record_every + 1
                recorded = {"t": np.arange(n_rec) * cfg.record_every * cfg.dt}
                recorded.update({k: np.full((n_rec, b, n_uavs), np.nan) for k in signals})
            for k in signals:
                recorded[k][:res[k].shape[0], idx] = res[k]
    return outputs, recorded


def _horizon_groups(simulate, horizons, n_uavs):
    """Yield (idx, *simulate(d, idx)) for each horizon d's cases idx, as they finish: the groups
    run side by side, one thread each (``numba.get_num_threads()`` threads in all), the costliest
    (rows x horizon) first. A group of a few cases fills one thread's lane block at most, and
    a campaign's groups are often of a few cases (thm5.1: 1.6 a group at 100 cases), so that
    one kernel call at a time left a core idle. Each run gives the same bits on any thread."""
    groups = [np.flatnonzero(horizons == d) for d in np.unique(horizons)]
    groups.sort(key=lambda idx: -idx.size * n_uavs * horizons[idx[0]])
    threads = nb.get_num_threads()

    def call(idx):
        return (idx, *simulate(horizons[idx[0]], idx))

    def on_one_thread(idx):
        nb.set_num_threads(1)
        return call(idx)

    if threads <= 1 or len(groups) <= 1:        # one call at a time, on every thread
        yield from map(call, groups)
        return
    pool = ThreadPoolExecutor(threads)
    try:
        for future in as_completed([pool.submit(on_one_thread, idx) for idx in groups]):
            yield future.result()
    finally:        # on an error or Ctrl-C, only the calls under way are waited for
        pool.shutdown(wait=True, cancel_futures=True)


def _nonfinite(outputs):
    """(B,) VIOLATION_NONFINITE where the run stopped on a non-finite state, else 0."""
    return np.where(outputs["status"] != 0, VIOLATION_NONFINITE, VIOLATION_NONE)


def _convergence_margin(outputs):
    """1 - max(|r - r_d| / DISTANCE_TOL, |chi_e| / COURSE_TOL) at the end (>= 0: converged)."""
    return 1.0 - np.maximum(outputs["final_abs_distance_error_m"][:, 0] / DISTANCE_TOL,
                            outputs["final_abs_course_error_rad"][:, 0] / COURSE_TOL)


# --- ch.3 theory: Lemma 3.3's rate and the horizons it gives -------------------------------------

def _initial_course_error(cases):
    chi = relative_course_u(V0, cases["psi"], cases["tx"], cases["ty"])
    return wrap_to_pi_u(chi - desired_course_u(cases["x"], cases["y"], chi, RD))


def _ch3_decay_rate(cases):
    """k2 of Lemma 3.3 for the claim's k = GAIN and each case's |T| [1/s]."""
    return course_error_decay_rate(GAIN, V0, np.hypot(cases["tx"], cases["ty"]), RD)


def _ch3_horizon(cases):
    """HORIZON_SAFETY (t_a + t_chi + t_r) x the case's factor, rounded up [s]: t_a =
    (r0 - r_d)+ / (v0 - |T|), t_chi = ln(|tan(chi_e0 / 2)| / tan(COURSE_TOL / 2)) / k2 (the
    bound (3.19) reaches the course tolerance), t_r = ln(r_d / DISTANCE_TOL) / k2."""
    speed = np.hypot(cases["tx"], cases["ty"])
    k2 = _ch3_decay_rate(cases)
    t_a = np.maximum(cases["r0"] - RD, 0.0) / (V0 - speed)
    tan0 = np.tan(0.5 * np.minimum(np.abs(_initial_course_error(cases)), CHI_E0_MAX))
    t_chi = np.log(np.maximum(tan0 / math.tan(0.5 * COURSE_TOL), 1.0)) / k2
    t_r = math.log(RD / DISTANCE_TOL) / k2
    return _rounded(HORIZON_SAFETY * (t_a + t_chi + t_r) * cases["_horizon_factor"])


_CH3_HORIZON_RULE = (f"per case {HORIZON_SAFETY:g} (t_a + t_chi + t_r), rounded up to "
                     f"{DURATION_STEP:g} s: t_a = (r0 - r_d)+ / (v0 - |T|) (slowest approach), "
                     f"t_chi = ln(|tan(chi_e0/2)| / tan({COURSE_TOL:g}/2)) / k2 (the bound "
                     f"(3.19) reaches the course tolerance), t_r = ln(r_d / {DISTANCE_TOL:g} m) / "
                     f"k2, k2 = min(k/2, (v0 - |T|)/r_d) of Lemma 3.3; safety factor "
                     f"{HORIZON_SAFETY:g}")


def _ch3_convergence(cases, envelope):
    """Columns of thm3.1 / region3.7: convergence at the end of the derived horizon; with
    ``envelope`` a course error above (3.19) at the end (nominal k2, r0 > 0) is violated."""
    h = _ch3_horizon(cases)
    out, _ = simulate_cases("ch3.s1", [_NO_WIND], cases, h, running_stats=False)
    violated = _nonfinite(out)
    cols = {"margin": _convergence_margin(out), "horizon_s": h,
            "final_distance_error_m": out["final_abs_distance_error_m"][:, 0],
            "final_course_error_rad": out["final_abs_course_error_rad"][:, 0]}
    if envelope:
        bound = course_error_envelope(_initial_course_error(cases), h, _ch3_decay_rate(cases))
        exceeded = ((cases["r0"] > 0.0) & (cols["final_course_error_rad"]
                                           > bound * (1.0 + ENVELOPE_RTOL) + COURSE_ERROR_FLOOR))
        violated = np.where((violated == VIOLATION_NONE) & exceeded, VIOLATION_CLAIM, violated)
        cols["course_envelope_rad"] = bound
    cols["violated"] = violated
    return cols


def _ch3_replay(case):
    return _command("ch3.s1", _ch3_sets(case, float(_ch3_horizon(_as_batch(case))[0])), case)


# --- thm3.1 ----------------------------------------------------------------------------------

def _thm31_evaluate(cases):
    return _ch3_convergence(cases, envelope=True)


THM31 = Campaign(
    id="thm3.1",
    statement="Theorem 3.1: under (3.7) and |T| < v0, the saturated controller (3.8) with "
              "guidance (3.1) drives r -> r_d and chi_e -> 0 from any start (r0 = 0 included, "
              "Remark 3.8). Horizon: " + _CH3_HORIZON_RULE,
    proven=True,
    distribution="ch.3 family (module docstring): w_max ~ U[0.3, 1] rad/s, |T| ~ U[0, "
                 "min(12, T_feas(w_max))) m/s in a uniform direction, r0 = 0 w.p. 1/16 else "
                 "U[0, 5000] m, clock angle and heading U[-pi, pi); v0 = 20, r_d = 400, k = 0.2; "
                 "dt = 0.01 s",
    held_definition=f"at the end |r - r_d| <= {DISTANCE_TOL} m and |chi_e| <= {COURSE_TOL} rad; "
                    "margin = 1 - max(|r - r_d| / 1 m, |chi_e| / 1e-3 rad)",
    violated_definition="(r0 > 0) the final |chi_e| exceeds Lemma 3.3's envelope (3.19) at the "
                        "end, 2 arctan(|tan(chi_e0/2)| e^(-k2 H)) (1 + 1e-6) + 1e-9 rad, which "
                        "the proof of Theorem 3.1 rests on; a non-finite state; or a stalled "
                        "re-run",
    horizon_rule=_CH3_HORIZON_RULE,
    draw=_draw_ch3_family, evaluate=_thm31_evaluate, replay=_ch3_replay, default_runs=256,
    mutation=SLOW_GAIN, mutation_note=_SLOW_GAIN_NOTE)


# --- lem3.4 ----------------------------------------------------------------------------------

def _lem34_draw(rng, n):
    return _draw_ch3_family(rng, n, r_min=RD + 1e-6, zero_fraction=0.0)


def _lem34_bound(cases):
    """r_sup of (3.22) per case [m] (k2 of the claim's k), from the start the kernel sees."""
    chi_e0 = _initial_course_error(cases)
    speed = np.hypot(cases["tx"], cases["ty"])
    r0 = np.hypot(cases["x"], cases["y"])
    k2 = _ch3_decay_rate(cases)
    return np.array([distance_upper_bound(r0[i], chi_e0[i], V0, speed[i], RD, k2[i])
                     for i in range(r0.size)])


def _lem34_horizon(cases):
    """max(300 s, HORIZON_SAFETY (t1 + t2)) x factor, rounded up; t1 + t2 = (r_sup - r0) /
    (v0 + |T|) is the time after which the proof of Lemma 3.4 has r decreasing [s]."""
    t12 = ((_lem34_bound(cases) - np.hypot(cases["x"], cases["y"]))
           / (V0 + np.hypot(cases["tx"], cases["ty"])))
    return _rounded(np.maximum(BASE_DURATION, HORIZON_SAFETY * t12) * cases["_horizon_factor"])


def _lem34_evaluate(cases):
    h = _lem34_horizon(cases)
    out, _ = simulate_cases("ch3.s1", [_NO_WIND], cases, h)
    r_sup = _lem34_bound(cases)
    r_max = out["max_distance_m"][:, 0]
    margin = (r_sup * (1.0 + BOUND_RTOL) - r_max) / r_sup
    violated = _nonfinite(out)
    return {"margin": margin, "horizon_s": h, "r_sup_m": r_sup, "max_distance_m": r_max,
            "chi_e0_rad": _initial_course_error(cases),
            "violated": np.where((violated == VIOLATION_NONE) & (margin < 0.0), VIOLATION_CLAIM,
                                 violated)}


def _lem34_replay(case):
    return _command("ch3.s1", _ch3_sets(case, float(_lem34_horizon(_as_batch(case))[0])), case)


LEM34 = Campaign(
    id="lem3.4",
    statement="Lemma 3.4: for chi_e0 in (-pi, pi) and r0 > r_d, the distance stays below "
              "r_sup = r0 + (v0 + |T|)/k2 ln|tan(chi_e0/2) / tan(phi0/2 - pi/4)| (3.22). Horizon:"
              f" max(300 s, {HORIZON_SAFETY:g} (t1 + t2)), t1 + t2 = (r_sup - r0) / (v0 + |T|) "
              "(after it r decreases, proof of Lemma 3.4)",
    proven=True,
    distribution="ch.3 family with r0 ~ U(r_d, 5000] m (the lemma assumes r0 > r_d)",
    held_definition="max over every RK4 step of r <= r_sup (1 + 1e-12) (analysis.tracking."
                    "distance_upper_bound, k2 = min(k/2, (v0 - |T|)/r_d); r_sup = r0 is attained "
                    "at t = 0 when the log term is <= 0); margin = (r_sup (1 + 1e-12) - max r) / r_sup",
    violated_definition="max r > r_sup (1 + 1e-12) (the bound is exceeded), or a non-finite "
                        "state; a bound over the whole run: no inconclusive outcome",
    horizon_rule=f"max(300 s, {HORIZON_SAFETY:g} (t1 + t2)) rounded up to {DURATION_STEP:g} s",
    draw=_lem34_draw, evaluate=_lem34_evaluate, replay=_lem34_replay, default_runs=256,
    extendable=False, mutation=SLOW_GAIN, mutation_note=_SLOW_GAIN_NOTE)


# --- lem3.3 ----------------------------------------------------------------------------------

def _lem33_draw(rng, n):
    return _draw_ch3_family(rng, n, zero_fraction=0.0)


def _lem33_horizon(cases):
    """HORIZON_SAFETY ln 10 / k2 x factor, rounded up [s]: twice the time at which the bound
    (3.19) has fallen to 10 %."""
    return _rounded(HORIZON_SAFETY * math.log(10.0) / _ch3_decay_rate(cases)
                    * cases["_horizon_factor"])


def _lem33_evaluate(cases):
    h = _lem33_horizon(cases)
    out, rec = simulate_cases("ch3.s1", [_NO_WIND], cases, h, signals=("course_error",),
                              record_rate_hz=LEM33_RECORD_HZ, running_stats=False)
    k2 = _ch3_decay_rate(cases)
    ratio = course_error_decay_ratio(rec["t"], rec["course_error"][:, :, 0], k2)
    margin = 1.0 + DECAY_TOL - ratio
    violated = _nonfinite(out)
    return {"margin": margin, "horizon_s": h, "decay_ratio": ratio,
            "ratio_at_bound_tenth": course_error_ratio_at_bound_fraction(
                rec["t"], rec["course_error"][:, :, 0], k2),
            "violated": np.where((violated == VIOLATION_NONE) & (margin < 0.0), VIOLATION_CLAIM,
                                 violated)}


def _lem33_replay(case):
    return _command("ch3.s1", _ch3_sets(case, float(_lem33_horizon(_as_batch(case))[0])), case)


LEM33 = Campaign(
    id="lem3.3",
    statement="Lemma 3.3: |tan(chi_e/2)| <= |tan(chi_e0/2)| exp(-k2 t) (3.19), k2 = min(k/2, k1)."
              f" Horizon: {HORIZON_SAFETY:g} ln 10 / k2 (twice the time the bound needs to fall to"
              " 10 %)",
    proven=True,
    distribution="ch.3 family without the r0 = 0 cases (there chi_e0 = 0 up to round-off and "
                 "the ratio divides by |tan(chi_e0/2)| ~ 1e-16; Lemma 3.2 needs r > 0)",
    held_definition=f"max over the samples ({LEM33_RECORD_HZ:g} Hz, |chi_e| > 1e-9 rad) of "
                    f"|tan(chi_e/2)| e^(k2 t) / |tan(chi_e0/2)| (analysis.tracking."
                    f"course_error_decay_ratio, k2 of k = 0.2) <= 1 + {DECAY_TOL:g}; margin = 1 + "
                    f"{DECAY_TOL:g} - ratio. Column ratio_at_bound_tenth: the §3.4.1 'much faster' "
                    "figure (measured / bound when the bound is 10 %)",
    violated_definition="the ratio exceeds 1 + 1e-6 (the bound (3.19) is exceeded), or a "
                        "non-finite state; no inconclusive outcome",
    horizon_rule=f"{HORIZON_SAFETY:g} ln 10 / k2 rounded up to {DURATION_STEP:g} s",
    draw=_lem33_draw, evaluate=_lem33_evaluate, replay=_lem33_replay, default_runs=256,
    extendable=False, batch_size=256, mutation=SLOW_GAIN, mutation_note=_SLOW_GAIN_NOTE)


# --- obs3.3 ----------------------------------------------------------------------------------

OBS_W_MAX = 0.6   # (3.7) holds for every estimate the observer can produce: |T_hat| <= sqrt(2) T*
OBS_SETS = [_NO_WIND, f"uav.max_heading_rate={OBS_W_MAX}"]
#: The observer's T_hat (3.26), recorded every BASE_DURATION: its last sample is at the horizon.
OBS_SIGNALS = ("velocity_estimate_x", "velocity_estimate_y")


def _obs_draw(rng, n):
    cases = {"tx": rng.uniform(-0.9 * T_STAR, 0.9 * T_STAR, n),
             "ty": rng.uniform(-0.9 * T_STAR, 0.9 * T_STAR, n)}
    cases.update(_draw_start(rng, n, r_max=2000.0))
    return cases


def _fixed_horizon(cases):
    """BASE_DURATION x the case's factor [s] (claims whose thesis gives no rate)."""
    return BASE_DURATION * cases["_horizon_factor"]


def _obs_evaluate(cases):
    h = _fixed_horizon(cases)
    out, rec = simulate_cases("ch3.s3b", OBS_SETS, cases, h, signals=OBS_SIGNALS,
                              record_rate_hz=1.0 / BASE_DURATION, running_stats=False)
    err = np.hypot(rec["velocity_estimate_x"][-1, :, 0] - cases["tx"],
                   rec["velocity_estimate_y"][-1, :, 0] - cases["ty"])
    return {"margin": 1.0 - err / OBSERVER_TOL, "horizon_s": h, "estimate_error_m_s": err,
            "violated": _nonfinite(out)}


def _obs_replay(case):
    return _command("ch3.s3b", OBS_SETS + [
        f"world.target_velocity={_vec(case['tx'], case['ty'])}",
        f"duration={fmt(BASE_DURATION * case['_horizon_factor'])}",
        f"uavs[0].position={_vec(case['x'], case['y'])}", f"uavs[0].heading={fmt(case['psi'])}"],
        case)


_FIXED_RULE = (f"{BASE_DURATION:g} s (the thesis gives no convergence rate here); inconclusive "
               "cases are re-run at 2x and 4x")
_STALLED = ("a non-finite state, or a stalled re-run (the error fell by less than half when the "
            "horizon doubled)")

OBS33 = Campaign(
    id="obs3.3",
    statement="§3.3: the bounded adaptive observer (3.25)-(3.28) gives T_hat -> T for constant "
              "T with |T_x|, |T_y| <= T*. Horizon: " + _FIXED_RULE,
    proven=True,
    distribution="T_x, T_y ~ U(-0.9 T*, 0.9 T*) m/s, T* = 10 (Table 3.1), k3 = k4 = 0.5, "
                 "gamma = 0.05, T_hat(0) = 0; w_max = 0.6 rad/s so (3.7) holds for any |T_hat| "
                 "<= sqrt(2) T*; r0 ~ U[0, 2000] m (0 w.p. 1/16), clock angle, heading U[-pi, pi)",
    held_definition=f"|T_hat - T| <= {OBSERVER_TOL} m/s at the horizon; margin = 1 - |T_hat - T|"
                    f" / {OBSERVER_TOL} m/s (convergence is asymptotic: the threshold is the "
                    "ch3.s3b claim's)",
    violated_definition=_STALLED, horizon_rule=_FIXED_RULE,
    draw=_obs_draw, evaluate=_obs_evaluate, replay=_obs_replay, default_runs=128,
    mutation=("estimation.adaptation_gain=1e-06",),
    mutation_note="(3.28) with gamma = 1e-6 instead of 0.05: T_hat barely moves")


# --- ch4 -------------------------------------------------------------------------------------

CH4_SETS = [_NO_WIND, "world.target_velocity=[0.0, 0.0]", 'control.heading_law="bang_bang"',
            f"control.threat_radius={CH4['r_t']}", f"uav.max_heading_rate={CH4['w_max']}"]
_R_M = min_turn_radius(CH4["v0"], CH4["w_max"])
_R_S = safe_radius(CH4["r_t"], _R_M)
#: Mutations of the ch.4 campaigns. ch4.safe / ch4.exit: the target moves at 8 m/s while the
#: law assumes it stationary (its model of T is wrong). ch4.optimal: the airframe turns at half
#: the w_max of Table 4.1 that the optimum is computed with.
MOVING_TARGET = ("world.target_velocity=[8.0, 0.0]", 'estimation.mode="zero"')
_MOVING_TARGET_NOTE = ("(4.4) flown as if the target were stationary (estimation.mode = zero) "
                       "while it moves at 8 m/s")
HALF_TURN_RATE = (f"uav.max_heading_rate={CH4['w_max'] / 2}",)
_HALF_TURN_NOTE = ("(4.4) flown with w_max = 0.1 rad/s while the optimum uses Table 4.1's "
                   "0.2 rad/s (turn radius 200 m instead of 100 m)")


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


def _ch4_safe_draw(rng, n):
    return _ch4_draw(rng, n, [1, 2], CH4["r_t"], 2000.0)


def _ch4_exit_draw(rng, n):
    return _ch4_draw(rng, n, [3], 0.0, _R_S)


def _ch4_sim(cases):
    h = _fixed_horizon(cases)
    out, _ = simulate_cases("ch3.s1", CH4_SETS, cases, h, running_stats=False)
    return {k: v[:, 0] if v.ndim == 2 else v for k, v in out.items()}, h


def _ch4_columns(out, h, crossings_ok, failed_margin):
    """Columns of ch4.safe / ch4.exit: convergence margin where the crossings are as claimed,
    else ``failed_margin`` and VIOLATION_CLAIM."""
    conv = 1.0 - out["final_abs_distance_error_m"] / CH4_DISTANCE_TOL
    violated = _nonfinite(out)
    return {"margin": np.where(crossings_ok, conv, failed_margin), "horizon_s": h,
            "exposure_time_s": out["exposure_time_s"], "entries": out["threat_zone_entries"],
            "exits": out["threat_zone_exits"],
            "violated": np.where((violated == VIOLATION_NONE) & ~crossings_ok, VIOLATION_CLAIM,
                                 violated)}


def _ch4_safe_evaluate(cases):
    out, h = _ch4_sim(cases)
    ok = (out["threat_zone_entries"] == 0) & (out["exposure_time_s"] == 0.0)
    return _ch4_columns(out, h, ok, -1.0 - out["exposure_time_s"])


def _ch4_exit_evaluate(cases):
    out, h = _ch4_sim(cases)
    inside = cases["r0"] < CH4["r_t"]
    ent, ex = out["threat_zone_entries"], out["threat_zone_exits"]
    ok = np.where(inside, (ent == 0) & (ex == 1), (ent <= 1) & (ex == ent))
    return _ch4_columns(out, h, ok, -(ent + ex))


def _ch4_replay(case):
    return _command("ch3.s1", CH4_SETS + [f"duration={fmt(BASE_DURATION * case['_horizon_factor'])}",
                                          f"uavs[0].position={_vec(case['x'], case['y'])}",
                                          f"uavs[0].heading={fmt(case['psi'])}"], case)


_CH4_HELD = (f"(exposure time 0 and no entry) and |r - r_d| <= {CH4_DISTANCE_TOL} m at the "
             "horizon; margin = 1 - |r - r_d| / 4 m when safe, -(1 + exposure time [s]) otherwise")
CH4_SAFE = Campaign(
    id="ch4.safe",
    statement="§4.3.2: from the safe set S = C1 U C2 the bang-bang law (4.4) never enters the "
              "threat zone and converges to the orbit. Horizon: " + _FIXED_RULE,
    proven=True,
    distribution="Table 4.1 (v0 = 20, w_max = 0.2, r_d = 400, r_t = 300, stationary target); "
                 "(r, gamma) uniform on [r_t, 2000] m x [-pi, pi) conditioned on S (rejection, "
                 "guidance.adversarial.classify_state), clock angle U[-pi, pi)",
    held_definition=_CH4_HELD,
    violated_definition="an entry into the threat zone or exposure time > 0 (the claim forbids "
                        "both), or " + _STALLED,
    horizon_rule=_FIXED_RULE, draw=_ch4_safe_draw, evaluate=_ch4_safe_evaluate,
    replay=_ch4_replay, default_runs=128, mutation=MOVING_TARGET,
    mutation_note=_MOVING_TARGET_NOTE)

CH4_EXIT = Campaign(
    id="ch4.exit",
    statement="§4.3.2-4.3.3: from the exposure set E = C3 the law (4.4) leaves the threat zone "
              "once and never re-enters, then converges to the orbit. Horizon: " + _FIXED_RULE,
    proven=True,
    distribution="Table 4.1; (r, gamma) uniform on [0, r_s] m x [-pi, pi) conditioned on C3 "
                 "(r_s = sqrt(r_t^2 + 2 r_m r_t) = 387 m), clock angle U[-pi, pi)",
    held_definition=f"start inside (r0 < r_t): 0 entries and 1 exit; start outside: entries <= 1 "
                    f"and exits = entries; and |r - r_d| <= {CH4_DISTANCE_TOL} m at the horizon; "
                    "margin = 1 - |r - r_d| / 4 m, or -(entries + exits) if the crossing count fails",
    violated_definition="a crossing count the claim forbids, or " + _STALLED,
    horizon_rule=_FIXED_RULE, draw=_ch4_exit_draw, evaluate=_ch4_exit_evaluate,
    replay=_ch4_replay, default_runs=128, mutation=MOVING_TARGET,
    mutation_note=_MOVING_TARGET_NOTE)


# --- ch4 exposure vs the numerical optimum ---------------------------------------------------

def _ch4_opt_draw(rng, n):
    gamma = rng.uniform(-0.5 * math.pi, 0.5 * math.pi, n)
    th = rng.uniform(-math.pi, math.pi, n)
    r = np.full(n, CH4["r_t"])
    return {"x": r * np.cos(th), "y": r * np.sin(th), "psi": wrap_to_pi_u(th + math.pi - gamma),
            "r0": r, "gamma0": gamma}


def _ch4_opt_evaluate(cases):
    from ..analysis.exposure import min_exposure_search

    out, h = _ch4_sim(cases)
    sim = out["exposure_time_s"]
    opt = np.array([min_exposure_search(CH4["r_t"], g, CH4["v0"], CH4["w_max"], CH4["r_t"]
                                        ).best.exposure_time for g in cases["gamma0"]])
    dt = 0.01
    margin = opt + 2.0 * dt - sim
    violated = _nonfinite(out)
    return {"margin": margin, "horizon_s": h, "controller_exposure_s": sim, "optimum_s": opt,
            "violated": np.where((violated == VIOLATION_NONE) & (margin < 0.0), VIOLATION_CLAIM,
                                 violated)}


CH4_OPT = Campaign(
    id="ch4.optimal",
    statement="§4.3.3: from an entry state on the threat boundary, the exposure time of (4.4) "
              "equals the minimum over admissible heading-rate profiles (Pontryagin argument). "
              "Horizon: 300 s (the exposure ends within the first pass)",
    proven=True,
    distribution="Table 4.1; entry states r0 = r_t, gamma0 ~ U(-pi/2, pi/2) (heading inward), "
                 "clock angle U[-pi, pi); optimum by analysis.exposure.min_exposure_search "
                 "(bang/coast profiles with up to its default switches)",
    held_definition="simulated exposure (steps with r < r_t, times dt = 0.01 s) <= searched "
                    "optimum + 2 dt; margin = optimum + 2 dt - controller exposure [s]",
    violated_definition="exposure above the optimum + 2 dt, or a non-finite state; no "
                        "inconclusive outcome",
    horizon_rule="300 s", draw=_ch4_opt_draw, evaluate=_ch4_opt_evaluate,
    replay=_ch4_replay, default_runs=100, max_runs=5000, extendable=False,
    margin_label="optimum + 2 dt - controller exposure [s]", mutation=HALF_TURN_RATE,
    mutation_note=_HALF_TURN_NOTE)


# --- thm5.1 ----------------------------------------------------------------------------------

CH5 = {"v0": 20.0, "dv": 5.0, "w_max": 1.0}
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


def _thm51_horizon(cases):
    """HORIZON_SAFETY t_env + THM51_CAPTURE, x factor, rounded up [s]. On the orbit (5.11) is
    Delta tau' = -A Delta tau with A lower bidiagonal, every diagonal entry K (the lap-average
    ``predicted_separation_rate(...).time_mean_gain``): a Jordan block, so
    |Delta tau_i(t)| <= pi e^(-K t) sum_{j <= n - 2} (K t)^j / j! = pi Q(n - 1, K t) (Q: the
    regularised upper incomplete gamma function); t_env solves pi Q(n - 1, K t) = SEPARATION_TOL.
    """
    k = np.array([predicted_separation_rate(CH5["v0"], CH5["dv"], RD, tx, ty).time_mean_gain
                  for tx, ty in zip(cases["tx"], cases["ty"])])
    t_env = gammainccinv(cases["n"] - 1.0, SEPARATION_TOL / math.pi) / k
    return _rounded((HORIZON_SAFETY * t_env + THM51_CAPTURE) * cases["_horizon_factor"])


def _thm51_evaluate(cases):
    b = cases["n"].shape[0]
    h = _thm51_horizon(cases)
    cols = {"margin": np.empty(b), "late_separation_error_rad": np.empty(b),
            "violated": np.empty(b), "horizon_s": h, "n_uavs": cases["n"].astype(float)}
    for n_uav in np.unique(cases["n"]):
        idx = np.flatnonzero(cases["n"] == n_uav)
        x = cases["x"][idx, :n_uav]
        y = cases["y"][idx, :n_uav]
        tx, ty = cases["tx"][idx], cases["ty"][idx]
        psi = tk.aligned_heading(x, y, CH5["v0"], RD, tx[:, None], ty[:, None])
        sub = {"x": x, "y": y, "psi": psi, "tx": tx, "ty": ty, "_mutation": cases["_mutation"]}
        out, _ = simulate_cases("ch3.s1", CH5_SETS + [f"n_uavs={int(n_uav)}"], sub, h[idx],
                                n_uavs=int(n_uav), running_stats=False)
        err = out["final_temporal_separation_error_rad"][:, 1:].max(axis=1)
        cols["late_separation_error_rad"][idx] = err
        cols["margin"][idx] = 1.0 - err / SEPARATION_TOL
        cols["violated"][idx] = _nonfinite(out)
    return cols


def _thm51_replay(case):
    n = int(case["n"])
    uavs = ", ".join(f"{{position = {_vec(case['x'][i], case['y'][i])}, heading = \"aligned\"}}"
                     for i in range(n))
    duration = float(_thm51_horizon(_as_batch(case))[0])
    return _command("ch3.s1", CH5_SETS + [f"duration={fmt(duration)}",
                                          f"world.target_velocity={_vec(case['tx'], case['ty'])}",
                                          f"uavs=[{uavs}]"], case)


_THM51_RULE = (f"per case {HORIZON_SAFETY:g} t_env + {THM51_CAPTURE:g} s (orbit capture), rounded "
               f"up to {DURATION_STEP:g} s; t_env solves pi Q(n - 1, K t) = {SEPARATION_TOL:g} "
               "rad: the decay of (5.11)'s repeated eigenvalue K (A is one Jordan block, so "
               "Delta tau_n decays as (K t)^(n-2) e^(-K t), t e^(-K t) for n = 3), K = the "
               "lap-average separation gain of (5.11) for the case's T "
               f"(analysis.separation.predicted_separation_rate); safety factor {HORIZON_SAFETY:g}")
THM51 = Campaign(
    id="thm5.1",
    statement="Theorem 5.1: under Assumptions 5.1-5.2 the leader-follower airspeed laws "
              "(5.8)-(5.9) give Delta tau_i -> 0 (equal temporal separation 2 pi / n). Horizon: "
              + _THM51_RULE,
    proven=True,
    distribution="n ~ U{2..10} UAVs, v0 = 20, Delta v = 5, v in [15, 25] m/s (Assumption 5.2 with"
                 " equality on the airspeed bounds), |T| ~ U[0, 0.8 (v0 - Delta v)) = [0, 12) m/s "
                 "in a uniform direction (v0 - Delta v > |T|), w_max = 1 rad/s, r_d = 400 m; each "
                 "UAV at r ~ U[200, 800] m, clock angle U[-pi, pi), heading aligned with chi_d "
                 "(Assumption 5.1, (5.3))",
    held_definition=f"max over followers of the mean |Delta tau_i| over the last 20 % <= "
                    f"{SEPARATION_TOL} rad; margin = 1 - that / {SEPARATION_TOL} rad",
    violated_definition=_STALLED, horizon_rule=_THM51_RULE,
    draw=_thm51_draw, evaluate=_thm51_evaluate, replay=_thm51_replay, default_runs=100,
    max_runs=2000, mutation=("control.airspeed_margin=0.05",),
    mutation_note="(5.9) with Delta v = 0.05 m/s instead of 5: K of (5.11) 100 times smaller")


# --- region3.7 (beyond the proofs) ------------------------------------------------------------

TABLE51_RATIO = 0.2 * 400.0 * 20.0 / (20.0 + 6.0) ** 2   # w_max r_d v0 / (v0 + |T|)^2 = 2.37
REGION_R0_MAX = 2000.0


def _region_draw(rng, n):
    ratio = rng.uniform(0.5, 6.0, n)
    speed = rng.uniform(0.0, 10.0, n)
    ang = rng.uniform(-math.pi, math.pi, n)
    cases = {"ratio": ratio, "w_max": ratio * (V0 + speed) ** 2 / (RD * V0),
             "tx": speed * np.cos(ang), "ty": speed * np.sin(ang)}
    cases.update(_draw_start(rng, n, r_max=REGION_R0_MAX))
    return cases


def _region_evaluate(cases):
    cols = _ch3_convergence(cases, envelope=False)
    cols["ratio"] = cases["ratio"]
    return cols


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


REGION37 = Campaign(
    id="region3.7",
    statement="Beyond the proofs: the empirical convergence region of (3.1)+(3.8) when (3.7) "
              "fails (ratio w_max r_d v0 / (v0 + |T|)^2 < 4); held = converged. Horizon: as "
              "thm3.1",
    proven=False,
    distribution="ratio ~ U[0.5, 6], |T| ~ U[0, 10] m/s in a uniform direction, w_max = ratio "
                 "(v0 + |T|)^2 / (r_d v0); v0 = 20, r_d = 400, k = 0.2; r0 = 0 w.p. 1/16 else "
                 "U[0, 2000] m, clock angle, heading U[-pi, pi)",
    held_definition="the thm3.1 predicate (|r - r_d| <= 1 m and |chi_e| <= 1e-3 rad at the end)",
    violated_definition=_STALLED + " (Lemma 3.3's envelope needs (3.7): not checked)",
    horizon_rule="as thm3.1 (Lemma 3.3's k2 formula, although the lemma needs (3.7))",
    draw=_region_draw, evaluate=_region_evaluate, replay=_ch3_replay, default_runs=256,
    plot=_region_plot, mutation=('estimation.mode="zero"',),
    mutation_note="the laws assume T = 0 (estimation.mode = zero): off the orbit whenever T != 0")


# --- ch6 -------------------------------------------------------------------------------------

CH6_SCENARIO = "ch6.s2"     # Table 6.1, r_c = 100 m, observer (6.16)/(6.21), 2000 s, dt = 0.01 s
CH6_SPEED_FRACTION = 0.8    # ||v_s|| ~ v_1 U[0, 0.8): Assumption 6.2 (||v_s|| < v_1) with margin
CH6_R0 = (500.0, 1000.0)    # leader's start distance from the source's start [m]
#: The s2 follower offsets from the leader [m] (§6.4: (600, 700), (600, 600), (650, 500),
#: (700, 500) around the leader at (500, 600)); the formation is translated, not redrawn.
CH6_OFFSETS = ((100.0, 100.0), (100.0, 0.0), (150.0, -100.0), (200.0, -100.0))
CH6_LEVEL_FRACTION = 0.95   # held (i): |f_1 - f_d| inside the region for >= 95 % of the 2nd half


def _simulate_seeking_cases(scenario, cases, positions, source_velocity=None):
    """One batched seeking-kernel call per horizon over a campaign's cases (headings
    ``cases["psi"]``): the scenario with ``cases["_mutation"]`` and, per case, its duration
    times ``cases["_horizon_factor"]`` and the (B, 2) ``source_velocity`` if given (validated
    configurations); the seed of the scenario's own run for every case, so the replay command
    reproduces a case exactly. Returns the seeking metrics dict with (B,) arrays and
    ``status``, in case order."""
    from ..simulation import seeking as sk

    base = _load(scenario, list(cases["_mutation"]))
    cfg = base.to_config()
    psi = np.asarray(cases["psi"], float)
    b = psi.shape[0]
    positions = np.broadcast_to(positions, (b,) + np.shape(positions)[-2:])
    seed = sk.run_seeds(base.seed, 1)[0]
    factors = np.asarray(cases["_horizon_factor"], float)
    out = {}
    for f in np.unique(factors):
        idx = np.flatnonzero(factors == f)
        run_cfg = cfg.model_copy(update={"duration": cfg.duration * float(f)})
        configs = [run_cfg if source_velocity is None else run_cfg.model_copy(
            update={"source_velocity": tuple(float(v) for v in source_velocity[i])}) for i in idx]
        res = sk.simulate_seeking(run_cfg, positions[idx], psi[idx], record_every=0,
                                  configs=configs, seeds=np.full(idx.size, seed, dtype=np.int64))
        named = dict(res.metrics, status=np.asarray(res.status))
        for k, v in named.items():
            if k != "raw":
                out.setdefault(k, np.empty((b,) + np.shape(v)[1:]))[idx] = v
    out["horizon_s"] = cfg.duration * factors
    return out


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
    pos = np.stack([np.asarray(cases["x"], float), np.asarray(cases["y"], float)], axis=-1)
    m = _simulate_seeking_cases(CH6_SCENARIO, cases, pos,
                                np.stack([cases["vsx"], cases["vsy"]], axis=-1))
    level = m["level_error_inside_region_fraction"]
    bound = m["velocity_error_bound"]
    err = m["velocity_error_max"]
    with np.errstate(divide="ignore"):   # bound 0 when Delta G = 0 (the exact gradient)
        velocity_margin = 1.0 - err / bound
    finite = m["status"] == 0
    violated = np.where(~finite, VIOLATION_NONFINITE,
                        np.where(velocity_margin < 0.0, VIOLATION_CLAIM, VIOLATION_NONE))
    return {"margin": np.where(finite, np.minimum(level - CH6_LEVEL_FRACTION, velocity_margin),
                               np.nan),
            "violated": violated, "horizon_s": m["horizon_s"],
            "level_inside_fraction": level,
            "velocity_error_max_m_s": err, "velocity_bound_m_s": bound,
            "velocity_inside_pointwise_fraction": m["velocity_error_inside_pointwise_bound_fraction"],
            "level_error_rms_fu": m["level_error_rms"],
            "gradient_norm_min": m["gradient_estimate_norm_min"],
            "source_speed_m_s": np.hypot(cases["vsx"], cases["vsy"])}


def _seeking_duration(scenario, case):
    return f"duration={fmt(_load(scenario, []).duration * case['_horizon_factor'])}"


def _ch6_replay(case):
    return _command(CH6_SCENARIO, _ch6_sets(case) + [_seeking_duration(CH6_SCENARIO, case)], case)


CH6 = Campaign(
    id="ch6.region",
    statement="§6.3: (i) the level error |f_1 - f_d| stays in the region after (6.35) and (ii) the "
              "source-velocity error obeys (6.27), ||Delta v_s|| <= 2 ||Delta G||_inf (v_1 + "
              "||v_s||) / min ||G||, once the observer (6.16)/(6.21) and the leader laws "
              "(6.32)-(6.38) have converged (second half of the run). Not proven for this field: "
              "the thesis's assumptions fail (docs/verification.md, 'ch6.region'), so a failing "
              "case is a finding, not a refutation. Horizon: the scenario's 2000 s; inconclusive "
              "cases are re-run at 2x and 4x",
    proven=False,
    distribution="ch6.s2 (Table 6.1: v_1 = 8, v_i = 20 m/s, r_c = 100 m, k = 0.4, L = 1, tanh "
                 "field f_max = 800, alpha = 1/1600, beta = 1, f_d = 600, source from (0, 0), "
                 "v_s_hat(0) = 0, no noise, dt = 0.01 s) with ||v_s|| ~ v_1 U[0, 0.8) "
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
    violated_definition="(ii) fails: the velocity error exceeds (6.27) over the second half; or "
                        "a non-finite state. (i) alone failing is inconclusive (the level is "
                        "not reached within the first half)",
    horizon_rule="the scenario's 2000 s (§6.4 gives no rate), re-runs at 2x and 4x",
    draw=_ch6_draw, evaluate=_ch6_evaluate, replay=_ch6_replay, default_runs=24,
    stall_check=False, mutation=('gradient_estimation="true"', "observer_sign_gain=0.0",
                                 "observer_linear_gain=0.0", "observer_initial_velocity=[4.0, 0.0]"),
    mutation_note="the observer (6.16) switched off (k = L = 0) from a wrong v_s_hat(0) = (4, 0) "
                  "m/s, with the exact gradient: Delta G = 0, so (6.27) demands Delta v_s = 0")

# --- faults.leader_loss: the ch6 leader-loss recovery over random headings (ours) ----------------
LOSS_SCENARIO = "faults.ch6_leader_loss"   # spaced followers, k_1 = 0.5, loss at 2000 s of 4000 s


def _loss_draw(rng, n):
    n_uavs = len(_load(LOSS_SCENARIO, []).uavs)
    return {"psi": rng.uniform(-math.pi, math.pi, (n, n_uavs))}


def _loss_sets(case):
    return [f"uavs[{i}].heading={fmt(p)}" for i, p in enumerate(case["psi"])]


def _loss_evaluate(cases):
    m = _simulate_seeking_cases(LOSS_SCENARIO, cases, _load(LOSS_SCENARIO, []).initial_positions())
    ratio = m["level_error_rms_late"] / m["level_error_rms_pre_fault"]
    finite = m["status"] == 0
    return {"margin": np.where(finite, 1.0 - ratio, np.nan), "horizon_s": m["horizon_s"],
            "violated": np.where(~finite, VIOLATION_NONFINITE,
                                 np.where(ratio >= 1.0, VIOLATION_CLAIM, VIOLATION_NONE)),
            "recovery_ratio": ratio,
            "level_error_rms_pre_fault_fu": m["level_error_rms_pre_fault"],
            "level_error_rms_late_fu": m["level_error_rms_late"],
            "separation_error_max_late_rad": np.nanmax(m["separation_error_max_late"], axis=1),
            "gradient_error_mean": m["gradient_error_mean"]}


def _loss_replay(case):
    return _command(LOSS_SCENARIO, _loss_sets(case), case)


LEADER_LOSS = Campaign(
    id="faults.leader_loss",
    statement="(ours, reliability) after the ch6 leader is lost, the new leader's level error "
              "returns under its pre-fault value: RMS of f_1 - f_d over the last 20 % below its "
              "RMS over [t_loss / 2, t_loss), with the followers spaced in temporal phase "
              "(formation_spacing_margin) and k_1 = 0.5 /m (docs/ch6.md, 'Leader loss'). Not a "
              "theorem: a failing case is a finding (docs/verification.md). Horizon: the "
              "scenario's 4000 s (the windows are placed around its fault)",
    proven=False,
    distribution="faults.ch6_leader_loss (ch6.s2's five start positions, Delta v = 4 m/s, k_1 = 0.5, "
                 "4000 s at dt = 0.01 s, leader lost at 2000 s) with every initial heading "
                 "U[-pi, pi) independently",
    held_definition="late / pre-fault level-error RMS < 1 (kernel metrics over every step); "
                    "margin = 1 - ratio",
    violated_definition="late / pre-fault RMS >= 1, or a non-finite state (no inconclusive "
                        "outcome: the windows are fixed by the fault time)",
    horizon_rule="the scenario's 4000 s, fixed",
    draw=_loss_draw, evaluate=_loss_evaluate, replay=_loss_replay, default_runs=48,
    extendable=False, mutation=("formation_gain=5.0", "formation_spacing_margin=0.0"),
    mutation_note="the thesis's follower law as printed (k_1 = 5, no temporal-phase spacing), "
                  "which docs/ch6.md shows does not re-form after the loss")

CAMPAIGNS = {c.id: c for c in (THM31, LEM34, LEM33, OBS33, CH4_SAFE, CH4_EXIT, CH4_OPT, THM51,
                               CH6, REGION37, LEADER_LOSS)}
