"""``standoff mc``: a Monte Carlo campaign, one run per initial state of a CSV, batched, resumable.

Layout of ``--out`` (every file written atomically: present and complete, or absent):

- ``campaign.json``: what the campaign is (scenario content, initial-state file digest, number of
  runs, batch size), so ``--resume`` refuses a folder written for another campaign;
- ``parts/batch_00012.csv``: the rows of one finished batch (header included);
- ``runs.csv``: every run, assembled from the parts once all are present.

Run b's seed is ``run_seeds(config.seed, B)[b]`` (computed batch by batch, ``batch_seeds``) whatever batch it runs in, and runs are
independent in the kernel, so the results (byte for byte) depend neither on ``--batch-size`` nor
on an interruption and ``--resume``. A run whose state turns non-finite is stopped by the
simulator's guard (status 1) and reported in its row (time, UAV, last state) and on stderr;
the others finish.

Initial-state CSV: columns ``x,y,psi`` (relative position [m], heading [rad]) and, for a
scenario with N > 1 UAVs, ``run``: N consecutive-or-not rows per run id, in UAV order. ``nan``
or ``inf`` are accepted as values (to exercise the guard); anything else that is not a number
is a one-line error naming the row and the column.
"""

import csv
import hashlib
import io
import json
import math
import re
import sys
from array import array
from pathlib import Path

import numpy as np

from ..errors import EXIT_RUN_FAILED, InputError
from ..fileio import (OutputError, atomic_open, atomic_write_text, check_output_dir, inside,
                      prepare_output_dir, read_input_file)
from ..scenarios.metrics import tracking_uav_metrics
from ..scenarios.registry import load_scenario
from ..scenarios.schema import ScenarioError, dump
from ..simulation.config import MAX_MAGNITUDE
from ..simulation.result import STATUS_NAMES, STATUS_OK
from ..simulation.tracking import simulate_tracking

MANIFEST = "campaign.json"
RUNS = "runs.csv"
PARTS = "parts"
#: Leading columns of runs.csv; the metric columns follow, named by their metric path.
RUN_COLUMNS = ["run", "status", "fail_time_s", "fail_uav", "fail_x_r_m", "fail_y_r_m",
               "fail_heading_rad"]


#: Largest initial-state CSV read [bytes] (10^6 runs take ~60 MB).
MAX_CSV_BYTES = 1 << 30
#: Longest CSV cell [characters] (the csv module's field limit).
MAX_CELL_CHARS = csv.field_size_limit()
#: Largest run id (int64).
MAX_RUN_ID = 2**63 - 1
#: Problems of an initial-state CSV collected before reading stops.
MAX_PROBLEMS_SCANNED = 50
#: Failed runs named one by one on stderr; the others are counted.
MAX_FAILURES_SHOWN = 20


class InitialStateError(InputError):
    """The initial-state CSV is unusable (one line per problem)."""


def part_name(batch):
    """File name of batch ``batch``'s part: ``batch_00012.csv``."""
    return f"batch_{batch:05d}.csv"


