"""Shared numerical guards and angle helpers: one `wrap_to_pi`, one `saturate`.

Every function here is a Numba ``@njit`` scalar kernel (called by the compiled
simulators) and has a broadcasting NumPy ufunc twin built from the same kernel
(``*_u``), so there is one implementation for one case or a batch of a million.
"""

import math

import numba as nb
import numpy as np

#: Distances below this are treated as zero [m]; far below any sensor resolution.
R_EPSILON = 1e-9
#: r < R_EPSILON decided on r^2 = x^2 + y^2 before its root: fl(sqrt(s)) < R_EPSILON exactly when
#: s < R2_EPSILON (sqrt is correctly rounded and monotone; tests/test_numerics.py checks the edge).
R2_EPSILON = R_EPSILON * R_EPSILON
#: Speeds below this are treated as zero [m/s]; guards divisions by v_r.
V_EPSILON = 1e-9
#: Generic guard for divisions by a non-negative quantity (dimensionless).
EPSILON = 1e-12

_F8 = "float64(float64)"


class _UfuncTwin:
    """Broadcasting NumPy ufunc of a scalar kernel, built on first use.

    Building the ~40 twins of the package eagerly costs over a second at import, paid by
    every command; built lazily, only the twins a caller uses are loaded (from Numba's cache).
    """

    def __init__(self, kernel, signatures, layout=None):
        self._kernel, self._signatures, self._ufunc = kernel, list(signatures), None
        self._layout = layout
        self.__name__ = getattr(kernel, "__name__", "ufunc") + "_u"
        self.__doc__ = "Broadcasting ufunc twin of ``{}``.\n\n{}".format(
            getattr(kernel, "__name__", "?"), getattr(kernel, "__doc__", "") or "")

    @property
    def ufunc(self):
        """The compiled ``numpy.ufunc``."""
        if self._ufunc is None:
            if self._layout is None:
                self._ufunc = nb.vectorize(self._signatures, cache=True)(self._kernel)
            else:   # not cached: cached gufuncs have crashed on load (seen here, numba 0.68)
                self._ufunc = nb.guvectorize(self._signatures, self._layout)(self._kernel)
        return self._ufunc

    def __call__(self, *args, **kwargs):
        return self.ufunc(*args, **kwargs)

    def __getattr__(self, name):            # reduce, outer, nin, ...
        return getattr(self.ufunc, name)


def ufunc_twin(kernel, *signatures):
    """The ``<law>_u`` twin of a scalar ``@njit`` kernel: same code, broadcasting over arrays."""
    return _UfuncTwin(kernel, signatures)


def gufunc_twin(kernel, signature, layout):
    """Generalised-ufunc twin (``numba.guvectorize`` layout, e.g. ``"(),(n)->()"``), built on
    first use, for laws that take an array argument."""
    return _UfuncTwin(kernel, [signature], layout)
_F8_2 = "float64(float64,float64)"
_TWO_PI = 2.0 * math.pi


@nb.njit(cache=True, error_model="numpy")
def wrap_to_pi(angle):
    """Wrap an angle to [-pi, pi) [rad]; the thesis's <.> operator (§4.2.2).

    Guard: for an angle just below -pi (e.g. nextafter(-pi, -4)), ``(angle + pi) % 2 pi``
    rounds up to 2 pi and the difference to pi, outside the half-open interval; that one
    rounded case is mapped to -pi, the same angle. NaN and +-inf give NaN.

    Evaluation: ``(angle + pi) mod 2 pi - pi`` with Python's floor modulo. For angle + pi in
    [-4 pi, 6 pi) (every angle the simulators wrap: a heading, or a difference of two wrapped
    angles less a third) the modulo is done by compares and adds (``wrap_near``),
    bit-identical to the float modulo: fmod is exact, and there each of its steps x -+ 2 pi,
    x - 4 pi is an exact subtraction (Sterbenz's lemma); Python's sign fix is the same rounded
    + 2 pi. Other angles take the float modulo itself.
    """
    x = angle + math.pi
    if -2.0 * _TWO_PI <= x < 3.0 * _TWO_PI:
        return wrap_near(angle)
    return _below_pi((x % _TWO_PI) - math.pi)


