"""The figures read as meant: legends clear of the bars and named for the reader, no
spread drawn below zero for a quantity that cannot be negative, one row's frame numbers
not printed over the next row."""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from wooedtw.study import plots


@pytest.fixture
def figures(monkeypatch):
    """The figures the functions make, kept open instead of saved."""
    kept = []
    monkeypatch.setattr(plots, "_save", lambda fig, png: kept.append(fig))
    yield kept
    for fig in kept:
        plots.plt.close(fig)


def test_joint_weights_say_their_methods_and_no_spread_below_zero(figures, tmp_path):
    rows = [{"method": m, "fold": f, "joint": j, "weight": w}
            for f, (a, b) in enumerate([(0.0, 1.0), (0.4, 1.2), (0.05, 0.8)])
            for m, (j, w) in [("cma", ("hip", a)), ("cma", ("knee", 2 - a)),
                              ("variance", ("hip", b)), ("variance", ("knee", 2 - b))]]
    plots.joint_weights(pd.DataFrame(rows), tmp_path / "w.png", tmp_path / "w.csv")
    ax = figures[0].axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "CMA-ES (WOOE-DTW)", "variance rule"]
    bars = np.concatenate([c.get_segments() for c in ax.collections])
    assert bars[:, :, 1].min() == 0.0  # the hip's CMA-ES sd (0.21) exceeds its mean (0.15)


def test_the_latency_legend_covers_no_bar(figures, tmp_path):
    table = pd.DataFrame([{"measure": m, "fraction": f, "reference_length": 350,
                           "median_us": v, "n": 60, "fold": 0}
                          for f in (0.2, 0.6, 1.0)
                          for m, v in (("update", 10.5), ("backtrace", 9.0))])
    plots.latency(table, tmp_path / "l.png", tmp_path / "l.csv")
    fig = figures[0]
    fig.canvas.draw()
    a = fig.axes[0]
    legend = a.get_legend().get_window_extent()
    assert not any(p.get_window_extent().overlaps(legend) for p in a.patches
                   if p.get_height() > 0)


def test_the_timeline_numbers_its_frames_under_the_last_row_only(figures, tmp_path):
    def session(name):
        truth = pd.DataFrame({"first": [10, 200], "last": [150, 400],
                              "execution": ["correct", "too fast"], "action": ["e", "e"]})
        events = [SimpleNamespace(first=12, last=140, action="e", execution="correct")]
        return SimpleNamespace(subject="s1", exercise=name, truth=truth, events=events,
                               frame_rate=25.0)

    plots.detection_timeline([session("e1"), session("e2"), session("e3")],
                             tmp_path / "t.png", tmp_path / "t.csv")
    fig = figures[0]
    fig.canvas.draw()
    shown = [[t.get_text() for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
             for ax in fig.axes]
    assert shown[0] == shown[1] == [] and shown[2]
