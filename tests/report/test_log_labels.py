"""Log axes of the report's figures: plain-number labels within PLAIN_LOG_RANGE, else powers."""

import matplotlib.pyplot as plt
import pytest

from standoff.report.figures import PLAIN_LOG_RANGE, plain_log_labels


def _labels(lo, hi):
    """{tick value: label} of the labelled major and minor ticks of a log y axis on [lo, hi]."""
    fig, ax = plt.subplots()
    try:
        ax.semilogy([0.0, 1.0], [lo, hi])
        ax.set_ylim(lo, hi)
        plain_log_labels(ax.yaxis)
        fig.canvas.draw()
        ticks = ax.yaxis.get_major_ticks() + ax.yaxis.get_minor_ticks()
        return {round(t.get_loc(), 12): t.label1.get_text() for t in ticks
                if t.label1.get_text() and lo <= t.get_loc() <= hi}
    finally:
        plt.close(fig)


def test_a_short_span_is_labelled_in_plain_numbers_at_matplotlibs_ticks():
    # 1.5 to 15 m: matplotlib labels the decade 10 and the minor ticks 2, 3, 4, 6 (a span of
    # about one decade); they read as such, with no "x 10^"
    assert _labels(1.5, 15.0) == {2.0: "2", 3.0: "3", 4.0: "4", 6.0: "6", 10.0: "10"}


def test_sub_unit_values_are_plain_decimals():
    labels = _labels(0.015, 0.3)
    assert labels[0.1] == "0.1" and labels[0.02] == "0.02" and labels[0.2] == "0.2"
    assert not any("times" in s or "^" in s for s in labels.values())


@pytest.mark.parametrize("lo, hi", [(1e-11, 1e3), (1.0, 1e6)])
def test_a_view_beyond_the_plain_range_keeps_powers_of_ten(lo, hi):
    assert lo < PLAIN_LOG_RANGE[0] or hi > PLAIN_LOG_RANGE[1]
    labels = _labels(lo, hi)
    assert labels and all("10^" in s for s in labels.values())


@pytest.mark.parametrize("lo, hi, expected", [
    # 1.6 to 100 m (1.8 decades) and 2 to 300 (2.2): matplotlib labels 10 and 100 alone
    (1.6, 100.0, [2.0, 5.0, 10.0, 20.0, 50.0, 100.0]),
    (2.0, 300.0, [2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0]),
    (1.0, 1000.0, [1.0, 10.0, 100.0, 1000.0]),            # 3 decades: the decades only
])
def test_one_to_two_and_a_half_decades_label_2_and_5_as_well(lo, hi, expected):
    labels = _labels(lo, hi)
    assert sorted(labels) == expected
    assert all(labels[v] == f"{v:g}" for v in expected)
