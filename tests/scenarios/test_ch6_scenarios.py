"""Chapter-6 scenarios (ch6.s1-s3, §6.4, Table 6.1) as scenario files: loading, lossless
round trip, ``standoff check`` / ``run`` through the CLI, the claims at full duration (the
verdicts the analysis found, including the one the thesis's values do not reproduce) and
malformed seeking files.

Full-duration runs come from the session cache of ``conftest.scenario_run`` (2000 s, recorded at
10 Hz, ~1 s each warm).
"""

import json
import math
import tomllib

import pytest
from pydantic import ValidationError

from standoff.cli import main
from standoff.scenarios.registry import shipped
from standoff.scenarios.schema import load, save
from standoff.scenarios.seeking import (SeekingParams, SeekingScenario, follower_orbit_heading_rate,
                                        level_radius, seeking_assumptions)
from standoff.simulation.seeking import SeekingConfig

IDS = ("ch6.s1", "ch6.s2", "ch6.s3")
ISSUE_KEYS = ("level_error_rms", "gradient_error_mean", "final_source_velocity_estimate",
              "formation_radius_error_m", "leader_mean_distance_to_source_m")
FIGURES = {"ch6.s1": ["6.4", "6.5", "6.6"],
           "ch6.s2": ["6.7", "6.8", "6.9", "6.10", "6.11"],
           "ch6.s3": ["6.12", "6.13", "6.14", "6.15", "6.16"]}


def _path(sid):
    return shipped()[sid]


# --- files -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("sid", IDS)
def test_file_loads_with_table_6_1_and_section_6_4_values(sid):
    sc = load(_path(sid))
    assert isinstance(sc, SeekingScenario) and sc.kind == "seeking" and sc.id == sid
    # Table 6.1
    assert (sc.leader_airspeed, sc.follower_airspeed, sc.leader_course_rate, sc.max_heading_rate) \
        == (8.0, 20.0, 0.1, 0.5)
    assert (sc.f_max, sc.desired_level, sc.alpha, sc.beta) == (800.0, 600.0, 1.0 / 1600.0, 1.0)
    assert (sc.saturation_slope, sc.formation_rate_margin, sc.formation_gain) == (50.0, 5.0, 5.0)
    assert sc.source_velocity == (2.0, 4.0) and sc.observer_sign_gain == 0.4
    # §6.4: five UAVs, leader first; source from (0, 0); open values of docs/ch6.md
    assert [u.position for u in sc.uavs] == [(500.0, 600.0), (600.0, 700.0), (600.0, 600.0),
                                             (650.0, 500.0), (700.0, 500.0)]
    assert all(u.heading == pytest.approx(-3.0 * math.pi / 4.0) for u in sc.uavs)
    assert sc.source_initial_position == (0.0, 0.0) and sc.field == "tanh"
    assert (sc.duration, sc.dt, sc.observer_linear_gain, sc.record_rate_hz) == (2000.0, 0.01, 1.0, 10.0)
    assert "L = 1 /s" in sc.description and "-3 pi/4" in sc.description and "2000 s" in sc.description
    want = {"ch6.s1": (100.0, "off"), "ch6.s2": (100.0, "observer"), "ch6.s3": (50.0, "observer")}[sid]
    assert (sc.formation_radius, sc.velocity_estimation) == want
    assert [f.id for f in sc.figures] == FIGURES[sid]
    assert sc.record_every == 10                       # 10 Hz at dt = 0.01 s


@pytest.mark.parametrize("sid", IDS)
def test_round_trip_same_content(tmp_path, sid):
    # GIVEN a shipped ch6 file, WHEN loaded and saved, THEN the saved TOML parses to the same
    # mapping (no default added) and loads to an equal frozen scenario.
    path = _path(sid)
    sc = load(path)
    save(sc, tmp_path / "s.toml")
    assert tomllib.loads((tmp_path / "s.toml").read_text("utf-8")) == tomllib.loads(
        path.read_text("utf-8"))
    assert load(tmp_path / "s.toml") == sc


