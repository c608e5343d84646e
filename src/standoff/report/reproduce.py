"""``standoff reproduce``: every shipped scenario, every figure, and the report.

Writes ``OUT/<scenario id>/`` (metrics.json, timeseries.csv, figures) for each scenario, then
``OUT/index.html`` and ``OUT/README.md``: each scenario's figures and a table of its claims with
the measured value and the verdict. A claim that does not hold is shown "not reproduced" with its
measured figure and the analysis in its ``note``; nothing is hidden.
"""

import html
import json
import time
from pathlib import Path

from ..errors import EXIT_RUN_FAILED
from ..fileio import atomic_write_text, check_output_dir, inside, prepare_output_dir
from ..scenarios.registry import load_scenario, shipped
from ..scenarios.runner import claims, run
from .figures import figure_filename, title
from .outputs import write_run

_EXTRA_SECTIONS = []


def add_section(builder=None, *, skip="skip_verify"):
    """Register ``builder(out_dir, args) -> (markdown, html)`` appended to the report, left out
    when ``args.<skip>`` is true; a decorator, bare or with ``skip=``."""
    def register(fn):
        _EXTRA_SECTIONS.append((fn, skip))
        return fn
    return register if builder is None else register(builder)


def _fmt(x):
    if isinstance(x, float):
        return f"{x:.4g}"
    if isinstance(x, list):
        return "[" + ", ".join(_fmt(v) for v in x) + "]"
    return str(x)


def reproduce(args):
    """Run everything and write the report; returns 0, or 3 (``EXIT_RUN_FAILED``) if a run
    failed (its claims are shown "not measurable (run failed)"). ``--out`` is checked first
    (non-empty: needs ``--force``), and every scenario id is loaded before anything runs."""
    force = getattr(args, "force", False)
    check_output_dir(Path(args.out), force=force)
    ids = args.only or list(shipped())
    for sid in ids:
        load_scenario(sid)
    out = prepare_output_dir(Path(args.out), force=force)
    runs, all_metrics = {}, {}
    for k, sid in enumerate(ids, 1):
        t0 = time.perf_counter()
        sc = load_scenario(sid)
        srun = run(sc)
        folder = out / sid
        folder.mkdir(exist_ok=True)
        write_run(srun, folder)
        runs[sid], all_metrics[sid] = srun, srun.metrics
        print(f"[{k}/{len(ids)}] {sid}: {len(sc.figures)} figures, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
    results = {sid: claims(r, all_metrics) for sid, r in runs.items()}
    md, body = [_md_header(results)], [_html_header(results)]
    for sid, srun in runs.items():
        m, h = _scenario_section(sid, srun, results[sid])
        md.append(m)
        body.append(h)
    for builder, skip in _EXTRA_SECTIONS:
        if not getattr(args, skip, False):
            m, h = builder(out, args)
            md.append(m)
            body.append(h)
    atomic_write_text(inside(out, "README.md"), "\n".join(md))
    atomic_write_text(inside(out, "index.html"), _html_page("\n".join(body)))
    atomic_write_text(inside(out, "claims.json"), json.dumps(
        {sid: [c.__dict__ | {"verdict": c.verdict} for c in cs] for sid, cs in results.items()},
        indent=2, default=str) + "\n")
    n = sum(len(cs) for cs in results.values())
    ok = sum(c.holds for cs in results.values() for c in cs)
    print(f"report: {out}/index.html — {ok}/{n} claims reproduced, "
          f"{n - ok} shown as not reproduced")
    return EXIT_RUN_FAILED if any(r.failed for r in runs.values()) else 0


def _md_header(results):
    n = sum(len(cs) for cs in results.values())
    ok = sum(c.holds for cs in results.values() for c in cs)
    return (f"# standoff — thesis reproduction report\n\n{ok} of {n} claims of the thesis's text "
            f"reproduced at the thesis's own values; the others are shown as *not reproduced* with "
            f"the measured figure and the reason found.\n")


def _html_header(results):
    return "<h1>standoff — thesis reproduction report</h1>" + "<p>" + html.escape(
        _md_header(results).split("\n\n", 1)[1]) + "</p>"


def _scenario_section(sid, srun, cres):
    sc = srun.scenario
    md = [f"\n## {sid}: {sc.title}\n", sc.description + "\n"]
    for w in srun.warnings:
        md.append(f"> warning: {w}\n")
    md.append("| claim (thesis) | source | check | measured | verdict |\n|---|---|---|---|---|")
    rows = []
    for c in cres:
        verdict = "pass" if c.holds else "**not reproduced**"
        md.append(f"| {c.text} | {c.source} | `{c.check}` | {_fmt(c.measured)} | {verdict} |")
        if not c.holds and c.note:
            md.append(f"| ↳ *{c.note}* | | | | |")
        rows.append("<tr class='{}'><td>{}</td><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td></tr>"
                    .format("ok" if c.holds else "bad", html.escape(c.text), html.escape(c.source),
                            html.escape(c.check), html.escape(_fmt(c.measured)),
                            "pass" if c.holds else "not reproduced" + (
                                f"<br><small>{html.escape(c.note)}</small>" if c.note else "")))
    md.append("")
    figs_html = []
    for f in sc.figures:
        name = f"{sid}/{figure_filename(f)}"
        md.append(f"![{title(f)}]({name})\n")
        figs_html.append(f"<figure><img src='{html.escape(name)}' alt='{html.escape(title(f))}'>"
                         f"<figcaption>{html.escape(title(f))}</figcaption></figure>")
    warn = "".join(f"<p class='warn'>warning: {html.escape(w)}</p>" for w in srun.warnings)
    h = (f"<h2>{html.escape(sid)}: {html.escape(sc.title)}</h2><p>{html.escape(sc.description)}</p>{warn}"
         "<table><tr><th>claim (thesis)</th><th>source</th><th>check</th><th>measured</th><th>verdict</th></tr>"
         + "".join(rows) + "</table><div class='figs'>" + "".join(figs_html) + "</div>")
    return "\n".join(md), h


def markdown_html(text):
    """A section's markdown as HTML: Python-Markdown with its tables extension."""
    import markdown

    return markdown.markdown(text, extensions=["tables"])


def _html_page(body):
    css = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}"
           "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;"
           "font-size:90%;vertical-align:top}tr.ok td:last-child{color:#070}tr.bad td:last-child"
           "{color:#a00;font-weight:bold}.figs{display:flex;flex-wrap:wrap}figure{width:48%;margin:"
           "0.5%}figure img{width:100%}figcaption{font-size:85%}.warn{color:#a60}"
           "p img{max-width:100%}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>standoff report</title>"
            f"<style>{css}</style></head><body>{body}</body></html>\n")


# The 6-DOF section registers itself first, whenever the report is built (it imports
# ``add_section`` from here, so it comes last).
from . import fdm_section  # noqa: E402,F401
