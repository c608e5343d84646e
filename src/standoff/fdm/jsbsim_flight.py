"""The 6-DOF closed loop: a guidance law flies JSBSim aircraft through this package's inner loops.

Rates: JSBSim and the inner loops step at ``fdm.rate_hz``; the guidance law, the observer
(3.25)-(3.28) and the recording run every ``fdm.steps_per_guidance``-th step, holding their
outputs (bank and airspeed setpoints) in between.

Frames: the scenario's frame is the local flat-earth east-north frame at ``fdm.origin`` (x east,
y north, headings counter-clockwise from east); JSBSim's geodetic position is converted to it by
pymap3d (``geodetic2enu``), and JSBSim's true heading (clockwise from north) to psi = pi/2 - psi_N.
The target starts at the origin and moves at ``world.target_velocity``; the mean wind
``world.wind_velocity`` and the milspec Dryden turbulence are JSBSim's own atmosphere
(``atmosphere/wind-*-fps``, ``atmosphere/turb-type``), so the turbulence is JSBSim's, not ours.
"""

import math
import os
import time
from dataclasses import dataclass

import numpy as np

from ..control.actuator import bank_command
from ..control.airspeed import follower_airspeed
from ..control.law import Observation
from ..errors import InputError
from ..estimators.target_velocity import bounded_estimate, observer_rates
from ..guidance.standoff import course_error_and_rate
from ..guidance.temporal_phase import separation_error, temporal_phase, temporal_phase_table
from ..models.kinematics import constrain_inputs
from ..numerics import saturate, wrap_to_pi
from ..simulation.result import STATUS_NONFINITE, STATUS_OK, Signal, SimulationResult
from .airspeed_hold import throttle
from .aircraft import load_aircraft
from .altitude_hold import elevator
from .bank_hold import aileron
from .turn_coordination import rudder

FT = 0.3048                 # [m] per foot
#: JSBSim's turbulence model index of the MIL-F-8785C / MIL-HDBK-1797 Dryden form (FGWinds ttMilspec).
TURBULENCE_MILSPEC = 3

EXTRA_MISSING = ("fdm.engine = 'jsbsim' needs the optional extra 'fdm': "
                 "pip install 'standoff[fdm]' (jsbsim, pymap3d); or run with "
                 "--set fdm.engine='\"kinematic\"'")


class FdmExtraMissing(InputError):
    """The optional extra ``standoff[fdm]`` is not installed; one line naming it."""


def require_extra():
    """Import jsbsim and pymap3d, or raise ``FdmExtraMissing``; returns (jsbsim, pymap3d)."""
    try:
        import jsbsim
        import pymap3d
    except ImportError:
        raise FdmExtraMissing(EXTRA_MISSING) from None
    return jsbsim, pymap3d


#: Recorded signals: name -> (unit, description); arrays (T, 1, N).
SIGNALS = {
    "x_r": ("m", "relative position x (UAV - target), east"),
    "y_r": ("m", "relative position y, north"),
    "heading": ("rad", "heading psi, counter-clockwise from east"),
    "heading_rate": ("rad/s", "flown heading rate psi' (JSBSim psidot, counter-clockwise)"),
    "heading_rate_command": ("rad/s", "law's heading rate after (2.2)'s saturation"),
    "airspeed": ("m/s", "true airspeed"),
    "airspeed_command": ("m/s", "airspeed hold's setpoint: v0 or (5.8)-(5.9)"),
    "distance": ("m", "distance r to the target"),
    "course_error": ("rad", "relative course error chi_e of (3.4), flown relative velocity"),
    "velocity_estimate_x": ("m/s", "T_x used by the law (estimate or assumed)"),
    "velocity_estimate_y": ("m/s", "T_y used by the law"),
    "velocity_x": ("m/s", "true moving-target velocity T_x"),
    "velocity_y": ("m/s", "true moving-target velocity T_y"),
    "target_x": ("m", "target position x, east"),
    "target_y": ("m", "target position y, north"),
    "bank": ("rad", "bank angle phi, JSBSim sign (right wing down > 0)"),
    "bank_command": ("rad", "bank command -atan(V u / g), clipped to the bank limit"),
    "altitude": ("m", "altitude above mean sea level"),
    "sideslip": ("rad", "side-slip angle beta"),
    "throttle": ("-", "throttle command"),
}


@dataclass
class _Loops:
    """Integrator states of one aircraft's four inner loops."""

    bank: float = 0.0
    sideslip: float = 0.0
    pitch: float = 0.0
    airspeed: float = 0.0


