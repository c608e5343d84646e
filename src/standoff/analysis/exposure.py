"""Minimum-exposure check of thesis §4.3.3: is the single minimum-radius arc time-optimal?

§4.3.3 argues with Pontryagin's principle that, from an entry state on the boundary of the
threat zone r = r_t, the path that leaves the zone soonest is one arc of minimum turning radius
r_m = v0 / w_max, turning away from the target: left (u = +w_max) for -pi/2 < gamma0 < 0 and
right (u = -w_max) for 0 <= gamma0 < pi/2, which is exactly what (4.4) commands inside the
zone (gamma < 0 -> +w_max; gamma >= 0 and r < r_t -> -w_max). This module

* computes the exposure time of that controller path in closed form (``arc_exposure_time``);
* searches numerically over admissible heading-rate profiles for a shorter exposure
  (``min_exposure_search``: bang-bang/coast sequences u in {-w_max, 0, +w_max} with up to
  ``max_switches`` switches, switch times optimised; ``min_exposure_transcription``: a direct
  transcription with piecewise-constant |u| <= w_max on a time grid, solved by SLSQP);
* reports ``exposure_margin`` = searched optimum - arc time; a margin >= -EXPOSURE_TOLERANCE
  means no admissible profile found beats the arc, i.e. the thesis's optimality claim holds.

Frame of the check: target at the origin, the UAV at (r0, 0) with heading psi0 = pi - gamma0,
so that gamma = <theta + pi - psi> = gamma0 (Fig. 4.1); the problem is rotation invariant.
Exposure time [s] is the time with r < r_t until the first exit; after an exit the UAV is in
C2 (|gamma| >= pi/2 at r = r_t), from where (4.4) never re-enters (§4.3.2).

Profile exposure times are computed by exact segment geometry (closed-form circle-circle and
line-circle intersections, exact arc propagation), not by time stepping; their error is
round-off, ~1e-9 s. EXPOSURE_TOLERANCE = 1e-6 s is the tolerance of every comparison.

Symbols: r0 -> ``distance`` [m], gamma0 -> ``threat_angle`` [rad], v0 -> ``airspeed`` [m/s],
w_max -> ``max_heading_rate`` [rad/s], r_t -> ``threat_radius`` [m], r_m [m],
d_c = distance from the target to the centre of the minimum-radius turn circle [m].
"""

import itertools
import math
from dataclasses import dataclass

import numba as nb
import numpy as np
from scipy.optimize import minimize

from ..guidance.adversarial import SET_C3, classify_state, min_turn_radius
from ..numerics import EPSILON, ufunc_twin, wrap_to_pi

#: Tolerance [s] on exposure-time comparisons. The exact-geometry exposure times are
#: accurate to round-off (~1e-9 s, from arccos near +-1); this is well above that.
EXPOSURE_TOLERANCE = 1e-6

_F8_5 = "float64(float64,float64,float64,float64,float64)"


# --------------------------------------------------------------------------------------
# Closed form: the controller's path
# --------------------------------------------------------------------------------------

@nb.njit(cache=True, error_model="numpy")
def arc_turn_direction(threat_angle_):
    """Direction of the minimum-radius turn away from the target, as (4.4) commands it [-].

    +1.0 (left, u = +w_max) for -pi <= gamma < 0, -1.0 (right, u = -w_max) for
    0 <= gamma < pi; gamma = pi is treated as -pi. gamma = 0 (flying straight at the target)
    turns right, the thesis's choice "to achieve circular target tracking" (§4.3.3).
    """
    if threat_angle_ < 0.0 or threat_angle_ >= math.pi:
        return 1.0
    return -1.0