def test_fields_map_one_to_one_onto_seeking_config():
    # One set of fields (SeekingParams): the scenario section is SeekingConfig as data.
    assert set(SeekingConfig.model_fields) == set(SeekingParams.model_fields)
    sc = load(_path("ch6.s3"))
    cfg = sc.to_config()
    assert isinstance(cfg, SeekingConfig)
    assert all(getattr(cfg, n) == getattr(sc, n) for n in SeekingParams.model_fields)
    assert cfg.formation_radius == 50.0 and cfg.duration == 2000.0


def test_scenario_is_frozen_and_strict():
    sc = load(_path("ch6.s1"))
    with pytest.raises(ValidationError, match="frozen"):
        sc.formation_radius = 10.0
    with pytest.raises(ValidationError, match="formation_radiuss"):
        SeekingScenario.model_validate(sc.model_dump() | {"formation_radiuss": 1.0})


def test_level_radius_from_the_field():
    # f_max [1 - tanh(alpha r)] = f_d -> r = artanh(1 - 600/800) / alpha = 1600 artanh(1/4)
    # = 1600 x 0.255413 = 408.66 m; the field there is f_d.
    from standoff.models.fields import tanh_field_value

    sc = load(_path("ch6.s2"))
    r = level_radius(sc)
    assert r == pytest.approx(1600.0 * math.atanh(0.25), rel=1e-12)
    assert r == pytest.approx(408.66, abs=0.01)
    assert tanh_field_value(800.0, 1.0 / 1600.0, 1.0, r, 0.0) == pytest.approx(600.0, rel=1e-12)


def test_follower_orbit_heading_rate_and_warnings():
    # On the orbit at psi_i - psi_1 = pi: (v_i + v_1)^2 / (v_i r_c) = 28^2 / 20 / r_c = 39.2 / r_c:
    # 0.392 rad/s at r_c = 100 (< w_max = 0.5), 0.784 at r_c = 50 (> w_max; feasible >= 78.4 m).
    s1, s2, s3 = (load(_path(s)) for s in IDS)
    assert follower_orbit_heading_rate(s2) == pytest.approx(0.392, rel=1e-12)
    assert follower_orbit_heading_rate(s3) == pytest.approx(0.784, rel=1e-12)
    w1, w2, w3 = (seeking_assumptions(s) for s in (s1, s2, s3))
    assert any("follower orbit feasibility" in m and "0.784" in m and "78.4" in m for m in w3)
    assert not any("follower orbit" in m for m in w1 + w2)
    assert all(any("Assumption 6.3" in m for m in w) for w in (w1, w2, w3))   # tanh, beta = 1
    assert any("velocity_estimation = 'off'" in m for m in w1)
    assert not any("'off'" in m for m in w2 + w3)


def test_assumption_6_3_not_flagged_for_a_concave_field():
    # A negative-definite quadratic field satisfies Assumption 6.3: no such warning.
    sc = load(_path("ch6.s2"), ["field=\"quadratic\"", "quadratic_hessian=[-1e-3, 0.0, -2e-3]"])
    assert not any("Assumption 6.3" in m for m in seeking_assumptions(sc))


# --- CLI ---------------------------------------------------------------------------------------
def test_check_passes(capsys):
    paths = [str(_path(s)) for s in IDS]
    assert main(["check", *paths]) == 0
    out, err = capsys.readouterr()
    assert all(f"{p}: ok (ch6.s{k}, seeking)" in out for k, p in enumerate(paths, 1))
    assert "standoff: error" not in err
    assert "ch6.s3: follower orbit feasibility" in err     # named, but not an error


