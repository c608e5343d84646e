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
5. each follower applies (6.42) mapped by (6.41) with the leader's applied heading rate, at
   v_i or, with ``formation_spacing_margin`` > 0 (ours), at the airspeed (5.9) that spaces the
   followers evenly in temporal phase (``control.formation.formation_spacing_airspeed``; the
   first active follower in index order flies v_i, each next one follows the one before it,
   tau_d = 2 pi / number of followers);
6. every heading rate passes the input constraints (2.2) (``constrain_inputs``).

Runs are independent (shared out over threads, simulation/threads.py); each is seeded inside
the kernel with ``np.random.seed(run_seed[b])``, the run seeds coming from
``numpy.random.SeedSequence(seed).spawn(B)``, so a run's result does not depend on its batch.
A non-finite state stops its run only (``STATUS_NONFINITE``), with time, UAV and state kept.

Array layout (named indices below, never bare numbers): state (B, N, S_COUNT), params
(B, P_COUNT), records (T, B, N, R_COUNT), metrics (B, N, M_COUNT). The run-level states
(source position, observer) sit in row 0 (the leader runs the estimator); they stay 0 in the
follower rows. They stay in row 0 after a leader loss: row 0 is their storage, the acting
leader (``R_LEADER_INDEX``) is the one that drives them.

Leader loss (``SeekingFaults.leader_loss``, reliability; the weakness §7.2 names). From the
first step whose start time t satisfies t >= t_loss (the switch is held over the whole RK4
step, like the noise):

* UAV 0 is frozen (zero rates: it keeps its last position and heading) and excluded from the
  gradient (6.4) and the formation;
* the successor, UAV 1 (the first follower: a succession order fixed before the flight, so no
  UAV has to agree on anything at the failure; all followers orbit the old leader at ~r_c, so
  "nearest to the old leader" would pick an essentially arbitrary one), becomes the leader: it
  flies v_1 (airspeeds are constant in this model, so the change is a step) and the same
  leader laws (6.28)-(6.38), with G from the n - 1 remaining readings, itself first (n >= 4
  UAVs are needed so that n - 1 >= 3, §6.2.1);
* the observer's v_s_hat carries over (it estimates the source's velocity, which is the same
  whoever measures it), while f_hat is re-initialised to the successor's measured reading,
  the rule of the start (docs/ch6.md item 9): f_hat estimates f *at the leader*, which jumps by
  ~||grad f|| r_c ~ 47 fu at the hand-over, and (6.21) would turn that jump into a
  v_s_hat' = -Delta f G of ~20 m/s^2 for the ~1 s the L term takes to absorb it;
* the other followers apply (6.42)/(6.41) around the new leader (spaced: a chain one shorter,
  tau_d = 2 pi / (n - 2)).

