"""standoff: guidance and control of fixed-wing UAVs under input constraints.

Layers, data flowing one way (a lower layer never imports a higher one)::

    models -> estimators -> guidance -> control -> simulation -> scenarios -> report / cli

See docs/conventions.md for array shapes, units and frames.
"""

import hashlib
import os
import sys
import time
from pathlib import Path

__version__ = "0.1.0"


#: A kernel cache folder unused for this long is removed when a new one is made [s]. Each
#: version of the sources (an update, a developer's edit) compiles into its own, ~100 MB.
STALE_CACHE_AGE = 30 * 86400.0


#: The sources compiled code is built from: the layers below ``scenarios`` and the two modules
#: they import. The kernel cache is keyed by these alone, so an edit of a command, a report or
#: a campaign keeps the compiled kernels; tests/test_kernel_cache.py checks that no compiled
#: function lives elsewhere and that these import nothing else of the package.
KERNEL_SOURCES = ("models", "estimators", "guidance", "control", "simulation", "analysis",
                  "numerics.py", "errors.py")


def kernel_sources_digest(package):
    """Hex SHA-1 of the ``KERNEL_SOURCES`` files under the folder ``package``, path by path."""
    digest = hashlib.sha1()
    for name in KERNEL_SOURCES:
        path = Path(package) / name
        for source in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            digest.update(source.relative_to(package).as_posix().encode() + b"\0")
            digest.update(source.read_bytes())
    return digest.hexdigest()


def _kernel_cache_dir():
    """Numba's on-disk cache, keyed by a hash of the sources compiled code is built from.

    Numba invalidates a cached kernel when its own file changes, not when a law it calls from
    another file does: after an update a stale compiled law could run. A cache folder per
    hash of ``KERNEL_SOURCES`` rules that out. Its time stamp is its last use; making a new one
    removes those of other versions unused for ``STALE_CACHE_AGE``. ``NUMBA_CACHE_DIR`` set by
    the user wins.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    digest = kernel_sources_digest(Path(__file__).parent)
    folder = base / "standoff" / f"numba-{__version__}-{digest[:16]}"
    try:
        os.utime(folder)
    except FileNotFoundError:
        _remove_stale_caches(folder.parent, time.time() - STALE_CACHE_AGE)
    except OSError:         # a folder of someone else's: used as it is
        pass
    return str(folder)


def _remove_stale_caches(folder, before):
    """Remove the kernel cache folders (``numba-*``) in ``folder`` last used before the time
    ``before`` [s since the epoch]; a folder that cannot be read or removed is left."""
    import shutil

    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return
    for entry in entries:
        try:
            if entry.name.startswith("numba-") and entry.is_dir() and entry.stat().st_mtime < before:
                shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            pass


_CACHE = _kernel_cache_dir()
if _CACHE is not None:
    os.environ["NUMBA_CACHE_DIR"] = _CACHE     # read by Numba on import (not imported here:
    if "numba" in sys.modules:                 # a command starts light); imported before us,
        sys.modules["numba"].config.CACHE_DIR = _CACHE     # it needs its config set too


#: The public API, loaded on first use (``import standoff`` stays light):
#: ``standoff.load_scenario(id_or_path, overrides)`` -> validated scenario;
#: ``standoff.run(scenario)`` -> ``ScenarioRun`` (``.result``: signals by name with units,
#: ``.metrics``: metrics.json); laws: ``HeadingLaw``, ``Observation``, ``COMMAND_SIGNATURE``,
#: ``LawParams``, ``register_law``, ``heading_law``; ``replace(config, {dotted: value})``.
_API = {
    "load_scenario": ("scenarios.registry", "load_scenario"),
    "run": ("scenarios.runner", "run"),
    "claims": ("scenarios.runner", "claims"),
    "replace": ("simulation.config", "replace"),
    "simulate_tracking": ("simulation.tracking", "simulate_tracking"),
    "HeadingLaw": ("control.law", "HeadingLaw"),
    "Observation": ("control.law", "Observation"),
    "COMMAND_SIGNATURE": ("control.law", "COMMAND_SIGNATURE"),
    "LawParams": ("control.law", "LawParams"),
    "heading_law": ("control.registry", "heading_law"),
    "register_law": ("control.registry", "register"),
}
__all__ = sorted(_API)


def __getattr__(name):
    if name not in _API:
        raise AttributeError(f"module 'standoff' has no attribute {name!r}")
    import importlib

    module, attr = _API[name]
    value = getattr(importlib.import_module(f".{module}", __name__), attr)
    globals()[name] = value
    return value
