"""The branch-free polynomial sin, cos, atan2 and tanh of standoff.numerics: error bounds against
80-bit long double (and libm), special values, and the same bits scalar and vectorized."""

import math
import platform
import re
from fractions import Fraction

import numba as nb
import numpy as np
import pytest
from llvmlite import binding as llvm

from standoff import numerics
from standoff.numerics import poly_atan, poly_atan2, poly_cos, poly_sin, poly_sincos

LD = np.longdouble
EXTENDED = np.finfo(LD).nmant >= 63                   # x87 80-bit (or wider) long double
needs_extended = pytest.mark.skipif(not EXTENDED, reason="long double is not 80-bit here")

SIN_COS_DOMAIN = 1.6e6                                # documented: <= 1 ulp for |x| <= this
SIN_COS_ULP = 1.0
ATAN2_ULP = 2.0


# --- loops: vectorized (the polynomial kernels), libm, and a scalar-only form -------------
# Not cached: a cached caller keeps the kernels inlined when it was compiled, and Numba's
# cache only watches the caller's own file; nor could its assembly be inspected.

@nb.njit
def _sincos_loop(x, s, c):
    for i in range(x.size):
        s[i], c[i] = poly_sincos(x[i])


@nb.njit
def _sin_cos_loop(x, s, c):
    for i in range(x.size):
        s[i] = poly_sin(x[i])
        c[i] = poly_cos(x[i])


@nb.njit
def _atan2_loop(y, x, out):
    for i in range(x.size):
        out[i] = poly_atan2(y[i], x[i])


@nb.njit
def _atan_loop(x, out):
    for i in range(x.size):
        out[i] = poly_atan(x[i])


@nb.njit
def _libm_sincos_loop(x, s, c):
    for i in range(x.size):
        s[i] = math.sin(x[i])
        c[i] = math.cos(x[i])


@nb.njit
def _libm_atan2_loop(y, x, out):
    for i in range(x.size):
        out[i] = math.atan2(y[i], x[i])


@nb.njit
def _sincos_scalar_loop(x, s, c, stop):
    """Element by element: the data-dependent exit keeps LLVM from vectorizing this loop."""
    for i in range(x.size):
        if x[i] == stop:
            break
        s[i], c[i] = poly_sincos(x[i])


@nb.njit
def _atan2_scalar_loop(y, x, out, stop):
    for i in range(x.size):
        if x[i] == stop:
            break
        out[i] = poly_atan2(y[i], x[i])


def _two_outputs(loop):
    def run(x):
        s, c = np.empty_like(x), np.empty_like(x)
        loop(x, s, c)
        return s, c
    return run


def _one_output(loop):
    def run(*args):
        out = np.empty_like(args[-1])
        loop(*args, out)
        return out
    return run


sincos, libm_sincos = _two_outputs(_sincos_loop), _two_outputs(_libm_sincos_loop)
atan2, libm_atan2 = _one_output(_atan2_loop), _one_output(_libm_atan2_loop)


# --- error measures ------------------------------------------------------------------------

def ulp_error(got, ref):
    """|got - ref| in units of the double ulp at ref (ref in long double)."""
    ref = np.asarray(ref, dtype=LD)
    exponent = np.frexp(np.abs(ref))[1]
    ulp = np.ldexp(LD(1), np.maximum(exponent - 53, -1074))
    return np.abs(got.astype(LD) - ref) / ulp


def ulp_distance(a, b):
    """Number of doubles between a and b (0 for equal values, +0 and -0 included)."""
    def ordered(v):
        i = v.view(np.int64)
        return np.where(i < 0, np.int64(-0x8000000000000000) - i, i)
    return np.abs(ordered(np.asarray(a, np.float64)) - ordered(np.asarray(b, np.float64)))


def same_bits(a, b):
    return np.array_equal(np.asarray(a).view(np.int64), np.asarray(b).view(np.int64))


# --- samples -------------------------------------------------------------------------------

