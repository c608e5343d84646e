"""The guidance node against the loopback peer (``_peer``): messages, rates, ACKs, time-outs and
the hand-back to LOITER. Every test is bounded by the peer's wall limit and the node's time-outs."""

import json
import math

import numpy as np
import pytest

pytest.importorskip("pymavlink")

from _peer import MODE, ORIGIN, Peer, mavlink  # noqa: E402

from standoff.cli import main  # noqa: E402
from standoff.control.law import HeadingLaw  # noqa: E402
from standoff.mavlink.cli import flight_metrics  # noqa: E402
from standoff.mavlink.link import ROLL_ONLY_TYPE_MASK, CommandError, Link, LinkError  # noqa: E402
from standoff.mavlink.node import (GRAVITY, GuidanceNode, NodeConfig,  # noqa: E402
                                   RemoteTarget, Telemetry, VelocityObserver, VirtualTarget,
                                   prepare)
from standoff.scenarios.registry import load_scenario  # noqa: E402

FAST = NodeConfig(ack_timeout_s=1.0, link_timeout_s=1.0, arm_timeout_s=10.0,
                  takeoff_timeout_s=20.0)
SC = load_scenario("ch3.s1")


def connect(peer):
    link = Link(peer.url, heartbeat_timeout=10.0)
    telemetry = Telemetry(link.system)
    link.on_message = telemetry.update
    return link, telemetry


def fly(peer, duration, scenario=SC, config=FAST):
    """prepare() then guide ``duration`` s of the peer's time around ch3.s1's virtual target."""
    link, telemetry = connect(peer)
    frame = prepare(link, telemetry, scenario.uav.airspeed, config)
    target = VirtualTarget(tuple(-p for p in scenario.uavs[0].position),
                           tuple(scenario.world.target_velocity), telemetry.time_ms)
    node = GuidanceNode(link, telemetry, scenario, scenario.control.law,
                        scenario.control.law_params.row(), target, frame, config)
    flight = node.run(duration)
    link.close()
    return flight


def roll_of(msg):
    q = msg.q
    return math.atan2(2 * (q[0] * q[1] + q[2] * q[3]), 1 - 2 * (q[1] ** 2 + q[2] ** 2))


def loiter_requested(peer):
    return any(m.param2 == MODE["LOITER"] for m in peer.commands(mavlink.MAV_CMD_DO_SET_MODE))


def test_roll_only_mask_as_arduplane_reads_it():
    # GIVEN ArduPlane's GUIDED handler: it inverts the mask and keeps bits 0-2 and 7
    attitude_mask = (ROLL_ONLY_TYPE_MASK ^ 0xFF) & 0b10000111
    # THEN roll alone is taken (bit 0), pitch and yaw are not forced, and throttle is ignored
    assert attitude_mask == 0b00000001
    assert ROLL_ONLY_TYPE_MASK & mavlink.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE


def test_guided_flight_messages_rates_and_convergence():
    with Peer(wall_limit=120.0) as peer:
        flight = fly(peer, duration=150.0)
    assert flight.status == "completed"
    # the telemetry streams were requested, GUIDED set, the airspeed, then LOITER at the end
    asked = {int(m.param1) for m in peer.commands(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL)}
    assert asked == {33, 30, 74, 168}
    assert [m.param2 for m in peer.commands(mavlink.MAV_CMD_DO_CHANGE_SPEED)] == [20.0]
    modes = [int(m.param2) for m in peer.commands(mavlink.MAV_CMD_DO_SET_MODE)]
    assert modes == [MODE["GUIDED"], MODE["LOITER"]]
    targets = [m for _, m in peer.of_type("SET_ATTITUDE_TARGET")]
    # 10 Hz on the autopilot's clock: every 100 ms of time_boot_ms (the peer steps 20 ms)
    stamps = np.array([m.time_boot_ms for m in targets])
    assert set(np.diff(stamps)) == {100}
    assert len(targets) == 1501
    rolls = np.array([roll_of(m) for m in targets])
    roll_max = math.atan(20.0 * SC.uav.max_heading_rate / GRAVITY)   # 45.6 deg at w_max
    assert all(m.type_mask == ROLL_ONLY_TYPE_MASK for m in targets)
    assert np.isfinite(rolls).all() and np.abs(rolls).max() <= roll_max + 1e-6
    # the peer flies the thesis's kinematics: the orbit converges, tail |r - r_d| < 2 % r_d = 8 m
    c = flight.columns()
    tail = c["t"] >= 120.0
    assert np.abs(c["distance"][tail] - 400.0).mean() < 8.0
    # the peer turns at g tan(phi) / V: the measured turn rate per bank is 1 (finite differences
    # of the heading at 10 Hz against the bank of the same tick: within 3 %)
    assert flight_metrics(flight, 400.0)["turn_rate_per_bank_ratio"] == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize("node_k, tail_error", [(1.0, (20.0, 60.0)), (0.7, (0.0, 8.0))])
