"""Batch runner of verification campaigns: random cases at scale through the compiled simulators.

A ``Campaign`` is data plus three functions (module-level, so it pickles for Dask):

* ``draw(rng, n) -> cases``: ``n`` cases from the campaign's documented distribution, a dict of
  (n,) arrays (or (n, k)), drawn with ``rng`` only;
* ``evaluate(cases) -> columns``: simulate the cases (``record=False``: per-run metrics only)
  and return a dict of (n,) float arrays, among them ``"margin"`` (>= 0: held; each campaign
  defines it so that 0 is the claim's threshold), ``"violated"`` (a ``VIOLATION_*`` code, 0 when
  no counterexample was seen) and ``"horizon_s"`` (the simulated time). ``cases`` also holds
  ``"_horizon_factor"`` (n,), the multiple of the campaign's derived horizon to simulate, and
  ``"_mutation"``, override strings (``"control.laws.saturated.gain=0.005"``) applied to the simulated
  configuration only, never to the theory the case is checked against;
* ``replay(case) -> str``: the ``standoff run <scenario> --set ...`` command that reproduces
  one case exactly (``case["_horizon_factor"]`` and ``case["_mutation"]`` included).

Three outcomes per case: *violated* (a real counterexample: a bound exceeded, a crossing the
claim forbids, a non-finite state, or an error that stalls when the horizon doubles),
*held* (margin >= 0), else *inconclusive* (not settled within the horizon, no violation seen).
Inconclusive cases of an ``extendable`` campaign are re-run at ``HORIZON_FACTORS`` times their
horizon, in this process; the last factor is the cap. With ``stall_check`` (margins of the form
1 - error / tolerance), a re-run whose error is above ``STALL_FRACTION`` of the previous
horizon's has stalled: the claims' exponential rates predict a fall by e^(-rate H) >> 2 over an
extra horizon H, so the case is reported violated.

Reproducibility (conventions.md, Randomness). Cases are drawn in chunks of the fixed
``CHUNK_SIZE``: chunk c uses ``Generator(PCG64(SeedSequence(seed, spawn_key=(c,))))``, which is
child c of ``SeedSequence(seed).spawn(...)``, and always draws a whole chunk. Case i is entry
i % CHUNK_SIZE of chunk i // CHUNK_SIZE, so its draw depends on (seed, i) only, never on the
batch size, the number of runs or the number of workers; and each case's simulation is
independent of the batch it shares (the kernels' runs are independent). The same seed
therefore gives bit-identical columns single-process and on Dask.

Memory. A batch holds O(batch_size) kernel state and metrics; only the campaign's columns are
kept, a few float64 per case (10^6 cases x 4 columns = 32 MB).

Dask. ``dask="local"`` starts ``LocalCluster(n_workers=2, threads_per_worker=1)``; any other
string is the address of a running ``distributed`` scheduler. Batches are submitted as tasks;
each worker sets the Numba thread count to its own thread count, so the cores are not
oversubscribed.
"""

import contextvars
import math
import socket
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .errors import InputError

#: Cases per random-number chunk. Fixed: changing it changes every case's draw.
CHUNK_SIZE = 256
#: Default cases per simulator batch (a multiple of CHUNK_SIZE, so chunks are drawn once).
#: Large, because a campaign groups a batch's cases by horizon (one kernel call per group) and
#: the kernel's lane blocks fill only with many cases per group. thm3.1 (~50 horizons, LANES
#: 256, 2026-12-21), 32768 cases in three alternating rounds: batches of 8192 174.5-253.4 s,
#: 16384 126.9-194.5 s, 32768 105.4-173.2 s (peak RSS 213, 238 and 290 MB); 10^6 cases at
#: dt = 0.5 s peak at 444, 755 and 774 MB.
DEFAULT_BATCH_SIZE = 32768
#: Multiples of the derived horizon at which inconclusive cases are re-run; the last is the cap.
HORIZON_FACTORS = (2.0, 4.0)
#: A re-run at twice the horizon whose error (1 - margin) is above this fraction of the
#: previous error has stalled (module docstring).
STALL_FRACTION = 0.5
#: ``"violated"`` codes of a case.
VIOLATION_NONE, VIOLATION_CLAIM, VIOLATION_NONFINITE, VIOLATION_STALLED = 0, 1, 2, 3
HELD, VIOLATED, INCONCLUSIVE = "held", "violated", "inconclusive"
#: Two-sided 95 % normal quantile of the Wilson interval.
WILSON_Z = 1.959963984540054