@nb.njit(cache=True, error_model="numpy")
def turn_center_distance(distance, threat_angle_, min_turn_radius_):
    """Distance d_c from the target to the centre of the turn away from it [m].

    The away-turn centre lies r_m from the UAV at pi/2 + |gamma| from the line of sight, so by
    the law of cosines d_c^2 = r^2 + r_m^2 + 2 r r_m sin|gamma| >= r_m^2 (the target is never
    inside the away-turn circle). ``distance`` r [m], ``threat_angle_`` gamma [rad].
    """
    r, r_m = distance, min_turn_radius_
    return math.sqrt(r * r + r_m * r_m + 2.0 * r * r_m * math.sin(abs(threat_angle_)))


@nb.njit(cache=True, error_model="numpy")
def _clipped_acos(c):
    return math.acos(min(max(c, -1.0), 1.0))


@nb.njit(cache=True, error_model="numpy")
def arc_exposure_time(distance, threat_angle_, airspeed, max_heading_rate, threat_radius):
    """Exposure time [s] of the path (4.4) flies from the state (r0, gamma0), closed form.

    Safe states (C1, C2 of Definition 4.2): 0, the result of §4.3.2. Exposure states (C3):
    (4.4) turns away from the target at w_max (``arc_turn_direction``) and keeps turning,
    because gamma moves monotonically away from 0 while it does (gamma' = v0 sin(gamma) / r
    -/+ w_max), until the UAV either leaves the zone or points straight away from the target
    (|gamma| = pi), where (4.4) slides along the radial line (equivalent control u = 0).

    Geometry on the away-turn circle (radius r_m, centre at d_c, ``turn_center_distance``),
    with angles at the centre measured from the point closest to the target, positive in the
    direction of flight:
      * in-zone arc |sigma| < mu, cos mu = (d_c^2 + r_m^2 - r_t^2) / (2 r_m d_c);
      * start sigma0 = -rho (approaching, cos gamma0 > 0) or +rho (receding),
        cos rho = (d_c^2 + r_m^2 - r0^2) / (2 r_m d_c);
      * radial-out point sigma = nu, cos nu = r_m / d_c, at distance
        r_rad = (r0^2 + 2 r0 r_m sin|gamma0|)^(1/2).
    If r_rad >= r_t the UAV exits on the arc: T = (mu - max(sigma0, -mu)) / w_max
    (for an entry on the boundary r0 = r_t this is the thesis's single arc, T = 2 mu / w_max,
    i.e. T = (2 / w_max) arctan2(r_t cos gamma0, r_m + r_t sin|gamma0|)). Otherwise (deep
    inside, only possible when r0 < r_t) it turns to the radial line and flies straight out:
    T = (nu - sigma0) / w_max + (r_t - r_rad) / v0.
    From an outside C3 state (r_t < r0 <= r_s) it is the in-zone part 2 mu / w_max of the arc,
    assuming (4.4) turns away on the approach, as §4.3.2 shows
    (psi - psi_d = pi - gamma - phi > 0).

    Singular points: r0 = 0 gives r_t / v0 (any heading points away from the target);
    gamma0 = +-pi gives nu = rho (already radial). Arccos arguments are clipped to [-1, 1].
    ``distance`` r0 >= 0 [m], ``threat_angle_`` gamma0 in [-pi, pi] [rad], ``airspeed`` v0
    [m/s], ``max_heading_rate`` w_max > 0 [rad/s], ``threat_radius`` r_t > 0 [m].
    """
    r0, r_t, v0 = distance, threat_radius, airspeed
    w_max = max(max_heading_rate, EPSILON)
    r_m = min_turn_radius(v0, w_max)
    if classify_state(r0, threat_angle_, r_t, r_m) != SET_C3:
        return 0.0
    sin_g = math.sin(abs(threat_angle_))
    d_c = turn_center_distance(r0, threat_angle_, r_m)
    two_rm_dc = max(2.0 * r_m * d_c, EPSILON)
    mu = _clipped_acos((d_c * d_c + r_m * r_m - r_t * r_t) / two_rm_dc)
    rho = _clipped_acos((d_c * d_c + r_m * r_m - r0 * r0) / two_rm_dc)
    sigma0 = -rho if math.cos(threat_angle_) > 0.0 else rho
    r_rad = math.sqrt(r0 * r0 + 2.0 * r0 * r_m * sin_g)
    if r_rad >= r_t:
        return max(mu - max(sigma0, -mu), 0.0) / w_max
    nu = _clipped_acos(r_m / max(d_c, EPSILON))
    return max(nu - sigma0, 0.0) / w_max + (r_t - r_rad) / v0


