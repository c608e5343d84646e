"""Running the campaigns for ``standoff verify`` and the report: verification.json records,
margin histograms. Imported by ``verify.cli`` (lazily, inside the command) and ``verify.report``.
"""

import json
import math
import textwrap
from pathlib import Path

import numpy as np

from ..campaign import (HELD, INCONCLUSIVE, VIOLATED, VIOLATION_CLAIM, VIOLATION_NONE,
                        VIOLATION_NONFINITE, VIOLATION_STALLED, run_campaign, wilson_interval)
from ..fileio import atomic_write_text, inside


def _reason(result):
    """Why the worst case came out as it did: the violation, or the inconclusive horizon, and
    its measured columns."""
    c, i = result.campaign, result.worst_index
    code = int(result.columns["violated"][i])
    outcome = result.worst_outcome
    why = {VIOLATED: {VIOLATION_NONE: "the margin is NaN",
                      VIOLATION_CLAIM: c.violated_definition,
                      VIOLATION_NONFINITE: "the run stopped on a non-finite state",
                      VIOLATION_STALLED: "stalled: the error fell by less than half when the "
                                         "horizon doubled"}[code],
           INCONCLUSIVE: "not settled at the capped horizon, no violation seen",
           HELD: "held"}[outcome]
    measured = ", ".join(f"{k} = {float(v[i]):.4g}" for k, v in result.columns.items()
                         if k not in ("violated",))
    return f"{outcome}: {why}; measured: {measured}"


def campaign_record(result):
    """The verification.json entry of one ``CampaignResult`` (``overrides``: its ``--set``)."""
    c = result.campaign
    rec = {"statement": c.statement, "proven": c.proven, "cases": result.cases,
           "held": result.held, "violated": result.violated, "inconclusive": result.inconclusive,
           "worst": {"case_index": result.worst_index, "outcome": result.worst_outcome,
                     "margin": result.worst_margin, "reason": _reason(result),
                     "case": result.worst_case},
           "replay": result.replay, "distribution": c.distribution,
           "held_definition": c.held_definition, "violated_definition": c.violated_definition,
           "horizon_rule": c.horizon_rule, "mutation": list(c.mutation),
           "mutation_note": c.mutation_note, "seed": result.seed,
           "elapsed_s": round(result.elapsed_s, 3)}
    if result.mutation:
        rec["overrides"] = list(result.mutation)
    if not c.proven:
        lo, hi = wilson_interval(result.held, result.cases)
        rec["held_fraction"] = result.held / result.cases
        rec["held_fraction_wilson95"] = [lo, hi]
    return rec


def unavailable_record(campaign):
    """The verification.json entry of a campaign that cannot run."""
    return {"statement": campaign.statement, "proven": campaign.proven, "cases": 0, "held": 0,
            "violated": 0, "inconclusive": 0, "worst": None, "replay": None,
            "unavailable": campaign.unavailable}


def failed_claims(records):
    """Ids of the proven claims with at least one violated case."""
    return [cid for cid, r in records.items() if r["proven"] and r["violated"] > 0]


def counts_text(r):
    """'held H, violated V, inconclusive I of N' (plus the Wilson interval of a statistical claim)."""
    text = f"held {r['held']}, violated {r['violated']}, inconclusive {r['inconclusive']} of {r['cases']}"
    if "held_fraction_wilson95" in r:
        lo, hi = r["held_fraction_wilson95"]
        text += f" (held {r['held_fraction']:.3f}, 95 % Wilson [{lo:.3f}, {hi:.3f}])"
    return text


def margin_bin_edges(margins):
    """Bin edges of the margin histogram, from min(0, margins) to max(0, margins), so that the
    threshold 0 is on the axis: the data's own 10 to 60 bins (one per 10 cases) where at most
    60 bins reach 0, else 60 equal bins (margins that all but coincide, e.g. a claim that holds
    by the same margin in every case, then fill one visible bar, not a sliver)."""
    lo, hi = min(0.0, float(margins.min())), max(0.0, float(margins.max()))
    hi = hi if hi > lo else lo + 1.0
    width = max(float(np.ptp(margins)) / min(60, max(10, margins.size // 10)), (hi - lo) / 60)
    bins = math.ceil((hi - lo) / width - 1e-9)          # 1e-9: round-off adds no bin
    return np.linspace(lo, hi, min(60, bins) + 1)


def histogram_title(result):
    """The counts, and on a second line the overrides every case flew with (``--set``)."""
    title = (f"{result.campaign.id}: {result.held} held, {result.violated} violated, "
             f"{result.inconclusive} inconclusive")
    if result.mutation:
        title += "\n" + textwrap.shorten("flown with " + ", ".join(result.mutation), 90,
                                          placeholder=" ...")
    return title


def write_histogram(result, path):
    """Histogram PNG of the campaign's margins (0 = the claim's threshold)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = result.columns["margin"]
    m = m[np.isfinite(m)]
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    if m.size:
        ax.hist(m, bins=margin_bin_edges(m), color="C0")
    ax.axvline(0.0, color="C3", ls="--", label="threshold (held: margin >= 0)")
    ax.set_xlabel(result.campaign.margin_label)
    ax.set_ylabel("cases")
    ax.set_title(histogram_title(result), fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run_claims(ids, runs=None, seed=0, dask=None, out=None, progress=True, log=print, sets=()):
    """Run the campaigns ``ids`` (all when empty); returns {id: record} and writes ``out``.

    ``sets``: override strings simulated in every case (e.g. another heading law,
    ``'control.heading_law="my_law.py:LAW"'``), part of each replay command."""
    from ..campaign import _client
    from .campaigns import CAMPAIGNS

    records, results = {}, {}
    if sets:
        log(f"verify: every case flown with {', '.join(sets)}; a claim's statement and proof are "
            "for the scenario as written, so its counts say whether this closed loop meets the "
            "claim's predicate")
    client = owned = None
    if dask is not None:
        client, owned = _client(dask)
    try:
        for cid in ids or list(CAMPAIGNS):
            c = CAMPAIGNS[cid]
            if c.unavailable:
                records[cid] = unavailable_record(c)
                log(f"{cid}: unavailable — {c.unavailable}")
                continue
            r = run_campaign(c, runs=runs, seed=seed, client=client, progress=progress,
                             mutation=tuple(sets))
            results[cid], records[cid] = r, campaign_record(r)
            log(f"{cid}: {counts_text(records[cid])}; worst {r.worst_outcome}, margin "
                f"{r.worst_margin:.4g}; {r.elapsed_s:.1f} s")
    finally:
        if owned is not None:
            client.close()
            owned.close()
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        for cid, r in results.items():
            write_histogram(r, inside(out, f"{cid}_margin.png"))
            records[cid]["histogram"] = f"{cid}_margin.png"
            if r.campaign.plot is not None:
                r.campaign.plot(r.columns, inside(out, f"{cid}.png"))
                records[cid]["figure"] = f"{cid}.png"
        atomic_write_text(inside(out, "verification.json"),
                          json.dumps({"claims": records}, indent=2, default=float) + "\n")
    return records
