"""Publication figures of the thesis, one plot kind per figure type.

Every plot kind is ``plot(ax, scenario, result, run)``; ``render`` titles the figure with the
thesis's number and caption ("Fig. 3.5 Distance between UAV and target (Scenario one)") and
writes a PNG atomically. Our own figures carry ids that are not thesis numbers and say so.
"""

import io
import math
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation  # noqa: E402

from ..fileio import atomic_write_bytes  # noqa: E402
from ..scenarios.schema import Figure  # noqa: E402

PLOTS = {}
STYLE = {"figure.figsize": (6.4, 4.2), "figure.dpi": 110, "savefig.dpi": 150, "axes.grid": True,
         "grid.alpha": 0.3, "font.size": 10, "axes.titlesize": 10, "legend.fontsize": 8,
         "lines.linewidth": 1.3}


#: A log axis whose view lies within these bounds is labelled in plain numbers.
PLAIN_LOG_RANGE = (1e-3, 1e4)
#: Up to this many decades, a plain log axis has its 2 x 10^k and 5 x 10^k ticks labelled too,
#: where matplotlib labels its decades alone (beyond one decade).
SUBLABEL_DECADES = 2.5


class PlainLogFormatter(LogFormatterSciNotation):
    """Matplotlib's log-axis labels (the same ticks labelled: every decade, and the minor ticks
    2, 3, 4, 6 when the view spans about a decade), written "0.5", "2", "30" rather than
    "5 x 10^-1", "2 x 10^0", "3 x 10^1" when the axis's view lies within ``PLAIN_LOG_RANGE``;
    from one to ``SUBLABEL_DECADES`` decades, where matplotlib labels the decades alone, the
    ticks 2 and 5 x 10^k as well ("2, 5, 10, 20, 50, 100")."""

    def __call__(self, x, pos=None):
        label = super().__call__(x, pos)
        lo, hi = sorted(self.axis.get_view_interval())
        if not (PLAIN_LOG_RANGE[0] <= lo and hi <= PLAIN_LOG_RANGE[1]):
            return label
        if label:
            return f"{x:g}"
        mantissa = round(x / 10.0 ** math.floor(math.log10(x) + 1e-9), 6)
        decades = math.log10(hi / lo)    # matplotlib labels decades alone beyond its threshold
        if self.minor_thresholds[0] < decades <= SUBLABEL_DECADES and mantissa in (2.0, 5.0):
            return f"{x:g}"
        return ""


def plain_log_labels(axis):
    """Label a log ``axis`` (``ax.yaxis``) with ``PlainLogFormatter``, major and minor ticks."""
    axis.set_major_formatter(PlainLogFormatter())
    axis.set_minor_formatter(PlainLogFormatter())


def plot_kind(name):
    """Register a plot kind under ``name``."""
    def deco(fn):
        PLOTS[name] = fn
        return fn
    return deco


def _uav_label(i, n):
    return "UAV" if n == 1 else ("leader (UAV 1)" if i == 0 else f"UAV {i + 1}")


def _each_uav(ax, t, values, ylabel, run):
    n = values.shape[2]
    for i in range(n):
        ax.plot(t, values[:, run, i], label=_uav_label(i, n))
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    if n > 1:
        ax.legend()


def _circle(ax, radius, center=(0.0, 0.0), **kw):
    a = np.linspace(0.0, 2.0 * math.pi, 361)
    ax.plot(center[0] + radius * np.cos(a), center[1] + radius * np.sin(a), **kw)


@plot_kind("heading_rate")
def _heading_rate(ax, sc, res, run):
    _each_uav(ax, res.t, res["heading_rate"], "heading rate u [rad/s]", run)
    w = sc.uav.max_heading_rate
    for s in (1, -1):
        ax.axhline(s * w, color="k", ls="--", lw=0.8, label="±w_max" if s > 0 else None)
    ax.legend()


@plot_kind("distance")
def _distance(ax, sc, res, run):
    _each_uav(ax, res.t, res["distance"], "distance r [m]", run)
    ax.axhline(sc.guidance.standoff_radius, color="k", ls="--", lw=0.8, label="r_d")
    if sc.control.threat_radius > 0:
        ax.axhline(sc.control.threat_radius, color="r", ls=":", lw=1.0, label="r_t (threat zone)")
    ax.legend()


@plot_kind("course_error")
def _course_error(ax, sc, res, run):
    _each_uav(ax, res.t, res["course_error"], "relative course error χ_e [rad]", run)


@plot_kind("heading_error")
def _heading_error(ax, sc, res, run):
    _each_uav(ax, res.t, res["heading_error"], "heading error ψ_e [rad]", run)


