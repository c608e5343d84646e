"""``standoff verify``: run the verification campaigns, write verification.json and histograms.

    standoff verify [CLAIM ...] [--runs N] [--seed S] [--dask ADDRESS|local] [--out DIR]
                    [--force] [--set KEY=VALUE ...]

Without CLAIM every available campaign runs; without --runs each uses its default N (>= 100
cases of every proven claim); ``--runs 100000`` is the full campaign (campaigns with a per-case
numerical search are capped at their ``max_runs``). Each case is held, violated (a real
counterexample) or inconclusive (not settled at the capped horizon). Exit 0 when no proven
claim has a violated case, 1 when one has, 2 on bad input.
"""

import sys
import time
from pathlib import Path

from ..errors import InputError
from ..fileio import check_output_dir

EXIT_FAILED = 1
#: Largest --runs accepted (a campaign keeps a few float64 columns per case: 10^8 x 4 x 8 B).
MAX_RUNS = 10**8


def cmd_verify(args):
    from ..campaign import probe_scheduler

    if args.dask not in (None, "local"):
        probe_scheduler(args.dask)              # before the campaigns' imports: fails fast
    from .campaigns import CAMPAIGNS
    from .records import failed_claims, run_claims

    unknown = [c for c in args.claims if c not in CAMPAIGNS]
    if unknown:
        raise InputError(f"unknown claim(s) {', '.join(unknown)[:200]}; known: {', '.join(CAMPAIGNS)}")
    if args.runs is not None and not 1 <= args.runs <= MAX_RUNS:
        raise InputError(f"--runs {args.runs}: is not within [1, {MAX_RUNS}]")
    if not 0 <= args.seed < 2**63:
        raise InputError(f"--seed {args.seed}: is not within [0, 2^63)")
    if args.out is not None:
        check_output_dir(args.out, force=args.force)
    t0 = time.perf_counter()
    records = run_claims(args.claims, args.runs, args.seed, args.dask, args.out,
                         progress=sys.stderr.isatty(), sets=args.set)
    failed = failed_claims(records)
    n = len(records)
    what = ("proven claims whose predicate a case violated with the overrides" if args.set
            else "proven claims with a violated case")
    print(f"verify: {n} claim{'' if n == 1 else 's'}, {time.perf_counter() - t0:.1f} s"
          + (f"; {what}: {', '.join(failed)}" if failed else ""))
    if args.out is not None:
        print(f"  -> {Path(args.out) / 'verification.json'}")
    return EXIT_FAILED if failed else 0


def add_parser(subparsers):
    """Add the ``verify`` sub-command to the ``standoff`` parser."""
    s = subparsers.add_parser("verify", help="verification campaigns: each theorem/lemma over "
                              "random cases (held / violated / inconclusive, worst case, replay)")
    s.add_argument("claims", nargs="*", metavar="CLAIM", help="campaign ids (default: all)")
    s.add_argument("--runs", type=int, default=None, metavar="N",
                   help="cases per campaign (default: each campaign's default N)")
    s.add_argument("--seed", type=int, default=0, metavar="S")
    s.add_argument("--dask", default=None, metavar="ADDRESS|local",
                   help="run batches on a distributed scheduler, or 'local' (2-worker LocalCluster)")
    s.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="write DIR/verification.json and the margin histograms")
    s.add_argument("--force", action="store_true", help="write into a non-empty --out")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="simulate every case with this override, e.g. your own law: "
                        "--set 'control.heading_law=\"my_law.py:LAW\"'")
    s.set_defaults(func=cmd_verify)
    _register_report_section_lazily(subparsers)
    return s


def _register_report_section_lazily(subparsers):
    """Make ``standoff reproduce`` import ``verify.report`` (which registers the Verification
    section with ``report.reproduce.add_section``) only when it runs: importing it here would
    load the simulators for every command."""
    rp = subparsers.choices.get("reproduce")
    if rp is None:
        return
    original = rp.get_default("func")

    def reproduce_with_verification(args):
        from . import report  # noqa: F401  (registers the section)

        return original(args)

    rp.set_defaults(func=reproduce_with_verification)
