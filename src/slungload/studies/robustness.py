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

Integral limits. An unknown load mass ``dm`` needs a steady vertical correction
``a_z = dm g / (M + m_nom)`` from the z integrator, and a constant force ``F`` a
horizontal one ``F / (M + m_nom)`` (the cascade turns accelerations into forces
with its nominal total mass). A clamp below that leaves a steady error
``(a - limit) / kp`` for either controller alike, and the study would measure
the clamp. By default (``integral_limits="sized"``) each position channel's
``integral_limit`` is the scenario's plus the largest steady correction any
condition of the grid needs (:func:`steady_corrections`), the same for every
condition and both controllers: a controller designed for the payload range.
``integral_limits="scenario"`` keeps the scenario's limits; the study's headline
then counts the conditions in which a clamp binds.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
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
    "INTEGRAL_LIMIT_MODES",
    "RobustnessGrid",
    "RobustnessStudy",
    "clamp_bound_conditions",
    "integral_limits",
    "run_robustness",
    "steady_correction",
    "steady_corrections",
    "write_robustness",
]

CONDITION_KEYS = ("load mass (kg)", "cable (m)", "wind x (N)", "gust std (N)")

INTEGRAL_LIMIT_MODES = ("sized", "scenario")
"""``sized``: position integral limits sized for the grid; ``scenario``: as in the scenario."""

POSITION_CHANNELS = ("x", "y", "z")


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


def _nominal(scenario: Scenario, descriptive: str, symbol: str) -> float:
    """A value of the controller's nominal model, or the plant's where it gives none."""
    nom = scenario.controller.nominal
    value = getattr(nom, descriptive)
    return float(value if value is not None else getattr(scenario.plant.params(), symbol))


def _nominal_mass(scenario: Scenario) -> float:
    """The controller's nominal load mass, kg (the plant's unless ``[controller.nominal]``)."""
    return _nominal(scenario, "load_mass", "m")


def steady_correction(
    scenario: Scenario, condition: dict[str, float], controller_knows_load: bool = False
) -> dict[str, float]:
    """Steady acceleration each position integrator must hold in ``condition``, m/s^2.

    At rest on the reference the cascade commands the force ``M_t (g e_z + a)`` with
    its nominal total mass ``M_t = M + m_nom``; the plant needs ``(M + m) g e_z - F``
    with ``F`` the constant external force (wind on the UAV and on the load). So the
    integrators must supply ``a = ((m - m_nom) g e_z - F) / M_t``: per axis
    ``|a_x| = |F_x| / M_t``, ``|a_y| = |F_y| / M_t`` and
    ``|a_z| = |((M + m) g - F_z) / M_t - g_nom|``, which is ``|(m - m_nom) g - F_z| / M_t``
    when the controller's nominal ``M`` and ``g`` (``[controller.nominal]``) are the plant's.

    Returns
    -------
    dict[str, float]
        ``{"x": |a_x|, "y": |a_y|, "z": |a_z|}``, m/s^2.
    """
    plant = scenario.plant.params()
    big_m = _nominal(scenario, "uav_mass", "M")
    g = _nominal(scenario, "gravity", "g")
    m = condition["load mass (kg)"]
    m_nom = m if controller_knows_load else _nominal_mass(scenario)
    mt = big_m + m_nom
    f_load = scenario.disturbance.wind_force_load
    force = (condition["wind x (N)"] + f_load[0], f_load[1], f_load[2])
    plant_weight = (plant.M + m) * plant.g
    return {
        "x": abs(force[0]) / mt,
        "y": abs(force[1]) / mt,
        "z": abs((plant_weight - force[2]) / mt - g),
    }


def steady_corrections(
    scenario: Scenario, grid: RobustnessGrid, controller_knows_load: bool = False
) -> dict[str, float]:
    """The largest :func:`steady_correction` over the grid, per position axis, m/s^2."""
    out = dict.fromkeys(POSITION_CHANNELS, 0.0)
    for cond in grid.conditions():
        for axis, a in steady_correction(scenario, cond, controller_knows_load).items():
            out[axis] = max(out[axis], a)
    return out


def integral_limits(
    scenario: Scenario,
    grid: RobustnessGrid,
    mode: str = "sized",
    controller_knows_load: bool = False,
) -> dict[str, float]:
    """The position channels' ``integral_limit`` the study flies, m/s^2.

    ``"sized"``: the scenario's limit plus the largest steady correction of the grid
    (so every condition keeps the headroom the scenario gives its own flight);
    ``"scenario"``: the scenario's limits unchanged.
    """
    if mode not in INTEGRAL_LIMIT_MODES:
        raise ConfigError(
            f"integral_limits must be one of {', '.join(INTEGRAL_LIMIT_MODES)}, got {mode!r}"
        )
    own = {c: float(getattr(scenario.controller, c).integral_limit) for c in POSITION_CHANNELS}
    if mode == "scenario":
        return own
    need = steady_corrections(scenario, grid, controller_knows_load)
    return {c: own[c] + need[c] for c in POSITION_CHANNELS}


