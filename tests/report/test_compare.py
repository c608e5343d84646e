"""standoff compare: the same starts for every law, the statistics of its table, its outputs."""

import csv
import math

import numpy as np

from standoff.cli import main
from standoff.report.compare import (COLUMNS, THREAT_COLUMNS, LawRuns, best_laws,
                                     distance_figure, draw_initial_poses, fly_law, law_scenario,
                                     quantile, summary_row)
from standoff.scenarios.metrics import scenario_metrics
from standoff.scenarios.registry import load_scenario
from standoff.simulation.tracking import run_seeds, simulate_tracking

SHORT = ["duration=20.0"]          # 2 000 RK4 steps: enough to exercise every column


def test_random_starts_cover_the_issue_domain_and_repeat_with_the_seed():
    poses = draw_initial_poses(2000, 7, 400.0)
    r0 = np.hypot(poses[..., 0], poses[..., 1])
    assert poses.shape == (2000, 1, 3)
    assert r0.min() >= 0.0 and r0.max() <= 2000.0 and r0.max() > 1900.0   # U[0, 5 r_d]
    assert poses[..., 2].min() >= -math.pi and poses[..., 2].max() < math.pi
    assert np.array_equal(poses, draw_initial_poses(2000, 7, 400.0))
    assert not np.array_equal(poses, draw_initial_poses(2000, 8, 400.0))


def test_every_law_starts_from_the_same_poses():
    poses = draw_initial_poses(2, 3, 400.0)
    runs = [fly_law(law, law_scenario("ch3.s1", SHORT, law), poses) for law in ("thesis", "gvf")]
    for r in runs:
        assert np.array_equal(r.x_r[0], poses[..., 0]) and np.array_equal(r.y_r[0], poses[..., 1])
    # and they are different laws: the gvf flies another path
    assert not np.allclose(runs[0].x_r[-1], runs[1].x_r[-1])


def test_the_histories_and_table_metrics_are_those_of_a_run_recorded_at_every_step():
    # GIVEN 3 starts flown by fly_law, which records every FIGURE_SAMPLE_S = 50 steps, in one
    # batch, and the same starts recorded at every step, one run per call
    poses = draw_initial_poses(3, 5, 400.0)
    sc = law_scenario("ch3.s1", SHORT, "gvf")
    runs = fly_law("gvf", sc, poses)
    # THEN its histories are every 50th sample of the full recording, bit for bit
    for b in range(3):
        full = simulate_tracking(sc, poses=poses[b:b + 1], record=True,
                                 seeds=run_seeds(sc.seed, 3)[b:b + 1])
        assert np.array_equal(runs.t, full.t[::50]) and runs.t[-1] == 20.0
        for name in ("distance", "x_r", "y_r"):
            assert np.array_equal(getattr(runs, name)[:, b], full[name][::50, 0])
        # AND the metrics the table reads are the same
        whole = scenario_metrics(sc, full)["uavs"][0]
        for key in ("settle_time_s", "final_distance_error_m", "min_distance_m",
                    "saturated_fraction", "control_effort_rad2_s"):
            assert runs.metrics[b]["uavs"][0][key] == whole[key]


def test_a_long_run_keeps_at_most_figure_samples():
    # 1 000 s at dt = 0.01 s: 0.5 s would be 2 001 samples; 801 over the run is every 1.25 s
    runs = fly_law("gvf", law_scenario("ch3.s1", ["duration=1000.0"], "gvf"),
                   draw_initial_poses(1, 5, 400.0))
    assert runs.t.shape == (801,) and runs.t[1] == 1.25 and runs.t[-1] == 1000.0
    assert runs.distance.shape == (801, 1, 1)


def _uav(settle, error, effort):
    return {"settle_time_s": settle, "final_distance_error_m": error, "min_distance_m": 390.0,
            "saturated_fraction": 0.5, "control_effort_rad2_s": effort}


