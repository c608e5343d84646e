"""The "6-DOF" section of ``standoff reproduce``: the ``fdm.*`` scenarios flown on JSBSim and on
the kinematic model, side by side: the one-UAV ones by every registered heading law, the
three-UAV one (an hour of three aircraft) by its own law.

A row's verdict says whether the kinematic model predicts the 6-DOF flight: tail errors within
``PREDICTS_TAIL`` of r_d and settle times within ``PREDICTS_SETTLE`` of each other (both None
counts as agreeing); otherwise the reason found (a flight limited by the bank, a late settle).
"""

from .reproduce import add_section, markdown_html

#: |tail error 6-DOF - kinematic| <= this fraction of r_d: the kinematic model predicts the tail.
PREDICTS_TAIL = 0.01
#: |settle 6-DOF / settle kinematic - 1| <= this: the kinematic model predicts the settle time.
PREDICTS_SETTLE = 0.10
#: A 6-DOF flight whose bank command is at the limit more than this fraction of the time is
#: "bank-limited" (the unicycle has no bank limit, only w_max).
BANK_LIMITED = 0.10


def _fmt(x, unit=""):
    return "—" if x is None else f"{x:.3g}{unit}"


def verdict(sc, u):
    """Words for one flight: does the kinematic model predict it, and if not, why."""
    rd = sc.guidance.standoff_radius
    tail_ok = abs(u["final_distance_error_m"] - u["kinematic_final_distance_error_m"]) <= PREDICTS_TAIL * rd
    s6, sk = u["settle_time_s"], u["kinematic_settle_time_s"]
    settle_ok = (s6 is None and sk is None) or (
        s6 is not None and sk is not None and abs(s6 - sk) <= PREDICTS_SETTLE * max(sk, 1e-9))
    if tail_ok and settle_ok:
        return "kinematic predicts it"
    why = []
    if u["bank_limited_fraction"] > BANK_LIMITED:
        why.append(f"bank-limited {100 * u['bank_limited_fraction']:.0f} % of the flight "
                   "(a switching law against the bank loop's lag)")
    if not tail_ok:
        why.append(f"tail error {_fmt(u['final_distance_error_m'])} m vs "
                   f"{_fmt(u['kinematic_final_distance_error_m'])} m")
    if not settle_ok:
        why.append(f"settles at {_fmt(s6, ' s')} vs {_fmt(sk, ' s')}")
    return "kinematic does not predict it: " + "; ".join(why)


def _rows(out_dir, ids):
    """(scenario id, law, (scenario, metrics) or None, note) for every fdm scenario among ``ids``
    (None: all shipped): its own law (the metrics.json ``standoff reproduce`` wrote in
    ``out_dir/<id>/`` when present), and for one-UAV scenarios every other registered law."""
    import json
    from pathlib import Path

    from ..control.registry import HEADING_LAWS
    from ..scenarios.registry import load_scenario, shipped
    from ..scenarios.runner import run

    for sid in (s for s in ids or shipped() if s.startswith("fdm.")):
        own = load_scenario(sid)
        written = Path(out_dir) / sid / "metrics.json"
        laws = list(HEADING_LAWS) if own.uav_count == 1 else [own.control.heading_law]
        for law in laws:
            if law == own.control.heading_law and written.is_file():
                yield sid, law, (own, json.loads(written.read_text())), ""
                continue
            try:
                sc = load_scenario(sid, [f'control.heading_law="{law}"'])
            except ValueError as err:
                yield sid, law, None, f"not accepted by this scenario: {str(err).splitlines()[0]}"
                continue
            yield sid, law, (sc, run(sc).metrics), ""


@add_section
def fdm_section(out_dir, args):
    """(markdown, html) of the 6-DOF section, over the fdm scenarios of ``args.only`` (None: all)."""
    from ..fdm.jsbsim_flight import FdmExtraMissing, require_extra

    head = ("## 6-DOF: the laws on a JSBSim J3Cub against the kinematic prediction\n\n"
            "Each one-UAV `fdm.*` scenario flown by each registered heading law, the three-UAV one "
            "by its own (docs/fdm.md). Tail error: "
            "mean |r − r_d| over the last 20 %; settle: |r − r_d| ≤ 5 % r_d for good; k5: the "
            "heading-rate lag of §3.4.2 fitted to the 6-DOF flight, and the trajectory difference of the "
            "kinematic flight given that lag.\n")
    try:
        require_extra()
    except FdmExtraMissing as err:
        text = head + f"\nNot run: {err}\n"
        return text, markdown_html(text)
    cols = ["scenario", "law", "tail 6-DOF [m]", "tail kinematic [m]", "settle 6-DOF [s]",
            "settle kinematic [s]", "trajectory RMS diff. [m]", "k5 [1/s]",
            "trajectory RMS diff. with k5 [m]", "bank-limited",
            "real time ×", "verdict"]
    md = [head, "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for sid, law, run_, note in _rows(out_dir, args.only):
        if run_ is None:
            cells = [sid, law] + ["—"] * (len(cols) - 3) + [note]
        else:
            sc, m = run_
            u = m["uavs"][0]
            cells = [sid, law, _fmt(u["final_distance_error_m"]),
                     _fmt(u["kinematic_final_distance_error_m"]), _fmt(u["settle_time_s"]),
                     _fmt(u["kinematic_settle_time_s"]), _fmt(u["trajectory_rms_difference_m"]),
                     _fmt(u["fitted_heading_rate_lag_per_s"]),
                     _fmt(u["lagged_trajectory_rms_difference_m"]),
                     f"{100 * u['bank_limited_fraction']:.0f} %", _fmt(m["real_time_factor"]),
                     verdict(sc, u)]
        print(f"6-DOF: {sid} {law}: {cells[-1]}", flush=True)
        md.append("| " + " | ".join(cells) + " |")
    text = "\n".join(md) + "\n"
    return text, markdown_html(text)
