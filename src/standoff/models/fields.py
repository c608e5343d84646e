"""Scalar fields of a (moving) source, thesis chapter 6: value, gradient and Hessian in closed form.

A field is described by a kind id (int) and a float64 parameter vector, so that one compiled
kernel can evaluate any of them. Every function takes ``(dx, dy)`` = UAV position minus source
position [m] (the source moves; the field is rigidly attached to it, Assumption 6.2).

Kinds and parameter layout (``params`` of length ``FIELD_N_PARAMS``; named indices below):

=====================  ======================================================  ==================
kind                   value f(dx, dy)                                          params
=====================  ======================================================  ==================
``FIELD_TANH`` (0)     f_max [1 - tanh(alpha r^beta)], r = ||(dx, dy)||,        [f_max, alpha,
                       Remark 6.1 and §6.4                                       beta, -]
``FIELD_GAUSSIAN`` (1) f_max exp(-r^2 / (2 sigma^2)), an isotropic plume         [f_max, sigma, -, -]
``FIELD_QUADRATIC``    f_max + (1/2) d^T H d, d = (dx, dy), H constant           [f_max, h_xx,
(2)                    (H symmetric; negative definite for Assumption 6.3)        h_xy, h_yy]
=====================  ======================================================  ==================

Units: ``f_max`` in field units [fu] (the thesis leaves them unnamed), ``alpha`` in
[m^-beta], ``sigma`` in [m], H in [fu/m^2]; gradients in [fu/m], Hessians in [fu/m^2].

An unknown kind yields NaN (kernels cannot raise inside the parallel simulator; the Python
entry points validate the kind first, see ``field_kind_id``).

Behaviour at the source (r = 0) of the tanh field, whose radial profile is
g(r) = f_max [1 - tanh(alpha r^beta)]: g'(r) = -f_max alpha beta r^(beta-1) sech^2(s) and
g''(r) = -f_max alpha beta sech^2(s) [(beta-1) r^(beta-2) - 2 alpha beta r^(2beta-2) tanh(s)],
s = alpha r^beta. The gradient is g'(r) d/r and the Hessian
H = g''(r) d d^T / r^2 + (g'(r)/r) (I - d d^T / r^2).

* beta < 1: ||grad|| ~ r^(beta-1) -> infinity (a cusp); beta = 1: ||grad|| -> f_max alpha but
  its direction is undefined (a cone); beta > 1: grad -> 0. For r < ``SOURCE_RADIUS`` we return
  grad = 0: exact for beta > 1 and, for beta <= 1, a supergradient of the concave peak (the
  source is the maximum, Assumption 6.1). Finite always.
* beta < 2: the Hessian diverges like r^(beta-2). For r < ``SOURCE_RADIUS`` we return the
  isotropic H = h0 I with h0 = (g''(rho) + g'(rho)/rho) / 2 evaluated at rho = SOURCE_RADIUS:
  finite (large and negative for beta < 2), equal to the exact limit -2 f_max alpha for
  beta = 2 and tending to 0 for beta > 2. For r >= SOURCE_RADIUS the closed form is used; it
  is finite there since r^(beta-2) <= SOURCE_RADIUS^(beta-2).

Note (Assumption 6.3): for beta = 1 the radial eigenvalue g''(r) = 2 f_max alpha^2 sech^2 tanh
is *positive* for every r > 0, so the §6.4 field never has a negative-definite Hessian
away from the source; see ``field_hessian_eigenvalues``.

sech^2(s) and 1 - tanh(s) are computed from e^(-2s) (s >= 0), which is accurate for large s and
never overflows.
"""

import math

import numba as nb
import numpy as np

from ..numerics import R_EPSILON, ufunc_twin

#: Field kind ids (the ``kind`` argument of every kernel).
FIELD_TANH = 0
FIELD_GAUSSIAN = 1
FIELD_QUADRATIC = 2
FIELD_KINDS = {"tanh": FIELD_TANH, "gaussian": FIELD_GAUSSIAN, "quadratic": FIELD_QUADRATIC}

