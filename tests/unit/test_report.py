"""The HTML report's payload: float32 traces at the rate stated, the plotly.js bundle chosen.

What the browser draws of it is held by ``tests/integration/test_report_browser.py``;
here: what goes into the file, read back from the file (the figure JSON plotly
writes) and checked against the runs it was drawn from.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re

import numpy as np
import pytest

from tests.viz_runs import short_runs

pytest.importorskip("plotly", reason="the report needs plotly: pip install 'slungload[report]'")

GL3D_SHA256 = "aab04dcd9c103a92b18723f8c837712fe820f325d0bcd2421e415e8124a75b9f"
"""sha256 of plotly-gl3d.min.js as packed in npm plotly.js-gl3d-dist-min@4.1.1."""


def _runs():
    res = short_runs()
    return {"PID": res["pid"], "fuzzy PID": res["fuzzy-pid"]}


def _decoded(arr) -> np.ndarray:
    """A trace array as plotly writes it: ``{"dtype", "bdata"}`` (base64) or a list."""
    if isinstance(arr, dict):
        return np.frombuffer(base64.b64decode(arr["bdata"]), dtype=np.dtype(arr["dtype"]))
    return np.asarray(arr)


def test_time_series_are_float32_at_the_report_rate():
    from slungload.plots.report import REPORT_RATE_HZ, figure_json, timeseries_figure

    runs = _runs()
    pid = runs["PID"]
    every = round(1.0 / (REPORT_RATE_HZ * float(pid.t[1] - pid.t[0])))  # 1 kHz record -> 40
    fig = json.loads(figure_json(timeseries_figure(runs)))  # as written into the page
    traces = fig["data"]
    assert len(traces) == 3 + 5 * len(runs)  # desired x, y, z (no desired swing) + the runs
    for tr in traces:
        assert tr["x"]["dtype"] == "f4" and tr["y"]["dtype"] == "f4", tr["name"]
        t = _decoded(tr["x"])
        assert np.all(np.diff(t) == pytest.approx(1.0 / REPORT_RATE_HZ, abs=1e-6))
    x_pid = next(tr for tr in traces if tr["name"] == "PID" and tr.get("yaxis", "y") == "y")
    expect = pid["x"][::every].astype(np.float32)
    np.testing.assert_array_equal(_decoded(x_pid["y"]), expect)
    np.testing.assert_array_equal(_decoded(x_pid["x"]), pid.t[::every].astype(np.float32))


def test_gains_and_trajectory_are_float32_at_the_report_rate():
    from slungload.plots.report import REPORT_RATE_HZ, figure_json, gains_figure, trajectory_figure
    from tests.viz_runs import base_gains

    fz = short_runs()["fuzzy-pid"]
    n = int(fz.t[-1] * REPORT_RATE_HZ) + 1  # 3 s at 25 Hz: 76 points
    for fig in (gains_figure(fz, base_gains(fz)), trajectory_figure(_runs())):
        for tr in json.loads(figure_json(fig))["data"]:
            for axis in ("x", "y", "z") if tr["type"] == "scatter3d" else ("x", "y"):
                assert tr[axis]["dtype"] == "f4"
                assert _decoded(tr[axis]).size == n, (tr["name"], axis)


def _all_figures():
    from slungload.fuzzy import paper_tuner
    from slungload.plots import report as r
    from tests.viz_runs import base_gains

    runs = _runs()
    fz = short_runs()["fuzzy-pid"]
    engine = paper_tuner()
    (a, b), (ua, ub) = engine.input_names, engine.input_universes
    ea, eb = np.linspace(*ua, 5), np.linspace(*ub, 7)
    aa, bb = np.meshgrid(ea, eb, indexing="ij")
    out = engine.evaluate({a: aa, b: bb})
    surfaces = [r.Surface(n, ea, eb, np.asarray(v), a, b) for n, v in out.items()]
    shares = r.ShareMap("shares", np.array([[0.25, np.nan], [0.5, 1.0]]), ["m1", "m2"], ["a", "b"])
    return {
        "trajectory": r.trajectory_figure(runs),
        "timeseries": r.timeseries_figure(runs),
        "gains": r.gains_figure(fz, base_gains(fz)),
        "surfaces": r.surface_figure(surfaces),
        "shares": r.share_map_figure(shares),
    }


def test_figures_are_what_plotly_py_validates_and_writes():
    """plotly.py as the oracle: it accepts every property of every figure (it raises on
    a wrong one) and writes the very JSON the report writes (typed arrays included)."""
    import plotly.graph_objects as go
    import plotly.io as pio

    from slungload.plots.report import figure_json

    for name, fig in _all_figures().items():
        theirs = json.loads(pio.to_json(go.Figure(fig), validate=True))
        assert json.loads(figure_json(fig)) == theirs, name


def test_subplot_layout_is_make_subplots_layout():
    """The shared-time-axis panels are laid out as plotly's make_subplots lays them out."""
    from plotly.subplots import make_subplots

    from slungload.plots.report import _stacked

    for rows, spacing in ((5, 0.025), (3, 0.04)):
        ref = make_subplots(rows=rows, cols=1, shared_xaxes=True, vertical_spacing=spacing)
        ref = ref.to_plotly_json()["layout"]
        mine = _stacked(rows, spacing)
        assert set(mine) == {k for k in ref if k != "template"}
        for key, axis in mine.items():
            assert axis.keys() == ref[key].keys(), key
            for prop, value in axis.items():
                assert value == pytest.approx(ref[key][prop], abs=1e-12), (key, prop)


