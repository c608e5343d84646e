"""Conformance checks every heading law must pass (built-in, baseline or a user's).

``check_law(law)`` returns the list of violated checks (empty: conforms):

1. finite: ``command`` is finite over the whole observation domain, the singular points included
   (r = 0, v_r = 0 with |T| = v, |T| > v, r = r_d, headings at +-pi);
2. twin: ``law.evaluate`` (the broadcasting twin) equals ``command`` called on each point;
3. limits: in the closed loop the applied heading rate stays within w_max and the airspeed
   within [v_min, v_max] (2.2);
4. batch: a batch of runs equals the same runs simulated one by one, bit for bit;
5. orbit (``law.orbit``): started on r = r_d with the orbit's course and T = 0, the UAV stays
   on the orbit within 1e-6 r_d for 100 s.

The tests run it on every registered law and on ``examples/custom_law.py``; a user runs it on
theirs: ``check_law("file.py:LAW", standoff.load_scenario("ch3.s1"))``.

Not a conformance check, since a law that does not vectorize flies with the same results:
``packed_instructions("file.py:LAW")``, the SIMD arithmetic of the engine's loop over the law's
commands by law (0: one row at a time).
"""

import math

import numpy as np

from ..control.law import OBSERVATION_FIELDS, Observation
from .config import replace

#: Points of the domain checked for finiteness, in addition to random ones.
_SINGULAR = [dict(x_r=0.0, y_r=0.0), dict(x_r=400.0, y_r=0.0), dict(x_r=1e-300, y_r=-0.0),
             dict(x_r=-400.0, y_r=1e-12), dict(x_r=1e7, y_r=-1e7)]


def observation_samples(n=4000, seed=0):
    """(n + singular) observation arrays by field: positions to 1e7 m, any heading, airspeeds 1-100
    m/s, |T| up to 3 v (excess wind included), r_d 1-1e4 m, w_max 1e-3-5 rad/s; the singular
    points of ``_SINGULAR`` with T = v e_psi (v_r = 0) and T = 0."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(1.0, 100.0, n)
    psi = rng.uniform(-4.0 * math.pi, 4.0 * math.pi, n)
    speed = v * rng.uniform(0.0, 3.0, n)
    ang = rng.uniform(-math.pi, math.pi, n)
    rd = 10.0 ** rng.uniform(0.0, 4.0, n)
    obs = dict(x_r=rd * rng.uniform(-5.0, 5.0, n), y_r=rd * rng.uniform(-5.0, 5.0, n),
               heading=psi, airspeed=v, velocity_x=speed * np.cos(ang),
               velocity_y=speed * np.sin(ang), time=rng.uniform(0.0, 1e4, n), standoff_radius=rd,
               max_heading_rate=10.0 ** rng.uniform(-3.0, math.log10(5.0), n),
               threat_radius=rd * rng.uniform(0.0, 1.0, n))
    extra = []
    for point in _SINGULAR:
        for p in (math.pi, -math.pi, 0.3):
            for still in (True, False):
                extra.append(dict(point, heading=p, airspeed=20.0,
                                  velocity_x=0.0 if still else 20.0 * math.cos(p),
                                  velocity_y=0.0 if still else 20.0 * math.sin(p), time=0.0,
                                  standoff_radius=400.0, max_heading_rate=0.5, threat_radius=300.0))
    for key in obs:
        obs[key] = np.concatenate([obs[key], [e[key] for e in extra]])
    obs["cos_heading"] = np.cos(obs["heading"])
    obs["sin_heading"] = np.sin(obs["heading"])
    return obs


def pointwise_problems(law, obs, prm=None):
    """Checks 1 and 2 on the observation arrays ``obs``: a list of messages."""
    prm = law.params().row() if prm is None else prm
    u = law.evaluate(prm, **obs)
    out = []
    bad = np.nonzero(~np.isfinite(u))[0]
    if bad.size:
        at = {k: float(obs[k][bad[0]]) for k in ("x_r", "y_r", "heading", "velocity_x", "velocity_y")}
        out.append(f"finite: {law.name} returns {u[bad[0]]} at {at} ({bad.size} points)")
    for i in range(0, u.shape[0], max(1, u.shape[0] // 50)):
        one = law.command(Observation(*(float(obs[k][i]) for k in OBSERVATION_FIELDS)), prm)
        if not (one == u[i] or (math.isnan(one) and math.isnan(u[i]))):
            out.append(f"twin: evaluate() gives {u[i]} and command() {one} at point {i}")
            break
    return out


def closed_loop_problems(law_spec, scenario):
    """Checks 3-5 in the closed loop of ``scenario`` (a ch.3 tracking scenario) flying
    ``law_spec``: a list of messages."""
    from .tracking import aligned_heading, run_seeds, simulate_tracking

    sc = replace(scenario, {"control.heading_law": law_spec, "duration": 100.0})
    out = []
    rng = np.random.default_rng(1)
    rd = sc.guidance.standoff_radius
    r0 = rng.uniform(0.0, 5.0 * rd, 4)
    th = rng.uniform(-math.pi, math.pi, 4)
    poses = np.stack([r0 * np.cos(th), r0 * np.sin(th), rng.uniform(-math.pi, math.pi, 4)],
                     axis=-1)[:, None, :]
    seeds = run_seeds(sc.seed, 4)
    batch = simulate_tracking(sc, poses=poses, seeds=seeds)
    w_max = sc.uav.max_heading_rate
    v_lo, v_hi = sc.uav.airspeed_range
    if not np.all(np.abs(batch["heading_rate"]) <= w_max):
        out.append(f"limits: applied |u| reaches {np.abs(batch['heading_rate']).max()} > w_max {w_max}")
    if not np.all((batch["airspeed"] >= v_lo) & (batch["airspeed"] <= v_hi)):
        out.append("limits: applied airspeed outside [v_min, v_max]")
    for b in range(4):
        one = simulate_tracking(sc, poses=poses[b:b + 1], seeds=seeds[b:b + 1])
        if any(not np.array_equal(one.final[k][0], batch.final[k][b], equal_nan=True)
               for k in batch.final):
            out.append(f"batch: run {b} of a batch differs from the same run alone")
            break
    if sc.control.law.orbit:
        still = replace(sc, {"world.target_velocity": (0.0, 0.0), "world.wind_velocity": (0.0, 0.0)})
        psi0 = float(aligned_heading(rd, 0.0, still.uav.airspeed, rd, 0.0, 0.0))
        res = simulate_tracking(still, poses=np.array([[[rd, 0.0, psi0]]]))
        drift = float(np.max(np.abs(res["distance"] - rd)))
        if not drift <= 1e-6 * rd:
            out.append(f"orbit: started on r_d = {rd} m with the orbit course, drifts {drift:.3g} m")
    return out


def check_law(law_spec, scenario):
    """Every conformance check on the law named ``law_spec`` (a registry name or
    ``file.py:NAME``), in the closed loop of ``scenario`` (e.g. ch3.s1); violated checks."""
    from ..control.registry import heading_law

    law = heading_law(law_spec)
    return pointwise_problems(law, observation_samples()) + closed_loop_problems(law_spec, scenario)


#: Packed double arithmetic on ymm/zmm registers in x86 assembly: what a vectorized loop is made of.
PACKED_ARITHMETIC = r"\bv(?:mul|add|sub|div)pd\s[^\n]*%[yz]mm"

#: Compiles each law's commands loop over a lane block with LLVM's versioning on run-time strides
#: switched off, and prints the packed arithmetic instructions by law as JSON (a fresh process:
#: the switch is global to LLVM). argv: "block" (the engine's (K, rows) parameter table) or
#: "rows" (a transposed (rows, K) table, whose column has the stride K: the control), then the
#: laws.
_PACKED_COUNT = r"""
import json, re, sys
import llvmlite.binding as llb
llb.set_option("", "-enable-mem-access-versioning=0")
import numba as nb
import numpy as np
from standoff.control.registry import heading_law
from standoff.simulation import tracking as tk
from standoff.simulation.conformance import PACKED_ARITHMETIC
from standoff.simulation.features import Features