def near_multiples(step, limit, ulps=(0, -1, 1, -3, 3)):
    """The doubles nearest k * step, 0 < k step <= limit, and a few ulps either side."""
    base = np.arange(1, int(limit / step) + 1) * step
    out = [base]
    for n in ulps:
        if n:
            v = base.copy()
            for _ in range(abs(n)):
                v = np.nextafter(v, np.inf if n > 0 else -np.inf)
            out.append(v)
    x = np.concatenate(out)
    return x[x <= limit]


def tiny_arguments(n, rng):
    """|x| from the smallest subnormal to 1e-8, log-uniform, both signs."""
    x = 10.0 ** rng.uniform(-323.5, -8.0, n)
    return np.concatenate([x, -x, [5e-324, -5e-324, 2.2250738585072014e-308, 1e-8]])


def sin_cos_samples():
    rng = np.random.default_rng(20261215)
    return {
        "uniform on the domain": rng.uniform(-SIN_COS_DOMAIN, SIN_COS_DOMAIN, 1_000_000),
        "uniform on [-2 pi, 2 pi]": rng.uniform(-2 * math.pi, 2 * math.pi, 1_000_000),
        "near multiples of pi/2, pi/4": np.concatenate(
            [near_multiples(math.pi / 2, 2e5), near_multiples(math.pi / 4, 1e5),
             near_multiples(math.pi / 2, SIN_COS_DOMAIN, ulps=(0, 1))[-200_000:]]),
        "tiny": tiny_arguments(100_000, rng),
    }


def atan2_samples():
    rng = np.random.default_rng(20261216)
    n, m = 1_000_000, 200_000
    signs = lambda k: rng.choice([-1.0, 1.0], (2, k))                  # noqa: E731
    near = signs(n)[0] * 10.0 ** rng.uniform(-5, 5, n)
    return {
        "uniform on [-1, 1]^2": tuple(rng.uniform(-1, 1, (2, n))),
        "|y|/|x| in 1e-300..1e300": tuple(signs(n) * 10.0 ** rng.uniform(-150, 150, (2, n))),
        "|y| ~ |x| (both reductions)": (near * rng.uniform(0.5, 2.0, n) * signs(n)[0], near),
        "both near the largest double": tuple(signs(m) * 1.7e308 * rng.uniform(0.1, 1.0, (2, m))),
        "both subnormal": tuple(signs(m) * rng.integers(1, 2**40, (2, m)) * 5e-324),
    }


# --- accuracy ------------------------------------------------------------------------------

@needs_extended
@pytest.mark.parametrize("name", list(sin_cos_samples()))
def test_sin_cos_within_one_ulp(name):
    x = sin_cos_samples()[name]
    s, c = sincos(x)
    xl = x.astype(LD)
    err_s, err_c = ulp_error(s, np.sin(xl)), ulp_error(c, np.cos(xl))
    print(f"{name}: {x.size} points, max ulp sin {float(err_s.max()):.3f} "
          f"cos {float(err_c.max()):.3f}")
    assert err_s.max() <= SIN_COS_ULP and err_c.max() <= SIN_COS_ULP
    ls, lc = libm_sincos(x)                     # libm is within ~0.5 ulp: at most one apart
    assert ulp_distance(s, ls).max() <= 1 and ulp_distance(c, lc).max() <= 1


def test_sin_cos_dense_sample_size():
    assert sum(x.size for x in sin_cos_samples().values()) >= 1_000_000


@needs_extended
@pytest.mark.parametrize("name", list(atan2_samples()))
def test_atan2_within_two_ulp(name):
    y, x = atan2_samples()[name]
    got = atan2(y, x)
    err = ulp_error(got, np.arctan2(y.astype(LD), x.astype(LD)))
    print(f"{name}: {x.size} points, max ulp atan2 {float(err.max()):.3f}")
    assert err.max() <= ATAN2_ULP
    assert ulp_distance(got, libm_atan2(y, x)).max() <= 2