#: Length of the parameter vector of every kind.
FIELD_N_PARAMS = 4
#: Parameter indices (shared index 0 is the peak value f_max [fu]).
PARAM_F_MAX = 0
PARAM_TANH_ALPHA = 1  # alpha [m^-beta]
PARAM_TANH_BETA = 2  # beta [-]
PARAM_GAUSSIAN_SIGMA = 1  # sigma [m]
PARAM_QUADRATIC_HXX = 1  # H_xx [fu/m^2]
PARAM_QUADRATIC_HXY = 2  # H_xy [fu/m^2]
PARAM_QUADRATIC_HYY = 3  # H_yy [fu/m^2]

#: Below this distance [m] from the source the tanh field uses its documented limits.
SOURCE_RADIUS = R_EPSILON

_F8_5 = "float64(float64,float64,float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"
_F8_6 = "float64(float64,float64,float64,float64,float64,float64)"


# --------------------------------------------------------------------------- parameter vectors
def tanh_field_params(f_max, alpha, beta):
    """Parameter vector of the §6.4 field f_max [1 - tanh(alpha r^beta)] (Remark 6.1)."""
    if not (f_max > 0 and alpha > 0 and beta > 0):
        raise ValueError(f"tanh field needs f_max, alpha, beta > 0, got {f_max}, {alpha}, {beta}")
    return np.array([f_max, alpha, beta, 0.0])


def gaussian_field_params(f_max, sigma):
    """Parameter vector of the Gaussian plume f_max exp(-r^2 / (2 sigma^2)), sigma [m]."""
    if not (f_max > 0 and sigma > 0):
        raise ValueError(f"gaussian field needs f_max, sigma > 0, got {f_max}, {sigma}")
    return np.array([f_max, sigma, 0.0, 0.0])


def quadratic_field_params(f_max, hxx, hxy, hyy):
    """Parameter vector of f_max + d^T H d / 2 with constant symmetric H [fu/m^2]."""
    return np.array([f_max, hxx, hxy, hyy], dtype=float)


def field_kind_id(kind):
    """Kind id of a field name ("tanh", "gaussian", "quadratic"); ValueError if unknown."""
    if kind not in FIELD_KINDS:
        raise ValueError(f"unknown field kind {kind!r}; expected one of {sorted(FIELD_KINDS)}")
    return FIELD_KINDS[kind]


# --------------------------------------------------------------------------- tanh field (§6.4)
@nb.njit(cache=True, error_model="numpy")
def _sech2_and_one_minus_tanh(s):
    """(sech^2 s, 1 - tanh s) for s >= 0, from e = e^(-2s): 4e/(1+e)^2 and 2e/(1+e)."""
    e = math.exp(-2.0 * s)
    return 4.0 * e / ((1.0 + e) * (1.0 + e)), 2.0 * e / (1.0 + e)


@nb.njit(cache=True, error_model="numpy")
def _power(r, beta):
    """r^beta, without libm's pow for the exponents 1 and 0 (the §6.4 field's beta = 1 and its
    beta - 1), at a small part of its cost: 1 is what pow returns for the exponent 0 (C99
    F.9.4.4), and r for the exponent 1 is glibc's result (tests/models/test_fields.py checks
    it, powers of two included, and the field's bits against pow)."""
    if beta == 1.0:
        return r
    if beta == 0.0:
        return 1.0
    return r ** beta


@nb.njit(cache=True, error_model="numpy")
def _tanh_radial_slope(f_max, alpha, beta, r):
    """(g'(r), s, sech^2 s) of the tanh profile at r > 0, s = alpha r^beta [fu/m, -, -]."""
    s = alpha * _power(r, beta)
    sech2, _ = _sech2_and_one_minus_tanh(s)
    return -f_max * alpha * beta * _power(r, beta - 1.0) * sech2, s, sech2


