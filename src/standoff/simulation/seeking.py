"""Compiled closed loop of cooperative moving-source seeking, thesis chapter 6.

One leader (UAV 0) and n-1 followers seek a source moving at constant velocity v_s
(Assumption 6.2) in a scalar field (``models.fields``). At every RK4 stage (the continuous
closed loop of the thesis's analysis):

1. every UAV reads f at its position (plus measurement noise, drawn once per step and held
   over its four stages);
2. the leader estimates the gradient G by least squares (6.4) from all readings
   (``estimators.gradient``; or takes the true gradient, a test option);
3. the source velocity used by the laws is v_s_hat of the adaptive observer (6.16)/(6.21),
   or 0 (no estimation: the thesis's scenario one), or the true v_s (a test option);
4. the leader steers its relative course to chi_1^d of (6.32) with (6.38) mapped by (6.28);
5. each follower applies (6.42) mapped by (6.41) with the leader's applied heading rate;
6. every heading rate passes the input constraints (2.2) (``constrain_inputs``).

Runs are independent (``prange`` over the leading run axis B); each is seeded inside the
kernel with ``np.random.seed(run_seed[b])``, the run seeds coming from
``numpy.random.SeedSequence(seed).spawn(B)``, so a run's result does not depend on its batch.
A non-finite state stops its run only (``STATUS_NONFINITE``), with time, UAV and state kept.

Array layout (named indices below, never bare numbers): state (B, N, S_COUNT), params
(B, P_COUNT), records (T, B, N, R_COUNT), metrics (B, N, M_COUNT). The run-level states
(source position, observer) sit in the leader's row (the leader runs the estimator); they
stay 0 in the follower rows.
"""

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..control.formation import leader_heading_rate, saturated_follower_heading_rate
from ..control.formation import follower_relative_motion, formation_lyapunov
from ..estimators.gradient import GRADIENT_OK, least_squares_gradient
from ..estimators.source_velocity import observer_rates
from ..guidance.level import desired_relative_course, leader_relative_motion
from ..models.fields import (FIELD_N_PARAMS, field_gradient, field_kind_id, field_value,
                             gaussian_field_params, quadratic_field_params, tanh_field_params)
from ..models.kinematics import constrain_inputs, unicycle_rates
from ..numerics import wrap_to_pi
from .result import STATUS_NONFINITE, STATUS_OK, Signal, SimulationResult
from .rk4 import all_finite, rk4_stage, rk4_update

# --- state components (per UAV row; run-level states in the leader's row 0) ---------------------
S_X = 0          # inertial position x [m]
S_Y = 1          # inertial position y [m]
S_PSI = 2        # heading psi [rad] (integrated unwrapped; wrapped where used)
S_SOURCE_X = 3   # source position x_s [m]            (row 0 only)
S_SOURCE_Y = 4   # source position y_s [m]            (row 0 only)
S_F_HAT = 5      # observer f_hat_1 [fu], (6.16)      (row 0 only)
S_VSX_HAT = 6    # observer v_sx_hat [m/s], (6.21)    (row 0 only)
S_VSY_HAT = 7    # observer v_sy_hat [m/s]            (row 0 only)
S_COUNT = 8
STATE_NAMES = ("x", "y", "heading", "source_x", "source_y", "f_hat", "vsx_hat", "vsy_hat")

# --- parameters, per run ------------------------------------------------------------------------
P_LEADER_AIRSPEED = 0       # v_1 [m/s]
P_FOLLOWER_AIRSPEED = 1     # v_i [m/s]
P_LEADER_COURSE_RATE = 2    # w_1^0 [rad/s]
P_MAX_HEADING_RATE = 3      # w_max [rad/s]
P_SATURATION_SLOPE = 4      # mu [1/rad]
P_RATE_MARGIN = 5           # delta_w [m/s]
P_FORMATION_GAIN = 6        # k_1 [1/m]
P_FORMATION_RADIUS = 7      # r_c [m]
P_DESIRED_LEVEL = 8         # f_d [fu]
P_SOURCE_VX = 9             # v_sx [m/s]
P_SOURCE_VY = 10            # v_sy [m/s]
P_SIGN_GAIN = 11            # k [fu/s] of (6.16)
P_LINEAR_GAIN = 12          # L [1/s] of (6.16)
P_NOISE_STD = 13            # std of the measurement noise on f [fu]
P_VELOCITY_MODE = 14        # VELOCITY_* below
P_GRADIENT_MODE = 15        # GRADIENT_* below
P_FIELD_KIND = 16           # FIELD_* of models.fields
P_FIELD_PARAMS = 17         # first of FIELD_N_PARAMS field parameters
P_COUNT = P_FIELD_PARAMS + FIELD_N_PARAMS

