"""The guidance node: a heading law flown through an autopilot in GUIDED mode.

At every guidance tick (a fixed rate on the autopilot's clock, ``time_boot_ms`` of ATTITUDE and
GLOBAL_POSITION_INT) the node builds the law's ``Observation`` from the telemetry in the local
ENU frame (``frames``), evaluates the law, saturates it at w_max as the simulator does (2.2) and
commands the coordinated-turn bank of that heading rate,

    psi' = K g tan(phi) / V  ->  phi = -atan(V u / (K g))

(the minus: psi is counter-clockwise, a positive MAVLink roll turns clockwise; K = 1 is the
coordinated turn, ``turn_rate_per_bank`` a measured one, docs/flying.md), as a roll-only
SET_ATTITUDE_TARGET; each tick re-sends it, well within ArduPlane's 3 s timeout.

Safety: a lost link (no time-stamped telemetry for ``link_timeout_s`` of wall time), a stale position (no
GLOBAL_POSITION_INT for ``stale_position_s`` of autopilot time) or a non-finite law output hands
control back to the autopilot's own LOITER (a mode change, logged); the node never sends a NaN.
If the autopilot leaves GUIDED by itself (pilot, failsafe), the node stops commanding.
"""

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..control.law import Observation
from ..estimators.target_velocity import bounded_estimate, observer_rates
from .frames import LocalFrame, enu_from_ned, heading_from_yaw, wind_from_report
from .link import CommandError, mavlink
from .parser import GUIDANCE_RATE_HZ

log = logging.getLogger("standoff.mavlink")

GRAVITY = 9.80665           # [m/s^2]
#: Roll targets time out after this on ArduPlane (mode_guided.cpp) [s].
ROLL_TARGET_TIMEOUT_S = 3.0
#: The mode control is handed back to.
HAND_BACK_MODE = "LOITER"