@needs_extended
def test_atan_within_two_ulp():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.uniform(-3, 3, 500_000), 10.0 ** rng.uniform(-300, 300, 500_000)])
    x[::2] *= -1
    out = _one_output(_atan_loop)(x)
    assert ulp_error(out, np.arctan(x.astype(LD))).max() <= ATAN2_ULP


def test_against_mpmath_when_installed():
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.prec = 120
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.uniform(-SIN_COS_DOMAIN, SIN_COS_DOMAIN, 5000),
                        near_multiples(math.pi / 2, SIN_COS_DOMAIN)[-5000:]])
    y2, x2 = rng.standard_normal((2, 5000)) * 10.0 ** rng.uniform(-100, 100, (2, 5000))
    s, c = sincos(x)
    a = atan2(y2, x2)

    def err(got, ref):                                   # ulps at ref (ref != 0 here)
        exponent = max(int(mpmath.floor(mpmath.log(abs(ref), 2))) - 52, -1074)
        return float(abs(mpmath.mpf(float(got)) - ref) / mpmath.mpf(2) ** exponent)
    assert max(err(s[i], mpmath.sin(x[i])) for i in range(x.size)) <= SIN_COS_ULP
    assert max(err(c[i], mpmath.cos(x[i])) for i in range(x.size)) <= SIN_COS_ULP
    assert max(err(a[i], mpmath.atan2(y2[i], x2[i])) for i in range(x2.size)) <= ATAN2_ULP


# --- identities and special values ----------------------------------------------------------

def test_pythagoras_oddness_and_zero():
    x = np.concatenate(list(sin_cos_samples().values()))
    s, c = sincos(x)
    one = s.astype(LD) ** 2 + c.astype(LD) ** 2
    assert np.abs(one - 1).max() <= 2 * 2.0**-52
    sm, cm = sincos(-x)
    assert same_bits(sm, -s) and same_bits(cm, c)
    assert same_bits(np.array(poly_sincos(0.0)), np.array([0.0, 1.0]))
    assert same_bits(np.array(poly_sincos(-0.0)), np.array([-0.0, 1.0]))
    assert poly_sin(1e-300) == 1e-300 and poly_cos(1e-300) == 1.0


def test_sin_cos_finite_for_finite_and_nan_for_nan_inf():
    rng = np.random.default_rng(3)
    mag = 10.0 ** rng.uniform(-320, 308, 400_000)
    x = np.concatenate([mag, -mag, [1.7976931348623157e308, -1.7976931348623157e308,
                                    2.0**52, 2.0**53 + 2, 1e16, 1e22]])
    s, c = sincos(x)
    assert np.isfinite(s).all() and np.isfinite(c).all()
    assert np.abs(s).max() <= 1.0 and np.abs(c).max() <= 1.0
    s, c = sincos(np.array([np.nan, np.inf, -np.inf, -np.nan]))
    assert np.isnan(s).all() and np.isnan(c).all()


def test_sin_cos_beyond_the_domain_is_the_sine_of_a_nearby_point():
    """Past |x| = 1.6e6 the absolute error stays near ulp(x) / 2, as documented."""
    rng = np.random.default_rng(5)
    for top in (1e7, 1e9, 1e12):
        x = rng.uniform(top / 2, top, 100_000)
        s, c = sincos(x)
        xl = x.astype(LD)
        bound = np.spacing(top)
        assert np.abs(s - np.sin(xl)).max() <= bound and np.abs(c - np.cos(xl)).max() <= bound


def test_atan2_edges_match_math_atan2_bit_for_bit():
    values = [0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1.0, -1.0, 3.5, -3.5, 1e300,
              -1e300, 1.7976931348623157e308, -1.7976931348623157e308, math.inf, -math.inf]
    y, x = (np.array(v, dtype=np.float64) for v in zip(*[(a, b) for a in values for b in values]))
    got, ref = atan2(y, x), libm_atan2(y, x)
    exact = (y == 0) | (x == 0) | np.isinf(y) | np.isinf(x)
    assert same_bits(got[exact], ref[exact])               # axes, signed zeros, infinities
    assert ulp_distance(got, ref).max() <= 2
    assert same_bits(np.array([poly_atan2(0.0, 0.0), poly_atan2(-0.0, 0.0),
                               poly_atan2(0.0, -0.0), poly_atan2(-0.0, -0.0)]),
                     np.array([0.0, -0.0, math.pi, -math.pi]))
    assert same_bits(atan2(-y, x), -got)                    # odd in y