def test_the_partial_bundle_is_the_one_from_npm_with_its_licence():
    from slungload.plots import report

    path = report._JS_DIR / report.GL3D_BUNDLE
    assert hashlib.sha256(path.read_bytes()).hexdigest() == GL3D_SHA256
    licence = (report._JS_DIR / "LICENSE-plotly.js").read_text(encoding="utf-8")
    assert licence.startswith("MIT License")


def test_the_smallest_bundle_that_draws_the_figures_is_embedded(monkeypatch):
    from plotly.offline import get_plotlyjs

    from slungload.plots import report

    full = get_plotlyjs()  # plotly.py's own full bundle
    same = report._js_version(full) == report._js_version(
        (report._JS_DIR / report.GL3D_BUNDLE).read_text(encoding="utf-8")
    )
    assert same, "plotly.py brings another plotly.js: replace slungload/plots/js (its README)"
    name, js = report.plotly_bundle({"scatter", "scatter3d", "surface"})
    assert name == "gl3d" and len(js) < len(full) / 2
    assert report.plotly_bundle({"scatter", "heatmap"}) == ("full", full)
    # another plotly.js version than the bundle's: the full bundle, whatever the figures
    monkeypatch.setattr(report, "_js_version", lambda js: "4.1.1" if "gl3d" in js[:80] else "9.9.9")
    assert report.plotly_bundle({"scatter"})[0] == "full"


def test_a_comparison_report_is_small_and_states_its_rate(tmp_path):
    from slungload.cli.report import write_report
    from slungload.studies.compare import Comparison, write_comparison

    folder = write_comparison(Comparison(dict(short_runs()), {}), tmp_path / "cmp")
    html = write_report(folder).read_text(encoding="utf-8")
    assert 'data-plotly-bundle="gl3d"' in html
    assert '"dtype":"f8"' not in html and '"dtype":"f4"' in html
    assert "25 Hz" in html  # the note under the title says at what rate traces are drawn
    assert len(html.encode()) < 2.2e6  # 1.75 MB of plotly.js, the rest 3 s of traces


def test_a_comparison_folder_is_written_again_bit_for_bit(tmp_path):
    """Every file of a comparison folder, report included, from the same runs: same bytes.

    The report names its folder; with the folder's name the same, the files are equal.
    """
    from slungload.cli.report import write_report
    from slungload.studies.compare import Comparison, write_comparison

    folders = []
    for sub in ("a", "b"):
        folder = write_comparison(Comparison(dict(short_runs()), {}), tmp_path / sub / "cmp")
        write_report(folder)
        folders.append(folder)
    names = sorted(p.name for p in folders[0].iterdir())
    assert names == sorted(p.name for p in folders[1].iterdir())
    assert {"report.html", "fig5_position.png", "timeseries_pid.parquet"} <= set(names)
    for name in names:
        a, b = ((f / name).read_bytes() for f in folders)
        if name == "report.html":
            a, b = (re.sub(rb"Results folder: [^<]*", b"", v) for v in (a, b))
        assert a == b, name


