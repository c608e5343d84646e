"""Random streams of the tracking engine: one per run, held in arrays, so that the runs of a lane
block each draw their own.

The draws are those of Numba's ``np.random`` after ``np.random.seed(s)`` (numba/_random.c and
numba/np/random/legacy.py, Numba 0.68), bit for bit: the Mersenne Twister MT19937 (Matsumoto and
Nishimura 1998) seeded by ``init_genrand``, a double from two words, (a 2^26 + b) / 2^53 with
a = w1 >> 5 and b = w2 >> 6, ``uniform(lo, hi)`` = lo + (hi - lo) u, and ``normal(loc, scale)``
= loc + scale z, z from the polar Box-Muller method (Marsaglia and Bray 1964), its second
value kept for the next call. Numba keeps one such state per thread; here ``streams`` is the
tuple (mt (n, 624) uint32 words, pos (n,) int64 next word, spare (n, 2): has a kept value,
the value) and stream k its row k. A run seeded alike draws the same numbers in any lane
(tested against Numba's own generator, tests/simulation/test_streams.py).
"""

import math

import numba as nb
import numpy as np

MT_N, MT_M = 624, 397
_MATRIX_A, _UPPER, _LOWER, _WORD = 0x9908B0DF, 0x80000000, 0x7FFFFFFF, 0xFFFFFFFF


@nb.njit(cache=True, error_model="numpy")
def new_streams(n):
    """``n`` unseeded streams (module docstring)."""
    return np.zeros((n, MT_N), np.uint32), np.zeros(n, np.int64), np.zeros((n, 2))


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def seed_stream(streams, k, seed):
    """Seed stream k as ``np.random.seed(seed)`` does (``init_genrand`` of seed mod 2^32)."""
    mt, pos, spare = streams
    x = seed & _WORD
    mt[k, 0] = x
    for i in range(1, MT_N):
        x = (1812433253 * (x ^ (x >> 30)) + i) & _WORD
        mt[k, i] = x
    pos[k] = MT_N
    spare[k, 0] = 0.0
    spare[k, 1] = 0.0


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def _twist(mt, k):
    """The next MT_N words of stream k, in place (``numba_rnd_shuffle``): word i from words i,
    i + 1 and i + MT_M, indices mod MT_N."""
    w = mt[k]
    for i in range(MT_N - MT_M):
        w[i] = _twisted(w[i], w[i + 1], w[i + MT_M])
    for i in range(MT_N - MT_M, MT_N - 1):
        w[i] = _twisted(w[i], w[i + 1], w[i + MT_M - MT_N])
    w[MT_N - 1] = _twisted(w[MT_N - 1], w[0], w[MT_M - 1])


@nb.njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _twisted(a, b, c):
    """One word of the twist: y = the upper bit of a | the lower 31 bits of b; returns
    c ^ (y >> 1) ^ (MATRIX_A if y is odd)."""
    y = (np.uint32(a) & np.uint32(_UPPER)) | (np.uint32(b) & np.uint32(_LOWER))
    return np.uint32(c) ^ (y >> np.uint32(1)) ^ (np.uint32(_MATRIX_A) * (y & np.uint32(1)))


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _next_word(streams, k):
    """The next 32-bit output of stream k (tempered)."""
    mt, pos, _ = streams
    if pos[k] >= MT_N:
        _twist(mt, k)
        pos[k] = 0
    y = np.int64(mt[k, pos[k]])
    pos[k] += 1
    y ^= y >> 11
    y ^= (y << 7) & 0x9D2C5680
    y ^= (y << 15) & 0xEFC60000
    return y ^ (y >> 18)


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _next_double(streams, k):
    """A double in [0, 1) from two words of stream k: (a 2^26 + b) / 2^53."""
    a = _next_word(streams, k) >> 5
    b = _next_word(streams, k) >> 6
    return (b + a * 67108864.0) / 9007199254740992.0


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def uniform(streams, k, low, high):
    """``np.random.uniform(low, high)`` of stream k."""
    return low + (high - low) * _next_double(streams, k)


@nb.njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def normal(streams, k, loc, scale):
    """``np.random.normal(loc, scale)`` of stream k: the kept second value of the last polar
    pair, else a new pair (x1, x2 uniform in the unit disc but 0), f x1 kept and f x2 returned,
    f = sqrt(-2 ln r^2 / r^2)."""
    spare = streams[2]
    if spare[k, 0] != 0.0:
        spare[k, 0] = 0.0
        return loc + scale * spare[k, 1]
    while True:
        x1 = 2.0 * _next_double(streams, k) - 1.0
        x2 = 2.0 * _next_double(streams, k) - 1.0
        r2 = x1 * x1 + x2 * x2
        if r2 < 1.0 and r2 != 0.0:
            break
    f = math.sqrt(-2.0 * math.log(r2) / r2)
    spare[k, 0] = 1.0
    spare[k, 1] = f * x1
    return loc + scale * (f * x2)
