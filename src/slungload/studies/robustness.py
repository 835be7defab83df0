"""Both controllers, unchanged, over load mass, cable length and wind.

The seed paper's claim is that fuzzy PID tracks better and swings less than PID.
This study flies both controllers, with the scenario's gains left as they are,
over the full grid of

* load mass ``m``: 0.05, 0.1, 0.2, 0.35, 0.5 kg,
* cable length ``l``: 0.2, 0.3, 0.5, 0.75, 1.0 m,
* a constant wind force on the UAV along +x: 0, 1, 2 N
  (``[disturbance] wind_force_uav``; the load's wind force is the scenario's),
* optionally gusts on the UAV: the standard deviation ``gust_std_uav`` (N) of the
  scenario's Gauss-Markov gusts (correlation time ``gust_tau``, seeded by the
  scenario's seed, so both controllers meet the same gusts); default 0 only,

and reports every run's figures and, per figure, in what share of the
conditions fuzzy PID beats PID. The controllers are unchanged: their nominal
model (``[controller.nominal]``) keeps the scenario's load mass, so the cascade
does not learn the new mass (``controller_knows_load=True`` lets it).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from slungload._io import atomic_folder, write_text_atomic
from slungload.errors import ConfigError
from slungload.sim.scenario import Scenario
from slungload.studies.common import (
    DEFAULT_SWING_WEIGHT,
    Progress,
    Runner,
    check_margin,
    compared_metrics,
    pairwise,
    revalidated,
    rows_csv,
    rows_markdown,
    run_summaries,
    shares_markdown,
    win_shares,
)

__all__ = [
    "CONDITION_KEYS",
    "RobustnessGrid",
    "RobustnessStudy",
    "run_robustness",
    "write_robustness",
]

CONDITION_KEYS = ("load mass (kg)", "cable (m)", "wind x (N)", "gust std (N)")


def _check_levels(name: str, values: Sequence[float], positive: bool) -> tuple[float, ...]:
    out = tuple(float(v) for v in values)
    if not out:
        raise ConfigError(f"robustness grid: {name} needs at least one value")
    for v in out:
        if not math.isfinite(v) or (positive and v <= 0):
            allowed = "finite and > 0" if positive else "finite"
            raise ConfigError(f"robustness grid: {name} values must be {allowed}, got {v!r}")
    return out


@dataclass(frozen=True)
class RobustnessGrid:
    """The conditions: every combination of ``masses`` (kg), ``cables`` (m), ``winds`` (N).

    ``winds`` is the constant force on the UAV along +x; ``gusts`` the standard
    deviation of the gust force on the UAV per axis (N, >= 0).
    """

    masses: tuple[float, ...] = (0.05, 0.1, 0.2, 0.35, 0.5)
    cables: tuple[float, ...] = (0.2, 0.3, 0.5, 0.75, 1.0)
    winds: tuple[float, ...] = (0.0, 1.0, 2.0)
    gusts: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        object.__setattr__(self, "masses", _check_levels("masses", self.masses, True))
        object.__setattr__(self, "cables", _check_levels("cables", self.cables, True))
        object.__setattr__(self, "winds", _check_levels("winds", self.winds, False))
        gusts = _check_levels("gusts", self.gusts, False)
        if min(gusts) < 0:
            raise ConfigError(f"robustness grid: gusts values must be >= 0 (N), got {gusts}")
        object.__setattr__(self, "gusts", gusts)

    def conditions(self) -> list[dict[str, float]]:
        """Every condition, masses slowest, gusts fastest."""
        return [
            dict(zip(CONDITION_KEYS, c, strict=True))
            for c in itertools.product(self.masses, self.cables, self.winds, self.gusts)
        ]


def condition_scenario(
    scenario: Scenario,
    controller: str,
    condition: dict[str, float],
    duration: float | None = None,
    controller_knows_load: bool = False,
) -> Scenario:
    """``scenario`` with ``controller`` on every channel, flown in ``condition``."""
    base = scenario.with_controller(controller)
    nominal_m = base.controller.nominal.m if base.controller.nominal.m is not None else base.plant.m
    overrides: dict[str, Any] = {
        "plant": {"m": condition["load mass (kg)"], "l": condition["cable (m)"]},
        "disturbance": {
            "wind_force_uav": [condition["wind x (N)"], 0.0, 0.0],
            "gust_std_uav": condition["gust std (N)"],
        },
    }
    if not controller_knows_load:
        overrides["controller"] = {"nominal": {"m": nominal_m}}
    if duration is not None:
        overrides["duration"] = duration
    label = ", ".join(f"{k} = {v:g}" for k, v in condition.items())
    return revalidated(base, overrides, f"robustness condition ({label})")


@dataclass(frozen=True)
class RobustnessStudy:
    """Rows of every run, the PID-vs-fuzzy pairs per condition and metric, and win shares."""

    grid: RobustnessGrid
    rows: list[dict[str, Any]]
    pairs: list[dict[str, Any]]
    shares: dict[str, dict[str, float]]
    margin: float = 0.0

    def table(self) -> str:
        """Per metric, the share of conditions fuzzy PID wins (Markdown)."""
        return shares_markdown(self.shares)


def run_robustness(
    scenario: Scenario,
    grid: RobustnessGrid | None = None,
    *,
    runner: Runner | None = None,
    workers: int | None = None,
    duration: float | None = None,
    swing_weight: float = DEFAULT_SWING_WEIGHT,
    margin: float = 0.0,
    controller_knows_load: bool = False,
    controllers: Sequence[str] = ("pid", "fuzzy-pid"),
    progress: Progress | None = None,
) -> RobustnessStudy:
    """Fly every controller of ``controllers`` in every condition of ``grid``.

    Parameters
    ----------
    scenario : Scenario
        The gains and everything else not varied.
    grid : RobustnessGrid, optional
        Default: 5 masses x 5 cables x 3 winds = 75 conditions.
    runner, workers :
        As in :func:`slungload.studies.common.run_summaries`.
    duration : float, optional
        Override of the simulated time, s.
    swing_weight : float
        ``w`` of the reported cost, m/rad.
    margin : float
        A win needs a figure lower by more than this fraction (default 0: strictly
        lower); see :func:`slungload.studies.common.outcome`.
    controller_knows_load : bool
        False (default): the controller's nominal load mass stays the scenario's.

    Returns
    -------
    RobustnessStudy
        ``rows``: one per (condition, controller) with ``controller``, the
        condition and :func:`~slungload.studies.common.summarise`'s figures.
    """
    grid = grid or RobustnessGrid()
    margin = check_margin(margin)
    conditions = grid.conditions()
    keys, scenarios = [], []
    for cond in conditions:
        for kind in controllers:
            keys.append({"controller": kind, **cond})
            scenarios.append(
                condition_scenario(scenario, kind, cond, duration, controller_knows_load)
            )
    summaries = run_summaries(scenarios, runner, workers, swing_weight, progress)
    rows = [{**k, **s} for k, s in zip(keys, summaries, strict=True)]
    pairs: list[dict[str, Any]] = []
    if {"pid", "fuzzy-pid"} <= set(controllers):
        metrics = compared_metrics(summaries)
        by = {(r["controller"], *(r[k] for k in CONDITION_KEYS)): r for r in rows}
        for cond in conditions:
            c = tuple(cond[k] for k in CONDITION_KEYS)
            pairs += pairwise(by[("pid", *c)], by[("fuzzy-pid", *c)], metrics, cond, margin)
    return RobustnessStudy(grid, rows, pairs, win_shares(pairs), margin)


_MD_COLUMNS = (
    "controller", *CONDITION_KEYS, "status", "cost", "x RMSE (m)", "y RMSE (m)", "z RMSE (m)",
    "alpha swing error (deg)", "beta swing error (deg)", "beta response time (s)",
    "steady thrust (N)", "steady pitch (deg)",
)  # fmt: skip


def write_robustness(study: RobustnessStudy, folder: str | Path, overwrite: bool = False) -> Path:
    """Write ``robustness.csv`` (every run), ``robustness_pairs.csv``, ``robustness.md``.

    With both controllers flown, also ``robustness_heatmap.png`` (per metric, the share
    of conditions fuzzy PID wins, overall and per level of each varied quantity).
    """
    from slungload.plots import flight
    from slungload.studies import figures as studies

    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        write_text_atomic(tmp / "robustness.csv", rows_csv(study.rows))
        write_text_atomic(tmp / "robustness_pairs.csv", rows_csv(study.pairs))
        md = [
            "# Robustness: both controllers, unchanged",
            "",
            f"Load masses {list(study.grid.masses)} kg, cables {list(study.grid.cables)} m, "
            f"constant wind on the UAV along +x {list(study.grid.winds)} N, "
            f"gusts on the UAV (std per axis) {list(study.grid.gusts)} N. A win needs a "
            f"figure lower by more than {study.margin:.0%}.",
            "",
            "## Share of conditions where fuzzy PID beats PID",
            "",
            study.table(),
            "",
            "## Every run",
            "",
            rows_markdown(study.rows, _MD_COLUMNS),
            "",
        ]
        write_text_atomic(tmp / "robustness.md", "\n".join(md))
        if study.pairs:
            fig = studies.robustness_heatmap(study)
            flight.save_figure(fig, tmp / "robustness_heatmap.png")
    return folder
