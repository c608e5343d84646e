"""Compiled closed loop of target tracking: chapters 3 (standoff), 4 (adversarial), 5 (cooperative).

One kernel serves the three chapters: N UAVs track one target moving with the moving-target
velocity T (target velocity minus wind, §2.2) in relative coordinates, each with

- a heading-rate law: any registered ``HeadingLaw`` (``control.registry``: the thesis's (3.8),
  (4.4), (4.14), the baselines, a user's), inlined at compile time and called on an
  ``Observation``; for ``direction = "cw"`` the observation is mirrored (y -> -y) and the command
  negated, so every law is written for the counter-clockwise orbit;
- an airspeed law: constant v0, or the temporal-separation laws (5.8)-(5.9) (``AIRSPEED_TEMPORAL``),
  UAV 0 being the leader and UAV i following UAV i-1 (a lost UAV is skipped: the chain re-links);
- optionally the bounded adaptive observer (3.25)-(3.28) providing T_hat to the laws;
- optionally the heading-rate lag psi'' = k5 (psi'_c - psi') of §3.4.2, or the roll dynamics of
  [actuator] (control/actuator.py): phi_c = atan(V u / g) within the bank limit, a first-order
  roll response with a rate limit, psi' = g tan(phi) / V (wings level at t = 0);
- optional measurement noise on (x_r, y_r), a bounded time-varying uncertainty dT on T, and
  sensor dropouts (the last measurement is held); or, with [sensors], the relative position
  the laws see is a GNSS fix of the UAV minus a target track, each sampled at its rate,
  delivered after its latency, held (models/sensors.py; measured once per step);
- optionally a wind varying in time ([world.turbulence], [world.gust], [world.wind_drift];
  simulation/wind.py) and a manoeuvring target ([target], simulation/target.py): their changes
  dW and dV, sampled per step, change the true T to T + dV - dW, held over the RK4 step like
  dT; the laws still assume the nominal T.

Optional parts that no run of a batch uses are not compiled in (``batch_features``,
simulation/features.py).

Fixed-step RK4; the laws are evaluated at every RK4 stage (the continuous-time closed loop of
the thesis's analysis) or, with ``hold_steps`` > 0, sampled every ``hold_steps`` steps and held
(zero-order hold). Runs are independent (blocks of runs shared out over threads,
simulation/threads.py) and every random draw is made inside the run from its own seed
(simulation/streams.py), so a run does not depend on its batch. Runs advance about LANES rows
(UAVs) at a time in lockstep, each run drawing from its own stream, unless the runs decide a
step apart (``lane_eligible``).

Array layout (named indices below, never bare numbers):
state (B, N, S_COUNT), params (B, P_COUNT), law parameter rows (B, K), tau tables (B, n_table),
records (T, B, N, R_COUNT), metrics (B, N, M_COUNT).
"""

import math
import os
from collections import namedtuple

import numba as nb
import numpy as np

from ..analysis.tracking import HALF_TAN_FLOOR, course_error_decay_rate
from ..control.actuator import (STANDARD_GRAVITY, bank_command, coordinated_turn_rate,
                               first_order_lag_rate)
from ..control.airspeed import follower_airspeed
from ..control.law import Observation, call_command
from ..estimators.target_velocity import bounded_estimate, observer_rates
from ..guidance.adversarial import threat_angle
from ..guidance.standoff import (course_error_and_rate, course_error_half_tangent, desired_course,
                                desired_course_u)
from ..guidance.temporal_phase import (orbit_desired_heading_u, separation_error, temporal_phase,
                                      temporal_phase_table)
from ..models.kinematics import (constrain_inputs, heading_rate_lag, relative_velocity,
                                 relative_velocity_and_gain)
from ..models.sensors import sample_and_hold, sensor_capacity
from ..numerics import hypot, poly_sincos, wrap_to_pi
from .features import Features, on
from .result import Signal, SimulationResult, failure_records, late_start
from .rk4 import all_finite, rk4_stage, rk4_update, run_seeds  # noqa: F401
from .streams import new_streams, normal, seed_stream, uniform
from .threads import over_threads
from ..models.target_motion import evasive_step
from .target import target_velocity_change
from .wind import wind_disturbance

# --- state components, per UAV ---------------------------------------------------------------
S_X = 0          # relative position x_r [m]
S_Y = 1          # relative position y_r [m]
S_PSI = 2        # heading psi [rad] (integrated unwrapped; wrapped where used)
S_PSI_RATE = 3   # heading rate psi' [rad/s], a state only with the lag of §3.4.2
S_XHAT = 4       # observer relative position x_hat [m], eq. (3.27)
S_YHAT = 5       # observer relative position y_hat [m]
S_PHIX = 6       # observer parameter phi_x_hat [-], eq. (3.26)
S_PHIY = 7       # observer parameter phi_y_hat [-]
S_TGTX = 8       # target inertial position x_t [m] (for inertial-frame figures)
S_TGTY = 9       # target inertial position y_t [m]
S_BANK = 10      # bank angle phi [rad], a state only with [actuator] roll_time_constant > 0
S_AIRSPEED = 11  # airspeed v [m/s], a state only with [actuator] airspeed_time_constant > 0
S_COUNT = 12

# --- parameters, per run --------------------------------------------------------------------
P_AIRSPEED = 0            # nominal airspeed v0 [m/s]
P_MIN_AIRSPEED = 1        # v_min [m/s], (2.2)
P_MAX_AIRSPEED = 2        # v_max [m/s], (2.2)
P_MAX_HEADING_RATE = 3    # w_max [rad/s], (2.2)
P_STANDOFF_RADIUS = 4     # r_d [m]
P_DIRECTION = 5           # +1: counter-clockwise orbit, -1: clockwise (the law mirrored)
P_TX = 6                  # true nominal moving-target velocity T_x [m/s]
P_TY = 7                  # T_y [m/s]
P_WIND_X = 8              # wind W_x [m/s] (moves the target's inertial position only)
P_WIND_Y = 9              # W_y [m/s]
P_TX_ASSUMED = 10         # T_x the laws use when there is no observer [m/s]
P_TY_ASSUMED = 11         # T_y [m/s]
P_OBSERVER = 12           # 1: laws use the observer's T_hat, 0: the assumed T
P_K3 = 13                 # observer gain k3 [1/s], (3.27)
P_K4 = 14                 # observer gain k4 [1/s]
P_GAMMA = 15              # observer adaptation gain gamma, (3.28)
P_TSTAR = 16              # observer bound T* [m/s], (3.25)
P_LAG = 17                # heading-rate lag gain k5 [1/s]; 0: no lag
P_POSITION_NOISE = 18     # std of the relative-position measurement noise [m]
P_VELOCITY_UNCERTAINTY = 19  # half-width of the uniform uncertainty dT [m/s]
P_UNCERTAINTY_STEPS = 20  # steps between two draws of dT
P_THREAT_RADIUS = 21      # r_t [m], chapter 4
P_AIRSPEED_LAW = 22       # AIRSPEED_* below
P_AIRSPEED_MARGIN = 23    # Delta v [m/s], (5.9)
P_SEPARATION = 24         # desired temporal separation tau_d [rad], (5.6)
P_HOLD_STEPS = 25         # 0: laws at every RK4 stage; m > 0: sampled every m steps, held
P_DECAY_RATE = 26         # k2 of Lemma 3.3 used by the M_DECAY_RATIO metric [1/s]; 0: off
P_DROPOUT_START = 27      # sensor dropout start [s] (measurement held); < 0: none
P_DROPOUT_END = 28        # sensor dropout end [s]
P_NOISE_BURST_START = 29  # noise burst start [s]; < 0: none
P_NOISE_BURST_END = 30    # noise burst end [s]
P_NOISE_BURST_GAIN = 31   # noise std multiplier during the burst [-]
P_LOSS_UAV = 32           # index of a UAV lost mid-run; < 0: none (in a block: its row)
P_LOSS_TIME = 33          # time of the loss [s]
P_STALE_START = 34        # stale-estimate fault start [s] (observer (3.28) frozen); < 0: none
P_STALE_END = 35          # stale-estimate fault end [s]
P_ACTUATOR = 36           # 1: [actuator] on, psi' = g tan(phi) / V (control/actuator.py); 0: off
P_ROLL_TIME_CONSTANT = 37  # tau_phi [s]; 0: phi = phi_c
P_MAX_ROLL_RATE = 38      # p_max [rad/s] (inf: none)
P_MAX_BANK = 39           # phi_max [rad]
P_SENSORS = 40            # 1: [sensors] on, the laws see GNSS - target track (models/sensors.py)
P_GNSS_RATE = 41          # GNSS rate [Hz] (1 / dt: every step)
P_GNSS_LATENCY = 42       # [s]
P_GNSS_NOISE = 43         # std per axis [m]
P_TRACK_RATE = 44         # target-track rate [Hz]
P_TRACK_LATENCY = 45      # [s]
P_TRACK_NOISE = 46        # std per axis [m]
P_EVASIVE_RATE = 47       # [target] evasive max turn rate [rad/s]; 0: no evasive target
P_EVASIVE_VX = 48         # its initial inertial velocity (v_x, v_y) [m/s]; speed kept
P_EVASIVE_VY = 49
P_AIRSPEED_TIME_CONSTANT = 50  # tau_v [s] of the [actuator] airspeed response; 0: v = command
P_STATS = 51              # 1: the running statistics (STATS_METRICS) kept; 0: left out. 1 in
                          # parameter_row; simulate_tracking sets it from running_stats
P_COUNT = 52

AIRSPEED_CONSTANT = 0     # v = v0
AIRSPEED_TEMPORAL = 1     # eqs. (5.8)-(5.9)

# --- recorded signals, per UAV -----------------------------------------------------------------
R_X, R_Y, R_PSI, R_HEADING_RATE, R_AIRSPEED, R_DISTANCE, R_COURSE_ERROR = 0, 1, 2, 3, 4, 5, 6
R_THAT_X, R_THAT_Y, R_T_X, R_T_Y, R_TGT_X, R_TGT_Y = 7, 8, 9, 10, 11, 12
R_CLOCK_ANGLE, R_TEMPORAL_PHASE, R_SEPARATION_ERROR, R_SPATIAL_ERROR = 13, 14, 15, 16
R_THREAT_ANGLE, R_HEADING_ERROR, R_ACTIVE, R_HEADING_RATE_COMMAND = 17, 18, 19, 20
R_WIND_X, R_WIND_Y, R_BANK, R_MEASURED_X, R_MEASURED_Y = 21, 22, 23, 24, 25
R_COUNT = 26

# --- the heading and airspeed laws' commands, per row (before the input constraints (2.2)) ---
C_AIRSPEED, C_HEADING_RATE = 0, 1
C_COUNT = 2

