"""The compiled tracking closed loop: integrator order, batching, repeatability, the theorems
of chapter 3 along simulated trajectories."""

import math

import numpy as np
import pytest

from standoff.analysis.tracking import (course_error_decay_rate, course_error_decay_ratio,
                                        distance_upper_bound, feasibility_margin)
from standoff.scenarios.registry import load_scenario
from standoff.simulation import tracking as tk
from standoff.simulation.config import replace
from standoff.simulation.result import STATUS_NONFINITE, STATUS_OK


def _config(**over):
    sets = [f"{k}={v}" for k, v in over.items()]
    return load_scenario("ch3.s1", sets)


def test_rk4_is_fourth_order_on_the_analytic_orbit():
    # GIVEN T = 0 and a start on the orbit with chi = chi_d, the exact motion is the circle
    # r = r_d at angular rate v0 / r_d (eq. 3.3: V' = 0 on it); the RK4 error must fall ~16x
    # when dt halves.
    sc = load_scenario("ch3.s1", ["world.target_velocity=[0.0, 0.0]", "world.wind_velocity=[0.0, 0.0]",
                                  "uavs[0].position=[400.0, 0.0]", "uavs[0].heading=1.5707963267948966",
                                  "duration=100.0"])
    errs = []
    for dt in (0.4, 0.2, 0.1):
        cfg = sc.model_copy(update={"dt": dt})
        res = tk.simulate_tracking(cfg, record=False)
        x, y = res.final["x_r"][0, 0], res.final["y_r"][0, 0]
        th = 20.0 * 100.0 / 400.0
        errs.append(math.hypot(x - 400 * math.cos(th), y - 400 * math.sin(th)))
    for coarse, fine in zip(errs, errs[1:]):
        assert 12.0 < coarse / fine < 20.0


def test_batch_equals_loop_and_is_repeatable():
    # one batch of 6 noisy runs equals 6 single runs with the same per-run seeds, bit for bit
    sc = load_scenario("ch3.s4", ["duration=20.0"])
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-800, 800, (6, 2)), rng.uniform(-3, 3, 6)])[:, None, :]
    seeds = tk.run_seeds(sc.seed, 6)
    batch = tk.simulate_tracking(sc, poses=poses, record=False, seeds=seeds)
    for b in range(6):
        one = tk.simulate_tracking(sc, poses=poses[b:b + 1], record=False, seeds=seeds[b:b + 1])
        for name in batch.final:
            assert np.array_equal(one.final[name][0], batch.final[name][b])
    again = tk.simulate_tracking(sc, poses=poses, record=False, seeds=seeds)
    for name in batch.final:
        assert np.array_equal(again.final[name], batch.final[name])


def test_temporal_separation_runs_of_different_orbits_in_a_batch_each_get_their_own_table():
    # GIVEN ch5.s1 runs of two orbits (T = 0, and T = (3, 1) m/s in runs 1 and 3), batched
    # together, THEN each run equals itself alone: one phase table (5.4) a distinct orbit, and
    # each run reads its own orbit's
    configs = [load_scenario("ch5.s1", ["duration=30.0"] + sets) for sets in
               ([], ["world.target_velocity=[3.0, 1.0]"], [], ["world.target_velocity=[3.0, 1.0]"])]
    batch = tk.simulate_tracking(configs[0], poses=np.stack([tk.initial_poses(c) for c in configs]),
                                 configs=configs, record=False)
    for b, c in enumerate(configs):
        one = tk.simulate_tracking(c, record=False)
        for name in batch.final:
            assert np.array_equal(one.final[name][0], batch.final[name][b])
    assert not np.array_equal(batch.final["x_r"][0], batch.final["x_r"][1])


def test_nonfinite_run_is_stopped_and_others_finish():
    sc = _config(duration=10.0)
    poses = np.array([[[10.0, 0.0, 1.0]], [[np.nan, 0.0, 1.0]], [[500.0, 0.0, 0.0]]])
    res = tk.simulate_tracking(sc, poses=poses, record=False)
    assert list(res.status) == [STATUS_OK, STATUS_NONFINITE, STATUS_OK]
    assert res.failure[1]["uav"] == 0 and res.failure[1]["time_s"] == pytest.approx(sc.dt)
    assert all(np.isfinite(v[[0, 2]]).all() for v in res.final.values())


def test_heading_rate_never_exceeds_w_max():
    # (2.2) enforced in one place: the applied heading rate, with and without the lag
    for sid in ("ch3.s1", "ch3.s2"):
        res = tk.simulate_tracking(load_scenario(sid, ["duration=60.0"]))
        assert np.max(np.abs(res["heading_rate"])) <= 0.5 + 1e-12


def test_sample_and_hold_still_converges():
    # an autopilot sampling the laws at 20 Hz: still converges near r_d
    res = tk.simulate_tracking(_config(**{"control.control_rate_hz": 20.0}), record=False)
    assert res.metrics["final_distance_error_m"][0, 0] < 1.0


