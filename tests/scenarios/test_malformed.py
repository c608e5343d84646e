"""Malformed scenario files and overrides through the real CLI: exit 2, one line per problem
naming the field and the rule, never a traceback.

GIVEN a valid scenario (ch3.s1) broken in one way, WHEN ``standoff check`` (or ``run``) reads it,
THEN stderr holds exactly the expected number of ``standoff: error:`` lines, each naming the
path of the bad field, and the exit code is 2.
"""

import re
import subprocess
import sys
import tomllib

import pytest
import tomli_w

from standoff.cli import main
from standoff.scenarios.registry import shipped

BASE = shipped()["ch3.s1"].read_text(encoding="utf-8")


def _sub(old, new, count=1):
    def edit(text):
        assert old in text, old
        return text.replace(old, new, count)
    return edit


def _data(change):
    """Edit the parsed mapping, write it back as TOML."""
    def edit(text):
        d = tomllib.loads(text)
        change(d)
        return tomli_w.dumps(d)
    return edit


def _drop(*path):
    def change(d):
        for k in path[:-1]:
            d = d[k]
        del d[path[-1]]
    return _data(change)


def _put(value, *path):
    def change(d):
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value
    return _data(change)


# (case id, edit of the base text, substrings the single error line must contain)
CASES = [
    ("wrong-type-airspeed", _sub("airspeed = 20.0", 'airspeed = "fast"'), ["uav.airspeed:", "'fast'", "number"]),
    ("wrong-type-seed", _sub("seed = 1", "seed = 1.5"), ["seed:", "integer"]),
    ("wrong-type-section", _put(5, "uav"), ["uav:", "table"]),
    ("wrong-type-uavs", _put(5, "uavs"), ["uavs:", "array"]),
    ("wrong-type-heading", _sub("heading = 1.5707963267948966", 'heading = "north"'),
     ["uavs[0].heading:", "'north'", "aligned"]),
    ("wrong-literal-law", _sub('heading_law = "saturated"', 'heading_law = "saturate"'),
     ["control.heading_law:", "'saturate'"]),
    ("wrong-literal-mode", _sub('mode = "known"', 'mode = "kown"'), ["estimation.mode:", "'kown'"]),
    ("wrong-claim-op", _sub('op = ">"', 'op = "=>"'), ["claims[0].op:", "'=>'"]),
    ("negative-radius", _sub("standoff_radius = 400.0", "standoff_radius = -400.0"),
     ["guidance.standoff_radius:", "-400.0", "is not > 0"]),
    ("zero-heading-rate", _sub("max_heading_rate = 0.5", "max_heading_rate = 0.0"),
     ["uav.max_heading_rate:", "is not > 0"]),
    ("negative-gain", _sub("gain = 0.2", "gain = -0.2"), ["control: laws.saturated.gain:", "-0.2",
                                                          "is not > 0"]),
    ("unknown-law", _sub('heading_law = "saturated"', 'heading_law = "no_such_law"'),
     ["control.heading_law:", "'no_such_law'", "not a registered law"]),
    ("law-file-missing", _sub('heading_law = "saturated"', 'heading_law = "/nonexistent/l.py:LAW"'),
     ["control.heading_law:", "no such file"]),
    ("negative-threat-radius", _put(-1.0, "control", "threat_radius"), ["control.threat_radius:"]),
    ("nan-position", _sub("position = [10.0, 0.0]", "position = [10.0, nan]"),
     ["uavs[0].position[1]:", "finite"]),
    ("nan-airspeed", _sub("airspeed = 20.0", "airspeed = nan"), ["uav.airspeed:", "finite"]),
    ("inf-duration", _sub("duration = 300.0", "duration = inf"), ["duration:", "finite"]),
    ("inf-wind", _sub("wind_velocity = [-5.0, -2.0]", "wind_velocity = [-inf, -2.0]"),
     ["world.wind_velocity[0]:", "finite"]),
    ("nan-claim-value", _sub("value = 0.5", "value = nan"), ["claims[1].value:", "finite"]),
    ("unknown-claim-reference", _sub("value = 0.5", 'reference = "ch9.s9:uavs[0].final_distance_error_m"'),
     ["claims[1].reference:", "no shipped scenario 'ch9.s9'"]),
    ("unknown-top-key", _put(3, "durration"), ["unknown key 'durration'", "did you mean 'duration'"]),
    ("unknown-section-key", _sub("max_heading_rate = 0.5", "max_headingrate = 0.5"),
     ["uav: unknown key 'max_headingrate'", "did you mean 'max_heading_rate'"]),
    ("unknown-list-item-key", _put(1, "uavs", 0, "headng"),
     ["uavs[0]: unknown key 'headng'", "did you mean 'heading'"]),
    ("unknown-figure-key", _put("x", "figures", 2, "colour"), ["figures[2]: unknown key 'colour'"]),
    ("unknown-nested-fault-key", _put({"dropout": {"start": 1.0, "end": 2.0, "gain": 2.0}}, "faults"),
     ["faults.dropout: unknown key 'gain'"]),
    ("unknown-section", _sub("[guidance]", "[guidanse]"),
     ["unknown key 'guidanse'", "did you mean 'guidance'"]),
    ("missing-section", _drop("guidance"), ["guidance: required key missing"]),
    ("missing-uav-section", _drop("uav"), ["uav: required key missing"]),
    ("missing-required-key", _drop("uav", "airspeed"), ["uav.airspeed: required key missing"]),
    ("missing-duration", _drop("duration"), ["duration: required key missing"]),
    ("missing-claim-metric", _drop("claims", 0, "metric"), ["claims[0].metric: required key missing"]),
    ("short-vector", _sub("position = [10.0, 0.0]", "position = [10.0]"),
     ["uavs[0].position:", "missing"]),
    ("long-vector", _sub("position = [10.0, 0.0]", "position = [10.0, 0.0, 1.0]"),
     ["uavs[0].position:", "at most 2"]),
    ("no-uavs", _put([], "uavs"), ["uavs:", "at least 1"]),
    ("dt-zero", _sub("dt = 0.01", "dt = 0.0"), ["dt:", "is not > 0"]),
    ("dt-huge", _sub("dt = 0.01", "dt = 5.0"), ["dt:", "is not <= 1"]),
    ("duration-absurd", _sub("duration = 300.0", "duration = 1e6"), ["duration / dt", "5e7"]),
    ("airspeed-outside-bounds", _put(25.0, "uav", "min_airspeed"), ["uav:", "min_airspeed"]),
    ("fault-window-reversed", _put({"dropout": {"start": 5.0, "end": 1.0}}, "faults"),
     ["faults.dropout:", "must be > start"]),
    ("fault-uav-out-of-range", _put({"uav_loss": {"uav": 3, "time": 1.0}}, "faults"),
     ["faults.uav_loss.uav", "number of UAVs"]),
    ("figure-id-escapes", _sub('id = "3.2"', 'id = "../../x"'), ["figures[0].id:", "'../../x'"]),
    ("figure-id-absolute", _sub('id = "3.2"', 'id = "/etc/passwd"'), ["figures[0].id:"]),
    ("unknown-plot-kind", _sub('plot = "distance"', 'plot = "distanse"'),
     ["figures[3].plot:", "did you mean 'distance'"]),
    ("bad-scenario-id", _sub('id = "ch3.s1"', 'id = "ch3/s1"'), ["id:", "'ch3/s1'"]),
    ("unknown-kind", lambda t: 'kind = "teleport"\n' + t, ["kind:", "'teleport'"]),
    ("toml-not-a-scenario-array", lambda t: t + "\n[[uav]]\nairspeed = 1\n", ["malformed TOML"]),
    ("malformed-toml", _sub("airspeed = 20.0", "airspeed = = 20.0"), ["malformed TOML"]),
    ("malformed-toml-unclosed", _sub("[uav]", "[uav"), ["malformed TOML"]),
    ("duplicate-key", _sub("airspeed = 20.0", "airspeed = 20.0\nairspeed = 21.0"), ["malformed TOML"]),
]


