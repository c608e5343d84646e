"""``standoff compare``: several heading laws flown from the same initial conditions of a scenario.

Every law runs the same scenario (its world, UAV, estimation, noise and time grid) from the same
initial poses with the same run seeds; only ``control.heading_law`` changes. ``thesis`` names the
scenario's own law. Outputs in ``--out``:

- ``comparison.csv``: one row per law, ``COLUMNS`` (+ ``THREAT_COLUMNS`` for a scenario with a
  threat zone, chapter 4);
- ``comparison.md``: the table and, from the measured values, which law is best in each column;
- ``distance.png`` (a panel per law: median and 5-95 % band of the distance; below, every
  law's median |r - r_d| on a log axis),
  ``trajectories.png`` (one typical run per law, in the target's frame, on one scale),
  ``compare.gif`` (every law flying the first start).

Statistics (``summary_row``): over the runs that stayed finite, pooling the UAVs of a
multi-UAV scenario. Quantiles are order statistics (NumPy's ``inverted_cdf``: a value that
occurred), so a run that never settles enters the settle-time quantiles as +inf: a median of
inf means that half the runs did not settle. ``converged``: runs in which every UAV settled
(|r - r_d| <= 5 % r_d for good) before the end. ``control_effort``: the engine's metric
``control_effort_rad2_s``, the integral of u^2 over the run [rad^2/s], u the applied heading rate.
``exposure_fraction``: runs with a positive exposure time (in the threat zone at some time,
including a start inside it).
"""

import csv
import io
import math
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.registry import heading_law
from ..fileio import atomic_write_bytes, atomic_write_text, inside, prepare_output_dir
from ..scenarios.budget import recording_bytes
from ..scenarios.metrics import scenario_metrics
from ..scenarios.registry import load_scenario
from ..scenarios.runner import AssumptionWarning, assumption_warnings
from ..scenarios.schema import ScenarioError
from ..simulation.result import LATE_FRACTION, STATUS_OK
from ..simulation.tracking import run_seeds, simulate_tracking
from .montecarlo import read_initial_states

THESIS = "thesis"
COLUMNS = ["law", "runs", "converged", "settle_time_median_s", "settle_time_p95_s",
           "final_distance_error_median_m", "final_distance_error_p95_m", "min_distance_median_m",
           "saturated_fraction_median", "control_effort_median", "non_finite"]
THREAT_COLUMNS = ["exposure_time_median_s", "exposure_fraction"]
#: Which way is better in each column, for the "best" lines of comparison.md.
LOWER_IS_BETTER = ["settle_time_median_s", "settle_time_p95_s", "final_distance_error_median_m",
                   "final_distance_error_p95_m", "saturated_fraction_median",
                   "control_effort_median", "non_finite", "exposure_time_median_s",
                   "exposure_fraction"]
HIGHER_IS_BETTER = ["converged"]
#: The engine's settle band: settled once |r - r_d| <= 5 % r_d for good (simulation/tracking.py).
SETTLE_BAND = 0.05
#: Initial distances are drawn from U[0, START_RADII * r_d] (issue 12).
START_RADII = 5.0
#: The histories kept for the figures (the recording): a sample every FIGURE_SAMPLE_S [s], or
#: FIGURE_SAMPLES over the run if that is coarser (0.5 s up to 400 s runs): ~24 B a sample, UAV
#: and run of a law.
FIGURE_SAMPLE_S, FIGURE_SAMPLES = 0.5, 801
#: Runs simulated at once: up to BATCH, within BATCH_BYTES of recording
#: (``scenarios.budget.recording_bytes``); the progress bar moves a batch at a time.
BATCH, BATCH_BYTES = 256, 64 * 2**20
#: Frames of the animated GIF, and its frame rate [1/s].
GIF_FRAMES = 60
GIF_FPS = 10