@dataclass(frozen=True)
class Campaign:
    """One claim checked over random cases.

    id, statement (the claim in words, with its thesis number), proven (True where the thesis
    proves it), distribution (how the cases are drawn, in words), held_definition (the
    predicate ``margin >= 0`` spelled out), violated_definition (what counts as a
    counterexample, code VIOLATION_CLAIM), horizon_rule (how each case's horizon is derived,
    with its safety factor), draw / evaluate / replay (see module docstring), default_runs (the
    default campaign's N), max_runs (cap on N for campaigns with a costly per-case search;
    None: no cap), extendable (inconclusive cases are re-run at longer horizons), stall_check
    (a stalled re-run is violated; needs margin = 1 - error / tolerance), mutation (override
    strings of a deliberately wrong law or gain that the campaign must report violated) and
    mutation_note (what it breaks), batch_size (cases per kernel call, None: the default),
    unavailable (reason the campaign cannot run, or None), plot (optional
    ``plot(columns, path)`` writing an extra figure).
    """

    id: str
    statement: str
    proven: bool
    distribution: str
    held_definition: str
    violated_definition: str
    horizon_rule: str
    draw: Callable
    evaluate: Callable
    replay: Callable
    mutation: tuple
    mutation_note: str
    default_runs: int = 1024
    max_runs: int | None = None
    extendable: bool = True
    stall_check: bool = True
    batch_size: int | None = None
    unavailable: str | None = None
    plot: Callable | None = None
    margin_label: str = "margin (>= 0: held)"


def outcomes(columns):
    """(n,) outcome strings (HELD, VIOLATED, INCONCLUSIVE) of a campaign's columns."""
    violated = (columns["violated"] != VIOLATION_NONE) | np.isnan(columns["margin"])
    return np.where(violated, VIOLATED, np.where(columns["margin"] >= 0.0, HELD, INCONCLUSIVE))


def wilson_interval(successes, n, z=WILSON_Z):
    """Wilson score interval (lo, hi) of a binomial proportion successes / n [-]."""
    if n < 1:
        raise ValueError(f"n = {n}: must be >= 1")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class CampaignResult:
    """Outcome of a campaign: every case's columns, the three counts and the worst case.

    columns : name -> (cases,) float arrays in case order (``margin``, ``violated``,
    ``horizon_s``, ``horizon_factor`` among them: the last run of each case). worst_index : the
    first violated case by margin, else the first inconclusive, else the smallest margin;
    worst_case : its drawn values (scalars / lists, ``_horizon_factor`` included); replay : the
    command reproducing it; elapsed_s : wall time [s]; mutation : the overrides simulated.
    """

    campaign: Campaign
    seed: int
    columns: dict
    worst_index: int
    worst_case: dict
    replay: str
    elapsed_s: float
    mutation: tuple = field(default_factory=tuple)

    @property
    def outcomes(self):
        """(cases,) outcome strings."""
        return outcomes(self.columns)

    @property
    def cases(self):
        """Number of cases run."""
        return int(self.columns["margin"].shape[0])

    def count(self, outcome):
        """Number of cases with ``outcome`` (HELD, VIOLATED or INCONCLUSIVE)."""
        return int(np.count_nonzero(self.outcomes == outcome))

    @property
    def held(self):
        """Number of held cases."""
        return self.count(HELD)

    @property
    def violated(self):
        """Number of violated cases (real counterexamples)."""
        return self.count(VIOLATED)

    @property
    def inconclusive(self):
        """Number of cases not settled at the capped horizon, without a violation."""
        return self.count(INCONCLUSIVE)

    @property
    def worst_margin(self):
        """Margin of the worst case [campaign unit]."""
        return float(self.columns["margin"][self.worst_index])

    @property
    def worst_outcome(self):
        """Outcome of the worst case."""
        return str(self.outcomes[self.worst_index])


