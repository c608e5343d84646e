"""The claims of chapters 3-5 hold at the thesis's own values (each claim is data in its scenario
file; thresholds come from the issue and the thesis's text, not from the code's output)."""

import pytest

from standoff.scenarios.registry import shipped

TRACKING = [sid for sid in shipped() if sid.split(".")[0] in ("ch3", "ch4", "ch5")]


@pytest.fixture(scope="module")
def all_metrics(scenario_run):
    return {sid: scenario_run(sid).metrics for sid in TRACKING}


@pytest.mark.parametrize("sid", TRACKING)
def test_claims_hold(sid, scenario_run, all_metrics):
    from standoff.scenarios.runner import claims

    results = claims(scenario_run(sid), all_metrics)
    assert results, f"{sid} declares no claim"
    failed = [(c.text, c.check, c.measured) for c in results if not c.holds]
    assert not failed, failed


def test_ch3_s1_headline_numbers(scenario_run):
    # issue "Done when": final_distance_error_m < 0.5 m and saturation at the start (Fig. 3.2)
    m = scenario_run("ch3.s1").metrics["uavs"][0]
    assert m["final_distance_error_m"] < 0.5
    assert m["initial_saturation_s"] > 0.0


def test_ch3_s3_observer_converges_and_estimation_helps(scenario_run):
    b = scenario_run("ch3.s3b").metrics["uavs"][0]
    a = scenario_run("ch3.s3a").metrics["uavs"][0]
    assert b["final_velocity_estimate_error_m_s"] < 0.05        # T_hat -> T = (7, 5)
    assert a["max_distance_m"] - a["min_distance_m"] > 100.0    # "varies significantly" without it


def test_ch4_printed_figures(scenario_run):
    # §4.4.1: r_s = 387 m, gamma_d = 1.44 rad, |gamma0| = 1.504 rad (the formula's sign is -)
    m = scenario_run("ch4.s1").metrics
    assert round(m["r_s_m"]) == 387
    assert round(m["gamma_d0_rad"], 2) == 1.44
    assert round(m["gamma0_rad"], 3) == -1.504
    # §4.4.2 prints 0.8522; the formula gives 0.8520 (docs/notes.md)
    assert round(scenario_run("ch4.s2").metrics["gamma0_rad"], 4) == 0.8520
