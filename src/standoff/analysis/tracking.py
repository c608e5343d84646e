"""Analysis functions of thesis chapter 3: feasibility (3.7), Lemmas 3.1-3.4.

Plain NumPy (broadcasting); these are bounds to check trajectories against, not laws
on the hot path.
"""

import math

import numpy as np


def relative_speed_ratio_bound(airspeed, target_speed):
    """Lemma 3.1: v_r / lambda_u(psi) <= (v0 + T_v)^2 / v0 for every heading [m/s]."""
    return (airspeed + target_speed) ** 2 / airspeed


def required_heading_rate(airspeed, target_speed, standoff_radius):
    """Right-hand side of the feasibility condition (3.7): 4 (v0 + T_v)^2 / (v0 r_d) [rad/s]."""
    return 4.0 * relative_speed_ratio_bound(airspeed, target_speed) / standoff_radius


def feasibility_margin(max_heading_rate, airspeed, target_speed, standoff_radius):
    """w_max - 4 (v0 + T_v)^2 / (v0 r_d) [rad/s]; condition (3.7) holds iff >= 0."""
    return max_heading_rate - required_heading_rate(airspeed, target_speed, standoff_radius)


def feasibility_warnings(max_heading_rate, airspeed, target_speed, standoff_radius):
    """Messages naming each violated assumption of chapter 3 (empty list: all hold)."""
    out = []
    if target_speed >= airspeed:
        out.append(f"|T| = {target_speed:.4g} m/s >= v0 = {airspeed:.4g} m/s: the moving-target "
                   "velocity must be slower than the airspeed (§2.2, Lemma 3.1)")
    need = required_heading_rate(airspeed, target_speed, standoff_radius)
    if max_heading_rate < need:
        out.append(f"feasibility condition (3.7) fails: w_max = {max_heading_rate:.4g} rad/s < "
                   f"4(v0+|T|)^2/(v0 r_d) = {need:.4g} rad/s; convergence is not guaranteed")
    return out


def course_error_decay_rate(gain, airspeed, target_speed, standoff_radius):
    """k2 of Lemma 3.3 [1/s]: the largest admissible k2 = min(k/2, k1).

    k1 = min over the motion of v_r / r_d (Lemma 3.2) = (v0 - T_v) / r_d, since
    v_r >= v0 - T_v for every heading. Broadcasts.
    """
    return np.minimum(0.5 * gain, (airspeed - target_speed) / standoff_radius)


def course_error_envelope(chi_e0, t, decay_rate):
    """Lemma 3.3 envelope (3.19): |tan(chi_e/2)| <= |tan(chi_e0/2)| exp(-k2 t), as |chi_e| [rad].

    Returns 2 arctan(|tan(chi_e0 / 2)| exp(-k2 t)), the largest |chi_e| the lemma allows.
    """
    return 2.0 * np.arctan(np.abs(np.tan(0.5 * np.asarray(chi_e0))) * np.exp(-decay_rate * np.asarray(t)))


def distance_upper_bound(r0, chi_e0, airspeed, target_speed, standoff_radius, decay_rate):
    """r_sup of Lemma 3.4, eq. (3.22) [m].

    r_sup = r0 + (v0 + T_v)/k2 * ln| tan(chi_e0/2) / tan(phi0/2 - pi/4) |, with
    phi0 = 2 arctan(r0 / r_d), the guidance angle of (3.1) at r0. The thesis prints
    phi0 = arctan(r0 / r_d) after (3.20); the proof (r decreases once |chi_e| < phi - pi/2)
    needs the guidance's phi, see docs/notes.md. A negative logarithm (the error is
    already small enough) gives t1 + t2 = 0, i.e. r_sup = r0. The lemma assumes r0 > r_d and
    chi_e0 in (-pi, pi); outside that domain a ValueError names the violated assumption.
    """
    if not r0 > standoff_radius:
        raise ValueError(f"Lemma 3.4 assumes r0 > r_d; got r0 = {r0} m, r_d = {standoff_radius} m")
    if not abs(chi_e0) < math.pi:
        raise ValueError(f"Lemma 3.4 assumes chi_e0 in (-pi, pi); got {chi_e0} rad")
    if not decay_rate > 0.0:
        raise ValueError(f"Lemma 3.4 needs k2 > 0 (Lemma 3.3; k2 = 0 when |T| = v0); got {decay_rate} 1/s")
    phi0 = 2.0 * math.atan(r0 / standoff_radius)
    num = abs(math.tan(0.5 * chi_e0))
    den = abs(math.tan(0.5 * phi0 - 0.25 * math.pi))
    log_term = math.log(num / den) if num > 0.0 else 0.0
    return r0 + (airspeed + target_speed) / decay_rate * max(log_term, 0.0)