arc_exposure_time_u = ufunc_twin(arc_exposure_time, _F8_5)


# --------------------------------------------------------------------------------------
# Exact geometry of piecewise-constant heading-rate profiles
# --------------------------------------------------------------------------------------

@nb.njit(cache=True, error_model="numpy")
def _sinc(z):
    if abs(z) < 1e-8:
        return 1.0 - z * z / 6.0
    return math.sin(z) / z


@nb.njit(cache=True, error_model="numpy")
def _propagate(x, y, psi, u, v0, tau):
    """Exact solution of (2.1) with constant u over tau >= 0 (chord form, any u incl. 0)."""
    d = u * tau
    chord = v0 * tau * _sinc(0.5 * d)
    mid = psi + 0.5 * d
    return x + chord * math.cos(mid), y + chord * math.sin(mid), psi + d


@nb.njit(cache=True, error_model="numpy")
def _segment_exit_time(x, y, psi, u, v0, r_t):
    """Time [s] until constant-u flight from (x, y, psi), inside the zone, first reaches r = r_t.

    Straight (u = 0): root of |p + v0 t h| = r_t. Arc (radius R = v0 / |u|): in-zone arc
    |sigma| < mu around the point closest to the target; inf if the whole circle is inside.
    A state that round-off put just outside and leaving returns 0.
    """
    if u == 0.0:
        b = x * math.cos(psi) + y * math.sin(psi)
        c = x * x + y * y - r_t * r_t
        disc = b * b - c
        if disc < 0.0:
            return 0.0
        return max(-b + math.sqrt(disc), 0.0) / v0
    s = 1.0 if u > 0.0 else -1.0
    rr = v0 / abs(u)
    cx = x - s * rr * math.sin(psi)
    cy = y + s * rr * math.cos(psi)
    d_c = math.hypot(cx, cy)
    if d_c + rr <= r_t:
        return np.inf
    cos_mu = (d_c * d_c + rr * rr - r_t * r_t) / max(2.0 * rr * d_c, EPSILON)
    if cos_mu >= 1.0:
        return 0.0
    mu = math.acos(max(cos_mu, -1.0))
    a0 = math.atan2(y - cy, x - cx)
    a_close = math.atan2(-cy, -cx)
    sigma0 = s * wrap_to_pi(a0 - a_close)
    if sigma0 > mu:
        return 0.0
    return (mu - sigma0) / abs(u)


@nb.njit(cache=True, error_model="numpy")
def _profile_exit_time(x, y, psi, rates, durations, v0, r_t):
    """First-exit time [s] of the profile: segment i flies rates[i] for durations[i] (negative
    durations count as 0); the last segment has no duration and flies until the exit."""
    t = 0.0
    n = rates.shape[0]
    for i in range(n):
        te = _segment_exit_time(x, y, psi, rates[i], v0, r_t)
        if i == n - 1:
            return t + te
        tau = max(durations[i], 0.0)
        if te <= tau:
            return t + te
        x, y, psi = _propagate(x, y, psi, rates[i], v0, tau)
        t += tau
    return np.inf


@nb.njit(cache=True, error_model="numpy")
def _profile_exit_times(x, y, psi, rates, durations_batch, v0, r_t):
    out = np.empty(durations_batch.shape[0])
    for j in range(durations_batch.shape[0]):
        out[j] = _profile_exit_time(x, y, psi, rates, durations_batch[j], v0, r_t)
    return out


