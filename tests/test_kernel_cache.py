"""The kernel cache folder: one per version of the kernel sources, its last use stamped, stale
ones removed; the sources it is keyed by hold every compiled function and import nothing else."""

import ast
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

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



PACKAGE = Path(standoff.__file__).parent
#: Numba's names that compile a function or extend what compiled code can call.
COMPILING = {"njit", "jit", "vectorize", "guvectorize", "cfunc", "jitclass", "generated_jit",
             "overload", "overload_method", "overload_attribute", "intrinsic", "register_jitable"}


def _package_files():
    return sorted(p.relative_to(PACKAGE) for p in PACKAGE.rglob("*.py"))


def _in_kernel_sources(relative):
    return relative.parts[0] in standoff.KERNEL_SOURCES


def _tree(relative):
    return ast.parse((PACKAGE / relative).read_text())


def _root_name(node):
    while isinstance(node, ast.Attribute):
        node = node.value
    return node.id if isinstance(node, ast.Name) else None


def _compiles(relative):
    """Whether the file uses one of Numba's COMPILING names (``nb.njit``, ``from numba import
    vectorize``, ``numba.extending.overload``...)."""
    nodes = list(ast.walk(_tree(relative)))
    modules = {a.asname or a.name for n in nodes if isinstance(n, ast.Import) for a in n.names
               if a.name.split(".")[0] == "numba"}
    names = {a.asname or a.name for n in nodes if isinstance(n, ast.ImportFrom)
             and (n.module or "").split(".")[0] == "numba" for a in n.names if a.name in COMPILING}
    return any((isinstance(n, ast.Attribute) and n.attr in COMPILING and _root_name(n) in modules)
               or (isinstance(n, ast.Name) and n.id in names) for n in nodes)


def _imported_modules(relative):
    """The package-relative module paths that ``relative``'s imports name (relative imports and
    ``standoff.`` ones, anywhere in the file; ``from . import x`` names ``x``)."""
    here = list(relative.parent.parts)
    for node in ast.walk(_tree(relative)):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = here[:len(here) - node.level + 1]
            if node.module:
                yield base + node.module.split(".")
            else:
                yield from (base + [a.name] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("standoff."):
            yield node.module.split(".")[1:]
        elif isinstance(node, ast.Import):
            yield from (a.name.split(".")[1:] for a in node.names if a.name.startswith("standoff."))


def test_no_compiled_function_lives_outside_the_kernel_sources():
    # a kernel in, say, report/ would be left out of the cache's key: after an edit of it the
    # cache would load the old compiled code
    assert [str(rel) for rel in _package_files() if _compiles(rel) and not _in_kernel_sources(rel)] == []
    assert _compiles(Path("simulation/tracking.py")) and not _compiles(Path("campaign.py"))


def test_the_kernel_sources_import_nothing_else_of_the_package():
    # compiled code freezes the globals it reads: a constant from a module left out of the
    # key would be compiled in and kept after that module changed
    kernel = {name.removesuffix(".py") for name in standoff.KERNEL_SOURCES}
    escaped = {str(rel): ".".join(parts) for rel in filter(_in_kernel_sources, _package_files())
               for parts in _imported_modules(rel) if parts[0] not in kernel}
    assert escaped == {}


def test_the_key_changes_with_a_kernel_source_only(tmp_path):
    copy = tmp_path / "standoff"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    key = standoff.kernel_sources_digest(copy)
    assert key == standoff.kernel_sources_digest(PACKAGE)
    for outside in ("report/compare.py", "cli.py", "verify/campaigns.py", "scenarios/data/ch3/s1.toml"):
        (copy / outside).write_text((copy / outside).read_text() + "\n# an edit\n")
    assert standoff.kernel_sources_digest(copy) == key
    for inside in ("numerics.py", "control/heading_rate.py", "simulation/tracking.py"):
        edited = copy / inside
        before = edited.read_text()
        edited.write_text(before + "\n# an edit\n")
        assert standoff.kernel_sources_digest(copy) != key, inside
        edited.write_text(before)
    (copy / "guidance" / "new_law.py").write_text("X = 1\n")          # a new file counts too
    assert standoff.kernel_sources_digest(copy) != key


def test_importing_the_laws_compiles_no_command():
    # the engine inlines a command's Python function: a command compiled at import (a signature
    # in its decorator) cost a cold first run ~20 s for the seven built-in laws
    code = ("from standoff.control.registry import HEADING_LAWS\n"
            "print(sorted(n for n, law in HEADING_LAWS.items() if law.command.signatures))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
