"""Another commit of this checkout, side by side: a detached ``git worktree`` in the temporary
folder, and Python processes run on its sources (``standoff bench --lattice --against REV``,
benchmarks/ab.py).

Each commit keeps its own compiled kernels: the kernel cache folder is keyed by a hash of the
sources compiled code is built from (``standoff.KERNEL_SOURCES``), Numba's index by a source
file's path and time, and the worktree's fixed path and file times let Numba find them again,
so a commit is compiled once and then loaded. One side-by-side run per
commit at a time: a second one would remove the first one's worktree."""

import compileall
import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ..errors import InputError


def checkout_root():
    """The root of the git checkout this package runs from; InputError when it is not one."""
    here = Path(__file__).resolve().parent
    out = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"],
                         capture_output=True, text=True)
    root = Path(out.stdout.strip()) if out.returncode == 0 else None
    if root is None or not (root / "src" / "standoff").is_dir():
        raise InputError(f"--against: standoff runs from {here}, not from a git checkout of the "
                         "project: side by side with a commit needs the checkout")
    return root


@contextlib.contextmanager
def worktree(rev):
    """Yield (path, commit) of a detached worktree of ``rev``, removed on exit; InputError when
    ``rev`` names no commit.

    The path is fixed per commit and every file's modification time is the commit's: Numba's
    cache is keyed by a source file's folder and its (mtime, size), so a later run finds the
    kernels an earlier one compiled instead of compiling them again (~50 s a kernel)."""
    root = checkout_root()
    out = subprocess.run(["git", "-C", str(root), "rev-parse", "--verify", "--quiet",
                          f"{rev}^{{commit}}"], capture_output=True, text=True)
    if out.returncode != 0:
        raise InputError(f"--against {rev}: not a commit of {root} (git rev-parse)")
    commit = out.stdout.strip()
    stamp = int(subprocess.run(["git", "-C", str(root), "log", "-1", "--format=%ct", commit],
                               capture_output=True, text=True, check=True).stdout)
    path = Path(tempfile.gettempdir()) / f"standoff-worktree-{commit[:12]}"
    _remove(root, path)                     # left by an interrupted run
    subprocess.run(["git", "-C", str(root), "worktree", "add", "-q", "--detach", str(path),
                    commit], check=True, capture_output=True)
    try:
        for f in path.rglob("*"):
            if f.is_file():
                os.utime(f, (stamp, stamp))
        yield path, commit
    finally:
        _remove(root, path)


def _remove(root, path):
    subprocess.run(["git", "-C", str(root), "worktree", "remove", "--force", str(path)],
                   capture_output=True)
    shutil.rmtree(path, ignore_errors=True)
    subprocess.run(["git", "-C", str(root), "worktree", "prune"], capture_output=True)


def byte_compile(tree):
    """Write the bytecode of ``tree``'s package, or of this one with ``tree`` None, as a
    regular install (pip) has it. Where PYTHONDONTWRITEBYTECODE is set (this project's VMs) an
    editable install's modules are otherwise compiled from source at every start: ~0.1 s of
    ``standoff mc``'s ~1 s start-up."""
    package = Path(tree) / "src" / "standoff" if tree is not None else Path(__file__).parents[1]
    compileall.compile_dir(package, quiet=1)


def run_python(tree, args, threads=None):
    """``python ARGS`` on ``tree``'s sources (PYTHONPATH=tree/src, in ``tree``), or on this
    package's with ``tree`` None; ``threads`` Numba threads. Output captured; raises
    CalledProcessError on failure."""
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(Path(tree) / "src")
    if threads:
        env["NUMBA_NUM_THREADS"] = str(threads)
    return subprocess.run([sys.executable, *args], env=env, cwd=tree, capture_output=True,
                          text=True, check=True)


def last_error_line(err):
    """The last line a failed ``run_python`` wrote to stderr (a traceback's error line)."""
    return ((err.stderr or "").strip().splitlines()[-1:] or ["no output"])[0]
