"""Lyapunov guidance vector field (LVF) for standoff tracking: a baseline law of issue 12.

Source: E. W. Frew, D. A. Lawrence, S. Morris, "Coordinated Standoff Tracking of Moving Targets
Using Lyapunov Guidance Vector Fields", JGCD 31(2), 2008, doi:10.2514/1.30507 (the field and the
heading-rate law), after D. A. Lawrence, E. W. Frew, W. J. Pisano, "Lyapunov Vector Fields for
Autonomous UAV Flight Control", JGCD 31(5), 2008. Written from the papers' equations as restated
in each docstring; equation numbers of the papers are not cited (their text was not available
here), the content is.

The field, for the circle of radius r_d about the origin of the target's frame, r = |p|:

    f(p) = -v0 / (r (r^2 + r_d^2)) [ x (r^2 - r_d^2) + y 2 r r_d ,
                                     y (r^2 - r_d^2) - x 2 r r_d ]

circulates counter-clockwise, has |f| = v0 everywhere (r > 0) and is the orbit's velocity on it.
In polar form its direction is theta + beta(r), beta = atan2(2 r r_d, r_d^2 - r^2).

Moving target (the convention shared by the baselines, docs/baselines.md): the field is the desired
velocity relative to the target, with the target-velocity feed-forward of Frew 2008: the desired
air velocity is g = f + T_hat (T = target velocity - wind, the estimate the thesis's law has), so
the desired heading is psi_d = atan2(g_y, g_x). The airspeed is not commanded (it is fixed here),
so the relative speed |v e_psi - T| equals v0 only when T = 0. Heading-rate law:
u = -k <psi - psi_d> + psi_d', psi_d' the rate of psi_d along the measured relative velocity.

Singular points: r = 0 (the field's direction is undefined there; its limit is radial, outward,
from every direction): the law evaluates it R_EPSILON away along the heading, i.e. it flies
straight out. g = 0 (|T| = v0 and f = -T): psi_d = atan2(0, 0) = 0 and psi_d' = 0 by the guard of
``desired_heading_rate``; finite, the engine saturates the command.
"""

import math

import numba as nb

from ..models.kinematics import relative_velocity
from ..numerics import R_EPSILON, V_EPSILON, hypot, poly_atan2, wrap_near
from .law import HeadingLaw, LawParams, PositiveReal


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def guarded_position(x, y, cos_heading, sin_heading):
    """(x, y) unchanged if r >= R_EPSILON, else moved to R_EPSILON along the heading [m].

    The field is undefined at r = 0 (Frew, Lawrence & Morris 2008: f has a 1/r factor); this is
    the one place where the LVF law chooses a direction there: straight ahead, outward.
    """
    if hypot(x, y) >= R_EPSILON:
        return x, y
    return R_EPSILON * cos_heading, R_EPSILON * sin_heading


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def lyapunov_field_velocity(x, y, standoff_radius, field_speed):
    """The Lyapunov guidance vector field f(p) of Frew, Lawrence & Morris 2008 [m/s].

    f = -v0 / (r (r^2 + r_d^2)) (x (r^2 - r_d^2) + 2 r r_d y, y (r^2 - r_d^2) - 2 r r_d x),
    counter-clockwise, |f| = v0 for every r > 0 (module docstring). x, y [m] relative to the
    target, r > 0 (``guarded_position``); r_d [m]; v0 [m/s].
    """
    r = hypot(x, y)
    rd = standoff_radius
    c = -field_speed / (r * (r * r + rd * rd))
    radial = r * r - rd * rd
    circulation = 2.0 * r * rd
    return c * (x * radial + y * circulation), c * (y * radial - x * circulation)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def field_direction_rate(x, y, vx, vy, standoff_radius):
    """Rate [rad/s] of the direction theta + beta(r) of f along the relative velocity (vx, vy).

    d/dt (theta + beta) = theta' + beta'(r) r' with theta' = (x vy - y vx) / r^2,
    r' = (x vx + y vy) / r and beta'(r) = 2 r_d / (r^2 + r_d^2) (differentiating
    beta = atan2(2 r r_d, r_d^2 - r^2) of the field in Frew, Lawrence & Morris 2008). Flying the
    field itself (v = f, T = 0) gives 4 v0 r_d^3 / (r^2 + r_d^2)^2, v0 / r_d on the circle.
    x, y [m] with r > 0; vx, vy [m/s]; r_d [m].
    """
    r2 = x * x + y * y
    rd = standoff_radius
    return ((x * vy - y * vx) / r2
            + 2.0 * rd / (r2 + rd * rd) * (x * vx + y * vy) / math.sqrt(r2))


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def feedforward_heading(fx, fy, tx, ty):
    """Desired heading psi_d = atan2(f_y + T_y, f_x + T_x) [rad]: the field plus the
    target-velocity feed-forward of Frew, Lawrence & Morris 2008 (desired air velocity g = f + T).
    atan2(0, 0) = 0 where g = 0."""
    return poly_atan2(fy + ty, fx + tx)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def desired_heading_rate(fx, fy, tx, ty, field_rate):
    """psi_d' [rad/s] of ``feedforward_heading`` for a constant T (Frew, Lawrence & Morris 2008).

    With g = f + T and f' = field_rate * (-f_y, f_x) (|f| is constant, f only turns):
    psi_d' = (g x g') / |g|^2 = field_rate (g . f) / |g|^2; |g|^2 guarded by V_EPSILON^2, so
    psi_d' = 0 where g = 0 (g . f = 0 there too).
    """
    gx, gy = fx + tx, fy + ty
    return field_rate * (gx * fx + gy * fy) / max(gx * gx + gy * gy, V_EPSILON * V_EPSILON)


