"""The J3Cub on JSBSim: physics of the inner loops and the thesis's law in short flights."""

import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="the 6-DOF tests need the optional extra standoff[fdm] (jsbsim)")
pytest.importorskip("pymap3d", reason="the 6-DOF tests need the optional extra standoff[fdm] (pymap3d)")

from standoff.analysis.tracking import course_error_decay_rate  # noqa: E402
from standoff.control.registry import HEADING_LAWS  # noqa: E402
from standoff.fdm.aircraft import load_aircraft, shipped_aircraft  # noqa: E402
from standoff.control.actuator import STANDARD_GRAVITY  # noqa: E402
from standoff.fdm.jsbsim_flight import fly_jsbsim, hold_flight  # noqa: E402
from standoff.scenarios.registry import load_scenario  # noqa: E402
from standoff.scenarios.runner import run  # noqa: E402
from standoff.simulation.tracking import initial_poses  # noqa: E402

CALM = ["world.wind_velocity=[0.0,0.0]", "world.target_velocity=[0.0,0.0]"]
J3CUB = load_aircraft("J3Cub")


def _calm(aircraft):
    """fdm.ch3_s1 in calm air flown by ``aircraft`` at its tuning airspeed."""
    return load_scenario("fdm.ch3_s1", CALM + [f'fdm.aircraft="{aircraft}"',
                                               f"uav.airspeed={load_aircraft(aircraft).cruise_airspeed}"])


@pytest.mark.parametrize("aircraft", shipped_aircraft())
def test_held_bank_turns_at_g_tan_phi_over_v(aircraft):
    # GIVEN the bank hold at 20 deg WHEN the turn is steady (after 10 s) THEN the flown heading
    # rate is the coordinated turn's g tan(phi) / V, within 3 %, at the measured phi and V
    phi_cmd = math.radians(20.0)
    f = hold_flight(_calm(aircraft), lambda t: phi_cmd, 25.0)
    steady = f["t"] >= 10.0
    rate = np.polyfit(f["t"][steady], f["heading"][steady], 1)[0]     # d psi / dt [rad/s]
    predicted = -STANDARD_GRAVITY * np.mean(np.tan(f["bank"][steady]) / f["airspeed"][steady])
    assert rate == pytest.approx(predicted, rel=0.03)


@pytest.mark.parametrize("aircraft", shipped_aircraft())
@pytest.mark.parametrize("step_deg", [20.0, -30.0])
def test_bank_step_settles_within_its_designed_time(aircraft, step_deg):
    # GIVEN wings level WHEN the bank command steps at t = 5 s THEN |phi - phi_cmd| stays within
    # 5 % of the step from t = 5 s + bank_hold.settle_time (the aircraft file's design) on
    step, t0 = math.radians(step_deg), 5.0
    design = load_aircraft(aircraft).bank_hold.settle_time
    f = hold_flight(_calm(aircraft), lambda t: step if t >= t0 else 0.0, t0 + design + 5.0)
    settled = f["t"] >= t0 + design
    assert np.all(np.abs(f["bank"][settled] - step) <= 0.05 * abs(step))


@pytest.mark.parametrize("aircraft", shipped_aircraft())
def test_altitude_and_airspeed_are_held_in_a_turn(aircraft):
    # a 25 deg turn loses lift: the altitude hold keeps h within 15 m, the airspeed within 2 m/s
    sc = _calm(aircraft)
    f = hold_flight(sc, lambda t: math.radians(25.0), 40.0)
    after = f["t"] >= 10.0
    assert np.max(np.abs(f["altitude"][after] - sc.fdm.initial_altitude)) <= 15.0
    assert np.max(np.abs(f["airspeed"][after] - sc.uav.airspeed)) <= 2.0