def test_summary_statistics_by_hand():
    # GIVEN 5 runs: settle 10, 20, never, 30 s and one non-finite run
    metrics = [{"uavs": [_uav(10.0, 1.0, 1.0)]}, {"uavs": [_uav(20.0, 2.0, 4.0)]},
               {"uavs": [_uav(None, 9.0, 2.0)]}, {"uavs": [_uav(30.0, 3.0, 3.0)]}, None]
    # and the unsettled run's distance at t = 0..9 s: 370 m and 430 m in the last 20 % (t >= 7.2)
    scenario = load_scenario("ch3.s1", SHORT)
    distance = np.full((10, 5, 1), 400.0)
    distance[8, 2, 0], distance[9, 2, 0], distance[5, 2, 0] = 370.0, 430.0, 300.0
    runs = LawRuns(law="x", scenario=scenario, status=np.array([0, 0, 0, 0, 1]),
                   metrics=metrics, t=np.arange(10.0), distance=distance, x_r=np.zeros((10, 5, 1)),
                   y_r=np.zeros((10, 5, 1)))
    row = summary_row(runs)
    assert row["late_distance_range_m"] == (370.0, 430.0)     # t = 5 s is before the window
    # settle {10, 20, 30, inf}: order statistics, median = the 2nd = 20, p95 = the 4th = inf
    assert row["converged"] == 3 and row["non_finite"] == 1 and row["runs"] == 5
    assert row["settle_time_median_s"] == 20.0 and row["settle_time_p95_s"] == math.inf
    assert row["final_distance_error_median_m"] == 2.0 and row["final_distance_error_p95_m"] == 9.0
    assert row["control_effort_median"] == 2.0          # {1, 2, 3, 4} without the failed run
    assert "exposure_fraction" not in row               # no threat zone in ch3.s1


def test_quantile_and_best():
    assert math.isnan(quantile([], 0.5))
    rows = [{"law": "thesis", "converged": 3, "settle_time_median_s": 5.0},
            {"law": "gvf", "converged": 4, "settle_time_median_s": 5.0}]
    assert best_laws(rows, "converged") == (4, ["gvf"])
    assert best_laws(rows, "settle_time_median_s") == (5.0, ["thesis", "gvf"])


def test_command_writes_the_table_and_figures(tmp_path, capsys):
    out = tmp_path / "cmp"
    code = main(["compare", "ch3.s1", "--laws", "thesis,lvf,gvf", "--runs", "2", "--seed", "1",
                 "--set", SHORT[0], "--out", str(out)])
    assert code == 0
    with open(out / "comparison.csv") as f:
        table = list(csv.reader(f))
    assert table[0] == COLUMNS
    assert [r[0] for r in table[1:]] == ["thesis", "lvf", "gvf"]
    assert all(r[1] == "2" and r[-1] == "0" for r in table[1:])      # 2 runs, none non-finite
    for name in ("comparison.md", "distance.png", "trajectories.png", "compare.gif"):
        assert (out / name).stat().st_size > 0
    assert "| thesis | 2 |" in (out / "comparison.md").read_text()


def test_threat_zone_scenario_adds_exposure(tmp_path):
    # ch4.s1: r_t = 300 m. Run 0 starts inside the zone (r = 100 m): its exposure is > 0, so
    # exposure_fraction >= 1/2 for every law; run 1 starts far out, heading away
    starts = tmp_path / "starts.csv"
    starts.write_text("x,y,psi\n100.0,0.0,0.0\n1900.0,0.0,0.0\n")
    out = tmp_path / "cmp4"
    assert main(["compare", "ch4.s1", "--laws", "thesis,gvf", "--initial", str(starts),
                 "--set", SHORT[0], "--out", str(out)]) == 0
    with open(out / "comparison.csv") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == COLUMNS + THREAT_COLUMNS
    assert all(float(r["exposure_fraction"]) >= 0.5 for r in table)


