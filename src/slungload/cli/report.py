"""``slungload report RESULTS_DIR``: one self-contained interactive HTML file of a folder.

:func:`report_content` gathers what the folder holds (runs, metrics beside the
paper's figures, fuzzy gains, the tuner's control surfaces, sensitivity and
robustness maps, an arena table) and :func:`slungload.plots.report.report_html`
draws it. ``compare``, ``robustness`` and ``compare --sensitivity`` call
:func:`write_report` after writing their folder.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from slungload._extras import require_extra
from slungload.cli.common import say
from slungload.errors import MissingExtra, SlungloadError

REPORT_NAME = "report.html"


def require_plotly() -> None:
    """Raise :class:`~slungload.errors.MissingExtra` naming the extra when plotly is missing."""
    require_extra("report", "the HTML report")


def _base_gains(run: Any) -> dict[str, tuple[float, float, float]]:
    from slungload.conventions import CHANNELS

    sc = run.scenario.controller
    return {c: (getattr(sc, c).kp, getattr(sc, c).ki, getattr(sc, c).kd) for c in CHANNELS}


def _metrics_rows(folder: Any) -> list[tuple[str, dict[str, Any]]]:
    """A comparison's figures beside the paper's (when shown), else each run's figures."""
    from slungload.results_folder import summary_rows

    if folder.summary.get("ours"):
        return [(r.pop("figure"), r) for r in summary_rows(folder.summary)]
    main = {r.label: r.metrics for r in folder.main_runs.values() if r.metrics}
    if not main:
        return []
    names = list(next(iter(main.values())))
    return [
        (f"{n} ({main[next(iter(main))][n][1]})" if main[next(iter(main))][n][1] else n,
         {label: m.get(n, (None, ""))[0] for label, m in main.items()})
        for n in names
    ]  # fmt: skip


def _surfaces(runs: dict[str, Any], points: int = 41) -> list[Any]:
    import numpy as np

    from slungload.plots.report import Surface
    from slungload.sim.build import load_tuner

    fuzzy = [r for r in runs.values() if r.controller == "fuzzy-pid" and r.scenario is not None]
    if not fuzzy:
        return []
    engine = load_tuner(fuzzy[0].scenario.tuner_path())
    if len(engine.inputs) != 2:
        return []
    (a_name, b_name), (ua, ub) = engine.input_names, engine.input_universes
    a, b = np.linspace(*ua, points), np.linspace(*ub, points)
    aa, bb = np.meshgrid(a, b, indexing="ij")
    out = engine.evaluate({a_name: aa, b_name: bb})
    return [Surface(name, a, b, np.asarray(out[name]), a_name, b_name) for name in out]


def _maps(folder: Any) -> list[Any]:
    from slungload.plots.report import ShareMap
    from slungload.studies.figures import grid_levels, share_grid
    from slungload.studies.robustness import CONDITION_KEYS
    from slungload.studies.sensitivity import FACTORS

    maps = []
    specs = (
        ("sensitivity_pairs", FACTORS, "Sensitivity: share of tuner settings where fuzzy PID "
         "beats PID", "whole grid"),
        ("robustness_pairs", CONDITION_KEYS, "Robustness: share of conditions where fuzzy PID "
         "beats PID", "all conditions"),
    )  # fmt: skip
    for name, keys, title, whole in specs:
        pairs = folder.tables.get(name)
        if not pairs:
            continue
        factors = grid_levels([{k: p[k] for k in keys if k in p} for p in pairs])
        values, metrics, cols = share_grid(pairs, factors, whole=whole)
        maps.append(ShareMap(title, values, metrics, cols))
    return maps