@nb.njit(cache=True, error_model="numpy")
def _tanh_radial_derivatives(f_max, alpha, beta, r):
    """(g'(r), g''(r)) of the tanh profile at r > 0 [fu/m], [fu/m^2]."""
    g1, s, sech2 = _tanh_radial_slope(f_max, alpha, beta, r)
    th = math.tanh(s)
    g2 = -f_max * alpha * beta * sech2 * ((beta - 1.0) * _power(r, beta - 2.0)
                                          - 2.0 * alpha * beta * _power(r, 2.0 * beta - 2.0) * th)
    return g1, g2


@nb.njit(cache=True, error_model="numpy")
def tanh_field_value(f_max, alpha, beta, dx, dy):
    """f = f_max [1 - tanh(alpha ||r - r_s||^beta)], Remark 6.1 / §6.4 [fu]; f(0) = f_max."""
    s = alpha * _power(math.hypot(dx, dy), beta)
    _, omt = _sech2_and_one_minus_tanh(s)
    return f_max * omt


@nb.njit(cache=True, error_model="numpy")
def tanh_field_gradient(f_max, alpha, beta, dx, dy):
    """Gradient (g'(r)/r) (dx, dy) of the §6.4 field [fu/m]; (0, 0) for r < SOURCE_RADIUS."""
    r = math.hypot(dx, dy)
    if r < SOURCE_RADIUS:
        return 0.0, 0.0
    c = _tanh_radial_slope(f_max, alpha, beta, r)[0] / r
    return c * dx, c * dy


@nb.njit(cache=True, error_model="numpy")
def tanh_field_hessian(f_max, alpha, beta, dx, dy):
    """Hessian (h_xx, h_xy, h_yy) of the §6.4 field [fu/m^2]; isotropic limit near the source.

    H = g'' e e^T + (g'/r)(I - e e^T), e = (dx, dy)/r; for r < SOURCE_RADIUS, h0 I with
    h0 = (g''(rho) + g'(rho)/rho)/2 at rho = SOURCE_RADIUS (module docstring).
    """
    r = math.hypot(dx, dy)
    if r < SOURCE_RADIUS:
        g1, g2 = _tanh_radial_derivatives(f_max, alpha, beta, SOURCE_RADIUS)
        h0 = 0.5 * (g2 + g1 / SOURCE_RADIUS)
        return h0, 0.0, h0
    g1, g2 = _tanh_radial_derivatives(f_max, alpha, beta, r)
    ex = dx / r
    ey = dy / r
    t = g1 / r
    return (g2 * ex * ex + t * (1.0 - ex * ex),
            (g2 - t) * ex * ey,
            g2 * ey * ey + t * (1.0 - ey * ey))


# --------------------------------------------------------------------------- Gaussian plume
@nb.njit(cache=True, error_model="numpy")
def gaussian_field_value(f_max, sigma, dx, dy):
    """f = f_max exp(-(dx^2 + dy^2) / (2 sigma^2)) [fu]; smooth everywhere."""
    return f_max * math.exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma))


@nb.njit(cache=True, error_model="numpy")
def gaussian_field_gradient(f_max, sigma, dx, dy):
    """grad f = -f (dx, dy) / sigma^2 [fu/m]; zero at the source."""
    c = -gaussian_field_value(f_max, sigma, dx, dy) / (sigma * sigma)
    return c * dx, c * dy


@nb.njit(cache=True, error_model="numpy")
def gaussian_field_hessian(f_max, sigma, dx, dy):
    """H = f (d d^T / sigma^4 - I / sigma^2) [fu/m^2]; -f_max/sigma^2 I at the source."""
    f = gaussian_field_value(f_max, sigma, dx, dy)
    s2 = sigma * sigma
    s4 = s2 * s2
    return f * (dx * dx / s4 - 1.0 / s2), f * dx * dy / s4, f * (dy * dy / s4 - 1.0 / s2)


# --------------------------------------------------------------------------- quadratic field
@nb.njit(cache=True, error_model="numpy")
def quadratic_field_value(f_max, hxx, hxy, hyy, dx, dy):
    """f = f_max + (h_xx dx^2 + 2 h_xy dx dy + h_yy dy^2)/2 [fu]."""
    return f_max + 0.5 * (hxx * dx * dx + 2.0 * hxy * dx * dy + hyy * dy * dy)


