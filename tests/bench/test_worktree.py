"""Another commit side by side (``standoff bench --lattice --against REV``, benchmarks/ab.py): the
worktree holds that commit's sources, the processes run on them, nothing is left behind, and a bad
request is one line."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from standoff.bench import lattice, worktree
from standoff.cli import main
from standoff.errors import InputError


def _root_or_skip():
    try:
        return worktree.checkout_root()
    except InputError as err:
        pytest.skip(f"not a git checkout: {err}")


def test_a_commit_runs_on_its_own_sources_and_leaves_nothing():
    root = _root_or_skip()
    head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()
    stamp = int(subprocess.run(["git", "-C", str(root), "log", "-1", "--format=%ct", "HEAD"],
                               capture_output=True, text=True, check=True).stdout)
    with worktree.worktree("HEAD") as (tree, commit):
        out = worktree.run_python(tree, ["-c", "import standoff; print(standoff.__file__)"])
        imported = Path(out.stdout.strip()).resolve()
        assert commit == head
        assert imported.is_relative_to(tree.resolve()) and not imported.is_relative_to(root / "src")
        # the same folder and the commit's time on every file: Numba's cache finds its kernels
        assert imported.stat().st_mtime == stamp
    with worktree.worktree("HEAD") as (again, _):
        assert again == tree
    assert not tree.exists()
    listed = subprocess.run(["git", "-C", str(root), "worktree", "list", "--porcelain"],
                            capture_output=True, text=True, check=True).stdout
    assert str(tree) not in listed


def test_a_name_that_is_no_commit_is_an_input_error():
    _root_or_skip()
    with pytest.raises(InputError, match="--against no-such-rev-0f: not a commit"):
        with worktree.worktree("no-such-rev-0f"):
            pass


def test_outside_a_checkout_it_says_so(tmp_path, monkeypatch):
    monkeypatch.setattr(worktree, "__file__", str(tmp_path / "worktree.py"))
    with pytest.raises(InputError, match="not from a git checkout"):
        worktree.checkout_root()


def test_a_commit_that_cannot_run_the_workload_is_one_line(tmp_path, monkeypatch):
    def fails(tree, args, threads=None):
        raise subprocess.CalledProcessError(1, args, "", "Traceback ...\nImportError: no mc\n")
    monkeypatch.setattr(worktree, "run_python", fails)
    with pytest.raises(InputError) as err:
        lattice._previous("v0", tmp_path, "0123456789abcdef", None, lattice.lattice_poses(2),
                          tmp_path, "mc")
    assert str(err.value) == ("--against v0: the lattice workload does not run on 0123456789ab: "
                              "ImportError: no mc")


def test_this_packages_kernel_rows_come_from_a_fresh_process_of_this_package():
    # the same script as the commit's side: its tail error is this package's, bit for bit
    rows = lattice._kernel_rows(None, 3)
    sc, poses = lattice.lattice_scenario(), lattice.lattice_poses(3)
    here = lattice.lattice_kernel.measure_kernel(sc, poses, 1)
    assert [r["threads"] for r in rows] == lattice.lattice_kernel.thread_counts()
    assert all(r["steps_per_s"] > 0 and r["mean_tail_error_m"] == here["mean_tail_error_m"]
               for r in rows)


def test_each_row_is_the_fastest_of_its_rounds():
    def row(rate):
        return {"steps_per_s": rate, "seconds": 1.0 / rate}
    rounds = [{"kernel": [row(3.0), row(5.0)], "whole_process": row(2.0)},
              {"kernel": [row(4.0), row(1.0)], "whole_process": row(1.0)}]
    assert lattice._fastest(rounds) == {"kernel": [row(4.0), row(5.0)], "whole_process": row(2.0)}
    assert lattice._fastest([row(1.0), row(7.0)]) == row(7.0)


def test_against_without_the_lattice_is_exit_2(capsys):
    assert main(["bench", "--against", "HEAD"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["standoff: error: --against HEAD: only with --lattice (the workload measured "
                   "side by side)"]
    assert main(["bench", "--lattice", "--rounds", "0"]) == 2
    assert capsys.readouterr().err.strip() == "standoff: error: --rounds 0: must be >= 1"


def test_the_kernel_script_imports_the_standoff_on_the_path():
    # run as a script on another commit's sources, its imports must be absolute (a relative
    # import would fail, or reach this package)
    tree = ast.parse(Path(lattice.lattice_kernel.__file__).read_text())
    assert all(node.level == 0 for node in ast.walk(tree) if isinstance(node, ast.ImportFrom))


def test_a_trees_package_gets_its_bytecode(tmp_path):
    package = tmp_path / "src" / "standoff"
    (package / "sub").mkdir(parents=True)
    for f in (package / "a.py", package / "sub" / "b.py"):
        f.write_text("X = 1\n")
    worktree.byte_compile(tmp_path)
    tag = sys.implementation.cache_tag
    assert (package / "__pycache__" / f"a.{tag}.pyc").is_file()
    assert (package / "sub" / "__pycache__" / f"b.{tag}.pyc").is_file()
