"""The kernel cache folder: one per source version, its last use stamped, stale ones removed."""

import os
import subprocess
import sys
import time

import standoff

DAY = 86400.0


def _folder(parent, name, age_days, files=()):
    """A folder with ``files`` in it, last modified ``age_days`` ago."""
    path = parent / name
    path.mkdir(parents=True)
    for f in files:
        (path / f).write_text("x")
    stamp = time.time() - age_days * DAY
    os.utime(path, (stamp, stamp))
    return path


def test_only_cache_folders_unused_before_the_time_are_removed(tmp_path):
    _folder(tmp_path, "numba-0.0.9-0123456789abcdef", 40, files=["kernel.nbi"])
    recent = _folder(tmp_path, "numba-0.0.9-fedcba9876543210", 29)
    other = _folder(tmp_path, "figures", 400)
    (tmp_path / "numba-a-file").write_text("not a folder")
    os.utime(tmp_path / "numba-a-file", (0.0, 0.0))
    standoff._remove_stale_caches(tmp_path, time.time() - 30 * DAY)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [recent.name, other.name, "numba-a-file"])
    standoff._remove_stale_caches(tmp_path / "absent", time.time())     # nothing to read: no error


def _import_in(cache_home):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}   # ours, inherited
    code = "import os, standoff; print(os.environ['NUMBA_CACHE_DIR'])"
    out = subprocess.run([sys.executable, "-c", code], env=env | {"XDG_CACHE_HOME": str(cache_home)},
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_a_new_version_removes_the_stale_folders_and_a_used_one_is_stamped(tmp_path):
    parent = tmp_path / "standoff"
    stale = _folder(parent, "numba-0.0.9-0123456789abcdef", 31)
    kept = _folder(parent, "numba-0.0.9-fedcba9876543210", 2)
    current = _import_in(tmp_path)              # this version's folder does not exist yet
    assert os.path.dirname(current) == str(parent) and not stale.exists() and kept.exists()
    mine = _folder(parent, os.path.basename(current), 45)    # as if last used 45 days ago
    assert _import_in(tmp_path) == current
    assert mine.exists() and time.time() - mine.stat().st_mtime < DAY     # stamped, not removed
    assert kept.exists()