def test_an_aircraft_turning_less_per_bank(node_k, tail_error):
    # GIVEN an aircraft turning 30 % less per degree of bank than g tan(phi) / V, as SITL's
    # plane measured in docs/flying.md: a coordinated-turn bank (K = 1) orbits outside r_d,
    # the measured K = 0.7 brings the tail error back within 2 % of r_d
    with Peer(turn_rate_per_bank=0.7, wall_limit=120.0) as peer:
        flight = fly(peer, 150.0, config=FAST.model_copy(update={"turn_rate_per_bank": node_k}))
    m = flight_metrics(flight, 400.0)
    assert m["turn_rate_per_bank_ratio"] == pytest.approx(0.7, abs=0.03)
    assert tail_error[0] <= m["final_distance_error_m"] < tail_error[1]


def test_velocity_observer_at_the_guidance_rate_finds_T():
    # GIVEN a straight flight (v = 20 m/s, psi = 0.3) relative to a target with T = (3, -2) m/s,
    # measured at 10 Hz: the observer (3.27)-(3.28) with Table 3.1's gains, Euler-stepped at the
    # ticks, converges (linearised: s^2 + k3 s + gamma T* = s^2 + 0.5 s + 0.5, 0.35 damped)
    obs = VelocityObserver(position_gain=0.5, adaptation_gain=0.05, velocity_bound=10.0)
    v, psi, (tx, ty), dt = 20.0, 0.3, (3.0, -2.0), 0.1
    for k in range(600):
        t = k * dt
        estimate = obs.estimate(v, psi, 10.0 + (v * math.cos(psi) - tx) * t,
                                (v * math.sin(psi) - ty) * t, 0.0 if k == 0 else dt)
    assert estimate == pytest.approx((tx, ty), abs=0.05)


def test_refused_mode_change_is_an_error():
    refused = {mavlink.MAV_CMD_DO_SET_MODE: mavlink.MAV_RESULT_DENIED}
    with Peer(results=refused) as peer, pytest.raises(CommandError) as err:
        fly(peer, duration=1.0)
    assert str(err.value) == "MAV_CMD_DO_SET_MODE refused: MAV_RESULT_DENIED"


def test_missing_ack_times_out():
    silent = {mavlink.MAV_CMD_DO_CHANGE_SPEED: None}
    with Peer(results=silent) as peer, pytest.raises(CommandError) as err:
        fly(peer, duration=1.0)
    assert str(err.value) == "MAV_CMD_DO_CHANGE_SPEED: no COMMAND_ACK within 1 s"
    assert not peer.of_type("SET_ATTITUDE_TARGET")            # never guided


def test_takeoff_retries_arming_until_the_prearm_checks_pass():
    with Peer(armed=False, mode="MANUAL", altitude=0.0, refuse_arming=2) as peer:
        flight = fly(peer, duration=2.0)
    assert flight.status == "completed"
    assert len(peer.commands(mavlink.MAV_CMD_COMPONENT_ARM_DISARM)) == 3
    modes = [int(m.param2) for m in peer.commands(mavlink.MAV_CMD_DO_SET_MODE)]
    assert modes == [MODE["TAKEOFF"], MODE["GUIDED"], MODE["LOITER"]]
    assert flight.columns()["altitude"].min() >= FAST.takeoff_altitude_m


def test_lost_link_hands_back_to_loiter():
    with Peer(silent_after_ms=20_000) as peer:
        flight = fly(peer, duration=60.0)
    assert flight.status == "handed back: lost link: no telemetry for 1 s"
    assert loiter_requested(peer)
    # the peer went silent: the mode change could not be confirmed, and that is logged
    assert flight.events[-1]["event"].startswith("LOITER not confirmed")


def test_stale_position_hands_back():
    with Peer(position_until_ms=20_000) as peer:
        flight = fly(peer, duration=60.0)
    assert flight.status.startswith("handed back: stale position")
    assert loiter_requested(peer)
    stamps = [m.time_boot_ms for _, m in peer.of_type("SET_ATTITUDE_TARGET")]
    assert max(stamps) < 20_000 + 1000 * FAST.stale_position_s   # nothing after the limit


NAN_LAW = '''
import math
import numba as nb
from standoff.control.law import COMMAND_SIGNATURE, HeadingLaw

@nb.njit(COMMAND_SIGNATURE)
def command(obs, prm):
    return math.nan if obs.time > 2.0 else 0.1

LAW = HeadingLaw(name="nan_after_2s", command=command)
'''