@dataclass(frozen=True)
class LawRuns:
    """One law flown from every initial pose.

    law : the name given on the command line (``thesis`` or a registered law).
    scenario : the validated scenario it ran.
    status : (B,) exit status per run (``simulation.result.STATUS_*``).
    metrics : B metrics dicts (``scenario_metrics``), None for a run that turned non-finite;
        the few read from the recording (``initial_saturation_s``, ...) at ``t``'s resolution.
    t : (T,) sample instants of the kept histories [s] (``fly_law``).
    distance, x_r, y_r : (T, B, N) [m] relative distance and position at ``t``.
    """

    law: str
    scenario: object
    status: np.ndarray
    metrics: list
    t: np.ndarray
    distance: np.ndarray
    x_r: np.ndarray
    y_r: np.ndarray


def draw_initial_poses(n_runs, seed, standoff_radius, n_uavs=1):
    """(B, N, 3) poses (x_r, y_r [m], psi [rad]): r0 ~ U[0, 5 r_d], bearing and heading
    ~ U[-pi, pi), independent for every UAV, from ``numpy.random.default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    r0 = rng.uniform(0.0, START_RADII * standoff_radius, (n_runs, n_uavs))
    bearing = rng.uniform(-math.pi, math.pi, (n_runs, n_uavs))
    heading = rng.uniform(-math.pi, math.pi, (n_runs, n_uavs))
    return np.stack([r0 * np.cos(bearing), r0 * np.sin(bearing), heading], axis=-1)


def law_scenario(source, overrides, law):
    """The scenario ``source`` with ``overrides``, flown by ``law`` (``thesis``: its own law)."""
    if law == THESIS:
        return load_scenario(source, overrides)
    return load_scenario(source, list(overrides) + [f'control.heading_law="{law}"'])


def fly_law(law, scenario, poses, progress=None):
    """``LawRuns`` of ``scenario`` from ``poses`` (B, N, 3), recorded every ``FIGURE_SAMPLE_S``
    or ``FIGURE_SAMPLES`` over the run (the table's metrics are the kernel's, whatever the
    recording), in batches of up to ``BATCH`` runs, with the run seeds of ``scenario.seed`` (the
    same for every law of a comparison)."""
    n_runs = poses.shape[0]
    seeds = run_seeds(scenario.seed, n_runs)
    every = max(1, int(round(FIGURE_SAMPLE_S / scenario.dt)),
                math.ceil(scenario.n_steps / (FIGURE_SAMPLES - 1)))
    recorded = scenario.model_copy(update={"record_rate_hz": 1.0 / (every * scenario.dt)})
    batch = int(np.clip(BATCH_BYTES // recording_bytes(recorded), 1, BATCH))
    status, metrics, kept = [], [], {"distance": [], "x_r": [], "y_r": []}
    t = None
    for lo in range(0, n_runs, batch):
        hi = min(lo + batch, n_runs)
        res = simulate_tracking(recorded, poses=poses[lo:hi], record=True, seeds=seeds[lo:hi])
        t = res.t
        for b in range(hi - lo):
            ok = res.status[b] == STATUS_OK
            metrics.append(scenario_metrics(scenario, res, run=b) if ok else None)
        status.append(res.status)
        for name in kept:
            kept[name].append(res[name])
        if progress is not None:
            progress.update(hi - lo)
    return LawRuns(law=law, scenario=scenario, status=np.concatenate(status), metrics=metrics, t=t,
                   **{name: np.concatenate(v, axis=1) for name, v in kept.items()})


def quantile(values, q):
    """Order-statistic quantile (a value that occurred; inf allowed); nan for no values."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return math.nan
    return float(np.quantile(values, q, method="inverted_cdf"))


def _uav_values(runs, key):
    """``key`` of every UAV of every finite run (None -> inf: not settled)."""
    return [math.inf if d[key] is None else d[key]
            for m in runs.metrics if m is not None for d in m["uavs"]]


def unsettled_late_range(runs):
    """(median min r, median max r) [m] over the last 20 % of the finite runs in which a UAV did
    not settle: the measured cause of a non-convergence (an offset, or an oscillation wider than
    the 5 % band); None if every finite run settled."""
    late = runs.t >= LATE_FRACTION * runs.t[-1]
    unsettled = [b for b, m in enumerate(runs.metrics) if m is not None
                 and any(d["settle_time_s"] is None for d in m["uavs"])]
    if not unsettled:
        return None
    r = runs.distance[late][:, unsettled]               # (T_late, U, N)
    return float(np.median(r.min(axis=0))), float(np.median(r.max(axis=0)))