class NodeConfig(BaseModel):
    """Rates and time-outs of the node."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    guidance_rate_hz: float = Field(GUIDANCE_RATE_HZ, ge=2.0 / ROLL_TARGET_TIMEOUT_S, le=50.0)  # [Hz]
    turn_rate_per_bank: float = Field(1.0, gt=0.0, le=2.0)   # K of psi' = K g tan(phi) / V [-]
    telemetry_rate_hz: float = Field(20.0, gt=0.0, le=100.0)   # requested message rate [Hz]
    stale_position_s: float = Field(1.0, gt=0.0)   # autopilot time without a position [s]
    link_timeout_s: float = Field(3.0, gt=0.0)     # wall time without any message [s]
    ack_timeout_s: float = Field(3.0, gt=0.0)      # wall time for a COMMAND_ACK [s]
    arm_timeout_s: float = Field(120.0, gt=0.0)    # wall time to pass the pre-arm checks [s]
    takeoff_altitude_m: float = Field(40.0, gt=0.0)  # height above home ending the takeoff [m]
    takeoff_timeout_s: float = Field(120.0, gt=0.0)  # wall time to reach it [s]


@dataclass
class Position:
    """One GLOBAL_POSITION_INT: time_boot_ms, latitude, longitude [deg], altitude AMSL and
    above home [m], local velocity (x, y) [m/s]."""

    time_ms: int
    latitude: float
    longitude: float
    altitude: float
    relative_altitude: float
    velocity: tuple

    @classmethod
    def of(cls, msg):
        return cls(msg.time_boot_ms, msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3,
                   msg.relative_alt * 1e-3, enu_from_ned(msg.vx * 1e-2, msg.vy * 1e-2))


@dataclass
class Telemetry:
    """The latest of each message from the autopilot (``system``), and the positions of the
    other systems (a target by its system id)."""

    system: int
    time_ms: int | None = None        # the autopilot's clock: latest time_boot_ms [ms]
    clock_wall: float = field(default_factory=time.monotonic)  # wall time it last advanced [s]
    position: Position | None = None
    roll: float = math.nan            # [rad], MAVLink sign (right wing down > 0)
    yaw: float = math.nan             # [rad] from north
    airspeed: float = math.nan        # VFR_HUD [m/s]
    wind: tuple | None = None         # WIND as local (x, y) [m/s]; None until reported
    mode: int | None = None           # HEARTBEAT custom_mode
    armed: bool = False
    others: dict = field(default_factory=dict)   # system id -> Position

    def update(self, msg):
        kind, src = msg.get_type(), msg.get_srcSystem()
        if src != self.system:
            if kind == "GLOBAL_POSITION_INT":
                self.others[src] = Position.of(msg)
            return
        if kind in ("ATTITUDE", "GLOBAL_POSITION_INT") and \
                (self.time_ms is None or msg.time_boot_ms > self.time_ms):
            self.time_ms, self.clock_wall = msg.time_boot_ms, time.monotonic()
        if kind == "GLOBAL_POSITION_INT":
            self.position = Position.of(msg)
        elif kind == "ATTITUDE":
            self.roll, self.yaw = msg.roll, msg.yaw
        elif kind == "VFR_HUD":
            self.airspeed = msg.airspeed
        elif kind == "WIND":
            self.wind = wind_from_report(msg.direction, msg.speed)
        elif kind == "HEARTBEAT" and msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID:
            self.mode = msg.custom_mode
            self.armed = bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)


@dataclass(frozen=True)
class VirtualTarget:
    """A target that exists only in the node: ``start`` (x, y) [m] in the local frame at
    autopilot time ``start_ms``, moving at ``velocity`` (x, y) [m/s] (the scenario's)."""

    start: tuple
    velocity: tuple
    start_ms: int

    def state(self, telemetry, frame):
        """(x, y, v_x, v_y) [m, m/s] at the telemetry's time."""
        t = (telemetry.time_ms - self.start_ms) * 1e-3
        return (self.start[0] + self.velocity[0] * t, self.start[1] + self.velocity[1] * t,
                *self.velocity)


@dataclass(frozen=True)
class RemoteTarget:
    """Another MAVLink system, by its GLOBAL_POSITION_INT (as ArduPilot's Follow library)."""

    system: int

    def state(self, telemetry, frame):
        """(x, y, v_x, v_y) [m, m/s], or None before its first position."""
        p = telemetry.others.get(self.system)
        if p is None:
            return None
        x, y, _ = frame.to_local(p.latitude, p.longitude, p.altitude)
        return (x, y, *p.velocity)


@dataclass
class VelocityObserver:
    """Observer (3.25)-(3.28) of T, integrated (Euler) at the guidance ticks; state
    (x_hat, y_hat, phi_x_hat, phi_y_hat) from the first measured relative position, T_hat = 0."""

    position_gain: float
    adaptation_gain: float
    velocity_bound: float
    state: tuple | None = None

    def estimate(self, airspeed, heading, x_r, y_r, dt):
        """T_hat (x, y) [m/s] after a step of ``dt`` [s] with this tick's measurement."""
        if self.state is None:
            self.state = (x_r, y_r, 0.0, 0.0)
        rates = observer_rates(airspeed, math.cos(heading), math.sin(heading), x_r, y_r,
                               self.state[0], self.state[1], *self._bounded(),
                               self.position_gain, self.position_gain, self.adaptation_gain)
        self.state = tuple(s + dt * r for s, r in zip(self.state, rates))
        return self._bounded()

    def _bounded(self):
        """T_hat (3.26) of the current state [m/s]."""
        return (bounded_estimate(self.state[2], self.velocity_bound),
                bounded_estimate(self.state[3], self.velocity_bound))


#: Columns of the flight log, with units (timeseries.csv).
LOG_COLUMNS = {
    "t": "s", "x": "m", "y": "m", "target_x": "m", "target_y": "m", "x_r": "m", "y_r": "m",
    "distance": "m", "heading": "rad", "heading_rate": "rad/s", "airspeed": "m/s",
    "velocity_x": "m/s", "velocity_y": "m/s", "heading_rate_command": "rad/s",
    "roll_command": "rad", "roll": "rad", "altitude": "m",
}


@dataclass
class Flight:
    """What the node flew: one row per guidance tick (``LOG_COLUMNS``), the events, and why it
    ended (``status``: "completed", "handed back: ...", "left GUIDED: ...")."""

    rows: list = field(default_factory=list)
    events: list = field(default_factory=list)
    status: str = "not started"

    def event(self, t, text, level=logging.INFO):
        log.log(level, "t = %.1f s: %s", t, text)
        self.events.append({"t_s": round(t, 3), "event": text})

    def columns(self):
        """{name: (T,) array} of the log."""
        data = np.array(self.rows, dtype=float).reshape(-1, len(LOG_COLUMNS))
        return {name: data[:, k] for k, name in enumerate(LOG_COLUMNS)}


class GuidanceNode:
    """Flies ``law`` (a ``HeadingLaw``, parameter row ``prm``) about ``target`` through ``link``.

    scenario : the tracking scenario (r_d, w_max, r_t, airspeed, estimation, direction).
    """

    def __init__(self, link, telemetry, scenario, law, prm, target, frame, config=NodeConfig()):
        self.link, self.telemetry, self.sc = link, telemetry, scenario
        self.law, self.prm, self.target, self.frame, self.config = law, prm, target, frame, config
        self.direction = scenario.control.direction_sign
        est = scenario.estimation
        self.observer = (VelocityObserver(est.position_gain, est.adaptation_gain,
                                          est.velocity_bound) if est.mode == "observer" else None)
        self.flight = Flight()
        self._start_ms = self._last = None

    def relative_velocity_input(self, target_velocity, airspeed, heading, x_r, y_r, dt):
        """T the law is given [m/s]: target velocity - reported wind ("known"), zero, or the
        observer's estimate."""
        mode = self.sc.estimation.mode
        if mode == "zero":
            return 0.0, 0.0
        if mode == "observer":
            return self.observer.estimate(airspeed, heading, x_r, y_r, dt)
        wx, wy = self.telemetry.wind or (0.0, 0.0)
        return target_velocity[0] - wx, target_velocity[1] - wy

    def heading_rate(self, x_r, y_r, heading, airspeed, tx, ty, t):
        """The law's command u [rad/s] (not saturated; mirrored for a clockwise orbit)."""
        d = self.direction
        obs = Observation(float(x_r), float(d * y_r), float(d * heading), math.cos(heading),
                          float(d * math.sin(heading)), float(airspeed), float(tx), float(d * ty),
                          float(t), float(self.sc.guidance.standoff_radius),
                          float(self.sc.uav.max_heading_rate), float(self.sc.control.threat_radius))
        return d * self.law.command(obs, self.prm)

    def tick(self):
        """One guidance step at the telemetry's time; False when the node has stopped."""
        tm, now = self.telemetry, self.telemetry.time_ms
        t = (now - self._start_ms) * 1e-3
        if tm.position is None or now - tm.position.time_ms > self.config.stale_position_s * 1e3:
            return self.hand_back(t, "stale position: no GLOBAL_POSITION_INT for "
                                     f"{self.config.stale_position_s:g} s of autopilot time")
        if tm.mode != self.link.modes.get("GUIDED"):
            self.flight.status = f"left GUIDED: autopilot in mode {tm.mode}"
            self.flight.event(t, self.flight.status, logging.WARNING)
            return False
        state = self.target.state(tm, self.frame)
        if state is None:
            return self.hand_back(t, f"no position of target system {self.target.system}")
        p = tm.position
        x, y, _ = self.frame.to_local(p.latitude, p.longitude, p.altitude)
        x_r, y_r = x - state[0], y - state[1]
        heading = heading_from_yaw(tm.yaw)
        airspeed = tm.airspeed if tm.airspeed > 0.0 else self.sc.uav.airspeed
        dt = 0.0 if self._last is None else t - self._last[0]
        measured_rate = math.nan if not dt else \
            math.remainder(heading - self._last[1], 2.0 * math.pi) / dt   # nan: no tick before
        tx, ty = self.relative_velocity_input(state[2:], airspeed, heading, x_r, y_r, dt)
        u = self.heading_rate(x_r, y_r, heading, airspeed, tx, ty, t)
        if not math.isfinite(u):
            return self.hand_back(t, f"law {self.law.name} gave a non-finite command ({u})")
        w_max = self.sc.uav.max_heading_rate
        u = min(max(u, -w_max), w_max)                       # (2.2)
        roll = -math.atan(airspeed * u / (self.config.turn_rate_per_bank * GRAVITY))
        self.link.send_roll(now, roll)
        self._last = (t, heading)
        self.flight.rows.append((t, x, y, state[0], state[1], x_r, y_r, math.hypot(x_r, y_r),
                                 heading, measured_rate, airspeed, tx, ty, u, roll, tm.roll,
                                 p.relative_altitude))
        return True

    def hand_back(self, t, reason):
        """Give control to the autopilot's LOITER (logged); False: the node has stopped."""
        self.flight.status = f"handed back: {reason}"
        self.flight.event(t, self.flight.status, logging.WARNING)
        self._loiter(t, f"autopilot in {HAND_BACK_MODE}")
        return False

    def _loiter(self, t, done):
        """Set the hand-back mode; log ``done``, or that it was not confirmed."""
        try:
            self.link.set_mode(HAND_BACK_MODE, self.config.ack_timeout_s)
            self.flight.event(t, done)
        except CommandError as err:
            self.flight.event(t, f"{HAND_BACK_MODE} not confirmed: {err}", logging.ERROR)

    def run(self, duration, on_tick=None):
        """Guide for ``duration`` [s] of autopilot time (after ``prepare``: in GUIDED, with
        telemetry), then hand back; ``on_tick(t)`` after each tick. Returns the ``Flight``."""
        period_ms = 1e3 / self.config.guidance_rate_hz
        self._start_ms = next_ms = self.telemetry.time_ms
        self.flight.status = "running"
        while not self._silent():
            now = self.telemetry.time_ms
            if now < next_ms:
                self.link.recv(timeout=0.1)
                continue
            if not self.tick():
                return self.flight
            t = (now - self._start_ms) * 1e-3
            if on_tick is not None:
                on_tick(t)
            if t >= duration:
                self.flight.status = "completed"
                self._loiter(t, f"duration reached; autopilot in {HAND_BACK_MODE}")
                return self.flight
            next_ms = max(next_ms + period_ms, now + 0.5 * period_ms)   # no burst after a gap
        return self.flight

    def _silent(self):
        """True (and handed back) when the autopilot's clock has not advanced for
        ``link_timeout_s`` of wall time."""
        if time.monotonic() - self.telemetry.clock_wall < self.config.link_timeout_s:
            return False
        t = 0.0 if self._start_ms is None else (self.telemetry.time_ms - self._start_ms) * 1e-3
        self.hand_back(t, f"lost link: no telemetry for {self.config.link_timeout_s:g} s")
        return True


def prepare(link, telemetry, airspeed, config=NodeConfig()):
    """Telemetry streams, takeoff if disarmed, GUIDED, the scenario's airspeed: each through
    the autopilot's own command with its ACK checked (CommandError otherwise). Returns the
    local frame, about the aircraft's position when GUIDED is set."""
    for message_id in (mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, mavlink.MAVLINK_MSG_ID_ATTITUDE,
                       mavlink.MAVLINK_MSG_ID_VFR_HUD, mavlink.MAVLINK_MSG_ID_WIND):
        link.set_message_rate(message_id, config.telemetry_rate_hz, config.ack_timeout_s)
    _wait(link, lambda: (telemetry.position is not None and telemetry.mode is not None
                         and math.isfinite(telemetry.yaw)), config.takeoff_timeout_s,
          "no GLOBAL_POSITION_INT (no position fix?), ATTITUDE or HEARTBEAT")
    if not telemetry.armed:
        link.set_mode("TAKEOFF", config.ack_timeout_s)
        _arm(link, config)
        _wait(link, lambda: telemetry.position.relative_altitude >= config.takeoff_altitude_m,
              config.takeoff_timeout_s, lambda: (
                  f"takeoff did not reach {config.takeoff_altitude_m:g} m in "
                  f"{config.takeoff_timeout_s:g} s (at {telemetry.position.relative_altitude:.1f} m,"
                  f" mode {telemetry.mode}, {'armed' if telemetry.armed else 'disarmed'})"))
    link.set_mode("GUIDED", config.ack_timeout_s)
    _wait(link, lambda: telemetry.mode == link.modes["GUIDED"], config.ack_timeout_s,
          "the autopilot acknowledged GUIDED but does not report it")
    # ArduPlane takes an airspeed only in GUIDED or AUTO
    link.command(mavlink.MAV_CMD_DO_CHANGE_SPEED, (0, airspeed, -1), config.ack_timeout_s)
    p = telemetry.position
    return LocalFrame(p.latitude, p.longitude, p.altitude)


def _arm(link, config):
    """Arm, retrying while the pre-arm checks refuse, until ``arm_timeout_s``."""
    deadline = time.monotonic() + config.arm_timeout_s
    while True:
        try:
            return link.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,), config.ack_timeout_s)
        except CommandError as err:
            if time.monotonic() >= deadline:
                raise CommandError(f"arming: {err} for {config.arm_timeout_s:g} s") from None
        _wait(link, lambda: False, 1.0, None)


def _wait(link, done, timeout, failure):
    """Read the link until ``done()`` or ``timeout`` [s] of wall time; on the time-out,
    CommandError(failure), a text or a function giving it (None: just return)."""
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() >= deadline:
            if failure is None:
                return
            raise CommandError(failure() if callable(failure) else failure)
        link.recv(timeout=0.1)