def clamp_bound_conditions(
    scenario: Scenario,
    grid: RobustnessGrid,
    limits: dict[str, float],
    controller_knows_load: bool = False,
) -> list[dict[str, Any]]:
    """Conditions whose steady correction exceeds a limit: ``{**condition, "axes": [...]}``.

    In these the steady error is set by the clamp, ``(a - limit) / kp``, not by
    either controller.
    """
    out = []
    for cond in grid.conditions():
        need = steady_correction(scenario, cond, controller_knows_load)
        axes = [c for c in POSITION_CHANNELS if need[c] > limits[c] * (1 + 1e-12)]
        if axes:
            out.append({**cond, "axes": axes})
    return out


def condition_scenario(
    scenario: Scenario,
    controller: str,
    condition: dict[str, float],
    duration: float | None = None,
    controller_knows_load: bool = False,
    limits: dict[str, float] | None = None,
) -> Scenario:
    """``scenario`` with ``controller`` on every channel, flown in ``condition``.

    ``limits`` (``{channel: integral_limit}``, m/s^2) replaces the position channels'
    integral limits (see :func:`integral_limits`).
    """
    base = scenario.with_controller(controller)
    nominal_m = _nominal_mass(base)
    overrides: dict[str, Any] = {
        "plant": {
            "load_mass": condition["load mass (kg)"],
            "cable_length": condition["cable (m)"],
        },
        "disturbance": {
            "wind_force_uav": [condition["wind x (N)"], 0.0, 0.0],
            "gust_std_uav": condition["gust std (N)"],
        },
    }
    ctrl: dict[str, Any] = {}
    if not controller_knows_load:
        ctrl["nominal"] = {"load_mass": nominal_m}
    for c, v in (limits or {}).items():
        ctrl[c] = {"integral_limit": v}
    if ctrl:
        overrides["controller"] = ctrl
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
    limits_mode: str = "sized"
    integral_limits: dict[str, float] = field(default_factory=dict)
    scenario_limits: dict[str, float] = field(default_factory=dict)
    clamp_bound: list[dict[str, Any]] = field(default_factory=list)

    def table(self) -> str:
        """Per metric, the share of conditions fuzzy PID wins (Markdown)."""
        return shares_markdown(self.shares)

    def headline(self) -> str:
        """What the study's numbers rest on: the integral limits, and where a clamp binds."""
        lim = ", ".join(f"{c} {v:.3g}" for c, v in self.integral_limits.items())
        n = len(self.grid.conditions())
        if self.limits_mode == "sized":
            own = ", ".join(f"{c} {v:.3g}" for c, v in self.scenario_limits.items())
            text = (
                f"Position integral limits sized for the grid: {lim} m/s^2 (the scenario's "
                f"{own} plus the largest steady correction a condition needs, "
                f"dm g / (M + m_nom) on z and F / (M + m_nom) for a constant force F)."
            )
        else:
            text = f"Position integral limits as in the scenario: {lim} m/s^2."
        if self.clamp_bound:
            k = len(self.clamp_bound)
            axes = sorted({a for c in self.clamp_bound for a in c["axes"]})
            text += (
                f" The conclusion is driven by these limits: in {k} of {n} conditions "
                f"({k / n:.0%}) the {'/'.join(axes)} integrator cannot hold the steady "
                "correction, so both controllers keep a steady error set by the clamp, "
                "not by their tuning."
            )
        else:
            text += f" No limit binds in steady state in any of the {n} conditions."
        return text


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
    limits: str = "sized",
    scheduler: str | None = None,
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
    controllers : sequence of str
        The controller kinds flown.
    progress : callable, optional
        Called with a line of text after every run.
    limits : {"sized", "scenario"}
        Position integral limits: sized for the grid (default) or the scenario's;
        see :func:`integral_limits`.
    scheduler : str, optional
        Dask scheduler ``tcp://HOST:PORT`` (see :mod:`slungload.cluster`).

    Returns
    -------
    RobustnessStudy
        ``rows``: one per (condition, controller) with ``controller``, the
        condition and :func:`~slungload.studies.common.summarise`'s figures.
    """
    grid = grid or RobustnessGrid()
    margin = check_margin(margin)
    own = integral_limits(scenario, grid, "scenario")
    flown = integral_limits(scenario, grid, limits, controller_knows_load)
    conditions = grid.conditions()
    keys, scenarios = [], []
    for cond in conditions:
        for kind in controllers:
            keys.append({"controller": kind, **cond})
            scenarios.append(
                condition_scenario(
                    scenario, kind, cond, duration, controller_knows_load,
                    flown if limits == "sized" else None,
                )
            )  # fmt: skip
    summaries = run_summaries(
        scenarios, runner, workers, swing_weight, progress, scheduler=scheduler, desc="robustness"
    )
    rows = [{**k, **s} for k, s in zip(keys, summaries, strict=True)]
    pairs: list[dict[str, Any]] = []
    if {"pid", "fuzzy-pid"} <= set(controllers):
        metrics = compared_metrics(summaries)
        by = {(r["controller"], *(r[k] for k in CONDITION_KEYS)): r for r in rows}
        for cond in conditions:
            c = tuple(cond[k] for k in CONDITION_KEYS)
            pairs += pairwise(by[("pid", *c)], by[("fuzzy-pid", *c)], metrics, cond, margin)
    bound = clamp_bound_conditions(scenario, grid, flown, controller_knows_load)
    return RobustnessStudy(grid, rows, pairs, win_shares(pairs), margin, limits, flown, own, bound)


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
            study.headline(),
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