def _relative_paths(ax, sc, res, run, x, y):
    n = x.shape[2]
    for i in range(n):
        line, = ax.plot(x[:, run, i], y[:, run, i], label=_uav_label(i, n))
        ax.plot(x[0, run, i], y[0, run, i], "o", color=line.get_color(), ms=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


@plot_kind("trajectory_relative")
def _trajectory_relative(ax, sc, res, run):
    _relative_paths(ax, sc, res, run, res["x_r"], res["y_r"])
    _circle(ax, sc.guidance.standoff_radius, color="k", ls="--", lw=0.8, label="desired orbit r_d")
    ax.plot(0, 0, "k*", ms=9, label="target")
    ax.set_xlabel("relative position x_r [m]")
    ax.set_ylabel("relative position y_r [m]")
    ax.legend()


@plot_kind("trajectory_inertial")
def _trajectory_inertial(ax, sc, res, run):
    tx, ty = res["target_x"], res["target_y"]
    _relative_paths(ax, sc, res, run, res["x_r"] + tx, res["y_r"] + ty)
    ax.plot(tx[:, run, 0], ty[:, run, 0], "k--", lw=1.0, label="target path")
    ax.plot(tx[-1, run, 0], ty[-1, run, 0], "k*", ms=9, label="target at the end")
    ax.legend()


@plot_kind("trajectory_threat")
def _trajectory_threat(ax, sc, res, run):
    from ..guidance.adversarial import min_turn_radius, safe_radius

    _relative_paths(ax, sc, res, run, res["x_r"], res["y_r"])
    rt = sc.control.threat_radius
    rs = safe_radius(rt, min_turn_radius(sc.uav.airspeed, sc.uav.max_heading_rate))
    _circle(ax, rt, color="r", lw=1.0, label=f"threat zone r_t = {rt:g} m")
    _circle(ax, rs, color="r", ls=":", lw=1.0, label=f"r_s = {rs:.0f} m (4.3)")
    _circle(ax, sc.guidance.standoff_radius, color="k", ls="--", lw=0.8, label="desired orbit r_d")
    ax.plot(0, 0, "k*", ms=9, label="target")
    ax.legend(loc="upper right")


def _velocity_plot(ax, sc, res, run, prefix, label, reference):
    for k, axis in enumerate("xy"):
        ax.plot(res.t, res[f"{prefix}_{axis}"][:, run, 0], label=f"{label}_{axis}")
        value = sc.world.moving_target_velocity[k]
        ax.axhline(value, color=f"C{k}", ls="--", lw=0.8, label=f"{reference} T_{axis} = {value:g}")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("moving-target velocity [m/s]")
    ax.legend()


@plot_kind("velocity_true")
def _velocity_true(ax, sc, res, run):
    _velocity_plot(ax, sc, res, run, "velocity", "T", "nominal")


@plot_kind("velocity_estimate")
def _velocity_estimate(ax, sc, res, run):
    _velocity_plot(ax, sc, res, run, "velocity_estimate", "estimate T̂", "actual")


@plot_kind("separation_error")
def _separation_error(ax, sc, res, run):
    _followers(ax, res, res["separation_error"], "temporal separation error Δτ_i [rad]", run)


@plot_kind("spatial_error")
def _spatial_error(ax, sc, res, run):
    _followers(ax, res, res["spatial_error"], "space separation error Δθ_i [rad]", run)


def _followers(ax, res, values, ylabel, run):
    for i in range(1, values.shape[2]):
        ax.plot(res.t, values[:, run, i], label=f"i = {i + 1}")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    ax.legend()


@plot_kind("airspeed")
def _airspeed(ax, sc, res, run):
    _each_uav(ax, res.t, res["airspeed"], "airspeed v [m/s]", run)


@plot_kind("wind")
def _wind(ax, sc, res, run):
    for k, axis in enumerate("xy"):
        ax.plot(res.t, res[f"wind_{axis}"][:, run, 0], label=f"W_{axis}", lw=0.9)
        value = sc.world.wind_velocity[k]
        ax.axhline(value, color=f"C{k}", ls="--", lw=0.8, label=f"[world] W_{axis} = {value:g}")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("wind felt by the UAV [m/s]")
    ax.legend()


#: Our figure of the wind felt by the UAV, drawn for every tracking run whose wind varies in time.
WIND_FIGURE = Figure(id="wind", caption="Wind felt by the UAV (mean wind, drift, gust, turbulence)",
                     plot="wind")


def scenario_figures(scenario):
    """The scenario's figures, plus WIND_FIGURE when its wind varies and it draws none itself."""
    figures = list(scenario.figures)
    varying = scenario.kind == "tracking" and scenario.world.varying_wind
    if varying and all(f.plot != "wind" for f in figures):
        figures.append(WIND_FIGURE)
    return figures


#: Characters per line of a figure title (wrapped, never cut off at the figure's edge).
TITLE_WIDTH = 80


def title(figure):
    """"Fig. 3.5 Distance ..." for a thesis figure, "standoff figure: ..." for ours."""
    if figure.id[:1].isdigit():
        return f"Fig. {figure.id} {figure.caption}"
    return f"standoff figure ({figure.id}): {figure.caption}"


def render(figure, scenario, result, path, run=0):
    """Draw ``figure`` of ``scenario`` from ``result`` and write it to ``path`` (PNG)."""
    if figure.plot not in PLOTS:
        raise KeyError(f"figure {figure.id}: unknown plot kind '{figure.plot}' (known: {sorted(PLOTS)})")
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots()
        try:
            PLOTS[figure.plot](ax, scenario, result, run)
            ax.set_title("\n".join(textwrap.wrap(title(figure), TITLE_WIDTH)))
            fig.tight_layout()
            buf = io.BytesIO()
            fig.savefig(buf, format="png")
        finally:
            plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path


def figure_filename(figure):
    """PNG file name of a figure: fig3_5.png."""
    return "fig" + figure.id.replace(".", "_").replace("*", "x") + ".png"


# The plot kinds defined outside this module register themselves on import (they import
# ``plot_kind`` from here, so they come last).
from . import fdm_figures, seeking_figures  # noqa: E402,F401
