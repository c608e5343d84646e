"""Bang-bang heading-rate controller (4.4) and its smoothed form (4.14), thesis chapter 4.

Symbols (thesis -> code): gamma -> ``threat_angle`` [rad], r -> ``distance`` [m],
psi -> ``heading`` [rad], psi_d -> ``desired_heading`` [rad] (guidance law (4.2),
``guidance.adversarial.adversarial_desired_heading``), psi_e -> ``heading_error`` [rad],
v0 -> ``airspeed`` [m/s], r_d -> ``standoff_radius`` [m], r_t -> ``threat_radius`` [m],
w_max -> ``max_heading_rate`` [rad/s], epsilon -> ``boundary_layer`` [rad].

How "psi_d - psi" is measured. (4.4) and (4.14) print the raw difference psi_d - psi. Both
angles live in [-pi, pi), so the raw difference can be off by 2 pi (psi = 3.0, psi_d = -3.0:
raw -6.0 says "turn right" the long way round, the short way is left). Here it is read as
the wrapped heading error of (4.6):

    psi_d - psi  :=  -psi_e,    psi_e = <psi - psi_d> in [-pi, pi)     (4.6)

so sgn(psi_d - psi) = -sgn(psi_e): psi_e in (0, pi) -> u = -w_max, psi_e in [-pi, 0) ->
u = +w_max, which is the case split of Lemma 4.1, (4.7)-(4.8). This equals the sign of
<psi_d - psi> except at an error of exactly pi, where psi_e = -pi and the UAV turns left.

Every law is a Numba scalar kernel with a broadcasting ufunc twin ``*_u``.
"""

import math

import numba as nb

from ..guidance.adversarial import threat_angle
from ..guidance.standoff import desired_course
from ..numerics import EPSILON, sat, sign, ufunc_twin, wrap_to_pi
from .law import HeadingLaw, LawParams, NoParams, PositiveReal

_F8_2 = "float64(float64,float64)"
_F8_3 = "float64(float64,float64,float64)"
_F8_6 = "float64(float64,float64,float64,float64,float64,float64)"
_F8_9 = "float64(" + ",".join(["float64"] * 9) + ")"


@nb.njit(cache=True, error_model="numpy")
def heading_error(heading, desired_heading):
    """Heading error (4.6): psi_e = <psi - psi_d> in [-pi, pi) [rad].

    ``wrap_to_pi`` can round an argument one ulp below -pi (mod 2 pi) to +pi; that value is
    mapped to -pi so the result is always in [-pi, pi) as (4.6) states.
    """
    psi_e = wrap_to_pi(heading - desired_heading)
    if psi_e >= math.pi:
        psi_e = -math.pi
    return psi_e


@nb.njit(cache=True, error_model="numpy")
def tracking_feedforward_rate(distance, airspeed, standoff_radius):
    """Heading rate that keeps psi = psi_d under (4.2): 4 v0 r_d^3 / (r_d^2 + r^2)^2 [rad/s].

    The feed-forward term of (4.14) (times w_max there) and the desired rate (3.11) with
    v_r = v0 (stationary target). It is 4 v0 / r_d at r = 0, v0 / r_d on the orbit r = r_d
    and -> 0 far away; it never exceeds w_max when w_max >= 4 v0 / r_d (§4.3.2).
    ``distance`` r >= 0 [m], ``airspeed`` v0 [m/s], ``standoff_radius`` r_d > 0 [m].
    """
    rd2 = standoff_radius * standoff_radius
    q = rd2 + distance * distance
    return 4.0 * airspeed * rd2 * standoff_radius / (q * q)


@nb.njit(cache=True, error_model="numpy")
def _away_from_threat(threat_angle_):
    """True in the first case of (4.4)/(4.14), -pi <= gamma < 0 (gamma = pi counts as -pi)."""
    return threat_angle_ < 0.0 or threat_angle_ >= math.pi


@nb.njit(cache=True, error_model="numpy")
def bang_bang_heading_rate(threat_angle_, distance, heading, desired_heading, threat_radius,
                           max_heading_rate):
    """Bang-bang heading-rate controller, eq. (4.4) [rad/s]:

        u =  w_max                    if -pi <= gamma < 0
             sgn(psi_d - psi) w_max   if 0 <= gamma < pi and r >= r_t
             -w_max                   if 0 <= gamma < pi and r < r_t

    gamma < 0 (target on the right): turn left, away from it; inside the threat zone with the
    target on the left: turn right, away from it; otherwise steer at full rate toward psi_d.
    psi_d - psi is the wrapped -psi_e of (4.6) (module docstring); sgn(0) = 0, so u = 0 when
    the heading is exactly on psi_d. ``threat_angle_`` gamma in [-pi, pi]; gamma = pi (not in
    the thesis's [-pi, pi)) is the same direction as -pi and is treated as -pi.
    r = r_t exactly is in the second case. ``distance`` r [m], angles [rad],
    ``threat_radius`` r_t [m], ``max_heading_rate`` w_max [rad/s].

    Note for integrators: inside the zone (4.4) switches sign where gamma crosses +-pi (the
    heading points straight away from the target); there it slides, with equivalent control
    u = 0, along the radial line out of the zone, and a sampled loop chatters +-w_max there.
    """
    w_max = max_heading_rate
    if _away_from_threat(threat_angle_):
        return w_max
    if distance >= threat_radius:
        return -sign(heading_error(heading, desired_heading)) * w_max
    return -w_max


