"""Tests of simulation.threads.over_threads: how a batch's items are shared out over threads."""

import threading
import time

import numba as nb
import pytest

from standoff.simulation import seeking, tracking
from standoff.simulation.threads import over_threads

THREADS = nb.config.NUMBA_NUM_THREADS


@pytest.fixture
def threads():
    """numba.set_num_threads(t) for the test, reset after it."""
    yield nb.set_num_threads
    nb.set_num_threads(THREADS)


@pytest.mark.parametrize("n", [1, 2, 3, 7, 100])
@pytest.mark.parametrize("t", sorted({1, THREADS}))
def test_the_ranges_cover_every_item_once_in_even_contiguous_pieces(threads, n, t):
    threads(t)
    ranges = []
    over_threads(lambda i0, i1, out: out.append((i0, i1)), n, ranges)
    ranges.sort()
    assert len(ranges) == min(t, n)
    assert ranges[0][0] == 0 and ranges[-1][1] == n
    assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))       # contiguous, disjoint
    sizes = [i1 - i0 for i0, i1 in ranges]
    assert min(sizes) >= 1 and max(sizes) - min(sizes) <= 1


def test_one_thread_runs_in_the_calling_thread(threads):
    threads(1)
    seen = []
    over_threads(lambda i0, i1: seen.append(threading.get_ident()), 5)
    assert seen == [threading.get_ident()]


def test_the_ranges_run_at_the_same_time():
    # GIVEN as many ranges as threads, each waiting for all the others at a barrier THEN none
    # times out: one after the other, the first range would wait alone
    if THREADS < 2:
        pytest.skip(f"this machine gives Numba {THREADS} thread(s)")
    barrier = threading.Barrier(THREADS, timeout=30.0)
    over_threads(lambda i0, i1: barrier.wait(), THREADS)


def test_a_ranges_error_is_raised_after_every_range_has_returned(threads):
    if THREADS < 2:
        pytest.skip(f"this machine gives Numba {THREADS} thread(s)")
    done = []

    def kernel(i0, i1):
        # range 1 ends well after range 0 has raised: an over_threads that raised at once
        # would leave ``done`` empty
        if i0 == 0:
            raise ValueError("range 0")
        time.sleep(0.2)
        done.append(i0)

    with pytest.raises(ValueError, match="range 0"):
        over_threads(kernel, 2)
    assert done == [1]


def test_the_engines_step_loops_release_the_gil():
    # The engines' ranges are Python (tracking._simulate_blocks, seeking._simulate_runs) that
    # spend their time in one compiled step loop each: holding the GIL, the threads would take
    # turns
    for loop in (tracking._advance, seeking._simulate_run):
        assert loop.targetoptions.get("nogil") is True, loop.py_func.__qualname__