def test_non_finite_law_output_hands_back_and_sends_no_nan(tmp_path):
    path = tmp_path / "nan_law.py"
    path.write_text(NAN_LAW)
    sc = load_scenario("ch3.s1", [f'control.heading_law="{path}:LAW"'])
    with Peer() as peer:
        flight = fly(peer, duration=30.0, scenario=sc)
    assert flight.status == "handed back: law nan_after_2s gave a non-finite command (nan)"
    rolls = [roll_of(m) for _, m in peer.of_type("SET_ATTITUDE_TARGET")]
    assert len(rolls) >= 20 and np.isfinite(rolls).all()
    assert loiter_requested(peer)


def test_leaving_guided_stops_the_node():
    with Peer(mode_change=(25_000, "FBWA")) as peer:
        flight = fly(peer, duration=60.0)
    assert flight.status == f"left GUIDED: autopilot in mode {MODE['FBWA']}"
    assert not loiter_requested(peer)          # the pilot's mode is left alone


def test_remote_target_is_another_system_by_its_position():
    # GIVEN a GLOBAL_POSITION_INT of system 2, 110.9 m north of the origin, moving east at 3 m/s
    frame, sender = ORIGIN, mavlink.MAVLink(None, srcSystem=2)
    msg = sender.global_position_int_encode(0, round((ORIGIN.latitude + 1e-3) * 1e7),
                                            round(ORIGIN.longitude * 1e7),
                                            round(ORIGIN.altitude * 1e3), 0, 0, 300, 0, 0)
    received = mavlink.MAVLink(None).decode(bytearray(msg.pack(sender)))
    telemetry = Telemetry(system=1)
    telemetry.update(received)
    assert telemetry.position is None                  # not the aircraft's own
    x, y, vx, vy = RemoteTarget(2).state(telemetry, frame)
    assert (x, y, vx, vy) == pytest.approx((0.0, 110.9, 3.0, 0.0), abs=0.1)
    assert RemoteTarget(3).state(telemetry, frame) is None


def test_no_heartbeat_is_a_link_error():
    with Peer(silent_after_ms=0) as peer, pytest.raises(LinkError) as err:
        Link(peer.url, heartbeat_timeout=0.5)
    assert str(err.value) == f"no autopilot heartbeat on {peer.url} within 0.5 s"


def test_fly_command_writes_flown_and_kinematic_figures(tmp_path, capsys):
    with Peer(wall_limit=600.0) as peer:       # the kinematic run may compile first
        code = main(["fly", "ch3.s1", "--mavlink", peer.url, "--duration", "20",
                     "--out", str(tmp_path / "out"), "--no-plots"])
    assert code == 0
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["status"] == "completed" and metrics["law"] == "saturated"
    assert metrics["flown"]["duration_s"] == pytest.approx(20.0, abs=0.1)
    assert metrics["flown"]["guidance_rate_hz"] == pytest.approx(10.0, abs=0.1)
    assert metrics["kinematic"]["settle_time_s"] is None or metrics["kinematic"]["settle_time_s"] > 0
    header = (tmp_path / "out" / "timeseries.csv").read_text().splitlines()[0]
    assert header.startswith("t [s],x [m],y [m]")
    assert (tmp_path / "out" / "kinematic" / "timeseries.csv").is_file()


def test_fly_compiles_the_law_before_it_connects(tmp_path, monkeypatch, capsys):
    # a command compiles on its first call from Python: seconds, cold, at the first tick in
    # GUIDED, unless the command compiles the law first
    events = []
    monkeypatch.setattr(HeadingLaw, "compile", lambda law: events.append(f"compile {law.name}"))

    def refused(url):
        events.append("connect")
        raise LinkError("refused")
    monkeypatch.setattr("standoff.mavlink.cli.Link", refused)
    assert main(["fly", "ch3.s1", "--mavlink", "tcp:127.0.0.1:5760", "--law", "gvf",
                 "--duration", "1", "--out", str(tmp_path / "out"), "--no-plots"]) == 1
    assert events == ["compile gvf", "connect"]


@pytest.mark.parametrize("argv, message", [
    (["--mavlink", "http://x"], "is not a MAVLink connection"),
    (["--mavlink", "tcp:127.0.0.1:5760", "--law", "nope"], "'nope' is not a registered law"),
    (["--mavlink", "tcp:127.0.0.1:5760", "--guidance-rate", "0.1"], "--guidance-rate 0.1:"),
    (["--mavlink", "tcp:127.0.0.1:5760", "--turn-rate-per-bank", "0"], "--turn-rate-per-bank 0:"),
    (["--mavlink", "tcp:127.0.0.1:5760", "--target-start", "91,0"], "latitude within +-90"),
])
def test_bad_input_is_one_line_and_exit_2(argv, message, tmp_path, capsys):
    assert main(["fly", "ch3.s1", "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