VELOCITY_OFF = 0            # v_s_hat = 0 (scenario one)
VELOCITY_OBSERVER = 1       # v_s_hat from (6.16)/(6.21)
VELOCITY_TRUE = 2           # v_s_hat = v_s (test option)
GRADIENT_LEAST_SQUARES = 0  # G of (6.4)
GRADIENT_TRUE = 1           # G = grad f at the leader (test option)
_VELOCITY_MODES = {"off": VELOCITY_OFF, "observer": VELOCITY_OBSERVER, "true": VELOCITY_TRUE}
_GRADIENT_MODES = {"least_squares": GRADIENT_LEAST_SQUARES, "true": GRADIENT_TRUE}

# --- recorded signals, per UAV (leader-only ones in row 0) ---------------------------------------
R_X, R_Y, R_PSI, R_HEADING_RATE, R_FIELD, R_FIELD_MEASURED = 0, 1, 2, 3, 4, 5
R_RELATIVE_COURSE, R_LEADER_DISTANCE, R_LYAPUNOV = 6, 7, 8
R_F_HAT, R_GX, R_GY, R_TRUE_GX, R_TRUE_GY, R_RCOND = 9, 10, 11, 12, 13, 14
R_VSX_HAT, R_VSY_HAT, R_SOURCE_X, R_SOURCE_Y, R_DESIRED_COURSE = 15, 16, 17, 18, 19
R_GRADIENT_STATUS = 20
R_COUNT = 21

# --- streaming metrics, per UAV row, over every step ----------------------------------------------
M_STEPS = 0                 # steps simulated
M_HALF_STEPS = 1            # steps in the second half
M_LEVEL_SQ = 2              # sum (f_1 - f_d)^2, second half          (row 0)
M_GRADIENT_ERROR = 3        # sum ||G - grad f||, second half          (row 0)
M_GRADIENT_ERROR_MAX = 4    # max ||G - grad f||, second half          (row 0)
M_SOURCE_DISTANCE = 5       # sum ||r_1 - r_s||, second half           (row 0)
M_VELOCITY_ERROR = 6        # sum ||v_s_hat - v_s||, second half       (row 0)
M_ILL_CONDITIONED = 7       # steps with a GRADIENT_* status != OK     (row 0)
M_LATE_STEPS = 8            # steps in the last 20 %
M_RADIUS_SQ = 9             # sum (d_i1 - r_c)^2, last 20 %            (followers)
M_RADIUS_MAX = 10           # max |d_i1 - r_c|, last 20 %              (followers)
M_SATURATED_STEPS = 11      # steps with |u| = w_max
M_COUNT = 12


@nb.njit(cache=True)
def _source_velocity_used(state, p):
    """(v_sx_hat, v_sy_hat) the laws use, by P_VELOCITY_MODE [m/s]."""
    mode = int(p[P_VELOCITY_MODE])
    if mode == VELOCITY_OBSERVER:
        return state[0, S_VSX_HAT], state[0, S_VSY_HAT]
    if mode == VELOCITY_TRUE:
        return p[P_SOURCE_VX], p[P_SOURCE_VY]
    return 0.0, 0.0


