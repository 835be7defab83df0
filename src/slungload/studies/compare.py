"""The paper's experiment: PID against fuzzy PID on the same scenario, plus the ablation.

``slungload compare`` runs the scenario with PID on every channel and with fuzzy
PID on every channel (the fuzzy PID's base gains K0 are the PID's gains, as in
the paper), prints our figures beside the paper's, and writes figures, metrics,
time series and the exact scenarios into one folder.
"""

from __future__ import annotations

import functools
import math
import shutil
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from slungload._io import atomic_folder, write_text_atomic
from slungload.conventions import CHANNELS
from slungload.experiment import (
    DEFAULT_CSV_RATE_HZ,
    DEFAULT_RATE_HZ,
    Result,
    json_text,
    simulate,
    write_run_files,
)
from slungload.metrics import tidy
from slungload.plots.style import controller_label
from slungload.sim.scenario import Scenario
from slungload.studies.common import fmt, headline

PAPER_FIGURES: dict[str, dict[str, float]] = {
    # Che et al., section 3 (Figs. 5 and 6): seconds and degrees
    "pid": {
        "x settling time (s)": 5.0,
        "y settling time (s)": 7.4,
        "z settling time (s)": 35.0,
        "alpha swing error (deg)": 1.7,
        "beta swing error (deg)": 5.7,
        "alpha response time (s)": 20.0,
        "beta response time (s)": 13.0,
    },
    "fuzzy-pid": {
        "x settling time (s)": 3.5,
        "y settling time (s)": 6.5,
        "z settling time (s)": 20.0,
        "alpha swing error (deg)": 1.2,
        "beta swing error (deg)": 4.6,
        "alpha response time (s)": 10.0,
        "beta response time (s)": 11.0,
    },
}
"""The figures the paper reports, to print beside ours."""

LABELS = {k: controller_label(k) for k in ("pid", "fuzzy-pid")}
"""The comparison's controllers by label (:func:`slungload.plots.style.controller_label`)."""


EXPERIMENT_FIELDS = ("plant", "initial", "trajectory", "duration", "disturbance", "sensors",
                     "actuators", "limits", "simulation")  # fmt: skip
"""What makes a scenario the paper's experiment: everything but the controller (and names)."""


@functools.cache
def _paper_dict() -> dict[str, Any]:
    from slungload.sim.scenario import load_scenario

    return load_scenario("paper").to_dict()


def differences_from_paper(scenario: Scenario) -> list[str]:
    """The fields of :data:`EXPERIMENT_FIELDS` in which ``scenario`` differs from ``paper``.

    Empty when ``scenario`` flies the paper's experiment (Table 1 plant, the eq. (20)
    helix, 60 s, no wind, no noise), whatever its gains: the only case where the
    paper's figures belong beside ours. Dotted names, e.g. ``["plant.m", "duration"]``.
    """
    ours, paper = scenario.to_dict(), _paper_dict()
    out: list[str] = []

    def walk(a: Any, b: Any, path: str) -> None:
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b), key=str):
                walk(a.get(k), b.get(k), f"{path}.{k}" if path else str(k))
        elif a != b:
            out.append(path)

    for name in EXPERIMENT_FIELDS:
        walk(ours.get(name), paper.get(name), name)
    return out


def is_paper_experiment(scenario: Scenario) -> bool:
    """True when ``scenario`` is the paper's experiment (see :func:`differences_from_paper`)."""
    return not differences_from_paper(scenario)


def paper_columns(results: Mapping[str, Result]) -> bool:
    """Whether the paper's figures go beside these runs: every run is the paper's experiment."""
    return all(is_paper_experiment(r.scenario) for r in results.values())


def paper_note(results: Mapping[str, Result]) -> str:
    """One line saying whose experiment the table shows (empty for the paper's own)."""
    diffs: list[str] = []
    for r in results.values():
        diffs += [d for d in differences_from_paper(r.scenario) if d not in diffs]
    if not diffs:
        return ""
    shown = ", ".join(diffs[:6]) + (f" and {len(diffs) - 6} more" if len(diffs) > 6 else "")
    return (
        f"the paper's figures are not shown: this is not the paper's experiment "
        f"(it differs in {shown})"
    )


