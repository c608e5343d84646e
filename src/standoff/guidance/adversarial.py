"""Adversarial target tracking, thesis chapter 4: threat geometry, state sets and guidance (4.2).

Symbols (thesis -> code): v0 -> ``airspeed`` [m/s], w_max -> ``max_heading_rate`` [rad/s],
r_m = v0 / w_max -> ``min_turn_radius`` [m], r_t -> ``threat_radius`` [m],
r_s -> ``safe_radius`` [m], r_d -> ``standoff_radius`` [m], r -> ``distance`` [m],
theta -> clock angle [rad], psi -> ``heading`` [rad], gamma -> ``threat_angle`` [rad],
gamma_d -> ``critical_threat_angle`` [rad], psi_d -> desired heading [rad].

Setting (Assumptions 4.1-4.2): the adversarial target is stationary at the origin and the
airspeed is held at v0, so the relative motion is the UAV kinematics (2.1) and the guidance
law (4.2) is the guidance law (3.1) with the relative course chi replaced by the heading psi.

The state sets of Definition 4.2 / §4.3.2, in the (r, gamma) plane:

    C1 = {r > r_s}                                       (safe, any heading)
    C2 = {r_t <= r <= r_s and |gamma| >= gamma_d(r)}      (safe, heading-dependent)
    C3 = {r_t <= r <= r_s and |gamma| <  gamma_d(r)} U {r < r_t}   (exposure)

S = C1 U C2 is the safe state set and E = C3 the exposure state set.

Every law is a Numba scalar kernel (float arguments, called by the compiled simulator) with a
broadcasting ufunc twin ``*_u`` built from the same kernel. ``adversarial_assumptions`` is
plain Python, called once per scenario.
"""

import math

import numba as nb

from ..numerics import EPSILON, R_EPSILON, ufunc_twin, wrap_to_pi
from .standoff import desired_course

_F8_2 = "float64(float64,float64)"
_F8_3 = "float64(float64,float64,float64)"
_F8_4 = "float64(float64,float64,float64,float64)"
_I8_4 = "int64(float64,float64,float64,float64)"

#: Labels returned by ``classify_state`` for the sets of Definition 4.2 / §4.3.2.
SET_C1 = 1
SET_C2 = 2
SET_C3 = 3

#: Names of the chapter-4 assumptions that ``adversarial_assumptions`` can report.
THREAT_INSIDE_ORBIT = "threat_radius_below_standoff_radius"        # r_t < r_d, §4.2.3
TURN_RATE_TRACKS_ORBIT = "max_heading_rate_at_least_4v0_over_rd"   # w_max >= 4 v0 / r_d, §4.3.2


@nb.njit(cache=True, error_model="numpy")
def min_turn_radius(airspeed, max_heading_rate):
    """Minimum turning radius r_m = v0 / w_max of §4.2.3 [m].

    ``airspeed`` v0 [m/s], ``max_heading_rate`` w_max > 0 [rad/s]. Singular point
    w_max -> 0: the divisor is floored at EPSILON, so r_m stays finite (huge).
    """
    return airspeed / max(max_heading_rate, EPSILON)


@nb.njit(cache=True, error_model="numpy")
def safe_radius(threat_radius, min_turn_radius_):
    """Safe radius r_s = (r_t^2 + 2 r_m r_t)^(1/2), the solution of eq. (4.3) [m].

    (4.3): r_s^2 + r_m^2 = (r_m + r_t)^2 -- from r > r_s every heading can avoid the threat
    zone by a minimum-radius turn (Fig. 4.2). ``threat_radius`` r_t >= 0 [m],
    ``min_turn_radius_`` r_m >= 0 [m]; finite for all such inputs, r_s = r_t when r_m = 0.
    """
    r_t, r_m = threat_radius, min_turn_radius_
    return math.sqrt(r_t * r_t + 2.0 * r_m * r_t)


@nb.njit(cache=True, error_model="numpy")
def clock_angle(x, y, heading):
    """Clock angle theta = arctan2(y, x) of eq. (4.1), wrapped to [-pi, pi) [rad].

    Position (x, y) [m] relative to the target at the origin. Singular point r = 0
    (r < R_EPSILON): theta is undefined there and is taken as theta = psi (``heading``), the
    rule of (3.1) (theta = chi at r = 0) with chi = psi (stationary target, no wind).
    """
    if math.hypot(x, y) < R_EPSILON:
        return wrap_to_pi(heading)
    return wrap_to_pi(math.atan2(y, x))


@nb.njit(cache=True, error_model="numpy")
def threat_angle(x, y, heading):
    """Threat angle gamma = <theta + pi - psi> in [-pi, pi) of Fig. 4.1 / §4.2.3 [rad].

    The angle from the heading to the line of sight UAV -> target, counter-clockwise:
    gamma > 0 the target is on the left, gamma < 0 on the right, gamma = 0 the UAV flies
    straight at it, |gamma| = pi straight away from it. Position (x, y) [m] relative to the
    target, ``heading`` psi [rad].

    Singular point r = 0: theta = psi (see ``clock_angle``), so gamma = <pi> = -pi (flying
    away from the target). ``wrap_to_pi`` can round an argument one ulp below -pi (mod 2 pi)
    to +pi; that value is mapped to -pi here so the result is always in [-pi, pi).
    """
    gamma = wrap_to_pi(clock_angle(x, y, heading) + math.pi - heading)
    if gamma >= math.pi:
        gamma = -math.pi
    return gamma