def non_convergence_lines(rows, standoff_radius):
    """One markdown line per law with unsettled runs: how many, and r over their last 20 %."""
    lines = []
    for r in rows:
        if r["late_distance_range_m"] is None:
            continue
        lo, hi = r["late_distance_range_m"]
        unsettled = r["runs"] - r["non_finite"] - r["converged"]
        lines.append(f"- {r['law']}: {unsettled} of {r['runs']} runs did not settle; over the "
                     f"last {1 - LATE_FRACTION:.0%} of those runs r spans {lo:.1f} to {hi:.1f} m "
                     f"(medians), against the settling band "
                     f"{(1 - SETTLE_BAND) * standoff_radius:g} to "
                     f"{(1 + SETTLE_BAND) * standoff_radius:g} m.")
    return lines


def summary_row(runs):
    """The comparison.csv row of one law (module docstring for the statistics)."""
    settle = _uav_values(runs, "settle_time_s")
    row = {
        "law": runs.law,
        "runs": int(runs.status.size),
        "converged": sum(1 for m in runs.metrics if m is not None
                         and all(d["settle_time_s"] is not None for d in m["uavs"])),
        "settle_time_median_s": quantile(settle, 0.5),
        "settle_time_p95_s": quantile(settle, 0.95),
        "final_distance_error_median_m": quantile(_uav_values(runs, "final_distance_error_m"), 0.5),
        "final_distance_error_p95_m": quantile(_uav_values(runs, "final_distance_error_m"), 0.95),
        "min_distance_median_m": quantile(_uav_values(runs, "min_distance_m"), 0.5),
        "saturated_fraction_median": quantile(_uav_values(runs, "saturated_fraction"), 0.5),
        "control_effort_median": quantile(_uav_values(runs, "control_effort_rad2_s"), 0.5),
        "non_finite": int((runs.status != STATUS_OK).sum()),
    }
    row["late_distance_range_m"] = unsettled_late_range(runs)
    rt = runs.scenario.control.threat_radius
    if rt > 0:
        finite = [b for b, m in enumerate(runs.metrics) if m is not None]
        exposure = [runs.metrics[b]["exposure_time_s"] for b in finite]
        row["exposure_time_median_s"] = quantile(exposure, 0.5)
        row["exposure_fraction"] = (sum(1 for e in exposure if e > 0) / len(exposure)
                                    if exposure else math.nan)
        # not in the CSV; for the report: how the exposed runs got there and for how long
        inside = [bool((runs.distance[0, b] < rt).any()) for b in finite]
        row["started_inside"] = sum(inside)
        row["entered_from_outside"] = sum(1 for e, i in zip(exposure, inside) if e > 0 and not i)
        row["exposure_of_exposed_median_s"] = quantile([e for e in exposure if e > 0], 0.5)
    return row


def format_value(value):
    """Table text of a value: strings as they are, integers exact, floats to 6 significant
    digits (inf and nan as such)."""
    if isinstance(value, str):
        return value
    if isinstance(value, int | np.integer):
        return str(int(value))
    return f"{value:.6g}"