@nb.njit(cache=True, error_model="numpy", inline="always")
def wrap_near(angle):
    """``wrap_to_pi`` without a float modulo [rad]: its bits for angle + pi in [-4 pi, 6 pi)
    (|angle| < 5 pi: a difference of two angles in [-pi, pi] less a third in [-2 pi, 2 pi], as
    a separation error (5.6)), in selects; farther angles are reduced by floor(x / 2 pi)
    instead of the exact modulo (within a few ulp of ``wrap_to_pi``). NaN and +-inf give NaN.

    Why: a vectorized loop computes both sides of every branch, and LLVM turns a float modulo
    into one libm fmod call a lane, which ``wrap_to_pi``'s fallback for far angles then costs
    in every call (measured: 45 of 459 ns a UAV-step of a laned ch5.s1 batch)."""
    x = angle + math.pi
    m = x + 0.0                                       # [0, 2 pi); + 0.0: the modulo's zero is +0
    m = x - _TWO_PI if x >= _TWO_PI else m            # [2 pi, 4 pi)
    m = x - 2.0 * _TWO_PI if x >= 2.0 * _TWO_PI else m   # [4 pi, 6 pi)
    m = x + _TWO_PI if x < 0.0 else m                 # [-2 pi, 0): Python's rounded sign fix
    m = (x + _TWO_PI) + _TWO_PI if x < -_TWO_PI else m   # [-4 pi, -2 pi): fmod, then the fix
    far = not ((x >= -2.0 * _TWO_PI) & (x < 3.0 * _TWO_PI))      # NaN too
    m = x - _TWO_PI * np.floor(x / _TWO_PI) if far else m
    w = m - math.pi
    return -math.pi if w < -math.pi else _below_pi(w)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _below_pi(wrapped):
    """An angle in [-pi, pi] as itself, but pi (a modulo rounded onto 2 pi) as -pi."""
    return -math.pi if wrapped >= math.pi else wrapped


@nb.njit(cache=True, error_model="numpy")
def saturate(value, limit):
    """Clamp ``value`` to [-limit, limit]; ``limit`` >= 0 (same unit as value)."""
    if value > limit:
        return limit
    if value < -limit:
        return -limit
    return value


@nb.njit(cache=True, error_model="numpy")
def sat(value):
    """Unit saturation sat(x) of eqs. (4.14) and (6.38): clamp to [-1, 1]."""
    return saturate(value, 1.0)


@nb.njit(cache=True, error_model="numpy")
def sign(value):
    """sgn(x) with sgn(0) = 0, as in eqs. (3.8), (4.4), (6.16), (6.36)."""
    if value > 0.0:
        return 1.0
    if value < 0.0:
        return -1.0
    return 0.0



@nb.njit(cache=True, error_model="numpy", inline="always")
def half_open(angle):
    """An angle in [-pi, pi] (an arctangent's) as the same angle in [-pi, pi) [rad]: pi -> -pi,
    every other value unchanged. ``wrap_to_pi`` of such an angle, without its rounding (its
    (angle + pi) - pi turns an angle below ulp(pi) into 0) and without a branch: a select,
    which a vectorized loop keeps as a blend."""
    return -math.pi if angle >= math.pi else angle


wrap_to_pi_u = ufunc_twin(wrap_to_pi, _F8)
saturate_u = ufunc_twin(saturate, _F8_2)


# --- Branch-free polynomial sin, cos, atan2 (for loops that LLVM vectorizes) ------------
#
# libm's sin/cos/atan2 are calls, and a call in a loop body stops LLVM's loop vectorizer.
# The kernels below are straight-line float64 arithmetic with selects (``a if c else b``,
# which LLVM if-converts to blends), so a loop over lanes that calls them vectorizes. They
# use no fastmath: Numba then emits no FMA contraction and no reassociation, so a kernel
# gives the same bits in a scalar call and in any lane of a vectorized loop. They are
# ``inline="always"`` (inlined in Numba IR): as calls they would block vectorization like
# libm, being above LLVM's inlining threshold. Inlined, they take the caller's flags: a
# fastmath caller would void both the error bounds (TwoSum needs exact rounding) and the
# bit identity. A division is ``np.divide``, a bare fdiv: ``/`` adds Numba's
# ZeroDivisionError branch, which blocks vectorization too.

