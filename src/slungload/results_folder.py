"""Read a results folder (``run``, ``compare``, ``robustness``, ``compare --sensitivity``).

The report and the animation read what the commands wrote through this one
module: :func:`read_results` finds the runs (time series, scenario, metrics,
status) and the study tables in a folder, whatever command wrote it, and hands
back plain objects the figure code draws. Time series are read with
:func:`slungload.experiment.load_timeseries`, scenarios with
:func:`slungload.sim.scenario.load_scenario`.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.errors import ConfigError
from slungload.sim.simulator import LabelledColumns

RUN_LABELS = {
    "": "run",
    "pid": "PID",
    "fuzzy_pid": "fuzzy PID",
    "pid_no_swing": "PID, no swing loop",
    "fuzzy_pid_no_swing": "fuzzy PID, no swing loop",
}
"""Display name of a run by the tag its files carry (``timeseries_<tag>``)."""


@dataclass(frozen=True)
class SavedRun(LabelledColumns):
    """One saved run: its time series and what else the folder holds about it.

    Attributes
    ----------
    tag : str
        Suffix of its files ("" for a single run, "pid", "fuzzy_pid", ...).
    t : ndarray, shape (N,)
        Sample times, s.
    data : ndarray, shape (N, len(labels))
        Recorded signals, SI units.
    labels : tuple of str
    scenario : Scenario or None
        The scenario that produced it (None when its file is missing).
    metrics : dict
        Its figures (``metrics.json``), empty when missing.
    status : str
        "completed" or why it stopped.
    """

    tag: str
    t: NDArray[np.float64]
    data: NDArray[np.float64]
    labels: tuple[str, ...]
    scenario: Any = None
    metrics: dict[str, Any] = field(default_factory=dict)
    status: str = "completed"

    @property
    def label(self) -> str:
        """Display name (``PID``, ``fuzzy PID``, ...)."""
        return RUN_LABELS.get(self.tag, self.tag.replace("_", " "))

    @property
    def controller(self) -> str | None:
        """``pid`` or ``fuzzy-pid`` when every channel uses it, else None."""
        sc = getattr(self.scenario, "controller", None)
        if sc is None:
            return None
        kinds = {getattr(sc, c).kind or sc.kind for c in ("x", "y", "z", "alpha", "beta")}
        return kinds.pop() if len(kinds) == 1 else None


@dataclass(frozen=True)
class ResultsFolder:
    """Everything a results folder holds that the report and the animation show.

    Attributes
    ----------
    path : Path
    runs : dict
        ``{tag: SavedRun}``, main runs first, then ablation runs (``*_no_swing``).
    tables : dict
        ``{name: rows}`` of the study tables found (``sensitivity_pairs``,
        ``robustness_pairs``, ``robustness``, ``sensitivity_runs``, ``arena``...).
    paper_figures : dict
        The paper's figures when the folder is a comparison of the paper's scenario.
    """

    path: Path
    runs: dict[str, SavedRun]
    tables: dict[str, list[dict[str, Any]]]
    paper_figures: dict[str, dict[str, float]] = field(default_factory=dict)

    @property
    def main_runs(self) -> dict[str, SavedRun]:
        """The runs that are not ablations (no ``_no_swing`` suffix)."""
        return {k: r for k, r in self.runs.items() if not k.endswith("no_swing")}


def _cell(v: str) -> Any:
    try:
        return float(v)
    except ValueError:
        return v


def read_table(path: Path) -> list[dict[str, Any]]:
    """A CSV file as rows of ``{column: value}`` (numbers as float)."""
    with path.open(newline="", encoding="utf-8") as fh:
        return [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(fh)]


TABLES = ("sensitivity_pairs", "sensitivity_runs", "robustness_pairs", "robustness", "arena")
"""Study tables (``<name>.csv``) a folder may hold."""


def _json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _read_run(folder: Path, tag: str, npz: Path) -> SavedRun:
    from slungload.experiment import load_timeseries
    from slungload.sim.scenario import load_scenario

    sfx = f"_{tag}" if tag else ""
    t, data, labels = load_timeseries(npz)
    scen_path = folder / f"scenario{sfx}.toml"
    scenario = load_scenario(scen_path) if scen_path.exists() else None
    meta = _json(folder / f"metadata{sfx}.json")
    return SavedRun(
        tag=tag,
        t=np.asarray(t, dtype=float),
        data=np.asarray(data, dtype=float),
        labels=tuple(labels),
        scenario=scenario,
        metrics=_json(folder / f"metrics{sfx}.json"),
        status=str(meta.get("status", "completed")),
    )


def _is_paper(runs: dict[str, SavedRun]) -> bool:
    from slungload.sim.scenario import load_scenario

    try:
        paper = load_scenario("paper")
    except Exception:  # pragma: no cover - the built-in scenario always loads
        return False
    for r in runs.values():
        kind = r.controller
        if r.scenario is None or kind is None:
            return False
        ref = paper.with_controller(kind)
        if r.scenario.model_dump(exclude={"controller": {"tuner"}}) != ref.model_dump(
            exclude={"controller": {"tuner"}}
        ):
            return False
    return bool(runs)


def read_results(folder: str | Path) -> ResultsFolder:
    """Read the runs and study tables of ``folder``.

    Raises
    ------
    ConfigError
        ``folder`` does not exist or holds neither a run nor a study table.
    """
    path = Path(folder)
    if not path.is_dir():
        raise ConfigError(f"{path}: no such folder (write one with slungload run, compare, ...)")
    runs: dict[str, SavedRun] = {}
    order = {"pid": 0, "fuzzy_pid": 1}

    def rank(p: Path) -> tuple[bool, int, str]:
        tag = p.stem.removeprefix("timeseries").lstrip("_")
        return tag.endswith("no_swing"), order.get(tag.removesuffix("_no_swing"), 2), tag

    found = sorted(path.glob("timeseries*.npz"), key=rank)
    for npz in found:
        tag = npz.stem.removeprefix("timeseries").lstrip("_")
        runs[tag] = _read_run(path, tag, npz)
    tables = {n: read_table(path / f"{n}.csv") for n in TABLES if (path / f"{n}.csv").exists()}
    if not runs and not tables:
        raise ConfigError(
            f"{path}: no results found (expected timeseries*.npz from slungload run or compare, "
            "or the CSV tables of robustness / compare --sensitivity)"
        )
    paper: dict[str, dict[str, float]] = {}
    main = {k: r for k, r in runs.items() if not k.endswith("no_swing")}
    if _is_paper(main):
        from slungload.compare import PAPER_FIGURES

        paper = PAPER_FIGURES
    return ResultsFolder(path, runs, tables, paper)
