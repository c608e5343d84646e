"""Stability analysis of temporal separation, thesis §5.2.3, eqs. (5.10)-(5.11), Theorem 5.1.

Symbols (thesis -> code): v_i -> ``airspeed`` [m/s], v0 -> ``nominal_airspeed`` [m/s],
Delta v -> ``airspeed_margin`` [m/s], psi_di -> ``desired_heading`` [rad],
v_ri -> ``relative_speed`` [m/s], v_rdi -> ``orbit_relative_speed`` [m/s],
T_tau -> ``period`` [s], (T_x, T_y) -> ``tx``, ``ty`` [m/s], K_i -> separation gain [1/s],
A -> ``separation_matrix`` [1/s].

On the orbit (t > T_f, r_i = r_d) the errors of (5.6) obey (5.11),
(Delta tau_2, ..., Delta tau_n)' = -A (Delta tau_2, ..., Delta tau_n), with A lower
bidiagonal, diag(A) = (K_2, ..., K_n) and sub-diagonal (-K_2, ..., -K_{n-1}). Its
eigenvalues are the K_i, so the slowest separation mode decays at min_i K_i.
"""

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..guidance.temporal_phase import (orbit_desired_heading_u, orbit_period,
                                       orbit_relative_speed, orbit_relative_speed_u)
from ..numerics import EPSILON, ufunc_twin

_F8_6 = "float64(float64,float64,float64,float64,float64,float64)"
_F8_9 = "float64(" + ",".join(["float64"] * 9) + ")"


@nb.njit(cache=True, error_model="numpy")
def separation_gain(airspeed, nominal_airspeed, airspeed_margin, desired_heading,
                    relative_speed, orbit_relative_speed, period, tx, ty):
    """Separation gain K_i of eq. (5.11) [1/s]:

        K_i = 2 Delta v (v_i + v0 - 2 (T_x cos psi_di + T_y sin psi_di))
              / (T_tau v_rdi (v_ri + v_rdi)).

    Derivation (§5.2.3): on the orbit (5.10) reads Delta tau_i' = -(2 pi / T_tau)
    ((v_ri - v_rdi) / v_rdi - (v_r(i-1) - v_rd(i-1)) / v_rd(i-1)); Lemma 5.2's identity
    v_ri - v_rdi = (v_i - v0)(v_i + v0 - 2 T . e_psi) / (v_ri + v_rdi) with
    v_i - v0 = Delta v Delta tau_i / pi from (5.9) at r = r_d gives
    (2 pi / T_tau)(v_ri - v_rdi) / v_rdi = K_i Delta tau_i.

    Correction to the printed formula: (5.11) prints K_i without the factor 1 / v_rdi,
    which makes it [m/s^2] instead of [1/s]; the line above (5.11) also drops the
    division by v_rdi. It is restored here (with T = 0 and v_i = v0 this gives
    K = Delta v / (pi r_d), which direct differentiation of (5.10) confirms).

    Caveat: Lemma 5.2 compares relative speeds at one common heading psi_di; under
    Assumption 5.1 the relative *course* is held instead. At v_i = v0 the two
    linearisations differ by cos^2(psi - chi) (see ``course_held_separation_gain``).
    K_i > 0 when v_i + v0 > 2 |T| (Assumption 5.2). The denominator is floored at EPSILON.
    """
    num = 2.0 * airspeed_margin * (airspeed + nominal_airspeed
                                   - 2.0 * (tx * math.cos(desired_heading)
                                            + ty * math.sin(desired_heading)))
    den = period * orbit_relative_speed * (relative_speed + orbit_relative_speed)
    return num / max(den, EPSILON)


@nb.njit(cache=True, error_model="numpy")
def course_held_separation_gain(clock_angle, nominal_airspeed, airspeed_margin, period,
                                tx, ty):
    """Linearised separation gain at Delta tau -> 0 with the relative course held [1/s].

    Under Assumption 5.1 the relative course is chi_d = theta + pi/2 on the orbit whatever
    the airspeed, and by (5.3) the relative speed is v_r(v) = (v^2 - T_perp^2)^(1/2) - T_par
    (T_perp = T_y cos chi_d - T_x sin chi_d, T_par = T . e_chi_d). Linearising (5.10) with
    v_i - v0 = Delta v Delta tau_i / pi gives

        K_i = (2 Delta v / (T_tau v_rd)) dv_r/dv |_{v0} = (2 Delta v / (T_tau v_rd))
              v0 / (v0^2 - T_perp^2)^(1/2),

    whereas the thesis's fixed-heading gain (5.11) at v_i = v0 has the factor
    (v0 - T . e_psi_rd) / v_rd = (v0^2 - T_perp^2)^(1/2) / v0 instead. Both equal
    Delta v / (pi r_d) at T = 0. Needs v0 > |T|; the root is floored at EPSILON.
    """
    chi = clock_angle + 0.5 * math.pi
    t_perp = ty * math.cos(chi) - tx * math.sin(chi)
    root = math.sqrt(max(nominal_airspeed * nominal_airspeed - t_perp * t_perp, 0.0))
    v_rd = orbit_relative_speed(clock_angle, nominal_airspeed, tx, ty)
    return (2.0 * airspeed_margin * nominal_airspeed
            / max(period * v_rd * root, EPSILON))