def comparison_csv(rows, columns):
    """comparison.csv text: a header of ``columns`` and one line per row."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([format_value(row[c]) for c in columns])
    return buf.getvalue()


def best_laws(rows, column):
    """(best value, laws with it) of ``column`` (ties kept); (nan, []) if no value."""
    values = {r["law"]: r[column] for r in rows if not math.isnan(r[column])}
    if not values:
        return math.nan, []
    best = (max if column in HIGHER_IS_BETTER else min)(values.values())
    return best, [law for law, v in values.items() if v == best]


def table_columns(scenario):
    """The comparison.csv columns of ``scenario``: ``COLUMNS`` (+ ``THREAT_COLUMNS``)."""
    return COLUMNS + (THREAT_COLUMNS if scenario.control.threat_radius > 0 else [])


def markdown_table(rows, columns):
    """Markdown lines of the comparison table."""
    return (["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
            + ["| " + " | ".join(format_value(r[c]) for c in columns) + " |" for r in rows])


def best_lines(rows, columns):
    """One markdown line per ranked column: its best law(s) and value, and whether a baseline
    beats the thesis's law there."""
    thesis = next((r for r in rows if r["law"] == THESIS), None)
    lines = []
    for column in [c for c in columns if c in LOWER_IS_BETTER + HIGHER_IS_BETTER]:
        value, best = best_laws(rows, column)
        if not best:
            lines.append(f"- `{column}`: no value")
            continue
        line = f"- `{column}`: {', '.join(best)} ({format_value(value)})"
        if thesis is not None and THESIS not in best:
            line += f"; beats the thesis's law ({format_value(thesis[column])})"
        lines.append(line)
    return lines


def comparison_markdown(scenario, rows, columns, description):
    """comparison.md: what ran, the table, and for each column the best law from the values,
    naming any baseline that beats the thesis's law."""
    lines = [f"# {scenario.id}: heading laws compared", "", description, ""]
    lines += markdown_table(rows, columns)
    lines += ["", "Best per column (measured above; lower is better except `converged`):", ""]
    lines += best_lines(rows, columns)
    causes = non_convergence_lines(rows, scenario.guidance.standoff_radius)
    if causes:
        lines += ["", "Runs that did not settle, measured:", ""] + causes
    return "\n".join(lines) + "\n"


def _band(values, t):
    """(median, 5 %, 95 %) over runs and UAVs of a (T, B, N) history, finite samples only."""
    flat = values.reshape(len(t), -1)
    flat = flat[:, np.isfinite(flat).all(axis=0)]
    return (np.median(flat, axis=1), np.percentile(flat, 5, axis=1),
            np.percentile(flat, 95, axis=1))