def read_initial_states(path, n_uavs):
    """(run ids (B,), poses (B, N, 3)) from the initial-state CSV; ``InitialStateError`` if bad.

    Single-UAV scenarios: one row per run, ``run`` optional (default: row order). Multi-UAV:
    ``run`` required, exactly ``n_uavs`` rows per run, in UAV order. Only a regular file of at
    most MAX_CSV_BYTES is read; a cell is at most MAX_CELL_CHARS characters, a run id at most
    MAX_RUN_ID, a finite value at most MAX_MAGNITUDE in magnitude (as in a scenario file).
    Values are parsed row by row into flat float64 arrays (24 bytes per row).
    """
    path = Path(path)
    try:
        raw = read_input_file(path, MAX_CSV_BYTES, "an initial-state .csv file")
    except InputError as err:
        raise InitialStateError(str(err)) from None
    rows = (r for r in _csv_rows(path, raw) if any(c.strip() for c in r[1]))
    first = next(rows, None)
    if first is None:
        raise InitialStateError(f"{path}: empty; expected a header x,y,psi and one row per run")
    header = [c.strip()[:MAX_CELL_CHARS] for c in first[1]]
    need = ["x", "y", "psi"] + (["run"] if n_uavs > 1 else [])
    allowed = {"x", "y", "psi", "run"}
    missing = [f"'{c}'" for c in need if c not in header]
    unknown = [repr(c[:60]) for c in header if c not in allowed]
    twice = [f"'{c}'" for c in sorted(set(header)) if header.count(c) > 1]
    problems = [f"{path}: {what}column{'s' if len(cols) > 1 else ''} {', '.join(cols[:10])}{rule}"
                for what, cols, rule in (
                    ("missing ", missing, f" (header is {','.join(header)[:200]!r})"),
                    ("unknown ", unknown, " (columns are x, y, psi, run)"),
                    ("", twice, " appear twice" if len(twice) > 1 else " appears twice"))
                if cols]
    if problems:
        raise InitialStateError(_lines(problems))
    col = {c: header.index(c) for c in header}
    values, run_ids = array("d"), array("q")
    for k, row in rows:
        if len(problems) > MAX_PROBLEMS_SCANNED:
            break
        if len(row) != len(header):
            problems.append(f"{path}: row {k}: {len(row)} fields, the header has {len(header)}")
            continue
        for c in ("x", "y", "psi"):
            cell = row[col[c]].strip()
            try:
                v = float(cell)
            except ValueError:
                problems.append(f"{path}: row {k}, column {c}: {cell[:60]!r} is not a number")
                continue
            if math.isfinite(v) and abs(v) > MAX_MAGNITUDE:
                problems.append(f"{path}: row {k}, column {c}: {v!r} is not within "
                                f"[-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] (nan and inf are "
                                "accepted, to exercise the guard)")
            values.append(v)
        if "run" in col:
            cell = row[col["run"]].strip()
            if re.fullmatch(r"[0-9]{1,19}", cell) is None or int(cell) > MAX_RUN_ID:
                problems.append(f"{path}: row {k}, column run: {cell[:60]!r} is not a whole "
                                f"number in [0, {MAX_RUN_ID}]")
            else:
                run_ids.append(int(cell))
    if problems:
        raise InitialStateError(_lines(problems, path))
    if not values:
        raise InitialStateError(f"{path}: no data rows after the header")
    poses = np.frombuffer(values, dtype=float).reshape(-1, 3)
    if "run" not in col:
        if n_uavs != 1:
            raise InitialStateError(f"{path}: missing column 'run'")
        return np.arange(poses.shape[0]), poses[:, None, :]
    ids = np.frombuffer(run_ids, dtype=np.int64)
    order = np.argsort(ids, kind="stable")             # a run's rows keep their (UAV) order
    uniq, counts = np.unique(ids, return_counts=True)
    bad = [f"{path}: run {rid}: {c} row(s), the scenario has {n_uavs} UAV(s)"
           for rid, c in zip(uniq[counts != n_uavs][:MAX_PROBLEMS_SCANNED + 1],
                             counts[counts != n_uavs][:MAX_PROBLEMS_SCANNED + 1])]
    if bad:
        raise InitialStateError(_lines(bad, path))
    return uniq, poses[order].reshape(uniq.shape[0], n_uavs, 3)


def _lines(problems, path=None):
    """At most three lines: the problems, or the first two and how many more there are."""
    if len(problems) <= 3:
        return "\n".join(problems)
    more = f"{len(problems) - 2}" if len(problems) <= MAX_PROBLEMS_SCANNED else f"> {MAX_PROBLEMS_SCANNED - 2}"
    return "\n".join(problems[:2]) + f"\n{path}: ... and {more} more problem(s)"


def _csv_rows(path, raw):
    """(spreadsheet row number, cells) of every CSV row of the bytes ``raw``, decoded line by
    line (the whole text is never held decoded); csv errors (a cell longer than the csv
    module's field limit, a NUL byte) and non-UTF-8 bytes as ``InitialStateError`` naming the row."""
    reader = csv.reader(line.decode("utf-8") for line in io.BytesIO(raw))
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as err:
            raise InitialStateError(f"{path}: row {reader.line_num}: not valid CSV ({err}; a "
                                    f"cell is at most {MAX_CELL_CHARS} characters)") from None
        except UnicodeDecodeError as err:
            raise InitialStateError(f"{path}: row {reader.line_num + 1}: not UTF-8 text (byte "
                                    f"{err.start} of the line)") from None
        yield reader.line_num, row


def batch_seeds(seed, lo, hi):
    """``simulation.tracking.run_seeds(seed, n)[lo:hi]`` for any n >= hi, without spawning the
    n children at once (10^6 ``SeedSequence`` objects take ~440 MB): child b of
    ``SeedSequence(seed)`` is ``SeedSequence(seed, spawn_key=(b,))``."""
    return np.array([np.random.SeedSequence(seed, spawn_key=(b,)).generate_state(1, dtype=np.uint32)[0]
                     for b in range(lo, hi)], dtype=np.int64)