def test_atan2_nan_in_nan_out():
    v = np.array([np.nan, 0.0, -0.0, 1.0, -2.0, np.inf, -np.inf, 1e308, 5e-324])
    y, x = np.meshgrid(v, v)
    out = atan2(y.ravel(), x.ravel())
    has_nan = np.isnan(y.ravel()) | np.isnan(x.ravel())
    assert np.isnan(out[has_nan]).all() and not np.isnan(out[~has_nan]).any()


def test_pio2_split():
    """Three 33-bit parts (k * part exact for k < 2**20) and a tail that sum to pi/2."""
    def arctan_inv(n, bits):             # 2**bits * arctan(1/n), by the alternating series
        total, term, k = 0, (1 << bits) // n, 0
        while term:
            total += (-1) ** k * (term // (2 * k + 1))
            term //= n * n
            k += 1
        return total
    pi = Fraction(16 * arctan_inv(5, 400) - 4 * arctan_inv(239, 400), 1 << 400)
    parts = (numerics._PIO2_1, numerics._PIO2_2, numerics._PIO2_3)
    for p in parts:
        mantissa = Fraction(p) / Fraction(2) ** (math.frexp(p)[1] - 33)
        assert mantissa.denominator == 1                     # at most 33 significant bits
    assert abs(pi / 2 - sum(map(Fraction, parts + (numerics._PIO2_T,)))) < Fraction(1, 10**48)
    assert (2**20 - 0.5) * math.pi / 2 > SIN_COS_DOMAIN


# --- vectorized == scalar, bit for bit; and the loop is vectorized -------------------------

def _bit_identity_inputs():
    rng = np.random.default_rng(17)
    x = np.concatenate([rng.uniform(-2e6, 2e6, 20_000), tiny_arguments(1000, rng),
                        near_multiples(math.pi / 2, 5e3), 10.0 ** rng.uniform(-300, 300, 5000),
                        [0.0, -0.0, np.inf, -np.inf, np.nan, 1.7976931348623157e308]])
    y = np.concatenate([rng.standard_normal(x.size - 6) * 10.0 ** rng.uniform(-5, 5, x.size - 6),
                        [-0.0, np.inf, 1.0, -np.inf, 0.0, np.nan]])
    return y, x


def test_vectorized_loop_gives_the_scalar_bits():
    y, x = _bit_identity_inputs()
    s, c = sincos(x)
    s2, c2 = np.empty_like(x), np.empty_like(x)
    _sin_cos_loop(x, s2, c2)
    ss, cs = np.empty_like(x), np.empty_like(x)
    _sincos_scalar_loop(x, ss, cs, 0.5)                     # 0.5 is not in x: runs to the end
    assert same_bits(s, ss) and same_bits(c, cs) and same_bits(s, s2) and same_bits(c, c2)
    a, a_s = atan2(y, x), np.empty_like(x)
    _atan2_scalar_loop(y, x, a_s, 0.5)
    assert same_bits(a, a_s)
    step = 7                                                # the Python-level scalar calls
    for i in range(0, x.size, step):
        assert same_bits(np.array(poly_sincos(x[i])), np.array([s[i], c[i]]))
        assert same_bits(np.array([poly_atan2(y[i], x[i])]), a[i:i + 1])


def _packed_double_ops(dispatcher):
    asm = dispatcher.inspect_asm(dispatcher.signatures[0])
    return re.findall(r"\bv\w+pd\s+[^\n]*%[yz]mm", asm)


def test_the_polynomial_loops_vectorize():
    sincos(np.ones(4))
    atan2(np.ones(4), np.ones(4))
    y, x = _bit_identity_inputs()
    _sincos_scalar_loop(x[:4], np.empty(4), np.empty(4), 0.5)
    _atan2_scalar_loop(y[:4], x[:4], np.empty(4), 0.5)
    if not llvm.get_host_cpu_features().get("avx2", False):
        pytest.skip("no 256-bit vector unit")
    assert len(_packed_double_ops(_sincos_loop)) > 20
    assert len(_packed_double_ops(_atan2_loop)) > 20
    assert not _packed_double_ops(_sincos_scalar_loop)      # the scalar reference is scalar
    assert not _packed_double_ops(_atan2_scalar_loop)


# --- hypot: glibc's bits, within 1 ulp, checked in exact rational arithmetic -----------------
@nb.njit
def _hypot_loop(x, y, out):
    for i in range(x.size):
        out[i] = numerics.hypot(x[i], y[i])


@nb.njit
def _libm_hypot_loop(x, y, out):
    for i in range(x.size):
        out[i] = math.hypot(x[i], y[i])


def within_one_ulp(h, x, y):
    """Whether the double h is within 1 ulp of sqrt(x^2 + y^2): (h -+ ulp)^2 bracket x^2 + y^2,
    in exact rationals."""
    s = Fraction(x) ** 2 + Fraction(y) ** 2
    u = Fraction(math.ulp(h))
    return (Fraction(h) - u) ** 2 <= s <= (Fraction(h) + u) ** 2


GLIBC = platform.libc_ver()[0] == "glibc" and tuple(
    int(v) for v in platform.libc_ver()[1].split(".")[:2]) >= (2, 35)


def hypot_samples():
    rng = np.random.default_rng(20261219)
    n = 200_000
    wide = rng.uniform(-1, 1, (2, n)) * 2.0 ** rng.integers(-1070, 1020, (2, n))
    close = rng.uniform(-1, 1, (2, n)) * 2.0 ** rng.integers(-1070, 1020, n)   # one exponent
    return {
        "the engine's range (|x|, |y| < 3 km)": tuple(rng.uniform(-3000, 3000, (2, n))),
        "|x|, |y| of one exponent (2**-1070..2**1020)": tuple(close),
        "|x|, |y| of any exponents": tuple(wide),
        "near the largest double": tuple(rng.uniform(-1, 1, (2, n)) * 1.27e308),   # < max / sqrt 2
        "subnormal": tuple(rng.integers(-2**40, 2**40, (2, n)) * 5e-324),
    }


@pytest.mark.parametrize("name", list(hypot_samples()))
def test_hypot_is_within_one_ulp(name):
    x, y = hypot_samples()[name]
    got = np.empty_like(x)
    _hypot_loop(x, y, got)
    assert np.isfinite(got).all()
    wrong = [i for i in range(0, x.size, 97) if not within_one_ulp(got[i], x[i], y[i])]
    assert not wrong, f"{len(wrong)} points off by more than 1 ulp, e.g. x, y = " \
                      f"{x[wrong[0]]!r}, {y[wrong[0]]!r}"


@pytest.mark.skipif(not GLIBC, reason="libm is not glibc >= 2.35, whose hypot it reproduces")
@pytest.mark.parametrize("name", list(hypot_samples()))
def test_hypot_gives_glibcs_bits(name):
    # the engine's distance was libm's hypot: the same bits keep every metric as it was
    x, y = hypot_samples()[name]
    got, libm = np.empty_like(x), np.empty_like(x)
    _hypot_loop(x, y, got)
    _libm_hypot_loop(x, y, libm)
    assert same_bits(got, libm)


def test_hypot_special_values_match_c():
    inf, nan = math.inf, math.nan
    for x, y, want in [(0.0, 0.0, 0.0), (-0.0, -0.0, 0.0), (-3.0, 4.0, 5.0), (inf, nan, inf),
                       (nan, -inf, inf), (-inf, 1.0, inf), (5e-324, 0.0, 5e-324),
                       (1.7976931348623157e308, 0.0, 1.7976931348623157e308)]:
        assert same_bits(np.array([numerics.hypot(x, y)]), np.array([want])), (x, y)
    assert math.isnan(numerics.hypot(nan, 1.0)) and math.isnan(numerics.hypot(0.0, nan))
    assert numerics.hypot(1.7976931348623157e308, 1.7976931348623157e308) == inf   # overflow


def test_the_hypot_loop_vectorizes_and_gives_the_scalar_bits():
    x, y = hypot_samples()["|x|, |y| of any exponents"]
    got = np.empty_like(x)
    _hypot_loop(x, y, got)
    scalar = [numerics.hypot(x[i], y[i]) for i in range(0, x.size, 101)]
    assert same_bits(got[::101], np.array(scalar))
    if not llvm.get_host_cpu_features().get("avx2", False):
        pytest.skip("no 256-bit vector unit")
    assert len(_packed_double_ops(_hypot_loop)) > 10


# --- tanh: within 2 ulp of 80-bit tanhl, odd, the edges, vectorized == scalar ----------------

TANH_ULP = 2.0


@nb.njit
def _tanh_loop(x, out):
    for i in range(x.size):
        out[i] = numerics.poly_tanh(x[i])


@nb.njit
def _tanh_scalar_loop(x, out, stop):
    for i in range(x.size):
        if x[i] == stop:
            break
        out[i] = numerics.poly_tanh(x[i])


tanh = _one_output(_tanh_loop)


def tanh_samples():
    rng = np.random.default_rng(20261222)
    n = 1_000_000
    return {
        "uniform on [-1, 1]": rng.uniform(-1, 1, n),
        "uniform on [-25, 25]": rng.uniform(-25, 25, n),
        "|x| log-uniform in 1e-320..100": rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-320, 2, n),
        "near the switch at 0.625": 0.625 + rng.uniform(-1e-3, 1e-3, 200_000),
        "near 19.06 (tanh rounds to 1) and 22": np.concatenate(
            [19.06 + rng.uniform(-0.1, 0.1, 100_000), 22.0 + rng.uniform(-1, 1, 100_000)]),
    }


