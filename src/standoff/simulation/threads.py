"""The runs of a batch on threads: a kernel that releases the GIL, over contiguous ranges.

The engines (tracking.py, seeking.py) share their runs out this way rather than with
``prange``: a ``parallel=True`` kernel is compiled again as a gufunc and two wrappers, each
re-optimising the whole closed loop: about a fifth of a law's compile time (docs/performance.md).
"""

from concurrent.futures import ThreadPoolExecutor

import numba as nb


def over_threads(kernel, n, *args):
    """Call ``kernel(i0, i1, *args)`` on [0, n) split into contiguous ranges of nearly equal
    length, one a thread: at most ``numba.get_num_threads()`` threads (the calling thread's
    count, which ``numba.set_num_threads`` sets), in the calling thread when that is one.
    Returns when every range has returned, and raises the first range's error. ``kernel`` must
    release the GIL for most of its time (a compiled ``nogil=True`` function, or Python calling
    one) and its ranges must write disjoint outputs."""
    threads = min(nb.get_num_threads(), n)
    if threads <= 1:
        kernel(0, n, *args)
        return
    bounds = [j * n // threads for j in range(threads + 1)]
    with ThreadPoolExecutor(threads) as pool:
        futures = [pool.submit(kernel, bounds[j], bounds[j + 1], *args) for j in range(threads)]
        for future in futures:
            future.result()