def _silence_outputs(fdm):
    """Turn off the model's own <output> elements (c172x's writes JSBout172B.csv) and point their
    files at the null device: run_ic() creates them, in the working folder, even when off."""
    fdm.disable_output()
    n = 0
    while fdm.set_output_filename(n, os.devnull):
        n += 1


def _new_aircraft(jsbsim, pymap3d, sc, model, pose, seed):
    """An initialised FGFDMExec flying ``model`` from pose (x, y [m], psi [rad]) at the scenario's
    initial altitude and airspeed, engine running, atmosphere set."""
    f = sc.fdm
    jsbsim.FGJSBBase().debug_lvl = 0    # static; before FGFDMExec, which prints a banner above 0
    fdm = jsbsim.FGFDMExec(None)
    if not fdm.load_model(model.jsbsim_model):
        raise RuntimeError(f"JSBSim could not load aircraft '{model.jsbsim_model}'")
    _silence_outputs(fdm)
    fdm.set_dt(1.0 / f.rate_hz)
    lat, lon, alt = pymap3d.enu2geodetic(pose[0], pose[1], f.initial_altitude, f.origin[0],
                                         f.origin[1], 0.0)
    airspeed = f.initial_airspeed or sc.uav.airspeed
    wind_x, wind_y = sc.world.wind_velocity
    # run_ic() resets the atmosphere's wind: the aircraft starts with the ground velocity
    # v e_psi + W (zero side-slip in the air mass) and the wind is set after it.
    for name, value in {"simulation/randomseed": seed,
                        "ic/lat-geod-deg": lat, "ic/long-gc-deg": lon, "ic/h-sl-ft": alt / FT,
                        "ic/psi-true-deg": math.degrees(0.5 * math.pi - pose[2]),
                        "ic/vn-fps": (airspeed * math.sin(pose[2]) + wind_y) / FT,
                        "ic/ve-fps": (airspeed * math.cos(pose[2]) + wind_x) / FT,
                        "ic/vd-fps": 0.0}.items():
        fdm[name] = value
    fdm.run_ic()
    atmosphere = {"atmosphere/wind-north-fps": wind_y / FT, "atmosphere/wind-east-fps": wind_x / FT}
    if f.turbulence_severity > 0:
        atmosphere.update({"atmosphere/turb-type": TURBULENCE_MILSPEC,
                           "atmosphere/turbulence/milspec/severity": f.turbulence_severity,
                           "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps":
                               f.wind_speed_at_6m / FT})
    for name, value in atmosphere.items():
        fdm[name] = value
    fdm.set_dt(0.0)                 # one frozen step: the air data see the wind at t = 0
    fdm.run()
    fdm.set_dt(1.0 / f.rate_hz)
    fdm["propulsion/set-running"] = -1
    fdm["fcs/throttle-cmd-norm"] = model.airspeed_hold.trim_throttle
    return fdm


def _inner_loops(fdm, model, loops, bank_cmd, altitude_cmd, airspeed_cmd, dt):
    """Set the four surfaces from the setpoints (one FDM step); returns the throttle."""
    da, loops.bank = aileron(model.bank_hold, bank_cmd, fdm["attitude/phi-rad"],
                             fdm["velocities/p-rad_sec"], loops.bank, dt)
    dr, loops.sideslip = rudder(model.turn_coordination, fdm["aero/beta-rad"], loops.sideslip, dt)
    de, loops.pitch = elevator(model.altitude_hold, altitude_cmd, fdm["position/h-sl-meters"],
                               fdm["velocities/h-dot-fps"] * FT, fdm["attitude/theta-rad"],
                               fdm["velocities/q-rad_sec"], loops.pitch, dt)
    th, loops.airspeed = throttle(model.airspeed_hold, airspeed_cmd,
                                  fdm["velocities/vt-fps"] * FT, loops.airspeed, dt)
    fdm["fcs/aileron-cmd-norm"] = da
    fdm["fcs/rudder-cmd-norm"] = dr
    fdm["fcs/elevator-cmd-norm"] = de
    fdm["fcs/throttle-cmd-norm"] = th
    return th


def _assumed_velocity(est, observer, t_x, t_y):
    """(T_x, T_y) the law uses [m/s]: the true T (``estimation.mode = "known"``), zero, or the
    observer's bounded estimate (3.26) from its state ``observer`` (x_hat, y_hat, phi_x, phi_y)."""
    if est.mode == "known":
        return t_x, t_y
    if est.mode == "zero":
        return 0.0, 0.0
    return (bounded_estimate(observer[2], est.velocity_bound),
            bounded_estimate(observer[3], est.velocity_bound))


