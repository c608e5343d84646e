"""Per-scenario metrics (metrics.json) from a simulation result, and metric paths for claims."""

import math
import re

import numpy as np

from ..simulation import tracking as tk

_METRIC_EXTENSIONS = []


def extend_metrics(function):
    """Register ``function(scenario, result, metrics_dict)`` adding a chapter's keys in place."""
    _METRIC_EXTENSIONS.append(function)
    return function


def _num(x):
    """JSON-safe float: None for NaN/inf."""
    x = float(x)
    return x if math.isfinite(x) else None


def initial_saturation_time(t, heading_rate, max_heading_rate):
    """Length [s] of the first interval from t = 0 during which |u| = w_max (0 if not saturated)."""
    sat = np.abs(heading_rate) >= max_heading_rate * (1.0 - 1e-9)
    if not sat[0]:
        return 0.0
    k = int(np.argmin(sat)) if not sat.all() else len(sat) - 1
    return float(t[k])


def tracking_uav_metrics(scenario, result, run=0):
    """The chapter-3 metric keys for every UAV of one run (a list of dicts)."""
    raw = result.metrics["raw"][run]
    dt, duration = result.dt, result.duration
    rd = scenario.guidance.standoff_radius
    out = []
    for i in range(raw.shape[0]):
        m = raw[i]
        steps = max(m[tk.M_STEPS], 1.0)
        last_out = m[tk.M_LAST_OUTSIDE]
        if last_out < 0:
            settle = 0.0
        elif last_out >= duration - dt * 1.5:
            settle = None
        else:
            settle = last_out + dt
        d = {
            "final_distance_error_m": _num(m[tk.M_LATE_DISTANCE_ERROR] / max(m[tk.M_LATE_STEPS], 1.0)),
            "settle_time_s": None if settle is None else _num(settle),
            "saturated_fraction": _num(m[tk.M_SATURATED_STEPS] / steps),
            "min_distance_m": _num(m[tk.M_MIN_DISTANCE]),
            "max_distance_m": _num(m[tk.M_MAX_DISTANCE]),
            "final_abs_distance_error_m": _num(m[tk.M_FINAL_DISTANCE_ERROR]),
            "final_abs_course_error_rad": _num(m[tk.M_FINAL_COURSE_ERROR]),
            "lemma33_decay_ratio_max": _num(m[tk.M_DECAY_RATIO]),
            "airspeed_range_m_s": [_num(m[tk.M_MIN_AIRSPEED]), _num(m[tk.M_MAX_AIRSPEED])],
            "relative_distance_error": _num(m[tk.M_LATE_DISTANCE_ERROR] / max(m[tk.M_LATE_STEPS], 1.0) / rd),
        }
        if result.signals["heading_rate"].values.shape[0] > 0:
            d["initial_saturation_s"] = initial_saturation_time(
                result.t, result["heading_rate"][:, run, i], scenario.uav.max_heading_rate)
            d["initial_command_saturation_s"] = initial_saturation_time(
                result.t, result["heading_rate_command"][:, run, i], scenario.uav.max_heading_rate)
            if scenario.estimation.mode == "observer":
                d["final_velocity_estimate"] = [_num(result["velocity_estimate_x"][-1, run, i]),
                                                _num(result["velocity_estimate_y"][-1, run, i])]
                tx, ty = scenario.world.moving_target_velocity
                d["final_velocity_estimate_error_m_s"] = _num(math.hypot(
                    result["velocity_estimate_x"][-1, run, i] - tx,
                    result["velocity_estimate_y"][-1, run, i] - ty))
        out.append(d)
    return out


def scenario_metrics(scenario, result, run=0):
    """metrics.json content of one run of a scenario."""
    metrics = {"scenario": scenario.id, "duration_s": result.duration, "dt_s": result.dt,
               "status": "completed" if result.status[run] == 0 else "non-finite state"}
    if scenario.kind == "tracking":
        metrics["uavs"] = tracking_uav_metrics(scenario, result, run)
    for fn in _METRIC_EXTENSIONS:
        fn(scenario, result, metrics)
    return metrics


_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def metric_at(metrics, path):
    """Value at ``path`` (e.g. ``uavs[0].settle_time_s``) in a metrics dict; KeyError if absent."""
    node = metrics
    for part in path.split("."):
        m = _PART.fullmatch(part)
        if m is None:
            raise KeyError(f"bad metric path '{path}'")
        node = node[m.group(1)]
        for idx in re.findall(r"\[(\d+)\]", m.group(2)):
            node = node[int(idx)]
    return node
