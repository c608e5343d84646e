"""Verdict words of the 6-DOF section of standoff reproduce (no flight needed)."""

from standoff.report.fdm_section import verdict
from standoff.scenarios.registry import load_scenario

SC = load_scenario("fdm.ch3_s1")                       # r_d = 900 m: 1 % of r_d is 9 m


def _u(**kw):
    base = {"final_distance_error_m": 1.0, "kinematic_final_distance_error_m": 0.1,
            "settle_time_s": 116.0, "kinematic_settle_time_s": 118.0, "bank_limited_fraction": 0.0}
    return base | kw


def test_agreeing_flights_are_predicted():
    # |1.0 - 0.1| = 0.9 m <= 9 m and |116 - 118| = 2 s <= 11.8 s
    assert verdict(SC, _u()) == "kinematic predicts it"
    assert verdict(SC, _u(settle_time_s=None, kinematic_settle_time_s=None)) == "kinematic predicts it"


def test_a_limit_cycle_against_the_bank_limit_is_named():
    v = verdict(SC, _u(final_distance_error_m=22.5, settle_time_s=None, bank_limited_fraction=0.36))
    assert v.startswith("kinematic does not predict it")
    assert "bank-limited 36 %" in v and "tail error 22.5 m" in v and "settles at — vs 118 s" in v


def test_without_the_extra_the_section_says_so_in_html(monkeypatch):
    # its markdown goes through Python-Markdown: the backticks are code, not literal marks
    from standoff.fdm import jsbsim_flight
    from standoff.report.fdm_section import fdm_section

    def missing():
        raise jsbsim_flight.FdmExtraMissing("pip install 'standoff[fdm]'")
    monkeypatch.setattr(jsbsim_flight, "require_extra", missing)
    text, page = fdm_section(None, None)
    assert "Not run: pip install 'standoff[fdm]'" in text
    assert page.startswith("<h2>6-DOF: the laws on a JSBSim J3Cub")
    assert "<code>fdm.*</code>" in page and "`" not in page
