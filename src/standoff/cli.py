"""The ``standoff`` command: list, check, run, mc, compare, reproduce, verify, bench.

Exit codes (``standoff.errors``): 0 done; 1 an internal error, with its traceback (a bug of
ours: please report it); 2 bad input, one line per problem naming the field, the value and the
rule, never a traceback; 3 a run failed (non-finite state or no step simulated: which run, UAV,
when and the state are printed); 130 interrupted (Ctrl-C). ``standoff verify`` also exits 1
when a proven claim did not hold in every case (see ``verify.cli``).
"""

import argparse
import gc
import os
import signal
import sys
import textwrap
import threading
import warnings
from pathlib import Path

from .errors import EXIT_INPUT, EXIT_INTERRUPTED, EXIT_RUN_FAILED, InputError


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(EXIT_INPUT, f"standoff: error: {message}\n")


def _say(text):
    """``text`` as one line on stderr, in one write: ``print`` writes the text and its newline
    apart, and a Ctrl-C between the two put the interrupt's message on the same line."""
    sys.stderr.write(f"{text}\n")


def _fail(message):
    for line in str(message).splitlines() or [""]:
        _say(f"standoff: error: {line}")
    return EXIT_INPUT


def _warning_line(message, category, filename, lineno, file=None, line=None):
    _say(f"standoff: warning: {message}")


def _mib(text):
    """A ``--recording-budget`` value [MiB]: a number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of MiB") from None
    if not 0 < value <= 2**40:
        raise argparse.ArgumentTypeError(f"{text!r} is not in (0, 2^40] MiB")
    return value


def _positive_int(text):
    """A count option (``--batch-size``): a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not >= 1")
    return value


def cmd_list(args):
    from .scenarios.registry import load_scenario, shipped

    for sid in shipped():
        sc = load_scenario(sid)
        print(f"{sid:<14} {sc.title}")
    return 0


def _figure_problems(scenario, source):
    """One line per figure whose plot kind ``report.figures`` does not draw (did-you-mean)."""
    import difflib

    from .report.figures import PLOTS

    out = []
    for k, fig in enumerate(scenario.figures):
        if fig.plot not in PLOTS:
            hint = difflib.get_close_matches(fig.plot, list(PLOTS), n=1)
            out.append(f"{source}: figures[{k}].plot: '{fig.plot}' is not a plot kind"
                       + (f" (did you mean '{hint[0]}'?)" if hint else f" (known: {sorted(PLOTS)})"))
    return out


def _budget(args):
    return int(args.recording_budget * 2**20)


def cmd_check(args):
    from .scenarios.budget import check_recording
    from .scenarios.registry import load_scenario
    from .scenarios.runner import assumption_warnings

    bad = 0
    for name in args.files:
        try:
            sc = load_scenario(name, args.set)
            check_recording(sc, _budget(args))
        except InputError as err:
            _fail(err)
            bad += 1
            continue
        problems = _figure_problems(sc, name)
        if problems:
            _fail("\n".join(problems))
            bad += 1
            continue
        for msg in assumption_warnings(sc):
            _say(f"standoff: warning: {sc.id}: {msg}")
        print(f"{name}: ok ({sc.id}, {sc.kind})")
    return EXIT_INPUT if bad else 0


def _within_budget(name, overrides, args):
    """The scenario, with ``record_rate_hz`` lowered to fit the recording budget if the user
    asked for it (``--decimate``); else refused past the budget."""
    from .scenarios.budget import check_recording, fitting_record_rate
    from .scenarios.registry import load_scenario

    sc = load_scenario(name, overrides)
    try:
        check_recording(sc, _budget(args))
    except InputError:
        rate = fitting_record_rate(sc, _budget(args))
        if not args.decimate or rate is None:
            raise
        sc = load_scenario(name, [*overrides, f"record_rate_hz={rate!r}"])
        _say(f"standoff: warning: {sc.id}: recording decimated to record_rate_hz = {rate:.6g} Hz "
             f"to fit the budget of {args.recording_budget:g} MiB")
    return sc