@pytest.mark.parametrize("sid", IDS)
def test_short_run_writes_metrics_and_figures(tmp_path, capsys, sid):
    out = tmp_path / "out"
    assert main(["run", sid, "--set", "duration=50", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["scenario"] == sid and m["duration_s"] == 50.0 and m["status"] == "completed"
    for key in ISSUE_KEYS:
        assert key in m, key
    assert len(m["final_source_velocity_estimate"]) == 2
    assert len(m["formation_radius_error_m"]) == 4 and len(m["uavs"]) == 5
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == sorted("fig" + f.replace(".", "_") + ".png" for f in FIGURES[sid])
    assert all((out / p).stat().st_size > 10_000 for p in pngs)
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert "leader_follower_distance_uav1 [m]" in header and "t [s]" in header


# --- full-duration metrics and claims -----------------------------------------------------------
@pytest.fixture(scope="module")
def ch6(scenario_run):
    return {sid: scenario_run(sid) for sid in IDS}


@pytest.fixture(scope="module")
def verdicts(ch6):
    from standoff.scenarios.runner import claims

    others = {sid: r.metrics for sid, r in ch6.items()}
    return {sid: {c.check.split(" ")[0] + (" ref" if " x " in c.check else ""): c
                  for c in claims(r, others)} for sid, r in ch6.items()}


def test_metrics_reuse_the_kernel(ch6):
    # The headline numbers are the kernel's streaming metrics (every step), not re-derived.
    for srun in ch6.values():
        km, m = srun.result.metrics, srun.metrics
        assert m["level_error_rms"] == float(km["level_error_rms"][0])
        assert m["gradient_error_mean"] == float(km["gradient_error_mean"][0])
        assert m["leader_mean_distance_to_source_m"] == float(km["leader_source_distance_mean_m"][0])
        for i, u in enumerate(m["uavs"][1:]):
            assert u["formation_radius_error_rms_m"] == float(km["formation_radius_error_m"][0, i])
            # mean |e| (10 Hz samples) <= RMS (every step) <= max, up to the sampling (1 %)
            assert u["formation_radius_error_m"] <= 1.01 * u["formation_radius_error_rms_m"]
            assert u["formation_radius_error_rms_m"] <= u["formation_radius_error_max_m"]


def test_headline_numbers(ch6):
    s1, s2, s3 = (ch6[s].metrics for s in IDS)
    # docs/ch6.md: level RMS 72.96 / 2.76 / 13.39 fu; gradient error 0.031 / 0.039 / 0.019 fu/m
    assert s1["level_error_rms"] == pytest.approx(72.96, abs=0.05)
    assert s2["level_error_rms"] == pytest.approx(2.76, abs=0.05)
    assert s3["level_error_rms"] == pytest.approx(13.39, abs=0.05)
    assert s3["gradient_error_mean"] < s2["gradient_error_mean"]
    assert s1["final_source_velocity_estimate"] == [0.0, 0.0]            # not estimated
    vx, vy = s2["final_source_velocity_estimate"]
    assert math.hypot(vx - 2.0, vy - 4.0) < 0.1                           # (1.993, 3.955)
    # s3: followers saturate ~21 % of the time and settle ~70 m from the leader (r_c = 50)
    assert s3["follower_saturated_fraction_max"] == pytest.approx(0.21, abs=0.01)
    assert all(18.0 < e < 21.0 for e in s3["formation_radius_error_m"])
    assert all(e < 2.5 for e in s1["formation_radius_error_m"] + s2["formation_radius_error_m"])
    # leader on the f_d level (408.7 m) with the observer, off it without
    assert s2["leader_mean_distance_to_source_m"] == pytest.approx(408.7, abs=2.0)
    assert s1["leader_distance_to_source_spread_m"] > 10 * s2["leader_distance_to_source_spread_m"]


def test_thesis_claims_verdicts(verdicts):
    v = verdicts
    assert v["ch6.s1"]["formation_radius_relative_error"].verdict == "pass"
    assert v["ch6.s2"]["formation_radius_relative_error"].verdict == "pass"
    assert v["ch6.s1"]["level_error_rms"].verdict == "pass"                      # very large
    assert v["ch6.s1"]["leader_distance_to_source_spread_m"].verdict == "pass"
    lvl = v["ch6.s2"]["level_error_rms ref"]
    assert lvl.verdict == "pass" and lvl.threshold == pytest.approx(0.2 * 72.96, abs=0.02)
    assert v["ch6.s2"]["final_source_velocity_error_m_s"].verdict == "pass"
    assert v["ch6.s2"]["gradient_error_mean"].verdict == "pass"
    assert v["ch6.s2"]["velocity_estimate_error_mean_m_s"].verdict == "pass"
    assert v["ch6.s3"]["gradient_error_mean ref"].verdict == "pass"


def test_s3_level_claim_reported_not_reproduced_with_its_analysis(verdicts):
    # The thesis: "the smaller gradient estimation error results in better level tracking".
    # At its own values s3's level RMS (13.4) is above s2's (2.8): reported, not hidden.
    c = verdicts["ch6.s3"]["level_error_rms ref"]
    assert c.verdict == "not reproduced"
    assert c.measured == pytest.approx(13.39, abs=0.05)
    assert c.threshold == pytest.approx(2.76, abs=0.05)
    for words in ("0.784", "21 %", "70 m", "dead zone", "0.85 m/s", "Assumption 6.3"):
        assert words in c.note, words
    f = verdicts["ch6.s3"]["formation_radius_relative_error"]
    assert f.verdict == "not reproduced" and f.measured == pytest.approx(0.39, abs=0.01)
    assert "infeasible" in f.note


def test_own_claims_region_and_bound(verdicts):
    # (6.35): the level error never leaves its region; (6.27) with the sup-norm holds (loosely);
    # (6.27) read pointwise is left a small fraction of the time (the sign-term dead zone).
    for sid in IDS:
        c = verdicts[sid]["level_error_inside_region_fraction"]
        assert c.verdict == "pass" and c.measured == 1.0
    for sid in ("ch6.s2", "ch6.s3"):
        assert verdicts[sid]["velocity_error_inside_bound_fraction"].verdict == "pass"
        p = verdicts[sid]["velocity_error_inside_pointwise_bound_fraction"]
        assert p.verdict == "not reproduced" and 0.9 < p.measured < 1.0 and "dead zone" in p.note
    assert "velocity_error_inside_bound_fraction" not in verdicts["ch6.s1"]


# --- malformed files ------------------------------------------------------------------------------

def _write(tmp_path, old, new):
    text = _path("ch6.s2").read_text(encoding="utf-8")
    assert old in text, old
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new, 1), encoding="utf-8")
    return str(p)