def test_thesis_law_converges_to_r_d_within_the_lemma_3_3_bound():
    # GIVEN a stationary target in calm air, r_d = 450 m, (3.7): w_max = 0.2265 >= 4 v0 / r_d =
    # 0.2222 rad/s, the J3Cub started at r0 = 1.3 r_d heading north (chi_e0 from the flight).
    rd, r0 = 450.0, 585.0
    sc = load_scenario("fdm.ch3_s1", CALM + [f"guidance.standoff_radius={rd}",
                                             f"uavs[0].position=[{r0},0.0]", "duration=110.0"])
    res = run(sc).result
    v0, k = sc.uav.airspeed, sc.control.law_params.gain
    # Lemma 3.3: |tan(chi_e/2)| decays at k2 = min(k/2, v0/r_d): |chi_e| < eps = 0.05 rad after
    # t1 = ln(|tan(chi_e0/2)| / tan(eps/2)) / k2.
    k2 = course_error_decay_rate(k, v0, 0.0, rd)
    chi_e0 = abs(res["course_error"][0, 0, 0])
    t1 = max(math.log(math.tan(0.5 * chi_e0) / math.tan(0.025)), 0.0) / k2
    # On chi_e = 0, (3.1) gives r' = -v0 (r^2 - r_d^2) / (r^2 + r_d^2), whose rate
    # v0 r_d (r + r_d) / (r^2 + r_d^2) / r_d is smallest at r0 on [r_d, r0]: |r - r_d| < 5 % r_d
    # after t2 = ln((r0 - r_d) / (0.05 r_d)) / k_r.
    k_r = v0 * (r0 + rd) / (r0 * r0 + rd * rd)
    t2 = math.log((r0 - rd) / (0.05 * rd)) / k_r
    # The inner loops add their settling time (bank hold) once.
    bound = t1 + t2 + J3CUB.bank_hold.settle_time
    assert bound + 20.0 < sc.duration
    after = res.t >= bound
    assert np.all(np.abs(res["distance"][after, 0, 0] - rd) <= 0.05 * rd)


def test_six_dof_run_writes_both_flights_keys_and_the_fitted_lag():
    sc = load_scenario("fdm.ch3_s1", CALM + ["guidance.standoff_radius=450.0", "duration=40.0"])
    m = run(sc).metrics
    u = m["uavs"][0]
    for key in ("final_distance_error_m", "kinematic_final_distance_error_m", "settle_time_s",
                "kinematic_settle_time_s", "trajectory_rms_difference_m",
                "fitted_heading_rate_lag_per_s", "altitude_excursion_m"):
        assert key in u
    assert m["real_time_factor"] > 0
    # the fitted lag of §3.4.2 explains the flown heading rate better than the ideal unicycle
    # (psi' = u at once), inside the fit's search interval
    assert u["fitted_heading_rate_lag_residual_rad_s"] < u["ideal_heading_rate_residual_rad_s"]
    assert 0.05 < u["fitted_heading_rate_lag_per_s"] < 50.0
    # and the kinematic model given that lag flies closer to the 6-DOF path than the ideal one
    assert u["lagged_trajectory_rms_difference_m"] < u["trajectory_rms_difference_m"]


@pytest.mark.parametrize("law", sorted(n for n, lw in HEADING_LAWS.items() if lw.orbit))
def test_every_orbit_law_holds_the_orbit_on_the_j3cub(law):
    # GIVEN a stationary target in calm air and the J3Cub started on the orbit r = r_d with the
    # orbit's course (counter-clockwise tangent) WHEN each registered orbit law flies it for 40 s
    # THEN it stays on the orbit within 5 % of r_d: the orbit invariance of the kinematic model
    # survives the inner loops (the bank needed, atan(v0^2 / (g r_d)) = 8 deg, is reached in < 1 s).
    # The 6-DOF flight alone: its kinematic twin would compile the engine for each law.
    rd = 450.0
    sc = load_scenario("fdm.ch3_s1", CALM + [f'control.heading_law="{law}"',
                                             f"guidance.standoff_radius={rd}",
                                             f"uavs[0].position=[{rd},0.0]", "duration=40.0"])
    r = fly_jsbsim(sc, initial_poses(sc), progress=False)["distance"][:, 0, 0]
    assert np.all(np.abs(r - rd) <= 0.05 * rd)


def test_the_mean_wind_is_jsbsims_and_closes_the_wind_triangle():
    # GIVEN ch3.s1's wind W = (-5, -2) m/s WHEN the J3Cub flies wings level THEN its ground
    # velocity is V e_psi + W at every sample (zero side-slip start: from t = 0)
    sc = load_scenario("fdm.ch3_s1")
    f = hold_flight(sc, lambda t: 0.0, 10.0)
    air = f["airspeed"][:, None] * np.column_stack([np.cos(f["heading"]), np.sin(f["heading"])])
    drift = f["ground_velocity"] - air
    # the air velocity is V along the heading up to the side-slip: |V beta| <= 0.05 m/s for
    # |beta| <= 0.1 deg, which the side-slip loop holds in straight flight
    assert np.allclose(drift, sc.world.wind_velocity, atol=0.05)