def _airspeed_commands(sc, x_r, y_r, table):
    """Airspeed setpoints (N,) [m/s]: v0, or the leader's (5.8) and the followers' (5.9) on the
    temporal phases of the measured positions (UAV i - 1 ahead of i), limited by (2.2)."""
    v0 = sc.uav.airspeed
    out = np.full(x_r.shape, v0)
    if sc.control.airspeed_law != "temporal_separation":
        return out
    d = sc.control.direction_sign
    tau = [temporal_phase(math.atan2(d * y, x), table) for x, y in zip(x_r, y_r)]
    v_min, v_max = sc.uav.airspeed_range
    for i in range(1, x_r.size):
        dtau = separation_error(tau[i - 1], tau[i], sc.desired_separation)
        v = follower_airspeed(v0, sc.control.airspeed_margin, dtau, math.hypot(x_r[i - 1], y_r[i - 1]),
                              math.hypot(x_r[i], y_r[i]), sc.guidance.standoff_radius)
        out[i] = constrain_inputs(v, 0.0, v_min, v_max, 1.0)[0]
    return out


def fly_jsbsim(sc, poses, progress=True):
    """Fly scenario ``sc`` (an ``FdmScenario``) on JSBSim from ``poses`` (N, 3) of (x, y [m],
    psi [rad]); returns a ``SimulationResult`` (one run, N UAVs, ``SIGNALS`` at the guidance
    rate) whose ``metrics`` hold ``wall_time_s`` (1,) [s], the flight loop's wall-clock time,
    and whose ``final`` holds the last recorded x_r, y_r, heading, bank, altitude (1, N)."""
    from tqdm import tqdm

    jsbsim, pymap3d = require_extra()
    f = sc.fdm
    model = load_aircraft(f.aircraft)
    law = sc.control.law
    prm = sc.control.law_params.row()
    d = sc.control.direction_sign
    n = poses.shape[0]
    every = f.steps_per_guidance
    dt, dt_g = 1.0 / f.rate_hz, every / f.rate_hz
    n_rec = int(round(sc.duration / dt_g)) + 1
    seeds = np.random.SeedSequence(sc.seed).generate_state(n)
    fdms = [_new_aircraft(jsbsim, pymap3d, sc, model, poses[i], int(seeds[i] % 2**31))
            for i in range(n)]
    loops = [_Loops() for _ in range(n)]
    rec = {name: np.full((n_rec, 1, n), np.nan) for name in SIGNALS}
    heading = poses[:, 2].astype(float).copy()
    observer = np.zeros((n, 4))                        # (x_hat, y_hat, phi_x_hat, phi_y_hat)
    observer[:, :2] = poses[:, :2]
    bank_cmd, airspeed_cmd = np.zeros(n), np.full(n, sc.uav.airspeed)
    tgt_vx, tgt_vy = sc.world.target_velocity
    t_x, t_y = sc.world.moving_target_velocity
    rd, est = sc.guidance.standoff_radius, sc.estimation
    table = (temporal_phase_table(rd, sc.uav.airspeed, t_x, t_y)
             if sc.control.airspeed_law == "temporal_separation" else None)
    status = STATUS_OK
    failure = None
    law.compile()                       # before the clock: the wall time is the flight's
    start = time.perf_counter()
    for k in tqdm(range(n_rec), desc=sc.id, unit="step", unit_scale=every * dt,
                  disable=None if progress else True, leave=False):
        t = k * dt_g
        tx_pos, ty_pos = tgt_vx * t, tgt_vy * t
        enu = np.array([pymap3d.geodetic2enu(fdm["position/lat-geod-deg"], fdm["position/long-gc-deg"],
                                             fdm["position/h-sl-meters"], f.origin[0], f.origin[1],
                                             0.0) for fdm in fdms])
        x_r, y_r = enu[:, 0] - tx_pos, enu[:, 1] - ty_pos
        airspeed_cmd = _airspeed_commands(sc, x_r, y_r, table)
        for i, fdm in enumerate(fdms):
            heading[i] += wrap_to_pi(0.5 * math.pi - fdm["attitude/psi-rad"] - heading[i])
            v = fdm["velocities/vt-fps"] * FT
            that_x, that_y = _assumed_velocity(est, observer[i], t_x, t_y)
            cos_psi, sin_psi = math.cos(heading[i]), math.sin(heading[i])
            obs = Observation(x_r[i], d * y_r[i], d * heading[i], cos_psi, d * sin_psi, v,
                              that_x, d * that_y, t, rd, sc.uav.max_heading_rate,
                              sc.control.threat_radius)
            u = saturate(d * law.command(obs, prm), sc.uav.max_heading_rate)
            bank_cmd[i] = -bank_command(u, v, model.bank_limit)
            if est.mode == "observer":
                observer[i] += dt_g * np.array(observer_rates(
                    v, cos_psi, sin_psi, x_r[i], y_r[i], observer[i][0], observer[i][1], that_x,
                    that_y, est.position_gain, est.position_gain, est.adaptation_gain))
            chi_e, _ = course_error_and_rate(x_r[i], y_r[i], fdm["velocities/v-east-fps"] * FT - tgt_vx,
                                             fdm["velocities/v-north-fps"] * FT - tgt_vy, rd)
            row = {"x_r": x_r[i], "y_r": y_r[i], "heading": heading[i],
                   "heading_rate": -fdm["velocities/psidot-rad_sec"], "heading_rate_command": u,
                   "airspeed": v, "airspeed_command": airspeed_cmd[i],
                   "distance": math.hypot(x_r[i], y_r[i]), "course_error": chi_e,
                   "velocity_estimate_x": that_x, "velocity_estimate_y": that_y,
                   "velocity_x": t_x, "velocity_y": t_y, "target_x": tx_pos, "target_y": ty_pos,
                   "bank": fdm["attitude/phi-rad"], "bank_command": bank_cmd[i],
                   "altitude": fdm["position/h-sl-meters"], "sideslip": fdm["aero/beta-rad"],
                   "throttle": fdm["fcs/throttle-cmd-norm"]}
            for name, value in row.items():
                rec[name][k, 0, i] = value
            if status == STATUS_OK and not all(math.isfinite(x) for x in row.values()):
                status = STATUS_NONFINITE
                failure = {"run": 0, "uav": i, "time_s": t, "state": row}
        if status != STATUS_OK or k == n_rec - 1:
            break
        for _ in range(every):
            for i, fdm in enumerate(fdms):
                _inner_loops(fdm, model, loops[i], bank_cmd[i], f.initial_altitude,
                             airspeed_cmd[i], dt)
                fdm.run()
    wall = time.perf_counter() - start
    t = np.arange(n_rec) * dt_g
    signals = {name: Signal(name, unit, rec[name], desc) for name, (unit, desc) in SIGNALS.items()}
    last = np.nonzero(np.isfinite(rec["x_r"][:, 0, 0]))[0][-1]
    final = {name: rec[name][last] for name in ("x_r", "y_r", "heading", "bank", "altitude")}
    return SimulationResult(t=t, signals=signals, metrics={"wall_time_s": np.array([wall])},
                            status=np.array([status]), dt=dt, duration=sc.duration,
                            failure=[failure], final=final)