def _lookup(figures: Mapping[str, float | None], name: str) -> float | None:
    return figures.get(name)


def comparison_table(results: Mapping[str, Result], paper: bool | None = None) -> str:
    """A plain-text table: one row per figure, columns ours and (where known) the paper's.

    ``paper=None`` (default) shows the paper's columns only when every run is the
    paper's experiment (:func:`paper_columns`); the paper's are labelled "paper's
    experiment".
    """
    paper = paper_columns(results) if paper is None else paper
    heads = {k: headline(r) for k, r in results.items()}
    names = list(next(iter(heads.values())))
    cols: list[tuple[str, Callable[[str], float | None]]] = []
    for k in results:
        cols.append((f"{LABELS.get(k, k)} (ours)", partial(_lookup, heads[k])))
        if paper and k in PAPER_FIGURES:
            cols.append((f"{LABELS.get(k, k)} (paper)", partial(_lookup, PAPER_FIGURES[k])))
    w0 = max(len(n) for n in names)
    widths = [max(len(h), 8) for h, _ in cols]
    lines = ["  ".join([" " * w0, *(h.rjust(w) for (h, _), w in zip(cols, widths, strict=True))])]
    for n in names:
        cells = [fmt(f(n)).rjust(w) for (_, f), w in zip(cols, widths, strict=True)]
        lines.append("  ".join([n.ljust(w0), *cells]))
    return "\n".join(lines)


def table_markdown(results: Mapping[str, Result], paper: bool | None = None) -> str:
    """The comparison table in Markdown (for the README and ``comparison.md``).

    ``paper`` as in :func:`comparison_table`.
    """
    paper = paper_columns(results) if paper is None else paper
    heads = {k: headline(r) for k, r in results.items()}
    names = list(next(iter(heads.values())))
    header = ["figure"]
    for k in results:
        header.append(f"{LABELS.get(k, k)} (ours)")
        if paper and k in PAPER_FIGURES:
            header.append(f"{LABELS.get(k, k)} (paper)")
    rows = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for n in names:
        cells = [n]
        for k in results:
            cells.append(fmt(heads[k].get(n)))
            if paper and k in PAPER_FIGURES:
                cells.append(fmt(PAPER_FIGURES[k].get(n)))
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


@dataclass(frozen=True)
class Comparison:
    """The runs of one comparison: ``{"pid": Result, "fuzzy-pid": Result}`` and the ablation."""

    results: dict[str, Result]
    ablation: dict[str, Result]

    def table(self) -> str:
        """Our figures, beside the paper's when this is the paper's experiment, as text."""
        return comparison_table(self.results)

    def paper_note(self) -> str:
        """Why the paper's figures are not shown (empty when they are); see :func:`paper_note`."""
        return paper_note(self.results)

    def ablation_table(self) -> str:
        """Swing figures with and without the swing channels."""
        rows = {LABELS.get(k, k): r for k, r in self.results.items()}
        for k, r in self.ablation.items():
            rows[f"{LABELS.get(k, k)}, no swing loop"] = r
        lines = [
            f"{'run':28s} {'alpha peak':>11s} {'beta peak':>10s} {'alpha rms':>10s} "
            f"{'beta rms':>9s}  (deg)"
        ]
        for k, r in rows.items():
            s = r.metrics["swing"]
            lines.append(
                f"{k:28s} {math.degrees(s['alpha']['peak']):11.3f} "
                f"{math.degrees(s['beta']['peak']):10.3f} {math.degrees(s['alpha']['rms']):10.3f} "
                f"{math.degrees(s['beta']['rms']):9.3f}"
            )
        return "\n".join(lines)


def without_swing_loop(scenario: Scenario) -> Scenario:
    """A copy of ``scenario`` with the swing compensation switched off (the ablation)."""
    ctrl = scenario.controller.model_copy(update={"swing_enabled": False})
    return scenario.model_copy(update={"controller": ctrl})


