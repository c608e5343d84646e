"""Every example of issue 18 ("hostile input, honest failure"), each as it must now behave:
one line and exit 2, or the failed status with its report (exit 3).

GIVEN the input the issue names, WHEN the CLI (in this process, ``_hostile_corpus.outcome``)
or the Python API reads it, THEN the outcome the issue asks for.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _hostile_corpus import outcome, problems

from standoff.campaign import DASK_CONNECT_TIMEOUT_S
from standoff.scenarios.claims import RUN_FAILED, evaluate
from standoff.scenarios.registry import load_scenario
from standoff.scenarios.runner import run

CH3 = "ch3.s1"


def _one_line(argv, *needles):
    code, err = outcome(argv)
    assert problems([argv]) == [], err
    assert code == 2 and len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, err
    return err


# --- a failed run is never reported as passing ----------------------------------------------------
@pytest.mark.parametrize("override, needle", [
    ("uavs[0].position=[1e300, 0.0]", "uavs[0].position[0]: 1e+300 is not <= 10000000"),
    ("guidance.standoff_radius=1e300", "guidance.standoff_radius: 1e+300 is not <= 10000000"),
    ("duration=0.005", "duration: 0.005 is not >= dt = 0.01 s"),
    ("duration=1e-9", "duration: 1e-09 is not >= dt"),
])
def test_starts_that_would_fail_at_t0_are_refused(override, needle, tmp_path):
    _one_line(["run", CH3, "--set", override, "--out", str(tmp_path / "o")], needle)
    assert not (tmp_path / "o").exists()


def test_a_run_failing_on_the_guard_is_reported_failed(tmp_path):
    # GIVEN a valid but numerically unstable scenario: a heading-rate lag k5 = 1e7 1/s, so
    # dt k5 = 1e5 is far outside RK4's stability region and the state overflows within a
    # fraction of a second; WHEN it runs, THEN exit 3 naming run, UAV, time and state, null
    # metrics, the claims "not measurable (run failed)", and no sample after the stop.
    out = tmp_path / "o"
    code, err = outcome(["run", CH3, "--set", "uav.heading_rate_lag=1e7", "--out", str(out),
                         "--no-plots"])
    assert code == 3
    assert "standoff: error: ch3.s1: run 0 failed: non-finite state at t = " in err
    assert ", UAV 1, state {'x_r': " in err
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "non-finite state" and m["failure"]["uav"] == 0
    stop = m["failure"]["time_s"]
    assert 0.0 < stop < 300.0
    assert m["uavs"][0]["final_distance_error_m"] is None and m["max_final_distance_error_m"] is None
    rows = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1, ndmin=2)
    # recording ends at the stop: every sample before it, 0.01 s apart from t = 0, each real
    assert rows[-1, 0] < stop and rows.shape[0] == int(round(stop / 0.01))
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    distance = rows[:, header.index("distance_uav1 [m]")]
    assert np.all(distance > 0.0)                       # no fabricated all-zero rows


def test_failed_run_claims_are_not_measurable_and_never_pass():
    sc = load_scenario(CH3, ["uav.heading_rate_lag=1e7"])
    srun = run(sc)
    assert srun.failed
    results = evaluate(sc, srun.metrics)
    assert results and all(r.verdict == RUN_FAILED and not r.holds for r in results)


def test_zero_step_run_through_the_api_is_failed():
    # model_copy does not validate: a duration below dt reaches the simulator, which runs no
    # step. The run is failed ("no step simulated"), never "completed" with claims passing.
    sc = load_scenario(CH3).model_copy(update={"duration": 1e-9})
    srun = run(sc)
    assert srun.metrics["status"] == "no step simulated" and srun.failed
    assert {r.verdict for r in evaluate(sc, srun.metrics)} == {RUN_FAILED}


def test_seeking_failure_reads_the_seeking_failure_record():
    # The seeking simulator names the failure time "time" (tracking: "time_s"); both are read.
    sc = load_scenario("ch6.s1", ["duration=2.0"])
    bad = [sc.uavs[0].model_copy(update={"position": (float("nan"), 0.0)}), *sc.uavs[1:]]
    srun = run(sc.model_copy(update={"uavs": bad}))
    assert srun.failed and srun.failure["uav"] == 0
    assert srun.failure["time_s"] == 0.0                 # the guard checks the initial state
    assert srun.metrics["level_error_rms"] is None


# --- no traceback on bad input ---------------------------------------------------------------------
def test_tracebacks_of_the_issue_are_one_line(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 100000)
    _one_line(["check", CH3, "--set", "uav.airspeed=1e300"], "uav.airspeed: 1e+300 is not <= 10000000")
    _one_line(["check", CH3, "--set", "kind=[]"], "kind: list is not one of ['fdm', 'seeking', 'tracking']")
    _one_line(["check", str(deep)], "nested deeper than the parser's stack")
    _one_line(["run", CH3, "--set", "record_rate_hz=1e-300", "--out", str(tmp_path / "o")],
              "record_rate_hz: 1e-300 is not within [1 / duration, 1 / dt]")
    assert not (tmp_path / "o").exists()


def test_out_under_a_file_or_unusable(tmp_path):
    (tmp_path / "f").write_text("x")
    _one_line(["run", CH3, "--out", str(tmp_path / "f" / "sub")], "is not a directory")
    _one_line(["run", CH3, "--out", "/proc/standoff-out"], "--out /proc/standoff-out")
    _one_line(["run", CH3, "--out", str(tmp_path / "a\0b")], "--out")


@pytest.fixture
def unwritable(tmp_path):
    """A folder the test's user cannot write into: mode 0500, and for root (who writes through
    modes, as CI does) immutable too (chattr +i), undone after the test."""
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    if os.geteuid() != 0:
        yield ro
        return
    try:
        made = subprocess.run(["chattr", "+i", str(ro)], capture_output=True, text=True)
        failure = made.stderr if made.returncode else None
    except OSError as err:                      # no chattr (e2fsprogs) on this machine
        failure = str(err)
    if failure is not None:
        pytest.skip(f"root writes into read-only folders, and chattr +i failed: {failure}")
    try:
        yield ro
    finally:
        subprocess.run(["chattr", "-i", str(ro)], check=True)


def test_out_in_an_unwritable_folder(unwritable):
    _one_line(["run", CH3, "--out", str(unwritable / "o")], "is not writable")
    assert not any(unwritable.iterdir())


def test_mc_csv_with_a_huge_cell_or_run_id(tmp_path):
    huge = tmp_path / "huge.csv"
    huge.write_text("x,y,psi\n" + "1" * 200000 + ",0,0\n")
    _one_line(["mc", CH3, "--initial", str(huge), "--out", str(tmp_path / "o")], "row 2: not valid CSV")
    big_id = tmp_path / "id.csv"
    big_id.write_text("run,x,y,psi\n99999999999999999999,400,0,0\n")
    _one_line(["mc", CH3, "--initial", str(big_id), "--out", str(tmp_path / "o")],
              "column run: '99999999999999999999' is not a whole number in [0, 9223372036854775807]")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("manifest", ["[1, 2, 3]", '"text"', "null", "{", "[" * 100000])
def test_resume_with_a_manifest_of_the_wrong_shape(tmp_path, manifest):
    (tmp_path / "i.csv").write_text("x,y,psi\n400,0,0\n")
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "campaign.json").write_text(manifest)
    _one_line(["mc", CH3, "--initial", str(tmp_path / "i.csv"), "--out", str(tmp_path / "o"),
               "--resume", "--set", "duration=0.1"], "--resume:", "campaign.json")


@pytest.mark.parametrize("address, rule", [
    ("tcp://127.0.0.1:9", "no Dask scheduler answered within 4 s (Connection refused)"),
    ("127.0.0.1:9", "no Dask scheduler answered within 4 s (Connection refused)"),
    ("not an address", "is not an address"), ("tcp://", "is not an address"),
    ("::::", "is not an address"), ("tcp://256.0.0.1:99999", "is not an address"),
    ("tcp://[::1]:0", "is not an address")])
def test_dask_address_where_nothing_listens(address, rule):
    # One line naming the address; the connection attempt gives up after
    # DASK_CONNECT_TIMEOUT_S (< 10 s; measured: docs/reliability.md). In a subprocess: a
    # distributed Client keeps threads of its own.
    pytest.importorskip("distributed")
    assert DASK_CONNECT_TIMEOUT_S < 10.0
    proc = subprocess.run([sys.executable, "-m", "standoff.cli", "verify", "thm3.1", "--runs", "4",
                           "--dask", address], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.splitlines()) == 1
    assert proc.stderr.startswith(f"standoff: error: --dask {address}: {rule}")


# --- silent acceptance -----------------------------------------------------------------------------
@pytest.mark.parametrize("override, needle", [
    ('uav.airspeed="20"', "uav.airspeed: '20' is not a valid number"),
    ("guidance.standoff_radius=true", "guidance.standoff_radius: True is not a valid number"),
    ('claims[1].metric="uavs[0].final_distance_eror_m"',
     "claims[1].metric: 'uavs[0].final_distance_eror_m' is not a metric of this scenario "
     "(did you mean 'uavs[0].final_distance_error_m'?)"),
    ('claims[1].value="small"', "claims[1].value: 'small' is not a number"),
    ("claims[1].value=true", "claims[1].value: True is not a number"),
    ('claims[1].metric="uavs[5].settle_time_s"', "claims[1].metric: 'uavs[5].settle_time_s' is not a metric"),
    ('claims[1].metric="uavs[0].airspeed_range_m_s"', "names an array of 2 values"),
    ("uavs[0]]].heading=0", "key part 'uavs[0]]]' is not name or name[index]"),
    ("seed=true", "seed: True is not a valid integer"),
    ("seed=1.0", "seed: 1.0 is not a valid integer"),
    ("n_uavs=1001", "n_uavs: 1001 is not <= 1000"),
])
def test_silently_accepted_inputs_are_refused(override, needle):
    _one_line(["check", CH3, "--set", override], needle)


def test_twenty_thousand_uavs(tmp_path):
    text = load_scenario_text() + "".join("\n[[uavs]]\nposition = [10.0, 0.0]\n" for _ in range(20000))
    (tmp_path / "many.toml").write_text(text)
    _one_line(["check", str(tmp_path / "many.toml")], "uavs: has 20001 items, more than the limit of 1000")


def load_scenario_text():
    from standoff.scenarios.registry import shipped

    return shipped()[CH3].read_text()


def test_verify_out_non_empty_is_refused_before_any_campaign(tmp_path, monkeypatch):
    import standoff.verify.records as records

    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "keep.txt").write_text("x")
    monkeypatch.setattr(records, "run_claims", lambda *a, **k: pytest.fail("a campaign ran"))
    _one_line(["verify", "thm3.1", "--out", str(tmp_path / "o")], "directory is not empty (use --force")
    assert (tmp_path / "o" / "keep.txt").read_text() == "x"


# --- memory ----------------------------------------------------------------------------------------
def test_a_recording_past_the_budget_is_refused_with_the_rate_that_fits(tmp_path):
    # duration 5e5 s at dt 0.01: (5e7 + 1) samples x 26 channels x 8 B = 9918.2 MiB > 512 MiB.
    # The rate that fits: 512 MiB / (26 x 8 B) = 2 581 110 samples -> every 20th step -> 5 Hz.
    err = _one_line(["check", CH3, "--set", "duration=500000"],
                    "the recording would take 9918.2 MiB, more than the budget of 512 MiB",
                    "set record_rate_hz <= 5 ")
    assert "--decimate" in err
    _one_line(["run", CH3, "--set", "duration=500000", "--out", str(tmp_path / "o")], "9918.2 MiB")
    assert not (tmp_path / "o").exists()


def test_decimate_fits_the_recording_into_the_budget(tmp_path):
    # 1 MiB budget: 1 MiB / (26 channels x 8 B) = 5041 samples; ch3.s1 has 30 000 steps ->
    # every 6th step (30 000 // 6 + 1 = 5001 samples), record_rate_hz = 1 / 0.06 = 16.6667 Hz.
    out = tmp_path / "o"
    code, err = outcome(["run", CH3, "--recording-budget", "1", "--decimate", "--no-plots",
                         "--out", str(out)])
    assert code == 0, err
    assert "recording decimated to record_rate_hz = 16.6667 Hz" in err
    assert len((out / "timeseries.csv").read_text().splitlines()) == 1 + 5001


def test_check_dev_zero_is_not_read():
    _one_line(["check", "/dev/zero"], "/dev/zero: is not a regular file")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs")
def test_check_a_fifo_is_not_opened(tmp_path):
    os.mkfifo(tmp_path / "pipe.toml")           # opening it for reading would block forever
    _one_line(["check", str(tmp_path / "pipe.toml")], "is not a regular file")


def test_check_an_oversized_file(tmp_path):
    (tmp_path / "big.toml").write_bytes(b"#" * (2 << 20))
    _one_line(["check", str(tmp_path / "big.toml")], "2097152 bytes is larger than the limit of 1048576 bytes")


# --- files -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_output_files_follow_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        code, err = outcome(["run", CH3, "--set", "duration=1.0", "--out", str(tmp_path / "o")])
    finally:
        os.umask(old)
    assert code == 0, err
    files = sorted(Path(tmp_path / "o").iterdir())
    assert files and {f.stat().st_mode & 0o777 for f in files} == {mode}


@pytest.mark.parametrize("reply", [b"HTTP/1.1 400 Bad Request\r\n\r\n", b"",
                                   b"\x01" + b"\x00" * 15 + b"\x05" + b"\x00" * 7 + b"abcde"])
def test_dask_address_of_a_service_that_is_not_dask(reply):
    # GIVEN a TCP service that answers in another protocol (or hangs up), THEN one line, exit 2
    # (distributed fails inside its frame parser with MemoryError, struct.error, ...).
    import socket
    import threading

    pytest.importorskip("distributed")
    server = socket.create_server(("127.0.0.1", 0))

    def answer():
        while True:
            try:
                conn, _ = server.accept()
                conn.sendall(reply)
                conn.close()
            except OSError:
                return

    threading.Thread(target=answer, daemon=True).start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    try:
        proc = subprocess.run([sys.executable, "-m", "standoff.cli", "verify", "thm3.1", "--runs",
                               "4", "--dask", address], capture_output=True, text=True, timeout=120,
                              env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    finally:
        server.close()
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert len(proc.stderr.splitlines()) == 1 and proc.stderr.startswith(f"standoff: error: --dask {address}: ")


def test_a_seeking_file_without_its_kind_is_one_line(tmp_path):
    # Found by `make fuzz`: without `kind`, a seeking file was read as tracking, one unknown-key
    # line per seeking parameter (21 lines). Its keys are all seeking keys: one line saying so.
    import tomllib

    import tomli_w

    from standoff.scenarios.registry import shipped

    data = tomllib.loads(shipped()["ch6.s1"].read_text())
    del data["kind"]
    (tmp_path / "nokind.toml").write_text(tomli_w.dumps(data))
    _one_line(["check", str(tmp_path / "nokind.toml")],
              "kind: required key missing; the keys are mostly those of kind 'seeking' (add kind = \"seeking\")")


def test_a_csv_header_with_line_breaks_stays_on_its_lines(tmp_path):
    # Found by `make fuzz`: a quoted header cell holding a carriage return split the error line.
    (tmp_path / "q.csv").write_text('"\n\r,0\n')
    code, err = outcome(["mc", CH3, "--initial", str(tmp_path / "q.csv"), "--out", str(tmp_path / "o")])
    assert problems([["mc", CH3, "--initial", str(tmp_path / "q.csv"), "--out", str(tmp_path / "o")]]) == []
    assert code == 2 and len(err.splitlines()) == 2, err


@pytest.mark.parametrize("level", ["1e-300", "5e-324", "1e-7"])
def test_a_seeking_level_below_float_range_is_refused(level):
    # Found by `make fuzz`: desired_level = 1e-300 made artanh(1 - f_d / f_max) = artanh(1.0)
    # a math domain error in the assumption check (f_max = 800 fu: 1e-9 f_max = 8e-7 fu).
    _one_line(["check", "ch6.s1", "--set", f"desired_level={level}"], "is not >= 1e-09 f_max = 8e-07 fu")


@pytest.mark.parametrize("beta", ["1e-12", "1e-300"])
def test_a_tanh_level_beyond_float_range_is_no_traceback(beta):
    # Found by sweeping every seeking parameter to 1e-300 ... 1e7: with beta = 1e-12 the level
    # radius (artanh(1 - f_d/f_max) / alpha)^(1/beta) overflows; it is then unknown (None).
    code, err = outcome(["check", "ch6.s1", "--set", f"beta={beta}"])
    assert problems([["check", "ch6.s1", "--set", f"beta={beta}"]], allowed=(0, 2)) == [], err
