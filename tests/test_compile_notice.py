"""The terminal's notice of a compilation (``standoff.compile_notice``): what it names, when it
speaks, and that the command installs it."""

import io

import numba as nb
import pytest
from numba.core import event

from standoff import cli, compile_notice
from standoff.control.registry import heading_law


class Terminal(io.StringIO):
    def isatty(self):
        return True


def _fresh():
    """A function never compiled before (no cache), calling another one."""
    @nb.njit
    def inner(x):
        return 2.0 * x

    @nb.njit
    def outer(law, x):
        return inner(x) + 1.0

    return outer


def _compile(notice):
    with event.install_listener("numba:compile", notice):
        assert _fresh()(heading_law("saturated"), 1.0) == 3.0


def test_the_outermost_compilation_is_named_with_its_law_and_the_cache_once():
    out = Terminal()
    notice = compile_notice.CompileNotice(out, after=0.0, cache="/the/cache")
    _compile(notice)
    _compile(notice)
    lines = out.getvalue().splitlines()
    name = f"{__name__}._fresh.<locals>.outer for law 'saturated'"
    assert lines == [f"standoff: compiling {name} (not in the cache yet; cached after, in "
                     "/the/cache) ...", f"standoff: compiling {name} (not in the cache yet) ..."]
    notice.report()
    summary = out.getvalue().splitlines()[2:]
    assert len(summary) == 1 and summary[0].startswith("standoff: ")
    assert float(summary[0].split()[1]) > 0.0 and "s of this command was compiling" in summary[0]
    notice.report()                                 # nothing compiled since
    assert len(out.getvalue().splitlines()) == 3


def test_a_compilation_shorter_than_the_delay_is_silent():
    out = Terminal()
    notice = compile_notice.CompileNotice(out, after=3600.0)
    _compile(notice)
    notice.report()
    assert out.getvalue() == "" and notice.seconds == 0.0


def test_no_notice_off_a_terminal(monkeypatch):
    monkeypatch.setattr(compile_notice, "_INSTALLED", [])
    assert compile_notice.install(io.StringIO()) is None
    assert compile_notice._INSTALLED == []


def test_the_command_installs_it_on_a_terminal_once(monkeypatch):
    monkeypatch.setattr(compile_notice, "_INSTALLED", [])
    monkeypatch.setattr(cli.sys, "stderr", Terminal())
    monkeypatch.setattr(cli.sys, "stdout", io.StringIO())
    try:
        assert cli.main(["list"]) == 0
        assert cli.main(["list"]) == 0
        assert len(compile_notice._INSTALLED) == 1
        assert compile_notice._INSTALLED[0].stream is cli.sys.stderr
    finally:
        for notice in compile_notice._INSTALLED:
            event.unregister("numba:compile", notice)


@pytest.mark.parametrize("key", ["saturated-0123abcd", "a-b-0123abcd"])
def test_the_law_is_the_key_less_its_hash(key):
    law = type("T", (), {"law_key": key})()
    data = {"dispatcher": type("D", (), {"py_func": _fresh})(), "args": [law]}
    assert compile_notice._subject(data).endswith(f" for law '{key.rpartition('-')[0]}'")
