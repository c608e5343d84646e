"""Plot kinds of chapter 6 (moving-source seeking), Figs. 6.4-6.16.

Each kind is ``plot(ax, scenario, result, run)`` on a ``SeekingScenario`` and the
``SimulationResult`` of ``simulate_seeking``; ``figures.render`` adds the thesis title. Imported by
``standoff.report`` so the kinds are registered before ``check``, ``run`` or ``reproduce`` look
them up. Reference lines drawn: r_c (distances), f_d (level), the source's path (inertial
trajectory), the true v_s (velocity estimate) and the level curve f = f_d (relative trajectory).
"""

import math

import numpy as np

from .figures import _circle, _uav_label, plot_kind


def _time(ax):
    ax.set_xlabel("time t [s]")


@plot_kind("seeking_leader_distance")
def _leader_distance(ax, sc, res, run):
    """||r_i - r_1|| of every follower (Figs. 6.4, 6.7, 6.12) with r_c."""
    d = res["leader_follower_distance"]
    for i in range(d.shape[2]):
        ax.plot(res.t, d[:, run, i], label=f"follower UAV {i + 2}")
    ax.axhline(sc.formation_radius, color="k", ls="--", lw=0.8,
               label=f"r_c = {sc.formation_radius:g} m")
    _time(ax)
    ax.set_ylabel("distance to the leader ||r_i - r_1|| [m]")
    ax.legend()


@plot_kind("seeking_level")
def _level(ax, sc, res, run):
    """Field value f_1 at the acting leader (Figs. 6.5, 6.10, 6.15) with f_d; after a leader loss
    the successor's (the curve steps at the hand-over)."""
    ax.plot(res.t, res["leader_field_value"][:, run, 0], label="f_1 at the acting leader")
    if sc.measurement_noise_std > 0:
        lead = res["leader_index"][:, run, 0].astype(int)
        measured = res["field_measured"][np.arange(res.t.shape[0]), run, lead]
        ax.plot(res.t, measured, lw=0.5, alpha=0.5, label="measured f_1")
    ax.axhline(sc.desired_level, color="k", ls="--", lw=0.8, label=f"f_d = {sc.desired_level:g}")
    _time(ax)
    ax.set_ylabel("scalar field f_1 [field units]")
    ax.legend()


@plot_kind("seeking_separation")
def _separation(ax, sc, res, run):
    """Temporal separation error Delta tau_i (5.6) of the spaced followers (ours), target 0."""
    e = res["separation_error"][:, run]
    for i in range(e.shape[1]):
        if np.isfinite(e[:, i]).any():
            ax.plot(res.t, e[:, i], label=_uav_label(i, e.shape[1]))
    ax.axhline(0.0, color="k", ls="--", lw=0.8, label="Delta tau = 0")
    _time(ax)
    ax.set_ylabel("temporal separation error Δτ_i [rad]")
    ax.legend()


@plot_kind("seeking_trajectory_inertial")
def _trajectory_inertial(ax, sc, res, run):
    """Leader path in the inertial frame with the source's path (Fig. 6.6)."""
    p = res["position"][:, run, 0]
    s = res["source_position"][:, run, 0]
    line, = ax.plot(p[:, 0], p[:, 1], label="leader UAV")
    ax.plot(p[0, 0], p[0, 1], "o", color=line.get_color(), ms=4, label="leader start")
    ax.plot(s[:, 0], s[:, 1], "k--", lw=1.0, label="source path")
    ax.plot(s[0, 0], s[0, 1], "ko", ms=4, mfc="none", label="source start")
    ax.plot(s[-1, 0], s[-1, 1], "k*", ms=9, label="source at the end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend()


@plot_kind("seeking_gradient_error")
def _gradient_error(ax, sc, res, run):
    """||G - grad f|| at the leader (Figs. 6.8, 6.13)."""
    ax.plot(res.t, res["gradient_error"][:, run, 0], label="||G - ∇f||")
    _time(ax)
    ax.set_ylabel("gradient estimation error ||G - ∇f|| [field units/m]")
    ax.legend()


@plot_kind("seeking_source_velocity")
def _source_velocity(ax, sc, res, run):
    """Observer estimate v_s_hat (Figs. 6.9, 6.14) with the true v_s."""
    v = res["source_velocity_estimate"][:, run, 0]
    vx, vy = sc.source_velocity
    ax.plot(res.t, v[:, 0], color="C0", label="estimate v̂_sx")
    ax.plot(res.t, v[:, 1], color="C1", label="estimate v̂_sy")
    ax.axhline(vx, color="C0", ls="--", lw=0.8, label=f"actual v_sx = {vx:g}")
    ax.axhline(vy, color="C1", ls="--", lw=0.8, label=f"actual v_sy = {vy:g}")
    _time(ax)
    ax.set_ylabel("moving source velocity [m/s]")
    ax.legend()


def _level_curve(ax, sc, lim):
    """Draw f = f_d around the source at the origin: a circle for the radial fields, a contour
    of the field otherwise."""
    from ..scenarios.seeking import level_radius

    r = level_radius(sc)
    label = f"level f = f_d = {sc.desired_level:g}"
    if r is not None:
        _circle(ax, r, color="k", ls="--", lw=0.8, label=label + f" (r = {r:.1f} m)")
        return
    from ..models.fields import field_value

    kind, fpar = sc.to_config().field_params()
    g = np.linspace(-lim, lim, 201)
    xx, yy = np.meshgrid(g, g)
    ff = np.vectorize(lambda x, y: field_value(kind, fpar, x, y))(xx, yy)
    ax.contour(xx, yy, ff, levels=[sc.desired_level], colors="k", linestyles="--", linewidths=0.8)
    ax.plot([], [], "k--", lw=0.8, label=label)


@plot_kind("seeking_trajectory_relative")
def _trajectory_relative(ax, sc, res, run):
    """Leader path relative to the source, r_1 - r_s (Figs. 6.11, 6.16), with f = f_d."""
    rel = res["position"][:, run, 0] - res["source_position"][:, run, 0]
    line, = ax.plot(rel[:, 0], rel[:, 1], label="leader UAV w.r.t. source")
    ax.plot(rel[0, 0], rel[0, 1], "o", color=line.get_color(), ms=4, label="leader start")
    lim = float(np.nanmax(np.abs(rel))) if rel.size else 1.0
    _level_curve(ax, sc, max(lim, 1.0) * 1.1 if math.isfinite(lim) else 1.0)
    ax.plot(0, 0, "k*", ms=9, label="source")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("relative position x - x_s [m]")
    ax.set_ylabel("relative position y - y_s [m]")
    ax.legend(loc="best")
