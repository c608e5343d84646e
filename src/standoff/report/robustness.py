"""The report's "Robustness" section (issue 13, item 5): every law in the realistic world.

Registered with ``report.reproduce.add_section`` when imported (``standoff reproduce`` imports
it; ``--skip-robustness`` leaves it out). Four panels, each a row of ``standoff compare``
campaigns of ``BASE`` (ch3.s4: observer, velocity uncertainty, 2 m position noise) for the
thesis's law and the baselines of the Baselines section (``baselines.available_laws``), from
the same ``RUNS`` random starts, ``DURATION`` s each:

- turbulence: Dryden at 100 m, none / light / moderate / severe (MIL-F-8785C levels);
- target motion: every ``[target]`` motion the engine flies;
- sensors: GNSS and target track at 1, 5, 20 Hz with 0, 0.2, 0.5 s latency (the 2 m noise moved
  from ``[noise]`` to the target-track channel, which the engine requires with ``[sensors]``);
- roll: ``[actuator]`` roll time constant 0, 0.5, 1, 2 s.

The measured quantity is the tail distance error, mean |r - r_d| over the last 20 % of a run
(``final_distance_error_median_m`` and ``_p95_m`` of ``comparison.csv``). Every number in the
text comes from those tables. Outputs in ``OUT/robustness/<panel>/<case>/`` (the files of
``standoff compare``) and ``OUT/robustness/<panel>.png``.
"""

import time
from dataclasses import dataclass

from ..scenarios.registry import load_scenario
from .baselines import available_laws
from .compare import THESIS, best_laws, compare, format_value, save_png
from .reproduce import add_section, markdown_html

BASE = "ch3.s4"
RUNS, SEED, DURATION = 16, 1, 200.0
#: The thesis's claim for BASE: "converges to the neighbourhood of the orbit with a small distance
#: error", relative_distance_error < 0.05 (ch3/s4.toml); read on the median run's tail error.
#: Also issue 13's closing-note threshold (5 % of r_d).
CLAIM_FRACTION = 0.05
MEDIAN, P95 = "final_distance_error_median_m", "final_distance_error_p95_m"
#: Overrides applied to every campaign first (none for the report; tests shorten the runs).
OVERRIDES = ()

_DRYDEN = ["world.turbulence.altitude=100.0"]
_SENSOR_BASE = ["noise.position_noise_std=0.0", "sensors.target_noise_std=2.0"]


@dataclass(frozen=True)
class Panel:
    """One robustness panel: ``cases`` [(label, overrides)] in the order of the x axis;
    ``ordered``: the cases grow in severity (the claim is quoted as "holds up to")."""

    name: str
    title: str
    cases: tuple
    ordered: bool = True


def _sensor_cases():
    return tuple((f"{rate:g} Hz, {lat:g} s",
                  _SENSOR_BASE + [f"sensors.{ch}_{key}={value!r}" for ch in ("gnss", "target")
                                  for key, value in (("rate_hz", rate), ("latency_s", lat))])
                 for rate in (20.0, 5.0, 1.0) for lat in (0.0, 0.2, 0.5))


PANELS = (
    Panel("turbulence", "Dryden turbulence at 100 m (MIL-F-8785C low-altitude levels)",
          (("none", []),) + tuple((level, _DRYDEN + [f'world.turbulence.level="{level}"'])
                                  for level in ("light", "moderate", "severe"))),
    Panel("target", "target motion (laws assume the nominal (2, 3) m/s; observer on)", (
        ("constant", ['target.motion="constant"', "target.velocity=[2.0, 3.0]"]),
        ("turning", ['target.motion="turning"', "target.velocity=[2.0, 3.0]",
                     "target.turn_rate=0.05"]),
        ("singer", ['target.motion="singer"', "target.velocity=[2.0, 3.0]",
                    "target.acceleration_std=0.5", "target.maneuver_time_constant=20.0",
                    "target.max_speed=8.0"]),
        ("waypoints", ['target.motion="waypoints"', "target.speed=3.6", "target.loop=true",
                       "target.waypoints=[[0.0, 0.0], [300.0, 450.0], [600.0, 0.0]]"]),
        ("stop_and_go", ['target.motion="stop_and_go"', "target.velocity=[2.0, 3.0]",
                         "target.go_time=30.0", "target.stop_time=15.0"]),
        ("evasive", ['target.motion="evasive"', "target.velocity=[2.0, 3.0]",
                     "target.max_turn_rate=0.1"])), ordered=False),
    Panel("sensors", "GNSS and target track: rate and latency (both channels)", _sensor_cases(),
          ordered=False),
    Panel("roll", "roll time constant of [actuator] (max_bank 1.2 rad)",
          tuple((f"{tau:g} s", ["actuator.max_bank=1.2", f"actuator.roll_time_constant={tau!r}"])
                for tau in (0.0, 0.5, 1.0, 2.0))),
)