# --- the true moving-target velocity T and the wind W of a step, per row [m/s] ----------------
E_TX, E_TY, E_WX, E_WY = 0, 1, 2, 3
E_COUNT = 4

# --- an evasive target's inertial velocity, per row [m/s]: at the step, its mean over the step
# (displacement / dt), after the step --------------------------------------------------------------
V_X, V_Y, V_MEAN_X, V_MEAN_Y, V_NEXT_X, V_NEXT_Y = range(6)
V_COUNT = 6

# --- per-step changes of the world (wind, target velocity), per run --------------------------
D_WIND_X, D_WIND_Y, D_TARGET_X, D_TARGET_Y = 0, 1, 2, 3
D_COUNT = 4

# --- streaming metrics, per UAV, over every step (named in ``_named_metrics``) ---------------------
M_LATE_DISTANCE_ERROR = 0   # sum of |r - r_d| over the late window (result.LATE_FRACTION) [m]
M_LATE_STEPS = 1            # number of those steps
M_LAST_OUTSIDE = 2          # last time with |r - r_d| > 5 % r_d [s]; -1: never
M_SATURATED_STEPS = 3       # steps with |u| = w_max
M_MIN_DISTANCE = 4          # [m]
M_MAX_DISTANCE = 5          # [m]
M_EXPOSURE_TIME = 6         # time with r < r_t [s]
M_ENTRIES = 7               # entries into the threat zone (r_t crossed inwards)
M_EXITS = 8                 # exits from the threat zone
M_LATE_SEPARATION_ERROR = 9     # sum of |Delta tau_i| over the last 20 % [rad]
M_LATE_SPATIAL_ERROR = 10       # sum of |Delta theta_i| over the last 20 % [rad]
M_MIN_AIRSPEED = 11         # [m/s]
M_MAX_AIRSPEED = 12         # [m/s]
M_DECAY_RATIO = 13          # max_t |tan(chi_e/2)| e^{k2 t} / |tan(chi_e0/2)|, Lemma 3.3 (<= 1)
M_FINAL_DISTANCE_ERROR = 14     # |r - r_d| at the end [m]
M_FINAL_COURSE_ERROR = 15       # |chi_e| at the end [rad]
M_STEPS = 16                # steps simulated
M_CONTROL_EFFORT = 17       # integral of u^2 dt, u the applied heading rate [rad^2/s]
M_COUNT = 18


# The helpers of the step loop below are compiled with ``_nrt=False`` (no reference counting):
# they only read and write arrays allocated by ``_block_start`` and allocate nothing. With it,
# Numba wraps every call in an atomic incref/decref of each array argument: measured, those
# atomics took ~35 % of a ch3.s1 run (21.6 -> 13.4 ms single run, 2026-12-13,
# docs/performance.md).
# ``_nrt`` is a private Numba option (tested on 0.68; pyproject.toml bounds Numba below 0.70).


# The kernel advances a *block* of rows in lockstep: the N UAVs of one run, or, in a batch that
# allows it (``lane_eligible``), the N UAVs of each of about LANES / N runs, a run's rows
# consecutive (its ``span``). Block arrays are
# (component, row), so that each component of the rows is contiguous and LLVM vectorizes the
# loops over the rows (4 rows per AVX2 instruction); p (P_COUNT, rows) holds each row's run
# parameters, the law's parameter rows are (row, K). A row's arithmetic never depends on the other rows of a lane
# block, and the transcendental functions are the branch-free ``numerics.poly_*``, so a run gives
# the same bits in any block and lane, vectorized or not (tested). The step loop's helpers are
# ``forceinline``: as calls, passing their ~20 array arguments took a single run from 13.4 to
# 23 ms.

