"""``standoff fly SCENARIO --mavlink URL [--law SPEC] [--duration S] --out DIR``.

Flies one UAV of a tracking scenario on a MAVLink autopilot (``node``) and writes, from the
flown telemetry, ``metrics.json`` (flown and kinematic figures side by side), ``timeseries.csv``
(units in the header), the figures, and ``kinematic/`` (the same scenario simulated by
``standoff run``: its metrics.json and timeseries.csv).
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from ..errors import InputError
from ..fileio import atomic_write_text, inside
from ..scenarios.metrics import _num
from .link import CommandError, Link, LinkError, check_url
from .node import (GRAVITY, LOG_COLUMNS, GuidanceNode, NodeConfig, RemoteTarget, Telemetry,
                   VirtualTarget, prepare)

#: Band of the settle time, as the simulator's metric: |r - r_d| <= 5 % r_d.
SETTLE_BAND = 0.05
#: Share of the flight over which tail errors are averaged, as the simulator's metric.
TAIL_SHARE = 0.2
#: Banks above this enter the turn-rate-per-bank measurement [rad] (smaller: noise).
MIN_MEASURED_BANK = math.radians(3.0)


def flight_metrics(flight, standoff_radius):
    """The flown figures of a ``Flight`` (keys as the simulator's where the same)."""
    c = flight.columns()
    t, err = c["t"], np.abs(c["distance"] - standoff_radius)
    if t.size < 2:
        return {"duration_s": _num(t[-1]) if t.size else 0.0}
    tail = t >= (1.0 - TAIL_SHARE) * t[-1]
    outside = np.flatnonzero(err > SETTLE_BAND * standoff_radius)
    settle = 0.0 if outside.size == 0 else (None if outside[-1] == t.size - 1
                                            else float(t[outside[-1] + 1]))
    banked = (np.abs(c["roll"]) > MIN_MEASURED_BANK) & np.isfinite(c["heading_rate"])
    kinematic_rate = -GRAVITY * np.tan(c["roll"][banked]) / c["airspeed"][banked]
    return {
        "duration_s": _num(t[-1]),
        "final_distance_error_m": _num(err[tail].mean()),
        "relative_distance_error": _num(err[tail].mean() / standoff_radius),
        "settle_time_s": settle,
        "min_distance_m": _num(c["distance"].min()),
        "max_distance_m": _num(c["distance"].max()),
        "bank_error_rms_deg": _num(math.degrees(
            math.sqrt(np.mean((c["roll"][1:] - c["roll_command"][:-1]) ** 2)))),
        "altitude_range_m": [_num(c["altitude"].min()), _num(c["altitude"].max())],
        "guidance_rate_hz": _num((t.size - 1) / t[-1]),
        "turn_rate_per_bank_ratio": (_num(np.median(c["heading_rate"][banked] / kinematic_rate))
                                     if banked.any() else None),
    }


def timeseries_csv(flight):
    """CSV text of the flight log, ``name [unit]`` headers."""
    c = flight.columns()
    header = ",".join(f"{name} [{unit}]" for name, unit in LOG_COLUMNS.items())
    rows = np.column_stack([c[name] for name in LOG_COLUMNS])
    return header + "\n" + "".join(",".join(f"{v:.9g}" for v in row) + "\n" for row in rows)


def write_figures(flight, kinematic, scenario, out_dir):
    """Distance, relative trajectory (flown beside the kinematic prediction), bank against its
    command, altitude: one PNG each. Returns the paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c, res, rd = flight.columns(), kinematic.result, scenario.guidance.standoff_radius
    panels = {
        "fly_distance.png": ("Distance to the target", "t [s]", "r [m]", [
            (c["t"], c["distance"], "flown"), (res.t, res["distance"][:, 0, 0], "kinematic"),
            (c["t"][[0, -1]], [rd, rd], "r_d")]),
        "fly_trajectory_relative.png": ("Trajectory w.r.t. the target", "x_r [m]", "y_r [m]", [
            (c["x_r"], c["y_r"], "flown"), (res["x_r"][:, 0, 0], res["y_r"][:, 0, 0], "kinematic")]),
        "fly_bank.png": ("Bank against its command", "t [s]", "roll [deg]", [
            (c["t"], np.degrees(c["roll_command"]), "command"),
            (c["t"], np.degrees(c["roll"]), "flown")]),
        "fly_altitude.png": ("Altitude above home", "t [s]", "h [m]", [
            (c["t"], c["altitude"], "flown")]),
    }
    paths = []
    for name, (title, xlabel, ylabel, lines) in panels.items():
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for x, y, label in lines:
            ax.plot(x, y, label=label, lw=1.2)
        ax.set(title=f"{scenario.id}: {title}", xlabel=xlabel, ylabel=ylabel)
        if name == "fly_trajectory_relative.png":
            ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        paths.append(inside(out_dir, name))
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def _target(target_sysid, target_start, scenario, telemetry, frame):
    """The system ``target_sysid``, or the virtual target from ``target_start`` (lat, lon) or
    placed so that the aircraft starts at the scenario's relative position."""
    if target_sysid is not None:
        return RemoteTarget(target_sysid)
    if target_start is not None:
        x, y, _ = frame.to_local(*target_start, frame.altitude)
    else:
        x, y = (-p for p in scenario.uavs[0].position)
    return VirtualTarget((x, y), tuple(scenario.world.target_velocity), telemetry.time_ms)


def _latlon(text):
    """``LAT,LON`` [deg] -> (lat, lon); InputError otherwise."""
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(f"--target-start '{text}' is not LAT,LON in degrees") from None
    if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
        raise InputError(f"--target-start '{text}': latitude within +-90, longitude within +-180")
    return lat, lon


def cmd_fly(args):
    from tqdm import tqdm

    from ..fileio import prepare_output_dir
    from ..report.outputs import write_run
    from ..scenarios.registry import load_scenario
    from ..scenarios.runner import run

    check_url(args.mavlink)
    target_start = None if args.target_start is None else _latlon(args.target_start)
    overrides = list(args.set) + ([f"control.heading_law={json.dumps(args.law)}"]
                                  if args.law else [])
    sc = load_scenario(args.scenario, overrides)
    if sc.kind != "tracking" or sc.uav_count != 1:
        raise InputError(f"{sc.id}: fly takes a one-UAV tracking scenario (this one: {sc.kind}, "
                         f"{sc.uav_count} UAV(s))")
    if sc.control.airspeed_law != "constant":
        raise InputError(f"{sc.id}: fly holds a constant airspeed; control.airspeed_law = "
                         f"'{sc.control.airspeed_law}' needs the other UAVs' phases (5.8)-(5.9)")
    duration = sc.duration if args.duration is None else args.duration
    if not duration > 0:
        raise InputError(f"--duration {duration}: must be > 0 s")
    try:
        config = NodeConfig(guidance_rate_hz=args.guidance_rate,
                            turn_rate_per_bank=args.turn_rate_per_bank)
    except ValidationError as err:
        e = err.errors()[0]
        raise InputError(f"--{e['loc'][0].replace('_hz', '').replace('_', '-')} "
                         f"{e['input']:g}: {e['msg']}") from None
    out = prepare_output_dir(args.out, force=args.force)
    kinematic = run(load_scenario(args.scenario, overrides + [f"duration={duration!r}"]))
    write_run(kinematic, prepare_output_dir(out / "kinematic", force=args.force), plots=False)
    sc.control.law.compile()            # now, not at the first tick in GUIDED
    try:
        link = Link(args.mavlink)
        telemetry = Telemetry(link.system)
        link.on_message = telemetry.update
        frame = prepare(link, telemetry, sc.uav.airspeed, config)
        target = _target(args.target_sysid, target_start, sc, telemetry, frame)
        node = GuidanceNode(link, telemetry, sc, sc.control.law, sc.control.law_params.row(),
                            target, frame, config)
        with tqdm(total=duration, unit="s", desc="flight time", file=sys.stderr,
                  bar_format="{desc}: {n:.0f}/{total:.0f} s |{bar}| {elapsed}") as bar:
            flight = node.run(duration, on_tick=lambda t: bar.update(min(t, duration) - bar.n))
        link.close()
    except (LinkError, CommandError) as err:
        print(f"standoff: error: {err}", file=sys.stderr)
        return 1
    rd = sc.guidance.standoff_radius
    kin = kinematic.metrics["uavs"][0]
    metrics = {
        "scenario": sc.id, "law": sc.control.law.name, "mavlink": args.mavlink,
        "status": flight.status, "standoff_radius_m": rd,
        "origin": {"latitude_deg": frame.latitude, "longitude_deg": frame.longitude,
                   "altitude_m": frame.altitude},
        "flown": flight_metrics(flight, rd),
        "kinematic": {k: kin[k] for k in ("final_distance_error_m", "relative_distance_error",
                                          "settle_time_s", "min_distance_m", "max_distance_m")},
        "events": flight.events,
    }
    atomic_write_text(inside(out, "metrics.json"), json.dumps(metrics, indent=2) + "\n")
    atomic_write_text(inside(out, "timeseries.csv"), timeseries_csv(flight))
    figures = [] if args.no_plots or not flight.rows else write_figures(flight, kinematic, sc, out)
    f = metrics["flown"]
    print(f"{sc.id}: {flight.status}, {f['duration_s']:g} s flown -> {out}/metrics.json, "
          f"timeseries.csv, {len(figures)} figure(s); tail |r - r_d| flown "
          f"{f.get('final_distance_error_m')} m, kinematic {kin['final_distance_error_m']:.3g} m")
    return 0 if flight.status == "completed" else 1