def test_unknown_law_is_one_line_and_exit_2(tmp_path, capsys):
    code = main(["compare", "ch3.s1", "--laws", "thesis,nosuchlaw", "--runs", "2",
                 "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "nosuchlaw" in err[0]
    assert not (tmp_path / "x").exists()                 # refused before anything ran


def test_law_given_twice_is_refused(tmp_path, capsys):
    assert main(["compare", "ch3.s1", "--laws", "gvf,gvf", "--runs", "1",
                 "--out", str(tmp_path / "y")]) == 2
    assert "gvf given twice" in capsys.readouterr().err


def test_threat_statistics_by_hand():
    # GIVEN ch4.s1 (r_t = 300 m), 3 finite runs starting at r = 100, 1900, 1900 m with exposures
    # 4, 6 and 0 s: one start inside, one entry from outside; exposed runs {4, 6}
    scenario = load_scenario("ch4.s1", SHORT)
    distance = np.full((2, 3, 1), 400.0)
    distance[0, :, 0] = [100.0, 1900.0, 1900.0]
    metrics = [{"uavs": [_uav(10.0, 1.0, 1.0)], "exposure_time_s": e} for e in (4.0, 6.0, 0.0)]
    runs = LawRuns(law="x", scenario=scenario, status=np.zeros(3, dtype=int), metrics=metrics,
                   t=np.arange(2.0), distance=distance, x_r=distance, y_r=0 * distance)
    row = summary_row(runs)
    assert row["exposure_fraction"] == 2 / 3 and row["exposure_time_median_s"] == 4.0
    assert row["started_inside"] == 1 and row["entered_from_outside"] == 1
    assert row["exposure_of_exposed_median_s"] == 4.0       # order statistic of {4, 6}


def test_the_distance_figure_has_a_panel_per_law_and_their_median_errors_on_a_log_axis():
    # GIVEN three laws over 3 runs: a, all finite; b, run 1 non-finite; c, none finite
    import matplotlib.pyplot as plt

    sc = load_scenario("ch3.s1")
    rd = sc.guidance.standoff_radius
    t = np.arange(4.0)
    d = rd + np.array([[900.0, 300.0, -200.0], [90.0, 30.0, -20.0], [9.0, 3.0, -2.0],
                       [0.9, 0.3, -0.2]])[:, :, None]                      # (T, B, N)
    b_d = d.copy()
    b_d[:, 1] = np.nan

    def law(name, distance, status):
        return LawRuns(name, sc, np.array(status), [None] * 3, t, distance, distance, distance)

    runs = [law("a", d, [0, 0, 0]), law("b", b_d, [0, 1, 0]), law("c", d * np.nan, [1, 1, 1])]
    fig = distance_figure(runs)
    try:
        *panels, err = fig.axes
        assert [ax.get_title() for ax in panels] == ["a", "b", "c"]
        assert err.get_yscale() == "log"
        # THEN the error axis has a line for each law with a finite run: the median over the
        # finite runs of |r - r_d| at each instant (a: 300, 30, 3, 0.3; b: 550, 55, 5.5, 0.55)
        assert [line.get_label() for line in err.lines] == ["a", "b"]
        np.testing.assert_allclose(err.lines[0].get_ydata(), [300.0, 30.0, 3.0, 0.3])
        np.testing.assert_allclose(err.lines[1].get_ydata(), [550.0, 55.0, 5.5, 0.55])
        assert err.get_ylim() == (0.1, 1000.0)                  # whole decades around them
        fig.canvas.draw()                                       # labelled in plain numbers
        assert [t.get_text() for t in err.get_yticklabels()
                if 0.1 <= t.get_position()[1] <= 1000.0] == ["0.1", "1", "10", "100", "1000"]
        assert "no finite run" in [x.get_text() for x in panels[2].texts]
    finally:
        plt.close(fig)


def _reference_gif(all_runs, path):
    """The same figure and frames animated by matplotlib itself: FuncAnimation, each frame drawn
    whole, saved by PillowWriter (what compare wrote before blitting)."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    from standoff.report import compare
    from standoff.report.figures import STYLE

    with plt.rc_context(STYLE):
        fig, lines, heads, title = compare.first_start_figure(all_runs)
        FuncAnimation(fig, lambda n: compare.first_start_frame(all_runs, lines, heads, title, n),
                      frames=compare.gif_frames(all_runs), blit=False).save(
            path, writer=PillowWriter(fps=compare.GIF_FPS))
        plt.close(fig)


def test_the_blitted_gif_is_matplotlibs_animation_byte_for_byte(tmp_path):
    from PIL import Image

    from standoff.report.compare import animate_first_start

    poses = draw_initial_poses(1, 5, 400.0)
    runs = [fly_law(law, law_scenario("ch3.s1", SHORT, law), poses) for law in ("thesis", "gvf", "l1")]
    animate_first_start(runs, tmp_path / "ours.gif")
    _reference_gif(runs, tmp_path / "reference.gif")
    assert (tmp_path / "ours.gif").read_bytes() == (tmp_path / "reference.gif").read_bytes()
    assert Image.open(tmp_path / "ours.gif").n_frames == 4          # GIF_FRAMES (conftest)
