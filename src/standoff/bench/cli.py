"""``standoff bench [--json] [--quick | --lattice [--against REV] [--rounds N]]``: our simulator
vs scipy solve_ivp, NumPy RK4 and, on the lattice workload, a scalar C reference and another
commit."""

import json

from ..errors import InputError


def cmd_bench(args):
    from .core import run_all

    log = (lambda *a: None) if args.json else print
    if args.rounds is not None and args.rounds < 1:
        raise InputError(f"--rounds {args.rounds}: must be >= 1")
    if (args.against or args.rounds) and not args.lattice:
        option = f"--against {args.against}" if args.against else f"--rounds {args.rounds}"
        raise InputError(f"{option}: only with --lattice (the workload measured side by side)")
    if args.lattice:
        from .lattice import bench_lattice, lattice_table

        out = bench_lattice(against=args.against, rounds=args.rounds)
        for line in lattice_table(out):
            log(line)
    else:
        out = run_all(quick=args.quick, log=log)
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
    s.add_argument("--lattice", action="store_true",
                   help="only the lattice workload (1 000 runs x 300 s) against the C reference")
    s.add_argument("--against", metavar="REV",
                   help="with --lattice: also measure commit REV of this git checkout (a "
                        "worktree; its kernels compiled on first use), side by side")
    s.add_argument("--rounds", type=int, metavar="N",
                   help="with --lattice: N rounds of every peer in alternating order, each row "
                        "the fastest (default 3 with --against, else 1)")
    s.set_defaults(func=cmd_bench)
    return s
