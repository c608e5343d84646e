"""The one result contract of every simulation family: time base, named signals with units,
named metrics, the final state by name, and per-run exit status and failure records.

Kernel array layouts stay inside ``simulation/``: a caller reads ``result["distance"]``,
``result.metrics["final_distance_error_m"]`` or ``result.final["x_r"]``, never a column index.
"""

import math
from dataclasses import dataclass, field
from enum import IntEnum

import numba as nb
import numpy as np

#: The "late" window of every streaming metric: the last 20 % of the steps.
LATE_FRACTION = 0.8


@nb.njit(cache=True, error_model="numpy")
def late_start(n_steps):
    """First step index of the late window (``LATE_FRACTION``)."""
    return int(math.ceil(LATE_FRACTION * n_steps))


class RunStatus(IntEnum):
    """Why a run ended (``SimulationResult.status``)."""

    COMPLETED = 0
    NON_FINITE = 1        # the non-finite guard stopped it (``SimulationResult.failure``)


STATUS_OK = RunStatus.COMPLETED
STATUS_NONFINITE = RunStatus.NON_FINITE
STATUS_NAMES = {RunStatus.COMPLETED: "completed", RunStatus.NON_FINITE: "non-finite state"}


def failure_records(status, fail, final_state, state_names):
    """Per run: None, or ``{"run", "uav", "time_s", "state"}`` for a stopped one.

    ``fail`` (B, 2) holds the kernel's (time [s], UAV) of the first non-finite state and
    ``final_state`` (B, N, S) the state it stopped in; ``state`` maps each of ``state_names``
    (the kernel's components, in order) to that UAV's value.
    """
    out = []
    for b, s in enumerate(status):
        if s == RunStatus.COMPLETED:
            out.append(None)
            continue
        uav = int(fail[b, 1])
        out.append({"run": b, "uav": uav, "time_s": float(fail[b, 0]),
                    "state": {name: float(v) for name, v in zip(state_names, final_state[b, uav])}})
    return out


@dataclass(frozen=True)
class Signal:
    """One recorded signal: ``values`` of shape (T, B, N) (or (T, B, N, 2) for vectors)."""

    name: str
    unit: str
    values: np.ndarray
    description: str = ""


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of a batched simulation.

    Attributes
    ----------
    t : (T,) recording instants [s].
    signals : name -> Signal, each time-major (T, B, N[, 2]).
    metrics : name -> (B,) or (B, N) array of streaming metrics computed in the kernel over
        every integration step (not only the recorded ones); units in the name's suffix.
    status : (B,) ``RunStatus`` per run.
    failure : (B,) None or a dict (run, uav, time_s, state by name) per stopped run.
    final : name -> (B, N) final state (the state a stopped run stopped in).
    dt : integration step [s]; duration : simulated time [s].
    """

    t: np.ndarray
    signals: dict
    metrics: dict
    status: np.ndarray
    dt: float
    duration: float
    failure: list = field(default_factory=list)
    final: dict = field(default_factory=dict)

    def __getitem__(self, name):
        """Values of signal ``name`` (T, B, N[, 2])."""
        return self.signals[name].values

    @property
    def n_runs(self):
        """Number of runs B in the batch."""
        return int(self.status.shape[0])

    def units(self):
        """name -> unit of every recorded signal."""
        return {k: s.unit for k, s in self.signals.items()}

    def to_dataframe(self):
        """Per-run, per-UAV table of the metrics (a ``pandas.DataFrame``; needs pandas).

        Columns: ``run``, ``uav``, ``status`` and every metric; (B,) metrics repeat on each
        UAV's row, (B, k) ones with k != N (e.g. followers only) are left out.
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe() needs pandas: pip install pandas") from None
        b = self.n_runs
        n = next((v.shape[1] for v in self.final.values()), 1)
        cols = {"run": np.repeat(np.arange(b), n), "uav": np.tile(np.arange(n), b),
                "status": np.repeat([STATUS_NAMES[RunStatus(s)] for s in self.status], n)}
        for name, v in self.metrics.items():
            v = np.asarray(v)
            if v.shape == (b,):
                cols[name] = np.repeat(v, n)
            elif v.shape == (b, n):
                cols[name] = v.reshape(-1)
        return pd.DataFrame(cols)