@nb.njit(cache=True)
def _closed_loop(state, noise, p, xs, ys, fm, u, sig, out):
    """One evaluation of the closed loop at ``state`` (N, S_COUNT).

    Fills the applied heading rates ``u`` (N,), the signals ``sig`` (N, R_COUNT) and the
    state derivative ``out`` (N, S_COUNT). ``xs, ys, fm`` (N,) are work arrays.
    """
    n = state.shape[0]
    kind = int(p[P_FIELD_KIND])
    fpar = p[P_FIELD_PARAMS:P_FIELD_PARAMS + FIELD_N_PARAMS]
    v1 = p[P_LEADER_AIRSPEED]
    vi = p[P_FOLLOWER_AIRSPEED]
    w_max = p[P_MAX_HEADING_RATE]
    rc = p[P_FORMATION_RADIUS]
    src_x = state[0, S_SOURCE_X]
    src_y = state[0, S_SOURCE_Y]
    # 1. readings
    for i in range(n):
        xs[i] = state[i, S_X]
        ys[i] = state[i, S_Y]
        f_true = field_value(kind, fpar, xs[i] - src_x, ys[i] - src_y)
        fm[i] = f_true + noise[i]
        sig[i, R_FIELD] = f_true
        sig[i, R_FIELD_MEASURED] = fm[i]
    # 2. gradient at the leader
    tgx, tgy = field_gradient(kind, fpar, xs[0] - src_x, ys[0] - src_y)
    if int(p[P_GRADIENT_MODE]) == GRADIENT_TRUE:
        gx, gy, rcond, gstat = tgx, tgy, 1.0, GRADIENT_OK
    else:
        gx, gy, rcond, gstat = least_squares_gradient(xs, ys, fm)
    # 3.-4. leader
    vsx, vsy = _source_velocity_used(state, p)
    psi1 = state[0, S_PSI]
    _, chi1, lam = leader_relative_motion(v1, psi1, vsx, vsy)
    chi1_d = desired_relative_course(gx, gy, fm[0], p[P_DESIRED_LEVEL])
    u1_cmd = leader_heading_rate(chi1, chi1_d, lam, p[P_LEADER_COURSE_RATE],
                                 p[P_SATURATION_SLOPE], w_max)
    _, u1 = constrain_inputs(v1, u1_cmd, v1, v1, w_max)
    u[0] = u1
    # 5. followers
    for i in range(1, n):
        xi1 = xs[i] - xs[0]
        yi1 = ys[i] - ys[0]
        ui_cmd = saturated_follower_heading_rate(xi1, yi1, vi, state[i, S_PSI], v1, psi1, u1, rc,
                                                 p[P_RATE_MARGIN], p[P_FORMATION_GAIN], w_max)
        _, u[i] = constrain_inputs(vi, ui_cmd, vi, vi, w_max)
        _, chi_i = follower_relative_motion(vi, state[i, S_PSI], v1, psi1)
        sig[i, R_RELATIVE_COURSE] = chi_i
        sig[i, R_LEADER_DISTANCE] = math.hypot(xi1, yi1)
        sig[i, R_LYAPUNOV] = formation_lyapunov(xi1, yi1, chi_i, rc)
    # 6. rates
    for i in range(n):
        for c in range(S_COUNT):
            out[i, c] = 0.0
        v = v1 if i == 0 else vi
        out[i, S_X], out[i, S_Y], out[i, S_PSI] = unicycle_rates(v, state[i, S_PSI], u[i], 0.0, 0.0)
    out[0, S_SOURCE_X] = p[P_SOURCE_VX]
    out[0, S_SOURCE_Y] = p[P_SOURCE_VY]
    if int(p[P_VELOCITY_MODE]) == VELOCITY_OBSERVER:
        out[0, S_F_HAT], out[0, S_VSX_HAT], out[0, S_VSY_HAT] = observer_rates(
            v1 * math.cos(psi1), v1 * math.sin(psi1), fm[0], gx, gy, state[0, S_F_HAT],
            state[0, S_VSX_HAT], state[0, S_VSY_HAT], p[P_LINEAR_GAIN], p[P_SIGN_GAIN])
    # signals
    for i in range(n):
        sig[i, R_X] = xs[i]
        sig[i, R_Y] = ys[i]
        sig[i, R_PSI] = wrap_to_pi(state[i, S_PSI])
        sig[i, R_HEADING_RATE] = u[i]
    sig[0, R_RELATIVE_COURSE] = chi1
    sig[0, R_LEADER_DISTANCE] = 0.0
    sig[0, R_LYAPUNOV] = 0.0
    sig[0, R_F_HAT] = state[0, S_F_HAT]
    sig[0, R_GX] = gx
    sig[0, R_GY] = gy
    sig[0, R_TRUE_GX] = tgx
    sig[0, R_TRUE_GY] = tgy
    sig[0, R_RCOND] = rcond
    sig[0, R_GRADIENT_STATUS] = gstat
    sig[0, R_VSX_HAT] = vsx
    sig[0, R_VSY_HAT] = vsy
    sig[0, R_SOURCE_X] = src_x
    sig[0, R_SOURCE_Y] = src_y
    sig[0, R_DESIRED_COURSE] = chi1_d


