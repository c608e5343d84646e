"""Tests of the compiled chapter-6 closed loop (simulation.seeking): Lyapunov function (6.46)
along simulated followers, level convergence with exact estimates, (6.7) inside the loop,
seeding independent of the batch, and per-run non-finite handling."""

import math

import numpy as np
import pytest

from standoff.estimators.gradient import gradient_error_second_order
from standoff.simulation.result import STATUS_NONFINITE, STATUS_OK
from standoff.simulation.seeking import SeekingConfig, run_seeds, simulate_seeking

POSITIONS = np.array([(500, 600), (600, 700), (600, 600), (650, 500), (700, 500)], float)  # §6.4
HEADINGS = np.full(5, -3 * math.pi / 4)


def _lyapunov_from_records(result, rc, run=0):
    """V of (6.46) per follower, recomputed here from positions and headings (T, N-1)."""
    cfg_v1, cfg_vi = 8.0, 20.0
    pos = result["position"][:, run]
    psi = result["heading"][:, run]
    rel = pos[:, 1:] - pos[:, :1]
    chi = np.arctan2(cfg_vi * np.sin(psi[:, 1:]) - cfg_v1 * np.sin(psi[:, :1]),
                     cfg_vi * np.cos(psi[:, 1:]) - cfg_v1 * np.cos(psi[:, :1]))
    return (rel[..., 0] - rc * np.sin(chi)) ** 2 + (rel[..., 1] + rc * np.cos(chi)) ** 2


@pytest.mark.parametrize("radius", [100.0, 50.0])
def test_formation_lyapunov_non_increasing_while_unsaturated(radius):
    # GIVEN scenario two (r_c = 100, feasible) or three (r_c = 50, saturating: 39.2/r_c > w_max)
    # THEN V of (6.46) never grows over a step where the follower's |psi'| < w_max at both ends
    # (V' = -2 delta_w s tanh(k_1 s) <= 0, whatever the leader does), and with r_c = 50 it does
    # grow on some saturated steps: the check can fail.
    cfg = SeekingConfig(formation_radius=radius, duration=120.0)
    res = simulate_seeking(cfg, POSITIONS, HEADINGS, seed=1, record_every=1)
    v = _lyapunov_from_records(res, radius)
    np.testing.assert_allclose(v, res["formation_lyapunov"][:, 0], rtol=1e-9, atol=1e-9)
    u = np.abs(res["heading_rate"][:, 0, 1:])
    free = (u[:-1] < cfg.max_heading_rate * 0.999) & (u[1:] < cfg.max_heading_rate * 0.999)
    dv = np.diff(v, axis=0)
    assert free.mean() > 0.5
    assert np.all(dv[free] <= 1e-8 * np.maximum(v[:-1][free], 1.0))
    if radius == 100.0:
        assert v[-1].max() < 0.05 * v[0].min()        # and it has decreased a lot
    else:
        assert np.any(dv[~free] > 1e-3)


def test_level_error_vanishes_with_exact_gradient_and_velocity():
    # GIVEN G = grad f and v_s_hat = v_s (test options): the only residual is the boundary
    # layer of (6.38), |chi_1 - chi_1^d| ~ chi_1^d' / (w_1^0 mu) -> f_d times that in level error,
    # O(1/mu). THEN the late level error shrinks ~10x when mu goes 50 -> 500 and is < 0.5 fu.
    late = {}
    for mu in (50.0, 500.0):
        cfg = SeekingConfig(duration=2000.0, saturation_slope=mu, gradient_estimation="true",
                            velocity_estimation="true")
        res = simulate_seeking(cfg, POSITIONS, HEADINGS, seed=0, record_every=50)
        e = res["level_error"][:, 0, 0]
        assert abs(e[0]) > 100.0                          # starts far from the level
        late[mu] = np.abs(e[int(0.8 * len(e)):]).max()
        assert res.metrics["gradient_error_mean"][0] == 0.0
    assert late[500.0] < 0.5
    assert late[50.0] / late[500.0] > 5.0


def test_in_loop_gradient_error_on_a_quadratic_field_is_eq_6_7():
    # On a quadratic field the recorded G - grad f equals (6.7) evaluated on the recorded
    # positions (no noise), at every recorded step.
    h = (-1.2e-3, 3e-4, -0.8e-3)
    cfg = SeekingConfig(field="quadratic", quadratic_hessian=h, f_max=800.0, desired_level=600.0,
                        duration=60.0)
    res = simulate_seeking(cfg, POSITIONS, HEADINGS, seed=0, record_every=100)
    g = res["gradient_estimate"][:, 0, 0] - res["true_gradient"][:, 0, 0]
    pos = res["position"][:, 0]
    for k in range(len(res.t)):
        want = gradient_error_second_order(pos[k, :, 0].copy(), pos[k, :, 1].copy(), *h)
        assert tuple(g[k]) == pytest.approx(want, rel=1e-7, abs=1e-12)


def test_same_seed_is_bit_identical_whatever_the_batch():
    cfg = SeekingConfig(duration=30.0, measurement_noise_std=2.0)
    rng = np.random.default_rng(0)
    psi = rng.uniform(-math.pi, math.pi, (4, 5))
    big = simulate_seeking(cfg, POSITIONS, psi, seed=42, record_every=10)
    small = simulate_seeking(cfg, POSITIONS, psi[:2], seed=42, record_every=10)
    one = simulate_seeking(cfg, POSITIONS, psi[:1], seed=42, record_every=10)
    for name in big.signals:
        np.testing.assert_array_equal(big[name][:, :2], small[name])
        np.testing.assert_array_equal(big[name][:, :1], one[name])
    for name, v in big.metrics.items():
        np.testing.assert_array_equal(v[:2], small.metrics[name])
    # the noise is really there: another seed changes the result
    other = simulate_seeking(cfg, POSITIONS, psi[:1], seed=43, record_every=10)
    assert not np.array_equal(other["field_measured"], one["field_measured"])
    assert np.array_equal(run_seeds(42, 2), run_seeds(42, 4)[:2])


