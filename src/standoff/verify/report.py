"""The report's "Verification" section: one row per claim from the default campaign.

Registered with ``standoff.report.reproduce.add_section`` when ``standoff.verify`` is imported
(the CLI imports it to add ``standoff verify``). Runs every available campaign at its default N
(< 5 min on 2 cores, measured in docs/performance.md) into ``OUT/verification/``.
"""

import html

from ..report.reproduce import add_section
from .cli import run_claims


def _row_md(cid, r):
    if r.get("unavailable"):
        return f"| {cid} | {r['statement']} | {r['proven']} | 0 | - | unavailable: {r['unavailable']} | |"
    w = r["worst"]
    return (f"| {cid} | {r['statement']} | {r['proven']} | {r['cases']} | {r['held']} | "
            f"margin {w['margin']:.4g} (case {w['case_index']}) | `{r['replay']}` |")


@add_section
def verification_section(out_dir, args):
    """(markdown, html) of the Verification section; writes OUT/verification/."""
    folder = out_dir / "verification"
    records = run_claims([], runs=None, seed=0, out=folder, progress=False)
    md = ["\n## Verification\n",
          "Each claim checked over random cases of its documented distribution (seed 0, default N; "
          "`standoff verify --runs 100000` is the full campaign). Distributions, predicates and "
          "every worst case are in `verification/verification.json`.\n",
          "| claim | statement | proven | cases | held | worst case | replay |",
          "|---|---|---|---|---|---|---|"]
    rows = []
    for cid, r in records.items():
        md.append(_row_md(cid, r))
        if r.get("unavailable"):
            cells = [cid, r["statement"], str(r["proven"]), "0", "-", "unavailable: " + r["unavailable"], ""]
        else:
            cells = [cid, r["statement"], str(r["proven"]), str(r["cases"]), str(r["held"]),
                     f"margin {r['worst']['margin']:.4g} (case {r['worst']['case_index']})",
                     r["replay"]]
        bad = r["proven"] and r["cases"] and r["held"] < r["cases"]
        rows.append(f"<tr class='{'bad' if bad else 'ok'}'>" + "".join(
            f"<td>{'<code>' if k == 6 else ''}{html.escape(c)}{'</code>' if k == 6 else ''}</td>"
            for k, c in enumerate(cells)) + "</tr>")
    figs = [f"<figure><img src='verification/{html.escape(r[k])}'><figcaption>{html.escape(cid)}"
            f"</figcaption></figure>" for cid, r in records.items() for k in ("histogram", "figure") if k in r]
    md += [f"![{cid}](verification/{r[k]})" for cid, r in records.items()
           for k in ("histogram", "figure") if k in r]
    body = ("<h2>Verification</h2><table><tr><th>claim</th><th>statement</th><th>proven</th>"
            "<th>cases</th><th>held</th><th>worst case</th><th>replay</th></tr>" + "".join(rows)
            + "</table><div class='figs'>" + "".join(figs) + "</div>")
    return "\n".join(md) + "\n", body