#: Runs advanced in lockstep by one thread when the batch allows it (``lane_eligible``). Lattice,
#: steps/s on 1 and 2 threads (2026-12-21, AVX-512): 64 rows 1.0e7 and 2.2e7, 128 1.4e7 and
#: 2.7e7, 256 1.6e7 and 3.1e7, 512 1.55e7 and 3.15e7 (a loop's fixed cost over more rows).
LANES = 256
#: Rows of one vector register (AVX-512: 8 float64). A loop over a block's rows runs its last
#: n mod LANE_WIDTH rows scalar, ~225 ns a row and step against ~440 ns for LANE_WIDTH more
#: vector rows (ch3.s1, 1 thread, 2026-12-21): 54 rows took 77 ns a lane-step, 56 took 59.
#: So block bounds fall on multiples of it (``block_bounds``), and a block with 3 or more
#: remainder rows computes padded rows instead (``lane_rows``).
LANE_WIDTH = 8


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _uav_active(F, p, i, t):
    """False once row i's UAV is lost (fault injection; ``_block_start`` turns the run's
    ``P_LOSS_UAV`` into the block row of its lost UAV); a lost UAV keeps its last state."""
    return not (on(F, "loss") and p[P_LOSS_UAV, i] == i and t >= p[P_LOSS_TIME, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _ahead(F, p, runs, i, t):
    """Index of the nearest active UAV ahead of i in the leader-follower chain, among the rows of
    i's run (``runs[i]``); -1 for a leader."""
    j = i - 1
    while j >= 0 and runs[j] == runs[i] and not _uav_active(F, p, j, t):
        j -= 1
    return j if j >= 0 and runs[j] == runs[i] else -1


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _assumed_velocity(F, p, state, i):
    """(T_x, T_y) UAV i's laws use: the observer's bounded estimate (3.26) or the assumed T (with
    the observer compiled in, ``_closed_loop`` keeps a stage's in ``that`` for the laws and the
    observer's rates)."""
    if on(F, "observer") and p[P_OBSERVER, i] > 0.5:
        return (bounded_estimate(state[S_PHIX, i], p[P_TSTAR, i]),
                bounded_estimate(state[S_PHIY, i], p[P_TSTAR, i]))
    return p[P_TX_ASSUMED, i], p[P_TY_ASSUMED, i]


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _commands(F, state, meas, cs, that, phase, p, runs, t, law, lp, cmd, i):
    """Evaluate the laws of row i: airspeed (5.8)-(5.9) then the heading law.

    ``meas`` (2, rows) holds the measured relative positions the laws see, ``cs`` (2, rows)
    cos psi, sin psi of the state, ``that`` (2, rows) the T the laws use (``_assumed_velocity``;
    filled, and read, only with the observer compiled in), ``phase`` (2, rows) each
    temporal-separation row's measured temporal phase and distance (``_measured_phase``: the
    row ahead of i's included), ``law`` the heading law's command and ``lp`` (K, rows) its
    parameters, a row's in its column: in a lane loop ``lp[k, i]`` is then contiguous in i for
    any K (a (rows, K) table's row ``lp[i]`` would have the run-time stride K, and LLVM
    vectorizes such a loop for K = 1 only).
    Writes the commanded airspeed and heading rate ``cmd[:, i]`` (before (2.2)).
    With ``P_DIRECTION`` = -1 the law sees the mirror image (y, psi, T_y negated) and its command
    is negated; with +1 the products are exact, so the counter-clockwise case is unchanged.
    """
    v = p[P_AIRSPEED, i]
    d = p[P_DIRECTION, i]
    if on(F, "temporal") and p[P_AIRSPEED_LAW, i] == AIRSPEED_TEMPORAL:
        j = _ahead(F, p, runs, i, t)
        if j >= 0:
            dtau = separation_error(phase[0, j], phase[0, i], p[P_SEPARATION, i])
            v = follower_airspeed(p[P_AIRSPEED, i], p[P_AIRSPEED_MARGIN, i], dtau, phase[1, j],
                                  phase[1, i], p[P_STANDOFF_RADIUS, i])
    if on(F, "observer"):
        tx, ty = that[0, i], that[1, i]
    else:
        tx, ty = _assumed_velocity(F, p, state, i)
    obs = Observation(meas[0, i], d * meas[1, i], d * state[S_PSI, i], cs[0, i], d * cs[1, i],
                      v, tx, d * ty, t, p[P_STANDOFF_RADIUS, i],
                      p[P_MAX_HEADING_RATE, i], p[P_THREAT_RADIUS, i])
    cmd[C_AIRSPEED, i] = v
    cmd[C_HEADING_RATE, i] = d * call_command(law, obs, lp[:, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _clock_angle(F, meas, p, phase, i):
    """Row i's clock angle theta at its measured position [rad] (in the frame of its direction)
    into ``phase[0, i]``, when it flies the temporal-separation law (5.8)-(5.9): the argument
    of ``_measured_phase``."""
    if on(F, "temporal") and p[P_AIRSPEED_LAW, i] == AIRSPEED_TEMPORAL:
        phase[0, i] = math.atan2(p[P_DIRECTION, i] * meas[1, i], meas[0, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _measured_phase(F, p, tables, runs, phase, i):
    """Row i's temporal phase tau (5.4) at its measured position, of its clock angle in
    ``phase[0, i]`` (``_clock_angle``), into ``phase[0, i]``, when it flies the
    temporal-separation law (5.8)-(5.9): once a stage, read with the distance ``phase[1, i]``
    by row i's law and by the follower behind it (the same bits it would compute itself; the
    UAVs of a run share its direction and table ``tables[runs[i]]``). The clock angle (libm's
    atan2), the phase and the distance are three loops: in one loop they took 37-41 ns a lane
    a stage on ch5.s1's lanes, in three 29-31 (the distance's alone is vectorized)."""
    if on(F, "temporal") and p[P_AIRSPEED_LAW, i] == AIRSPEED_TEMPORAL:
        phase[0, i] = temporal_phase(phase[0, i], tables[runs[i]])


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _bank_angle(state, i, u, v, p):
    """Bank phi [rad] of row i in effect with [actuator]: the roll state, or with
    roll_time_constant = 0 the bank command phi_c = atan(V u / g) of the constrained command u."""
    if p[P_ROLL_TIME_CONSTANT, i] > 0.0:
        return state[S_BANK, i]
    return bank_command(u, v, p[P_MAX_BANK, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _applied_airspeed(F, state, i, v, p):
    """Airspeed [m/s] row i flies: the airspeed state with an [actuator] airspeed response,
    else the constrained command ``v`` itself."""
    if on(F, "airspeed_lag") and p[P_AIRSPEED_TIME_CONSTANT, i] > 0.0:
        return state[S_AIRSPEED, i]
    return v


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _applied_inputs(F, state, cmd, p, i):
    """Row i's commanded (v_c, u) through the input constraints (2.2), the one place where they
    act, and the airspeed v it flies (``_applied_airspeed``): (v_c, u, v)."""
    v_c, u = constrain_inputs(cmd[C_AIRSPEED, i], cmd[C_HEADING_RATE, i], p[P_MIN_AIRSPEED, i],
                              p[P_MAX_AIRSPEED, i], p[P_MAX_HEADING_RATE, i])
    return v_c, u, _applied_airspeed(F, state, i, v_c, p)


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _rates(F, state, meas, cs, cmd, p, t, env, out, i):
    """d state / dt of row i (into out[:, i]): (2.5), the lag of §3.4.2, the [actuator]'s roll and
    airspeed responses (control/actuator.py); the observer's are ``_observer_row``'s.

    ``env`` (E_COUNT, rows) holds the true T and the wind W of this step [m/s]: the target's
    inertial velocity is T + W. The commanded (v, u) pass through the input constraints
    (2.2) (``_applied_inputs``). A lost UAV is frozen (zero rates). A component that row i's
    parts do not move stays 0: from ``_block_start``, or written as 0.0 (the lag's, where
    its part is compiled in). The target's rates are ``_closed_loop``'s.
    """
    if not _uav_active(F, p, i, t):
        for c in range(S_COUNT):
            out[c, i] = 0.0
        return
    v_c, u, v = _applied_inputs(F, state, cmd, p, i)
    if on(F, "airspeed_lag") and p[P_AIRSPEED_TIME_CONSTANT, i] > 0.0:   # (v_c - v) / tau_v
        out[S_AIRSPEED, i] = first_order_lag_rate(v, v_c, p[P_AIRSPEED_TIME_CONSTANT, i],
                                                  math.inf)
    out[S_X, i], out[S_Y, i] = relative_velocity(v, cs[0, i], cs[1, i], env[E_TX, i], env[E_TY, i])
    actuated = on(F, "actuator") and p[P_ACTUATOR, i] > 0.0
    psi_rate = u
    # The lag's rates by selects of 0.0 (as ``_observer_row``), its tests combined with & (an
    # `and` on a load is a branch): a store or a load under a row's test keeps the loop scalar.
    # The [actuator]'s group (the airspeed response too) keeps a branch for libm's tan and atan.
    if on(F, "lag"):                              # the lag's, where no actuator turns the UAV
        lagged = (p[P_LAG, i] > 0.0) & (not actuated)
        lag_state = state[S_PSI_RATE, i]          # loaded outside the select: no masked load
        out[S_PSI_RATE, i] = heading_rate_lag(u, lag_state, p[P_LAG, i]) if lagged else 0.0
        psi_rate = lag_state if lagged else psi_rate
    if actuated:        # libm's tan and atan, which a vectorized loop would call for every row
        phi = _bank_angle(state, i, u, v, p)
        psi_rate = coordinated_turn_rate(phi, v)
        if p[P_ROLL_TIME_CONSTANT, i] > 0.0:
            out[S_BANK, i] = first_order_lag_rate(phi, bank_command(u, v, p[P_MAX_BANK, i]),
                                                  p[P_ROLL_TIME_CONSTANT, i],
                                                  p[P_MAX_ROLL_RATE, i])
    out[S_PSI, i] = psi_rate


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _observer_row(F, state, meas, cs, that, cmd, p, t, out, i):
    """The observer's rates (3.27)-(3.28) of row i (into out[S_XHAT, i] .. out[S_PHIY, i]); 0 in
    a row without the observer and for a lost UAV, as they would stay.

    A loop of its own, with selects of 0.0 and not stores under the row's test or selects of the
    old values: in one loop with ``_rates``' components LLVM needs too many run-time alias checks
    to vectorize it, and a conditional store, or a load of another row of ``out``, keeps a loop
    scalar."""
    v = _applied_inputs(F, state, cmd, p, i)[2]
    dx, dy, dpx, dpy = observer_rates(v, cs[0, i], cs[1, i], meas[0, i], meas[1, i],
                                      state[S_XHAT, i], state[S_YHAT, i], that[0, i], that[1, i],
                                      p[P_K3, i], p[P_K4, i], p[P_GAMMA, i])
    stale = (on(F, "stale") and p[P_STALE_START, i] >= 0.0
             and p[P_STALE_START, i] <= t < p[P_STALE_END, i])
    dpx = 0.0 if stale else dpx                   # stale-estimate fault: phi_hat, hence T_hat,
    dpy = 0.0 if stale else dpy                   # held
    moved = (p[P_OBSERVER, i] > 0.5) & _uav_active(F, p, i, t)
    out[S_XHAT, i] = dx if moved else 0.0
    out[S_YHAT, i] = dy if moved else 0.0
    out[S_PHIX, i] = dpx if moved else 0.0
    out[S_PHIY, i] = dpy if moved else 0.0


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _evasive_target_step(F, state, p, t, v, dt, r0, r1):
    """One exact `evasive_step`, at t, of the target of rows r0 .. r1 - 1 (one run's UAVs) away
    from the nearest of them that flies: its velocity v[V_X, r0], v[V_Y, r0] [m/s]; into
    v[V_MEAN_*] and v[V_NEXT_*] of those rows its mean velocity over the step (displacement /
    dt) and its velocity after it. The target's inertial position is the state's (x_t, y_t), a
    UAV's is x_r + x_t.
    """
    x, y = state[S_TGTX, r0], state[S_TGTY, r0]
    best, ux, uy = math.inf, x, y
    for i in range(r0, r1):
        if _uav_active(F, p, i, t):
            d = math.hypot(state[S_X, i], state[S_Y, i])
            if d < best:
                best, ux, uy = d, state[S_X, i] + x, state[S_Y, i] + y
    nx, ny, nvx, nvy = evasive_step(x, y, v[V_X, r0], v[V_Y, r0], ux, uy, p[P_EVASIVE_RATE, r0],
                                    dt)
    for i in range(r0, r1):
        v[V_MEAN_X, i], v[V_MEAN_Y, i] = (nx - x) / dt, (ny - y) / dt
        v[V_NEXT_X, i], v[V_NEXT_Y, i] = nvx, nvy


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _closed_loop(F, state, meas, noise, cs, that, phase, p, tables, runs, t, env, measure,
                 evaluate, law, lp, cmd, out):
    """One RK4 stage of every row: cos psi, sin psi (``cs``, shared by the laws, the rates and
    the step's record), with the observer the estimate T_hat (3.26) (``that``, shared by the
    laws and the observer's rates), the measurement (``measure``: state + the step's noise),
    the temporal phases the airspeed law (5.8)-(5.9) reads (``phase``), the laws
    (``evaluate``; else the held commands ``cmd``) and the rates into ``out`` (the observer's
    in a loop of their own).

    One loop over the rows per part, each reading a few arrays and writing one: LLVM
    vectorizes each (the laws' and the rates' too, for a law written as docs/laws.md says) with
    few run-time alias checks and no masked stores. A row reads only its own column, and the
    temporal-separation law of row i the phase of the row ahead in its run, so every row gives
    the bits it would give alone."""
    n = state.shape[1]
    for i in range(n):
        cs[1, i], cs[0, i] = poly_sincos(state[S_PSI, i])
    for i in range(n if on(F, "observer") else 0):
        that[0, i], that[1, i] = _assumed_velocity(F, p, state, i)
    for i in range(n if measure else 0):
        _measure(state, noise, meas, i)
    for i in range(n if evaluate and on(F, "temporal") else 0):
        _clock_angle(F, meas, p, phase, i)
    for i in range(n if evaluate and on(F, "temporal") else 0):
        _measured_phase(F, p, tables, runs, phase, i)
    for i in range(n if evaluate and on(F, "temporal") else 0):   # a row's measured distance
        phase[1, i] = hypot(meas[0, i], meas[1, i])               # glibc's hypot, bit for bit
    for i in range(n if evaluate else 0):
        _commands(F, state, meas, cs, that, phase, p, runs, t, law, lp, cmd, i)
    for i in range(n):
        _rates(F, state, meas, cs, cmd, p, t, env, out, i)
    for i in range(n):   # the target's T + W (frozen with a lost UAV): fewer streams a loop
        flying = _uav_active(F, p, i, t)
        out[S_TGTX, i] = env[E_TX, i] + env[E_WX, i] if flying else 0.0
        out[S_TGTY, i] = env[E_TY, i] + env[E_WY, i] if flying else 0.0
    for i in range(n if on(F, "observer") else 0):
        _observer_row(F, state, meas, cs, that, cmd, p, t, out, i)


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _measure(state, noise, meas, i):
    """Row i's measured relative position: the state plus this step's noise [m]."""
    meas[0, i] = state[S_X, i] + noise[0, i]
    meas[1, i] = state[S_Y, i] + noise[1, i]


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _record(F, state, meas, cs, cmd, p, tables, runs, t, t_next, env, full, last, half, out):
    """Signals of every row at time t (``out`` is (R_COUNT, rows)).

    ``full`` False (metrics only, no history kept) fills just what ``_update_metrics`` and
    ``_count_crossings`` read: distance, course error, heading rate, airspeed, activity and,
    with the temporal-separation law, the separation errors; without the running statistics
    (the "stats" part), decay and loss, the heading rate and airspeed only at the ``last`` step.

    The course error is chi_e of (3.4) of the true relative velocity at the true position,
    whatever the law, evaluated when ``full``, at the ``last`` step, and at a UAV's last step
    before it is lost (at ``t_next``): the steps whose |chi_e| the metrics keep as the final
    one; ``half`` (rows,) receives its |tan(chi_e / 2)| (Lemma 3.3, by the half-angle identity:
    no trigonometry) when the decay metric is on; the clock angle and temporal phase are those
    of the mirrored frame with ``P_DIRECTION`` = -1 (the frame the airspeed law (5.8)-(5.9)
    works in).
    """
    n = state.shape[1]
    rates = full or last or _stats(F, p) or on(F, "decay") or on(F, "loss")
    for i in range(n if rates else 0):   # one loop LLVM vectorizes (hypot: numerics)
        _, u_c, v = _applied_inputs(F, state, cmd, p, i)
        actuated = on(F, "actuator") and p[P_ACTUATOR, i] > 0.0
        u = u_c
        if on(F, "lag"):                          # selects, as in ``_rates``
            lag_state = state[S_PSI_RATE, i]
            u = lag_state if (p[P_LAG, i] > 0.0) & (not actuated) else u
        if actuated:                              # a branch, as in ``_rates``
            out[R_BANK, i] = _bank_angle(state, i, u_c, v, p)
            u = coordinated_turn_rate(out[R_BANK, i], v)
        out[R_HEADING_RATE, i] = u
        out[R_AIRSPEED, i] = v
        out[R_DISTANCE, i] = hypot(state[S_X, i], state[S_Y, i])
        out[R_ACTIVE, i] = 1.0 if _uav_active(F, p, i, t) else 0.0
    for i in range(0 if rates else n):   # what the final distance error and the threat read
        out[R_DISTANCE, i] = hypot(state[S_X, i], state[S_Y, i])
        out[R_ACTIVE, i] = 1.0 if _uav_active(F, p, i, t) else 0.0
    for i in range(n if full or last or on(F, "loss") else 0):
        if full or last or not _uav_active(F, p, i, t_next):
            vx, vy = _true_velocity(cs, env, out, i)
            out[R_COURSE_ERROR, i] = course_error_and_rate(state[S_X, i], state[S_Y, i], vx, vy,
                                                           p[P_STANDOFF_RADIUS, i])[0]
    # a select a row, not a store under the row's test: only so does LLVM vectorize the loop
    for i in range(n if on(F, "decay") else 0):
        vx, vy = _true_velocity(cs, env, out, i)
        h = course_error_half_tangent(state[S_X, i], state[S_Y, i], vx, vy,
                                      p[P_STANDOFF_RADIUS, i])
        half[i] = h if p[P_DECAY_RATE, i] > 0.0 else half[i]
    for i in range(n if full or on(F, "separation") else 0):   # libm's atan2: a loop alone
        if full or p[P_SEPARATION, i] != 0.0:
            out[R_CLOCK_ANGLE, i] = math.atan2(p[P_DIRECTION, i] * state[S_Y, i], state[S_X, i])
    for i in range(n if full or on(F, "separation") else 0):
        if not (full or p[P_SEPARATION, i] != 0.0):
            continue
        x, y = state[S_X, i], state[S_Y, i]
        table = tables[runs[i]]
        theta = out[R_CLOCK_ANGLE, i]
        out[R_TEMPORAL_PHASE, i] = temporal_phase(theta, table) if table.shape[0] > 1 else theta
        if not full:
            continue
        tx, ty = _assumed_velocity(F, p, state, i)
        psi = wrap_to_pi(state[S_PSI, i])
        out[R_X, i] = x
        out[R_Y, i] = y
        out[R_PSI, i] = psi
        out[R_HEADING_RATE_COMMAND, i] = cmd[C_HEADING_RATE, i]
        out[R_THAT_X, i] = tx
        out[R_THAT_Y, i] = ty
        out[R_T_X, i] = env[E_TX, i]
        out[R_T_Y, i] = env[E_TY, i]
        out[R_WIND_X, i] = env[E_WX, i]
        out[R_WIND_Y, i] = env[E_WY, i]
        out[R_MEASURED_X, i] = meas[0, i]
        out[R_MEASURED_Y, i] = meas[1, i]
        out[R_TGT_X, i] = state[S_TGTX, i]
        out[R_TGT_Y, i] = state[S_TGTY, i]
        out[R_THREAT_ANGLE, i] = threat_angle(x, y, psi)
        out[R_HEADING_ERROR, i] = wrap_to_pi(psi - desired_course(x, y, psi,
                                                                  p[P_STANDOFF_RADIUS, i]))
    for i in range(n if on(F, "separation") else 0):   # else they stay 0
        out[R_SEPARATION_ERROR, i] = 0.0
        out[R_SPATIAL_ERROR, i] = 0.0
        j = _ahead(F, p, runs, i, t)
        if j >= 0 and p[P_SEPARATION, i] != 0.0 and _uav_active(F, p, i, t):
            out[R_SEPARATION_ERROR, i] = separation_error(
                out[R_TEMPORAL_PHASE, j], out[R_TEMPORAL_PHASE, i], p[P_SEPARATION, i])
            out[R_SPATIAL_ERROR, i] = separation_error(out[R_CLOCK_ANGLE, j], out[R_CLOCK_ANGLE, i],
                                                       p[P_SEPARATION, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _true_velocity(cs, env, sig, i):
    """Row i's true relative velocity (2.5) at its recorded airspeed (``sig[R_AIRSPEED]``) and
    the true T of the step [m/s]."""
    return relative_velocity(sig[R_AIRSPEED, i], cs[0, i], cs[1, i], env[E_TX, i], env[E_TY, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _update_metrics(F, sig, half, p, t, dt, late, last, tan_half0, growth, alive, m):
    """Fold the signals of one step into the streaming metrics (``m`` is (M_COUNT, rows)).

    ``growth`` (rows,) is exp(k2 t) of Lemma 3.3, kept by the caller as a running product;
    ``tan_half0`` (rows,) is |tan(chi_e0 / 2)| of the initial course errors, computed once, and
    ``half`` (rows,) that of this step; the |chi_e| of the ``last`` step (or of a UAV's last step
    before it is lost) is the final one; M_DECAY_RATIO holds the maximum of Lemma 3.3's
    numerator until the run's end (``_decay_ratio``). Rows not ``alive`` (a stopped run of a lane
    block) and lost UAVs are skipped. The running statistics (late means, extremes, saturation,
    effort) are the "stats" part (``STATS_METRICS``); the late step count stays with the
    separation errors, which it divides.
    """
    n = sig.shape[1]
    stats = _stats(F, p)
    for i in range(n):
        ok = _counted(sig, alive, i)
        rd = p[P_STANDOFF_RADIUS, i]
        err = abs(sig[R_DISTANCE, i] - rd)
        m[M_STEPS, i] += 1.0 if ok else 0.0
        m[M_FINAL_DISTANCE_ERROR, i] = err if ok else m[M_FINAL_DISTANCE_ERROR, i]
        m[M_LAST_OUTSIDE, i] = t if ok & (err > 0.05 * rd) else m[M_LAST_OUTSIDE, i]
    for i in range(n if late and (stats or on(F, "separation")) else 0):
        ok = _counted(sig, alive, i)
        m[M_LATE_DISTANCE_ERROR, i] += (abs(sig[R_DISTANCE, i] - p[P_STANDOFF_RADIUS, i]) if ok
                                        else 0.0)
        m[M_LATE_STEPS, i] += 1.0 if ok else 0.0
    for i in range(n if late and on(F, "separation") else 0):   # else the errors stay 0
        ok = _counted(sig, alive, i)
        m[M_LATE_SEPARATION_ERROR, i] += abs(sig[R_SEPARATION_ERROR, i]) if ok else 0.0
        m[M_LATE_SPATIAL_ERROR, i] += abs(sig[R_SPATIAL_ERROR, i]) if ok else 0.0
    for i in range(n if stats else 0):
        ok = _counted(sig, alive, i)
        r = sig[R_DISTANCE, i]
        m[M_MIN_DISTANCE, i] = min(m[M_MIN_DISTANCE, i], r) if ok else m[M_MIN_DISTANCE, i]
        m[M_MAX_DISTANCE, i] = max(m[M_MAX_DISTANCE, i], r) if ok else m[M_MAX_DISTANCE, i]
    for i in range(n if stats else 0):
        ok = _counted(sig, alive, i)
        v = sig[R_AIRSPEED, i]
        m[M_MIN_AIRSPEED, i] = min(m[M_MIN_AIRSPEED, i], v) if ok else m[M_MIN_AIRSPEED, i]
        m[M_MAX_AIRSPEED, i] = max(m[M_MAX_AIRSPEED, i], v) if ok else m[M_MAX_AIRSPEED, i]
    for i in range(n if stats else 0):
        ok = _counted(sig, alive, i)
        u = sig[R_HEADING_RATE, i]
        saturated = abs(u) >= p[P_MAX_HEADING_RATE, i] * (1.0 - 1e-12)
        m[M_SATURATED_STEPS, i] += 1.0 if ok & saturated else 0.0
        m[M_CONTROL_EFFORT, i] += u * u * dt if ok else 0.0
    for i in range(n if on(F, "threat") else 0):
        inside = (p[P_THREAT_RADIUS, i] > 0.0) & (sig[R_DISTANCE, i] < p[P_THREAT_RADIUS, i])
        m[M_EXPOSURE_TIME, i] += dt if _counted(sig, alive, i) & inside else 0.0
    for i in range(n if on(F, "decay") else 0):   # the ratio's numerator (``_decay_ratio``)
        kept = (_counted(sig, alive, i) & (p[P_DECAY_RATE, i] > 0.0) & (tan_half0[i] > 0.0)
                & (half[i] > HALF_TAN_FLOOR))
        peak = max(m[M_DECAY_RATIO, i], half[i] * growth[i])
        m[M_DECAY_RATIO, i] = peak if kept else m[M_DECAY_RATIO, i]
    for i in range(n):
        final = _counted(sig, alive, i) & (last or not _uav_active(F, p, i, t + dt))
        m[M_FINAL_COURSE_ERROR, i] = (abs(sig[R_COURSE_ERROR, i]) if final
                                      else m[M_FINAL_COURSE_ERROR, i])


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _stats(F, p):
    """Whether the block keeps the running statistics: set for a whole batch
    (``simulate_tracking``'s ``running_stats``), so row 0 speaks for the block."""
    return on(F, "stats") and p[P_STATS, 0] > 0.0


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _counted(sig, alive, i):
    """Whether row i's step enters the metrics: its UAV flies and its run has not stopped."""
    return (sig[R_ACTIVE, i] >= 0.5) & alive[i]


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _decay_ratio(F, tan_half0, m):
    """Lemma 3.3's ratio (3.19), max_t |tan(chi_e/2)| e^{k2 t} / |tan(chi_e0/2)|, from the max of its
    numerator (``_update_metrics``): one division a run, not one a step. Division by a positive
    number is monotone in IEEE rounding, so the quotient of the maximum is the maximum of the
    quotients, bit for bit; a row without a denominator (0) kept no step and stays 0."""
    for i in range(m.shape[1] if on(F, "decay") else 0):
        if tan_half0[i] > 0.0:
            m[M_DECAY_RATIO, i] /= tan_half0[i]


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _count_crossings(F, prev_r, sig, p, alive, m):
    """Threat-zone entries and exits between two consecutive steps."""
    for i in range(sig.shape[1]):
        r = sig[R_DISTANCE, i]
        rt = p[P_THREAT_RADIUS, i]
        if rt > 0.0 and alive[i]:
            if prev_r[i] >= rt and r < rt:
                m[M_ENTRIES, i] += 1.0
            elif prev_r[i] < rt and r >= rt:
                m[M_EXITS, i] += 1.0
        prev_r[i] = r


@nb.njit(cache=True, error_model="numpy")
def _sensor_buffers(rate, latency, sensed):
    """Ring buffers of one sensor channel for the block's rows (models/sensors.py), each as long
    as the longest any row needs (row i's rate[i] [Hz] and latency[i] [s]); minimal when the
    block has no [sensors] (``sensed`` False)."""
    n = rate.shape[0]
    cap = 1
    for i in range(n if sensed else 0):
        cap = max(cap, sensor_capacity(rate[i], latency[i]))
    return np.full((n, cap), np.nan), np.zeros((n, cap, 2)), np.zeros((n, 2), dtype=np.int64)


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _sense(p, state, t, gnss, track, windows, held, meas, truth, noise, none, streams, span):
    """[sensors]: the laws' relative position = held GNSS fix of the UAV - held target track.

    The UAV's inertial position is x_r + x_t, the target's x_t (S_TGTX, S_TGTY); each channel
    is a `sample_and_hold` with its rate, latency and noise (draws seeded per run); target-track
    deliveries in the fault dropout window (`windows`) are lost. gnss, track: per channel the
    ring buffers (stamps (N, cap), values (N, cap, 2), counters (N, 2)); held (2, N, 2);
    truth, noise (2,) scratch; none (0, 2), no dropout window; the draws are the run's stream
    (stream k: the run of rows k span .. (k + 1) span - 1), row after row.
    """
    for k in range(state.shape[1] // span):
        for i in range(k * span, (k + 1) * span):
            for c in range(2):
                noise[c] = normal(streams, k, 0.0, 1.0) if p[P_GNSS_NOISE, i] > 0.0 else 0.0
            truth[0] = state[S_X, i] + state[S_TGTX, i]
            truth[1] = state[S_Y, i] + state[S_TGTY, i]
            sample_and_hold(t, truth, noise, gnss[0][i], gnss[1][i], gnss[2][i], held[0, i],
                            p[P_GNSS_RATE, i], p[P_GNSS_LATENCY, i], p[P_GNSS_NOISE, i], none)
            for c in range(2):
                noise[c] = normal(streams, k, 0.0, 1.0) if p[P_TRACK_NOISE, i] > 0.0 else 0.0
            truth[0] = state[S_TGTX, i]
            truth[1] = state[S_TGTY, i]
            sample_and_hold(t, truth, noise, track[0][i], track[1][i], track[2][i], held[1, i],
                            p[P_TRACK_RATE, i], p[P_TRACK_LATENCY, i], p[P_TRACK_NOISE, i], windows)
            meas[0, i] = held[0, i, 0] - held[1, i, 0]
            meas[1, i] = held[0, i, 1] - held[1, i, 1]


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _draw_noise(F, p, t, noise, streams, span):
    """Measurement noise of one step, N(0, sigma^2) per axis (burst: x gain), from the run's
    stream (stream k: the run of rows k span .. (k + 1) span - 1), row after row."""
    if not on(F, "noise"):
        return                  # sigma = 0 in every run: ``noise`` stays zero, nothing is drawn
    for k in range(noise.shape[1] // span):
        for i in range(k * span, (k + 1) * span):
            sigma = p[P_POSITION_NOISE, i]
            start, end = p[P_NOISE_BURST_START, i], p[P_NOISE_BURST_END, i]
            if start >= 0.0 and start <= t < end:
                sigma *= p[P_NOISE_BURST_GAIN, i]
            noise[0, i] = normal(streams, k, 0.0, sigma) if sigma > 0.0 else 0.0
            noise[1, i] = normal(streams, k, 0.0, sigma) if sigma > 0.0 else 0.0


#: A block's scratch arrays (rows n): the RK4 slopes and stage state, what the laws see (``that``:
#: the T of ``_assumed_velocity``; ``phase``: ``_measured_phase``) and command, the step's
#: signals, the metrics' running values, the true T and W per row, the draws dT of T and an
#: evasive target's velocity, which rows still run (and a stopped row's state), the random
#: streams (simulation/streams.py) and the sensors' scratch. ``tmp`` starts as the state: its
#: components outside ``active`` are never integrated.
_Work = namedtuple("_Work", "k1 k2 k3 k4 tmp meas noise cs that phase cmd sig prev_r tan_half0 "
                            "half growth step_growth env du vt alive stopped streams truth draw "
                            "none")


@nb.njit(cache=True, error_model="numpy")
def _block_start(F, state, params, law_params, seeds, metrics, b0, b1):
    """A block's rows in (component, row) layout and its scratch (``_Work``), for ``_advance``:
    the N UAVs of each of the runs b0 .. b1 - 1 (one run, or a lane block), a run's rows
    consecutive, and with one UAV a run the padded rows of ``lane_rows``; the first ``kept``
    rows are written back. Also the state components to integrate (``active``) and the block's
    decisions, [sensors] with their buffers and the dropout window: run b0's (the same in every
    run of a lane block). Compiled once per set of features, whatever the law."""
    span = state.shape[1]                       # rows of one run: its UAVs
    kept = (b1 - b0) * span                     # rows whose results are kept
    n = lane_rows(kept) if span == 1 else kept
    runs = np.empty(n, dtype=np.int64)          # row i is UAV uavs[i] of run runs[i]
    uavs = np.empty(n, dtype=np.int64)
    st = np.empty((S_COUNT, n))
    p = np.empty((P_COUNT, n))
    lp = np.empty((law_params.shape[1], n))      # (K, row): a law reads its column lp[:, i]
    m = np.empty((M_COUNT, n))
    for i in range(n):          # element loops, not slice copies: less to compile per law
        r = min(i, kept - 1)                    # a padded row copies the last run
        runs[i], uavs[i] = b0 + r // span, r % span
        b, u = runs[i], uavs[i]
        for c in range(S_COUNT):
            st[c, i] = state[b, u, c]
        for c in range(P_COUNT):
            p[c, i] = params[b, c]
        if params[b, P_LOSS_UAV] >= 0.0:        # the run's lost UAV as a row of the block
            p[P_LOSS_UAV, i] = i - u + params[b, P_LOSS_UAV]
        for c in range(law_params.shape[1]):
            lp[c, i] = law_params[b, c]
        for c in range(M_COUNT):
            m[c, i] = metrics[b, u, c]
    draws = on(F, "noise") or on(F, "uncertainty") or on(F, "sensors")
    streams = new_streams(n // span if draws else 0)     # one a run
    for k in range(streams[1].shape[0]):
        seed_stream(streams, k, seeds[runs[k * span]])
    work = _Work(np.zeros_like(st), np.zeros_like(st), np.zeros_like(st), np.zeros_like(st),
                 st.copy(), np.empty((2, n)), np.zeros((2, n)), np.empty((2, n)),
                 np.empty((2, n)), np.empty((2, n)), np.empty((C_COUNT, n)),
                 np.zeros((R_COUNT, n)), np.empty(n), np.zeros(n), np.zeros(n), np.ones(n),
                 np.empty(n), np.empty((E_COUNT, n)), np.zeros((2, n)), np.empty((V_COUNT, n)),
                 np.ones(n, dtype=np.bool_), np.empty((S_COUNT, n)), streams,
                 np.empty(2), np.empty(2), np.zeros((0, 2)))
    work.alive[kept:] = False                   # padded rows (lane_rows)
    # State components with non-zero rates in some row: the lag, roll, airspeed and observer
    # components only when on (a component with zero rates integrates to itself).
    lag = roll = speed_lag = observer = False
    for i in range(n):
        lag = lag or p[P_LAG, i] > 0.0
        roll = roll or (p[P_ACTUATOR, i] > 0.0 and p[P_ROLL_TIME_CONSTANT, i] > 0.0)
        speed_lag = speed_lag or p[P_AIRSPEED_TIME_CONSTANT, i] > 0.0
        observer = observer or p[P_OBSERVER, i] > 0.5
    active = np.empty(5 + lag + roll + speed_lag + 4 * observer, dtype=np.int64)
    active[0], active[1], active[2], active[3], active[4] = S_X, S_Y, S_PSI, S_TGTX, S_TGTY
    n_on = 5
    if lag:
        active[n_on] = S_PSI_RATE
        n_on += 1
    if roll:
        active[n_on] = S_BANK
        n_on += 1
    if speed_lag:
        active[n_on] = S_AIRSPEED
        n_on += 1
    if observer:    # element stores: a slice store compiles Numba's shape-mismatch error, ~4 s cold
        active[n_on], active[n_on + 1] = S_XHAT, S_YHAT
        active[n_on + 2], active[n_on + 3] = S_PHIX, S_PHIY
    sensors = on(F, "sensors") and p[P_SENSORS, 0] > 0.0
    gnss = _sensor_buffers(p[P_GNSS_RATE], p[P_GNSS_LATENCY], sensors)
    track = _sensor_buffers(p[P_TRACK_RATE], p[P_TRACK_LATENCY], sensors)
    windows = np.empty((1 if p[P_DROPOUT_START, 0] >= 0.0 else 0, 2))
    if windows.shape[0] > 0:
        windows[0, 0], windows[0, 1] = p[P_DROPOUT_START, 0], p[P_DROPOUT_END, 0]
    held = np.empty((2, n, 2))                     # GNSS, target track: true values at t = 0
    for i in range(n):
        held[1, i, 0], held[1, i, 1] = st[S_TGTX, i], st[S_TGTY, i]
        held[0, i, 0] = st[S_X, i] + held[1, i, 0]
        held[0, i, 1] = st[S_Y, i] + held[1, i, 1]
    return kept, st, p, lp, m, runs, uavs, work, active, sensors, gnss, track, windows, held


@nb.njit(cache=True, error_model="numpy")
def _block_end(F, state, metrics, kept, st, m, runs, uavs, work):
    """Lemma 3.3's ratio, and a block's final state and metrics (``_block_start``'s rows, the
    first ``kept``) written back to its runs."""
    _decay_ratio(F, work.tan_half0, m)
    for i in range(kept):
        for c in range(S_COUNT):
            state[runs[i], uavs[i], c] = st[c, i] if work.alive[i] else work.stopped[c, i]
        for c in range(M_COUNT):
            metrics[runs[i], uavs[i], c] = m[c, i]


# Compiled (and cached) once per heading law and set of features: ``law`` is a ``HeadingLaw``,
# whose Numba type names the law, and ``call_command`` inlines its command (control.law); ``F``
# a ``Features`` (simulation/features.py). Called from Python (``_simulate_blocks``), not from a
# compiled caller: Numba links a callee into its caller's module and optimises and emits it
# there again, about a tenth of a law's compile time each (docs/performance.md).
@nb.njit(cache=True, error_model="numpy", _nrt=False, nogil=True)
def _advance(law, F, span, st, p, lp, m, runs, tables, dists, work, active, sensors, gnss, track,
             windows, held, dt, n_steps, record_every, rec, uavs, status, fail):
    """The step loop of a block (``_block_start``: runs of ``span`` rows, their UAVs), without
    reference counting: every array it touches is allocated by the caller. Writes the records,
    status (0 ok, 1 non-finite) and failure (t, UAV) of the block's runs.

    Each run draws from its own stream, seeded with its seed; the step's decisions (hold,
    dropout, whether [sensors] and an evasive target are on) are its first row's: a lane block
    has the same decisions in every run (``lane_eligible``). An evasive target flees the
    nearest UAV of its run. A run whose state turns non-finite stops, all its UAVs (masked out
    of the metrics and records); the block's other runs go on.

    dists[b]: (n_steps + 1, D_COUNT) per step the wind's change dW (simulation/wind.py) and the
    target velocity's change dV (simulation/target.py) [m/s], or (0, D_COUNT) for a constant
    wind and target: the true T of a step is T + dV - dW, the wind W + dW.
    """
    (k1, k2, k3, k4, tmp, meas, noise, cs, that, phase, cmd, sig, prev_r, tan_half0, half, growth,
     step_growth, env, du, vt, alive, stopped, streams, truth, draw, none) = work
    n = st.shape[1]
    for i in range(n):
        step_growth[i] = math.exp(p[P_DECAY_RATE, i] * dt)
    evasive = on(F, "evasive") and p[P_EVASIVE_RATE, 0] > 0.0   # the target flees the nearest UAV
    for i in range(n):
        vt[V_X, i], vt[V_Y, i] = p[P_EVASIVE_VX, i], p[P_EVASIVE_VY, i]
    hold_steps = int(p[P_HOLD_STEPS, 0]) if on(F, "hold") else 0
    varying = on(F, "uncertainty") or on(F, "world") or on(F, "evasive")   # T, W change per step
    late = late_start(n_steps)
    i_rec = 0
    slopes = (k1, k2, k3, k4)
    for step in range(n_steps + 1):
        t = step * dt
        for k in range(streams[1].shape[0] if on(F, "uncertainty") else 0):   # k: a run's stream
            a = p[P_VELOCITY_UNCERTAINTY, k * span]
            if a > 0.0 and step % max(int(p[P_UNCERTAINTY_STEPS, k * span]), 1) == 0:
                dx, dy = uniform(streams, k, -a, a), uniform(streams, k, -a, a)
                for i in range(k * span, (k + 1) * span):     # the run's rows
                    du[0, i], du[1, i] = dx, dy
        for r0 in range(0, n if evasive else 0, span):      # a target a run
            _evasive_target_step(F, st, p, t, vt, dt, r0, r0 + span)
        for i in range(n if varying or step == 0 else 0):   # else constant over the run
            env[E_TX, i] = p[P_TX, i] + du[0, i]
            env[E_TY, i] = p[P_TY, i] + du[1, i]
            env[E_WX, i], env[E_WY, i] = p[P_WIND_X, i], p[P_WIND_Y, i]
            if on(F, "world") and dists.shape[1] > 0:
                b = runs[i]
                env[E_TX, i] += dists[b, step, D_TARGET_X] - dists[b, step, D_WIND_X]
                env[E_TY, i] += dists[b, step, D_TARGET_Y] - dists[b, step, D_WIND_Y]
                env[E_WX, i] += dists[b, step, D_WIND_X]
                env[E_WY, i] += dists[b, step, D_WIND_Y]
            if evasive:   # its mean velocity over the step
                env[E_TX, i] += vt[V_MEAN_X, i] - (p[P_TX, i] + p[P_WIND_X, i])
                env[E_TY, i] += vt[V_MEAN_Y, i] - (p[P_TY, i] + p[P_WIND_Y, i])
        sample = hold_steps == 0 or step % hold_steps == 0
        dropped = (on(F, "dropout") and p[P_DROPOUT_START, 0] >= 0.0
                   and p[P_DROPOUT_START, 0] <= t < p[P_DROPOUT_END, 0])
        measure = sample and not dropped and not sensors    # else the held or sensed one
        if sensors:
            _sense(p, st, t, gnss, track, windows, held, meas, truth, draw, none, streams, span)
        elif measure:
            _draw_noise(F, p, t, noise, streams, span)
        _closed_loop(F, st, meas, noise, cs, that, phase, p, tables, runs, t, env, measure, sample,
                     law, lp, cmd, k1)
        last = step == n_steps - 1
        _record(F, st, meas, cs, cmd, p, tables, runs, t, t + dt, env,
                record_every > 0 or step == 0, last, half, sig)
        if step == 0:
            for i in range(n):
                prev_r[i] = sig[R_DISTANCE, i]
                # the ratio's denominator: 0 (metric off) when chi_e0 is round-off
                tan_half0[i] = half[i] if half[i] > HALF_TAN_FLOOR else 0.0
        if on(F, "threat"):
            _count_crossings(F, prev_r, sig, p, alive, m)
        if step < n_steps:
            _update_metrics(F, sig, half, p, t, dt, step >= late, last, tan_half0, growth, alive, m)
            for i in range(n if on(F, "decay") else 0):
                growth[i] *= step_growth[i]
        if record_every > 0 and step % record_every == 0 and i_rec < rec.shape[0]:
            for i in range(n):
                for k in range(R_COUNT if alive[i] else 0):
                    rec[i_rec, runs[i], uavs[i], k] = sig[k, i]
            i_rec += 1
        if step == n_steps:
            break
        # Between samples (hold) the laws and the measurement stay as they are; without hold,
        # every stage re-measures (noise of this step) and re-evaluates the laws.
        hold = hold_steps > 0 or dropped or sensors
        for s in range(3):      # stages 2-4: from st + h k_s at t + h (one inlined stage copy)
            h = dt if s == 2 else 0.5 * dt
            rk4_stage(st, slopes[s], h, tmp, active)
            _closed_loop(F, tmp, meas, noise, cs, that, phase, p, tables, runs, t + h, env,
                         not hold, not hold, law, lp, cmd, slopes[s + 1])
        rk4_update(st, k1, k2, k3, k4, dt, active)
        for i in range(n if evasive else 0):
            vt[V_X, i], vt[V_Y, i] = vt[V_NEXT_X, i], vt[V_NEXT_Y, i]
        if all_finite(st, active):
            continue
        for i in range(n):
            if alive[i] and not all_finite(st[:, i:i + 1], active):
                for j in range(i - uavs[i], i - uavs[i] + span):   # the run's rows stop
                    alive[j] = False
                    for c in range(S_COUNT):
                        stopped[c, j] = st[c, j]
                status[runs[i]], fail[runs[i], 0], fail[runs[i], 1] = 1, t + dt, uavs[i]
        if not alive.any():
            break


def lane_blocks(n_runs, threads, n_uavs=1):
    """Number B of lane blocks for ``n_runs`` runs of ``n_uavs`` UAVs (``block_bounds``): about
    LANES rows each, B a multiple of ``threads`` (one run each if there are no more runs), so
    that the threads share the rows evenly."""
    if n_runs <= threads:
        return n_runs
    blocks = (n_runs * n_uavs + LANES - 1) // LANES
    return (blocks + threads - 1) // threads * threads


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def block_bounds(k, blocks, n_runs, lanes):
    """Runs [b0, b1) of block k of ``blocks``. With ``lanes`` and at least LANE_WIDTH runs a
    block, the bounds are multiples of LANE_WIDTH, so that only the last block has a scalar
    remainder; else the runs are shared evenly (block k: k n / B to (k + 1) n / B - 1)."""
    unit = LANE_WIDTH if lanes and n_runs >= LANE_WIDTH * blocks else 1
    units = (n_runs + unit - 1) // unit
    return (min(n_runs, unit * (k * units // blocks)),
            min(n_runs, unit * ((k + 1) * units // blocks)))


@nb.njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def lane_rows(n):
    """Rows a lane block of ``n`` runs computes: ``n``, or ``n`` padded up to a multiple of
    LANE_WIDTH when 3 or more rows would run scalar (LANE_WIDTH). A padded row copies the
    block's last run and is never alive: nothing of it is kept."""
    r = n % LANE_WIDTH
    return n + LANE_WIDTH - r if r >= 3 else n


def _simulate_blocks(k0, k1, law, features, lanes, blocks, state, params, law_params, tables,
                     dists, seeds, dt, n_steps, record_every, rec, metrics, status, fail):
    """Blocks k0 .. k1 - 1 of ``simulate_tracking_batch``, one after the other (``block_bounds``:
    runs b0 .. b1 - 1 each)."""
    for k in range(k0, k1):
        b0, b1 = block_bounds(k, blocks, state.shape[0], lanes)
        (kept, st, p, lp, m, runs, uavs, work, active, sensors, gnss, track, windows,
         held) = _block_start(features, state, params, law_params, seeds, metrics, b0, b1)
        _advance(law, features, state.shape[1], st, p, lp, m, runs, tables, dists, work, active,
                 sensors, gnss, track, windows, held, dt, n_steps, record_every, rec, uavs, status,
                 fail)
        _block_end(features, state, metrics, kept, st, m, runs, uavs, work)


def simulate_tracking_batch(law, features, lanes, blocks, state, params, law_params, tables,
                            dists, seeds, dt, n_steps, record_every, rec, metrics, status, fail):
    """Integrate B independent runs in place, the blocks shared out over the threads
    (``over_threads``): with ``lanes`` (``lane_eligible``) blocks of about LANES rows, the UAVs
    of runs in lockstep (``block_bounds``), else one run per block.

    law: the ``HeadingLaw``; law_params (B, K) its parameter rows; features: the parts of the
    closed loop some run uses (``batch_features``); blocks: ``lane_blocks`` with lanes, else B;
    state (B, N, S_COUNT) initial -> final; params (B, P_COUNT); tables (B, n_table);
    dists (B, n_steps + 1, D_COUNT) wind and target changes, or (B, 0, D_COUNT);
    seeds (B,) int64; rec (T_rec, B, N, R_COUNT); metrics (B, N, M_COUNT), initialised by the
    caller; status (B,) int64, 0 on entry; fail (B, 2): time [s] and UAV of a non-finite state.
    """
    over_threads(_simulate_blocks, blocks, law, features, lanes, blocks, state, params,
                 law_params, tables, dists, seeds, dt, n_steps, record_every, rec, metrics,
                 status, fail)


# --- Python driver ---------------------------------------------------------------------------

SIGNALS = {  # name: (record index, unit, description)
    "x_r": (R_X, "m", "relative position x (UAV - target)"),
    "y_r": (R_Y, "m", "relative position y"),
    "heading": (R_PSI, "rad", "heading psi"),
    "heading_rate": (R_HEADING_RATE, "rad/s", "applied heading rate u"),
    "airspeed": (R_AIRSPEED, "m/s", "applied airspeed v"),
    "distance": (R_DISTANCE, "m", "distance r to the target"),
    "course_error": (R_COURSE_ERROR, "rad", "relative course error chi_e, eq. (3.4)"),
    "velocity_estimate_x": (R_THAT_X, "m/s", "T_x used by the laws (estimate or assumed)"),
    "velocity_estimate_y": (R_THAT_Y, "m/s", "T_y used by the laws"),
    "velocity_x": (R_T_X, "m/s", "true moving-target velocity T_x"),
    "velocity_y": (R_T_Y, "m/s", "true moving-target velocity T_y"),
    "target_x": (R_TGT_X, "m", "target inertial position x"),
    "target_y": (R_TGT_Y, "m", "target inertial position y"),
    "clock_angle": (R_CLOCK_ANGLE, "rad", "clock angle theta"),
    "temporal_phase": (R_TEMPORAL_PHASE, "rad", "temporal phase tau, eq. (5.4)"),
    "separation_error": (R_SEPARATION_ERROR, "rad", "temporal separation error, eq. (5.6)"),
    "spatial_error": (R_SPATIAL_ERROR, "rad", "spatial separation error Delta theta_i"),
    "threat_angle": (R_THREAT_ANGLE, "rad", "angle gamma of Fig. 4.1"),
    "heading_error": (R_HEADING_ERROR, "rad", "heading error psi_e, eq. (4.6)"),
    "active": (R_ACTIVE, "-", "1 while the UAV is flying"),
    "heading_rate_command": (R_HEADING_RATE_COMMAND, "rad/s", "commanded heading rate psi'_c of the heading law"),
    "wind_x": (R_WIND_X, "m/s", "wind W_x felt by the UAV (mean, drift, gust, turbulence)"),
    "wind_y": (R_WIND_Y, "m/s", "wind W_y felt by the UAV"),
    "bank": (R_BANK, "rad", "bank angle phi (with [actuator]; else from psi', below)"),
    "measured_x_r": (R_MEASURED_X, "m", "x_r as the laws see it (measurement held)"),
    "measured_y_r": (R_MEASURED_Y, "m", "y_r as the laws see it"),
}

_AIRSPEED_LAWS = {"constant": AIRSPEED_CONSTANT, "temporal_separation": AIRSPEED_TEMPORAL}


def parameter_row(config):
    """The kernel's parameter vector (P_COUNT,) of one run, from a ``TrackingConfig``."""
    c = config
    p = np.zeros(P_COUNT)
    v_lo, v_hi = c.uav.airspeed_range
    tx, ty = c.world.moving_target_velocity
    p[P_AIRSPEED], p[P_MIN_AIRSPEED], p[P_MAX_AIRSPEED] = c.uav.airspeed, v_lo, v_hi
    p[P_MAX_HEADING_RATE] = c.uav.max_heading_rate
    p[P_STANDOFF_RADIUS] = c.guidance.standoff_radius
    p[P_DIRECTION] = c.control.direction_sign
    p[P_TX], p[P_TY] = tx, ty
    p[P_STATS] = 1.0
    p[P_WIND_X], p[P_WIND_Y] = c.world.wind_velocity
    if c.estimation.mode == "known":
        p[P_TX_ASSUMED], p[P_TY_ASSUMED] = tx, ty
    p[P_OBSERVER] = 1.0 if c.estimation.mode == "observer" else 0.0
    p[P_K3] = p[P_K4] = c.estimation.position_gain
    p[P_GAMMA] = c.estimation.adaptation_gain
    p[P_TSTAR] = c.estimation.velocity_bound
    p[P_LAG] = c.uav.heading_rate_lag
    p[P_POSITION_NOISE] = c.noise.position_noise_std
    p[P_VELOCITY_UNCERTAINTY] = c.noise.velocity_uncertainty
    p[P_UNCERTAINTY_STEPS] = max(1, int(round(c.noise.velocity_uncertainty_period / c.dt)))
    p[P_THREAT_RADIUS] = c.control.threat_radius
    p[P_AIRSPEED_LAW] = _AIRSPEED_LAWS[c.control.airspeed_law]
    p[P_AIRSPEED_MARGIN] = c.control.airspeed_margin
    p[P_SEPARATION] = c.desired_separation
    p[P_HOLD_STEPS] = c.hold_steps
    speed = math.hypot(tx, ty)
    if c.control.law.name == "saturated" and speed < c.uav.airspeed:
        p[P_DECAY_RATE] = course_error_decay_rate(c.control.law_params.gain, c.uav.airspeed, speed,
                                                  c.guidance.standoff_radius)
    f = c.faults
    p[P_DROPOUT_START], p[P_DROPOUT_END] = (f.dropout.start, f.dropout.end) if f.dropout else (-1, -1)
    if f.noise_burst:
        p[P_NOISE_BURST_START], p[P_NOISE_BURST_END] = f.noise_burst.start, f.noise_burst.end
        p[P_NOISE_BURST_GAIN] = f.noise_burst.gain
    else:
        p[P_NOISE_BURST_START] = p[P_NOISE_BURST_END] = -1.0
    p[P_LOSS_UAV], p[P_LOSS_TIME] = (f.uav_loss.uav, f.uav_loss.time) if f.uav_loss else (-1, 0)
    p[P_STALE_START], p[P_STALE_END] = ((f.stale_estimate.start, f.stale_estimate.end)
                                        if f.stale_estimate else (-1.0, -1.0))
    if c.sensors is not None:
        s, every_step = c.sensors, 1.0 / c.dt
        p[P_SENSORS] = 1.0
        p[P_GNSS_RATE] = s.gnss_rate_hz if s.gnss_rate_hz is not None else every_step
        p[P_GNSS_LATENCY], p[P_GNSS_NOISE] = s.gnss_latency_s, s.gnss_noise_std
        p[P_TRACK_RATE] = s.target_rate_hz if s.target_rate_hz is not None else every_step
        p[P_TRACK_LATENCY], p[P_TRACK_NOISE] = s.target_latency_s, s.target_noise_std
    if c.actuator is not None:
        a = c.actuator
        p[P_ACTUATOR], p[P_ROLL_TIME_CONSTANT] = 1.0, a.roll_time_constant
        p[P_MAX_ROLL_RATE], p[P_MAX_BANK] = a.roll_rate_limit, a.max_bank
        p[P_AIRSPEED_TIME_CONSTANT] = a.airspeed_time_constant
    if c.target is not None and c.target.motion == "evasive":
        p[P_EVASIVE_RATE] = c.target.max_turn_rate
        p[P_EVASIVE_VX], p[P_EVASIVE_VY] = c.target.velocity
    return p


def aligned_heading(x_r, y_r, airspeed, standoff_radius, tx, ty, direction=1.0):
    """Heading psi0 whose relative course equals chi_d of (3.1), by (5.3) [rad] (broadcasts);
    ``direction`` -1: of the clockwise orbit (the mirror image)."""
    y = direction * np.asarray(y_r, float)
    chi_d = desired_course_u(np.asarray(x_r, float), y, 0.0, standoff_radius)
    return direction * orbit_desired_heading_u(chi_d, airspeed, tx, direction * ty)


def initial_poses(config):
    """(N, 3) initial (x_r, y_r, psi) of the scenario's UAVs.

    With ``n_uavs`` != len(uavs), N starts are spread evenly on the circle through the first
    UAV's start (clock angles theta_0 - 2 pi k / N: followers behind the leader on the
    counter-clockwise orbit of (3.1); + 2 pi k / N clockwise), headings aligned by (5.3).
    """
    c = config
    tx, ty = c.world.moving_target_velocity
    v0, rd = c.uav.airspeed, c.guidance.standoff_radius
    d = c.control.direction_sign
    if c.uav_count == len(c.uavs):
        xy = np.array([u.position for u in c.uavs], dtype=float)
        heads = [u.heading for u in c.uavs]
    else:
        x0, y0 = c.uavs[0].position
        r0, th0 = math.hypot(x0, y0), math.atan2(y0, x0)
        th = th0 - d * 2.0 * math.pi * np.arange(c.uav_count) / c.uav_count
        xy = np.column_stack([r0 * np.cos(th), r0 * np.sin(th)])
        heads = ["aligned"] * c.uav_count
    aligned = aligned_heading(xy[:, 0], xy[:, 1], v0, rd, tx, ty, d)
    psi = np.array([aligned[i] if h == "aligned" else h for i, h in enumerate(heads)], dtype=float)
    return np.column_stack([xy, psi])


def _scheduled_target(config):
    """True for a [target] whose motion is known in advance (all but evasive, which the kernel
    steps itself from the UAV's position: P_EVASIVE_RATE)."""
    return config.target is not None and config.target.motion != "evasive"


def _world_changes(configs, params, seeds, dt, n_steps):
    """(B, n_steps + 1, D_COUNT) per-run wind and target changes; (B, 0, D_COUNT) if none varies."""
    if not any(c.world.varying_wind or _scheduled_target(c) for c in configs):
        return np.zeros((len(configs), 0, D_COUNT))
    out = np.zeros((len(configs), n_steps + 1, D_COUNT))
    for b, (c, p, s) in enumerate(zip(configs, params, seeds)):
        if c.world.varying_wind:
            out[b, :, D_WIND_X:D_WIND_Y + 1] = wind_disturbance(c.world, p[P_AIRSPEED], dt,
                                                                n_steps, s)
        if _scheduled_target(c):
            out[b, :, D_TARGET_X:D_TARGET_Y + 1] = target_velocity_change(
                c.target, c.world.target_velocity, dt, n_steps, s)
    return out


#: The optional parts of the closed loop, compiled in by group: a group is in when some run of
#: the batch uses one of its parts (a few compilations per law, not one per combination).
_NOISE_PARTS = ("noise", "uncertainty", "dropout", "hold", "loss")
_WORLD_PARTS = ("world", "sensors", "evasive")
PART_GROUPS = (("decay",), ("observer", "stale"), _NOISE_PARTS,
               ("temporal", "separation", "threat"), ("lag",), ("actuator", "airspeed_lag"),
               _WORLD_PARTS, ("stats",))
#: The metric slots of the running statistics (the "stats" part of ``_update_metrics``): NaN
#: when a caller leaves them out (``simulate_tracking``'s ``running_stats``).
STATS_METRICS = (M_LATE_DISTANCE_ERROR, M_SATURATED_STEPS, M_MIN_DISTANCE, M_MAX_DISTANCE,
                 M_MIN_AIRSPEED, M_MAX_AIRSPEED, M_CONTROL_EFFORT)


def batch_features(params, dists):
    """The ``Features`` of a batch: the groups of optional parts (``PART_GROUPS``) that some
    run of ``params`` (B, P_COUNT) uses, "world" when ``dists`` holds per-step changes."""
    p = params
    used = {
        "observer": p[:, P_OBSERVER] > 0.5, "lag": p[:, P_LAG] > 0.0,
        "actuator": p[:, P_ACTUATOR] > 0.0, "airspeed_lag": p[:, P_AIRSPEED_TIME_CONSTANT] > 0.0,
        "temporal": p[:, P_AIRSPEED_LAW] == AIRSPEED_TEMPORAL,
        "separation": p[:, P_SEPARATION] != 0.0, "threat": p[:, P_THREAT_RADIUS] > 0.0,
        "decay": p[:, P_DECAY_RATE] > 0.0, "noise": p[:, P_POSITION_NOISE] > 0.0,
        "uncertainty": p[:, P_VELOCITY_UNCERTAINTY] > 0.0, "hold": p[:, P_HOLD_STEPS] > 0.0,
        "dropout": p[:, P_DROPOUT_START] >= 0.0, "stale": p[:, P_STALE_START] >= 0.0,
        "loss": p[:, P_LOSS_UAV] >= 0.0, "sensors": p[:, P_SENSORS] > 0.0,
        "evasive": p[:, P_EVASIVE_RATE] > 0.0, "stats": p[:, P_STATS] > 0.0,
    }
    used["world"] = np.array([dists.shape[1] > 0])
    return Features([name for group in PART_GROUPS if any(used[n].any() for n in group)
                     for name in group])


#: Every optional part: what a batch compiles in with STANDOFF_COMPILE_ALL_PARTS=1.
ALL_PARTS = Features([name for group in PART_GROUPS for name in group])


def compiled_features(used):
    """The parts a batch compiles in: the groups it uses (``used``, ``batch_features``), or
    ``ALL_PARTS`` when the environment sets STANDOFF_COMPILE_ALL_PARTS=1: one compilation per
    law instead of a few, each run a little slower (the test suite's choice: it is mostly
    compilation). A run's bits do not depend on it (tests/simulation/test_features.py)."""
    return ALL_PARTS if os.environ.get("STANDOFF_COMPILE_ALL_PARTS") == "1" else used


#: Parameters of a step's decisions, which a block takes from its first run.
_BLOCK_DECISIONS = (P_HOLD_STEPS, P_DROPOUT_START, P_DROPOUT_END, P_SENSORS)


def lane_eligible(params):
    """True when the runs of a batch (``params`` (B, P_COUNT)) can advance in lockstep, about
    LANES rows a block (a run's UAVs its consecutive rows): the same decisions of a step (hold,
    dropout window, [sensors] on or off, an evasive target or not) in every run. Noise,
    velocity uncertainty, the sensors' buffers, an evasive target's velocity, a UAV loss and a
    varying world are per run: each run draws from its own stream, reads its own series and
    loses its own UAV at its own time."""
    p = params
    evasive = p[:, P_EVASIVE_RATE] > 0.0
    same = all(np.all(p[:, c] == p[0, c]) for c in _BLOCK_DECISIONS)
    return same and np.all(evasive == evasive[0])


def simulate_tracking(config, poses=None, params=None, record=True, seeds=None, configs=None,
                      decay_metric=True, running_stats=True):
    """Simulate a tracking scenario, one run or a batch; returns a ``SimulationResult``.

    Parameters
    ----------
    config : TrackingConfig
    poses : (B, N, 3) initial (x_r [m], y_r [m], psi [rad]) per run; default the scenario's
        own starts as one run.
    params : (B, P_COUNT) parameter rows, default ``parameter_row(config)`` for every run
        (campaigns vary T, w_max, ... per run by editing columns).
    record : record signals every ``config.record_every`` steps (False: metrics and final
        state only, memory O(B N)).
    seeds : (B,) run seeds; default ``run_seeds(config.seed, B)``.
    configs : B per-run ``TrackingConfig`` (e.g. ``config.model_copy(update=...)`` per case),
        instead of ``params``; ``config`` still gives the time grid and the law choices. Every
        run flies ``config``'s heading law (one compiled command per batch), each with its own
        parameters.
    decay_metric : False leaves out Lemma 3.3's decay ratio, ~7 % of a ch3.s1 step
        (``lemma33_decay_ratio_max`` is then NaN), for a caller that does not read it; the other
        metrics keep their bits.
    running_stats : False leaves out the running statistics (``STATS_METRICS``: the late mean
        distance error, saturated fraction, extreme distances and airspeeds, control effort;
        then NaN), for a caller that reads only the final errors, the steps, the settle time,
        the threat zone's and separation metrics; these keep their bits.
    """
    law = config.control.law
    if configs is not None:
        if any(c.control.law is not law for c in configs):
            raise ValueError("every run of a batch flies the same heading law "
                             f"(config's '{config.control.heading_law}')")
        params = np.stack([parameter_row(c) for c in configs])
        law_params = np.stack([c.control.law_params.row() for c in configs])
    if poses is None:
        poses = initial_poses(config)[None]
    poses = np.asarray(poses, dtype=float)
    n_runs, n_uav = poses.shape[0], poses.shape[1]
    if params is None:
        params = np.tile(parameter_row(config), (n_runs, 1))
    params = np.array(params, dtype=float)  # a copy: the caller's rows stay as they are
    if not decay_metric:
        params[:, P_DECAY_RATE] = 0.0
    params[:, P_STATS] = 1.0 if running_stats else 0.0   # whatever the caller's rows say
    if configs is None:
        law_params = np.tile(config.control.law_params.row(), (n_runs, 1))
    state = np.zeros((n_runs, n_uav, S_COUNT))
    state[:, :, S_X] = state[:, :, S_XHAT] = poses[:, :, 0]
    state[:, :, S_Y] = state[:, :, S_YHAT] = poses[:, :, 1]
    state[:, :, S_PSI] = poses[:, :, 2]
    state[:, :, S_PSI_RATE] = 0.0
    state[:, :, S_AIRSPEED] = params[:, None, P_AIRSPEED]   # the airspeed state starts at v0
    if config.control.airspeed_law == "temporal_separation":   # one table a distinct orbit
        orbits = [(p[P_STANDOFF_RADIUS], p[P_AIRSPEED], p[P_TX], p[P_DIRECTION] * p[P_TY])
                  for p in params]
        by_orbit = {orbit: temporal_phase_table(*orbit) for orbit in dict.fromkeys(orbits)}
        tables = np.stack([by_orbit[orbit] for orbit in orbits])
    else:
        tables = np.zeros((n_runs, 1))
    if seeds is None:
        seeds = run_seeds(config.seed, n_runs)
    n_steps, every = config.n_steps, config.record_every
    dists = _world_changes(configs if configs is not None else [config] * n_runs, params, seeds,
                           config.dt, n_steps)
    n_rec = n_steps // every + 1 if record else 0
    rec = np.zeros((n_rec, n_runs, n_uav, R_COUNT))
    metrics = np.zeros((n_runs, n_uav, M_COUNT))
    for k in (M_MIN_DISTANCE, M_MIN_AIRSPEED):
        metrics[:, :, k] = np.inf
    for k in (M_MAX_DISTANCE, M_MAX_AIRSPEED):
        metrics[:, :, k] = -np.inf
    metrics[:, :, M_LAST_OUTSIDE] = -1.0
    status = np.zeros(n_runs, dtype=np.int64)
    fail = np.full((n_runs, 2), np.nan)
    features = batch_features(params, dists)
    lanes = lane_eligible(params)
    blocks = lane_blocks(n_runs, nb.get_num_threads(), n_uav) if lanes else n_runs
    simulate_tracking_batch(law, compiled_features(features), lanes, blocks, state, params,
                            np.ascontiguousarray(law_params), tables, dists,
                            np.ascontiguousarray(seeds, dtype=np.int64), config.dt, n_steps,
                            every if record else 0, rec, metrics, status, fail)
    if not decay_metric:
        metrics[:, :, M_DECAY_RATIO] = np.nan
    if not running_stats:
        metrics[:, :, list(STATS_METRICS)] = np.nan
    signals = {name: Signal(name, unit, rec[:, :, :, idx], desc)
               for name, (idx, unit, desc) in SIGNALS.items()}
    if config.actuator is None:      # the bank of the coordinated turn that flies psi'
        signals["bank"] = Signal("bank", "rad", np.arctan(
            rec[:, :, :, R_AIRSPEED] * rec[:, :, :, R_HEADING_RATE] / STANDARD_GRAVITY),
            "bank angle phi = atan(v psi' / g) of the coordinated turn (the roll state with [actuator])")
    final = {"x_r": state[:, :, S_X], "y_r": state[:, :, S_Y], "heading": state[:, :, S_PSI],
             "target_x": state[:, :, S_TGTX], "target_y": state[:, :, S_TGTY]}
    return SimulationResult(t=np.arange(n_rec) * every * config.dt, signals=signals,
                            metrics=_named_metrics(metrics, config, poses), status=status,
                            dt=config.dt, duration=n_steps * config.dt,
                            failure=failure_records(status, fail, state, STATE_NAMES), final=final)


STATE_NAMES = ("x_r", "y_r", "heading", "heading_rate", "x_hat", "y_hat", "phi_x_hat", "phi_y_hat",
               "target_x", "target_y", "bank", "airspeed")   # the S_* components, in order


def _named_metrics(m, config, poses):
    """The kernel's metric sums (B, N, M_COUNT) as named (B, N) metrics (SI units in the names).

    ``settle_time_s`` is the first time after which |r - r_d| stays within 5 % of r_d (NaN: not
    settled by the end); late means are over the late window (``result.LATE_FRACTION``).
    """
    dt, duration = config.dt, config.n_steps * config.dt
    late_steps = np.maximum(m[..., M_LATE_STEPS], 1.0)
    last_out = m[..., M_LAST_OUTSIDE]
    settle = np.where(last_out < 0, 0.0, np.where(last_out >= duration - 1.5 * dt, np.nan,
                                                  last_out + dt))
    return {
        "final_distance_error_m": m[..., M_LATE_DISTANCE_ERROR] / late_steps,
        "settle_time_s": settle,
        "saturated_fraction": m[..., M_SATURATED_STEPS] / np.maximum(m[..., M_STEPS], 1.0),
        "min_distance_m": m[..., M_MIN_DISTANCE],
        "max_distance_m": m[..., M_MAX_DISTANCE],
        "exposure_time_s": m[..., M_EXPOSURE_TIME],
        "threat_zone_entries": m[..., M_ENTRIES],
        "threat_zone_exits": m[..., M_EXITS],
        "final_temporal_separation_error_rad": m[..., M_LATE_SEPARATION_ERROR] / late_steps,
        "final_spatial_separation_error_rad": m[..., M_LATE_SPATIAL_ERROR] / late_steps,
        "min_airspeed_m_s": m[..., M_MIN_AIRSPEED],
        "max_airspeed_m_s": m[..., M_MAX_AIRSPEED],
        "lemma33_decay_ratio_max": m[..., M_DECAY_RATIO],
        "final_abs_distance_error_m": m[..., M_FINAL_DISTANCE_ERROR],
        "final_abs_course_error_rad": m[..., M_FINAL_COURSE_ERROR],
        "control_effort_rad2_s": m[..., M_CONTROL_EFFORT],
        "steps": m[..., M_STEPS],
        "initial_x_r_m": poses[:, :, 0], "initial_y_r_m": poses[:, :, 1],
        "initial_heading_rad": poses[:, :, 2],
    }
