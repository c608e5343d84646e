"""Shared numerical guards and angle helpers: one `wrap_to_pi`, one `saturate`.

Every function here is a Numba ``@njit`` scalar kernel (called by the compiled
simulators) and has a broadcasting NumPy ufunc twin built from the same kernel
(``*_u``), so there is one implementation for one case or a batch of a million.
"""

import math

import numba as nb

#: Distances below this are treated as zero [m]; far below any sensor resolution.
R_EPSILON = 1e-9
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


@nb.njit(cache=True)
def wrap_to_pi(angle):
    """Wrap an angle to [-pi, pi) [rad]; the thesis's <.> operator (§4.2.2).

    Guard: for an angle just below -pi (e.g. nextafter(-pi, -4)), ``(angle + pi) % 2 pi``
    rounds up to 2 pi and the difference to pi, outside the half-open interval; that one
    rounded case is mapped to -pi, the same angle. NaN and +-inf give NaN.

    Evaluation: ``(angle + pi) mod 2 pi - pi`` with Python's floor modulo. For angle + pi in
    [-2 pi, 4 pi) (every angle the simulators wrap: a heading, or a difference of two wrapped
    angles) the modulo is done by one compare and at most one add, bit-identical to the float
    modulo: fmod is exact there (x, or x - 2 pi exactly by Sterbenz's lemma), and Python's
    sign fix is the same rounded x + 2 pi. Other angles take the float modulo itself.
    """
    x = angle + math.pi
    if 0.0 <= x < _TWO_PI:
        m = x + 0.0                      # + 0.0: the modulo's zero is +0
    elif _TWO_PI <= x < 2.0 * _TWO_PI:
        m = x - _TWO_PI
    elif -_TWO_PI <= x < 0.0:
        m = x + _TWO_PI
    else:
        m = x % _TWO_PI
    wrapped = m - math.pi
    if wrapped >= math.pi:
        return -math.pi
    return wrapped


@nb.njit(cache=True)
def saturate(value, limit):
    """Clamp ``value`` to [-limit, limit]; ``limit`` >= 0 (same unit as value)."""
    if value > limit:
        return limit
    if value < -limit:
        return -limit
    return value


@nb.njit(cache=True)
def sat(value):
    """Unit saturation sat(x) of eqs. (4.14) and (6.38): clamp to [-1, 1]."""
    return saturate(value, 1.0)


@nb.njit(cache=True)
def sign(value):
    """sgn(x) with sgn(0) = 0, as in eqs. (3.8), (4.4), (6.16), (6.36)."""
    if value > 0.0:
        return 1.0
    if value < 0.0:
        return -1.0
    return 0.0


wrap_to_pi_u = ufunc_twin(wrap_to_pi, _F8)
saturate_u = ufunc_twin(saturate, _F8_2)
