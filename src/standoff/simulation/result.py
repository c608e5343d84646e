"""Named simulation results (no tuples): time base, signals with units, per-run exit status."""

from dataclasses import dataclass, field

import numpy as np

#: Exit status codes of a run (``SimulationResult.status``).
STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_NAMES = {STATUS_OK: "completed", STATUS_NONFINITE: "non-finite state"}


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
    metrics : name -> per-UAV array (B, N) of streaming metrics computed in the kernel over
        every integration step (not only the recorded ones).
    status : (B,) exit status per run, see ``STATUS_NAMES``.
    failure : (B,) dict per failed run (time, UAV index, state) or None.
    dt : integration step [s]; duration : simulated time [s].
    """

    t: np.ndarray
    signals: dict
    metrics: dict
    status: np.ndarray
    dt: float
    duration: float
    failure: list = field(default_factory=list)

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
