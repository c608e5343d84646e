"""Flying a heading law on a MAVLink autopilot (ArduPlane, real or SITL): ``standoff fly``.

- ``frames``: geodetic <-> the local frame of the laws (ENU: x east, y north, psi from east,
  counter-clockwise) and MAVLink's NED / yaw from north.
- ``link``: the connection, commands with their ACK checked, the roll-only attitude target.
- ``node``: the guidance loop on the autopilot's clock, the targets, the safety hand-back.
- ``parser``: the ``standoff fly`` options (no pymavlink: every command builds its parser).
- ``cli``: the ``standoff fly`` command and its outputs.

Needs the optional extra ``mavlink`` (pymavlink, pymap3d).
"""