_ROUND = 6755399441055744.0          # 1.5 * 2**52: (v + _ROUND) - _ROUND rounds v to nearest
_TWO_OVER_PI = 0.6366197723675814
# pi/2 = _PIO2_1 + _PIO2_2 + _PIO2_3 + _PIO2_T to 7e-49: three 33-bit parts (k * part is
# exact for integer k < 2**20) and the rounded tail (Cody & Waite 1980; fdlibm's split).
_PIO2_1 = 1.5707963267341256         # 0x1.921fb544p+0
_PIO2_2 = 6.077100506303966e-11      # 0x1.0b4611a6p-34
_PIO2_3 = 2.0222662487111665e-21     # 0x1.3198a2ep-69
_PIO2_T = 8.4784276603689e-32        # 0x1.b839a252049c1p-104
# sin r = r + r z S(z), cos r = 1 - z/2 + z^2 C(z), z = r^2, |r| <= pi/4: Cephes sin.c
# (Moshier 1992) minimax coefficients, highest power first.
_SIN = (1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6,
        -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1)
_COS = (-1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7,
        2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2)
# atan u = u + u z P(z) / Q(z), z = u^2, 0 <= |u| <= 0.66: Cephes atan.c (Moshier 1990);
# Q's leading coefficient is 1.
_ATAN_P = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
           -1.228866684490136173410e2, -6.485021904942025371773e1)
_ATAN_Q = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
           4.853903996359136964868e2, 1.945506571482613964425e2)
# Multiples of pi/4 as double-double (hi + lo), for the atan2 quadrant fix.
_PIO4_HI, _PIO4_LO = 0.7853981633974483, 3.061616997868383e-17
_PIO2_HI, _PIO2_LO = 1.5707963267948966, 6.123233995736766e-17
_3PIO4_HI, _3PIO4_LO = 2.356194490192345, 9.184850993605148e-17
_PI_HI, _PI_LO = 3.141592653589793, 1.2246467991473532e-16
_2P1022 = 2.0**1022