def run_panel(out, panel, laws):
    """[(label, rows)] of ``panel``: one compare campaign per case, written into out/<panel>/."""
    results = []
    for k, (label, overrides) in enumerate(panel.cases):
        t0 = time.perf_counter()
        rows = compare(BASE, laws, out / panel.name / f"case_{k}",
                       overrides=[f"duration={DURATION!r}", *OVERRIDES, *overrides], runs=RUNS,
                       seed=SEED, force=True, progress=False, figures=False)
        results.append((label, rows))
        print(f"robustness: {panel.name}, {label}: {len(laws)} laws x {RUNS} runs, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
    return results


def panel_table(results, laws):
    """Markdown lines: one row per law, 'median / p95 m' of the tail error per case."""
    lines = ["| law | " + " | ".join(label for label, _ in results) + " |",
             "|" + "---|" * (len(results) + 1)]
    for law in laws:
        cells = [f"{format_value({r['law']: r for r in rows}[law][MEDIAN])} / "
                 f"{format_value({r['law']: r for r in rows}[law][P95])}" for _, rows in results]
        lines.append(f"| {law} | " + " | ".join(cells) + " |")
    return lines


def plot_panel(panel, results, laws, path):
    """Tail distance error median and 95th percentile per case, one line per law."""
    import matplotlib.pyplot as plt

    from .figures import STYLE, plain_log_labels

    labels = [label for label, _ in results]
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.0))
        try:
            for ax, column, what in ((axes[0], MEDIAN, "median"), (axes[1], P95, "95th pct")):
                for k, law in enumerate(laws):
                    y = [max({r["law"]: r for r in rows}[law][column], 1e-6) for _, rows in results]
                    ax.semilogy(range(len(labels)), y, "o-", color=f"C{k}", label=law)
                plain_log_labels(ax.yaxis)
                ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right")
                ax.set_ylabel(f"tail distance error, {what} [m]")
            axes[1].legend()
            fig.suptitle(f"{BASE}: {panel.title}")
            fig.tight_layout()
            save_png(fig, path)
        finally:
            plt.close(fig)


def best_per_case(results):
    """[(label, best median value, [laws])]: the least median tail error of each case."""
    return [(label, *best_laws(rows, MEDIAN)) for label, rows in results]


def first_exceeding(results, law, limit, column=MEDIAN):
    """The first case label (in panel order) where ``law``'s ``column`` (default the median
    tail error) exceeds ``limit`` [m], with its value; (None, None) if none does."""
    for label, rows in results:
        value = {r["law"]: r for r in rows}[law][column]
        if not value <= limit:
            return label, value
    return None, None


def claim_line(panel, results, limit, column=MEDIAN):
    """Words on the thesis claim of BASE (tail error < CLAIM_FRACTION r_d) in ``panel``, read on
    ``column``: the median run (default) or the 95th percentile (P95)."""
    values = [(label, {r["law"]: r for r in rows}[THESIS][column]) for label, rows in results]
    holds = [label for label, v in values if v < limit]
    fails = [(label, v) for label, v in values if not v < limit]
    run = "median run" if column == MEDIAN else "95th-percentile run"
    head = (f"{BASE}'s small-distance-error claim (tail error < {CLAIM_FRACTION:g} r_d = "
            f"{limit:g} m, {run}, thesis law)")
    if not fails:
        return f"{head} holds in every case of this panel."
    if panel.ordered:
        first = fails[0][0]
        k = [label for label, _ in values].index(first)
        if k == 0:
            return (f"{head} does not hold even in the first case, {first} "
                    f"({format_value(fails[0][1])} m).")
        return (f"{head} holds up to {values[k - 1][0]}; it stops holding at {first} "
                f"({format_value(fails[0][1])} m).")
    return (f"{head} holds in {'; '.join(holds) or 'no case'}; it does not hold in "
            + "; ".join(f"{label} ({format_value(v)} m)" for label, v in fails) + ".")


@add_section(skip="skip_robustness")
def robustness_section(out_dir, args):
    """(markdown, html) of the Robustness section; writes OUT/robustness/."""
    out = out_dir / "robustness"
    laws, _ = available_laws()
    rd = load_scenario(BASE).guidance.standoff_radius
    limit = CLAIM_FRACTION * rd
    md = ["\n## Robustness\n",
          f"Each law ({', '.join(laws)}) flies {BASE} in a realistic world (docs/world.md) from "
          f"the same {RUNS} random starts (r0 ~ U[0, 5 r_d], seed {SEED}), {DURATION:g} s per "
          "run. Each cell: tail distance error (mean |r - r_d| over the last 20 % of a run) "
          "median / 95th percentile over the runs [m].\n"]
    panels = {}
    for panel in PANELS:
        results = run_panel(out, panel, laws)
        panels[panel.name] = results
        md.append(f"### {panel.title}\n")
        md += panel_table(results, laws) + [""]
        plot_panel(panel, results, laws, out / f"{panel.name}.png")
        md.append(f"![{panel.name}](robustness/{panel.name}.png)\n")
        wins = {}
        for label, value, best in best_per_case(results):
            for law in best:
                wins.setdefault(law, []).append(label)
        md += [f"- Keeps its orbit best (least median tail error) in {len(cases)} of "
               f"{len(results)} cases: **{law}** ({'; '.join(cases)})."
               for law, cases in sorted(wins.items(), key=lambda kv: -len(kv[1]))]
        md += [f"- {claim_line(panel, results, limit, column)}" for column in (MEDIAN, P95)]
        md.append("")
    if "turbulence" in panels:
        md.append(f"Closing note: the turbulence level at which each law's tail error first "
                  f"exceeds {CLAIM_FRACTION:.0%} of r_d ({limit:g} m), on the median run and on "
                  "the 95th-percentile run:\n")
        for law in laws:
            cells = []
            for column in (MEDIAN, P95):
                label, value = first_exceeding(panels["turbulence"], law, limit, column)
                first = label == panels["turbulence"][0][0]
                cells.append("none up to severe" if label is None else
                             f"{'already at ' if first else 'at '}{label} ({format_value(value)} m)")
            md.append(f"- **{law}**: median {cells[0]}; 95th percentile {cells[1]}.")
        md.append("")
    text = "\n".join(md) + "\n"
    return text, markdown_html(text)