def _changing(name, overrides):
    """``overrides``, or none when they leave scenario ``name`` as written (``--set
    duration=300`` on ch3.s1, whose duration is 300 s), with a line that says so: its claims
    are then checked as written."""
    from .scenarios.registry import load_scenario

    if not overrides or load_scenario(name, overrides) != load_scenario(name):
        return overrides
    _say(f"standoff: note: {', '.join(overrides)} leaves {name} as written: its claims are "
         "checked as written")
    return []


def claim_lines(results, overrides):
    """``standoff run``'s lines for its scenario's claims. A run whose ``--set`` overrides change
    the scenario is not the one its claims were written for (another law, gain, duration...),
    and ``overrides`` are those (``_changing``): a first line
    names the overrides, and a claim "holds" or "does not hold" on it, where on the scenario as
    written it is "pass" or "not reproduced"."""
    if overrides and results:
        yield f"  claims of {results[0].scenario} as written, checked on this run with {', '.join(overrides)}:"
    for c in results:
        word = c.outcome if overrides else c.verdict
        yield f"  [{word}] {textwrap.shorten(c.text, 72, placeholder=' ...')} — {c.check}, measured {c.measured}"


def cmd_run(args):
    from .fileio import check_output_dir, prepare_output_dir
    from .report.outputs import write_run
    from .scenarios.metrics import failure_line
    from .scenarios.runner import claims, reference_metrics, referenced, run

    if args.out is not None:
        check_output_dir(args.out, force=args.force)
    sc = _within_budget(args.scenario, args.set, args)
    if not args.no_plots and _figure_problems(sc, args.scenario):
        return _fail("\n".join(_figure_problems(sc, args.scenario)))
    out = prepare_output_dir(args.out or Path("out") / sc.id, force=args.force)
    srun = run(sc, recording_budget=_budget(args))
    files = write_run(srun, out, plots=not args.no_plots)
    m = srun.metrics
    ran = (f"{m['duration_s']:g} s simulated" if not srun.failed else
           f"failed at t = {srun.failure['time_s']} s of {m['duration_s']:g} s")
    print(f"{sc.id}: {m['status']}, {ran} -> {out}/metrics.json, timeseries.csv, "
          f"{len(files)} figure(s)")
    if "real_time_factor" in m:                  # a 6-DOF (fdm) flight
        print(f"  6-DOF flight: {m['real_time_factor']:.0f}x real time ({m['wall_time_s']:.1f} s wall clock)")
    others, ids = {}, referenced(sc)
    if ids and not srun.failed:
        _say(f"standoff: running {', '.join(ids)} too, as shipped: a claim of {sc.id} compares "
             f"with {'it' if len(ids) == 1 else 'them'}")
        others = reference_metrics(sc)
    for line in claim_lines(claims(srun, others), _changing(args.scenario, args.set)):
        print(line)
    if srun.failed:
        _say(f"standoff: error: {failure_line(sc.id, srun.failure)}")
        return EXIT_RUN_FAILED
    return 0


def cmd_mc(args):
    from .report.montecarlo import run_monte_carlo

    return run_monte_carlo(args)


def cmd_compare(args):
    from .report.compare import run_compare

    return run_compare(args)


def cmd_reproduce(args):
    from .report import baselines  # noqa: F401  (registers the Baselines section)
    from .report import robustness  # noqa: F401  (registers the Robustness section)
    from .report.reproduce import reproduce

    return reproduce(args)


def _add_budget_options(s, decimate=True):
    s.add_argument("--recording-budget", type=_mib, default=512.0, metavar="MIB",
                   help="largest recording of a run [MiB] (default 512); past it the run is "
                        "refused, naming the record_rate_hz that fits")
    if decimate:
        s.add_argument("--decimate", action="store_true",
                       help="past the recording budget, lower record_rate_hz to fit instead")


