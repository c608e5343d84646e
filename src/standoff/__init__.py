"""standoff: guidance and control of fixed-wing UAVs under input constraints.

Layers, data flowing one way (a lower layer never imports a higher one)::

    models -> estimators -> guidance -> control -> simulation -> scenarios -> report / cli

See docs/conventions.md for array shapes, units and frames.
"""

import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _kernel_cache_dir():
    """Numba's on-disk cache, keyed by a hash of this package's sources.

    Numba invalidates a cached kernel when its own file changes, not when a law it calls from
    another file does: after an update a stale compiled law could run. A cache folder per
    source hash rules that out. ``NUMBA_CACHE_DIR`` set by the user wins.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    digest = hashlib.sha1()
    for path in sorted(Path(__file__).parent.rglob("*.py")):
        digest.update(path.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return str(base / "standoff" / f"numba-{__version__}-{digest.hexdigest()[:16]}")


_CACHE = _kernel_cache_dir()
if _CACHE is not None:
    os.environ["NUMBA_CACHE_DIR"] = _CACHE
    import numba  # noqa: E402  (already imported elsewhere: set its config too)

    numba.config.CACHE_DIR = _CACHE