def typical_run(runs):
    """Index of the finite run whose first UAV's final distance error is the law's median."""
    errors = [(m["uavs"][0]["final_distance_error_m"], b) for b, m in enumerate(runs.metrics)
              if m is not None and m["uavs"][0]["final_distance_error_m"] is not None]
    if not errors:
        return None
    errors.sort()
    return errors[(len(errors) - 1) // 2][1]


def save_png(fig, path):
    """Write ``fig`` as a PNG at ``path``, atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    atomic_write_bytes(path, buf.getvalue())


#: Line styles of the laws on a shared axis, with their colours: medians that coincide stay
#: visible.
LINE_STYLES = ("-", "--", "-.", ":")


def plot_distance(all_runs, path):
    """``distance_figure`` as a PNG at ``path``."""
    import matplotlib.pyplot as plt

    from .figures import STYLE

    with plt.rc_context(STYLE):
        fig = distance_figure(all_runs)
        try:
            save_png(fig, path)
        finally:
            plt.close(fig)


def distance_figure(all_runs):
    """Distance against time [m]. Top row, a panel per law: its median and 5-95 % band, the other
    laws' medians in grey. Bottom: every law's median |r - r_d| on a log axis (the convergence
    rate as a slope, the error floor as a level). The caller closes the figure."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    from .figures import PlainLogFormatter

    n = len(all_runs)
    sc = all_runs[0].scenario
    rd = sc.guidance.standoff_radius
    bands = [_band(runs.distance, runs.t) if (runs.status == STATUS_OK).any() else None
             for runs in all_runs]
    fig = plt.figure(figsize=(max(6.4, 2.6 * n), 6.2))
    grid = fig.add_gridspec(2, n, height_ratios=(1.0, 1.1))
    top = [fig.add_subplot(grid[0, 0])]
    top += [fig.add_subplot(grid[0, k], sharex=top[0], sharey=top[0]) for k in range(1, n)]
    err = fig.add_subplot(grid[1, :], sharex=top[0])
    for k, (ax, runs, band) in enumerate(zip(top, all_runs, bands)):
        for j, other in enumerate(bands):
            if other is not None and j != k:
                ax.plot(all_runs[j].t, other[0], color="0.7", linewidth=0.8)
        ax.axhline(rd, color="k", linestyle=":", linewidth=1)
        ax.set_title(runs.law)
        ax.set_xlabel("time [s]")
        if k:
            ax.tick_params(labelleft=False)
        if band is None:
            ax.text(0.5, 0.5, "no finite run", transform=ax.transAxes, ha="center")
            continue
        med, lo, hi = band
        ax.fill_between(runs.t, lo, hi, color=f"C{k}", alpha=0.25, linewidth=0)
        ax.plot(runs.t, med, color=f"C{k}")
        err.plot(runs.t, _band(np.abs(runs.distance - rd), runs.t)[0], color=f"C{k}",
                 linestyle=LINE_STYLES[k % len(LINE_STYLES)], label=runs.law)
    top[0].set_ylabel("distance r [m]")
    with warnings.catch_warnings():     # errors of exactly 0 have no place on it: left out
        warnings.simplefilter("ignore", UserWarning)
        err.set_yscale("log")
    lo, hi = err.get_ylim()                             # whole decades, labelled, and no more
    err.set_ylim(10.0 ** math.floor(math.log10(lo)), 10.0 ** math.ceil(math.log10(hi)))
    err.yaxis.set_major_formatter(PlainLogFormatter())
    err.yaxis.set_minor_formatter(NullFormatter())
    err.set_xlabel("time [s]")
    err.set_ylabel("median |r - r_d| [m]")
    if err.lines:
        err.legend(loc="upper right", ncol=min(n, 5))
    fig.suptitle(f"{sc.id}: distance over {all_runs[0].status.size} runs, median and 5-95 % "
                 f"band\n(grey: the other laws' medians; dotted: r_d = {rd:g} m)")
    fig.tight_layout()
    return fig


def _frame_span(rd, xs, ys):
    """Half-width [m] of a square view of the target's frame that holds the orbit of radius
    ``rd`` and the finite samples ``xs``, ``ys``."""
    keep = np.isfinite(xs) & np.isfinite(ys)
    return max(1.2 * rd, float(np.abs(xs[keep]).max(initial=0)),
               float(np.abs(ys[keep]).max(initial=0))) * 1.05


def plot_trajectories(all_runs, path):
    """One typical run per law (``typical_run``) in the target's frame, on the same scale in
    every panel [m]."""
    import matplotlib.pyplot as plt

    from .figures import STYLE

    n = len(all_runs)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, n, figsize=(max(6.4, 3.2 * n), 4.2), squeeze=False,
                                 sharex=True, sharey=True, layout="constrained")
        try:
            rd = all_runs[0].scenario.guidance.standoff_radius
            circle = np.linspace(0.0, 2 * math.pi, 361)
            xs, ys = [np.zeros(0)], [np.zeros(0)]
            for k, (ax, runs) in enumerate(zip(axes[0], all_runs)):
                b = typical_run(runs)
                ax.plot(rd * np.cos(circle), rd * np.sin(circle), "k:", linewidth=1)
                if b is not None:
                    ax.plot(runs.x_r[:, b], runs.y_r[:, b], color=f"C{k}")
                    ax.plot(runs.x_r[0, b], runs.y_r[0, b], "o", color=f"C{k}", ms=4)
                    xs.append(runs.x_r[:, b].ravel())
                    ys.append(runs.y_r[:, b].ravel())
                ax.set_title(f"{runs.law}" + ("" if b is None else f" (run {b})"))
                ax.set_aspect("equal")
                ax.set_xlabel("x_r [m]")
            span = _frame_span(rd, np.concatenate(xs), np.concatenate(ys))
            axes[0][0].set_xlim(-span, span)
            axes[0][0].set_ylim(-span, span)
            axes[0][0].set_ylabel("y_r [m]")
            fig.suptitle(f"{all_runs[0].scenario.id}: a typical run per law (median final "
                         "distance error)\nevery UAV, in the target's frame, on one scale")
            save_png(fig, path)
        finally:
            plt.close(fig)


