"""simulation.streams draws what Numba's np.random draws after np.random.seed, bit for bit, in
any stream: the reference is Numba's own generator (numba/_random.c), compiled here."""

import numba as nb
import numpy as np
import pytest

from standoff.simulation import streams as rs

#: An interleaving of the draws the engine makes: 1 = uniform(-a, a), 0 = normal(0, sigma).
KINDS = np.array([1, 1, 0, 0] * 300 + [0] * 7 + [1] * 5 + [0, 1] * 400, dtype=np.int64)


@nb.njit
def _numba_draws(seed, kinds, a, sigma):
    np.random.seed(seed)
    out = np.empty(kinds.size)
    for j in range(kinds.size):
        out[j] = np.random.uniform(-a, a) if kinds[j] == 1 else np.random.normal(0.0, sigma)
    return out


@nb.njit
def _stream_draws(streams, k, seed, kinds, a, sigma):
    rs.seed_stream(streams, k, seed)
    out = np.empty(kinds.size)
    for j in range(kinds.size):
        out[j] = (rs.uniform(streams, k, -a, a) if kinds[j] == 1
                  else rs.normal(streams, k, 0.0, sigma))
    return out


@pytest.mark.parametrize("seed", [0, 1, 7, 12345, 2**31 - 1, 2**32 - 1, 3_141_592_653])
def test_a_stream_draws_what_numba_draws_after_the_same_seed(seed):
    # 2 012 draws: at least 1 005 x 2 words for the uniforms and 504 polar pairs x 4 for the
    # normals, 4 026 words, so past six twists of the 624; polar pairs split by uniforms
    expect = _numba_draws(seed, KINDS, 1.5, 2.0)
    streams = rs.new_streams(3)
    got = _stream_draws(streams, 2, seed, KINDS, 1.5, 2.0)
    assert np.array_equal(got, expect)
    assert np.all(streams[0][:2] == 0)               # the other streams are left as they were


def test_streams_are_independent_of_each_other_and_of_numbas_state():
    # GIVEN two streams drawn alternately, with Numba's generator drawn between them
    @nb.njit
    def alternate(streams, n):
        rs.seed_stream(streams, 0, 11)
        rs.seed_stream(streams, 1, 22)
        np.random.seed(99)
        out = np.empty((2, n))
        for j in range(n):
            for k in range(2):
                out[k, j] = rs.normal(streams, k, 0.0, 1.0)
                np.random.normal()
        return out

    out = alternate(rs.new_streams(2), 1000)
    normals = np.zeros(1000, dtype=np.int64)
    assert np.array_equal(out[0], _numba_draws(11, normals, 0.0, 1.0))
    assert np.array_equal(out[1], _numba_draws(22, normals, 0.0, 1.0))


def test_the_normal_draws_have_the_moments_of_a_standard_normal():
    z = _stream_draws(rs.new_streams(1), 0, 5, np.zeros(200_000, dtype=np.int64), 0.0, 1.0)
    assert abs(z.mean()) < 5.0 / np.sqrt(z.size) and abs(z.std() - 1.0) < 0.01
