"""Temporal phase of cooperative standoff tracking, thesis §5.2.1-§5.2.2, eqs. (5.3)-(5.6).

Symbols (thesis -> code): chi_d -> ``desired_course`` [rad], v -> ``airspeed`` [m/s],
(T_x, T_y) -> ``tx``, ``ty`` (moving-target velocity, §2.2) [m/s], psi_d -> desired heading
[rad], theta -> ``clock_angle`` [rad], r_d -> ``standoff_radius`` [m], v_rd -> orbit relative
speed [m/s], T_tau -> ``orbit_period`` [s], tau -> temporal phase [rad],
tau_d -> ``desired_separation`` [rad], Delta tau -> ``separation_error`` [rad].

On the desired orbit (r = r_d) the guidance law (3.1) gives phi = 2 arctan(1) = pi/2, so
the desired relative course is chi_d = theta + pi/2 (counter-clockwise circulation,
theta' = v_r / r_d > 0 by (5.2)). The temporal phase (5.4) is the time a UAV flying at
the nominal airspeed v0 on that orbit needs from clock angle 0 to theta, normalised by
the orbit period T_tau to 2 pi and shifted by -pi.

Hot-path kernels (``orbit_desired_heading``, ``orbit_relative_speed``, ``temporal_phase``,
``separation_error``) are Numba scalar functions; ``*_u`` are their broadcasting twins built
from the same kernels. ``orbit_period`` and ``temporal_phase_table`` are plain Python, called
once per scenario; the table they build is what ``temporal_phase`` reads.
"""

import math

import numba as nb
import numpy as np

from ..models.kinematics import relative_speed
from ..numerics import gufunc_twin, ufunc_twin, wrap_near, wrap_to_pi

_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"

#: Default number of samples of the temporal-phase table (odd, so theta = 0 is a node).
#: With 4-point Lagrange interpolation (4th order: error / 16 per doubling of n) the measured
#: error against an independent quadrature is < 1e-12 rad for |T| / v0 <= 0.9 (docs/ch5.md).
DEFAULT_TABLE_SIZE = 4097
#: Gauss-Legendre nodes per table cell for the cumulative integral of (5.4).
_GAUSS_NODES = 8
#: Largest float strictly below pi: upper end of the half-open range [-pi, pi).
_PI_BELOW = math.nextafter(math.pi, 0.0)
_TWO_PI = 2.0 * math.pi


@nb.njit(cache=True, error_model="numpy")
def orbit_desired_heading(desired_course, airspeed, tx, ty):
    """Desired heading for a desired relative course, eq. (5.3) [rad].

    psi_d = arcsin((T_y cos chi_d - T_x sin chi_d) / v) + chi_d, wrapped to [-pi, pi).

    This is the unique heading (Lemma 5.1, needs v > |T|) whose relative velocity
    (v cos psi - T_x, v sin psi - T_y) of (2.5) points along chi_d: the cross-course
    component of the airspeed, v sin(psi_d - chi_d), cancels the cross-course component
    T_y cos chi_d - T_x sin chi_d of T, and the arcsin branch (|psi_d - chi_d| <= pi/2)
    makes the along-course component v cos(psi_d - chi_d) - T . e_chi positive.

    Singular points: the arcsin argument is clipped to [-1, 1] so the result is finite
    for every input; the clip only acts when |T| >= v (outside Lemma 5.1 / Assumption 5.2),
    where no heading achieves chi_d and the returned psi_d = chi_d +- pi/2 only minimises
    the cross-course mismatch. v <= 0 returns chi_d +- pi/2 (or chi_d when T = 0) likewise.
    """
    cross = ty * math.cos(desired_course) - tx * math.sin(desired_course)
    if airspeed > 0.0:
        s = cross / airspeed
    elif cross > 0.0:
        s = 1.0
    elif cross < 0.0:
        s = -1.0
    else:
        s = 0.0
    s = min(max(s, -1.0), 1.0)
    return wrap_to_pi(math.asin(s) + desired_course)


