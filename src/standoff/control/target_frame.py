"""How a baseline guidance law sees a moving target: the loiter circle in the target's frame.

The baselines (PX4's NPFG, ArduPilot's L1 loiter) were written to circle a fixed point in wind.
They fly here the circle of radius r_d about the target in the target's frame, with the same
estimate T_hat of the moving-target velocity T = target velocity - wind that the thesis's law has
(docs/baselines.md):

- position relative to the loiter centre: (x_r, y_r) [m];
- "ground velocity": the relative velocity v_r = v e_psi - T_hat of (2.5) [m/s];
- "wind": -T_hat, the motion of the air relative to the target [m/s]; v_r - (-T_hat) = v e_psi
  is then the air velocity, as in a wind triangle.

Each baseline returns a lateral acceleration a [m/s^2]; the heading rate is psi' = a / v.
"""

import numba as nb

from ..models.kinematics import relative_velocity
from ..numerics import V_EPSILON

#: Minimum effective loiter radius of the baselines, avoids the singularity at radius 0 (PX4
#: npfg.hpp MIN_RADIUS; applied to L1 too, ours) [m].
MIN_RADIUS = 0.5


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def cross2(ax, ay, bx, by):
    """z-component of a x b [product of the units]: > 0 when b is counter-clockwise of a."""
    return ax * by - ay * bx


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def target_frame_velocities(airspeed, cos_heading, sin_heading, tx, ty):
    """(g_x, g_y, w_x, w_y): ground velocity v_r = v e_psi - T_hat (2.5) and wind -T_hat of a
    baseline flying in the target's frame [m/s]."""
    gx, gy = relative_velocity(airspeed, cos_heading, sin_heading, tx, ty)
    return gx, gy, -tx, -ty


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def heading_rate_of_lateral_acceleration(lateral_acceleration, airspeed):
    """psi' = a / v [rad/s] of a coordinated turn at airspeed v [m/s] (v guarded by V_EPSILON)."""
    return lateral_acceleration / max(airspeed, V_EPSILON)