@nb.njit(cache=True, error_model="numpy", inline="always")
def _two_sum(a, b):
    """(s, e) with s = fl(a + b) and s + e = a + b exactly (Knuth's TwoSum, 6 flops)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@nb.njit(cache=True, error_model="numpy", inline="always")
def poly_sincos(x):
    """(sin x, cos x) [rad] without libm: one range reduction shared by both.

    Method: k = round(|x| 2/pi) (by adding and subtracting 1.5 * 2**52), then the reduced
    r = |x| - k pi/2 as a double-double hi + lo by a Cody & Waite (1980) subtraction of pi/2
    in three 33-bit parts and a tail (the split of fdlibm's __ieee754_rem_pio2): k times a part
    is exact for k < 2**20, and the part differences are taken exactly with TwoSum. sin r and
    cos r on |r| <= pi/4 are the Cephes sin.c polynomials (Moshier 1992), corrected to first
    order in lo; the quadrant k mod 4 swaps and negates them by selects; sin takes the sign of
    x, so sin(-x) = -sin(x) bit for bit (and sin(-0) = -0).

    Accuracy: within 1 ulp for |x| <= 1.6e6 (k < 2**20); measured max 0.82 ulp (sin 0.81,
    cos 0.82) against 80-bit sinl/cosl over 3.7e6 points (tests/test_vecmath.py). Beyond,
    k * part rounds: the result is sin/cos of a point within about ulp(x)/2 of x (absolute
    error 1e-9 at 1e7, 6e-5 at 1e12; no information once ulp(x) ~ 1, |x| > ~1e15), finite
    and within [-1, 1] for every finite x. NaN and +-inf give NaN.
    """
    a = abs(x)
    k = (a * _TWO_OVER_PI + _ROUND) - _ROUND
    q = k - 4.0 * ((k * 0.25 + _ROUND) - _ROUND)          # k mod 4, in {-2, -1, 0, 1, 2}
    t = a - k * _PIO2_1                                   # exact (Sterbenz)
    s1, e1 = _two_sum(t, -(k * _PIO2_2))
    s2, e2 = _two_sum(s1, -(k * _PIO2_3))
    lo = (e1 + e2) - k * _PIO2_T
    hi = s2 + lo
    lo = (s2 - hi) + lo
    wild = abs(hi) > 1.0                                  # only when |x| is far off the domain
    hi = 0.0 if wild else hi
    lo = 0.0 if wild else lo
    z = hi * hi
    ps = (((((_SIN[0] * z + _SIN[1]) * z + _SIN[2]) * z + _SIN[3]) * z + _SIN[4]) * z + _SIN[5])
    pc = (((((_COS[0] * z + _COS[1]) * z + _COS[2]) * z + _COS[3]) * z + _COS[4]) * z + _COS[5])
    hz = 0.5 * z
    sr = hi + (hi * z * ps + lo * (1.0 - hz))             # sin(hi + lo)
    w = 1.0 - hz
    cr = w + (((1.0 - w) - hz) + (z * z * pc - hi * lo))  # cos(hi + lo); (1 - w) - hz exact
    odd = abs(q) == 1.0
    neg_sin = (q < 0.0) | (q > 1.5)                       # quadrant 2 or 3
    neg_cos = (q > 0.5) | (q < -1.5)                      # quadrant 1 or 2
    neg_sin = neg_sin != (math.copysign(1.0, x) < 0.0)
    s = cr if odd else sr
    c = sr if odd else cr
    return (-s if neg_sin else s), (-c if neg_cos else c)


@nb.njit(cache=True, error_model="numpy", inline="always")
def poly_sin(x):
    """sin x [rad]: ``poly_sincos(x)[0]`` (within 1 ulp for |x| <= 1.6e6; measured 0.81)."""
    return poly_sincos(x)[0]


@nb.njit(cache=True, error_model="numpy", inline="always")
def poly_cos(x):
    """cos x [rad]: ``poly_sincos(x)[1]`` (within 1 ulp for |x| <= 1.6e6; measured 0.82)."""
    return poly_sincos(x)[1]


@nb.njit(cache=True, error_model="numpy", inline="always")
def poly_atan2(y, x):
    """atan2(y, x) in [-pi, pi] [rad] without libm, with math.atan2's values at the edges.

    Method: with a = min(|x|, |y|), b = max(|x|, |y|), the angle is atan(u) for u = a / b
    <= 0.66, or pi/4 + atan(u) for u = (a - b) / (a + b) in [-0.21, 0] (a - b exact) when
    a >= 0.66 b; atan u is the Cephes atan.c rational function (Moshier 1990). The octant fix adds a
    multiple of pi/4 kept as a double-double (pi/2 - ., pi - ., by selects), and the sign of
    y is copied last.

    Edges as math.atan2: signed zeros (atan2(+-0, +0) = +-0, atan2(+-0, -0) = +-pi, the sign
    of x read from its sign bit), one infinite argument, both infinite (+-pi/4, +-3pi/4), and
    ratios that underflow or overflow (subnormal and near-overflow arguments included); NaN in
    either argument gives NaN. Accuracy: within 2 ulp for all arguments; measured max 1.58 ulp
    against 80-bit atan2l over 3.4e6 points (tests/test_vecmath.py), most of it the rounding
    of the ratio a / b.
    """
    ax = abs(x)
    ay = abs(y)
    swap = ay > ax
    a = ax if swap else ay
    b = ay if swap else ax
    inf = b == math.inf                                   # inf/inf would be NaN: use 1/1 or 0/1
    a = (1.0 if a == math.inf else a * 0.0) if inf else a    # a * 0.0: NaN stays NaN
    b = 1.0 if inf | (b == 0.0) else b                    # (0, 0): u = 0/1
    mid = a >= 0.66 * b                                   # >=: 0.66 b rounds up for b = 5e-324
    h = 0.5 if b > _2P1022 else 1.0                       # else a + b could overflow
    u = np.divide((a - b) * h if mid else a, a * h + b * h if mid else b)
    z = u * u
    p = (((_ATAN_P[0] * z + _ATAN_P[1]) * z + _ATAN_P[2]) * z + _ATAN_P[3]) * z + _ATAN_P[4]
    qq = ((((z + _ATAN_Q[0]) * z + _ATAN_Q[1]) * z + _ATAN_Q[2]) * z + _ATAN_Q[3]) * z + _ATAN_Q[4]
    corr = u * z * np.divide(p, qq)                       # atan u = u + corr
    neg_x = math.copysign(1.0, x) < 0.0
    # angle = c + sgn * atan u; c = 0, pi/2, pi (|u| <= 0.66) or pi/4, 3pi/4 (mid)
    sgn = -1.0 if swap != neg_x else 1.0
    c_hi = (_3PIO4_HI if neg_x else _PIO4_HI) if mid else (
        _PIO2_HI if swap else (_PI_HI if neg_x else 0.0))
    c_lo = (_3PIO4_LO if neg_x else _PIO4_LO) if mid else (
        _PIO2_LO if swap else (_PI_LO if neg_x else 0.0))
    angle = c_hi + (sgn * u + (sgn * corr + c_lo))
    return math.copysign(angle, y)


_2P511, _2PM459, _2PM54, _2P54 = 2.0**511, 2.0**-459, 2.0**-54, 2.0**54
_2P600, _2PM600 = 2.0**600, 2.0**-600


@nb.njit(cache=True, error_model="numpy", inline="always")
def _corrected_hypot(a, b):
    """sqrt(a^2 + b^2) for a >= b >= 0 whose squares neither overflow nor underflow, corrected
    by Borges 2019 ("An improved algorithm for hypot(a, b)", MyHypot3): h = fl(sqrt(a^2 + b^2))
    less r / (2 h), the residual r = h^2 - a^2 - b^2 rewritten around d = h - b (h <= 2 b) or
    d = h - a so that it is computed with little cancellation."""
    h = math.sqrt(a * a + b * b)
    near = h <= 2.0 * b
    d = h - (b if near else a)
    t1 = a * (2.0 * d - a) if near else 2.0 * d * (a - 2.0 * b)
    t2 = (d - 2.0 * (a - b)) * d if near else (4.0 * d - b) * b + d * d
    return h - np.divide(t1 + t2, 2.0 * h)


@nb.njit(cache=True, error_model="numpy", inline="always")
def hypot(x, y):
    """sqrt(x^2 + y^2) [units of x, y], the bits of glibc's hypot without libm.

    Method: glibc 2.35's ``__hypot`` without FMA (sysdeps/ieee754/dbl-64/e_hypot.c, Borges
    2019 with ~0.8 ulp, ``_corrected_hypot``), in selects: a = max(|x|, |y|), b = min; a + b when
    b <= 2**-54 a (or a >= 2**54 b for b < 2**-459); else the corrected root, scaled by 2**-600
    for a > 2**511 and by 2**600 for b < 2**-459 (exact). +-inf in either argument gives inf
    (NaN in the other too, as C's hypot); NaN otherwise gives NaN. Straight-line arithmetic with
    selects, like the ``poly_*`` kernels: a loop calling it vectorizes, and it gives the same bits
    in any lane.

    Why glibc's: the engine recorded ``math.hypot`` (libm) before, and these are its bits on every
    point tested (1e6 random points of wide exponent range in tests/test_vecmath.py, 8e6 when
    written), so no metric moved; within 1 ulp of the exact value (checked in rationals).
    """
    ax = abs(x)
    ay = abs(y)
    a = ay if ax < ay else ax                             # as glibc: a NaN x stays in a
    b = ax if ax < ay else ay
    tiny = b < _2PM459
    big = a > _2P511
    scale = _2PM600 if big else (_2P600 if tiny else 1.0)
    # glibc divides by the scale and by 2**-54; a power of two's reciprocal is exact, so the
    # products are the same correctly rounded values, without a division in every lane.
    h = _corrected_hypot(a * scale, b * scale) * (_2P600 if big else (_2PM600 if tiny else 1.0))
    far = a >= b * _2P54 if tiny else b <= a * _2PM54
    h = a + b if far else h
    return math.inf if (ax == math.inf) | (ay == math.inf) else h


@nb.njit(cache=True, error_model="numpy", inline="always")
def poly_atan(x):
    """atan x in [-pi/2, pi/2] [rad]: ``poly_atan2(x, 1.0)`` (within 2 ulp; measured 1.07)."""
    return poly_atan2(x, 1.0)


# tanh x = x + x z P(z) / Q(z), z = x^2, |x| < 0.625: Cephes tanh.c (Moshier 1989); Q's leading
# coefficient is 1. exp r = 1 + 2 r P(r^2) / (Q(r^2) - r P(r^2)), |r| <= ln2 / 2: Cephes exp.c,
# with ln 2 split for the reduction (its first part has 15 bits: n * _LN2_HI is exact for n < 2**38).
_TANH_P = (-9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3)
_TANH_Q = (1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3)
_EXP_P = (1.26177193074810590878e-4, 3.02994407707441961300e-2, 9.99999999999999999910e-1)
_EXP_Q = (3.00198505138664455042e-6, 2.52448340349684104192e-3, 2.27265548208155028766e-1,
          2.00000000000000000009e0)
_LOG2E = 1.4426950408889634
_LN2_HI, _LN2_LO = 6.93145751953125e-1, 1.42860682030941723212e-6
#: tanh x rounds to +-1 beyond |x| = 19.06; above this the exponential is not needed.
_TANH_ONE = 22.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def _halving(n, scale, digit, factor):
    """One binary digit of 2**-n (``factor`` = 2**-digit): (n - digit, scale * factor) if
    n >= digit, else (n, scale); exact for integer n < 2**53."""
    take = n >= digit
    return n - (digit if take else 0.0), scale * (factor if take else 1.0)


@nb.njit(cache=True, error_model="numpy", inline="always")
def poly_tanh(x):
    """tanh x [-] without libm: branch-free, as the ``poly_*`` kernels above.

    Method: with a = |x|, the Cephes tanh.c rational function (Moshier 1989) for a < 0.625;
    else (1 - E) / (1 + E) with E = exp(-2a), both well conditioned for E <= exp(-1.25).
    exp(-2a) = 2**-n exp(-r), n = round(2a / ln 2), r = 2a - n ln 2 (ln 2 in two parts), exp(-r)
    the Cephes exp.c Pade form, and 2**-n a product of exact powers of two chosen by n's binary
    digits (selects: no libm ldexp, which would keep a loop from vectorizing). a > 22 gives 1;
    the sign of x is copied last, so tanh(-x) = -tanh(x) bit for bit and tanh(-0) = -0.

    Accuracy: within 2 ulp; measured max 1.63 ulp against 80-bit tanhl over 3.4e6 points
    (tests/test_vecmath.py), where glibc's tanh is off by up to 2.11 ulp and at most 3 doubles
    away from this. +-inf gives +-1, NaN gives NaN.
    """
    a = abs(x)
    z = a * a
    small = a + a * z * np.divide((_TANH_P[0] * z + _TANH_P[1]) * z + _TANH_P[2],
                                  ((z + _TANH_Q[0]) * z + _TANH_Q[1]) * z + _TANH_Q[2])
    y = 2.0 * _TANH_ONE if a > _TANH_ONE else 2.0 * a     # NaN stays NaN
    n = (y * _LOG2E + _ROUND) - _ROUND
    u = (n * _LN2_HI - y) + n * _LN2_LO                   # -r
    uu = u * u
    pu = u * ((_EXP_P[0] * uu + _EXP_P[1]) * uu + _EXP_P[2])
    e = 1.0 + 2.0 * np.divide(pu, ((_EXP_Q[0] * uu + _EXP_Q[1]) * uu + _EXP_Q[2]) * uu
                              + _EXP_Q[3] - pu)          # exp(-r)
    n, scale = _halving(n, 1.0, 32.0, 2.0**-32)          # 2**-n for n in [0, 64)
    n, scale = _halving(n, scale, 16.0, 2.0**-16)
    n, scale = _halving(n, scale, 8.0, 2.0**-8)
    n, scale = _halving(n, scale, 4.0, 2.0**-4)
    n, scale = _halving(n, scale, 2.0, 0.25)
    _, scale = _halving(n, scale, 1.0, 0.5)
    big_e = e * scale                                      # exp(-2a), exact scaling
    large = np.divide(1.0 - big_e, 1.0 + big_e)
    t = small if a < 0.625 else (1.0 if a > _TANH_ONE else large)
    return math.copysign(t, x)