@nb.njit(cache=True)
def _update_metrics(sig, p, half, late, m):
    """Fold the signals of one step into the streaming metrics ``m`` (N, M_COUNT)."""
    n = sig.shape[0]
    w_max = p[P_MAX_HEADING_RATE]
    for i in range(n):
        m[i, M_STEPS] += 1.0
        if abs(sig[i, R_HEADING_RATE]) >= w_max * (1.0 - 1e-12):
            m[i, M_SATURATED_STEPS] += 1.0
        if half:
            m[i, M_HALF_STEPS] += 1.0
        if late:
            m[i, M_LATE_STEPS] += 1.0
            if i > 0:
                e = sig[i, R_LEADER_DISTANCE] - p[P_FORMATION_RADIUS]
                m[i, M_RADIUS_SQ] += e * e
                m[i, M_RADIUS_MAX] = max(m[i, M_RADIUS_MAX], abs(e))
    if sig[0, R_GRADIENT_STATUS] != GRADIENT_OK:
        m[0, M_ILL_CONDITIONED] += 1.0
    if half:
        e = sig[0, R_FIELD] - p[P_DESIRED_LEVEL]
        m[0, M_LEVEL_SQ] += e * e
        ge = math.hypot(sig[0, R_GX] - sig[0, R_TRUE_GX], sig[0, R_GY] - sig[0, R_TRUE_GY])
        m[0, M_GRADIENT_ERROR] += ge
        m[0, M_GRADIENT_ERROR_MAX] = max(m[0, M_GRADIENT_ERROR_MAX], ge)
        m[0, M_SOURCE_DISTANCE] += math.hypot(sig[0, R_X] - sig[0, R_SOURCE_X],
                                              sig[0, R_Y] - sig[0, R_SOURCE_Y])
        m[0, M_VELOCITY_ERROR] += math.hypot(sig[0, R_VSX_HAT] - p[P_SOURCE_VX],
                                             sig[0, R_VSY_HAT] - p[P_SOURCE_VY])


@nb.njit(cache=True)
def _simulate_run(state, p, seed, dt, n_steps, record_every, rec, m, fail):
    """Integrate one run in place; returns its exit status. ``fail`` = (time, UAV, component)."""
    n = state.shape[0]
    np.random.seed(seed)
    k1 = np.empty_like(state)
    k2 = np.empty_like(state)
    k3 = np.empty_like(state)
    k4 = np.empty_like(state)
    tmp = np.empty_like(state)
    xs = np.empty(n)
    ys = np.empty(n)
    fm = np.empty(n)
    u = np.empty(n)
    noise = np.zeros(n)
    sig = np.empty((n, R_COUNT))
    sig_scratch = np.empty((n, R_COUNT))
    sigma = p[P_NOISE_STD]
    half_start = n_steps // 2
    late_start = int(math.ceil(0.8 * n_steps))
    i_rec = 0
    if not all_finite(state):
        return _report_nonfinite(state, 0.0, fail)
    for step in range(n_steps + 1):
        t = step * dt
        for i in range(n):
            noise[i] = np.random.normal(0.0, sigma) if sigma > 0.0 else 0.0
        _closed_loop(state, noise, p, xs, ys, fm, u, sig, k1)
        if step < n_steps:
            _update_metrics(sig, p, step >= half_start, step >= late_start, m)
        if (record_every > 0 and step % record_every == 0) or (record_every <= 0
                                                                and step == n_steps):
            if i_rec < rec.shape[0]:
                rec[i_rec] = sig
                i_rec += 1
        if step == n_steps:
            break
        rk4_stage(state, k1, 0.5 * dt, tmp)
        _closed_loop(tmp, noise, p, xs, ys, fm, u, sig_scratch, k2)
        rk4_stage(state, k2, 0.5 * dt, tmp)
        _closed_loop(tmp, noise, p, xs, ys, fm, u, sig_scratch, k3)
        rk4_stage(state, k3, dt, tmp)
        _closed_loop(tmp, noise, p, xs, ys, fm, u, sig_scratch, k4)
        rk4_update(state, k1, k2, k3, k4, dt)
        if not all_finite(state):
            return _report_nonfinite(state, t + dt, fail)
    return STATUS_OK