def separation_matrix(airspeeds, nominal_airspeed, airspeed_margin, desired_headings,
                      relative_speeds, orbit_relative_speeds, period, tx, ty):
    """Matrix A of the separation-error dynamics (5.11) [1/s].

    Inputs ``airspeeds``, ``desired_headings``, ``relative_speeds``,
    ``orbit_relative_speeds`` have shape ``(..., n)``: one entry per UAV, UAV 1 (the
    leader, index 0) first; the leader's entries are not used (its error is zero by (5.8)).
    Returns shape ``(..., n - 1, n - 1)``: row j is the equation of Delta tau_{j+2},
    A[j, j] = K_{j+2}, A[j, j-1] = -K_{j+1}, zeros elsewhere, with K from
    ``separation_gain``. Leading batch axes broadcast.
    """
    v = np.asarray(airspeeds, dtype=np.float64)
    if v.shape[-1] < 2:
        raise ValueError("need at least two UAVs (a leader and one follower)")
    k = separation_gain_u(v[..., 1:], nominal_airspeed, airspeed_margin,
                          np.asarray(desired_headings, dtype=np.float64)[..., 1:],
                          np.asarray(relative_speeds, dtype=np.float64)[..., 1:],
                          np.asarray(orbit_relative_speeds, dtype=np.float64)[..., 1:],
                          period, tx, ty)
    m = k.shape[-1]
    a = np.zeros(k.shape + (m,))
    idx = np.arange(m)
    a[..., idx, idx] = k
    a[..., idx[1:], idx[:-1]] = -k[..., :-1]
    return a


@dataclass(frozen=True)
class SeparationRate:
    """Predicted decay rates of the temporal-separation errors on the orbit [1/s].

    All gains are evaluated at Delta tau -> 0 (v_i = v0, psi_di = psi_rd, v_ri = v_rd) as
    functions of the clock angle theta of the UAV on the orbit, theta in [0, 2 pi).

    Attributes
    ----------
    min_gain, max_gain : min / max over theta of K(theta) of (5.11) [1/s]. ``min_gain``
        bounds the slowest eigenvalue min_i K_i of A from below at every instant.
    clock_angle_mean_gain : (1 / 2 pi) int_0^{2 pi} K(theta) dtheta [1/s].
    time_mean_gain : (1 / T_tau) int_0^{2 pi} K(theta) r_d / v_rd dtheta [1/s], K averaged
        over one lap in time; exp(-time_mean_gain T_tau) is the per-lap contraction of the
        first follower's error, and every K_i has this lap average.
    course_held_time_mean_gain : as ``time_mean_gain`` for ``course_held_separation_gain``
        (the rate a simulation with the course held, Assumption 5.1, should show) [1/s].
    period : T_tau [s].
    """

    min_gain: float
    max_gain: float
    clock_angle_mean_gain: float
    time_mean_gain: float
    course_held_time_mean_gain: float
    period: float


def predicted_separation_rate(nominal_airspeed, airspeed_margin, standoff_radius, tx, ty,
                              n_samples=4096):
    """Linearised decay rate of the separation errors on the orbit, from (5.11).

    At Delta tau -> 0 every follower flies v_i = v0, so K_i = K(theta_i) with
    psi_di = psi_rd(theta_i) (5.3) and v_ri = v_rdi; the eigenvalues of A are these K_i.
    K depends on where the UAV is on the orbit, so it is sampled on a uniform periodic
    grid of ``n_samples`` clock angles over [0, 2 pi) (the periodic trapezoid rule, which
    converges spectrally for the smooth periodic K) and summarised as a ``SeparationRate``.
    Plain Python; needs v0 > |T| and r_d > 0 (raises ``ValueError`` otherwise).
    """
    v0, dv, r_d = float(nominal_airspeed), float(airspeed_margin), float(standoff_radius)
    tx, ty = float(tx), float(ty)
    period = orbit_period(r_d, v0, tx, ty)
    theta = np.arange(int(n_samples)) * (2.0 * math.pi / int(n_samples))
    psi = orbit_desired_heading_u(theta + 0.5 * math.pi, v0, tx, ty)
    v_rd = orbit_relative_speed_u(theta, v0, tx, ty)
    gain = separation_gain_u(v0, v0, dv, psi, v_rd, v_rd, period, tx, ty)
    held = course_held_separation_gain_u(theta, v0, dv, period, tx, ty)
    dt = r_d / v_rd                        # time per radian of clock angle [s/rad]
    return SeparationRate(
        min_gain=float(gain.min()), max_gain=float(gain.max()),
        clock_angle_mean_gain=float(gain.mean()),
        time_mean_gain=float(np.sum(gain * dt) / np.sum(dt)),
        course_held_time_mean_gain=float(np.sum(held * dt) / np.sum(dt)),
        period=period)


separation_gain_u = ufunc_twin(separation_gain, _F8_9)
course_held_separation_gain_u = ufunc_twin(course_held_separation_gain, _F8_6)