@nb.njit(cache=True, error_model="numpy")
def critical_threat_angle(distance, threat_radius, min_turn_radius_):
    """Critical threat angle gamma_d(r) of Definition 4.2 / §4.3.2 [rad]:

        gamma_d = arccos((r_m^2 + r^2 - (r_m + r_t)^2) / (2 r_m r)) - pi/2.

    From r_t <= r <= r_s the UAV avoids the threat zone iff |gamma| >= gamma_d: the
    minimum-radius turn away from the target is then tangent to, or clear of, the zone
    (Fig. 4.3). gamma_d falls from pi/2 at r = r_t to 0 at r = r_s.

    The arccos argument (r^2 - r_t^2 - 2 r_m r_t) / (2 r_m r) increases with r, equals -1 at
    r = r_t, 0 at r = r_s and +1 at r = r_t + 2 r_m; it is clipped to [-1, 1], so the
    result is finite everywhere and lies in [-pi/2, pi/2]:
      * r <= r_t, including r = 0 (where the argument tends to -inf): gamma_d = pi/2
        exactly (the clipped value), so inside the zone no heading is "safe";
      * r = r_s (as returned by ``safe_radius``): gamma_d = 0 exactly, so the boundary
        r = r_s belongs to C2 for every gamma, as Definition 4.2 states;
      * r > r_s: gamma_d < 0 (not used by Definition 4.2, which puts r > r_s in C1).
    The divisor 2 r_m r is floored at EPSILON (r_m -> 0: the argument saturates).
    ``distance`` r >= 0, ``threat_radius`` r_t > 0, ``min_turn_radius_`` r_m > 0 [m].
    """
    r, r_t, r_m = distance, threat_radius, min_turn_radius_
    if r <= r_t:
        return 0.5 * math.pi
    if r == safe_radius(r_t, r_m):
        return 0.0
    c = ((r - r_t) * (r + r_t) - 2.0 * r_m * r_t) / max(2.0 * r_m * r, EPSILON)
    c = min(max(c, -1.0), 1.0)
    return math.acos(c) - 0.5 * math.pi


@nb.njit(cache=True, error_model="numpy")
def classify_state(distance, threat_angle_, threat_radius, min_turn_radius_):
    """Which set of Definition 4.2 / §4.3.2 the state (r, gamma) is in: 1, 2 or 3.

    Returns SET_C1 = 1 if r > r_s; SET_C2 = 2 if r_t <= r <= r_s and |gamma| >= gamma_d(r);
    SET_C3 = 3 otherwise (r < r_t, or r_t <= r <= r_s and |gamma| < gamma_d(r)).
    The inequalities are exactly the thesis's (boundaries r = r_s and r = r_t with
    |gamma| >= gamma_d belong to C2). Safe set S = {1, 2}, exposure set E = {3}.
    ``distance`` r [m], ``threat_angle_`` gamma in [-pi, pi] [rad], radii [m].
    """
    r, r_t, r_m = distance, threat_radius, min_turn_radius_
    if r > safe_radius(r_t, r_m):
        return SET_C1
    if r >= r_t and abs(threat_angle_) >= critical_threat_angle(r, r_t, r_m):
        return SET_C2
    return SET_C3


@nb.njit(cache=True, error_model="numpy")
def adversarial_desired_heading(x, y, standoff_radius, heading):
    """Guidance law (4.2): psi_d = <theta + phi>, phi = 2 arctan(r / r_d) [rad].

    Position (x, y) [m] relative to the target, ``standoff_radius`` r_d > 0 [m]. This is
    the guidance law (3.1) with chi = psi (Assumption 4.1: stationary target, no wind), and
    it is computed by the same kernel, ``guidance.standoff.desired_course``.
    Singular point r = 0 (r < R_EPSILON): theta = psi as (3.1) prescribes, so
    psi_d = <psi> and the heading error is zero there; ``heading`` psi [rad] is used only then.
    On the orbit r = r_d, phi = pi/2 (counter-clockwise circulation); far away psi_d points
    at the target.
    """
    return desired_course(x, y, heading, standoff_radius)


def adversarial_assumptions(airspeed, max_heading_rate, standoff_radius, threat_radius):
    """Chapter-4 assumptions on the parameters that fail, as a list of names (empty if none).

    * ``THREAT_INSIDE_ORBIT``: r_t < r_d (§4.2.3, Remark 4.3: otherwise the desired orbit
      lies inside the threat zone);
    * ``TURN_RATE_TRACKS_ORBIT``: w_max >= 4 v0 / r_d (§4.3.2, needed by Lemma 4.1 so the
      desired heading is trackable; (3.7) with T = 0).
    Table 4.1 (v0 = 20 m/s, w_max = 0.2 rad/s, r_d = 400 m, r_t = 300 m) satisfies both, the
    second with equality (4 * 20 / 400 = 0.2). Speeds [m/s], rates [rad/s], radii [m].
    Plain Python, not jitted; raises ValueError for non-finite or non-positive inputs.
    """
    values = {"airspeed": airspeed, "max_heading_rate": max_heading_rate,
              "standoff_radius": standoff_radius, "threat_radius": threat_radius}
    for name, value in values.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    violated = []
    if not threat_radius < standoff_radius:
        violated.append(THREAT_INSIDE_ORBIT)
    if not max_heading_rate >= 4.0 * airspeed / standoff_radius:
        violated.append(TURN_RATE_TRACKS_ORBIT)
    return violated


min_turn_radius_u = ufunc_twin(min_turn_radius, _F8_2)
safe_radius_u = ufunc_twin(safe_radius, _F8_2)
clock_angle_u = ufunc_twin(clock_angle, _F8_3)
threat_angle_u = ufunc_twin(threat_angle, _F8_3)
critical_threat_angle_u = ufunc_twin(critical_threat_angle, _F8_3)
classify_state_u = ufunc_twin(classify_state, _I8_4)
adversarial_desired_heading_u = ufunc_twin(adversarial_desired_heading, _F8_4)