def hold_flight(sc, bank_command, duration):
    """Fly the first aircraft of ``sc`` from its start with the inner loops holding the bank
    ``bank_command(t)`` [rad, JSBSim sign], ``fdm.initial_altitude`` and ``uav.airspeed`` for
    ``duration`` [s], without a guidance law (the inner loops' own tests and tuning).

    Returns name -> (T,) arrays at the FDM rate: ``t`` [s], ``bank`` [rad], ``heading`` [rad]
    (counter-clockwise from east, unwrapped), ``heading_rate`` [rad/s] (JSBSim psidot, the same
    sign), ``airspeed`` [m/s], ``altitude`` [m], ``sideslip`` [rad] and ``ground_velocity``
    (T, 2) [m/s] (east, north).
    """
    from ..simulation.tracking import initial_poses

    jsbsim, pymap3d = require_extra()
    model = load_aircraft(sc.fdm.aircraft)
    fdm = _new_aircraft(jsbsim, pymap3d, sc, model, initial_poses(sc)[0], sc.seed)
    loops = _Loops()
    dt = 1.0 / sc.fdm.rate_hz
    n = int(round(duration / dt)) + 1
    out = {name: np.empty(n) for name in ("t", "bank", "heading", "heading_rate", "airspeed",
                                          "altitude", "sideslip")}
    out["ground_velocity"] = np.empty((n, 2))
    for k in range(n):
        t = k * dt
        out["t"][k] = t
        out["bank"][k] = fdm["attitude/phi-rad"]
        out["heading"][k] = 0.5 * math.pi - fdm["attitude/psi-rad"]
        out["heading_rate"][k] = -fdm["velocities/psidot-rad_sec"]
        out["airspeed"][k] = fdm["velocities/vt-fps"] * FT
        out["altitude"][k] = fdm["position/h-sl-meters"]
        out["sideslip"][k] = fdm["aero/beta-rad"]
        out["ground_velocity"][k] = (fdm["velocities/v-east-fps"] * FT,
                                     fdm["velocities/v-north-fps"] * FT)
        _inner_loops(fdm, model, loops, bank_command(t), sc.fdm.initial_altitude, sc.uav.airspeed, dt)
        fdm.run()
    out["heading"] = np.unwrap(out["heading"])
    return out