@nb.njit(cache=True)
def _report_nonfinite(state, t, fail):
    """Record (time, UAV, state component) of the first non-finite entry; STATUS_NONFINITE."""
    fail[0] = t
    for i in range(state.shape[0]):
        for c in range(state.shape[1]):
            if not (state[i, c] - state[i, c] == 0.0):
                fail[1] = i
                fail[2] = c
                return STATUS_NONFINITE
    return STATUS_NONFINITE


@nb.njit(cache=True, parallel=True)
def simulate_seeking_batch(state, params, seeds, dt, n_steps, record_every, rec, metrics, status,
                           fail):
    """Integrate B independent runs in parallel, in place.

    state (B, N, S_COUNT) initial -> final (the failing state for a stopped run); params
    (B, P_COUNT); seeds (B,) int64; rec (T, B, N, R_COUNT), NaN-initialised by the caller;
    metrics (B, N, M_COUNT) zeroed; status (B,) int64; fail (B, 3): time [s], UAV, component.
    """
    for b in nb.prange(state.shape[0]):
        status[b] = _simulate_run(state[b], params[b], seeds[b], dt, n_steps, record_every,
                                  rec[:, b], metrics[b], fail[b])


# --- Python side -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class SeekingConfig:
    """Parameters of the chapter-6 closed loop; defaults = Table 6.1, scenario two (r_c = 100 m).

    Thesis symbols in the comments. Validated on construction (ValueError).
    """

    leader_airspeed: float = 8.0              # v_1 [m/s], Table 6.1
    follower_airspeed: float = 20.0           # v_i [m/s] (all followers), > v_1 (§6.3.2)
    leader_course_rate: float = 0.1           # w_1^0 [rad/s] of (6.36)/(6.38)
    max_heading_rate: float = 0.5             # w_max [rad/s], input constraint (2.2)
    saturation_slope: float = 50.0            # mu [1/rad] of (6.38)
    formation_rate_margin: float = 5.0        # delta_w [m/s] of (6.42)
    formation_gain: float = 5.0               # k_1 [1/m] of (6.42)
    formation_radius: float = 100.0           # r_c [m] of (6.42)/(6.46)
    desired_level: float = 600.0              # f_d [fu] of (6.32)
    field: str = "tanh"                       # "tanh" (§6.4) | "gaussian" | "quadratic"
    f_max: float = 800.0                      # peak value f_max [fu]
    alpha: float = 1.0 / 1600.0               # alpha [m^-beta] of the tanh field
    beta: float = 1.0                         # beta [-] of the tanh field
    plume_sigma: float = 400.0                # sigma [m] of the Gaussian plume
    quadratic_hessian: tuple = (-1e-3, 0.0, -1e-3)  # (H_xx, H_xy, H_yy) [fu/m^2], quadratic
    source_initial_position: tuple = (0.0, 0.0)     # r_s(0) [m], §6.4
    source_velocity: tuple = (2.0, 4.0)       # v_s = (v_sx, v_sy) [m/s], Assumption 6.2
    velocity_estimation: str = "observer"     # "off" (v_s_hat = 0) | "observer" | "true" (test)
    gradient_estimation: str = "least_squares"  # "least_squares" (6.4) | "true" (test)
    observer_sign_gain: float = 0.4           # k [fu/s] of (6.16), Table 6.1
    observer_linear_gain: float = 1.0         # L [1/s] of (6.16), see estimators.source_velocity
    observer_initial_velocity: tuple = (0.0, 0.0)   # v_s_hat(0) [m/s]
    measurement_noise_std: float = 0.0        # std of the noise on every reading f [fu]
    dt: float = 0.01                          # RK4 step [s]
    duration: float = 1000.0                  # simulated time [s]

    def __post_init__(self):
        positive = ("leader_airspeed", "follower_airspeed", "leader_course_rate",
                    "max_heading_rate", "saturation_slope", "formation_rate_margin",
                    "formation_gain", "formation_radius", "desired_level", "f_max", "alpha",
                    "beta", "plume_sigma", "dt", "duration")
        for name in positive:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite positive number, got {v!r}")
        for name in ("observer_sign_gain", "observer_linear_gain", "measurement_noise_std"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        if not self.follower_airspeed > self.leader_airspeed:
            raise ValueError("follower_airspeed must exceed leader_airspeed (v_i > v_1, §6.3.2)")
        if math.hypot(*self.source_velocity) >= self.leader_airspeed:
            raise ValueError("||source_velocity|| must be below leader_airspeed (Assumption 6.2)")
        field_kind_id(self.field)
        if self.velocity_estimation not in _VELOCITY_MODES:
            raise ValueError(f"velocity_estimation must be one of {sorted(_VELOCITY_MODES)}")
        if self.gradient_estimation not in _GRADIENT_MODES:
            raise ValueError(f"gradient_estimation must be one of {sorted(_GRADIENT_MODES)}")
        for name in ("quadratic_hessian",):
            if len(getattr(self, name)) != 3:
                raise ValueError(f"{name} must have 3 entries")
        for name in ("source_initial_position", "source_velocity", "observer_initial_velocity"):
            if len(getattr(self, name)) != 2:
                raise ValueError(f"{name} must have 2 entries")

    @property
    def n_steps(self):
        """Number of RK4 steps, round(duration / dt)."""
        return int(round(self.duration / self.dt))

    def field_params(self):
        """(kind id, parameter vector) of the configured field (``models.fields``)."""
        kind = field_kind_id(self.field)
        if self.field == "tanh":
            return kind, tanh_field_params(self.f_max, self.alpha, self.beta)
        if self.field == "gaussian":
            return kind, gaussian_field_params(self.f_max, self.plume_sigma)
        return kind, quadratic_field_params(self.f_max, *self.quadratic_hessian)

    def parameter_row(self):
        """The kernel's parameter vector (P_COUNT,)."""
        p = np.zeros(P_COUNT)
        p[P_LEADER_AIRSPEED] = self.leader_airspeed
        p[P_FOLLOWER_AIRSPEED] = self.follower_airspeed
        p[P_LEADER_COURSE_RATE] = self.leader_course_rate
        p[P_MAX_HEADING_RATE] = self.max_heading_rate
        p[P_SATURATION_SLOPE] = self.saturation_slope
        p[P_RATE_MARGIN] = self.formation_rate_margin
        p[P_FORMATION_GAIN] = self.formation_gain
        p[P_FORMATION_RADIUS] = self.formation_radius
        p[P_DESIRED_LEVEL] = self.desired_level
        p[P_SOURCE_VX], p[P_SOURCE_VY] = self.source_velocity
        p[P_SIGN_GAIN] = self.observer_sign_gain
        p[P_LINEAR_GAIN] = self.observer_linear_gain
        p[P_NOISE_STD] = self.measurement_noise_std
        p[P_VELOCITY_MODE] = _VELOCITY_MODES[self.velocity_estimation]
        p[P_GRADIENT_MODE] = _GRADIENT_MODES[self.gradient_estimation]
        kind, fpar = self.field_params()
        p[P_FIELD_KIND] = kind
        p[P_FIELD_PARAMS:P_FIELD_PARAMS + FIELD_N_PARAMS] = fpar
        return p


def run_seeds(seed, n_runs):
    """Per-run kernel seeds (n_runs,) int64 from ``SeedSequence(seed).spawn(n_runs)``.

    Child b of the spawn depends on (seed, b) only, so run b gets the same seed in any batch.
    """
    return np.array([c.generate_state(1, np.uint32)[0]
                     for c in np.random.SeedSequence(seed).spawn(n_runs)], dtype=np.int64)


def initial_state(config, initial_positions, initial_headings):
    """Kernel state (B, N, S_COUNT) from positions (B, N, 2) or (N, 2) [m], headings (B, N)
    or (N,) [rad]; the observer starts at f_hat = f_1(0) (noise-free) and v_s_hat(0)."""
    pos = np.asarray(initial_positions, dtype=float)
    psi = np.asarray(initial_headings, dtype=float)
    if pos.ndim == 2:
        pos = pos[None]
    if psi.ndim == 1:
        psi = psi[None]
    b = max(pos.shape[0], psi.shape[0])
    pos = np.broadcast_to(pos, (b,) + pos.shape[1:])
    psi = np.broadcast_to(psi, (b, pos.shape[1]))
    if pos.shape[-1] != 2 or pos.shape[1] < 3:
        raise ValueError(f"initial_positions must be (B, N, 2) or (N, 2) with N >= 3 (n >= 3 of"
                         f" §6.2.1), got {np.shape(initial_positions)}")
    n = pos.shape[1]
    state = np.zeros((b, n, S_COUNT))
    state[:, :, S_X] = pos[..., 0]
    state[:, :, S_Y] = pos[..., 1]
    state[:, :, S_PSI] = psi
    sx, sy = config.source_initial_position
    state[:, 0, S_SOURCE_X] = sx
    state[:, 0, S_SOURCE_Y] = sy
    kind, fpar = config.field_params()
    state[:, 0, S_F_HAT] = [field_value(kind, fpar, x - sx, y - sy)
                            for x, y in zip(pos[:, 0, 0], pos[:, 0, 1])]
    state[:, 0, S_VSX_HAT], state[:, 0, S_VSY_HAT] = config.observer_initial_velocity
    return state


def simulate_seeking(config, initial_positions, initial_headings, seed=0, record_every=1):
    """Simulate B runs of cooperative moving-source seeking; returns a ``SimulationResult``.

    Parameters
    ----------
    config : SeekingConfig.
    initial_positions : (B, N, 2) or (N, 2) [m], UAV 0 = leader, N >= 3.
    initial_headings : (B, N) or (N,) [rad].
    seed : int, root of the per-run seeds (``run_seeds``).
    record_every : record every k-th step (k >= 1, the initial state included); 0 = only the
        final state. Metrics are computed over every step regardless.

    Signals (time-major, SI units): ``position`` (T, B, N, 2) [m], ``heading`` (T, B, N) [rad],
    ``heading_rate`` (applied) [rad/s], ``field_value`` (true f) and ``field_measured`` [fu],
    ``relative_course`` (chi_1 w.r.t. v_s_hat for the leader, chi_i of (6.40) for followers)
    [rad]; leader ones (T, B, 1[, 2]): ``field_estimate`` f_hat [fu], ``gradient_estimate`` G and
    ``true_gradient`` [fu/m], ``gradient_error`` ||G - grad f|| [fu/m], ``gradient_rcond`` [-],
    ``source_velocity_estimate`` (the v_s_hat the laws used) [m/s], ``source_position`` [m],
    ``level_error`` f_1 - f_d (true f_1) [fu], ``leader_source_distance`` [m],
    ``desired_relative_course`` chi_1^d [rad]; followers (T, B, N-1): ``leader_follower_distance``
    [m], ``formation_lyapunov`` V of (6.46) [m^2].

    Metrics (over every step; "second half" = t >= duration/2, "late" = last 20 %):
    ``level_error_rms`` (B,) [fu], ``gradient_error_mean`` / ``gradient_error_max`` (B,) [fu/m],
    ``leader_source_distance_mean_m`` (B,), ``velocity_estimate_error_mean`` (B,) [m/s] (second
    half); ``formation_radius_error_m`` (B, N-1) RMS of d_i1 - r_c and
    ``formation_radius_error_max_m`` (B, N-1) (late); ``heading_rate_saturated_fraction``
    (B, N); ``gradient_ill_conditioned_fraction`` (B,).
    """
    if record_every < 0:
        raise ValueError("record_every must be >= 0")
    state = initial_state(config, initial_positions, initial_headings)
    b, n, _ = state.shape
    n_steps = config.n_steps
    params = np.tile(config.parameter_row(), (b, 1))
    seeds = run_seeds(seed, b)
    if record_every > 0:
        rec_steps = np.arange(0, n_steps + 1, record_every)
    else:
        rec_steps = np.array([n_steps])
    rec = np.full((rec_steps.shape[0], b, n, R_COUNT), np.nan)
    metrics = np.zeros((b, n, M_COUNT))
    status = np.zeros(b, dtype=np.int64)
    fail = np.full((b, 3), np.nan)
    simulate_seeking_batch(state, params, seeds, config.dt, n_steps, int(record_every), rec,
                           metrics, status, fail)
    return _assemble(config, rec, rec_steps, metrics, status, fail, state)


def _assemble(config, rec, rec_steps, metrics, status, fail, final_state):
    """Named signals and metrics from the kernel's arrays."""
    lead = slice(0, 1)
    fol = slice(1, None)

    def vec(ix, iy, rows):
        return np.stack([rec[:, :, rows, ix], rec[:, :, rows, iy]], axis=-1)

    grad_err = np.hypot(rec[:, :, lead, R_GX] - rec[:, :, lead, R_TRUE_GX],
                        rec[:, :, lead, R_GY] - rec[:, :, lead, R_TRUE_GY])
    src_dist = np.hypot(rec[:, :, lead, R_X] - rec[:, :, lead, R_SOURCE_X],
                        rec[:, :, lead, R_Y] - rec[:, :, lead, R_SOURCE_Y])
    table = {
        "position": ("m", vec(R_X, R_Y, slice(None)), "UAV inertial position (x east, y north)"),
        "heading": ("rad", rec[..., R_PSI], "heading psi, wrapped to [-pi, pi)"),
        "heading_rate": ("rad/s", rec[..., R_HEADING_RATE], "applied heading rate (after (2.2))"),
        "field_value": ("fu", rec[..., R_FIELD], "true field value at each UAV"),
        "field_measured": ("fu", rec[..., R_FIELD_MEASURED], "reading f_i (with noise)"),
        "relative_course": ("rad", rec[..., R_RELATIVE_COURSE],
                            "chi_1 (6.30) for the leader, chi_i (6.40) for followers"),
        "field_estimate": ("fu", rec[:, :, lead, R_F_HAT], "observer f_hat_1, eq. (6.16)"),
        "gradient_estimate": ("fu/m", vec(R_GX, R_GY, lead), "G at the leader, eq. (6.4)"),
        "true_gradient": ("fu/m", vec(R_TRUE_GX, R_TRUE_GY, lead), "grad f at the leader"),
        "gradient_error": ("fu/m", grad_err, "||G - grad f||, eq. (6.7)"),
        "gradient_rcond": ("-", rec[:, :, lead, R_RCOND], "reciprocal condition of P^T P"),
        "source_velocity_estimate": ("m/s", vec(R_VSX_HAT, R_VSY_HAT, lead),
                                     "v_s_hat used by the laws, eq. (6.21)"),
        "source_position": ("m", vec(R_SOURCE_X, R_SOURCE_Y, lead), "source position r_s"),
        "level_error": ("fu", rec[:, :, lead, R_FIELD] - config.desired_level,
                        "f_1 - f_d, eq. (6.33)"),
        "leader_source_distance": ("m", src_dist, "||r_1 - r_s||"),
        "desired_relative_course": ("rad", rec[:, :, lead, R_DESIRED_COURSE],
                                    "chi_1^d, eq. (6.32)"),
        "leader_follower_distance": ("m", rec[:, :, fol, R_LEADER_DISTANCE], "||r_i - r_1||"),
        "formation_lyapunov": ("m^2", rec[:, :, fol, R_LYAPUNOV], "V of eq. (6.46)"),
    }
    signals = {k: Signal(k, u, v, d) for k, (u, v, d) in table.items()}
    m = metrics
    with np.errstate(invalid="ignore", divide="ignore"):
        half = m[:, 0, M_HALF_STEPS]
        late = m[:, 1:, M_LATE_STEPS]
        out = {
            "level_error_rms": np.sqrt(m[:, 0, M_LEVEL_SQ] / half),
            "gradient_error_mean": m[:, 0, M_GRADIENT_ERROR] / half,
            "gradient_error_max": np.where(half > 0, m[:, 0, M_GRADIENT_ERROR_MAX], np.nan),
            "leader_source_distance_mean_m": m[:, 0, M_SOURCE_DISTANCE] / half,
            "velocity_estimate_error_mean": m[:, 0, M_VELOCITY_ERROR] / half,
            "formation_radius_error_m": np.sqrt(m[:, 1:, M_RADIUS_SQ] / late),
            "formation_radius_error_max_m": np.where(late > 0, m[:, 1:, M_RADIUS_MAX], np.nan),
            "heading_rate_saturated_fraction": m[:, :, M_SATURATED_STEPS] / m[:, :, M_STEPS],
            "gradient_ill_conditioned_fraction": m[:, 0, M_ILL_CONDITIONED] / m[:, 0, M_STEPS],
        }
    failures = []
    for bb in range(status.shape[0]):
        if status[bb] == STATUS_OK:
            failures.append(None)
        else:
            failures.append({"time": float(fail[bb, 0]), "uav": int(fail[bb, 1]),
                             "component": STATE_NAMES[int(fail[bb, 2])],
                             "state": final_state[bb].copy()})
    return SimulationResult(t=rec_steps * config.dt, signals=signals, metrics=out,
                            status=status.copy(), dt=config.dt,
                            duration=config.n_steps * config.dt, failure=failures)
