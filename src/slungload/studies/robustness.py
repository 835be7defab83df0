"""Every controller, unchanged, over load mass, cable length and wind.

The claim of Che et al. ("Research on Anti-swing Control of UAV Hanging System
Based on Fuzzy PID") is that fuzzy PID tracks better and swings less than PID.
This study flies any set of controllers (by default PID and fuzzy PID; any kind
the scenario can fly, ``scenario.with_controller(kind)``, and ``SHAPER+KIND``
where the scenario has a ``[shaper]`` table), with the scenario's settings (or
each controller's own scenario, e.g. a tuned one) left as they are, over the full
grid of

* load mass ``m``: 0.05, 0.1, 0.2, 0.35, 0.5 kg,
* cable length ``l``: 0.2, 0.3, 0.5, 0.75, 1.0 m,
* a constant wind force on the UAV along +x: 0, 1, 2 N
  (``[disturbance] wind_force_uav``; the load's wind force is the scenario's),
* optionally gusts on the UAV: the standard deviation ``gust_std_uav`` (N) of the
  scenario's Gauss-Markov gusts (correlation time ``gust_tau``, seeded by the
  scenario's seed, so both controllers meet the same gusts); default 0 only,

and reports every run's figures; per controller the median, worst case (max)
and failures of the cost and of the key figures (:data:`KEY_FIGURES`, plus the
control effort of each input) across the grid (:func:`controller_stats`); the
share of the conditions in which each controller has the lowest cost, and the
lowest of each key figure (:func:`lowest_shares`); and, when both are flown, per
figure in what share of the conditions fuzzy PID beats PID. The controllers are
unchanged: their nominal model (``[controller.nominal]``, which every controller
reads) keeps the scenario's load mass, so no controller learns the new mass
(``controller_knows_load=True`` lets it). The nominal model has no cable length:
a controller whose model uses one takes the plant's.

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
then counts the conditions in which a clamp binds. The limits are fields of the
cascade's position channels, so they apply to the kinds a channel can fly
(:func:`cascade_kinds`: PID and fuzzy PID, shaped or not); every other
controller keeps its own integral action as its scenario sets it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from slungload._extras import require_scenario_extras
from slungload._io import atomic_folder, write_text_atomic
from slungload.control.baselines import nominal_params
from slungload.control.registry import KINDS
from slungload.conventions import POSITION_CHANNELS
from slungload.errors import ConfigError
from slungload.sim.scenario import Scenario
from slungload.studies.common import (
    DEFAULT_SWING_WEIGHT,
    check_margin,
    compared_metrics,
    figure_value,
    fmt,
    outcome,
    pairwise,
    revalidated,
    rows_csv,
    rows_markdown,
    run_summaries,
    shares_markdown,
    summarise,
    win_shares,
)
from slungload.studies.work import Work

__all__ = [
    "CONDITION_KEYS",
    "GRIDS",
    "INTEGRAL_LIMIT_MODES",
    "KEY_FIGURES",
    "RobustnessGrid",
    "RobustnessStudy",
    "cascade_kinds",
    "clamp_bound_conditions",
    "condition_scenario",
    "controller_scenario",
    "controller_stats",
    "integral_limits",
    "key_figures",
    "load_tuned",
    "lowest_shares",
    "robustness_summary",
    "run_robustness",
    "steady_correction",
    "steady_corrections",
    "write_robustness",
]

CONDITION_KEYS = ("load mass (kg)", "cable (m)", "wind x (N)", "gust std (N)")

INTEGRAL_LIMIT_MODES = ("sized", "scenario")
"""``sized``: position integral limits sized for the grid; ``scenario``: as in the scenario."""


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


def _nominal(scenario: Scenario, symbol: str) -> float:
    """A value of the controller's nominal model, or the plant's where it gives none.

    ``symbol`` is the paper's (``"M"``, ``"m"``, ``"g"``, as in :class:`slungload.model.Params`);
    the two are merged where every controller merges them
    (:func:`slungload.control.baselines.nominal_params`).
    """
    return float(getattr(nominal_params(scenario), symbol))


def _nominal_mass(scenario: Scenario) -> float:
    """The controller's nominal load mass, kg (the plant's unless ``[controller.nominal]``)."""
    return _nominal(scenario, "m")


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
    big_m = _nominal(scenario, "M")
    g = _nominal(scenario, "g")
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


GRIDS: dict[str, RobustnessGrid] = {
    "full": RobustnessGrid(),
    "small": RobustnessGrid(masses=(0.05, 0.2, 0.5), cables=(0.2, 0.5, 1.0)),
}
"""Named grids: ``full`` (5 x 5 x 3 = 75 conditions, the default) and ``small``
(3 x 3 x 3 = 27: the lightest, nominal and heaviest load, the shortest, middle and
longest cable, the three winds; the same extremes, so the same sized limits)."""

KEY_FIGURES: tuple[str, ...] = (
    "cost",
    "x RMSE (m)",
    "y RMSE (m)",
    "z RMSE (m)",
    "alpha swing error (deg)",
    "beta swing error (deg)",
    "alpha swing RMS (deg)",
    "beta swing RMS (deg)",
)
"""The figures of the per-controller table: cost, position RMSE, swing peaks, swing RMS
(the rows' ``effort U1 (N s)`` ... are added by :func:`key_figures`)."""

_EFFORT_PREFIX = "effort "


def cascade_kinds() -> tuple[str, ...]:
    """The controller kinds of the eight-channel cascade (the registry's).

    The integral-limit sizing changes fields of the cascade's position channels, so
    it applies to these kinds only.
    """
    return tuple(name for name, kind in KINDS.items() if kind.cascade)


def _base_kind(name: str) -> str:
    return name.rpartition("+")[2]


def _is_cascade(name: str) -> bool:
    return _base_kind(name) in cascade_kinds()


def controller_scenario(scenario: Scenario, name: str) -> Scenario:
    """``scenario`` flying ``name`` (``KIND`` or ``SHAPER+KIND``, as the arena names them).

    :func:`slungload.studies.arena.arena_scenario`, with the controller named in its errors.

    Raises
    ------
    ConfigError
        Naming the controller and what is allowed.
    """
    from slungload.studies.arena import arena_scenario

    try:
        return arena_scenario(scenario, name)
    except ConfigError as exc:
        raise ConfigError(f"robustness: controller {name!r}: {exc}") from None


def condition_scenario(
    scenario: Scenario,
    controller: str,
    condition: dict[str, float],
    duration: float | None = None,
    controller_knows_load: bool = False,
    limits: dict[str, float] | None = None,
) -> Scenario:
    """``scenario`` flying ``controller`` (see :func:`controller_scenario`) in ``condition``.

    ``limits`` (``{channel: integral_limit}``, m/s^2) replaces the position channels'
    integral limits (see :func:`integral_limits`); give it for cascade kinds only.
    """
    base = controller_scenario(scenario, controller)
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


def robustness_summary(result: Any, swing_weight: float = DEFAULT_SWING_WEIGHT) -> dict[str, Any]:
    """:func:`~slungload.studies.common.summarise` plus the arena's swing RMS figures.

    The swing RMS (``alpha swing RMS (deg)``, ``beta swing RMS (deg)``) comes from
    :func:`slungload.studies.arena.arena_headline`, the arena's table.
    """
    from slungload.studies.arena import arena_headline

    row = summarise(result, swing_weight)
    metrics = getattr(result, "metrics", None) or {}
    if "position" in metrics and "swing" in metrics:
        row.update(arena_headline(result, np.zeros(0)))  # no step times: no compute figures
    return row


def key_figures(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """:data:`KEY_FIGURES` present in ``rows``, then their ``effort ...`` columns."""
    seen: dict[str, None] = {}
    for r in rows:
        seen.update(dict.fromkeys(r))
    names = [f for f in KEY_FIGURES if f in seen]
    return names + [k for k in seen if k.startswith(_EFFORT_PREFIX)]


def _stat_values(rows: Sequence[Mapping[str, Any]], figure: str) -> np.ndarray:
    vals = [float(r[figure]) for r in rows if r.get(figure) is not None]
    v = np.asarray(vals, dtype=float)
    return v[~np.isnan(v)]


def controller_stats(
    rows: Sequence[Mapping[str, Any]],
    controllers: Sequence[str],
    figures: Sequence[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """Per controller: runs, failures, and per figure the median and worst case (max).

    Parameters
    ----------
    rows : sequence of mapping
        One per run, with ``controller``, ``status`` and the figures.
    controllers : sequence of str
        The controllers, in the order of the output.
    figures : sequence of str, optional
        Default :func:`key_figures` of ``rows``.

    Returns
    -------
    dict
        ``{controller: {"runs": n, "failures": k, "figures": {figure: {"median", "max",
        "n"}}}}``. Failures are the runs whose status is not ``completed``; the median
        and max are over the completed runs only (``n`` of them with the figure; NaN
        when none), so a failure is reported by its count, never averaged in.
    """
    figures = key_figures(rows) if figures is None else list(figures)
    out: dict[str, dict[str, Any]] = {}
    for name in controllers:
        mine = [r for r in rows if r["controller"] == name]
        done = [r for r in mine if r.get("status") == "completed"]
        stats: dict[str, dict[str, float]] = {}
        for f in figures:
            v = _stat_values(done, f)
            stats[f] = {
                "median": float(np.median(v)) if v.size else math.nan,
                "max": float(np.max(v)) if v.size else math.nan,
                "n": int(v.size),
            }
        out[name] = {"runs": len(mine), "failures": len(mine) - len(done), "figures": stats}
    return out


def _condition(row: Mapping[str, Any]) -> tuple[float, ...]:
    return tuple(float(row[k]) for k in CONDITION_KEYS)


def lowest_shares(
    rows: Sequence[Mapping[str, Any]],
    controllers: Sequence[str],
    figure: str = "cost",
    margin: float = 0.0,
) -> dict[str, Any]:
    """In how many conditions each controller has the lowest ``figure``.

    A controller has the lowest figure in a condition when it beats every other
    controller there by the rule of :func:`~slungload.studies.common.outcome`
    (lower by more than ``margin`` of the larger magnitude) and its run completed
    (:func:`~slungload.studies.common.figure_value`: a failed run's figure is
    infinite). A condition where no controller does (a tie for the lowest, or every
    run failed) counts as ``none``.

    Returns
    -------
    dict
        ``{"n": conditions, "wins": {controller: count}, "share": {controller:
        count / n}, "none": count}``.
    """
    by: dict[tuple[float, ...], dict[str, Mapping[str, Any]]] = {}
    for r in rows:
        by.setdefault(_condition(r), {})[r["controller"]] = r
    wins = dict.fromkeys(controllers, 0)
    none = 0
    for group in by.values():
        vals = {c: figure_value(group[c], figure) if c in group else math.inf for c in controllers}
        best = [
            c
            for c in controllers
            if math.isfinite(vals[c])
            and all(outcome(vals[d], vals[c], margin) == "fuzzy" for d in controllers if d != c)
        ]  # outcome(a, b) == "fuzzy": b is lower than a
        if best:
            wins[best[0]] += 1
        else:
            none += 1
    n = len(by)
    share = {c: (k / n if n else math.nan) for c, k in wins.items()}
    return {"n": n, "wins": wins, "share": share, "none": none}


@dataclass(frozen=True)
class RobustnessStudy:
    """Every run, the per-controller statistics and rankings, and the PID-vs-fuzzy pairs.

    Attributes
    ----------
    grid : RobustnessGrid
    rows : list of dict
        One per (condition, controller): ``controller``, the condition, the figures.
    pairs, shares :
        PID against fuzzy PID per condition and figure, and the win shares (empty
        unless both are flown).
    margin : float
        The fraction a win needs.
    limits_mode : str
        ``"sized"`` or ``"scenario"``.
    integral_limits, scenario_limits : dict
        ``{controller: {channel: limit}}`` (m/s^2) flown and as in the controller's
        scenario, for the cascade controllers only.
    clamp_bound : dict
        ``{controller: conditions where a clamp binds}`` (cascade controllers).
    controllers : tuple of str
        What was flown, in order.
    sources : dict
        ``{controller: where its scenario came from}`` (e.g. a tuned file).
    """

    grid: RobustnessGrid
    rows: list[dict[str, Any]]
    pairs: list[dict[str, Any]]
    shares: dict[str, dict[str, float]]
    margin: float = 0.0
    limits_mode: str = "sized"
    integral_limits: dict[str, dict[str, float]] = field(default_factory=dict)
    scenario_limits: dict[str, dict[str, float]] = field(default_factory=dict)
    clamp_bound: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    controllers: tuple[str, ...] = ("pid", "fuzzy-pid")
    sources: dict[str, str] = field(default_factory=dict)

    def table(self) -> str:
        """Per metric, the share of conditions fuzzy PID wins (Markdown; empty if not flown)."""
        return shares_markdown(self.shares) if self.shares else ""

    def stats(self) -> dict[str, dict[str, Any]]:
        """:func:`controller_stats` of the rows."""
        return controller_stats(self.rows, self.controllers)

    def rankings(self) -> dict[str, dict[str, Any]]:
        """``{figure: lowest_shares(...)}`` for the cost and every key figure."""
        return {
            f: lowest_shares(self.rows, self.controllers, f, self.margin)
            for f in key_figures(self.rows)
        }

    def cascade(self) -> list[str]:
        """The controllers flown on the cascade's channels (the sizing applies to them)."""
        return [c for c in self.controllers if _is_cascade(c)]

    def headline(self) -> str:
        """What the numbers rest on: the integral limits, what they apply to, where one binds."""
        n = len(self.grid.conditions())
        cascade, others = self.cascade(), [c for c in self.controllers if not _is_cascade(c)]
        if not cascade:
            return (
                f"No cascade controller flown: the integral-limit setting ({self.limits_mode}) "
                "changes the cascade's position channels only, so it does not apply; "
                f"{', '.join(others)} keep their own integral action as their scenarios set it."
            )
        groups: dict[tuple[Any, ...], list[str]] = {}
        for c in cascade:
            key = (tuple(self.integral_limits[c].items()), tuple(self.scenario_limits[c].items()))
            groups.setdefault(key, []).append(c)
        parts = []
        for (lim_items, own_items), names in groups.items():
            lim = ", ".join(f"{c} {v:.3g}" for c, v in lim_items)
            who = ", ".join(names)
            if self.limits_mode == "sized":
                own = ", ".join(f"{c} {v:.3g}" for c, v in own_items)
                text = (
                    f"Position integral limits of the cascade channels ({who}) sized for the "
                    f"grid: {lim} m/s^2 (the scenario's {own} plus the largest steady "
                    "correction a condition needs, dm g / (M + m_nom) on z and F / (M + m_nom) "
                    "for a constant force F)."
                )
            else:
                text = f"Position integral limits of the cascade channels ({who}) as in the "
                text += f"scenario: {lim} m/s^2."
            bound = self.clamp_bound.get(names[0], [])
            if bound:
                k = len(bound)
                axes = sorted({a for c in bound for a in c["axes"]})
                text += (
                    f" The conclusion is driven by these limits: in {k} of {n} conditions "
                    f"({k / n:.0%}) the {'/'.join(axes)} integrator cannot hold the steady "
                    f"correction, so {who} keep a steady error set by the clamp, not by "
                    "their tuning."
                )
            else:
                text += f" No limit binds in steady state in any of the {n} conditions."
            parts.append(text)
        if others:
            parts.append(
                f"The limits apply to the cascade only: {', '.join(others)} keep their own "
                "integral action as their scenarios set it."
            )
        return " ".join(parts)

    def stats_markdown(self) -> str:
        """Rows: runs, failures, each key figure's median (max); one column per controller."""
        stats = self.stats()
        cols = ["figure", *self.controllers]
        rows: list[dict[str, Any]] = [
            {"figure": "runs", **{c: str(stats[c]["runs"]) for c in self.controllers}},
            {"figure": "failures", **{c: str(stats[c]["failures"]) for c in self.controllers}},
        ]
        for f in key_figures(self.rows):
            cells = {}
            for c in self.controllers:
                s = stats[c]["figures"][f]
                cells[c] = f"{fmt(s['median'])} ({fmt(s['max'])})" if s["n"] else "-"
            rows.append({"figure": f"{f}: median (max)", **cells})
        return rows_markdown(rows, cols)

    def ranking_markdown(self) -> str:
        """Per controller, in how many conditions its cost is the lowest (Markdown)."""
        r = self.rankings().get("cost")
        if r is None:
            return ""
        rows: list[dict[str, Any]] = [
            {"controller": c, "lowest cost": str(r["wins"][c]), "share": f"{r['share'][c]:.0%}"}
            for c in sorted(self.controllers, key=lambda c: -r["wins"][c])
        ]
        rows.append({"controller": "no single lowest (tie or all failed)",
                     "lowest cost": str(r["none"]),
                     "share": f"{r['none'] / r['n']:.0%}" if r["n"] else "-"})  # fmt: skip
        return rows_markdown(rows, ("controller", "lowest cost", "share"))

    def figure_ranking_markdown(self) -> str:
        """Per key figure, the share of conditions each controller has the lowest (Markdown)."""
        rows = [
            {"figure": f, **{c: f"{r['share'][c]:.0%}" for c in self.controllers},
             "none": f"{r['none'] / r['n']:.0%}" if r["n"] else "-"}
            for f, r in self.rankings().items()
        ]  # fmt: skip
        return rows_markdown(rows, ("figure", *self.controllers, "none"))

    def summary(self) -> dict[str, Any]:
        """Everything of ``robustness.json`` but the rows: settings, statistics, rankings."""
        cascade = self.cascade()
        return {
            "controllers": list(self.controllers),
            "sources": dict(self.sources),
            "grid": {
                "load mass (kg)": list(self.grid.masses),
                "cable (m)": list(self.grid.cables),
                "wind x (N)": list(self.grid.winds),
                "gust std (N)": list(self.grid.gusts),
                "conditions": len(self.grid.conditions()),
            },
            "margin": self.margin,
            "integral_limits": {
                "mode": self.limits_mode,
                "applies_to": cascade,
                "not_applied_to": [c for c in self.controllers if c not in cascade],
                "flown (m/s^2)": self.integral_limits,
                "scenario (m/s^2)": self.scenario_limits,
                "clamp_bound_conditions": {c: len(v) for c, v in self.clamp_bound.items()},
            },
            "headline": self.headline(),
            "per_controller": self.stats(),
            "lowest": self.rankings(),
            "fuzzy_pid_vs_pid": self.shares or None,
        }


def load_tuned(folder: str | Path, controllers: Sequence[str]) -> dict[str, tuple[Scenario, Path]]:
    """Each controller's tuned scenario, ``folder/tuned_NAME.toml``, and its path.

    The file names are :func:`slungload.studies.tuning.tuned_filename`'s; each file is
    a full scenario (as ``slungload tune`` writes it).

    Raises
    ------
    ConfigError
        The folder does not exist, or a file is missing (listing the files found), or
        a file does not validate.
    """
    from slungload.sim.scenario import load_scenario
    from slungload.studies.tuning import tuned_filename

    folder = Path(folder)
    if not folder.is_dir():
        raise ConfigError(f"{folder}: no such folder (write one with slungload tune --out)")
    found = sorted(p.name for p in folder.glob("tuned_*.toml"))
    missing = [tuned_filename(c) for c in controllers if not (folder / tuned_filename(c)).is_file()]
    if missing:
        raise ConfigError(
            f"{folder}: --tuned needs one tuned scenario per controller flown "
            f"({', '.join(tuned_filename(c) for c in controllers)}); missing: "
            f"{', '.join(missing)}; found: {', '.join(found) or 'no tuned_*.toml files'} "
            "(write them with slungload tune --controller NAME, or pick --controllers among "
            "those found)"
        )
    return {
        c: (load_scenario(folder / tuned_filename(c)), folder / tuned_filename(c))
        for c in controllers
    }


def run_robustness(
    scenario: Scenario,
    grid: RobustnessGrid | None = None,
    *,
    work: Work | None = None,
    duration: float | None = None,
    swing_weight: float = DEFAULT_SWING_WEIGHT,
    margin: float = 0.0,
    controller_knows_load: bool = False,
    controllers: Sequence[str] = ("pid", "fuzzy-pid"),
    limits: str = "sized",
    scenarios: Mapping[str, Scenario] | None = None,
    sources: Mapping[str, str] | None = None,
) -> RobustnessStudy:
    """Fly every controller of ``controllers`` in every condition of ``grid``.

    Parameters
    ----------
    scenario : Scenario
        The settings and everything else not varied.
    grid : RobustnessGrid, optional
        Default: 5 masses x 5 cables x 3 winds = 75 conditions (:data:`GRIDS`).
    work : Work, optional
        Runner, workers or scheduler, progress lines after every run, and the
        journal that keeps every finished run (and skips those it holds, so an
        interrupted study resumes to the same rows); see
        :class:`~slungload.studies.work.Work`.
    duration : float, optional
        Override of the simulated time, s.
    swing_weight : float
        ``w`` of the reported cost, m/rad.
    margin : float
        A win needs a figure lower by more than this fraction (default 0: strictly
        lower); see :func:`slungload.studies.common.outcome`.
    controller_knows_load : bool
        False (default): the controller's nominal load mass stays the scenario's.
    controllers : sequence of str, or str
        The controllers flown: kinds of the scenario (``scenario.with_controller``)
        or ``SHAPER+KIND`` (:func:`controller_scenario`), in order, repeats dropped;
        a single text is read as comma-separated names. Checked before any run.
    limits : {"sized", "scenario"}
        Position integral limits of the cascade controllers: sized for the grid
        (default) or the scenario's; see :func:`integral_limits`.
    scenarios : mapping, optional
        ``{controller: Scenario}`` flown instead of ``scenario`` for that controller
        (e.g. its tuned scenario, :func:`load_tuned`).
    sources : mapping, optional
        ``{controller: text}`` saying where each scenario came from (reported).

    Returns
    -------
    RobustnessStudy
        ``rows``: one per (condition, controller) with ``controller``, the
        condition and :func:`robustness_summary`'s figures.

    Raises
    ------
    ConfigError
        No controller, or one the scenario cannot fly, before anything runs.
    """
    grid = grid or RobustnessGrid()
    margin = check_margin(margin)
    if isinstance(controllers, str):  # "pid,lqr": one text of comma-separated names
        controllers = [c.strip() for c in controllers.split(",") if c.strip()]
    names = tuple(dict.fromkeys(str(c) for c in controllers))
    if not names:
        raise ConfigError("robustness: give at least one controller")
    bases = {c: (scenarios or {}).get(c, scenario) for c in names}
    for c in names:  # every name (and the extra it needs) checked before the first run
        require_scenario_extras(controller_scenario(bases[c], c))
    own = {c: integral_limits(bases[c], grid, "scenario") for c in names if _is_cascade(c)}
    flown = {
        c: integral_limits(bases[c], grid, limits, controller_knows_load)
        for c in names
        if _is_cascade(c)
    }
    conditions = grid.conditions()
    keys, runs = [], []
    for cond in conditions:
        for c in names:
            keys.append({"controller": c, **cond})
            sized = flown[c] if c in flown and limits == "sized" else None
            runs.append(
                condition_scenario(bases[c], c, cond, duration, controller_knows_load, sized)
            )
    summaries = run_summaries(
        runs, work=work, swing_weight=swing_weight, desc="robustness", summary=robustness_summary
    )
    rows = [{**k, **s} for k, s in zip(keys, summaries, strict=True)]
    pairs: list[dict[str, Any]] = []
    if {"pid", "fuzzy-pid"} <= set(names):
        metrics = compared_metrics(summaries)
        by = {(r["controller"], *(r[k] for k in CONDITION_KEYS)): r for r in rows}
        for cond in conditions:
            cv = tuple(cond[k] for k in CONDITION_KEYS)
            pairs += pairwise(by[("pid", *cv)], by[("fuzzy-pid", *cv)], metrics, cond, margin)
    bound = {
        c: clamp_bound_conditions(bases[c], grid, flown[c], controller_knows_load) for c in flown
    }
    return RobustnessStudy(
        grid, rows, pairs, win_shares(pairs), margin, limits, flown, own, bound, names,
        dict(sources or {}),
    )  # fmt: skip


_MD_COLUMNS = (
    "controller", *CONDITION_KEYS, "status", "cost", "x RMSE (m)", "y RMSE (m)", "z RMSE (m)",
    "alpha swing error (deg)", "beta swing error (deg)", "alpha swing RMS (deg)",
    "beta swing RMS (deg)", "beta response time (s)", "steady thrust (N)", "steady pitch (deg)",
)  # fmt: skip


def _cost_figure(study: RobustnessStudy) -> Any:
    from slungload.plots import studies as plots

    costs, failures = {}, {}
    for c in study.controllers:
        mine = [r for r in study.rows if r["controller"] == c]
        costs[c] = np.array([float(r["cost"]) for r in mine if r.get("status") == "completed"])
        failures[c] = sum(r.get("status") != "completed" for r in mine)
    n = len(study.grid.conditions())
    title = f"Cost per controller\n{n} conditions, completed runs"
    return plots.cost_strip(costs, failures, title=title)


def write_robustness(study: RobustnessStudy, folder: str | Path, overwrite: bool = False) -> Path:
    """Write the study's tables and figures to ``folder`` (atomically: all or nothing).

    Files: ``robustness.csv`` (every run), ``robustness.md`` (settings, the
    per-controller table, the rankings, the PID-vs-fuzzy shares, every run),
    ``robustness.json`` (the same as data: :meth:`RobustnessStudy.summary` plus the
    rows), ``robustness_costs.png`` (every run's cost per controller), and with PID
    and fuzzy PID both flown ``robustness_pairs.csv`` and ``robustness_heatmap.png``
    (per metric, the share of conditions fuzzy PID wins, overall and per level of
    each varied quantity).
    """
    from slungload.experiment import json_text
    from slungload.plots import flight
    from slungload.studies import figures as studies

    folder = Path(folder)
    summary = study.summary()
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        write_text_atomic(tmp / "robustness.csv", rows_csv(study.rows))
        md = [
            f"# Robustness: {', '.join(study.controllers)}, unchanged",
            "",
            f"Load masses {list(study.grid.masses)} kg, cables {list(study.grid.cables)} m, "
            f"constant wind on the UAV along +x {list(study.grid.winds)} N, "
            f"gusts on the UAV (std per axis) {list(study.grid.gusts)} N: "
            f"{len(study.grid.conditions())} conditions. A win needs a figure lower by more "
            f"than {study.margin:.0%}.",
            "",
        ]
        if study.sources:
            md += ["Scenarios flown: " + "; ".join(f"{c}: {s}" for c, s in study.sources.items())
                   + ".", ""]  # fmt: skip
        md += [
            study.headline(),
            "",
            "## Per controller",
            "",
            "Median and worst case (max) over the completed runs; failures are the runs that "
            "did not complete (their figures are not in the median).",
            "",
            study.stats_markdown(),
            "",
            "## Lowest cost",
            "",
            "In how many conditions each controller has the lowest cost (a failed run never "
            "has the lowest).",
            "",
            study.ranking_markdown(),
            "",
            "## Lowest of each key figure",
            "",
            "Share of the conditions in which each controller has the lowest figure.",
            "",
            study.figure_ranking_markdown(),
            "",
        ]
        if study.pairs:
            write_text_atomic(tmp / "robustness_pairs.csv", rows_csv(study.pairs))
            md += ["## Share of conditions where fuzzy PID beats PID", "", study.table(), ""]
        md += ["## Every run", "", rows_markdown(study.rows, _MD_COLUMNS), ""]
        write_text_atomic(tmp / "robustness.md", "\n".join(md))
        data = {**summary, "rows": study.rows}
        write_text_atomic(tmp / "robustness.json", json_text(data))
        flight.save_figure(_cost_figure(study), tmp / "robustness_costs.png")
        if study.pairs:
            fig = studies.robustness_heatmap(study)
            flight.save_figure(fig, tmp / "robustness_heatmap.png")
    return folder
