"""The report's "Baselines" section (issue 12): the thesis's laws against the baseline laws.

Registered with ``report.reproduce.add_section`` when imported (``standoff reproduce`` imports
it; ``--skip-baselines`` leaves it out). Three campaigns of ``standoff compare``, every number in the text taken from the measured
tables:

- (i) the thesis scenarios ``THESIS_SCENARIOS`` with random starts;
- (ii) a sweep of |T| / v0 (``SPEED_RATIOS``, T along x, at ch3.s1's w_max) and ch3.s1 at w_max
  just below and just above the feasibility condition (3.7);
- (iii) the threat zone of chapter 4: the exposure of each law, the baselines not knowing the zone.

Outputs in ``OUT/baselines/<campaign>/`` (the files of ``standoff compare``) and
``OUT/baselines/speed_sweep.png``.
"""

import math
import time

from ..analysis.tracking import required_heading_rate
from ..control.registry import HEADING_LAWS
from ..scenarios.registry import load_scenario
from .compare import (HIGHER_IS_BETTER, LOWER_IS_BETTER, THESIS, best_laws, best_lines, compare,
                      format_value, markdown_table, non_convergence_lines, save_png,
                      table_columns)
from .reproduce import add_section, markdown_html

#: The laws of issue 12, in table order; the ones not registered in this build are skipped.
WANTED_LAWS = (THESIS, "npfg", "l1", "lvf", "gvf")
THESIS_SCENARIOS = ("ch3.s1", "ch3.s4", "ch4.s1")
RUNS, SEED = 64, 1
SPEED_RATIOS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2)
SWEEP_RUNS = 16
#: w_max at these multiples of the right-hand side of (3.7): just below and just above it.
FEASIBILITY_FACTORS = (0.95, 1.05)
#: Lowest final distance error drawn on the sweep's log axis [m] (NPFG reaches ~1e-11 m).
ERROR_FLOOR_M = 1e-6
#: Overrides applied to every campaign first (none for the report; tests shorten the runs).
OVERRIDES = ()


def available_laws():
    """(laws to run, laws of issue 12 not registered in this build)."""
    run = [law for law in WANTED_LAWS if law == THESIS or law in HEADING_LAWS]
    return run, [law for law in WANTED_LAWS if law not in run]


def speed_overrides(ratio, airspeed):
    """Overrides giving T = (ratio v0, 0): a still target in a wind of -ratio v0 along x."""
    return ["world.target_velocity=[0.0, 0.0]", f"world.wind_velocity=[{-ratio * airspeed!r}, 0.0]"]


def _campaign(out, name, source, overrides, laws, runs, figures):
    """Rows of one compare campaign, written into out/<name>; a line says when it is done."""
    t0 = time.perf_counter()
    rows = compare(source, laws, out / name, overrides=[*OVERRIDES, *overrides], runs=runs,
                   seed=SEED, force=True, progress=False, figures=figures)
    print(f"baselines: {name}, {len(laws)} laws x {runs} runs, {time.perf_counter() - t0:.1f} s",
          flush=True)
    return rows


def where_each_law_is_best(tables):
    """{law: [(campaign, column), ...]} over ``tables`` {campaign: (rows, columns)}."""
    wins = {}
    for campaign, (rows, columns) in tables.items():
        for column in [c for c in columns if c in LOWER_IS_BETTER + HIGHER_IS_BETTER]:
            _, best = best_laws(rows, column)
            if len(best) < len(rows):               # a tie of every law is nobody's win
                for law in best:
                    wins.setdefault(law, []).append((campaign, column))
    return wins


def plot_speed_sweep(sweep, laws, path):
    """Final distance error median and converged fraction against |T| / v0, one line per law."""
    import matplotlib.pyplot as plt

    from .figures import STYLE, plain_log_labels

    with plt.rc_context(STYLE):
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.0, 3.8))
        try:
            for k, law in enumerate(laws):
                pts = [(ratio, {r["law"]: r for r in rows}[law]) for ratio, rows in sweep]
                x = [p for p, _ in pts]
                ax1.semilogy(x, [max(r["final_distance_error_median_m"], ERROR_FLOOR_M)
                                 for _, r in pts],
                             "o-", color=f"C{k}", label=law)
                ax2.plot(x, [r["converged"] / r["runs"] for _, r in pts], "o-", color=f"C{k}",
                         label=law)
            plain_log_labels(ax1.yaxis)
            ax1.set_xlabel("|T| / v0")
            ax1.set_ylabel(f"final distance error, median [m] (floor {ERROR_FLOOR_M:g})")
            ax2.set_xlabel("|T| / v0")
            ax2.set_ylabel("fraction of runs converged")
            ax2.legend()
            fig.suptitle("ch3.s1 with T = (ratio v0, 0), w_max = 0.5 rad/s")
            fig.tight_layout()
            save_png(fig, path)
        finally:
            plt.close(fig)


def _sweep_table(points, laws):
    """Markdown lines: one row per sweep point, 'converged/runs, final error median' per law."""
    lines = ["| case | " + " | ".join(laws) + " |", "|" + "---|" * (len(laws) + 1)]
    for label, rows in points:
        by = {r["law"]: r for r in rows}
        cells = [f"{by[law]['converged']}/{by[law]['runs']}, "
                 f"{format_value(by[law]['final_distance_error_median_m'])} m" for law in laws]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _sweep_best(points):
    """One line per sweep point: the best law by runs converged, then by final distance error."""
    lines = []
    for label, rows in points:
        key = [(-r["converged"], r["final_distance_error_median_m"]) for r in rows]
        best = [r["law"] for r, k in zip(rows, key) if k == min(key)]
        lines.append(f"- {label}: best {', '.join(best)} (most runs converged, then the "
                     "least final distance error).")
    return lines


