"""Atomic output: a file is either absent or complete, never half-written.

Write to a temporary file in the destination's folder, flush and fsync it, then
``os.replace`` it over the destination (atomic on POSIX). An interrupted write leaves at most
a ``.tmp-*`` file, which the ``finally`` removes.
"""

import os
import tempfile
from pathlib import Path


class OutputError(ValueError):
    """An output location is unusable (one-line message)."""


def atomic_write_bytes(path, data):
    """Write ``data`` to ``path`` atomically."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{path.name}-", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        tmp = None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write_text(path, text):
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def prepare_output_dir(path, force=False):
    """Create the output folder; refuse a non-empty one unless ``force``."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"--out {path}: exists and is not a directory")
    if path.is_dir() and any(path.iterdir()) and not force:
        raise OutputError(f"--out {path}: directory is not empty (use --force to overwrite)")
    path.mkdir(parents=True, exist_ok=True)
    return path


def inside(root, name):
    """``root / name``, refusing any name that would leave ``root`` (no '..', no absolute)."""
    root = Path(root).resolve()
    target = (root / name).resolve()
    if root != target and root not in target.parents:
        raise OutputError(f"output name {name!r} leaves the output directory {root}")
    return target
