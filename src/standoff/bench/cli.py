"""``standoff bench [--json] [--quick]``: our simulator vs scipy solve_ivp and NumPy RK4."""

import json


def cmd_bench(args):
    from .core import run_all

    out = run_all(quick=args.quick, log=(lambda *a: None) if args.json else print)
    if args.json:
        print(json.dumps(out, indent=2, default=float))
    return 0


def add_parser(subparsers):
    """Add the ``bench`` sub-command to the ``standoff`` parser."""
    s = subparsers.add_parser("bench", help="benchmark the compiled simulator against solve_ivp "
                              "and a NumPy RK4 on the ch3.s1 closed loop")
    s.add_argument("--json", action="store_true", help="print the measurements as JSON")
    s.add_argument("--quick", action="store_true",
                   help="skip the 100 000-run workload and the default campaign")
    s.set_defaults(func=cmd_bench)
    return s