@nb.njit(cache=True, error_model="numpy")
def _grid_exit_time(x, y, psi, rates, dt, v0, r_t, substeps):
    """First-exit time [s] of a piecewise-constant profile on a uniform grid (interval dt),
    any |u|: exact propagation, sign change of r^2 - r_t^2 sampled ``substeps`` times per
    interval and located by bisection to ~1e-13 s; after the grid the last rate is held.
    A start on the boundary counts as an entry: an exit is a crossing after a sample inside."""
    h = dt / substeps
    t = 0.0
    r2t = r_t * r_t
    inside = x * x + y * y < r2t   # an entry on the boundary counts once it is inside
    for i in range(rates.shape[0]):
        u = rates[i]
        for _ in range(substeps):
            xn, yn, pn = _propagate(x, y, psi, u, v0, h)
            if not inside:
                inside = xn * xn + yn * yn < r2t
            elif xn * xn + yn * yn >= r2t:
                lo, hi = 0.0, h
                for _k in range(60):
                    mid = 0.5 * (lo + hi)
                    xm, ym, _pm = _propagate(x, y, psi, u, v0, mid)
                    if xm * xm + ym * ym >= r2t:
                        hi = mid
                    else:
                        lo = mid
                return t + hi
            x, y, psi = xn, yn, pn
            t += h
    return t + _segment_exit_time(x, y, psi, rates[rates.shape[0] - 1], v0, r_t)


@nb.njit(cache=True, error_model="numpy")
def _grid_node_r2(x, y, psi, rates, dt, v0):
    """r^2 [m^2] at the N grid nodes of a piecewise-constant profile (exact propagation)."""
    out = np.empty(rates.shape[0])
    for i in range(rates.shape[0]):
        x, y, psi = _propagate(x, y, psi, rates[i], v0, dt)
        out[i] = x * x + y * y
    return out


@nb.njit(cache=True, error_model="numpy")
def _dsinc(z):
    if abs(z) < 1e-4:
        return -z / 3.0 + z * z * z / 30.0
    return (z * math.cos(z) - math.sin(z)) / (z * z)


@nb.njit(cache=True, error_model="numpy")
def _grid_node_r2_jacobian(x, y, psi, rates, dt, v0):
    """d(r^2 at node i) / d(dt, u_1 .. u_N): (N, N + 1) [m^2/s, m^2 s], exact derivative of
    the chord-form propagation p_k = p_{k-1} + v0 dt sinc(u_k dt / 2) e(psi_{k-1} + u_k dt / 2)."""
    n = rates.shape[0]
    jac = np.zeros((n, n + 1))
    dpx = np.zeros(n + 1)          # d p / d(dt, u_1..u_N) of the current node
    dpy = np.zeros(n + 1)
    dpsi = np.zeros(n + 1)         # d psi_{k-1} / d(...)
    for k in range(n):
        u = rates[k]
        z = 0.5 * u * dt
        c = v0 * dt * _sinc(z)
        m = psi + z
        cm, sm = math.cos(m), math.sin(m)
        # d m / d(.) = d psi_{k-1} / d(.) + d z / d(.);  d z / d dt = u / 2, d z / d u_k = dt / 2
        # d c / d dt = v0 sinc(z) + v0 dt sinc'(z) u / 2;  d c / d u_k = v0 dt sinc'(z) dt / 2
        for j in range(n + 1):
            dm = dpsi[j]
            dc = 0.0
            if j == 0:
                dm += 0.5 * u
                dc = v0 * _sinc(z) + v0 * dt * _dsinc(z) * 0.5 * u
            elif j == k + 1:
                dm += 0.5 * dt
                dc = v0 * dt * _dsinc(z) * 0.5 * dt
            dpx[j] += dc * cm - c * sm * dm
            dpy[j] += dc * sm + c * cm * dm
        x += c * cm
        y += c * sm
        dpsi[0] += u                # psi_k = psi_{k-1} + u_k dt
        dpsi[k + 1] += dt
        psi += 2.0 * z
        for j in range(n + 1):
            jac[k, j] = 2.0 * (x * dpx[j] + y * dpy[j])
    return jac