def _theorem_batch(n, seed, r_max=3000.0):
    """n random cases: r0 uniform in [0, r_max] (case 0 at r0 = 0 exactly), any heading, T drawn
    with |T| < v0 and (3.7) satisfied for Table 3.1's w_max, r_d."""
    sc = _config(duration=600.0)
    rng = np.random.default_rng(seed)
    r0 = rng.uniform(0.0, r_max, n)
    r0[0] = 0.0
    th = rng.uniform(-math.pi, math.pi, n)
    poses = np.column_stack([r0 * np.cos(th), r0 * np.sin(th), rng.uniform(-math.pi, math.pi, n)])
    # |T| <= 8.9 m/s keeps (3.7): 4 (20 + 8.9)^2 / 8000 = 0.4176 <= 0.5
    speed = rng.uniform(0.0, 8.9, n)
    ang = rng.uniform(-math.pi, math.pi, n)
    configs = [replace(sc, {"world.wind_velocity": (0.0, 0.0),
                            "world.target_velocity": (s * math.cos(a), s * math.sin(a))})
               for s, a in zip(speed, ang)]
    assert (feasibility_margin(0.5, 20.0, speed, 400.0) >= 0).all()
    return sc, poses, speed, configs, tk.simulate_tracking(sc, poses=poses[:, None, :],
                                                           configs=configs, record=False)


@pytest.fixture(scope="module")
def theorem_runs():
    return _theorem_batch(1000, seed=31)


def test_theorem_3_1_global_convergence(theorem_runs):
    # Theorem 3.1 + Remark 3.8: r -> r_d and chi -> chi_d from any state, r0 = 0 included
    *_, res = theorem_runs
    err = res.metrics["final_distance_error_m"][:, 0]
    assert (res.status == STATUS_OK).all()
    assert (err < 0.5).all(), err.max()
    assert (res.metrics["final_abs_course_error_rad"][:, 0] < 1e-3).all()


def test_lemma_3_3_decay_envelope(theorem_runs):
    # Lemma 3.3 / (3.19): |tan(chi_e/2)| <= |tan(chi_e0/2)| exp(-k2 t) along every trajectory
    *_, res = theorem_runs
    assert (res.metrics["lemma33_decay_ratio_max"][:, 0] <= 1.0 + 1e-6).all()


def test_lemma_3_4_distance_bound(theorem_runs):
    # Lemma 3.4: max_t r <= r_sup for r0 > r_d and chi_e0 in (-pi, pi)
    sc, poses, speed, configs, res = theorem_runs
    rec = tk.simulate_tracking(sc.model_copy(update={"duration": 0.0}), poses=poses[:, None, :],
                               configs=configs, record=True)
    chi_e0 = rec["course_error"][0, :, 0]
    r0 = np.hypot(poses[:, 0], poses[:, 1])
    checked = 0
    for b in np.nonzero(r0 > 400.0)[0]:
        if abs(chi_e0[b]) >= math.pi - 1e-9:
            continue
        k2 = course_error_decay_rate(0.2, 20.0, speed[b], 400.0)
        bound = distance_upper_bound(r0[b], chi_e0[b], 20.0, speed[b], 400.0, k2)
        assert res.metrics["max_distance_m"][b, 0] <= bound + 1e-6
        checked += 1
    assert checked > 500


def test_a_start_on_the_orbit_leaves_the_lemma33_ratio_off():
    # GIVEN ch3.s1 started on the orbit with the orbit's relative course: chi_e0 is round-off
    # (< 1e-9 rad), so the kernel's Lemma 3.3 ratio max|tan(chi_e/2)| e^(k2 t) / |tan(chi_e0/2)|
    # would divide by round-off; it stays 0 (off). 1e-3 rad off the orbit's course it is on, <= 1.
    sc = load_scenario("ch3.s1", ["duration=60"])
    rd, v0 = sc.guidance.standoff_radius, sc.uav.airspeed
    tx, ty = sc.world.moving_target_velocity
    psi = float(tk.aligned_heading(rd, 0.0, v0, rd, tx, ty))
    poses = np.array([[[rd, 0.0, psi]], [[rd, 0.0, psi + 1e-3]]])
    m = tk.simulate_tracking(sc, poses=poses, record=False).metrics["lemma33_decay_ratio_max"]
    assert m[0, 0] == 0.0
    assert 0.0 < m[1, 0] <= 1.0


def test_the_kernels_lemma33_ratio_is_the_ratio_of_its_recorded_course_error():
    # GIVEN ch3.s2 (noise, velocity uncertainty, heading-rate lag: (3.19) need not hold, the
    # ratio exceeds 1) recorded at every step: the kernel's running ratio, its maximum numerator
    # divided once at the end, must equal max |tan(chi_e/2)| e^(k2 t) / |tan(chi_e0/2)| computed
    # from the recorded course error with tan and exp (the steps the metrics fold: t < duration)
    sc = load_scenario("ch3.s2", ["duration=150", "record_rate_hz=100"])
    res = tk.simulate_tracking(sc)
    k2 = course_error_decay_rate(sc.control.law_params.gain, sc.uav.airspeed,
                                 math.hypot(*sc.world.moving_target_velocity),
                                 sc.guidance.standoff_radius)
    want = course_error_decay_ratio(res.t[:-1], res["course_error"][:-1, 0, 0], k2)
    got = res.metrics["lemma33_decay_ratio_max"][0, 0]
    assert want > 1.0
    assert got == pytest.approx(want, rel=1e-9)