@nb.njit(cache=True, error_model="numpy")
def smoothed_heading_rate(threat_angle_, distance, heading, desired_heading, airspeed,
                          standoff_radius, threat_radius, max_heading_rate, boundary_layer):
    """Boundary-layer approximation of (4.4) used in the simulations, eq. (4.14) [rad/s]:

        u =  w_max                if -pi <= gamma < 0
             w_max sat(g(psi, r)) if 0 <= gamma < pi and r >= r_t
             -w_max               if 0 <= gamma < pi and r < r_t

        g(psi, r) = sat((psi_d - psi) / eps) (1 + f) + f,   f = 4 v0 r_d^3 / ((r_d^2 + r^2)^2 w_max)

    with the outer sat applied to g and the inner sat to the scaled heading error; g is
    evaluated as sat(.) + f (sat(.) + 1), the same expression arranged so that g = -1 exactly
    when the inner sat is -1 (the printed order rounds -1 - f + f to -1 + 1 ulp).
    For |psi_e| >= eps the inner sat is +-1 and g = 1 + 2f >= 1 or g = -1: u equals (4.4).
    With zero heading error g = f and u = w_max sat(f) = 4 v0 r_d^3 / (r_d^2 + r^2)^2, the
    tracking rate (§4.4), whenever f <= 1 (always when w_max >= 4 v0 / r_d).
    psi_d - psi is the wrapped -psi_e of (4.6) (module docstring); gamma = pi is treated as
    -pi, as in ``bang_bang_heading_rate``. ``boundary_layer`` eps [rad] is floored at EPSILON
    (eps -> 0 recovers (4.4) except at exactly zero error, where u is the feed-forward rate);
    w_max is floored at EPSILON inside f. Units: r, r_d, r_t [m], v0 [m/s], w_max [rad/s].
    """
    w_max = max_heading_rate
    if _away_from_threat(threat_angle_):
        return w_max
    if distance < threat_radius:
        return -w_max
    f = tracking_feedforward_rate(distance, airspeed, standoff_radius) / max(w_max, EPSILON)
    e = -heading_error(heading, desired_heading) / max(boundary_layer, EPSILON)
    s_e = sat(e)
    g = s_e + f * (s_e + 1.0)      # = sat(e) (1 + f) + f, exactly -1 when sat(e) = -1
    return w_max * sat(g)


heading_error_u = ufunc_twin(heading_error, _F8_2)
tracking_feedforward_rate_u = ufunc_twin(tracking_feedforward_rate, _F8_3)
bang_bang_heading_rate_u = ufunc_twin(bang_bang_heading_rate, _F8_6)
smoothed_heading_rate_u = ufunc_twin(smoothed_heading_rate, _F8_9)


@nb.njit(cache=True, error_model="numpy")
def _zone_geometry(obs):
    """(gamma, r, psi, psi_d) of (4.4)/(4.14) from an ``Observation``: the threat angle of Fig. 4.1,
    the distance, the wrapped heading and psi_d of (4.2) [rad, m, rad, rad]."""
    psi = wrap_to_pi(obs.heading)
    return (threat_angle(obs.x_r, obs.y_r, psi), math.hypot(obs.x_r, obs.y_r), psi,
            desired_course(obs.x_r, obs.y_r, psi, obs.standoff_radius))


@nb.njit(cache=True, error_model="numpy")
def bang_bang_command(obs, prm):
    """(4.4) on an ``Observation`` [rad/s]; no parameters (r_t and w_max are the observation's)."""
    gamma, r, psi, psi_d = _zone_geometry(obs)
    return bang_bang_heading_rate(gamma, r, psi, psi_d, obs.threat_radius, obs.max_heading_rate)


class SmoothedParams(LawParams):
    """[control.laws.smoothed] of (4.14)."""

    boundary_layer: PositiveReal = 0.1      # epsilon [rad]


@nb.njit(cache=True, error_model="numpy")
def smoothed_command(obs, prm):
    """(4.14) on an ``Observation`` [rad/s]; ``prm`` = (epsilon,)."""
    gamma, r, psi, psi_d = _zone_geometry(obs)
    return smoothed_heading_rate(gamma, r, psi, psi_d, obs.airspeed, obs.standoff_radius,
                                 obs.threat_radius, obs.max_heading_rate, prm[0])


BANG_BANG = HeadingLaw(name="bang_bang", command=bang_bang_command, params=NoParams,
                       equation="(4.4)", orbit=False,
                       description="the thesis's minimum-exposure bang-bang law (ch. 4)")
SMOOTHED = HeadingLaw(name="smoothed", command=smoothed_command, params=SmoothedParams,
                      equation="(4.14)",
                      description="the thesis's boundary-layer form of (4.4) (ch. 4)")
