"""The exit codes of ``standoff`` (standoff.errors, README, docs/reliability.md): 0 ok, 1 an
internal error with its traceback, 2 bad input in one line, 3 a run failed, 130 interrupted.
Only validated user input (``InputError``) is exit 2: a bug raising ValueError stays a bug.
"""

import gc
import os
import signal
import subprocess
import sys
import time

import pytest
from _signals import default_sigint

import standoff.scenarios.runner as runner
from standoff import cli, errors
from standoff.cli import _on_sigint, _parse, _retries, build_parser, main

ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))


def _cli(*argv, code=""):
    """The command in a fresh interpreter, after running ``code`` (e.g. to plant a bug)."""
    prog = f"import sys; from standoff.cli import main\n{code}\nsys.exit(main({list(argv)!r}))"
    return subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True,
                          timeout=300, env=ENV)


def test_the_documented_codes():
    assert (errors.EXIT_OK, errors.EXIT_INTERNAL, errors.EXIT_INPUT, errors.EXIT_RUN_FAILED,
            errors.EXIT_INTERRUPTED) == (0, 1, 2, 3, 130)


def test_exit_0_and_2(capsys):
    assert main(["check", "ch3.s1"]) == 0
    assert main(["check", "ch3.s1", "--set", "uav.airspeed=-1"]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [ln for ln in err.splitlines() if ln.startswith("standoff: error:")]


def test_exit_3_when_a_run_fails(tmp_path, capsys):
    code = main(["run", "ch3.s1", "--set", "uav.heading_rate_lag=1e7", "--no-plots", "--out",
                 str(tmp_path / "o")])
    assert code == 3
    assert "[not measurable (run failed)]" in capsys.readouterr().out


def test_the_program_exits_with_mains_code():
    # ``python -m standoff.cli`` and the console script run ``run``: main, gc.freeze, sys.exit
    proc = subprocess.run([sys.executable, "-m", "standoff.cli", "check", "ch3.s1", "--set",
                           "uav.airspeed=-1"], capture_output=True, text=True, timeout=300, env=ENV)
    assert proc.returncode == 2
    assert len(proc.stderr.splitlines()) == 1 and "uav.airspeed" in proc.stderr


def test_fly_without_the_optional_extra_is_one_line_naming_it(tmp_path):
    proc = _cli("fly", "ch3.s1", "--mavlink", "tcp:127.0.0.1:5760", "--out", str(tmp_path / "o"),
                code="sys.modules['pymavlink'] = None")
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        "standoff: error: standoff fly needs the optional extra 'mavlink' (pymavlink is not "
        "installed): pip install 'standoff[mavlink]'"]
    assert not (tmp_path / "o").exists()


def test_the_parser_does_not_import_pymavlink():
    # every command builds the whole parser; fly's link is imported when fly runs
    proc = subprocess.run([sys.executable, "-c", "import sys; from standoff.cli import "
                           "build_parser; build_parser(); print('pymavlink' in sys.modules)"],
                          capture_output=True, text=True, timeout=300, env=ENV)
    assert proc.stdout.split() == ["False"]


@pytest.mark.parametrize("enabled", [True, False])
def test_parsing_leaves_the_collector_as_it_was(enabled):
    (gc.enable if enabled else gc.disable)()
    frozen = gc.get_freeze_count()
    try:
        _parse(["list"], freeze=False)
        assert gc.get_freeze_count() == frozen
        assert gc.isenabled() is enabled
    finally:
        gc.enable()


def test_an_internal_value_error_is_not_bad_input(monkeypatch, tmp_path):
    # GIVEN a bug raising ValueError inside the run, WHEN main runs, THEN it propagates (it
    # used to become "exit 2, one line", hiding the bug).
    def broken(*a, **k):
        raise ValueError("a bug of ours")

    monkeypatch.setattr(runner, "run", broken)
    with pytest.raises(ValueError, match="a bug of ours"):
        main(["run", "ch3.s1", "--no-plots", "--out", str(tmp_path / "o")])


def test_an_internal_error_exits_1_with_its_traceback():
    proc = _cli("list", code="import standoff.scenarios.registry as r\n"
                              "r.load_scenario = lambda *a: 1 / 0")
    assert proc.returncode == 1
    assert "Traceback (most recent call last)" in proc.stderr and "ZeroDivisionError" in proc.stderr