def _check(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.err.splitlines(), out.err


def _assert_one_line(code, lines, err, needles, n_lines=1):
    assert code == 2, err
    assert "Traceback" not in err
    assert len(lines) == n_lines, err
    for line in lines:
        assert line.startswith("standoff: error: "), line
    for needle in needles:
        assert needle in err, (needle, err)


@pytest.mark.parametrize("case, edit, needles", CASES, ids=[c[0] for c in CASES])
def test_malformed_file(tmp_path, capsys, case, edit, needles):
    path = tmp_path / f"{case}.toml"
    path.write_text(edit(BASE), encoding="utf-8")
    code, lines, err = _check(capsys, ["check", str(path)])
    _assert_one_line(code, lines, err, needles)
    assert str(path) in lines[0]          # every line names the file


def test_enough_malformed_cases():
    # The issue asks for at least 30 malformed files; the list above is the evidence.
    assert len(CASES) + len(RAW_CASES) >= 30


RAW_CASES = [
    ("non-utf8", b"id = \"x\"\ntitle = \"\xff\xfe caf\xe9\"\n", ["not UTF-8 text"]),
    ("binary-garbage", bytes(range(256)), ["not UTF-8 text"]),
    ("empty-file", b"", ["required keys missing"]),
]


@pytest.mark.parametrize("case, data, needles", RAW_CASES, ids=[c[0] for c in RAW_CASES])
def test_malformed_bytes(tmp_path, capsys, case, data, needles):
    path = tmp_path / f"{case}.toml"
    path.write_bytes(data)
    code, lines, err = _check(capsys, ["check", str(path)])
    assert code == 2 and "Traceback" not in err
    assert all(line.startswith("standoff: error: ") for line in lines)
    for needle in needles:
        assert needle in err
    if case != "empty-file":
        assert len(lines) == 1


def test_empty_file_names_each_missing_key(tmp_path, capsys):
    # GIVEN an empty file, THEN one line naming every missing required key of the top level:
    # id, title, uav, guidance, uavs, duration.
    path = tmp_path / "empty.toml"
    path.write_text("")
    code, lines, err = _check(capsys, ["check", str(path)])
    assert code == 2
    missing = re.findall(r"\(top level\): required keys missing: (.*)", err)[0].split(", ")
    assert sorted(missing) == ["duration", "guidance", "id", "title", "uav", "uavs"]
    assert len(lines) == 1


def test_directory_instead_of_file(tmp_path, capsys):
    folder = tmp_path / "scenario.toml"
    folder.mkdir()
    code, lines, err = _check(capsys, ["check", str(folder)])
    _assert_one_line(code, lines, err, ["is a directory"])


def test_missing_file(tmp_path, capsys):
    code, lines, err = _check(capsys, ["check", str(tmp_path / "nope.toml")])
    _assert_one_line(code, lines, err, ["no such file"])


def test_unknown_scenario_id(capsys):
    code, lines, err = _check(capsys, ["check", "ch9.s99"])
    _assert_one_line(code, lines, err, ["not a shipped id"])


def test_several_problems_one_line_each(tmp_path, capsys):
    # GIVEN three independent problems in one file, THEN three lines.
    text = _sub("airspeed = 20.0", "airspeed = -20.0")(BASE)
    text = _sub("standoff_radius = 400.0", "standoff_radius = nan")(text)
    text = _sub("gain = 0.2", "gian = 0.2")(text)
    path = tmp_path / "three.toml"
    path.write_text(text)
    code, lines, err = _check(capsys, ["check", str(path)])
    _assert_one_line(code, lines, err, ["uav.airspeed:", "guidance.standoff_radius:",
                                        "control: laws.saturated.gian:"], n_lines=3)


def test_several_files_good_and_bad(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(_sub("dt = 0.01", "dt = -1.0")(BASE))
    code = main(["check", "ch3.s1", str(bad), str(tmp_path / "missing.toml")])
    out = capsys.readouterr()
    assert code == 2
    assert "ch3.s1: ok" in out.out
    assert len(out.err.splitlines()) == 2 and "Traceback" not in out.err


SET_CASES = [
    ("no-equals", "uav.max_heading_rate", ["expected key=value"]),
    ("empty-key", "=3", ["empty key"]),
    ("index-not-number", "uavs[x].heading=0", ["key part 'uavs[x]' is not name or name[index]"]),
    ("index-out-of-range", "uavs[3].heading=0", ["index 3 is out of range"]),
    ("nested-index-out-of-range", "uavs[0].position[2]=1", ["index 2 is out of range"]),
    ("into-a-value", "uav.airspeed.x=1", ["uav.airspeed.x"]),
    ("nan-value", "uav.max_heading_rate=nan", ["not a finite number"]),
    ("inf-value", "guidance.standoff_radius=-inf", ["not a finite number"]),
    ("string-for-number", "uav.max_heading_rate=abc", ["uav.max_heading_rate:", "'abc'"]),
    ("unknown-key", "uav.max_headingrate=0.3", ["uav: unknown key 'max_headingrate'"]),
    ("negative", "guidance.standoff_radius=-1", ["guidance.standoff_radius:"]),
]


@pytest.mark.parametrize("case, item, needles", SET_CASES, ids=[c[0] for c in SET_CASES])
def test_bad_set(capsys, case, item, needles):
    code, lines, err = _check(capsys, ["check", "ch3.s1", "--set", item])
    _assert_one_line(code, lines, err, needles)


def test_run_rejects_bad_set_before_simulating(tmp_path, capsys):
    code, lines, err = _check(capsys, ["run", "ch3.s1", "--out", str(tmp_path / "o"),
                                       "--set", "uavs[7].heading=0"])
    _assert_one_line(code, lines, err, ["index 7 is out of range"])
    assert not (tmp_path / "o").exists()


def test_run_refuses_non_empty_out(tmp_path, capsys):
    # GIVEN an --out folder holding a file, WHEN run without --force, THEN exit 2 before any
    # simulation, and the file is untouched.
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    code, lines, err = _check(capsys, ["run", "ch3.s1", "--out", str(out), "--no-plots"])
    _assert_one_line(code, lines, err, ["not empty", "--force"])
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "mine"


def test_run_refuses_file_as_out(tmp_path, capsys):
    out = tmp_path / "o"
    out.write_text("x")
    code, lines, err = _check(capsys, ["run", "ch3.s1", "--out", str(out), "--no-plots"])
    _assert_one_line(code, lines, err, ["not a directory"])


def test_bad_command_line(capsys):
    code = main(["run"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("standoff: error:")


@pytest.mark.parametrize("argv, needle", [
    (["check", "{bad}"], "uavs[0].position[1]:"),
    (["check", "ch3.s1", "--set", "uavs[9].heading=1"], "index 9 is out of range"),
    (["run", "{bad}", "--out", "{tmp}/o"], "uavs[0].position[1]:"),
])
def test_subprocess_cli(tmp_path, argv, needle):
    # The installed console entry point, as a user runs it: exit status 2, one line, no traceback.
    bad = tmp_path / "bad.toml"
    bad.write_text(_sub("position = [10.0, 0.0]", "position = [10.0, inf]")(BASE))
    argv = [a.format(bad=bad, tmp=tmp_path) for a in argv]
    proc = subprocess.run([sys.executable, "-m", "standoff.cli", *argv], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [ln for ln in proc.stderr.splitlines()
                                        if ln.startswith("standoff: error:")]
    assert len(proc.stderr.splitlines()) == 1 and needle in proc.stderr