def report_content(path: str | Path, shown_as: str | Path | None = None) -> Any:
    """Everything :func:`slungload.plots.report.report_html` shows of the folder ``path``.

    ``shown_as`` is the folder's name in the report when ``path`` is the temporary
    folder it is built in (default ``path``).
    """
    from dataclasses import replace

    from slungload.plots.report import ReportContent
    from slungload.results_folder import read_results

    folder = read_results(path)
    if shown_as is not None:
        folder = replace(folder, path=Path(shown_as))
    recorded = folder.recorded
    runs = {r.label: r for r in recorded.values()}
    main = {r.label: r for k, r in recorded.items() if k in folder.main_runs}
    gains = {
        r.label: (r, _base_gains(r))
        for r in main.values()
        if r.controller == "fuzzy-pid" and r.scenario is not None
    }
    notes = [f"Results folder: {folder.path}."]
    failed = [f"{r.label}: {r.status}" for r in folder.runs.values() if r.status != "completed"]
    if failed:
        notes.append("Runs that did not complete: " + "; ".join(failed) + ".")
    if folder.summary.get("paper"):
        notes.append(
            "This is the paper's experiment (Che et al.): the metrics table shows the "
            "paper's figures beside ours."
        )
    elif folder.summary.get("paper_not_shown"):
        notes.append(f"Metrics: {folder.summary['paper_not_shown']}.")
    tables = {}
    if "arena" in folder.tables:  # the arena's table is the metrics table, shown once
        metrics = [(str(r["figure"]), {k: v for k, v in r.items() if k != "figure"})
                   for r in folder.tables["arena"]]  # fmt: skip
    else:
        metrics = _metrics_rows(folder)
    if "robustness" in folder.tables:
        tables["Robustness: every run"] = folder.tables["robustness"]
    from slungload.studies.fronts import dominated_rows, read_fronts

    fronts = read_fronts(path)
    if fronts is not None:  # a folder of tune --objectives
        tables["Trade-off fronts: hypervolume"] = fronts["rows"]
        tables["Trade-off fronts: share of each front another dominates"] = dominated_rows(fronts)
    title = f"slungload report: {folder.path.name or folder.path}"
    return ReportContent(
        title=title,
        runs=runs,
        trajectory_runs=main,
        metrics=metrics,
        gains=gains,
        surfaces=_surfaces(folder.main_runs),
        maps=_maps(folder),
        tables=tables,
        notes=notes,
    )


def write_report(
    folder: str | Path, out: str | Path | None = None, shown_as: str | Path | None = None
) -> Path:
    """Write the report of ``folder`` to ``out`` (default ``folder/report.html``), atomically."""
    require_plotly()
    from slungload._io import write_text_atomic
    from slungload.plots.report import report_html

    if not Path(folder).is_dir():
        raise SlungloadError(
            f"{folder}: no such folder (write one with slungload run, compare, ...)"
        )
    target = Path(out) if out is not None else Path(folder) / REPORT_NAME
    if target.suffix.lower() not in (".html", ".htm"):
        raise SlungloadError(f"{target}: the report is an HTML file; name it *.html")
    if not target.parent.is_dir():
        raise SlungloadError(f"{target}: folder {target.parent} does not exist")
    write_text_atomic(target, report_html(report_content(folder, shown_as)))
    return target


@contextlib.contextmanager
def report_inside(enabled: bool) -> Iterator[None]:
    """Write the report into the study's folder before it moves into place, unless disabled.

    The report is part of the folder's atomic move (:func:`slungload._io.finishing`):
    Ctrl-C while it is drawn leaves no folder, not one without its report. Without
    plotly, say how to get it and write the folder without a report.
    """
    from slungload._io import finishing

    def step(tmp: Path, folder: Path) -> None:
        try:
            write_report(tmp, shown_as=folder)
        except MissingExtra as exc:
            say(f"note: no HTML report ({exc})")
            return
        print(f"interactive report written to {folder / REPORT_NAME}")

    if not enabled:
        yield
        return
    with finishing(step):
        yield


def add_report_flag(p: argparse.ArgumentParser) -> None:
    """``--no-report`` for the commands that write the report by default."""
    p.add_argument(
        "--no-report",
        dest="report",
        action="store_false",
        help=f"do not write {REPORT_NAME} (the interactive report; needs slungload[report])",
    )


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``report`` command to ``sub``."""
    p = sub.add_parser(
        "report",
        help="one self-contained interactive HTML file of a results folder",
        description="Write one HTML file (plotly, its JavaScript embedded: opens offline) with "
        "the 3-D trajectory, time series with linked zoom, the metrics table (beside the "
        "paper's figures for the paper's scenario), the fuzzy gains over time, the tuner's "
        "control surfaces and, where the folder has them, the sensitivity and robustness "
        "maps and the arena table. Needs slungload[report].",
    )
    p.add_argument("results", metavar="RESULTS_DIR", help="folder written by run, compare, ...")
    p.add_argument(
        "--out", default=None, help=f"HTML file to write (default: RESULTS_DIR/{REPORT_NAME})"
    )
    p.set_defaults(handler=_cmd_report)


def _cmd_report(args: argparse.Namespace) -> int:
    require_plotly()
    target = write_report(args.results, args.out)
    print(f"report written to {target}")
    return 0