def chunk_generator(seed, chunk):
    """The random generator of chunk ``chunk``: child ``chunk`` of ``SeedSequence(seed)``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(chunk,))))


def draw_indices(campaign, seed, indices):
    """Cases ``indices`` (ascending ints) of ``campaign`` for ``seed``: dict of arrays with
    leading axis len(indices). Whole chunks are drawn and indexed (see module docstring)."""
    indices = np.asarray(indices, dtype=np.int64)
    chunks = indices // CHUNK_SIZE
    parts = []
    for c in np.unique(chunks):
        cases = campaign.draw(chunk_generator(seed, int(c)), CHUNK_SIZE)
        rows = indices[chunks == c] - c * CHUNK_SIZE
        parts.append({k: np.asarray(v)[rows] for k, v in cases.items()})
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def draw_cases(campaign, seed, start, stop):
    """Cases [start, stop) of ``campaign`` for ``seed`` (``draw_indices`` of that range)."""
    return draw_indices(campaign, seed, np.arange(start, stop))


def case_at(cases, i):
    """Case ``i`` of a cases dict as plain Python scalars / lists."""
    out = {}
    for k, v in cases.items():
        x = np.asarray(v)[i]
        out[k] = x.tolist() if isinstance(x, np.ndarray) else x.item()
    return out


def run_batch(campaign, seed, indices, horizon_factor=1.0, mutation=(), numba_threads=None):
    """Evaluate cases ``indices`` at ``horizon_factor`` times their derived horizon, with the
    ``mutation`` overrides simulated: dict of (len(indices),) float64 columns.

    ``numba_threads``: set the Numba thread count first (Dask workers).
    """
    if numba_threads is not None:
        import numba

        numba.set_num_threads(max(1, min(int(numba_threads), numba.config.NUMBA_NUM_THREADS)))
    cases = draw_indices(campaign, seed, indices)
    cases["_horizon_factor"] = np.full(len(indices), float(horizon_factor))
    cases["_mutation"] = tuple(mutation)
    cols = campaign.evaluate(cases)
    cols["horizon_factor"] = cases["_horizon_factor"]
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}


def extend_inconclusive(campaign, seed, columns, mutation=()):
    """Re-run the inconclusive cases of ``columns`` at each of HORIZON_FACTORS times their
    horizon (in place); a stalled re-run becomes VIOLATION_STALLED (module docstring)."""
    for factor in HORIZON_FACTORS:
        idx = np.flatnonzero(outcomes(columns) == INCONCLUSIVE)
        if idx.size == 0:
            return
        new = run_batch(campaign, seed, idx, factor, mutation)
        if campaign.stall_check:
            stalled = ((new["violated"] == VIOLATION_NONE) & (new["margin"] < 0.0)
                       & (1.0 - new["margin"] > STALL_FRACTION * (1.0 - columns["margin"][idx])))
            new["violated"] = np.where(stalled, VIOLATION_STALLED, new["violated"])
        for k, v in new.items():
            columns[k][idx] = v


def _worst_index(columns):
    order = {VIOLATED: 0, INCONCLUSIVE: 1, HELD: 2}
    rank = np.vectorize(order.get)(outcomes(columns))
    margin = np.where(np.isnan(columns["margin"]), -np.inf, columns["margin"])
    return int(np.lexsort((margin, rank))[0])


def _worker_threads():
    from distributed import get_worker

    return get_worker().state.nthreads


def _run_batch_on_worker(campaign, seed, indices, mutation):
    return run_batch(campaign, seed, indices, 1.0, mutation, numba_threads=_worker_threads())


#: Time to wait for a Dask scheduler to answer before giving up [s].
DASK_CONNECT_TIMEOUT_S = 4.0


def probe_scheduler(address):
    """Refuse, within DASK_CONNECT_TIMEOUT_S and before anything heavy is imported, a
    ``tcp://host:port`` (or ``host:port``) address where nothing accepts a connection, or that
    is not an address: ``InputError`` naming it. Other schemes (tls://, ucx://...) are left to
    the Dask client's own timeout."""
    scheme, sep, rest = address.rpartition("://")
    if sep and scheme != "tcp":
        return
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"--dask {address[:200]}: is not an address (tcp://host:port, or 'local')")
    try:
        socket.create_connection((host, int(port)), timeout=DASK_CONNECT_TIMEOUT_S).close()
    except (OSError, ValueError) as err:
        raise InputError(f"--dask {address[:200]}: no Dask scheduler answered within "
                         f"{DASK_CONNECT_TIMEOUT_S:g} s ({getattr(err, 'strerror', None) or err})") from None


def _client(dask):
    """(client, owned cluster or None) for ``dask`` ("local" or a scheduler address).

    An address where no scheduler answers within DASK_CONNECT_TIMEOUT_S, or that is not an
    address at all, is an ``InputError`` naming it (one line, no retries).
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError(f"--dask {dask}: needs the 'dask' extra (pip install "
                         "'standoff[dask]')") from None
    if dask != "local":
        probe_scheduler(dask)
    if dask == "local":
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(dask, timeout=DASK_CONNECT_TIMEOUT_S), None
    except (OSError, TimeoutError, ValueError, TypeError) as err:
        reason = str(err).splitlines()[0][:120] if str(err) else type(err).__name__
        raise InputError(f"--dask {str(dask)[:200]}: no Dask scheduler answered within "
                         f"{DASK_CONNECT_TIMEOUT_S:g} s ({reason})") from None
    except Exception as err:   # noqa: BLE001  something answered, not in Dask's protocol:
        # distributed fails inside its frame parser (MemoryError for a frame of EiB,
        # struct.error, msgpack errors...); the only code here is the client of the user's address
        raise InputError(f"--dask {str(dask)[:200]}: the service there is not a Dask scheduler "
                         f"(its handshake is not Dask's protocol: {type(err).__name__})") from None


_BATCH_PROGRESS = contextvars.ContextVar("batch_progress", default=None)


def cases_done(n):
    """Report that ``n`` more cases of the running batch are simulated (a campaign's simulator
    calls it after each kernel call): ``run_campaign``'s bar then moves within a batch, which
    takes minutes for thm3.1's 32768 cases, not once per batch. A no-op elsewhere."""
    tick = _BATCH_PROGRESS.get()
    if tick is not None:
        tick(n)