def compare_scenarios(
    scenarios: Mapping[str, Scenario],
    ablation: bool = True,
    progress: Callable[[str], None] | None = None,
    draw_into: Path | None = None,
    rate_hz: float | None = DEFAULT_RATE_HZ,
) -> Comparison:
    """Fly each ``{controller kind: scenario}`` (and each without its swing loop).

    With ``draw_into`` (a folder), the figures of the main runs
    (:func:`figure_jobs`, drawn from the records at ``rate_hz``) are drawn into it
    while the ablation runs fly in a second thread: the compiled loop runs without
    the GIL, so on two cores the drawing costs no wall time. Pass the folder to
    :func:`write_comparison` as ``figures``. The runs are the same either way.
    """
    say = progress or (lambda _msg: None)

    def main_runs() -> dict[str, Result]:
        out: dict[str, Result] = {}
        for kind, s in scenarios.items():
            say(f"running {LABELS.get(kind, kind)} ...")
            out[kind] = simulate(s)
        return out

    def ablations() -> dict[str, Result]:
        out: dict[str, Result] = {}
        for kind, s in scenarios.items():
            say(f"running {LABELS.get(kind, kind)} without the swing loop ...")
            out[kind] = simulate(without_swing_loop(s))
        return out

    if draw_into is None:
        results = main_runs()
        return Comparison(results, ablations() if ablation else {})
    with ThreadPoolExecutor(max_workers=1) as pool:
        pool.submit(_load_plotting)  # matplotlib imported while the main runs fly
        results = main_runs()
        flying = pool.submit(ablations) if ablation else None
        draw_figures(figure_jobs(results, {}, rate_hz), draw_into)
        return Comparison(results, flying.result() if flying is not None else {})


def _load_plotting() -> None:
    from slungload.plots import flight

    flight.load_matplotlib()


def run_comparison(
    scenario: Scenario,
    ablation: bool = True,
    progress: Callable[[str], None] | None = None,
    draw_into: Path | None = None,
    rate_hz: float | None = DEFAULT_RATE_HZ,
) -> Comparison:
    """Fly ``scenario`` with PID and with fuzzy PID on every channel (and without swing loops).

    ``draw_into``, ``rate_hz``: as :func:`compare_scenarios`.
    """
    kinds = ("pid", "fuzzy-pid")
    scenarios = {k: scenario.with_controller(k) for k in kinds}
    return compare_scenarios(scenarios, ablation, progress, draw_into, rate_hz)


def draw_figures(jobs: list[tuple[str, str, tuple[Any, ...]]], folder: Path) -> None:
    """Draw ``(file name, slungload.plots.flight function, args)`` jobs into ``folder``.

    One figure at a time, so only one is in memory. (Two forked drawing processes
    were tried: on the shared 2-core machine they were no faster.)
    """
    from slungload.plots import flight

    for name, function, args in jobs:
        flight.save_figure(getattr(flight, function)(*args), folder / name)


def figure_jobs(
    results: Mapping[str, Result],
    ablation: Mapping[str, Result],
    rate_hz: float | None = DEFAULT_RATE_HZ,
) -> list[tuple[str, str, tuple[Any, ...]]]:
    """The comparison's figures as :func:`draw_figures` jobs, the ablation's last.

    Drawn from the records at ``rate_hz`` (at most 100 Hz: a 60 s line of 6,000 points
    is finer than any screen; None: 100 Hz); no ablation figure without ablation runs.
    """
    plot_rate = DEFAULT_RATE_HZ if rate_hz is None else min(rate_hz, DEFAULT_RATE_HZ)
    drawn = {k: r.decimated(plot_rate) for k, r in results.items()}
    runs = dict(drawn)  # by kind: plots.style names and colours each run
    jobs: list[tuple[str, str, tuple[Any, ...]]] = [
        ("fig4_trajectory.png", "trajectory_views", (runs,)),
        ("fig5_position.png", "position_responses", (runs,)),
        ("fig6_swing.png", "swing_responses", (runs,)),
        ("tracking_errors.png", "tracking_errors", (runs,)),
    ]
    if "fuzzy-pid" in results:
        sc = results["fuzzy-pid"].scenario.controller
        base = {c: (getattr(sc, c).kp, getattr(sc, c).ki, getattr(sc, c).kd) for c in CHANNELS}
        jobs.append(("fuzzy_gains.png", "fuzzy_gains", (drawn["fuzzy-pid"], base)))
    if ablation:
        abl_runs = {
            **runs,
            **{f"{k}, no swing loop": r.decimated(plot_rate) for k, r in ablation.items()},
        }
        jobs.append(("ablation_swing.png", "swing_responses", (abl_runs,)))
    return jobs