# --------------------------------------------------------------------------------------
# Named results
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ExposureProfile:
    """A heading-rate profile from the entry state and its exposure time.

    ``heading_rates`` [rad/s], one per segment, each |u| <= w_max; ``durations`` [s], one per
    segment (the last one ends at the exit); ``exposure_time`` [s] = sum(durations);
    ``method``: "search" or "transcription".
    """

    heading_rates: tuple
    durations: tuple
    exposure_time: float
    method: str

    @property
    def switch_times(self):
        """Times [s] at which the heading rate switches."""
        return tuple(float(t) for t in np.cumsum(self.durations[:-1]))


@dataclass(frozen=True)
class ExposureSearch:
    """Result of ``min_exposure_search``.

    ``best``: the shortest-exposure profile found; ``arc_exposure_time`` [s]: the closed
    form for (4.4); ``margin`` [s] = best.exposure_time - arc_exposure_time (>= -tolerance:
    the arc is not beaten); ``n_evaluations``: profile evaluations spent.
    """

    best: ExposureProfile
    arc_exposure_time: float
    margin: float
    n_evaluations: int

    @property
    def arc_is_optimal(self):
        """True if no profile found beats the arc by more than EXPOSURE_TOLERANCE."""
        return self.margin >= -EXPOSURE_TOLERANCE


# --------------------------------------------------------------------------------------
# Searches
# --------------------------------------------------------------------------------------

def _entry_state(distance, threat_angle_, threat_radius):
    r0, g0 = float(distance), float(threat_angle_)
    if not (math.isfinite(r0) and 0.0 <= r0 <= threat_radius):
        raise ValueError(f"entry distance must be in [0, threat_radius], got {distance!r}")
    if not (math.isfinite(g0) and -math.pi <= g0 <= math.pi):
        raise ValueError(f"threat angle must be in [-pi, pi], got {threat_angle_!r}")
    return r0, 0.0, math.pi - g0


def _bang_coast_sequences(max_switches):
    """All sequences over {-1, 0, +1} of length 1 .. max_switches + 1, no repeated neighbour."""
    seqs = []
    for k in range(1, max_switches + 2):
        for seq in itertools.product((-1.0, 0.0, 1.0), repeat=k):
            if all(seq[i] != seq[i + 1] for i in range(k - 1)):
                seqs.append(seq)
    return seqs


def _make_profile(rates, durations, exposure_time, method):
    """The segments actually flown up to the exit: durations are cut at ``exposure_time`` (the
    last segment ends at the exit), zero-length segments dropped, equal neighbours merged."""
    t_end = float(exposure_time)
    segs, t = [], 0.0
    for i, u in enumerate(rates):
        d = max(float(durations[i]), 0.0) if i < len(rates) - 1 else np.inf
        d = min(d, t_end - t)
        if d > 1e-12:
            segs.append((float(u), d))
        t += d
        if t >= t_end:
            break
    r_out, d_out = [], []
    for u, d in segs or [(float(rates[0]), 0.0)]:
        if r_out and r_out[-1] == u:
            d_out[-1] += d
        else:
            r_out.append(u)
            d_out.append(d)
    return ExposureProfile(tuple(r_out), tuple(d_out), t_end, method)