class _BatchBar:
    """The progress bar's share of one batch of ``size`` cases: moved by ``cases_done`` (at
    most ``size`` in all) and completed by ``finish``."""

    def __init__(self, bar, size):
        self.bar, self.size, self.shown = bar, size, 0

    def __call__(self, n):
        step = max(0, min(int(n), self.size - self.shown))
        self.shown += step
        self.bar.update(step)

    def finish(self):
        self(self.size - self.shown)


def run_campaign(campaign, runs=None, seed=0, batch_size=None, dask=None,
                 progress=True, mutation=(), client=None):
    """Run ``runs`` cases of ``campaign`` (default its ``default_runs``, capped at ``max_runs``)
    in batches, then re-run its inconclusive cases (``extend_inconclusive``); returns a
    ``CampaignResult``.

    dask : None (this process), "local" (a 2-worker LocalCluster started and closed here) or a
        scheduler address; client : an existing ``distributed.Client`` (overrides ``dask``).
        The re-runs of inconclusive cases run in this process.
    batch_size : cases per kernel call; default the campaign's, else DEFAULT_BATCH_SIZE in this
        process, and on Dask ceil(runs / (4 x workers)) (at most that) so every worker gets
        batches.
    progress : a tqdm bar over runs (runs/s, ETA) on stderr; in this process it moves after
        each kernel call of a batch (``cases_done``), on Dask after each batch.
    mutation : override strings simulated instead of the claim's law (``campaign.mutation``
        is the one its test uses); () for the claim itself.
    Raises ValueError for an unavailable campaign or a bad N.
    """
    if campaign.unavailable:
        raise ValueError(f"campaign {campaign.id} is unavailable: {campaign.unavailable}")
    n = campaign.default_runs if runs is None else int(runs)
    if campaign.max_runs is not None:
        n = min(n, campaign.max_runs)
    if n < 1:
        raise ValueError(f"--runs {n}: must be >= 1")
    owned = None
    if client is None and dask is not None:
        client, owned = _client(dask)
    if batch_size is None:
        batch_size = campaign.batch_size or DEFAULT_BATCH_SIZE
        if client is not None:
            workers = max(1, len(client.scheduler_info().get("workers", {})))
            batch_size = max(1, min(batch_size, math.ceil(n / (4 * workers))))
    if batch_size < 1:
        raise ValueError(f"batch size {batch_size}: must be >= 1")
    bounds = [(a, min(a + batch_size, n)) for a in range(0, n, batch_size)]
    mutation = tuple(mutation)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, unit="run", desc=campaign.id, smoothing=0.1, leave=False)
    t0 = time.perf_counter()
    results = [None] * len(bounds)
    try:
        if client is None:
            for k, (a, b) in enumerate(bounds):
                share = None if bar is None else _BatchBar(bar, b - a)
                token = _BATCH_PROGRESS.set(share)
                try:
                    results[k] = run_batch(campaign, seed, np.arange(a, b), 1.0, mutation)
                finally:
                    _BATCH_PROGRESS.reset(token)
                if share is not None:
                    share.finish()
        else:
            from distributed import as_completed

            futures = {client.submit(_run_batch_on_worker, campaign, seed, np.arange(a, b),
                                     mutation, pure=False): k for k, (a, b) in enumerate(bounds)}
            for fut in as_completed(list(futures)):
                k = futures[fut]
                results[k] = fut.result()
                if bar is not None:
                    bar.update(bounds[k][1] - bounds[k][0])
    finally:
        if bar is not None:
            bar.close()
        if owned is not None:
            client.close()
            owned.close()
    columns = {k: np.concatenate([r[k] for r in results]) for k in results[0]}
    if campaign.extendable:
        extend_inconclusive(campaign, seed, columns, mutation)
    elapsed = time.perf_counter() - t0
    worst = _worst_index(columns)
    case = case_at(draw_cases(campaign, seed, worst, worst + 1), 0)
    case["_horizon_factor"] = float(columns["horizon_factor"][worst])
    case["_mutation"] = list(mutation)
    return CampaignResult(campaign, seed, columns, worst, case, campaign.replay(case), elapsed,
                          mutation)


def fmt(x):
    """A float as the shortest text that parses back to the same float (for replay commands)."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"{x} is not finite")
    return repr(x)