def test_cable_events_of_a_saved_run_are_marked_on_the_time_series(tmp_path):
    """A run's cable events go through metadata.json (experiment.cable_events) and back
    (events_from_records, as results_folder reads them), then onto the time-series
    figure: one shaded rectangle per slack interval, from the slack event to the last
    snap of its bounces (plots.events' rule), and one dashed line per snap, at the
    times written; plotly.py validates."""
    import dataclasses

    import plotly.graph_objects as go

    from slungload.experiment import cable_events, events_from_records
    from slungload.plots.report import timeseries_figure

    # slack at 1.0 s, snaps at 1.5 s and, after a bounce, at 1.75 s
    events = np.array([[1.0, -1.0, 0.0, 0.0], [1.5, 1.0, 0.25, 0.8], [1.75, 1.0, 0.05, 0.2]])
    back = events_from_records(json.loads(json.dumps(cable_events(events))))
    assert np.array_equal(back, events)
    run = dataclasses.replace(short_runs()["pid"], events=back)
    fig = timeseries_figure({"PID": run})
    go.Figure(fig)  # raises on a property plotly does not know
    shapes = fig["layout"]["shapes"]
    rects = [s for s in shapes if s["type"] == "rect"]
    lines = [s for s in shapes if s["type"] == "line"]
    assert [(s["x0"], s["x1"]) for s in rects] == [(1.0, 1.75)]
    assert sorted(s["x0"] for s in lines) == [1.5, 1.75]
    assert all(s["xref"] == "x5" and s["yref"] == "paper" for s in shapes)
    assert "shapes" not in timeseries_figure({"PID": short_runs()["pid"]})["layout"]


def test_best_of_each_row_by_hand():
    """Lower is better, in magnitude; inf is worst, NaN no value, the paper never competes."""
    from slungload.plots.report import answer, best_columns, compared_columns

    cols = compared_columns(["figure", "PID (ours)", "PID (paper)", "LQI (ours)", "MPC (ours)"])
    assert cols == ["PID (ours)", "LQI (ours)", "MPC (ours)"]
    row = {"figure": "x RMSE (m)", "PID (ours)": 0.3, "PID (paper)": 0.01, "LQI (ours)": 0.2,
           "MPC (ours)": "inf"}  # fmt: skip
    assert best_columns(row, cols) == ["LQI (ours)"]
    assert best_columns({"PID (ours)": -0.1, "LQI (ours)": 0.2}, cols) == ["PID (ours)"]
    assert best_columns({"PID (ours)": 0.2, "LQI (ours)": 0.2, "MPC (ours)": 0.5}, cols) == [
        "PID (ours)", "LQI (ours)"]  # fmt: skip
    assert best_columns({"PID (ours)": 0.2, "LQI (ours)": 0.2}, cols) == []  # all equal
    assert best_columns({"PID (ours)": 0.2, "LQI (ours)": "nan"}, cols) == []  # one value
    metrics = [("a", {"PID (ours)": 1.0, "LQI (ours)": 2.0}),
               ("b", {"PID (ours)": 3.0, "LQI (ours)": 2.0}),
               ("c", {"PID (ours)": 3.0, "LQI (ours)": 2.0})]  # fmt: skip
    assert answer(metrics) == [("LQI (ours)", ["b", "c"]), ("PID (ours)", ["a"])]


def test_an_arena_report_shows_its_table_once_with_the_best_marked_and_the_answer_on_top(
    tmp_path,
):
    from slungload.cli.report import write_report
    from slungload.results_folder import read_results
    from slungload.studies.arena import Arena, arena_table, write_arena

    res = short_runs()
    times = {"pid": np.full(5, 2e-6), "fuzzy-pid": np.array([9e-3, 5e-6, 6e-6, 5e-6, 7e-6])}
    arena = Arena({"pid": res["pid"], "fuzzy-pid": res["fuzzy-pid"]}, times)
    folder = write_arena(arena, tmp_path / "arena")
    html = write_report(folder).read_text(encoding="utf-8")
    assert html.count("x RMSE (m)") >= 1
    assert html.count("<table>") == 1  # the arena's table is the metrics table, once
    rows = read_results(folder).tables["arena"]
    from slungload.plots.report import best_columns, compared_columns

    cols = compared_columns(list(rows[0]))
    expected = sum(len(best_columns(r, cols)) for r in rows)
    assert expected > 0 and html.count('<td class="best"') == expected
    assert html.index('id="answer"') < html.index('id="metrics"')
    # names: the printed table's and the report's are the same
    printed = arena_table(arena).splitlines()[0].split()
    assert "PID" in printed and "fuzzy" in printed
    assert "PID (ours)" in html and "fuzzy PID (ours)" in html
    # the first call is reported apart from the steady per-step figures
    fz = next(r for r in rows if r["figure"] == "compute, first call (us)")
    assert fz["fuzzy PID (ours)"] == pytest.approx(9000.0)
    med = next(r for r in rows if r["figure"] == "compute per step, median (us)")
    assert med["fuzzy PID (ours)"] == pytest.approx(5.5)  # median of the other four