def build_parser():
    from .bench import cli as bench_cli
    from .mavlink import parser as fly_parser
    from .verify import cli as verify_cli

    p = _Parser(prog="standoff", description="Guidance and control of fixed-wing UAVs under "
                "input constraints (standoff, adversarial and cooperative tracking, source seeking).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("list", help="shipped scenario ids with one-line descriptions")
    s.set_defaults(func=cmd_list)
    s = sub.add_parser("check", help="validate scenario files without running them")
    s.add_argument("files", nargs="+", metavar="SCENARIO|FILE.toml")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    _add_budget_options(s, decimate=False)
    s.set_defaults(func=cmd_check)
    s = sub.add_parser("run", help="simulate one scenario: metrics.json, timeseries.csv, figures")
    s.add_argument("scenario", metavar="SCENARIO|FILE.toml")
    s.add_argument("--out", type=Path, help="output directory (default out/<id>)")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a field, e.g. --set uav.max_heading_rate=0.3 --set uavs[0].heading=0")
    s.add_argument("--no-plots", action="store_true", help="skip the figures")
    s.add_argument("--force", action="store_true", help="write into a non-empty --out")
    _add_budget_options(s)
    s.set_defaults(func=cmd_run)
    s = sub.add_parser("mc", help="Monte Carlo: one run per row of an initial-state CSV, batched")
    s.add_argument("scenario", metavar="SCENARIO|FILE.toml")
    s.add_argument("--initial", type=Path, required=True, metavar="FILE.csv",
                   help="columns x,y,psi [m, m, rad] (and run for multi-UAV scenarios)")
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    s.add_argument("--force", action="store_true", help="write into a non-empty --out")
    s.add_argument("--batch-size", type=_positive_int, default=1000,
                   help="runs per batch (one part file each)")
    s.add_argument("--resume", action="store_true",
                   help="continue an interrupted campaign in --out: skip batches already written")
    s.set_defaults(func=cmd_mc)
    s = sub.add_parser("compare", help="several heading laws on the same starts of one scenario")
    s.add_argument("scenario", metavar="SCENARIO|FILE.toml")
    s.add_argument("--laws", required=True, metavar="LAW,LAW,...",
                   help="comma-separated: thesis (the scenario's own law) and registered laws, "
                   "e.g. thesis,npfg,l1,lvf,gvf")
    starts = s.add_mutually_exclusive_group(required=True)
    starts.add_argument("--runs", type=int, metavar="N",
                        help="N random starts: r0 ~ U[0, 5 r_d], bearing and heading ~ U[-pi, pi)")
    starts.add_argument("--initial", type=Path, metavar="FILE.csv",
                        help="starts from a CSV x,y,psi (as standoff mc)")
    s.add_argument("--seed", type=int, default=0, help="seed of the random starts (default 0)")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--force", action="store_true", help="write into a non-empty --out")
    s.set_defaults(func=cmd_compare)
    s = sub.add_parser("reproduce", help="every scenario, every figure, the report")
    s.add_argument("--out", type=Path, default=Path("report"))
    s.add_argument("--force", action="store_true", help="write into a non-empty --out")
    s.add_argument("--only", nargs="*", default=None, metavar="ID", help="only these scenario ids")
    s.add_argument("--skip-verify", action="store_true", help="leave out the verification section")
    s.add_argument("--skip-baselines", action="store_true",
                   help="leave out the Baselines section (the laws of issue 12 compared, ~5 min)")
    s.add_argument("--skip-robustness", action="store_true",
                   help="leave out the Robustness section (every law in the realistic world of "
                        "issue 13, ~3 min)")
    s.set_defaults(func=cmd_reproduce)
    verify_cli.add_parser(sub)
    bench_cli.add_parser(sub)
    fly_parser.add_parser(sub)
    return p


#: Where a KeyboardInterrupt must not be raised: in a module being imported (an extension
#: module interrupted in its init stays broken: "ImportError: initialization failed") and in
#: llvmlite's callbacks from Numba's compiler (an exception in a ctypes callback is printed
#: and swallowed). Ctrl-C there is sent again INTERRUPT_RETRY_S later.
_NO_INTERRUPT_FILES = ("<frozen importlib._bootstrap", "/llvmlite/binding/")
INTERRUPT_RETRY_S = 0.05
_retries = []


def _on_sigint(signum, frame):
    while frame is not None and frame.f_code is not main.__code__:   # frames inside main only
        name = frame.f_code.co_filename
        if name.startswith(_NO_INTERRUPT_FILES[0]) or _NO_INTERRUPT_FILES[1] in name:
            retry = threading.Timer(INTERRUPT_RETRY_S, os.kill, (os.getpid(), signum))
            retry.daemon = True
            retry.start()
            _retries.append(retry)
            return
        frame = frame.f_back
    raise KeyboardInterrupt


def main(argv=None, freeze=False):
    """Entry point of the ``standoff`` command; returns the exit code (see the module docstring).

    ``freeze`` (the program, ``run``): once imported, the modules' objects are frozen out of the
    garbage collector's reach (``_parse``), which suits only a process that ends after ``main``.

    Only ``InputError`` (validated user input) becomes exit 2 with one line per problem; any
    other exception propagates with its traceback (exit 1). Ctrl-C is exit 130, never a
    traceback (``_on_sigint``; an ignored SIGINT stays ignored).
    """
    own = (threading.current_thread() is threading.main_thread()
           and signal.getsignal(signal.SIGINT) is signal.default_int_handler)
    if own:
        signal.signal(signal.SIGINT, _on_sigint)
    try:
        return _main(argv, freeze)
    finally:
        if own:                             # the command has ended: a Ctrl-C still deferred
            signal.signal(signal.SIGINT, signal.SIG_IGN)              # is dropped, not raised
            while _retries:                 # outside main with a traceback
                retry = _retries.pop()
                retry.cancel()
                retry.join()
            signal.signal(signal.SIGINT, signal.default_int_handler)


def _main(argv, freeze):
    try:
        try:
            args = _parse(argv, freeze)
        except SystemExit as stop:          # --help, or a bad option (argparse: exit 2)
            return stop.code
        warnings.showwarning = _warning_line
        from . import compile_notice
        try:
            return args.func(args) or 0
        finally:
            compile_notice.report()
    except InputError as err:   # ScenarioError, OutputError, InitialStateError, bad options
        return _fail(err)
    except BrokenPipeError:         # output piped into head & co.: not an error of ours
        sys.stdout = open(os.devnull, "w")
        return 0
    except KeyboardInterrupt:
        _say("standoff: interrupted; finished outputs are complete, nothing half-written is left")
        return EXIT_INTERRUPTED


def _parse(argv, freeze):
    """The command's arguments, with the modules every command reads imported: the scenario
    registry, and with it Numba and the laws. The cyclic garbage collector is paused meanwhile:
    those imports create ~140k long-lived objects, and its full passes over them took 0.13 s of
    a 0.88 s start-up (2026-12-21). With ``freeze`` the objects are then frozen (``gc.freeze``)
    and later passes skip them: the first one after start-up took another 0.06 s. ``--help``
    and a bad option exit before the imports. On a terminal, a compilation of the engine that
    runs over a second says so (``compile_notice``)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        args = build_parser().parse_args(argv)
        from . import compile_notice
        compile_notice.install(sys.stderr, cache=os.environ.get("NUMBA_CACHE_DIR"))
        from . import scenarios  # noqa: F401
        if freeze:
            gc.freeze()
        return args
    finally:
        if enabled:
            gc.enable()


def run():
    """The ``standoff`` program (console script, ``python -m standoff.cli``): ``main``, then exit
    with its code. What is left is frozen too before the exit: the interpreter's collections at
    exit would traverse it all, ~0.3 s a process (2026-12-21). Frozen cycles are left to the
    ending process, not freed."""
    code = main(freeze=True)
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    run()