def test_nan_initial_state_stops_that_run_only():
    cfg = SeekingConfig(duration=20.0)
    pos = np.repeat(POSITIONS[None], 3, axis=0)
    pos[1, 2, 0] = np.nan                                 # follower 2 of run 1
    res = simulate_seeking(cfg, pos, HEADINGS, seed=5, record_every=100)
    assert list(res.status) == [STATUS_OK, STATUS_NONFINITE, STATUS_OK]
    assert res.failure[0] is None and res.failure[2] is None
    f = res.failure[1]
    assert f["time_s"] == 0.0 and f["uav"] == 2 and f["run"] == 1
    assert math.isnan(f["state"]["x"]) and math.isfinite(f["state"]["y"])
    alone = simulate_seeking(cfg, POSITIONS, HEADINGS, seed=5, record_every=100)
    np.testing.assert_array_equal(res["position"][:, 0], alone["position"][:, 0])
    assert np.all(np.isfinite(res["position"][:, 2]))


def test_record_every_zero_keeps_only_the_final_state():
    cfg = SeekingConfig(duration=10.0)
    full = simulate_seeking(cfg, POSITIONS, HEADINGS, seed=0, record_every=1)
    last = simulate_seeking(cfg, POSITIONS, HEADINGS, seed=0, record_every=0)
    assert last.t.shape == (1,) and last.t[0] == pytest.approx(10.0)
    for name in full.signals:
        np.testing.assert_array_equal(last[name][0], full[name][-1])
    for name, v in full.metrics.items():
        np.testing.assert_array_equal(v, last.metrics[name])


@pytest.mark.parametrize("kwargs", [
    {"follower_airspeed": 8.0},                # v_i > v_1 (§6.3.2)
    {"source_velocity": (6.0, 6.0)},           # ||v_s|| < v_1 (Assumption 6.2)
    {"field": "sinc"},
    {"velocity_estimation": "maybe"},
    {"formation_radius": -1.0},
    {"dt": 0.0},
])
def test_config_is_validated(kwargs):
    with pytest.raises(ValueError):
        SeekingConfig(**kwargs)


def test_formation_spacing_spreads_the_followers_and_improves_the_gradient():
    # The thesis (§6.4): "since UAVs are not evenly distributed along the circular orbit, there
    # always exists gradient estimate error". GIVEN ch6.s2's start with the followers spaced by
    # (5.9) in temporal phase (Delta v = 4 m/s, k_1 = 0.5 /m) THEN the late separation errors are
    # under a quarter of tau_d = pi / 2, the first follower flies v_i, the others stay within
    # v_i +- Delta v, and the mean gradient error over the second half falls below 0.6 times the
    # unspaced run's; with the margin 0 no airspeed moves and Delta tau is NaN (the thesis's loop).
    base = dict(duration=2000.0, formation_gain=0.5)
    spaced = simulate_seeking(SeekingConfig(formation_spacing_margin=4.0, **base), POSITIONS,
                              HEADINGS, record_every=100)
    plain = simulate_seeking(SeekingConfig(**base), POSITIONS, HEADINGS, record_every=100)
    assert np.all(spaced.metrics["separation_error_max_late"][0, 1:] < math.pi / 8)
    v = spaced["airspeed"][:, 0]
    assert np.all(v[:, 0] == 8.0) and np.all(v[:, 1] == 20.0)
    assert np.all((v[:, 2:] >= 16.0) & (v[:, 2:] <= 24.0)) and np.ptp(v[:, 2:]) > 0.5
    assert (spaced.metrics["gradient_error_mean"][0]
            < 0.6 * plain.metrics["gradient_error_mean"][0])
    assert np.all(plain["airspeed"][:, 0, 1:] == 20.0)
    assert np.all(np.isnan(plain["separation_error"]))


def test_runs_one_after_another_in_one_workspace_equal_each_run_alone():
    """One thread flies a batch's runs in one set of work arrays (``seeking.workspace``): a run
    after runs of other source velocities, noise and headings gives the bits it gives alone."""
    import numba

    cfg = SeekingConfig(duration=40.0, measurement_noise_std=1.0, formation_spacing_margin=2.0)
    rng = np.random.default_rng(5)
    psi = rng.uniform(-math.pi, math.pi, (3, 5))
    configs = [cfg.model_copy(update={"source_velocity": (v, -0.5 * v),
                                      "measurement_noise_std": s})
               for v, s in ((0.0, 1.0), (3.0, 0.0), (-2.0, 2.0))]
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        batch = simulate_seeking(cfg, POSITIONS, psi, seed=7, record_every=5, configs=configs)
    finally:
        numba.set_num_threads(threads)
    seeds = run_seeds(7, 3)
    for b in (2, 1):
        alone = simulate_seeking(cfg, POSITIONS, psi[b:b + 1], record_every=5,
                                 configs=configs[b:b + 1], seeds=seeds[b:b + 1])
        for name in batch.signals:
            np.testing.assert_array_equal(batch[name][:, b:b + 1], alone[name])
        for name, v in batch.metrics.items():
            np.testing.assert_array_equal(v[b:b + 1], alone.metrics[name])