def _digest(data):
    return hashlib.sha256(data).hexdigest()


def _file_digest(path):
    """SHA-256 of a file, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _fmt(x):
    """Exact, stable text of a value ('' for None; floats by repr, so parts are bit-exact)."""
    if x is None:
        return ""
    if isinstance(x, float | np.floating):
        return repr(float(x)) if math.isfinite(x) else str(float(x))
    return str(x)


def _flatten(prefix, value, out):
    if isinstance(value, list):
        for k, v in enumerate(value):
            _flatten(f"{prefix}[{k}]", v, out)
    else:
        out[prefix] = value


def run_rows(scenario, result, run_ids):
    """One dict per run of a batch: RUN_COLUMNS then ``uavs[i].<metric>`` (blank when failed)."""
    rows = []
    for b in range(result.n_runs):
        row = {"run": int(run_ids[b]), "status": STATUS_NAMES[int(result.status[b])]}
        fail = result.failure[b]
        if fail is None:
            for i, d in enumerate(tracking_uav_metrics(scenario, result, run=b)):
                for key, value in d.items():
                    _flatten(f"uavs[{i}].{key}", value, row)
        else:
            state = fail["state"]
            row.update(fail_time_s=fail["time_s"], fail_uav=fail["uav"], fail_x_r_m=state["x_r"],
                       fail_y_r_m=state["y_r"], fail_heading_rad=state["heading"])
        rows.append(row)
    return rows


def metric_columns(scenario, n_uavs):
    """The metric column names of runs.csv, from a one-step probe of the metric helper."""
    probe = simulate_tracking(scenario.model_copy(update={"duration": scenario.dt}),
                              poses=np.zeros((1, n_uavs, 3)), record=False, seeds=[0])
    row = {}
    for i, d in enumerate(tracking_uav_metrics(scenario, probe, run=0)):
        for key, value in d.items():
            _flatten(f"uavs[{i}].{key}", value, row)
    return list(row)


def _csv_text(columns, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_fmt(row.get(c)) for c in columns])
    return buf.getvalue()


def _manifest(scenario, initial_sha256, n_runs, batch_size, columns):
    return {"scenario": scenario.id,
            "scenario_sha256": _digest(json.dumps(dump(scenario), sort_keys=True).encode()),
            "initial_sha256": initial_sha256, "runs": int(n_runs),
            "batch_size": int(batch_size), "columns": columns}


def _prepare(out, manifest, resume, force):
    """Create/validate ``out``; returns the set of batch indices already finished."""
    out = Path(out)
    mpath = out / MANIFEST
    if resume:
        if not mpath.is_file():
            raise OutputError(f"--resume: {out} holds no {MANIFEST}; nothing to resume")
        try:
            old = json.loads(read_input_file(mpath, 1 << 20, MANIFEST).decode("utf-8"))
        except (InputError, ValueError, RecursionError) as err:
            raise OutputError(f"--resume: {mpath}: unreadable ({str(err)[:200]})") from None
        if not isinstance(old, dict):
            raise OutputError(f"--resume: {mpath}: is not a {MANIFEST} of standoff mc (a JSON "
                              f"object is expected, got {type(old).__name__})")
        diff = [k for k in manifest if old.get(k) != manifest[k]]
        if diff:
            raise OutputError(f"--resume: {out} was written for another campaign "
                              f"({', '.join(diff)} differ)")
        done = set()
        n_batches = -(-manifest["runs"] // manifest["batch_size"])
        for b in range(n_batches):
            if (out / PARTS / part_name(b)).is_file():
                done.add(b)
        return done
    if force and out.is_dir():
        for p in list((out / PARTS).glob("batch_*.csv")) + [out / RUNS, mpath]:
            if p.is_file():
                p.unlink()
    prepare_output_dir(out, force=force)
    (out / PARTS).mkdir(exist_ok=True)
    atomic_write_text(inside(out, MANIFEST), json.dumps(manifest, indent=2) + "\n")
    return set()


def _part_body(path, columns, expected_rows):
    """The data lines (bytes, header stripped) of a finished part, or None if it does not
    match the campaign (header, row count)."""
    data = path.read_bytes()
    head, _, body = data.partition(b"\n")
    if head.decode("utf-8", "replace") != ",".join(columns) or body.count(b"\n") != expected_rows:
        return None
    return body


def _progress(total, initial):
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is a dependency; without it, no bar, same results
        return None
    return tqdm(total=total, initial=initial, unit="run", desc="standoff mc", file=sys.stderr,
                disable=None, dynamic_ncols=True)


def run_campaign(scenario, initial_path, out, batch_size=1000, resume=False, force=False,
                 log=print):
    """Run (or resume) a campaign; returns the path of runs.csv. See the module docstring."""
    if scenario.kind != "tracking":
        raise ScenarioError(f"{scenario.id}: standoff mc runs tracking scenarios (chapters 3-5), "
                            f"not kind '{scenario.kind}'")
    if batch_size < 1:
        raise ScenarioError(f"--batch-size {batch_size}: must be >= 1")
    n_uavs = scenario.uav_count
    run_ids, poses = read_initial_states(initial_path, n_uavs)
    n_runs = poses.shape[0]
    columns = RUN_COLUMNS + metric_columns(scenario, n_uavs)
    manifest = _manifest(scenario, _file_digest(initial_path), n_runs, batch_size, columns)
    out = Path(out)
    done = _prepare(out, manifest, resume, force)
    n_batches = -(-n_runs // batch_size)
    bar = _progress(n_runs, sum(min(batch_size, n_runs - b * batch_size) for b in done))
    failed = []
    try:
        for b in range(n_batches):
            lo, hi = b * batch_size, min((b + 1) * batch_size, n_runs)
            if b in done:
                continue
            result = simulate_tracking(scenario, poses=poses[lo:hi], record=False,
                                       seeds=batch_seeds(scenario.seed, lo, hi))
            rows = run_rows(scenario, result, run_ids[lo:hi])
            atomic_write_text(inside(out, f"{PARTS}/{part_name(b)}"), _csv_text(columns, rows))
            bad = [r for r in rows if r["status"] != STATUS_NAMES[STATUS_OK]]
            failed += bad[:MAX_FAILURES_SHOWN - len(failed)]
            if bar is not None:
                bar.update(hi - lo)
    finally:
        if bar is not None:
            bar.close()
    n_fail = _assemble(out, columns, n_runs, batch_size)
    for r in failed:
        log(f"standoff: warning: run {r['run']}: non-finite state at t = {r['fail_time_s']:g} s, "
            f"UAV {r['fail_uav']} (x_r = {r['fail_x_r_m']}, y_r = {r['fail_y_r_m']}, "
            f"psi = {r['fail_heading_rad']}); the other runs are unaffected")
    if n_fail > len(failed):
        log(f"standoff: warning: ... {n_fail} failed runs in all (status column of {out / RUNS})")
    return out / RUNS, n_runs, n_fail


def _assemble(out, columns, n_runs, batch_size):
    """Write runs.csv from the parts, streaming one part at a time (memory: one part); returns
    the number of failed runs."""
    completed = STATUS_NAMES[STATUS_OK].encode()
    n_fail = 0
    with atomic_open(inside(out, RUNS)) as fh:
        fh.write((",".join(columns) + "\n").encode())
        for b in range(-(-n_runs // batch_size)):
            lo, hi = b * batch_size, min((b + 1) * batch_size, n_runs)
            part = out / PARTS / part_name(b)
            body = _part_body(part, columns, hi - lo)
            if body is None:
                raise OutputError(f"{part}: does not match the campaign (header or row count); "
                                  "delete it and --resume")
            n_fail += sum(1 for line in body.splitlines() if line.split(b",", 2)[1] != completed)
            fh.write(body)
    return n_fail


def run_monte_carlo(args):
    """Entry point of ``standoff mc`` (see ``standoff mc --help``); returns the exit code: 0,
    or 3 (``EXIT_RUN_FAILED``) when a run failed (runs.csv is complete either way)."""
    if not getattr(args, "resume", False):
        check_output_dir(args.out, force=args.force)
    scenario = load_scenario(args.scenario, args.set)
    path, n_runs, n_fail = run_campaign(
        scenario, args.initial, args.out, batch_size=args.batch_size,
        resume=getattr(args, "resume", False), force=args.force,
        log=lambda msg: sys.stderr.write(f"{msg}\n"))   # one write: a line Ctrl-C cannot split
    print(f"{scenario.id}: {n_runs} run(s), {n_runs - n_fail} completed, {n_fail} non-finite "
          f"-> {path}")
    return EXIT_RUN_FAILED if n_fail else 0