@pytest.mark.parametrize("old, new, words", [
    ("formation_radius = 100.0", "formation_radiu = 100.0",
     ["unknown key 'formation_radiu'", "did you mean 'formation_radius'"]),
    ("formation_radius = 100.0", "formation_radius = -100.0",
     ["formation_radius:", "-100.0", "is not > 0"]),
    ("follower_airspeed = 20.0", "follower_airspeed = 6.0",
     ["follower_airspeed = 6 m/s is not > leader_airspeed = 8 m/s"]),
    ("desired_level = 600.0", "desired_level = 900.0", ["desired_level = 900 fu is not in (0, f_max)"]),
    ("formation_radius = 100.0", "formation_radius = 100.0\nformation_spacing_margin = 12.0",
     ["formation_spacing_margin = 12 m/s is not < follower_airspeed - leader_airspeed = 12 m/s"]),
    ("formation_radius = 100.0", "formation_radius = 100.0\nformation_spacing_margin = -1.0",
     ["formation_spacing_margin:", "-1.0", "is not >= 0"]),
    ("source_velocity = [2.0, 4.0]", "source_velocity = [6.0, 8.0]",
     ["||source_velocity|| = 10 m/s", "Assumption 6.2"]),
    ('velocity_estimation = "observer"', 'velocity_estimation = "observe"',
     ["velocity_estimation:", "'observe'"]),
    ("heading = -2.356194490192345", 'heading = "north"', ["uavs[0].heading:", "'north'"]),
])
def test_malformed_seeking_file_is_one_line_exit_2(tmp_path, capsys, old, new, words):
    path = _write(tmp_path, old, new)
    assert main(["check", path]) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("standoff: error:")]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_too_few_uavs_is_an_error(tmp_path, capsys):
    # n >= 3 (§6.2.1): the least-squares gradient (6.4) needs two followers at least.
    d = tomllib.loads(_path("ch6.s2").read_text(encoding="utf-8"))
    d["uavs"] = d["uavs"][:2]
    import tomli_w

    p = tmp_path / "two.toml"
    p.write_text(tomli_w.dumps(d), encoding="utf-8")
    assert main(["check", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("standoff: error:") == 1 and "uavs:" in err and "at least 3" in err
