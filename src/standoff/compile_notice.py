"""A line on the terminal while Numba compiles: the first run of a law, of a set of parts or of
a new version of the package compiles the engine (a user's law: ~10 s; everything, cold: ~40 s
for one ``standoff run``), and nothing else is printed meanwhile. Later runs load the compiled
code from the cache (``standoff._CACHE``).

A compilation says what it compiles once it has run ``NOTICE_AFTER_S``: loads from the cache
and small compilations stay silent. Only the outermost compilation speaks (the functions it
compiles for itself are part of it). At the command's end ``report`` gives the seconds that
compiling took, when a compilation spoke. On a terminal only, as the progress bars (tqdm's
``disable=None``): piped or captured output gets no such lines.
"""

import threading
import time

from numba.core import event

#: A compilation is announced once it has run this long [s].
NOTICE_AFTER_S = 1.0


def _subject(data):
    """What is compiling, in words: the function, and the heading law it is compiled for."""
    func = data["dispatcher"].py_func
    module = func.__module__.removeprefix("standoff.")
    name = func.__qualname__ if module.startswith("standoff_user_law") else (
        f"{module}.{func.__qualname__}")
    laws = [a.law_key.rpartition("-")[0] for a in data["args"] if hasattr(a, "law_key")]
    return name + "".join(f" for law '{law}'" for law in laws)


class CompileNotice(event.Listener):
    """Listener of Numba's ``numba:compile`` events that writes the lines to ``stream``."""

    def __init__(self, stream, after=NOTICE_AFTER_S, cache=None):
        self.stream, self.after, self.cache = stream, after, cache
        self._local = threading.local()     # a thread's depth of compilation, timer, start
        self._lock = threading.Lock()
        self.seconds = 0.0                  # of the outermost compilations since ``report``
        self.announced = 0

    def on_start(self, ev):
        depth = getattr(self._local, "depth", 0)
        self._local.depth = depth + 1
        if depth:
            return
        self._local.t0 = time.perf_counter()
        subject = _subject(ev.data)
        if self.after <= 0.0:
            self._announce(subject)
        else:
            self._local.timer = threading.Timer(self.after, self._announce, (subject,))
            self._local.timer.daemon = True
            self._local.timer.start()

    def on_end(self, ev):
        self._local.depth -= 1
        if self._local.depth:
            return
        if self.after > 0.0:
            self._local.timer.cancel()
        with self._lock:
            self.seconds += time.perf_counter() - self._local.t0

    def _announce(self, subject):
        with self._lock:
            where = f"; cached after, in {self.cache}" if self.cache and not self.announced else ""
            self.announced += 1
        self._write(f"standoff: compiling {subject} (not in the cache yet{where}) ...")

    def report(self):
        """The line on the compilations since the last report, if one was announced."""
        with self._lock:
            seconds, announced = self.seconds, self.announced
            self.seconds, self.announced = 0.0, 0
        if announced:
            self._write(f"standoff: {seconds:.1f} s of this command was compiling; the next "
                        "run loads it from the cache")

    def _write(self, line):
        from tqdm import tqdm

        tqdm.write(line, file=self.stream)      # above any progress bar, which is redrawn


_INSTALLED = []


def install(stream, cache=None):
    """Register one ``CompileNotice`` on ``stream`` for the process, if ``stream`` is a
    terminal (a second call does nothing); returns it, or None."""
    if _INSTALLED or not stream.isatty():
        return _INSTALLED[0] if _INSTALLED else None
    notice = CompileNotice(stream, cache=cache)
    event.register("numba:compile", notice)
    _INSTALLED.append(notice)
    return notice


def report():
    """``CompileNotice.report`` of the installed notice, if any."""
    for notice in _INSTALLED:
        notice.report()