#: Course errors at or below this are round-off [rad] (~1e-14 once converged): left out of the
#: measured ratios, where exp(k2 t) would amplify them, and as chi_e0 they leave the ratio
#: undefined (its denominator would be round-off: one ulp more in a libm call moves it O(1)).
COURSE_ERROR_FLOOR = 1e-9
#: |tan(chi_e / 2)| at |chi_e| = COURSE_ERROR_FLOOR.
HALF_TAN_FLOOR = math.tan(0.5 * COURSE_ERROR_FLOOR)
#: Fraction of its initial value the Lemma 3.3 bound has fallen to when the "much faster" figure
#: is measured (t = ln(1 / BOUND_FRACTION) / k2).
BOUND_FRACTION = 0.1


def course_error_decay_ratio(t, chi_e, decay_rate):
    """Measured Lemma 3.3 ratio, (3.19): max over samples of |tan(chi_e/2)| e^(k2 t) / |tan(chi_e0/2)|.

    t (T,) sample times [s] with t[0] = 0; chi_e (T, ...) recorded course errors [rad], chi_e0 =
    chi_e[0]; decay_rate k2 [1/s] (scalar or broadcasting with chi_e[0]). (3.19) holds on the
    samples iff the ratio is <= 1 (it is 1 at t = 0); samples with |chi_e| <= COURSE_ERROR_FLOOR
    are left out. Returns (...) [-]; NaN where |chi_e0| <= COURSE_ERROR_FLOOR (undefined).
    """
    t = np.asarray(t, dtype=float)
    tan_half = np.abs(np.tan(0.5 * np.asarray(chi_e, dtype=float)))
    growth = np.exp(np.multiply.outer(t, np.asarray(decay_rate, dtype=float)))
    scaled = np.where(tan_half > HALF_TAN_FLOOR, tan_half * growth, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(tan_half[0] > HALF_TAN_FLOOR, scaled.max(axis=0) / tan_half[0], np.nan)


def course_error_ratio_at_bound_fraction(t, chi_e, decay_rate):
    """"Much faster than the bound" (§3.4.1 on Lemma 3.3) as a figure [-]: the measured
    |tan(chi_e/2)| divided by the bound (3.19), |tan(chi_e0/2)| e^(-k2 t), at the time
    t_b = ln(1 / BOUND_FRACTION) / k2 when the bound has fallen to 10 % of its initial value.

    Shapes as ``course_error_decay_ratio``; |tan(chi_e/2)| is interpolated linearly between
    samples. 1: the error decays exactly at the bound's rate; < 1: faster. NaN where t_b is
    beyond the last sample or |chi_e0| <= COURSE_ERROR_FLOOR.
    """
    t = np.asarray(t, dtype=float)
    tan_half = np.abs(np.tan(0.5 * np.asarray(chi_e, dtype=float)))
    t_b = np.broadcast_to(math.log(1.0 / BOUND_FRACTION) / np.asarray(decay_rate, dtype=float),
                          tan_half.shape[1:])
    k = np.clip(np.searchsorted(t, t_b), 1, t.size - 1)
    w = (t_b - t[k - 1]) / (t[k] - t[k - 1])
    flat = tan_half.reshape(t.size, -1)
    cols = np.arange(flat.shape[1])
    kf, wf = k.reshape(-1), w.reshape(-1)
    at = ((1.0 - wf) * flat[kf - 1, cols] + wf * flat[kf, cols]).reshape(t_b.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = at / (BOUND_FRACTION * tan_half[0])
    return np.where((t_b <= t[-1]) & (tan_half[0] > HALF_TAN_FLOOR), ratio, np.nan)