def _rng(seed):
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def min_exposure_search(distance, threat_angle_, airspeed, max_heading_rate, threat_radius,
                        max_switches=3, n_samples=400, n_refine=6, n_restarts=2, seed=0):
    """Numerical search for the shortest exposure over bang-bang/coast profiles.

    Admissible profiles: u(t) in {-w_max, 0, +w_max} with at most ``max_switches`` switches
    (for max_switches = 3: 45 sign sequences), from the entry state (r0, gamma0) on or inside
    the threat zone (0 <= r0 <= r_t). For each sequence of k segments the k - 1 switching
    durations are sampled (``n_samples`` uniform draws in [0, T_inc], T_inc the best of the
    three constant profiles, beyond which no duration can help); the ``n_refine`` sequences
    with the best samples are then refined by bounded Nelder-Mead from their ``n_restarts``
    best samples (xatol 1e-10 s, fatol 1e-12 s). Exposure of a profile: exact geometry
    (module docstring). ``seed``: int or numpy Generator (the draws).
    Units: r0 [m], gamma0 [rad], v0 [m/s], w_max [rad/s], r_t [m]. Returns ``ExposureSearch``.
    """
    v0, w_max, r_t = float(airspeed), float(max_heading_rate), float(threat_radius)
    x0, y0, psi0 = _entry_state(distance, threat_angle_, r_t)
    rng = _rng(seed)
    arc = float(arc_exposure_time(float(distance), float(threat_angle_), v0, w_max, r_t))
    seqs = _bang_coast_sequences(int(max_switches))
    no_durations = np.empty(0)
    n_eval = 0

    best_t, best_rates, best_durs = np.inf, None, None
    for seq in seqs:
        if len(seq) == 1:
            rates = np.array(seq) * w_max
            t = _profile_exit_time(x0, y0, psi0, rates, no_durations, v0, r_t)
            n_eval += 1
            if t < best_t:
                best_t, best_rates, best_durs = t, rates, no_durations
    t_inc = best_t

    candidates = []   # (best sampled value, seq index, starting points)
    for i, seq in enumerate(seqs):
        k = len(seq)
        if k == 1:
            continue
        rates = np.array(seq) * w_max
        samples = rng.uniform(0.0, t_inc, size=(n_samples, k - 1))
        vals = _profile_exit_times(x0, y0, psi0, rates, samples, v0, r_t)
        n_eval += n_samples
        order = np.argsort(vals)[:n_restarts]
        candidates.append((vals[order[0]], i, samples[order]))
        if vals[order[0]] < best_t:
            best_t, best_rates, best_durs = vals[order[0]], rates, samples[order[0]]
    candidates.sort(key=lambda c: c[0])

    for _val, i, starts in candidates[:n_refine]:
        rates = np.array(seqs[i]) * w_max
        k = len(rates)

        def objective(d, rates=rates):
            return _profile_exit_time(x0, y0, psi0, rates, d, v0, r_t)

        for start in starts:
            res = minimize(objective, start, method="Nelder-Mead",
                           bounds=[(0.0, t_inc)] * (k - 1),
                           options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 400 * k})
            n_eval += int(res.nfev)
            if res.fun < best_t:
                best_t, best_rates, best_durs = float(res.fun), rates, np.clip(res.x, 0.0, None)

    best = _make_profile(best_rates, best_durs, float(best_t), "search")
    return ExposureSearch(best=best, arc_exposure_time=arc, margin=float(best_t) - arc,
                          n_evaluations=n_eval)