@needs_extended
@pytest.mark.parametrize("name", list(tanh_samples()))
def test_tanh_within_two_ulp(name):
    x = tanh_samples()[name]
    got = tanh(x)
    err = ulp_error(got, np.tanh(x.astype(LD)))
    print(f"{name}: {x.size} points, max ulp tanh {float(err.max()):.3f}")
    assert err.max() <= TANH_ULP


def test_tanh_is_odd_with_the_edges_of_math_tanh():
    x = np.concatenate(list(tanh_samples().values()))
    assert same_bits(tanh(-x), -tanh(x))
    edges = np.array([0.0, -0.0, 5e-324, -5e-324, 1e-300, np.inf, -np.inf, 22.0, 1e300, -1e308])
    ref = np.array([math.tanh(v) for v in edges])
    assert same_bits(tanh(edges), ref)
    assert np.isnan(tanh(np.array([np.nan, -np.nan]))).all()
    assert np.abs(tanh(x)).max() <= 1.0


def test_the_tanh_loop_vectorizes_and_gives_the_scalar_bits():
    x = np.concatenate([tanh_samples()["uniform on [-25, 25]"][:50_000],
                        [0.0, -0.0, np.inf, -np.inf, np.nan, 0.625, 22.0]])
    got, scalar = tanh(x), np.empty_like(x)
    _tanh_scalar_loop(x, scalar, 0.5)                       # 0.5 is not in x: runs to the end
    assert same_bits(got, scalar)
    assert same_bits(got[::97], np.array([numerics.poly_tanh(v) for v in x[::97]]))
    if not llvm.get_host_cpu_features().get("avx2", False):
        pytest.skip("no 256-bit vector unit")
    assert len(_packed_double_ops(_tanh_loop)) > 20
    assert not _packed_double_ops(_tanh_scalar_loop)
