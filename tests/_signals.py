"""Signal set-up shared by the tests that interrupt a subprocess."""

import signal


def default_sigint():
    """``preexec_fn`` giving the child SIGINT's default disposition: a job started with & by a
    non-interactive shell (a CI script) inherits SIGINT ignored (POSIX), and Python then installs
    no KeyboardInterrupt handler."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