@nb.njit(cache=True, error_model="numpy")
def orbit_relative_speed(clock_angle, airspeed, tx, ty):
    """Relative speed on the desired orbit, v_rd of eq. (5.4) [m/s].

    Derivation: on the orbit r = r_d, so phi = 2 arctan(r / r_d) = pi/2 in (3.1) and the
    desired relative course is chi_d = theta + pi/2. The heading flying it is
    psi_rd = (5.3)(chi_d, v), and v_rd is the relative speed (2.6) at that heading:
    v_rd = (v^2 + T_x^2 + T_y^2 - 2 v (T_x cos psi_rd + T_y sin psi_rd))^(1/2).
    Equivalently v_rd = (v^2 - T_perp^2)^(1/2) - T_par with T_par = T . e_chi_d and
    T_perp = T_y cos chi_d - T_x sin chi_d. With ``airspeed = v0`` this is the thesis's
    v_rd; any other v gives the orbit relative speed of a UAV flying at v.

    Bounds: v - |T| <= v_rd <= v + |T|, > 0 when v > |T| (Assumption 5.2). Finite for
    every input (see ``orbit_desired_heading`` for |T| >= v).
    """
    psi = orbit_desired_heading(clock_angle + 0.5 * math.pi, airspeed, tx, ty)
    return relative_speed(airspeed, psi, tx, ty)


def _check_orbit_args(standoff_radius, airspeed, tx, ty):
    if not standoff_radius > 0.0:
        raise ValueError(f"standoff_radius must be > 0 m, got {standoff_radius!r}")
    if not math.hypot(tx, ty) < airspeed:
        raise ValueError(
            f"need airspeed > |T| (Lemma 5.1, Assumption 5.2): airspeed={airspeed!r}, "
            f"|T|={math.hypot(tx, ty)!r}; the orbit period would be infinite or undefined")


def orbit_period(standoff_radius, airspeed, tx, ty):
    """Orbit period T_tau = int_0^{2 pi} r_d / v_rd(theta) dtheta of eq. (5.4) [s].

    The time a UAV at constant airspeed v (the thesis uses v = v0) needs for one lap of the
    desired orbit (Remark 5.6): on the orbit r theta' = v_rd by (5.2), so dt = r_d dtheta / v_rd.
    Computed by adaptive Gauss-Kronrod quadrature (``scipy.integrate.quad``, rel. tol 1e-13).
    With T = 0 it is 2 pi r_d / v. Plain Python, call once per scenario.

    Raises ``ValueError`` unless r_d > 0 and v > |T| (for v -> |T|, v_rd -> 0 at the
    down-wind point and T_tau -> infinity).
    """
    from scipy import integrate     # here, not at import: scipy.integrate costs ~0.1 s to load

    r_d, v = float(standoff_radius), float(airspeed)
    _check_orbit_args(r_d, v, tx, ty)
    value, _ = integrate.quad(lambda th: r_d / orbit_relative_speed(th, v, tx, ty),
                              0.0, _TWO_PI, epsabs=0.0, epsrel=1e-13, limit=500)
    return value


def temporal_phase_table(standoff_radius, airspeed, tx, ty, n=DEFAULT_TABLE_SIZE):
    """Table of the temporal phase (5.4) on the uniform grid theta_k = -pi + 2 pi k / (n - 1).

    Returns a float64 array of shape ``(n,)`` [rad] holding the *continuous lift* of (5.4),

        lift(theta) = (2 pi / T_tau) int_0^theta r_d / v_rd dtheta' - pi,   theta in [-pi, pi],

    which equals (5.4) on [0, pi) and (5.4) - 2 pi on [-pi, 0) (because v_rd is 2 pi-periodic,
    int_0^{theta + 2 pi} = T_tau + int_0^theta). So the table is strictly increasing over the
    whole grid, lift(0) = -pi exactly (k = (n - 1) / 2) and lift(pi) = lift(-pi) + 2 pi;
    ``temporal_phase`` interpolates it and applies the two branches of (5.4).

    The cumulative integral uses 8-point Gauss-Legendre quadrature on each cell
    (error ~ h^16, i.e. rounding level), normalised by its own full-lap total so the lap is
    exactly 2 pi. r_d cancels in (5.4); it is validated only. ``airspeed`` is v0.
    ``n`` must be odd and >= 5. Plain Python, call once per scenario.
    """
    r_d, v = float(standoff_radius), float(airspeed)
    _check_orbit_args(r_d, v, tx, ty)
    n = int(n)
    if n < 5 or n % 2 == 0:
        raise ValueError(f"n must be odd and >= 5 (theta = 0 must be a node), got {n}")
    mid = (n - 1) // 2
    h = _TWO_PI / (n - 1)
    nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_NODES)
    centres = (np.arange(n - 1) - mid + 0.5) * h                      # (n-1,)
    theta = centres[:, None] + 0.5 * h * nodes[None, :]                # (n-1, 8)
    integrand = 1.0 / orbit_relative_speed_u(theta, v, float(tx), float(ty))
    cell = 0.5 * h * (integrand @ weights)                              # (n-1,)
    cumulative = np.concatenate(([0.0], np.cumsum(cell)))              # int_{-pi}^{theta_k}
    lift = _TWO_PI * (cumulative - cumulative[mid]) / cumulative[-1] - math.pi
    lift[mid] = -math.pi
    return np.ascontiguousarray(lift, dtype=np.float64)