The same law functions run before and after the switch (they take the acting leader's
values); before t_loss the run is bit-identical to the fault-free one (tested).
"""

import math

import numba as nb
import numpy as np

from ..control.formation import (follower_law, follower_relative_velocity, formation_lyapunov,
                                 formation_temporal_phase, leader_heading_rate, spacing_airspeed)
from ..estimators.gradient import GRADIENT_OK, least_squares_gradient
from ..estimators.source_velocity import observer_rates, velocity_error_bound
from ..guidance.level import desired_relative_course, level_error_bound
from ..guidance.temporal_phase import temporal_phase_table
from ..models.fields import (FIELD_N_PARAMS, field_gradient, field_kind_id, field_value,
                             gaussian_field_params, quadratic_field_params, tanh_field_params)
from ..models.kinematics import constrain_inputs, relative_velocity_and_gain, unicycle_velocity
from ..numerics import wrap_to_pi
from .config import LeaderLoss, SeekingFaults, SeekingParams, TimeGrid  # noqa: F401  (faults re-exported)
from .result import (STATUS_NONFINITE, STATUS_OK, Signal, SimulationResult, failure_records,
                     late_start)
from .rk4 import all_finite, report_nonfinite, rk4_stage, rk4_update, run_seeds  # noqa: F401
from .threads import over_threads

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
P_LEADER_LOSS_TIME = P_FIELD_PARAMS + FIELD_N_PARAMS  # t_loss [s] of the leader loss; < 0: none
P_SUCCESSOR = P_LEADER_LOSS_TIME + 1  # index of the UAV that takes over as leader
P_SPACING_MARGIN = P_SUCCESSOR + 1   # Delta v [m/s] of the follower spacing (ours); 0: off
P_COUNT = P_SPACING_MARGIN + 1

#: The UAV that takes over after a leader loss: the first follower (module docstring).
SUCCESSOR = 1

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
R_AIRSPEED, R_ROLE = 21, 22                      # per UAV: airspeed [m/s] (0: frozen), ROLE_*
R_LEADER_INDEX, R_LEADER_FIELD = 23, 24          # row 0: acting leader, true f at it [fu]
R_LEADER_X, R_LEADER_Y, R_LEADER_PSI = 25, 26, 27  # row 0: acting leader's position, heading
R_LEADER_RELATIVE_SPEED = 28                     # row 0: v_1r of (6.29) w.r.t. v_s_hat [m/s]
R_SEPARATION_ERROR = 29                          # spaced followers: Delta tau_i [rad], else NaN
R_COUNT = 30

ROLE_LEADER, ROLE_FOLLOWER, ROLE_LOST = 0, 1, 2

# --- streaming metrics, per UAV row, over every step ----------------------------------------------
M_STEPS = 0                 # steps simulated
M_HALF_STEPS = 1            # steps in the second half
M_LEVEL_SQ = 2              # sum (f_1 - f_d)^2, second half (f_1 at the acting leader, row 0)
M_GRADIENT_ERROR = 3        # sum ||G - grad f||, second half          (row 0)
M_GRADIENT_ERROR_MAX = 4    # max ||G - grad f||, second half          (row 0)
M_SOURCE_DISTANCE = 5       # sum ||r_1 - r_s||, second half           (row 0)
M_VELOCITY_ERROR = 6        # sum ||v_s_hat - v_s||, second half       (row 0)
M_ILL_CONDITIONED = 7       # steps with a GRADIENT_* status != OK     (row 0)
M_LATE_STEPS = 8            # steps in the last 20 % (rows > 0: those flown as a follower)
M_RADIUS_SQ = 9             # sum (d_i1 - r_c)^2, last 20 %            (followers)
M_RADIUS_MAX = 10           # max |d_i1 - r_c|, last 20 %              (followers)
M_SATURATED_STEPS = 11      # steps with |u| = w_max
M_PRE_FAULT_STEPS = 12      # steps with t in [t_loss / 2, t_loss)                (row 0)
M_PRE_FAULT_LEVEL_SQ = 13   # sum (f_1 - f_d)^2 over those steps                  (row 0)
M_LATE_LEVEL_SQ = 14        # sum (f_1 - f_d)^2, last 20 %                        (row 0)
M_LEVEL_INSIDE = 15         # 2nd-half steps with |f_1 - f_d| <= region after (6.35) (row 0)
M_VELOCITY_INSIDE = 16      # 2nd-half steps with ||Dv_s|| <= (6.27) read pointwise   (row 0)
M_VELOCITY_ERROR_MAX = 17   # max ||v_s_hat - v_s||, second half                  (row 0)
M_GRADIENT_NORM_MIN = 18    # min ||G||, second half (valid once M_HALF_STEPS > 0) (row 0)
M_SEPARATION_MAX = 19       # max |Delta tau_i|, last 20 % (spaced followers; else 0)
M_COUNT = 20

#: Rows of the (W_COUNT, N) work array of a run: the per-UAV vectors of ``_closed_loop``.
(W_XS, W_YS, W_FM, W_LX, W_LY, W_LF, W_U, W_VA, W_NOISE, W_COS, W_SIN, W_CHI, W_PHASE,
 W_DIST) = range(14)
W_COUNT = 14
#: Planes of the (K_COUNT, N, S_COUNT) stage array: the RK4 slopes and the stage state.
K_1, K_2, K_3, K_4, K_TMP = range(5)
K_COUNT = 5


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _source_velocity_used(state, p):
    """(v_sx_hat, v_sy_hat) the laws use, by P_VELOCITY_MODE [m/s]."""
    mode = int(p[P_VELOCITY_MODE])
    if mode == VELOCITY_OBSERVER:
        return state[0, S_VSX_HAT], state[0, S_VSY_HAT]
    if mode == VELOCITY_TRUE:
        return p[P_SOURCE_VX], p[P_SOURCE_VY]
    return 0.0, 0.0


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _acting_leader(p, t):
    """Index of the UAV that leads at step start time t [s]: 0, or the successor once the
    leader is lost (t >= t_loss)."""
    if p[P_LEADER_LOSS_TIME] >= 0.0 and t >= p[P_LEADER_LOSS_TIME]:
        return int(p[P_SUCCESSOR])
    return 0


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _is_lost(leader, i):
    """True for UAV i frozen by the leader loss (the old leader 0, once another UAV leads)."""
    return i == 0 and leader != 0


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _closed_loop(state, p, table, leader, work, signals, sig, out):
    """One evaluation of the closed loop at ``state`` (N, S_COUNT) with UAV ``leader`` leading.

    Fills the applied heading rates ``u`` and airspeeds ``va`` (rows of ``work``, the
    (W_COUNT, N) arrays of ``workspace``), the state derivative ``out`` (N, S_COUNT) and, with
    ``signals`` (a step's first stage), the signals ``sig`` (N, R_COUNT); the other stages skip
    what only a signal reads (the true gradient, unless the laws take it; ||r_i1|| and V of the
    followers; the wrapped headings). ``work`` also holds the step's measurement noise, cos psi_i
    and sin psi_i (once a stage, for the laws and the rates), chi_i of (6.40) and, with the
    spacing, each follower's temporal phase and distance to the leader; ``lx, ly, lf``: the
    active UAVs' positions and readings, the leader first, for (6.4). ``table``: the followers'
    temporal-phase table (``spacing_table``). Inlined in the step loop (``forceinline``): as a
    call, from Numba's cache, it ran a ch6.s2 run at 1.7x the time.
    """
    n = state.shape[0]
    xs, ys, fm, lx, ly, lf = work[W_XS], work[W_YS], work[W_FM], work[W_LX], work[W_LY], work[W_LF]
    u, va, noise = work[W_U], work[W_VA], work[W_NOISE]
    cosp, sinp, chi, phase, dist = (work[W_COS], work[W_SIN], work[W_CHI], work[W_PHASE],
                                    work[W_DIST])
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
        psi = state[i, S_PSI]
        cosp[i], sinp[i] = math.cos(psi), math.sin(psi)    # one sincos
        f_true = field_value(kind, fpar, xs[i] - src_x, ys[i] - src_y)
        fm[i] = f_true + noise[i]
        if signals:
            sig[i, R_FIELD] = f_true
            sig[i, R_FIELD_MEASURED] = fm[i]
    # 2. gradient at the leader, from the active UAVs (the leader first, then index order)
    lx[0], ly[0], lf[0] = xs[leader], ys[leader], fm[leader]
    m = 1
    for i in range(n):
        if i != leader and not _is_lost(leader, i):
            lx[m], ly[m], lf[m] = xs[i], ys[i], fm[i]
            m += 1
    true_gradient = int(p[P_GRADIENT_MODE]) == GRADIENT_TRUE
    tgx, tgy = math.nan, math.nan
    if signals or true_gradient:
        tgx, tgy = field_gradient(kind, fpar, xs[leader] - src_x, ys[leader] - src_y)
    if true_gradient:
        gx, gy, rcond, gstat = tgx, tgy, 1.0, GRADIENT_OK
    else:
        gx, gy, rcond, gstat = least_squares_gradient(lx[:m], ly[:m], lf[:m])
    # 3.-4. leader
    vsx, vsy = _source_velocity_used(state, p)
    psi1 = state[leader, S_PSI]
    c1, s1 = cosp[leader], sinp[leader]
    vx1, vy1, lam = relative_velocity_and_gain(v1, c1, s1, vsx, vsy)   # (6.29)-(6.31)
    chi1 = math.atan2(vy1, vx1)
    chi1_d = desired_relative_course(gx, gy, fm[leader], p[P_DESIRED_LEVEL])
    u1_cmd = leader_heading_rate(chi1, chi1_d, lam, p[P_LEADER_COURSE_RATE],
                                 p[P_SATURATION_SLOPE], w_max)
    _, u1 = constrain_inputs(v1, u1_cmd, v1, v1, w_max)
    u[leader] = u1
    # 5a. follower airspeeds: v_i, or with spacing (ours) (5.9) on the follower ahead in index
    # order, tau_d = 2 pi / (number of followers); the first follower flies v_i, like (5.8)
    dv = p[P_SPACING_MARGIN]
    n_fol = n - 1 if leader == 0 else n - 2       # all but the leader and the lost UAV 0
    ahead = -1
    for i in range(n):
        va[i] = vi
        if signals:
            sig[i, R_SEPARATION_ERROR] = math.nan
        if i == leader or _is_lost(leader, i):
            continue
        if dv > 0.0:     # each follower's phase and distance once, for itself and the next
            phase[i] = formation_temporal_phase(xs[i] - xs[leader], ys[i] - ys[leader], psi1,
                                                table)
            dist[i] = math.hypot(xs[i] - xs[leader], ys[i] - ys[leader])
        if dv > 0.0 and ahead >= 0:
            v_cmd, dtau = spacing_airspeed(phase[ahead], phase[i], dist[ahead], dist[i],
                                           2.0 * math.pi / n_fol, vi, dv, rc)
            va[i], _ = constrain_inputs(v_cmd, 0.0, vi - dv, vi + dv, w_max)
            if signals:
                sig[i, R_SEPARATION_ERROR] = dtau
        ahead = i
    # 5b. followers' heading rates (and the frozen old leader)
    for i in range(n):
        if i == leader:
            continue
        if _is_lost(leader, i):
            u[i] = 0.0
            continue
        xi1 = xs[i] - xs[leader]
        yi1 = ys[i] - ys[leader]
        vx, vy = follower_relative_velocity(va[i], cosp[i], sinp[i], v1, c1, s1)   # (6.40)
        chi[i] = math.atan2(vy, vx)
        ui_cmd = follower_law(xi1, yi1, math.hypot(vx, vy), chi[i], va[i], state[i, S_PSI], v1,
                              psi1, u1, rc, p[P_RATE_MARGIN], p[P_FORMATION_GAIN], w_max)
        _, u[i] = constrain_inputs(va[i], ui_cmd, va[i], va[i], w_max)
    # 6. rates (a frozen UAV's are 0)
    for i in range(n):
        for c in range(S_COUNT):
            out[i, c] = 0.0
        if _is_lost(leader, i):
            continue
        v = v1 if i == leader else va[i]
        out[i, S_X], out[i, S_Y] = unicycle_velocity(v, cosp[i], sinp[i], 0.0, 0.0)   # (2.1)
        out[i, S_PSI] = u[i]
    out[0, S_SOURCE_X] = p[P_SOURCE_VX]
    out[0, S_SOURCE_Y] = p[P_SOURCE_VY]
    if int(p[P_VELOCITY_MODE]) == VELOCITY_OBSERVER:
        out[0, S_F_HAT], out[0, S_VSX_HAT], out[0, S_VSY_HAT] = observer_rates(
            v1 * c1, v1 * s1, fm[leader], gx, gy, state[0, S_F_HAT],
            state[0, S_VSX_HAT], state[0, S_VSY_HAT], p[P_LINEAR_GAIN], p[P_SIGN_GAIN])
    if signals:
        _signals(state, p, leader, work, chi1, math.hypot(vx1, vy1), gx, gy, tgx, tgy, rcond,
                 gstat, vsx, vsy, src_x, src_y, chi1_d, sig)


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _signals(state, p, leader, work, chi1, v1r, gx, gy, tgx, tgy, rcond, gstat, vsx, vsy, src_x,
             src_y, chi1_d, sig):
    """The signals of a step's first stage, from ``_closed_loop``'s values and ``work`` (``sig``:
    R_FIELD, R_FIELD_MEASURED and R_SEPARATION_ERROR are set there)."""
    n = state.shape[0]
    xs, ys, u, va, chi = work[W_XS], work[W_YS], work[W_U], work[W_VA], work[W_CHI]
    v1 = p[P_LEADER_AIRSPEED]
    rc = p[P_FORMATION_RADIUS]
    for i in range(n):
        if i == leader:
            sig[i, R_ROLE] = ROLE_LEADER
            sig[i, R_AIRSPEED] = v1
            sig[i, R_RELATIVE_COURSE] = chi1
            sig[i, R_LEADER_DISTANCE] = 0.0
            sig[i, R_LYAPUNOV] = 0.0
        elif _is_lost(leader, i):
            sig[i, R_ROLE] = ROLE_LOST
            sig[i, R_AIRSPEED] = 0.0
            sig[i, R_RELATIVE_COURSE] = math.nan
            sig[i, R_LEADER_DISTANCE] = math.nan
            sig[i, R_LYAPUNOV] = math.nan
        else:
            xi1 = xs[i] - xs[leader]
            yi1 = ys[i] - ys[leader]
            sig[i, R_ROLE] = ROLE_FOLLOWER
            sig[i, R_AIRSPEED] = va[i]
            sig[i, R_RELATIVE_COURSE] = chi[i]
            sig[i, R_LEADER_DISTANCE] = math.hypot(xi1, yi1)
            sig[i, R_LYAPUNOV] = formation_lyapunov(xi1, yi1, chi[i], rc)
    for i in range(n):
        sig[i, R_X] = xs[i]
        sig[i, R_Y] = ys[i]
        sig[i, R_PSI] = wrap_to_pi(state[i, S_PSI])
        sig[i, R_HEADING_RATE] = u[i]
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
    sig[0, R_LEADER_INDEX] = leader
    sig[0, R_LEADER_FIELD] = sig[leader, R_FIELD]
    sig[0, R_LEADER_X] = xs[leader]
    sig[0, R_LEADER_Y] = ys[leader]
    sig[0, R_LEADER_PSI] = sig[leader, R_PSI]
    sig[0, R_LEADER_RELATIVE_SPEED] = v1r


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _update_metrics(sig, p, t, half, late, m):
    """Fold the signals of one step (start time t [s]) into the streaming metrics ``m``
    (N, M_COUNT). Leader quantities are the acting leader's (row-0 ``R_LEADER_*`` signals)."""
    n = sig.shape[0]
    w_max = p[P_MAX_HEADING_RATE]
    for i in range(n):
        m[i, M_STEPS] += 1.0
        if abs(sig[i, R_HEADING_RATE]) >= w_max * (1.0 - 1e-12):
            m[i, M_SATURATED_STEPS] += 1.0
        if half:
            m[i, M_HALF_STEPS] += 1.0
        if late and (i == 0 or sig[i, R_ROLE] == ROLE_FOLLOWER):
            m[i, M_LATE_STEPS] += 1.0
            if i > 0:
                e = sig[i, R_LEADER_DISTANCE] - p[P_FORMATION_RADIUS]
                m[i, M_RADIUS_SQ] += e * e
                m[i, M_RADIUS_MAX] = max(m[i, M_RADIUS_MAX], abs(e))
                e = sig[i, R_SEPARATION_ERROR]
                if e == e:
                    m[i, M_SEPARATION_MAX] = max(m[i, M_SEPARATION_MAX], abs(e))
    if sig[0, R_GRADIENT_STATUS] != GRADIENT_OK:
        m[0, M_ILL_CONDITIONED] += 1.0
    f1 = sig[0, R_LEADER_FIELD]
    fd = p[P_DESIRED_LEVEL]
    e = f1 - fd
    t_loss = p[P_LEADER_LOSS_TIME]
    if t_loss >= 0.0 and 0.5 * t_loss <= t < t_loss:
        m[0, M_PRE_FAULT_STEPS] += 1.0
        m[0, M_PRE_FAULT_LEVEL_SQ] += e * e
    if late:
        m[0, M_LATE_LEVEL_SQ] += e * e
    if half:
        m[0, M_LEVEL_SQ] += e * e
        ge = math.hypot(sig[0, R_GX] - sig[0, R_TRUE_GX], sig[0, R_GY] - sig[0, R_TRUE_GY])
        m[0, M_GRADIENT_ERROR] += ge
        m[0, M_GRADIENT_ERROR_MAX] = max(m[0, M_GRADIENT_ERROR_MAX], ge)
        m[0, M_SOURCE_DISTANCE] += math.hypot(sig[0, R_LEADER_X] - sig[0, R_SOURCE_X],
                                              sig[0, R_LEADER_Y] - sig[0, R_SOURCE_Y])
        vsx, vsy = p[P_SOURCE_VX], p[P_SOURCE_VY]
        dv = math.hypot(sig[0, R_VSX_HAT] - vsx, sig[0, R_VSY_HAT] - vsy)
        m[0, M_VELOCITY_ERROR] += dv
        m[0, M_VELOCITY_ERROR_MAX] = max(m[0, M_VELOCITY_ERROR_MAX], dv)
        g_norm = math.hypot(sig[0, R_GX], sig[0, R_GY])
        if m[0, M_HALF_STEPS] == 1.0 or g_norm < m[0, M_GRADIENT_NORM_MIN]:
            m[0, M_GRADIENT_NORM_MIN] = g_norm
        b = level_error_bound(f1, fd, math.hypot(sig[0, R_TRUE_GX], sig[0, R_TRUE_GY]), g_norm,
                              ge, dv, sig[0, R_LEADER_RELATIVE_SPEED])
        if abs(e) <= b:
            m[0, M_LEVEL_INSIDE] += 1.0
        if dv <= velocity_error_bound(ge, p[P_LEADER_AIRSPEED], math.hypot(vsx, vsy), g_norm):
            m[0, M_VELOCITY_INSIDE] += 1.0


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _hand_over(state, noise, p, leader):
    """Leader loss, at the first step of the new leader: f_hat restarts at the successor's
    measured reading (the start's rule), v_s_hat carries over (module docstring)."""
    kind = int(p[P_FIELD_KIND])
    fpar = p[P_FIELD_PARAMS:P_FIELD_PARAMS + FIELD_N_PARAMS]
    state[0, S_F_HAT] = field_value(kind, fpar, state[leader, S_X] - state[0, S_SOURCE_X],
                                    state[leader, S_Y] - state[0, S_SOURCE_Y]) + noise[leader]


def workspace(n):
    """The arrays ``_simulate_run`` works in, for runs of n UAVs: (W_COUNT, n), (K_COUNT, n,
    S_COUNT) and the step's signals (n, R_COUNT), NaN where no signal of a row is (the leader-only
    columns of the followers' rows). Allocated here so that the step loop allocates nothing;
    one set serves a thread's runs one after the other (each overwrites what it reads)."""
    return np.zeros((W_COUNT, n)), np.empty((K_COUNT, n, S_COUNT)), np.full((n, R_COUNT), np.nan)


# Called from Python (``_simulate_runs``), not from a compiled caller: Numba links a callee
# into its caller's module and optimises and emits it again there (docs/performance.md).
# ``_nrt=False``: no reference counting in the loop (the arrays come from ``workspace``).
@nb.njit(cache=True, error_model="numpy", nogil=True, _nrt=False)
def _simulate_run(b, states, params, table, seeds, dt, n_steps, record_every, recs, metrics,
                  fails, work, stages, sig):
    """Integrate run b of the batch in place; returns its exit status. ``fails[b]`` = (time,
    UAV). The batch's arrays, not the run's views: a view's layout would depend on the batch
    (``recs[:, b]`` is contiguous when B = 1), and each layout compiles the loop anew.
    ``work, stages, sig``: ``workspace(N)``."""
    state, p, seed, rec, m, fail = states[b], params[b], seeds[b], recs[:, b], metrics[b], fails[b]
    n = state.shape[0]
    np.random.seed(seed)
    k1, k2, k3, k4, tmp = stages[K_1], stages[K_2], stages[K_3], stages[K_4], stages[K_TMP]
    noise = work[W_NOISE]
    sigma = p[P_NOISE_STD]
    half_start = n_steps // 2
    late = late_start(n_steps)
    i_rec = 0
    leader = 0
    if not all_finite(state):
        return report_nonfinite(state, 0.0, fail)
    for step in range(n_steps + 1):
        t = step * dt
        for i in range(n):
            noise[i] = np.random.normal(0.0, sigma) if sigma > 0.0 else 0.0
        now = _acting_leader(p, t)
        if now != leader:
            leader = now
            if int(p[P_VELOCITY_MODE]) == VELOCITY_OBSERVER:
                _hand_over(state, noise, p, leader)
        _closed_loop(state, p, table, leader, work, True, sig, k1)
        if step < n_steps:
            _update_metrics(sig, p, t, step >= half_start, step >= late, m)
        if (record_every > 0 and step % record_every == 0) or (record_every <= 0
                                                                and step == n_steps):
            if i_rec < rec.shape[0]:
                for i in range(n):      # element by element: no shape check to compile
                    for c in range(R_COUNT):
                        rec[i_rec, i, c] = sig[i, c]
                i_rec += 1
        if step == n_steps:
            break
        rk4_stage(state, k1, 0.5 * dt, tmp)
        _closed_loop(tmp, p, table, leader, work, False, sig, k2)
        rk4_stage(state, k2, 0.5 * dt, tmp)
        _closed_loop(tmp, p, table, leader, work, False, sig, k3)
        rk4_stage(state, k3, dt, tmp)
        _closed_loop(tmp, p, table, leader, work, False, sig, k4)
        rk4_update(state, k1, k2, k3, k4, dt)
        if not all_finite(state):
            return report_nonfinite(state, t + dt, fail)
    return STATUS_OK


def _simulate_runs(b0, b1, state, params, table, seeds, dt, n_steps, record_every, rec, metrics,
                   status, fail):
    """Runs b0 .. b1 - 1 of ``simulate_seeking_batch``, one after the other, in one workspace."""
    work = workspace(state.shape[1])
    for b in range(b0, b1):
        status[b] = _simulate_run(b, state, params, table, seeds, dt, n_steps, record_every, rec,
                                  metrics, fail, *work)


def simulate_seeking_batch(state, params, table, seeds, dt, n_steps, record_every, rec, metrics,
                           status, fail):
    """Integrate B independent runs in place, shared out over the threads (``over_threads``).

    state (B, N, S_COUNT) initial -> final (the failing state for a stopped run); params
    (B, P_COUNT); table: the followers' temporal-phase table (``spacing_table``), shared by the
    runs; seeds (B,) int64; rec (T, B, N, R_COUNT), NaN-initialised by the caller;
    metrics (B, N, M_COUNT) zeroed; status (B,) int64; fail (B, 2): time [s], UAV.
    """
    over_threads(_simulate_runs, state.shape[0], state, params, table, seeds, dt, n_steps,
                 record_every, rec, metrics, status, fail)


# --- Python side -----------------------------------------------------------------------------------
class SeekingConfig(TimeGrid, SeekingParams):
    """Parameters of the chapter-6 closed loop (fields and validation: ``SeekingParams``),
    with the kernel's parameter row and field description. Frozen; invalid values raise a
    ``ValueError`` (pydantic) naming the field.
    """

    @property
    def leader_loss_time(self):
        """t_loss [s] of the leader loss, or None."""
        loss = getattr(self.faults, "leader_loss", None)
        return None if loss is None else float(loss.time)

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
        t_loss = self.leader_loss_time
        p[P_LEADER_LOSS_TIME] = -1.0 if t_loss is None else t_loss
        p[P_SUCCESSOR] = SUCCESSOR
        p[P_SPACING_MARGIN] = self.formation_spacing_margin
        return p


def spacing_table(config):
    """Temporal-phase table of a follower's orbit around the leader (ours):
    ``temporal_phase_table(r_c, v_i, v_1, 0)``, the leader's velocity as chapter 5's moving
    target in the leader's frame (``control.formation.formation_temporal_phase``). Built once
    per ``simulate_seeking`` call (3 ms) and shared by its runs; read only when ``formation_spacing_margin > 0``. Per-run parameter rows
    must keep the config's v_1, v_i and r_c for it to apply."""
    return temporal_phase_table(config.formation_radius, config.follower_airspeed,
                                config.leader_airspeed, 0.0)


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


def simulate_seeking(config, initial_positions, initial_headings, seed=0, record_every=1,
                     params=None, seeds=None, configs=None):
    """Simulate B runs of cooperative moving-source seeking; returns a ``SimulationResult``.

    Parameters
    ----------
    config : SeekingConfig.
    initial_positions : (B, N, 2) or (N, 2) [m], UAV 0 = leader, N >= 3 (N >= 4 with a
        leader loss: the n - 1 remaining UAVs estimate G).
    initial_headings : (B, N) or (N,) [rad].
    seed : int, root of the per-run seeds (``run_seeds``).
    record_every : record every k-th step (k >= 1, the initial state included); 0 = only the
        final state. Metrics are computed over every step regardless.
    params : (B, P_COUNT) per-run parameter rows (e.g. one source velocity per run, columns
        ``P_SOURCE_VX/VY``); default ``config.parameter_row()`` for every run. The caller keeps
        them consistent (||v_s|| < v_1 is not re-checked per row).
    seeds : (B,) int64 kernel seeds; default ``run_seeds(seed, B)``.
    configs : B per-run ``SeekingConfig`` (e.g. ``config.model_copy(update=...)`` per case),
        instead of ``params``.

    Signals (time-major, SI units): ``position`` (T, B, N, 2) [m], ``heading`` (T, B, N) [rad],
    ``heading_rate`` (applied) [rad/s], ``field_value`` (true f) and ``field_measured`` [fu],
    ``relative_course`` (chi_1 w.r.t. v_s_hat for the leader, chi_i of (6.40) for followers)
    [rad]; leader ones (T, B, 1[, 2]): ``field_estimate`` f_hat [fu], ``gradient_estimate`` G and
    ``true_gradient`` [fu/m], ``gradient_error`` ||G - grad f|| [fu/m], ``gradient_rcond`` [-],
    ``source_velocity_estimate`` (the v_s_hat the laws used) [m/s], ``source_position`` [m],
    ``level_error`` f_1 - f_d (true f_1) [fu], ``leader_source_distance`` [m],
    ``desired_relative_course`` chi_1^d [rad]; followers (T, B, N-1): ``leader_follower_distance``
    [m], ``formation_lyapunov`` V of (6.46) [m^2] (NaN while the UAV is not a follower).
    Per UAV (T, B, N): ``airspeed`` [m/s] (0 while frozen), ``role`` (ROLE_*),
    ``separation_error`` Delta tau_i [rad] (followers spaced by ``formation_spacing_margin``
    after the first; NaN otherwise). Leader ones refer
    to the *acting* leader (UAV 0, or the successor after a leader loss): ``leader_index``,
    ``leader_position`` [m], ``leader_heading`` [rad], ``leader_field_value`` f_1 [fu],
    ``leader_relative_speed`` v_1r [m/s]; ``level_error`` and ``leader_source_distance`` too.

    Metrics (over every step; "second half" = t >= duration/2, "late" = last 20 %):
    ``level_error_rms`` (B,) [fu], ``gradient_error_mean`` / ``gradient_error_max`` (B,) [fu/m],
    ``leader_source_distance_mean_m`` (B,), ``velocity_estimate_error_mean`` (B,) [m/s] (second
    half); ``formation_radius_error_m`` (B, N-1) RMS of d_i1 - r_c and
    ``formation_radius_error_max_m`` (B, N-1) (late); ``separation_error_max_late`` (B, N-1) [rad]
    max |Delta tau_i| over the last 20 % (0 for a follower that is not spaced); ``heading_rate_saturated_fraction``
    (B, N); ``gradient_ill_conditioned_fraction`` (B,). Pointwise bounds over the second half
    (every step): ``level_error_inside_region_fraction`` (B,) (|f_1 - f_d| <= the region after
    (6.35), ``guidance.level.level_error_bound`` at each step), ``velocity_error_inside_pointwise_
    bound_fraction`` (B,) ((6.27) with ||Delta G(t)||, ||G(t)||), ``velocity_error_max`` (B,)
    [m/s], ``gradient_estimate_norm_min`` (B,) [fu/m], ``velocity_error_bound`` (B,) [m/s] ((6.27)
    with sup ||Delta G|| and min ||G|| of the second half). Leader loss: ``level_error_rms_pre_
    fault`` (B,) [fu] over [t_loss / 2, t_loss) (NaN without the fault); ``level_error_rms_late``
    (B,) [fu] over the last 20 %. ``raw`` (B, N, M_COUNT): the kernel's metric sums.
    """
    if record_every < 0:
        raise ValueError("record_every must be >= 0")
    state = initial_state(config, initial_positions, initial_headings)
    b, n, _ = state.shape
    if config.leader_loss_time is not None and n < SUCCESSOR + 3:
        raise ValueError(f"faults.leader_loss needs N >= 4 UAVs (the N - 1 remaining ones estimate "
                         f"G, n >= 3 of §6.2.1), got N = {n}")
    n_steps = config.n_steps
    if configs is not None:
        params = np.stack([c.parameter_row() for c in configs])
    if params is None:
        params = np.tile(config.parameter_row(), (b, 1))
    params = np.ascontiguousarray(params, dtype=float)
    if params.shape != (b, P_COUNT):
        raise ValueError(f"params must be (B, P_COUNT) = ({b}, {P_COUNT}), got {params.shape}")
    seeds = run_seeds(seed, b) if seeds is None else np.ascontiguousarray(seeds, dtype=np.int64)
    if seeds.shape != (b,):
        raise ValueError(f"seeds must be (B,) = ({b},), got {seeds.shape}")
    if record_every > 0:
        rec_steps = np.arange(0, n_steps + 1, record_every)
    else:
        rec_steps = np.array([n_steps])
    rec = np.full((rec_steps.shape[0], b, n, R_COUNT), np.nan)
    metrics = np.zeros((b, n, M_COUNT))
    status = np.zeros(b, dtype=np.int64)
    fail = np.full((b, 2), np.nan)
    simulate_seeking_batch(state, params, spacing_table(config), seeds, config.dt, n_steps,
                           int(record_every), rec, metrics, status, fail)
    return _assemble(config, rec, rec_steps, metrics, status, fail, state, params)


def _assemble(config, rec, rec_steps, metrics, status, fail, final_state, params):
    """Named signals and metrics from the kernel's arrays."""
    lead = slice(0, 1)
    fol = slice(1, None)

    def vec(ix, iy, rows):
        return np.stack([rec[:, :, rows, ix], rec[:, :, rows, iy]], axis=-1)

    grad_err = np.hypot(rec[:, :, lead, R_GX] - rec[:, :, lead, R_TRUE_GX],
                        rec[:, :, lead, R_GY] - rec[:, :, lead, R_TRUE_GY])
    src_dist = np.hypot(rec[:, :, lead, R_LEADER_X] - rec[:, :, lead, R_SOURCE_X],
                        rec[:, :, lead, R_LEADER_Y] - rec[:, :, lead, R_SOURCE_Y])
    following = rec[:, :, fol, R_ROLE] == ROLE_FOLLOWER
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
        "level_error": ("fu", rec[:, :, lead, R_LEADER_FIELD] - config.desired_level,
                        "f_1 - f_d at the acting leader, eq. (6.33)"),
        "leader_source_distance": ("m", src_dist, "||r_1 - r_s||"),
        "desired_relative_course": ("rad", rec[:, :, lead, R_DESIRED_COURSE],
                                    "chi_1^d, eq. (6.32)"),
        "leader_follower_distance": ("m", np.where(following, rec[:, :, fol, R_LEADER_DISTANCE],
                                                   np.nan), "||r_i - r_1|| (NaN: not a follower)"),
        "formation_lyapunov": ("m^2", np.where(following, rec[:, :, fol, R_LYAPUNOV], np.nan),
                               "V of eq. (6.46) (NaN: not a follower)"),
        "airspeed": ("m/s", rec[..., R_AIRSPEED], "airspeed (v_1 leading, v_i following, 0 frozen)"),
        "role": ("-", rec[..., R_ROLE], "0 leader, 1 follower, 2 lost (frozen)"),
        "separation_error": ("rad", rec[..., R_SEPARATION_ERROR],
                             "Delta tau_i (5.6) to the follower ahead (spacing on; else NaN)"),
        "leader_index": ("-", rec[:, :, lead, R_LEADER_INDEX], "index of the acting leader"),
        "leader_position": ("m", vec(R_LEADER_X, R_LEADER_Y, lead), "acting leader's position"),
        "leader_heading": ("rad", rec[:, :, lead, R_LEADER_PSI], "acting leader's heading"),
        "leader_field_value": ("fu", rec[:, :, lead, R_LEADER_FIELD], "true f_1 at the acting leader"),
        "leader_relative_speed": ("m/s", rec[:, :, lead, R_LEADER_RELATIVE_SPEED],
                                  "v_1r of (6.29) w.r.t. v_s_hat"),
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
            "separation_error_max_late": np.where(late > 0, m[:, 1:, M_SEPARATION_MAX], np.nan),
            "heading_rate_saturated_fraction": m[:, :, M_SATURATED_STEPS] / m[:, :, M_STEPS],
            "gradient_ill_conditioned_fraction": m[:, 0, M_ILL_CONDITIONED] / m[:, 0, M_STEPS],
            "level_error_inside_region_fraction": m[:, 0, M_LEVEL_INSIDE] / half,
            "velocity_error_inside_pointwise_bound_fraction": m[:, 0, M_VELOCITY_INSIDE] / half,
            "velocity_error_max": np.where(half > 0, m[:, 0, M_VELOCITY_ERROR_MAX], np.nan),
            "gradient_estimate_norm_min": np.where(half > 0, m[:, 0, M_GRADIENT_NORM_MIN], np.nan),
            "velocity_error_bound": np.array([
                velocity_error_bound(m[i, 0, M_GRADIENT_ERROR_MAX], params[i, P_LEADER_AIRSPEED],
                                     math.hypot(params[i, P_SOURCE_VX], params[i, P_SOURCE_VY]),
                                     m[i, 0, M_GRADIENT_NORM_MIN]) if half[i] > 0 else np.nan
                for i in range(m.shape[0])]),
            "level_error_rms_pre_fault": np.sqrt(m[:, 0, M_PRE_FAULT_LEVEL_SQ]
                                                 / m[:, 0, M_PRE_FAULT_STEPS]),
            "level_error_rms_late": np.sqrt(m[:, 0, M_LATE_LEVEL_SQ] / m[:, 0, M_LATE_STEPS]),
        }
    final = {"x": final_state[:, :, S_X], "y": final_state[:, :, S_Y],
             "heading": final_state[:, :, S_PSI]}
    return SimulationResult(t=rec_steps * config.dt, signals=signals, metrics=out,
                            status=status.copy(), dt=config.dt,
                            duration=config.n_steps * config.dt,
                            failure=failure_records(status, fail, final_state, STATE_NAMES),
                            final=final)
