"""The HTML report as a person sees it: opened in headless Chromium, every plot drawn.

The browser is the oracle: it loads the file from disk (file://), and the test
waits for plotly to draw, checks every figure holds data and drawn marks (SVG
traces or a WebGL canvas), that the console shows no error and that nothing but
the file itself was requested. Without Chromium the browser test is skipped with
the install command.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from slungload.studies.work import Work
from tests.browser import missing_browser, open_page
from tests.viz_runs import short_runs

pytest.importorskip("plotly", reason="the report needs plotly: pip install 'slungload[report]'")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def comparison_dir(tmp_path_factory) -> Path:
    from slungload.studies.compare import Comparison, write_comparison

    folder = tmp_path_factory.mktemp("report") / "cmp"
    write_comparison(Comparison(dict(short_runs()), {}), folder)
    return folder


@pytest.fixture(scope="module")
def robustness_dir(tmp_path_factory) -> Path:
    from slungload.sim.scenario import load_scenario
    from slungload.studies.robustness import RobustnessGrid, run_robustness, write_robustness

    scenario = load_scenario("paper", overrides={"simulation": {"engine": "python"}})
    grid = RobustnessGrid(masses=(0.1, 0.3), cables=(0.3,), winds=(0.0,))
    study = run_robustness(scenario, grid, duration=1.0, work=Work(workers=1))
    folder = tmp_path_factory.mktemp("report") / "rob"
    write_robustness(study, folder)
    return folder


@pytest.fixture(scope="module")
def arena_dir(tmp_path_factory) -> Path:
    import numpy as np

    from slungload.studies.arena import Arena, write_arena

    res = short_runs()
    times = {k: np.full(4, 3e-6 * (i + 1)) for i, k in enumerate(("pid", "fuzzy-pid"))}
    folder = tmp_path_factory.mktemp("report") / "arena"
    write_arena(Arena({"pid": res["pid"], "fuzzy-pid": res["fuzzy-pid"]}, times), folder)
    return folder


def _write(folder: Path) -> Path:
    from slungload.cli import main

    assert main(["report", str(folder)]) == 0
    return folder / "report.html"


def test_report_is_self_contained(comparison_dir):
    html = _write(comparison_dir).read_text(encoding="utf-8")
    assert "<script src" not in html and "<link " not in html  # nothing loaded from outside
    assert html.count('class="figure slungload-figure"') == 4  # 3-D, time series, gains, surfaces
    assert "Metrics" in html and "x settling time (s)" in html


def test_report_of_a_missing_folder_exits_2(tmp_path, capsys):
    from slungload.cli import main

    assert main(["report", str(tmp_path / "nope")]) == 2
    assert "no such folder" in capsys.readouterr().err


def test_report_without_plotly_names_the_extra(comparison_dir, monkeypatch, capsys):
    import builtins

    from slungload.cli import main

    real_import = builtins.__import__

    def no_plotly(name, *args, **kwargs):
        if name == "plotly" or name.startswith("plotly."):
            raise ImportError("no plotly")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_plotly)
    assert main(["report", str(comparison_dir), "--out", str(comparison_dir / "x.html")]) == 2
    assert "slungload[report]" in capsys.readouterr().err
    assert not (comparison_dir / "x.html").exists()


FIGURE_STATE = """
Array.from(document.querySelectorAll('.slungload-figure .js-plotly-plot')).map(d => ({
  id: d.id,
  traces: (d._fullData || []).length,
  points: (d._fullData || []).reduce((a, t) => a + ((t.x && t.x.length) || 0)
                                     + ((t.z && t.z.length) || 0), 0),
  svgMarks: d.querySelectorAll('.scatterlayer .trace path, .heatmaplayer image').length,
  canvases: Array.from(d.querySelectorAll('canvas'))
    .filter(c => c.width > 0 && c.height > 0).length,
}))
"""


LINKED_ZOOM = """
(async () => {
  const gds = Array.from(document.querySelectorAll('.slungload-figure .js-plotly-plot'))
    .filter(d => d.layout.meta === 'slungload-time');
  await Plotly.relayout(gds[0], {'xaxis3.range[0]': 0.5, 'xaxis3.range[1]': 1.5});
  await new Promise(r => setTimeout(r, 500));
  return gds.map(d => Object.keys(d._fullLayout).filter(k => /^xaxis[0-9]*$/.test(k))
    .map(k => d._fullLayout[k].range));
})()
"""


def _check_in_browser(
    report: Path, screenshot: Path, expected: int, script: str | None = None
) -> tuple[list[dict], object]:
    reason = missing_browser()
    if reason:
        pytest.skip(f"browser test: {reason}")
    with open_page(report.resolve().as_uri()) as page:
        n = page.wait_for(
            "document.body.dataset.figures && "
            "document.body.dataset.rendered === document.body.dataset.figures && "
            "Number(document.body.dataset.figures)",
            timeout=120,
        )
        assert n == expected
        figures = page.evaluate(FIGURE_STATE)
        page.screenshot(screenshot)
        extra = page.evaluate(script, await_promise=True) if script else None
        errors = page.console_errors()
        requests = page.requests()
    assert len(figures) == expected
    for f in figures:
        assert f["traces"] > 0 and f["points"] > 0, f
        assert f["svgMarks"] + f["canvases"] > 0, f
    assert not errors, errors
    # the file itself, and images plotly makes in the page (data: URIs): no network
    assert requests[0] == report.resolve().as_uri(), requests
    assert all(u.startswith(("file://", "data:")) for u in requests), requests
    assert screenshot.stat().st_size > 10_000
    keep = os.environ.get("SLUNGLOAD_SCREENSHOTS")
    if keep:
        shutil.copy(screenshot, Path(keep) / screenshot.name)
    return figures, extra


def test_comparison_report_renders_in_chromium(comparison_dir, tmp_path):
    report = _write(comparison_dir)
    # drawn by the partial plotly.js bundle (scatter, scatter3d, surface), not the full one
    assert 'data-plotly-bundle="gl3d"' in report.read_text(encoding="utf-8")
    figures, ranges = _check_in_browser(report, tmp_path / "report_compare.png", 4, LINKED_ZOOM)
    assert figures[0]["canvases"] > 0  # the 3-D trajectory drew with WebGL
    # zooming the swing panel of the time series zooms every time panel of the page
    assert len(ranges) == 2  # the time series and the gains
    panels = [r for fig in ranges for r in fig]
    assert len(panels) == 5 + 3
    for r in panels:
        assert r == pytest.approx([0.5, 1.5], abs=1e-9)


def test_robustness_report_renders_its_map(robustness_dir, tmp_path):
    report = _write(robustness_dir)
    assert 'data-plotly-bundle="full"' in report.read_text(encoding="utf-8")  # a heat map
    figures, _ = _check_in_browser(report, tmp_path / "report_robustness.png", 1)
    assert figures[0]["svgMarks"] > 0  # the heat map image


BEST_MARKS = """
(() => {
  const table = document.querySelector('#metrics table');
  const heads = Array.from(table.querySelectorAll('thead th')).map(th => th.textContent);
  const rows = Array.from(table.querySelectorAll('tbody tr')).map(tr => {
    const cells = Array.from(tr.querySelectorAll('td'));
    return {figure: cells[0].textContent,
            best: cells.map((td, i) => td.classList.contains('best') ? heads[i] : null)
                       .filter(h => h),
            bold: cells.filter(td => td.classList.contains('best'))
                       .every(td => getComputedStyle(td).fontWeight >= 600)};
  });
  const answer = document.querySelector('#answer');
  return {rows: rows, tables: document.querySelectorAll('table').length,
          answerTop: answer ? answer.getBoundingClientRect().top : null,
          metricsTop: table.getBoundingClientRect().top,
          answer: answer ? answer.textContent : ''};
})()
"""


def test_arena_report_marks_the_best_of_each_row_and_answers_on_top(arena_dir, tmp_path):
    from slungload.plots.report import best_columns, compared_columns
    from slungload.results_folder import read_results

    report = _write(arena_dir)
    rows = read_results(arena_dir).tables["arena"]
    cols = compared_columns(list(rows[0]))
    expected = {str(r["figure"]): best_columns(r, cols) for r in rows}
    _, seen = _check_in_browser(report, tmp_path / "report_arena.png", 4, BEST_MARKS)
    assert seen["tables"] == 1  # the metrics, shown once
    drawn = {r["figure"]: r["best"] for r in seen["rows"]}
    assert drawn == expected
    assert sum(map(len, drawn.values())) > 0
    assert all(r["bold"] for r in seen["rows"])  # the mark is visible, not only a class
    assert seen["answerTop"] is not None and seen["answerTop"] < seen["metricsTop"]
    assert "fuzzy PID" in seen["answer"] or "PID" in seen["answer"]
