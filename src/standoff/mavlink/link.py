"""The MAVLink connection to one autopilot: commands with their ACK checked, the roll target.

Time-outs here are wall-clock (a lost link stops the autopilot's clock from arriving); the
guidance itself runs on the autopilot's clock (``node``).
"""

import math
import time

from pymavlink import mavutil

from ..errors import InputError
from .parser import URL_PATTERN

mavlink = mavutil.mavlink

#: SET_ATTITUDE_TARGET type_mask for a roll-only target on ArduPlane, whose GUIDED handler
#: (GCS_MAVLINK_Plane::handle_set_attitude_target) reads the rate-ignore bits as "which Euler
#: angle of q to take": roll taken (bit 0 clear), pitch and yaw rate bits set, throttle ignored,
#: and ATTITUDE_IGNORE set so that pitch and yaw are not forced as well.
ROLL_ONLY_TYPE_MASK = (mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE
                       | mavlink.ATTITUDE_TARGET_TYPEMASK_BODY_YAW_RATE_IGNORE
                       | mavlink.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE
                       | mavlink.ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE)
#: Our identity on the link: a companion computer's.
SOURCE_SYSTEM = 255
SOURCE_COMPONENT = mavlink.MAV_COMP_ID_ONBOARD_COMPUTER


class LinkError(RuntimeError):
    """No autopilot at the URL, or the link went silent; one line."""


class CommandError(RuntimeError):
    """A command the autopilot refused or did not acknowledge in time; one line."""


def check_url(url):
    """``url`` if pymavlink can open it, else InputError naming the accepted forms."""
    if not URL_PATTERN.match(url):
        raise InputError(f"--mavlink '{url}' is not a MAVLink connection (tcp:HOST:PORT, "
                         "tcpin:HOST:PORT, udp:HOST:PORT, udpin:HOST:PORT, udpout:HOST:PORT or "
                         "a /dev/ serial device)")
    return url


def _ignore(msg):
    """The default ``Link.on_message``."""


def result_name(result):
    """MAV_RESULT name of an ACK's result code."""
    entry = mavlink.enums["MAV_RESULT"].get(result)
    return entry.name if entry is not None else f"MAV_RESULT {result}"


def command_name(command):
    """MAV_CMD name of a command id."""
    entry = mavlink.enums["MAV_CMD"].get(command)
    return entry.name if entry is not None else f"MAV_CMD {command}"


class Link:
    """One autopilot over pymavlink, found by its first HEARTBEAT. Every message received after
    that is passed to ``on_message`` (set it to a ``Telemetry.update``), so that waiting for an
    ACK loses no telemetry."""

    def __init__(self, url, heartbeat_timeout=30.0):
        try:
            self.conn = mavutil.mavlink_connection(check_url(url), source_system=SOURCE_SYSTEM,
                                                   source_component=SOURCE_COMPONENT)
        except OSError as err:
            raise LinkError(f"cannot open {url}: {err}") from None
        self.on_message = _ignore
        deadline = time.monotonic() + heartbeat_timeout
        while True:
            msg = self.recv(timeout=max(deadline - time.monotonic(), 0.0))
            if msg is not None and msg.get_type() == "HEARTBEAT" and \
                    msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID:
                break
            if time.monotonic() >= deadline:
                self.close()
                raise LinkError(f"no autopilot heartbeat on {url} within {heartbeat_timeout:g} s")
        self.system, self.component = msg.get_srcSystem(), msg.get_srcComponent()
        self.modes = self.conn.mode_mapping() or {}

    def close(self):
        self.conn.close()

    def recv(self, timeout):
        """The next message (passed to ``on_message``), or None after ``timeout`` [s] (wall)."""
        msg = self.conn.recv_match(blocking=True, timeout=timeout)
        if msg is None or msg.get_type() == "BAD_DATA":
            return None
        self.on_message(msg)
        return msg

    def command(self, command, params=(), timeout=3.0):
        """Send COMMAND_LONG ``command`` with up to 7 ``params`` and wait for its COMMAND_ACK
        (IN_PROGRESS keeps waiting); CommandError unless MAV_RESULT_ACCEPTED."""
        p = list(params) + [0.0] * (7 - len(params))
        self.conn.mav.command_long_send(self.system, self.component, command, 0, *p)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            msg = self.recv(timeout=deadline - time.monotonic())
            if msg is None or msg.get_type() != "COMMAND_ACK" or msg.command != command:
                continue
            if msg.result == mavlink.MAV_RESULT_ACCEPTED:
                return
            if msg.result != mavlink.MAV_RESULT_IN_PROGRESS:
                raise CommandError(f"{command_name(command)} refused: {result_name(msg.result)}")
        raise CommandError(f"{command_name(command)}: no COMMAND_ACK within {timeout:g} s")

    def set_mode(self, mode, timeout=3.0):
        """Change the flight mode by name (e.g. "GUIDED") through MAV_CMD_DO_SET_MODE."""
        if mode not in self.modes:
            raise CommandError(f"mode {mode} is not a mode of this autopilot "
                               f"({', '.join(sorted(self.modes))})")
        self.command(mavlink.MAV_CMD_DO_SET_MODE,
                     (mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, self.modes[mode]), timeout)

    def set_message_rate(self, message_id, rate_hz, timeout=3.0):
        """Ask for ``message_id`` at ``rate_hz`` (MAV_CMD_SET_MESSAGE_INTERVAL)."""
        self.command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (message_id, 1e6 / rate_hz), timeout)

    def send_roll(self, time_boot_ms, roll):
        """A roll-only SET_ATTITUDE_TARGET of ``roll`` [rad] (positive: right wing down);
        ValueError for a non-finite roll, which is never sent."""
        if not math.isfinite(roll):
            raise ValueError(f"refusing to send a non-finite roll target ({roll})")
        q = [math.cos(0.5 * roll), math.sin(0.5 * roll), 0.0, 0.0]
        self.conn.mav.set_attitude_target_send(int(time_boot_ms) & 0xFFFFFFFF, self.system,
                                               self.component, ROLL_ONLY_TYPE_MASK, q,
                                               0.0, 0.0, 0.0, 0.0)