def split_unit(figure: str) -> tuple[str, str]:
    """``"x settling time (s)"`` -> ``("x settling time", "s")``; no unit -> ``(figure, "")``."""
    if figure.endswith(")") and " (" in figure:
        name, _, unit = figure[:-1].rpartition(" (")
        return name, unit
    return figure, ""


def summary_csv(summary: Mapping[str, Any]) -> str:
    """``metrics.csv`` of a comparison: ``run,figure,value,unit`` (tidied values)."""
    from slungload.metrics import format_value

    rows = ["run,figure,value,unit"]
    for section, sfx in (("ours", ""), ("ablation", "_no_swing")):
        for k, h in summary.get(section, {}).items():
            for n, v in h.items():
                name, unit = split_unit(n)
                rows.append(f"{k}{sfx},{name},{format_value(v)},{unit}")
    return "\n".join(rows) + "\n"


def _tidy_all(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _tidy_all(v) for k, v in obj.items()}
    if isinstance(obj, float):
        return tidy(obj)
    return obj


def write_comparison(
    comparison: Comparison,
    folder: str | Path,
    overwrite: bool = False,
    *,
    rate_hz: float | None = DEFAULT_RATE_HZ,
    timeseries: bool = True,
    csv_rate_hz: float | None = DEFAULT_CSV_RATE_HZ,
    figures: Path | None = None,
) -> Path:
    """Write figures, tables, metrics, time series and scenarios of a comparison to ``folder``.

    ``rate_hz``, ``timeseries`` and ``csv_rate_hz`` are those of
    :func:`slungload.experiment.save_result`. The figures are :func:`figure_jobs`;
    those already drawn into ``figures`` (:func:`compare_scenarios`' ``draw_into``,
    at the same ``rate_hz``) are copied, the others drawn. The metrics are those of
    the full-rate records.
    """
    folder = Path(folder)
    res = comparison.results
    save: dict[str, Any] = {
        "rate_hz": rate_hz,
        "timeseries": timeseries,
        "csv_rate_hz": csv_rate_hz,
    }
    jobs = figure_jobs(res, comparison.ablation, rate_hz)
    done = {p.stem: p for p in figures.iterdir()} if figures is not None else {}
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        for k, r in res.items():
            write_run_files(r, tmp, tag=k.replace("-", "_"), **save)
        for k, r in comparison.ablation.items():
            write_run_files(r, tmp, tag=f"{k.replace('-', '_')}_no_swing", **save)
        for path in done.values():
            shutil.copyfile(path, tmp / path.name)
        draw_figures([j for j in jobs if Path(j[0]).stem not in done], tmp)
        summary: dict[str, Any] = {"ours": {k: headline(r) for k, r in res.items()}}
        if paper_columns(res):
            summary["paper"] = PAPER_FIGURES
        else:
            summary["paper_not_shown"] = comparison.paper_note()
        summary["status"] = {
            k: {"status": r.status.value, "reason": r.reason} for k, r in res.items()
        }
        if comparison.ablation:
            summary["ablation"] = {k: headline(r) for k, r in comparison.ablation.items()}
        summary = _tidy_all(summary)
        write_text_atomic(tmp / "metrics.json", json_text(summary))
        write_text_atomic(tmp / "metrics.csv", summary_csv(summary))
        md = table_markdown(res)
        if comparison.paper_note():
            md = f"({comparison.paper_note()})\n\n" + md
        if comparison.ablation:
            md += "\n\nAblation (swing loop off):\n\n```\n" + comparison.ablation_table() + "\n```"
        write_text_atomic(tmp / "comparison.md", md + "\n")
    return folder