def min_exposure_transcription(distance, threat_angle_, airspeed, max_heading_rate,
                               threat_radius, n_intervals=12, n_starts=3, seed=0):
    """Direct transcription: min T over piecewise-constant u on n_intervals equal steps of T.

    Decision variables (T, u_1 .. u_N), |u_i| <= w_max, T >= 0; constraints: terminal
    r(T) >= r_t ((4.9)) and the path constraint r <= r_t - 1e-6 r_t at the inner nodes (the
    thesis's x^2 + y^2 <= r_t^2, tightened by a depth that excludes the degenerate T = 0 of an
    entry on the boundary); exact propagation of (2.1) over each step, with its exact
    Jacobian; SLSQP (ftol 1e-10, at most 150 iterations) from ``n_starts`` starts (u = 0;
    u = the away turn; random u, drawn from ``seed``). Each solution is then re-evaluated as a
    profile by its true first exit (``_grid_exit_time``, bisection to ~1e-13 s), so the returned
    exposure is that of an admissible profile. A cross-check of ``min_exposure_search`` that
    does not presuppose bang-bang structure. Units as ``min_exposure_search``.
    Returns the best ``ExposureProfile`` (method "transcription").

    Cost: the default 12 intervals keep SLSQP's LAPACK calls below OpenBLAS's threading
    threshold; from ~16 intervals OpenBLAS threads them, which on a loaded machine is ~100x
    slower (run with OPENBLAS_NUM_THREADS=1 for finer grids). A grid of 12 costs <= 0.3 ms of
    exposure over the exact optimum where the optimum has a switch (Table 4.1 values).
    """
    v0, w_max, r_t = float(airspeed), float(max_heading_rate), float(threat_radius)
    x0, y0, psi0 = _entry_state(distance, threat_angle_, r_t)
    rng = _rng(seed)
    n = int(n_intervals)

    depth = 1e-6 * r_t
    inner2 = (r_t - depth) ** 2

    def constraints(z):
        """>= 0: nodes 1..N-1 at least ``depth`` inside (path constraint of §4.3.3, tightened
        so that the degenerate T = 0 is infeasible), node N outside (exit, (4.9))."""
        r2 = _grid_node_r2(x0, y0, psi0, z[1:] * w_max, z[0] / n, v0)
        out = inner2 - r2
        out[-1] = r2[-1] - r_t * r_t
        return out

    scale = np.concatenate(([1.0 / n], np.full(n, w_max)))    # d(dt, u) / d(T, units)

    def constraints_jacobian(z):
        jac = _grid_node_r2_jacobian(x0, y0, psi0, z[1:] * w_max, z[0] / n, v0) * scale
        jac[:-1] *= -1.0
        return jac

    t_straight = _segment_exit_time(x0, y0, psi0, 0.0, v0, r_t)
    away = float(arc_turn_direction(float(threat_angle_)))
    t_away = _segment_exit_time(x0, y0, psi0, away * w_max, v0, r_t)
    starts = [(np.zeros(n), t_straight),
              (np.full(n, away), t_away if np.isfinite(t_away) else t_straight)]
    starts += [(rng.uniform(-1.0, 1.0, n), t_straight) for _ in range(max(n_starts - 2, 0))]
    best = None
    for units, t0 in starts[:max(n_starts, 1)]:
        z0 = np.concatenate(([t0], units))
        res = minimize(lambda z: z[0], z0, method="SLSQP",
                       jac=lambda z: np.eye(1, n + 1, 0).ravel(),
                       bounds=[(0.0, 4.0 * math.pi / w_max + 2.0 * r_t / v0)] + [(-1.0, 1.0)] * n,
                       constraints=[{"type": "ineq", "fun": constraints,
                                     "jac": constraints_jacobian}],
                       options={"ftol": 1e-10, "maxiter": 150})
        z = np.clip(res.x, [0.0] + [-1.0] * n, [np.inf] + [1.0] * n)
        rates = z[1:] * w_max
        t_exit = _grid_exit_time(x0, y0, psi0, rates, z[0] / n, v0, r_t, 64)
        if best is None or t_exit < best[0]:
            best = (t_exit, rates, z[0] / n)
    t_exit, rates, dt = best
    n_used = min(int(t_exit // dt) + 1, n) if dt > 0.0 else 1
    profile = _make_profile(tuple(rates[:n_used]), [dt] * (n_used - 1), t_exit, "transcription")
    return profile


def exposure_margin(distance, threat_angle_, airspeed, max_heading_rate, threat_radius,
                    **search_options):
    """Searched minimum exposure minus the closed-form arc exposure [s] (§4.3.3 check).

    >= -EXPOSURE_TOLERANCE: no admissible bang-bang/coast profile beats the controller's
    minimum-radius arc, as §4.3.3 claims. ``search_options`` go to ``min_exposure_search``.
    """
    return min_exposure_search(distance, threat_angle_, airspeed, max_heading_rate,
                               threat_radius, **search_options).margin