def first_start_figure(all_runs):
    """The GIF's figure, in the target's frame, before its first frame: (fig, lines, heads,
    title), a line and a head of each law's run 0 (empty), and the title to set a frame."""
    import matplotlib.pyplot as plt

    rd = all_runs[0].scenario.guidance.standoff_radius
    fig, ax = plt.subplots(figsize=(5.0, 5.0))
    circle = np.linspace(0.0, 2 * math.pi, 361)
    ax.plot(rd * np.cos(circle), rd * np.sin(circle), "k:", linewidth=1)
    span = _frame_span(rd, np.concatenate([r.x_r[:, 0, 0] for r in all_runs]),
                       np.concatenate([r.y_r[:, 0, 0] for r in all_runs]))
    ax.set_xlim(-span, span)
    ax.set_ylim(-span, span)
    ax.set_aspect("equal")
    ax.set_xlabel("x_r [m]")
    ax.set_ylabel("y_r [m]")
    lines = [ax.plot([], [], color=f"C{k}", label=r.law)[0] for k, r in enumerate(all_runs)]
    heads = [ax.plot([], [], "o", color=f"C{k}", ms=4)[0] for k in range(len(all_runs))]
    ax.legend(loc="upper right")
    title = ax.set_title("")
    fig.tight_layout()
    return fig, lines, heads, title


def first_start_frame(all_runs, lines, heads, title, n):
    """Set the GIF's frame of step ``n``: each law's path up to it, its head, the time."""
    for line, head, r in zip(lines, heads, all_runs):
        line.set_data(r.x_r[:n, 0, 0], r.y_r[:n, 0, 0])
        head.set_data(r.x_r[n - 1:n, 0, 0], r.y_r[n - 1:n, 0, 0])
    title.set_text(f"{all_runs[0].scenario.id}, run 0: t = {all_runs[0].t[n - 1]:.0f} s")


def gif_frames(all_runs):
    """The steps drawn in the GIF: GIF_FRAMES, evenly spread, the last one included."""
    return np.unique(np.linspace(1, len(all_runs[0].t), GIF_FRAMES).astype(int))