def loop(F, st, meas, cs, p, phase, runs, law, lp, cmd):
    for i in range(st.shape[1]):
        tk._commands(F, st, meas, cs, cs, phase, p, runs, 0.0, law, lp, cmd, i)

n, counts = 16, {}
for spec in sys.argv[2:]:
    law = heading_law(spec)
    row = law.params().row()
    lp = np.tile(row[:, None], (1, n)) if sys.argv[1] == "block" else np.tile(row, (n, 1)).T
    f = nb.njit(error_model="numpy", _nrt=False)(loop)
    f(Features(["decay"]), np.zeros((tk.S_COUNT, n)), np.ones((2, n)), np.ones((2, n)),
      np.ones((tk.P_COUNT, n)), np.zeros((2, n)), np.zeros(n, dtype=np.int64), law, lp,
      np.ones((tk.C_COUNT, n)))
    counts[spec] = len(re.findall(PACKED_ARITHMETIC, f.inspect_asm(f.signatures[0])))
print(json.dumps(counts))
"""


def packed_instructions(*law_specs, table="block"):
    """{law: packed double arithmetic instructions (``v{mul,add,sub,div}pd`` on ymm/zmm
    registers)} in the engine's loop over each law's commands on a lane block, compiled in one
    fresh process with LLVM's run-time stride versioning off, so that a loop vectorized only
    under a run-time test (which a law's loads may fail) counts 0. A law that vectorizes
    (docs/laws.md, "Keep it vectorizable") has dozens; 0 means that it flies one row at a time:
    the same results, a few times slower in a batch. Needs a CPU with AVX2. ``table="rows"``
    reads the parameters from a (rows, K) table instead (a stride of K: the check's own
    control)."""
    import json
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _PACKED_COUNT, table, *law_specs],
                         capture_output=True, text=True)
    if out.returncode != 0:
        lines = out.stderr.strip().splitlines() or [f"exit code {out.returncode}"]
        raise RuntimeError(f"packed_instructions{law_specs!r}: {lines[-1]}")
    return json.loads(out.stdout.strip().splitlines()[-1])