@nb.njit(cache=True, error_model="numpy")
def temporal_phase(clock_angle, table):
    """Temporal phase tau(theta) of eq. (5.4), in [-pi, pi) [rad].

    tau(theta) = (2 pi / T_tau) int_0^{theta + 2 pi} r_d / v_rd dtheta' - pi,  theta in [-pi, 0),
    tau(theta) = (2 pi / T_tau) int_0^{theta} r_d / v_rd dtheta' - pi,           theta in [0, pi).

    ``table`` is ``temporal_phase_table(...)`` (the continuous lift on a uniform odd grid);
    this kernel does 4-point Lagrange interpolation at O(1) cost (index arithmetic, no
    search) and adds 2 pi on the theta < 0 branch. ``clock_angle`` outside [-pi, pi) is
    wrapped first (atan2 can return +pi, which (5.4) treats as -pi).

    Behaviour at the branch cut, exactly as (5.4) defines it: tau(0) = -pi and
    tau(0^-) -> pi, i.e. tau jumps by 2 pi at theta = 0 (the same point on the circle);
    tau is continuous at theta = +-pi. With T = 0, tau(theta) = theta + pi on [-pi, 0) and
    theta - pi on [0, pi): the space phase rotated by pi. Results are kept in [-pi, pi)
    (values rounding onto pi on the theta < 0 branch are returned as the float below pi).
    """
    n = table.shape[0]
    th = clock_angle
    if th < -math.pi or th >= math.pi:
        th = wrap_to_pi(th)
    mid = 0.5 * (n - 1)
    u = mid + th * ((n - 1) / (2.0 * math.pi))   # fractional grid index, theta_k = (k - mid) h
    k = int(math.floor(u))
    j = min(max(k - 1, 0), n - 4)                  # stencil j..j+3 around the cell
    x = u - j
    x1, x2, x3 = x - 1.0, x - 2.0, x - 3.0
    lift = (-table[j] * x1 * x2 * x3 / 6.0
            + table[j + 1] * x * x2 * x3 / 2.0
            - table[j + 2] * x * x1 * x3 / 2.0
            + table[j + 3] * x * x1 * x2 / 6.0)
    if th < 0.0:
        return min(lift + 2.0 * math.pi, _PI_BELOW)
    return max(lift, -math.pi)


@nb.njit(cache=True, error_model="numpy")
def separation_error(tau_ahead, tau_self, desired_separation):
    """Temporal separation error, eq. (5.6): Delta tau_i = <tau_{i-1} - tau_i - tau_d> [rad].

    tau_{i-1} is the UAV ahead (the one UAV i follows), tau_d the desired separation
    (2 pi / 3 for three UAVs in §5.3). The temporal phases live on a circle ((5.4) maps
    them to [-pi, pi) and the lap is 2 pi), so the raw difference is only defined modulo
    2 pi; it is wrapped to [-pi, pi) (the thesis's <.> of §4.2.2) by ``wrap_near``:
    ``wrap_to_pi``'s bits for phases in [-pi, pi] and |tau_d| <= 2 pi (tau_d = 2 pi / n), with
    no float modulo. The thesis relies on this although (5.6) does not print the wrap: Remark
    5.7's bound of (5.9) needs |Delta tau| <= pi, which the raw difference (up to 2 pi + tau_d)
    violates.
    The wrap is discontinuous at Delta tau = +-pi (antipodal error; both signs equally valid).
    """
    return wrap_near(tau_ahead - tau_self - desired_separation)


def _temporal_phase_gu(clock_angle, table, out):
    out[0] = temporal_phase(clock_angle, table)


orbit_desired_heading_u = ufunc_twin(orbit_desired_heading, _F8_4)
orbit_relative_speed_u = ufunc_twin(orbit_relative_speed, _F8_4)
separation_error_u = ufunc_twin(separation_error, _F8_3)
#: Broadcasting twin of ``temporal_phase``: ``temporal_phase_u(clock_angles, table)``.
temporal_phase_u = gufunc_twin(_temporal_phase_gu, "void(float64, float64[:], float64[:])",
                               "(),(n)->()")
