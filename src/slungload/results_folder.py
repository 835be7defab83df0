"""Read a results folder (``run``, ``compare``, ``robustness``, ``compare --sensitivity``).

The report and the animation read what the commands wrote through this one
module: :func:`read_results` finds the runs (time series, scenario, metrics,
status) and the study tables in a folder, whatever command wrote it, and hands
back plain objects the figure code draws. A run is a ``metadata[_tag].json``
beside its ``scenario[_tag].toml``; its time series is the file its metadata names,
read with :func:`slungload.experiment.load_timeseries` (whatever its format);
scenarios are read with :func:`slungload.sim.scenario.load_scenario`.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.conventions import OUTER_CHANNELS
from slungload.errors import ConfigError, shown
from slungload.sim.simulator import LabelledColumns

UNNAMED_RUN = "run"
"""Display name of a single run (file tag "") whose channels mix controller kinds; every
other run is named by :func:`slungload.plots.style.controller_label`, the one label table."""


def tag_kind(tag: str) -> str:
    """The run name a file tag stands for: ``"zvd_pid"`` -> ``"zvd+pid"``.

    ``"fuzzy_pid_no_swing"`` -> ``"fuzzy-pid, no swing loop"``.

    Tags are names with ``-`` and ``+`` written ``_`` (``write_run_files``); a
    leading shaper (``zv``, ``zvd``, ``ei``) is followed by ``+``.
    """
    from slungload.plots.style import SHAPERS

    base = tag.removesuffix("_no_swing")
    variant = ", no swing loop" if base != tag else ""
    shaper, _, rest = base.partition("_")
    if shaper in SHAPERS and rest:
        return f"{shaper}+{rest.replace('_', '-')}{variant}"
    return f"{base.replace('_', '-')}{variant}"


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
        ``{figure: (value, unit)}`` from its ``metrics.csv`` (units as in the tables),
        empty when missing.
    status : str
        "completed" or why it stopped.
    events : ndarray, shape (k, 4)
        Its cable events (metadata's ``cable_events``): rows time (s), kind (-1 slack,
        +1 snap), impulse (N s), separation speed (m/s); empty for a taut-only run.
    """

    tag: str
    t: NDArray[np.float64]
    data: NDArray[np.float64]
    labels: tuple[str, ...]
    scenario: Any = None
    metrics: dict[str, Any] = field(default_factory=dict)
    status: str = "completed"
    events: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4)))

    @property
    def label(self) -> str:
        """Display name (``PID``, ``fuzzy PID``, ``LQI``, ``ZVD + PID``, ...).

        From :func:`slungload.plots.style.controller_label` of the kind the file tag
        names (a single run, tag "", by its controller), so the report, the
        animation and the printed tables say the same.
        """
        from slungload.plots.style import controller_label

        if not self.tag:
            return controller_label(self.controller) if self.controller else UNNAMED_RUN
        return controller_label(tag_kind(self.tag))

    @property
    def controller(self) -> str | None:
        """``pid`` or ``fuzzy-pid`` when every channel uses it, else None."""
        sc = getattr(self.scenario, "controller", None)
        if sc is None:
            return None
        kinds = {sc.channel_kind(c) for c in OUTER_CHANNELS}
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
    summary : dict
        A comparison's figures (its ``metrics.json``): ``ours`` ``{kind: {figure:
        value}}``, ``paper`` (only when the runs are the paper's experiment), ``ablation``.
    """

    path: Path
    runs: dict[str, SavedRun]
    tables: dict[str, list[dict[str, Any]]]
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def recorded(self) -> dict[str, SavedRun]:
        """The runs with a saved time series."""
        return {k: r for k, r in self.runs.items() if r.t.size}

    @property
    def main_runs(self) -> dict[str, SavedRun]:
        """The runs that are not ablations (no ``_no_swing`` suffix)."""
        return {k: r for k, r in self.runs.items() if not k.endswith("no_swing")}


def inside(folder: Path, name: str, named_in: str = "") -> Path:
    """``folder / name``, refused unless it stays inside ``folder`` (symlinks followed).

    A results folder may come from anyone: a file it names (``metadata.json``'s
    ``timeseries.file``) or holds (a symlink) must not make a reader open a file
    elsewhere. ``named_in`` says where ``name`` was read, for the message.

    Raises
    ------
    ConfigError
        ``name`` is absolute, climbs out with ``..``, or resolves outside ``folder``.
    """
    where = f"{named_in}: " if named_in else ""
    rel = Path(name)
    if rel.is_absolute() or rel.drive or ".." in rel.parts or not rel.parts:
        raise ConfigError(
            f"{where}{shown(name)} is not a file of the results folder {folder} (a folder "
            "names its own files by a relative name, without '..')"
        )
    path = folder / rel
    root = folder.resolve()
    if not path.resolve().is_relative_to(root):
        raise ConfigError(
            f"{where}{path}: leads outside the results folder {folder} (a symlink to "
            f"{path.resolve()}); not read"
        )
    return path


def _cell(v: str) -> Any:
    try:
        return float(v)
    except ValueError:
        return v


def read_table(path: Path) -> list[dict[str, Any]]:
    """A CSV file as rows of ``{column: value}`` (numbers as float)."""
    with path.open(newline="", encoding="utf-8") as fh:
        return [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(fh)]


TABLES = (
    "sensitivity_pairs",
    "sensitivity_runs",
    "robustness_pairs",
    "robustness",
    "arena",
    "fronts",
)
"""Study tables (``<name>.csv``) a folder may hold."""


def _json(path: Path) -> dict[str, Any]:
    path = inside(path.parent, path.name)  # a symlink out is refused, not read
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _read_run(folder: Path, tag: str, series: Path | None) -> SavedRun:
    from slungload.experiment import events_from_records, load_timeseries
    from slungload.sim.scenario import load_scenario

    sfx = f"_{tag}" if tag else ""
    if series is not None:
        t, data, labels = load_timeseries(series)
    else:
        t, data, labels = np.empty(0), np.empty((0, 0)), ()
    scen_path = inside(folder, f"scenario{sfx}.toml")
    scenario = None
    if scen_path.exists():
        _tuner_inside(folder, scen_path)
        scenario = load_scenario(scen_path)
    meta = _json(folder / f"metadata{sfx}.json")
    csv_path = inside(folder, f"metrics{sfx}.csv")
    metrics = read_table(csv_path) if csv_path.exists() else []
    return SavedRun(
        tag=tag,
        t=np.asarray(t, dtype=float),
        data=np.asarray(data, dtype=float),
        labels=tuple(labels),
        scenario=scenario,
        metrics={str(r["metric"]): (r["value"], str(r.get("unit") or "")) for r in metrics},
        status=str(meta.get("status", "completed")),
        events=events_from_records(meta.get("cable_events", [])),
    )


def _tuner_inside(folder: Path, scen_path: Path) -> None:
    """Refuse a saved scenario whose tuner file is outside the folder (before it is read).

    A results folder keeps a copy of its tuner (``inputs/``) and names it by a path
    relative to the folder; a name that leads elsewhere is refused, not opened.
    """
    import tomllib

    try:
        data = tomllib.loads(scen_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return  # load_scenario reports it, naming the file
    ctrl = data.get("controller")
    tuner = ctrl.get("tuner") if isinstance(ctrl, dict) else None
    if isinstance(tuner, str) and tuner != "paper":
        inside(folder, tuner, f"{scen_path}: field 'controller.tuner'")


def _series_file(folder: Path, tag: str) -> Path | None:
    """The time series of run ``tag``: named in its metadata, else the older ``.npz``."""
    sfx = f"_{tag}" if tag else ""
    saved = _json(folder / f"metadata{sfx}.json").get("timeseries", {})
    if isinstance(saved, dict) and saved.get("file"):
        named = f"{folder / f'metadata{sfx}.json'}: field 'timeseries.file'"
        path = inside(folder, str(saved["file"]), named)
        return path if path.exists() else None
    old = inside(folder, f"timeseries{sfx}.npz")
    return old if old.exists() else None


def read_results(folder: str | Path) -> ResultsFolder:
    """Read the runs and study tables of ``folder``.

    Raises
    ------
    ConfigError
        ``folder`` does not exist or holds neither a run nor a study table.
    """
    from slungload._io import recover_folder

    path = Path(folder)
    recover_folder(path)  # a results folder a killed --overwrite left set aside
    if not path.is_dir():
        raise ConfigError(f"{path}: no such folder (write one with slungload run, compare, ...)")
    order = {"pid": 0, "fuzzy_pid": 1}

    def rank(tag: str) -> tuple[bool, int, str]:
        return tag.endswith("no_swing"), order.get(tag.removesuffix("_no_swing"), 2), tag

    runs: dict[str, SavedRun] = {}
    tags = [p.stem.removeprefix("metadata").lstrip("_") for p in path.glob("metadata*.json")]
    for tag in sorted(tags, key=rank):
        if (path / f"scenario{'_' + tag if tag else ''}.toml").exists():
            runs[tag] = _read_run(path, tag, _series_file(path, tag))
    tables = {
        n: read_table(inside(path, f"{n}.csv")) for n in TABLES if (path / f"{n}.csv").exists()
    }
    arena = _json(path / "arena.json")
    if "ours" in arena:
        tables["arena"] = summary_rows(arena)
    if not runs and not tables:
        raise ConfigError(
            f"{path}: no results found (expected the runs of slungload run or compare, "
            "or the CSV tables of robustness / compare --sensitivity)"
        )
    summary = _json(path / "metrics.json")
    return ResultsFolder(path, runs, tables, summary if "ours" in summary else {})


def summary_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """A comparison's or an arena's ``{"ours": {kind: {figure: v}}, "paper": ...}`` as rows.

    One row per figure: ``{"figure": name, "<kind> (ours)": v, "<kind> (paper)": v, ...}``,
    the paper's column beside ours where the summary has it.
    """
    from slungload.plots.style import controller_label

    ours, paper = summary.get("ours", {}), summary.get("paper", {})
    if not ours:
        return []
    names: list[str] = []
    for figures in ours.values():
        names += [n for n in figures if n not in names]
    rows = []
    for n in names:
        row: dict[str, Any] = {"figure": n}
        for kind, figures in ours.items():
            row[f"{controller_label(kind)} (ours)"] = figures.get(n)
            if kind in paper:
                row[f"{controller_label(kind)} (paper)"] = paper[kind].get(n)
        rows.append(row)
    return rows
