"""The ``standoff fly`` sub-command's options, without pymavlink or pymap3d: every ``standoff``
command builds its parser, and importing the link (pymavlink) took ~50 ms of each start-up
(2026-12-21). ``cli.cmd_fly`` is imported when ``fly`` runs; without the optional extra that
is a one-line refusal naming it.
"""

import re
from pathlib import Path

from ..errors import InputError

#: Connection strings accepted by ``--mavlink``: pymavlink's network forms, or a serial device.
URL_PATTERN = re.compile(r"^((tcp|tcpin|udp|udpin|udpout):[A-Za-z0-9.\-]+:\d{1,5}|/dev/\S+)$")
#: Default law evaluations per second of autopilot time [Hz] (``node.NodeConfig``).
GUIDANCE_RATE_HZ = 10.0


def fly(args):
    """``standoff fly``: ``cli.cmd_fly``, or InputError naming the extra when it is missing."""
    try:
        from .cli import cmd_fly
    except ModuleNotFoundError as err:
        if err.name not in ("pymavlink", "pymap3d"):
            raise
        raise InputError(f"standoff fly needs the optional extra 'mavlink' ({err.name} is not "
                         "installed): pip install 'standoff[mavlink]'") from None
    return cmd_fly(args)


def add_parser(subparsers):
    """Add the ``fly`` sub-command to the ``standoff`` parser."""
    s = subparsers.add_parser("fly", help="fly a tracking scenario's law on a MAVLink autopilot "
                              "(ArduPlane, real or SITL) around a virtual or real target "
                              "(extra 'mavlink')")
    s.add_argument("scenario", metavar="SCENARIO|FILE.toml")
    s.add_argument("--mavlink", required=True, metavar="URL",
                   help=f"connection, e.g. tcp:127.0.0.1:5760 (pattern {URL_PATTERN.pattern})")
    s.add_argument("--law", metavar="SPEC", help="heading law: a registered name or "
                   "path/to/file.py:NAME (default: the scenario's)")
    s.add_argument("--duration", type=float, metavar="S",
                   help="guided flight time [s] on the autopilot's clock (default: the scenario's)")
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    s.add_argument("--target-sysid", type=int, metavar="N",
                   help="follow MAVLink system N (its GLOBAL_POSITION_INT) instead of a virtual target")
    s.add_argument("--target-start", metavar="LAT,LON", help="virtual target's start [deg] "
                   "(default: placed so that the aircraft starts at the scenario's relative position)")
    s.add_argument("--guidance-rate", type=float, default=GUIDANCE_RATE_HZ, metavar="HZ",
                   help="law evaluations per second of autopilot time")
    s.add_argument("--turn-rate-per-bank", type=float, default=1.0, metavar="K",
                   help="the aircraft's measured psi' / (g tan(phi) / V); the bank commanded is "
                   "atan(V u / (K g)) (default 1: a coordinated turn)")
    s.add_argument("--no-plots", action="store_true", help="skip the figures")
    s.add_argument("--force", action="store_true", help="write into a non-empty --out")
    s.set_defaults(func=fly)
    return s
