"""Cable events shown: slack intervals, snaps and the run summary (plots/events.py).

The oracle is a drop and catch whose event times follow from the free fall: a load
released at rest ``drop`` short of its cable's end under a UAV held at ``U1`` falls
away from it at ``g_rel = U1 / M`` (the UAV climbs at ``U1 / M - g`` while the cable
is slack), reaches the cable's length after ``t1 = sqrt(2 drop / g_rel)`` at
``v1 = g_rel t1``, snaps with the impulse ``(1 + e) mu v1`` (``mu = M m / (M + m)``)
and returns at ``e`` times the speed after ``2 e v / g_rel``, until a rebound slower
than ``capture_speed`` is caught (a plastic snap, impulse ``mu v``).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from slungload.model import Params
from slungload.model.cable import CableParams
from slungload.model.plant import PlantOptions, plant_state, plant_step_work, plant_work
from slungload.plots.events import (
    SLACK_COLOUR,
    event_summary,
    mark_cable_events,
    mark_runs,
    plotly_shapes,
    slack_spans,
    summary_line,
)
from tests.tolerances import EVENT_TIME_ATOL

pytest.importorskip("matplotlib")

P = Params()
E = 0.5  # restitution
DROP = 0.1  # m short of the cable's length
DURATION = 1.0  # s
G_REL = P.hover_thrust / P.M  # m/s^2, the load's fall away from the UAV
MU = P.M * P.m / (P.M + P.m)  # kg, reduced mass


def _impulse_atol(k: np.ndarray) -> np.ndarray:
    """Impulse error of snap ``k`` (0-based), N s: a snap located up to (k + 1) event
    brackets late meets the cable at up to ``G_REL`` times that more speed."""
    return (1 + E) * MU * G_REL * EVENT_TIME_ATOL * (np.asarray(k) + 1)


def _drop_events() -> np.ndarray:
    """Event rows of the drop, stepped by the hybrid plant at dt = 1 ms."""
    s, mode = plant_state(np.zeros(16), P, load=((0.0, 0.0, -(P.l - DROP)), (0.0, 0.0, 0.0)))
    pk = PlantOptions(cable=CableParams(restitution=E)).packed(P)
    u = np.array([P.hover_thrust, 0.0, 0.0, 0.0])
    ext, events, work = np.zeros(9), np.zeros((8, 4)), plant_work()
    rows, dt = [], 1e-3
    for k in range(round(DURATION / dt)):
        mode, n = plant_step_work(pk, mode, u, ext, s, k * dt, dt, events, work)
        rows += events[:n].tolist()
    return np.array(rows)


def _analytic() -> tuple[np.ndarray, np.ndarray]:
    """Snap times (s) and impulses (N s) of the drop, from the free fall (module docstring)."""
    g_rel, mu = G_REL, MU
    t, v = math.sqrt(2 * DROP / g_rel), math.sqrt(2 * DROP * g_rel)
    times, impulses = [], []
    while True:
        times.append(t)
        if E * v < CableParams().capture_speed:  # caught: plastic
            impulses.append(mu * v)
            break
        impulses.append((1 + E) * mu * v)
        t += 2 * E * v / g_rel
        v *= E
    return np.array(times), np.array(impulses)


@pytest.fixture(scope="module")
def drop():
    return _drop_events(), *_analytic()


def test_the_drop_matches_the_free_fall(drop):
    rows, times, impulses = drop
    assert np.all(rows[:, 1] == 1) and rows.shape[0] == times.size  # snaps only, each bounce
    # each located snap may lie one bracket late, and the next flight starts from there
    late = np.abs(rows[:, 0] - times)
    assert np.all(late <= EVENT_TIME_ATOL * np.arange(1, times.size + 1)), late
    assert np.all(np.abs(rows[:, 2] - impulses) <= _impulse_atol(np.arange(times.size)))


def test_summary_of_the_drop(drop):
    rows, times, impulses = drop
    s = event_summary(rows, 0.0, DURATION)
    # it started slack (first event a snap) and was caught at the last snap
    assert s.slack_intervals == 1 and s.snaps == times.size
    assert abs(s.slack_time - times[-1]) <= EVENT_TIME_ATOL * times.size
    assert abs(s.largest_impulse - impulses[0]) <= _impulse_atol(0)
    assert abs(s.largest_impulse_time - times[0]) <= EVENT_TIME_ATOL
    line = summary_line(s)
    assert f"slack 1 interval(s), {times[-1]:.4g} s" in line
    assert f"snapped taut {times.size} time(s)" in line
    assert f"largest impulse {impulses[0]:.4g} N s at t = {times[0]:.4f} s" in line


def test_slack_spans_from_hand_made_rows():
    rows = [(1.0, -1, 0.0), (2.0, 1, 0.3), (2.5, 1, 0.1), (4.0, -1, 0.0)]
    np.testing.assert_array_equal(slack_spans(rows, 0.0, 5.0), [[1.0, 2.5], [4.0, 5.0]])
    np.testing.assert_array_equal(slack_spans([(0.5, 1, 0.2)], 0.1, 3.0), [[0.1, 0.5]])
    assert slack_spans(None).shape == (0, 2) and slack_spans(np.zeros((0, 4))).shape == (0, 2)
    s = event_summary(rows, 0.0, 5.0)
    assert (s.slack_intervals, s.snaps, s.largest_impulse, s.largest_impulse_time) == (
        2,
        2,
        0.3,
        2.0,
    )
    assert s.slack_time == pytest.approx(2.5)
    assert summary_line(event_summary(None)) == ""
    with pytest.raises(ValueError, match="rows"):
        slack_spans(np.zeros(4) + 1)


def _colour_spans(ax):
    from matplotlib.colors import to_rgba

    want = to_rgba(SLACK_COLOUR)[:3]
    return [p for p in ax.patches if tuple(p.get_facecolor()[:3]) == want]


def test_marks_on_a_time_axis(drop):
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    rows, times, impulses = drop
    ax = Figure().subplots()
    ax.plot([0.0, DURATION], [0.0, 1.0])
    mark_cable_events(ax, rows, 0.0, DURATION)
    (span,) = _colour_spans(ax)
    x0, x1 = span.get_x(), span.get_x() + span.get_width()  # a Rectangle in data x
    assert x0 == 0.0 and abs(x1 - times[-1]) <= EVENT_TIME_ATOL * times.size
    (lines,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    snap_x = sorted(seg[0, 0] for seg in lines.get_segments())
    np.testing.assert_allclose(snap_x, times, atol=EVENT_TIME_ATOL * times.size)
    labelled = [(t.get_position()[0], t.get_text()) for t in ax.texts]
    # the first (hardest) snap is labelled with its impulse; labels never crowd
    assert labelled[0][1] == f"{impulses[0]:.3g} N s"
    xs = np.array([p for p, _ in labelled])
    assert np.all(np.diff(xs) >= 0.06 * DURATION) and len(xs) < times.size


class _Run:
    """A run as the flight figures take it: ``t``, ``run[name]`` and ``events``."""

    def __init__(self, events):
        self.t = np.linspace(0.0, DURATION, 101)
        self.events = events
        self.labels = ("x", "y", "z", "alpha", "beta")

    def __getitem__(self, name):
        return np.sin(self.t) if not name.endswith("_ref") else np.cos(self.t)


def test_flight_figures_mark_every_time_panel(drop):
    from slungload.plots import flight

    rows = drop[0]
    fig = flight.position_responses({"run": _Run(rows)})
    axes = fig.axes
    assert len(axes) == 6  # three rows, full run and start-up zoom
    assert all(len(_colour_spans(ax)) == 1 for ax in axes)
    assert sum(len(ax.texts) for ax in axes) >= 1  # labels on the top panel only
    assert all(not ax.texts for ax in axes[1:])
    fig = flight.tracking_errors({"a": _Run(rows), "b": _Run(None)})
    assert all(len(ax.patches) == 1 for ax in fig.axes)  # run a (its colour) only
    assert mark_runs(fig.axes, {"b": _Run(None)}) == 0


def test_plotly_shapes_of_the_drop(drop):
    rows, times, _ = drop
    shapes = plotly_shapes({"a": _Run(rows), "b": _Run(None)}, ["tab:blue", "tab:red"])
    (rect,) = [s for s in shapes if s["type"] == "rect"]
    assert rect["x0"] == 0.0 and abs(rect["x1"] - times[-1]) <= EVENT_TIME_ATOL * times.size
    lines = [s["x0"] for s in shapes if s["type"] == "line"]
    np.testing.assert_allclose(lines, times, atol=EVENT_TIME_ATOL * times.size)
    assert {s.get("fillcolor", s.get("line", {}).get("color")) for s in shapes} == {"blue"}
    assert plotly_shapes({"b": _Run(None)}) == []
    go = pytest.importorskip("plotly.graph_objects")
    go.Figure(layout={"shapes": shapes})  # plotly's own validation of every key


def test_run_and_compare_summaries_state_the_slack(tmp_path, capsys):
    """``slungload run slack-catch``: the printed slack time against the recorded tension's
    slack intervals (zero-tension samples, 1 ms apart: an independent record)."""
    from slungload.cli import main
    from slungload.cli.common import cable_line, report_comparison
    from slungload.experiment import simulate
    from slungload.sim.scenario import load_scenario

    assert main(["run", "slack-catch", "--duration", "1", "--no-figures",
                 "--out", str(tmp_path / "r")]) == 0  # fmt: skip
    out = capsys.readouterr().out
    result = simulate(load_scenario("slack-catch", overrides={"duration": 1.0}))
    s = event_summary(result.events, 0.0, 1.0)
    assert s.slack_intervals >= 1 and s.snaps >= 1
    assert summary_line(s) in out and cable_line(result) == summary_line(s)
    sampled = sum(b - a for a, b in result.slack_intervals)
    period = result.scenario.controller.inner_period
    assert abs(s.slack_time - sampled) <= 2 * period * len(result.slack_intervals)
    comparison = SimpleNamespace(
        results={"pid": result}, ablation=None, table=lambda: "table", paper_note=lambda: ""
    )
    assert report_comparison(comparison, "OUT") == 0
    assert f"pid: {summary_line(s)}" in capsys.readouterr().out