def test_jsbsim_turbulence_is_on_when_asked_and_repeatable_per_seed():
    # GIVEN milspec severity 3 with W20 = 7.7 m/s WHEN the J3Cub flies wings level THEN the
    # bank hold is disturbed (calm air: within 0.2 deg, the propeller's torque at the start;
    # turbulence: beyond 0.4 deg), the same seed flies the same flight and another seed another
    turb = ["fdm.turbulence_severity=3", "fdm.wind_speed_at_6m=7.7"]

    def bank(*extra):
        return hold_flight(load_scenario("fdm.ch3_s1", CALM + list(extra)), lambda t: 0.0, 10.0)["bank"]

    assert np.max(np.abs(bank())) < math.radians(0.2)
    gusty = bank(*turb, "seed=3")
    assert np.max(np.abs(gusty)) > math.radians(0.4)
    np.testing.assert_array_equal(gusty, bank(*turb, "seed=3"))
    assert not np.array_equal(gusty, bank(*turb, "seed=4"))


def test_run_closes_with_the_real_time_factor(tmp_path, capsys):
    from standoff.cli import main

    assert main(["run", "fdm.ch3_s1", "--out", str(tmp_path / "o"), "--no-plots",
                 "--set", "duration=5.0"]) == 0
    assert "x real time" in capsys.readouterr().out


def test_airspeed_hold_recovers_an_off_trim_start():
    # GIVEN a start 4 m/s slow WHEN the airspeed hold flies level THEN V returns to v0 within
    # 0.5 m/s after 30 s, with the altitude held within 15 m
    sc = load_scenario("fdm.ch3_s1", CALM + ["fdm.initial_airspeed=21.0"])
    f = hold_flight(sc, lambda t: 0.0, 45.0)
    after = f["t"] >= 30.0
    assert f["airspeed"][0] == pytest.approx(21.0, abs=0.01)
    assert np.max(np.abs(f["airspeed"][after] - sc.uav.airspeed)) <= 0.5
    assert np.max(np.abs(f["altitude"][after] - sc.fdm.initial_altitude)) <= 15.0


def test_a_law_returning_nan_stops_the_6dof_flight_with_a_failure_record(tmp_path):
    # GIVEN a user's law whose command is NaN WHEN flown THEN the 6-DOF run stops at its first
    # guidance step with status "non-finite state", a failure record, and no fitted lag
    law = tmp_path / "nan_law.py"
    law.write_text(
        "import math\nimport numba as nb\n"
        "from standoff.control.law import COMMAND_SIGNATURE, HeadingLaw\n"
        "@nb.njit(COMMAND_SIGNATURE)\ndef command(obs, prm):\n    return math.nan\n"
        "LAW = HeadingLaw(name='nan_law', command=command, orbit=False)\n")
    srun = run(load_scenario("fdm.ch3_s1", [f'control.heading_law="{law}:LAW"', "duration=5.0"]))
    assert srun.metrics["status"] == "non-finite state"
    assert srun.result.failure[0]["time_s"] == 0.0 and srun.result.failure[0]["uav"] == 0
    assert srun.metrics["uavs"][0]["fitted_heading_rate_lag_per_s"] is None


def test_a_flight_leaves_the_working_folder_and_stdout_alone(tmp_path):
    # GIVEN the c172x, whose JSBSim model file has an <output> to JSBout172B.csv, WHEN it flies
    # in a fresh process from an empty working folder THEN the folder stays empty and JSBSim's
    # start-up banner ("JSBSim Flight Dynamics Model v...") is not printed
    code = ("from standoff.fdm.jsbsim_flight import hold_flight\n"
            "from standoff.scenarios.registry import load_scenario\n"
            "sc = load_scenario('fdm.ch3_s1', ['fdm.aircraft=\"c172x\"', 'uav.airspeed=45.0'])\n"
            "print(len(hold_flight(sc, lambda t: 0.1, 1.0)['t']))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True)
    assert out.stdout.split() == ["121"]          # 1 s at the 120 Hz FDM rate, both ends
    assert list(tmp_path.iterdir()) == []


def test_the_law_is_compiled_before_the_flights_clock_starts(monkeypatch):
    # its wall time (and real-time factor) is the flight's, not a cold compilation's
    import standoff.fdm.jsbsim_flight as jf
    from standoff.control.law import HeadingLaw

    events = []
    monkeypatch.setattr(HeadingLaw, "compile", lambda law: events.append("compile"))
    real = jf.time

    class Clock:
        def perf_counter(self):
            events.append("clock")
            return real.perf_counter()
    monkeypatch.setattr(jf, "time", Clock())
    sc = load_scenario("fdm.ch3_s1", ["duration=0.5"])
    fly_jsbsim(sc, initial_poses(sc), progress=False)
    assert events[:2] == ["compile", "clock"]