# --------------------------------------------------------------------------- dispatch by kind
@nb.njit(cache=True, error_model="numpy", _nrt=False)
def field_value(kind, params, dx, dy):
    """Field value f at offset (dx, dy) [m] from the source [fu]; NaN for an unknown kind."""
    if kind == FIELD_TANH:
        return tanh_field_value(params[PARAM_F_MAX], params[PARAM_TANH_ALPHA],
                                params[PARAM_TANH_BETA], dx, dy)
    if kind == FIELD_GAUSSIAN:
        return gaussian_field_value(params[PARAM_F_MAX], params[PARAM_GAUSSIAN_SIGMA], dx, dy)
    if kind == FIELD_QUADRATIC:
        return quadratic_field_value(params[PARAM_F_MAX], params[PARAM_QUADRATIC_HXX],
                                     params[PARAM_QUADRATIC_HXY], params[PARAM_QUADRATIC_HYY],
                                     dx, dy)
    return math.nan


@nb.njit(cache=True, error_model="numpy", _nrt=False)
def field_gradient(kind, params, dx, dy):
    """Gradient (g_x, g_y) = grad f at offset (dx, dy) [fu/m]; NaN for an unknown kind."""
    if kind == FIELD_TANH:
        return tanh_field_gradient(params[PARAM_F_MAX], params[PARAM_TANH_ALPHA],
                                   params[PARAM_TANH_BETA], dx, dy)
    if kind == FIELD_GAUSSIAN:
        return gaussian_field_gradient(params[PARAM_F_MAX], params[PARAM_GAUSSIAN_SIGMA], dx, dy)
    if kind == FIELD_QUADRATIC:
        hxx = params[PARAM_QUADRATIC_HXX]
        hxy = params[PARAM_QUADRATIC_HXY]
        hyy = params[PARAM_QUADRATIC_HYY]
        return hxx * dx + hxy * dy, hxy * dx + hyy * dy
    return math.nan, math.nan


@nb.njit(cache=True, error_model="numpy")
def field_hessian(kind, params, dx, dy):
    """Hessian (h_xx, h_xy, h_yy) at offset (dx, dy) [fu/m^2]; NaN for an unknown kind."""
    if kind == FIELD_TANH:
        return tanh_field_hessian(params[PARAM_F_MAX], params[PARAM_TANH_ALPHA],
                                  params[PARAM_TANH_BETA], dx, dy)
    if kind == FIELD_GAUSSIAN:
        return gaussian_field_hessian(params[PARAM_F_MAX], params[PARAM_GAUSSIAN_SIGMA], dx, dy)
    if kind == FIELD_QUADRATIC:
        return (params[PARAM_QUADRATIC_HXX], params[PARAM_QUADRATIC_HXY],
                params[PARAM_QUADRATIC_HYY])
    return math.nan, math.nan, math.nan


@nb.njit(cache=True, error_model="numpy")
def symmetric_eigenvalues(hxx, hxy, hyy):
    """Eigenvalues (lambda_min, lambda_max) of the symmetric 2x2 matrix [[hxx, hxy], [hxy, hyy]]."""
    m = 0.5 * (hxx + hyy)
    d = math.hypot(0.5 * (hxx - hyy), hxy)
    return m - d, m + d


@nb.njit(cache=True, error_model="numpy")
def field_hessian_eigenvalues(kind, params, dx, dy):
    """Eigenvalues (lambda_min, lambda_max) of the Hessian: Assumption 6.3 asks
    -delta_1 <= lambda_min <= lambda_max <= -delta_2 < 0 [fu/m^2]."""
    hxx, hxy, hyy = field_hessian(kind, params, dx, dy)
    return symmetric_eigenvalues(hxx, hxy, hyy)


tanh_field_value_u = ufunc_twin(tanh_field_value, _F8_5)
gaussian_field_value_u = ufunc_twin(gaussian_field_value, _F8_4)
quadratic_field_value_u = ufunc_twin(quadratic_field_value, _F8_6)
