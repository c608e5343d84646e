"""Cooperative airspeed controllers of thesis §5.2.2, eqs. (5.8)-(5.9), and Assumption 5.2.

Symbols (thesis -> code): v0 -> ``nominal_airspeed`` [m/s], Delta v -> ``airspeed_margin``
[m/s], Delta tau_i -> ``separation_error`` (eq. (5.6)) [rad], r_{i-1} -> ``distance_ahead``
(distance of the UAV ahead to the target) [m], r_i -> ``distance_self`` [m],
r_d -> ``standoff_radius`` [m], v_min / v_max -> ``min_airspeed`` / ``max_airspeed`` [m/s],
(T_x, T_y) -> ``tx``, ``ty`` [m/s].

The laws here do not clamp: the simulator passes their output through the one constraint
function ``standoff.models.kinematics.constrain_inputs`` (2.2).
"""

import math

import numba as nb

from ..numerics import R_EPSILON, ufunc_twin

_F8_1 = "float64(float64)"
_F8_6 = "float64(float64,float64,float64,float64,float64,float64)"

#: Names of the parts of Assumption 5.2 (and of its premise Delta v > 0) that
#: ``airspeed_assumption_violations`` can report.
MARGIN_POSITIVE = "airspeed_margin_positive"            # Delta v > 0
FASTER_THAN_TARGET = "slowest_airspeed_exceeds_moving_target_speed"  # v0 - Dv > |T|
ABOVE_MIN_AIRSPEED = "min_airspeed_plus_margin_at_most_nominal"          # v_min + Dv <= v0
BELOW_MAX_AIRSPEED = "nominal_at_most_max_airspeed_minus_margin"         # v0 <= v_max - Dv


@nb.njit(cache=True, error_model="numpy")
def leader_airspeed(nominal_airspeed):
    """Leader airspeed, eq. (5.8): v_1 = v0 [m/s] (held constant)."""
    return nominal_airspeed


@nb.njit(cache=True, error_model="numpy")
def follower_airspeed(nominal_airspeed, airspeed_margin, separation_error, distance_ahead,
                      distance_self, standoff_radius):
    """Follower airspeed, eq. (5.9) [m/s], i = 2, ..., n:

        v_i = v0 + (Delta v Delta tau_i / pi) (r_{i-1}^2 + r_d^2) / (r_{i-1}^2 + r_i^2).

    Delta tau_i > 0 (UAV i lags behind the desired separation) speeds it up (Remark 5.7).
    Bound: with the wrapped error of (5.6), |Delta tau_i| <= pi, so
    |v_i - v0| <= Delta v (r_{i-1}^2 + r_d^2) / (r_{i-1}^2 + r_i^2), which is <= Delta v only
    when r_i >= r_d; this is why Remark 5.7 assumes r_i > r_d. Inside the orbit (r_i < r_d)
    the command can exceed v0 +- Delta v and hence, by Assumption 5.2, the limits (2.2);
    ``constrain_inputs`` clamps it in the simulator. On the orbit (r_{i-1} = r_i = r_d) the
    ratio is 1; far away it tends to 0 (tracking dominates).

    Singular point: r_{i-1} = r_i = 0 makes the ratio r_d^2 / 0; the denominator is floored
    at R_EPSILON^2, so the command is finite but huge (then clamped by (2.2)).
    """
    ra2 = distance_ahead * distance_ahead
    ratio = (ra2 + standoff_radius * standoff_radius) / max(
        ra2 + distance_self * distance_self, R_EPSILON * R_EPSILON)
    return nominal_airspeed + airspeed_margin * separation_error / math.pi * ratio


def airspeed_assumption_violations(nominal_airspeed, airspeed_margin, min_airspeed,
                                   max_airspeed, tx, ty):
    """Parts of Assumption 5.2 that the parameters violate, as a tuple of names.

    Assumption 5.2: Delta v > 0, v0 - Delta v > (T_x^2 + T_y^2)^(1/2) and
    v_min + Delta v <= v0 <= v_max - Delta v. Returns ``()`` when it holds, else a tuple of
    the module constants ``MARGIN_POSITIVE``, ``FASTER_THAN_TARGET``,
    ``ABOVE_MIN_AIRSPEED``, ``BELOW_MAX_AIRSPEED`` (in that order).
    Speeds in [m/s]. Plain Python; call once per scenario.
    """
    v0, dv = float(nominal_airspeed), float(airspeed_margin)
    violated = []
    if not dv > 0.0:
        violated.append(MARGIN_POSITIVE)
    if not v0 - dv > math.hypot(tx, ty):
        violated.append(FASTER_THAN_TARGET)
    if not min_airspeed + dv <= v0:
        violated.append(ABOVE_MIN_AIRSPEED)
    if not v0 <= max_airspeed - dv:
        violated.append(BELOW_MAX_AIRSPEED)
    return tuple(violated)


leader_airspeed_u = ufunc_twin(leader_airspeed, _F8_1)
follower_airspeed_u = ufunc_twin(follower_airspeed, _F8_6)