def animate_first_start(all_runs, path):
    """Animated GIF of every law flying run 0's start, in the target's frame.

    Blitted: the axes, circle and labels are drawn once, and each frame restores them and draws
    only the moving artists (in a full draw's order), at the save dpi; each frame's palette is
    chosen (Pillow's adaptive palette, as its GIF writer does for an RGB frame) on a thread
    pool while the next is drawn. The GIF is the one matplotlib's ``FuncAnimation`` saved by
    ``PillowWriter`` gives, byte for byte (tested), without its two whole-figure draws a frame."""
    import matplotlib.pyplot as plt
    from PIL import Image

    from .figures import STYLE

    with plt.rc_context(STYLE), ThreadPoolExecutor() as pool:
        fig, lines, heads, title = first_start_figure(all_runs)
        try:
            moving = [*lines, *heads, fig.axes[0].get_legend(), title]
            for artist in moving:
                artist.set_animated(True)
            fig.set_dpi(plt.rcParams["savefig.dpi"])
            fig.canvas.draw()
            background = fig.canvas.copy_from_bbox(fig.bbox)
            images = []
            for n in gif_frames(all_runs):
                first_start_frame(all_runs, lines, heads, title, n)
                fig.canvas.restore_region(background)
                for artist in moving:
                    fig.axes[0].draw_artist(artist)
                rgb = Image.frombuffer("RGBA", fig.canvas.get_width_height(),
                                       bytes(fig.canvas.buffer_rgba())).convert("RGB")
                images.append(pool.submit(rgb.convert, "P", palette=Image.Palette.ADAPTIVE))
        finally:
            plt.close(fig)
    images = [f.result() for f in images]
    buf = io.BytesIO()
    images[0].save(buf, format="gif", save_all=True, append_images=images[1:],
                   duration=1000 // GIF_FPS, loop=0)
    atomic_write_bytes(path, buf.getvalue())


def check_laws(laws):
    """The law names of ``--laws``: ``thesis`` or a law the registry resolves; raises a one-line
    ``ScenarioError`` for a repeat or an empty list, ``LawError`` naming an unknown law."""
    if not laws:
        raise ScenarioError("--laws: give at least one law (e.g. thesis,lvf,gvf)")
    repeated = sorted({law for law in laws if laws.count(law) > 1})
    if repeated:
        raise ScenarioError(f"--laws: {', '.join(repeated)} given twice")
    for law in laws:
        if law != THESIS:
            heading_law(law)


def initial_poses(scenario, runs=None, seed=None, initial=None):
    """(B, N, 3) starts: from ``initial`` (CSV of ``standoff mc``) or ``draw_initial_poses``."""
    if initial is not None:
        return read_initial_states(initial, scenario.uav_count)[1]
    if runs is None or runs < 1:
        raise ScenarioError(f"--runs {runs}: must be >= 1 (or give --initial FILE.csv)")
    return draw_initial_poses(runs, seed, scenario.guidance.standoff_radius, scenario.uav_count)


def compare(source, laws, out, overrides=(), runs=None, seed=0, initial=None, force=False,
            progress=True, figures=True):
    """Run every law of ``laws`` on ``source`` from the same starts and write ``out`` (module
    docstring; ``figures=False``: the table only); returns the comparison rows."""
    check_laws(laws)
    base = load_scenario(source, overrides)
    if base.kind != "tracking":
        raise ScenarioError(f"{base.id}: standoff compare runs tracking scenarios (chapters 3-5), "
                            f"not kind '{base.kind}'")
    for msg in assumption_warnings(base):
        warnings.warn(f"{base.id}: {msg}", AssumptionWarning, stacklevel=2)
    scenarios = [law_scenario(source, overrides, law) for law in laws]
    poses = initial_poses(base, runs, seed, initial)
    out = prepare_output_dir(out, force=force)
    bar = _progress(len(laws) * poses.shape[0]) if progress else None
    try:
        all_runs = [fly_law(law, sc, poses, bar) for law, sc in zip(laws, scenarios)]
    finally:
        if bar is not None:
            bar.close()
    columns = table_columns(base)
    rows = [summary_row(r) for r in all_runs]
    start = (f"--initial {initial}" if initial is not None
             else f"r0 ~ U[0, {START_RADII:g} r_d], bearing and heading ~ U[-pi, pi), seed {seed}")
    description = (f"{poses.shape[0]} runs per law from the same starts ({start}); "
                   f"{base.duration:g} s at dt = {base.dt:g} s; `thesis` is the scenario's own law "
                   f"`{base.control.heading_law}`. Overrides: {', '.join(overrides) or 'none'}.")
    atomic_write_text(inside(out, "comparison.csv"), comparison_csv(rows, columns))
    atomic_write_text(inside(out, "comparison.md"),
                      comparison_markdown(base, rows, columns, description))
    if figures:
        plot_distance(all_runs, inside(out, "distance.png"))
        plot_trajectories(all_runs, inside(out, "trajectories.png"))
        animate_first_start(all_runs, inside(out, "compare.gif"))
    return rows


def _progress(total):
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is a dependency; without it, no bar, same results
        return None
    return tqdm(total=total, unit="run", desc="standoff compare", file=sys.stderr, disable=None,
                dynamic_ncols=True)


def run_compare(args):
    """Entry point of ``standoff compare`` (see ``standoff compare --help``); exit code."""
    laws = [s.strip() for s in args.laws.split(",") if s.strip()]
    rows = compare(args.scenario, laws, args.out, overrides=args.set, runs=args.runs,
                   seed=args.seed, initial=args.initial, force=args.force)
    for row in rows:
        print(f"{row['law']:<10} converged {row['converged']}/{row['runs']}, final distance "
              f"error median {format_value(row['final_distance_error_median_m'])} m, non-finite "
              f"{row['non_finite']}")
    print(f"-> {args.out}/comparison.csv, comparison.md, distance.png, trajectories.png, "
          "compare.gif")
    return 0