def test_a_subcommand_that_fails_to_import_is_an_error_not_dropped(monkeypatch):
    import standoff.verify

    monkeypatch.delattr(standoff.verify, "cli")
    monkeypatch.setitem(sys.modules, "standoff.verify.cli", None)   # import raises ImportError
    with pytest.raises(ImportError):
        build_parser()


def test_every_subcommand_is_there():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == {"list", "check", "run", "mc", "compare", "reproduce", "verify", "bench",
                                "fly"}


class _Frame:
    def __init__(self, filename, back=None, code=None):
        self.f_code = code or type("Code", (), {"co_filename": filename})
        self.f_back = back


@pytest.mark.parametrize("where", ["<frozen importlib._bootstrap>",
                                   "/x/site-packages/llvmlite/binding/executionengine.py"])
def test_ctrl_c_inside_an_import_or_a_compiler_callback_is_sent_again_later(where):
    # deep in the stack, under a frame of ours: deferred, not raised
    assert _on_sigint(signal.SIGINT, _Frame("/x/numpy/core.py", _Frame(where))) is None
    assert len(_retries) == 1
    _retries.pop().cancel()


def test_ctrl_c_elsewhere_is_a_keyboard_interrupt():
    with pytest.raises(KeyboardInterrupt):
        _on_sigint(signal.SIGINT, _Frame("/x/standoff/cli.py", _Frame("/x/numba/core/compiler.py")))
    # an import that called main (outside it) does not defer the interrupt for ever
    outer = _Frame("<frozen importlib._bootstrap>")
    with pytest.raises(KeyboardInterrupt):
        _on_sigint(signal.SIGINT, _Frame("/x/standoff/cli.py", _Frame("", outer, main.__code__)))
    assert not _retries


@pytest.fixture
def python_sigint():
    """Python's own SIGINT handler for the test: a job started in the background (``&``, as a
    CI harness may) inherits SIGINT ignored, and ``main`` then leaves the handler alone."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_a_ctrl_c_still_deferred_when_the_command_ends_is_dropped(monkeypatch, python_sigint):
    # GIVEN a command that is interrupted inside an import and ends before the retry
    import standoff.cli as cli

    def command(argv, freeze):
        _on_sigint(signal.SIGINT, _Frame("<frozen importlib._bootstrap>"))
        return 0

    monkeypatch.setattr(cli, "_main", command)
    # THEN main returns its code, no KeyboardInterrupt follows, and the handler is restored
    assert main([]) == 0
    time.sleep(3 * cli.INTERRUPT_RETRY_S)
    assert not _retries and signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_each_stderr_line_is_one_write(monkeypatch):
    # GIVEN the command's error, warning and interrupt lines (a Ctrl-C between a line's text and
    # its newline, two writes with print, once put the interrupt's message on the warning's line)
    class Recorder:
        def __init__(self):
            self.writes = []

        def write(self, text):
            self.writes.append(text)

        def flush(self):
            pass

    rec = Recorder()
    monkeypatch.setattr(sys, "stderr", rec)
    cli._fail("first problem\nsecond problem")
    cli._warning_line("a warning", UserWarning, "f.py", 1)
    cli._say("standoff: interrupted")
    # THEN every write is one whole line with its newline
    assert rec.writes == ["standoff: error: first problem\n", "standoff: error: second problem\n",
                          "standoff: warning: a warning\n", "standoff: interrupted\n"]


@pytest.mark.parametrize("delay", [0.5, 1.0, 2.0])
def test_sigint_during_start_up_exits_130_without_traceback(delay):
    # SIGINT while the command imports and validates (a long mc would be interrupted later)
    proc = subprocess.Popen([sys.executable, "-m", "standoff.cli", "check", "ch3.s1", "ch6.s1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                            preexec_fn=default_sigint)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    # 0: it finished first; -SIGINT: the signal came before Python's handler was installed or
    # after it was removed at exit (a shell reports that as 130 too)
    assert proc.returncode in (0, 130, -signal.SIGINT)
    if proc.returncode == 130:
        assert err.strip().splitlines()[-1].startswith("standoff: interrupted")