@add_section(skip="skip_baselines")
def baselines_section(out_dir, args):
    """(markdown, html) of the Baselines section; writes OUT/baselines/."""
    out = out_dir / "baselines"
    laws, missing = available_laws()
    md = ["\n## Baselines\n",
          f"The thesis's laws against the baseline laws ({', '.join(laws)}), each from the same "
          f"random starts (r0 ~ U[0, 5 r_d], bearing and heading ~ U[-pi, pi), seed {SEED}) with "
          "its source's default parameters; `thesis` is each scenario's own law. Every baseline "
          "flies the orbit in the target's frame with the thesis law's estimate of T "
          "(docs/baselines.md)."
          + (f" Not registered in this build, so not compared: {', '.join(missing)}." if missing
             else "") + "\n"]
    tables = {}
    md.append("### (i) The thesis's scenarios\n")
    for sid in THESIS_SCENARIOS:
        rows = _campaign(out, sid, sid, [], laws, RUNS, figures=True)
        columns = table_columns(load_scenario(sid))
        tables[sid] = (rows, columns)
        md += [f"**{sid}** ({RUNS} runs per law)\n"] + markdown_table(rows, columns) + [""]
        md += best_lines(rows, columns) + [""]
        md += non_convergence_lines(rows, load_scenario(sid).guidance.standoff_radius) + [""]
        md += [f"![{sid}: distance](baselines/{sid}/distance.png)",
               f"![{sid}: trajectories](baselines/{sid}/trajectories.png)",
               f"[{sid}: every law from run 0's start (GIF)](baselines/{sid}/compare.gif)\n"]

    md.append("### (ii) Target speed and the feasibility condition (3.7)\n")
    v0 = load_scenario("ch3.s1").uav.airspeed
    sweep, points = [], []
    for ratio in SPEED_RATIOS:
        rows = _campaign(out, f"speed_{ratio:g}", "ch3.s1", speed_overrides(ratio, v0),
                                  laws, SWEEP_RUNS, figures=False)
        sweep.append((ratio, rows))
        points.append((f"\\|T\\|/v0 = {ratio:g}", rows))
    md.append(f"ch3.s1 with T = (ratio v0, 0) known, w_max = 0.5 rad/s, {SWEEP_RUNS} runs per "
              "point; each cell: runs converged / runs, final distance error median.\n")
    md += _sweep_table(points, laws) + [""]
    md += _sweep_best(points) + [""]
    plot_speed_sweep(sweep, laws, out / "speed_sweep.png")
    md.append("![|T|/v0 sweep](baselines/speed_sweep.png)\n")
    base = load_scenario("ch3.s1")
    tv = math.hypot(*base.world.moving_target_velocity)
    w_req = required_heading_rate(base.uav.airspeed, tv, base.guidance.standoff_radius)
    w_points = []
    for factor in FEASIBILITY_FACTORS:
        w = factor * w_req
        rows = _campaign(out, f"wmax_{factor:g}", "ch3.s1",
                                  [f"uav.max_heading_rate={w!r}"], laws, SWEEP_RUNS, figures=False)
        w_points.append((f"w_max = {factor:g} x (3.7) = {w:.4g} rad/s", rows))
    md.append(f"ch3.s1 (|T| = {tv:.4g} m/s) at w_max just below and above the right-hand side "
              f"of (3.7), {w_req:.4g} rad/s:\n")
    md += _sweep_table(w_points, laws) + [""]
    md += _sweep_best(w_points) + [""]

    md.append("### (iii) The threat zone of chapter 4\n")
    threat = [(sid, t) for sid, t in tables.items() if "exposure_fraction" in t[1]]
    for sid, (rows, _) in threat:
        md.append(f"{sid}: the baselines do not know the zone (r_t = "
                  f"{load_scenario(sid).control.threat_radius:g} m).\n")
        md += ["| law | exposure_time_median_s | exposure_fraction | runs started inside | "
               "runs entered from outside | exposure of the exposed runs, median [s] |",
               "|---|---|---|---|---|---|"]
        md += [f"| {r['law']} | {format_value(r['exposure_time_median_s'])} | "
               f"{format_value(r['exposure_fraction'])} | {r['started_inside']} | "
               f"{r['entered_from_outside']} | {format_value(r['exposure_of_exposed_median_s'])} |"
               for r in rows]
        for column, what in (("entered_from_outside", "fewest entries from outside"),
                             ("exposure_of_exposed_median_s", "least exposure once exposed")):
            value, best = best_laws(rows, column)
            md.append(f"\n{what.capitalize()}: {', '.join(best)} ({format_value(value)}).")
        md.append("")

    md.append("### Where each law is best\n")
    wins = where_each_law_is_best(tables)
    for law in laws:
        cells = wins.get(law, [])
        md.append(f"- **{law}**: best (ties included) in " + (
            "; ".join(f"{c} ({s})" for s, c in cells) if cells else "no column") + ".")
    if THESIS_SCENARIOS[0] in tables:
        rows, columns = tables[THESIS_SCENARIOS[0]]
        beaten = [line for line in best_lines(rows, columns) if "beats the thesis" in line]
        md.append(f"\nClosing note, table (i) {THESIS_SCENARIOS[0]}: "
                  + (f"a baseline beats the thesis's law in {len(beaten)} column(s): "
                     + " ".join(b[2:] + "." for b in beaten) if beaten
                     else "no baseline beats the thesis's law in any column.") + "\n")
    text = "\n".join(md) + "\n"
    return text, markdown_html(text)