@nb.njit(cache=True, error_model="numpy", forceinline=True)
def lvf_heading_rate(heading, desired_heading, desired_heading_rate_, gain):
    """u = -k <psi - psi_d> + psi_d' [rad/s]: the heading-rate law of Frew, Lawrence & Morris
    2008 (proportional on the wrapped heading error, with the field's turn rate fed forward);
    k [1/s]. The wrap is ``wrap_near``, which a lane loop vectorizes: ``wrap_to_pi``'s bits while
    |psi - psi_d| < 5 pi, within a few ulp of them once the integrated heading has turned
    further (``wrap_to_pi``'s float modulo would be one libm call a run)."""
    return -gain * wrap_near(heading - desired_heading) + desired_heading_rate_


class LyapunovFieldParams(LawParams):
    """[control.laws.lvf]: the LVF heading-rate gain."""

    #: k [1/s] of the heading-rate law. Ours: the papers' simulation gain was not available
    #: here; 1/s keeps the heading loop ten times faster than the orbit rate v0/r_d of Table 3.1.
    heading_gain: PositiveReal = 1.0


@nb.njit(cache=True, error_model="numpy")
def lvf_command(obs, prm):
    """The LVF law on an ``Observation`` (Frew, Lawrence & Morris 2008): field f at the measured
    relative position with v0 = the airspeed, psi_d of f + T_hat, u = -k <psi - psi_d> + psi_d'
    [rad/s]; ``prm`` = (k,)."""
    x, y = guarded_position(obs.x_r, obs.y_r, obs.cos_heading, obs.sin_heading)
    fx, fy = lyapunov_field_velocity(x, y, obs.standoff_radius, obs.airspeed)
    vx, vy = relative_velocity(obs.airspeed, obs.cos_heading, obs.sin_heading,
                               obs.velocity_x, obs.velocity_y)
    rate = field_direction_rate(x, y, vx, vy, obs.standoff_radius)
    psi_d = feedforward_heading(fx, fy, obs.velocity_x, obs.velocity_y)
    psi_d_rate = desired_heading_rate(fx, fy, obs.velocity_x, obs.velocity_y, rate)
    return lvf_heading_rate(obs.heading, psi_d, psi_d_rate, prm[0])


LAW = HeadingLaw(name="lvf", command=lvf_command, params=LyapunovFieldParams,
                 equation="Frew, Lawrence & Morris 2008 (LVF with target-velocity feed-forward)",
                 description="Lyapunov guidance vector field, heading-rate law (baseline)")
