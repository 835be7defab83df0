"""How robust is the claim itself: PID against fuzzy PID over a grid of tuner settings.

The conclusion of Che et al. (fuzzy PID beats PID) is reached for one choice of
fuzzy settings. This study repeats the comparison over the full grid of

* output-scale multiplier ``s`` on ``scale_kp``, ``scale_ki``, ``scale_kd`` (0.5, 1, 2),
* quantisation multiplier ``q`` on ``ke`` and ``kec`` (0.5, 1, 2),
* base-gain multiplier ``g`` on ``kp``, ``ki``, ``kd`` (0.7, 1, 1.4), applied to PID
  and to the fuzzy PID's K0 alike,
* error sign (+1, -1): with -1 the tuner sees ``(-e, -ec)``,

each multiplier applied to the five outer channels (x, y, z, alpha, beta; the
attitude loops are left as the scenario has them). PID runs once per base-gain
multiplier; each fuzzy grid point is compared with the PID of its ``g``. Per
metric (every headline figure and the cost; lower is better for all) the study
reports the share of grid points where fuzzy PID is strictly better. A failed
run loses to a completed one; equal figures (two runs that never settle) tie.

The error sign is implemented without a controller option: a mirrored tuner,
whose rule in row ``i``, column ``j`` is the original's in row ``n-1-i``,
column ``n-1-j`` (the input sets being mirror-symmetric), so that
``mirrored(e, ec) = original(-e, -ec)``; it is written to a temporary TOML file
that ``controller.tuner`` points at.
"""

from __future__ import annotations

import itertools
import math
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slungload._io import atomic_folder, write_text_atomic
from slungload.conventions import OUTER_CHANNELS
from slungload.errors import ConfigError
from slungload.fuzzy import FuzzyEngine, Rule, engine_to_dict
from slungload.sim.scenario import Scenario
from slungload.studies.common import (
    DEFAULT_SWING_WEIGHT,
    check_margin,
    compared_metrics,
    pairwise,
    rows_csv,
    run_summaries,
    shares_markdown,
    update_channels,
    win_shares,
)
from slungload.studies.work import Work

__all__ = [
    "FACTORS",
    "SensitivityGrid",
    "SensitivityStudy",
    "mirrored_tuner",
    "run_sensitivity",
    "write_sensitivity",
    "write_tuner",
]

FACTORS = ("output_scale", "quantisation", "base_gain", "error_sign")
"""Names of the grid's factors, in the order of :meth:`SensitivityGrid.points`."""

SYMMETRY_ATOL = 1e-9
"""How far ``mu_k(x)`` and ``mu_{n+1-k}(-x)`` may differ for a set family to count as mirrored."""


def _levels(name: str, values: Sequence[float], allowed: tuple[float, ...] | None = None):
    out = tuple(float(v) for v in values)
    if not out:
        raise ConfigError(f"sensitivity grid: {name} needs at least one value")
    for v in out:
        if allowed is not None and v not in allowed:
            raise ConfigError(f"sensitivity grid: {name} values must be +1 or -1, got {v!r}")
        if allowed is None and not (math.isfinite(v) and v > 0):
            raise ConfigError(f"sensitivity grid: {name} values must be finite and > 0, got {v!r}")
    return out


@dataclass(frozen=True)
class SensitivityGrid:
    """The grid of fuzzy-tuner settings (each factor a tuple of levels)."""

    output_scale: tuple[float, ...] = (0.5, 1.0, 2.0)
    quantisation: tuple[float, ...] = (0.5, 1.0, 2.0)
    base_gain: tuple[float, ...] = (0.7, 1.0, 1.4)
    error_sign: tuple[float, ...] = (1.0, -1.0)
    channels: tuple[str, ...] = OUTER_CHANNELS

    def __post_init__(self) -> None:
        for name in ("output_scale", "quantisation", "base_gain"):
            object.__setattr__(self, name, _levels(name, getattr(self, name)))
        object.__setattr__(self, "error_sign", _levels("error_sign", self.error_sign, (1.0, -1.0)))

    def points(self) -> list[dict[str, float]]:
        """Every grid point ``{factor: level}``, in :data:`FACTORS` order (the last fastest)."""
        levels = [getattr(self, f) for f in FACTORS]
        return [dict(zip(FACTORS, p, strict=True)) for p in itertools.product(*levels)]


def _check_mirror_symmetric(engine: FuzzyEngine) -> None:
    for var in engine.inputs:
        lo, hi = var.universe
        if abs(lo + hi) > SYMMETRY_ATOL * (hi - lo):
            raise ConfigError(
                f"tuner {engine.name!r}: input {var.name!r} has universe [{lo}, {hi}]; "
                "the error-sign study needs universes symmetric about 0"
            )
        x = np.linspace(lo, hi, 1001)
        n = len(var.terms)
        for k, term in enumerate(var.terms):
            other = var.terms[n - 1 - k]
            if np.max(np.abs(term.mf(x) - other.mf(-x))) > SYMMETRY_ATOL:
                raise ConfigError(
                    f"tuner {engine.name!r}: input {var.name!r}: set {term.name!r} is not the "
                    f"mirror image of {other.name!r}; the error-sign study needs mirror-"
                    "symmetric input sets"
                )


def mirrored_tuner(engine: FuzzyEngine) -> FuzzyEngine:
    """The tuner seen through ``(e, ec) -> (-e, -ec)``: ``mirrored(e, ec) == engine(-e, -ec)``.

    Each rule's antecedent set ``k`` (1-based, of ``n``) becomes ``n + 1 - k``
    (in a rule table: row ``i``, column ``j`` takes the rule of row ``n-1-i``,
    column ``n-1-j``). Exact for input sets that are mirror images of each other
    (checked, within :data:`SYMMETRY_ATOL`), as the paper tuner's are.

    Raises
    ------
    ConfigError
        If an input's universe or sets are not mirror-symmetric.
    """
    _check_mirror_symmetric(engine)
    sizes = [len(v.terms) for v in engine.inputs]

    def flip(k: int, n: int) -> int:
        return 0 if k == 0 else int(math.copysign(n + 1 - abs(k), k))

    rules = tuple(
        Rule(
            tuple(flip(k, n) for k, n in zip(r.antecedent, sizes, strict=True)),
            r.consequent,
            r.weight,
            r.connective,
        )
        for r in engine.rules
    )
    return engine.replace(rules=rules, name=f"{engine.name}_mirrored")


def write_tuner(engine: FuzzyEngine, path: str | Path) -> Path:
    """Write ``engine`` as a slungload TOML tuner file, atomically."""
    import tomli_w

    path = Path(path)
    write_text_atomic(path, tomli_w.dumps(engine_to_dict(engine)))
    return path


def _tuner_of(scenario: Scenario) -> FuzzyEngine:
    from slungload.sim.build import load_tuner

    return load_tuner(scenario.tuner_path())


def point_scenario(
    scenario: Scenario,
    controller: str,
    point: dict[str, float],
    channels: Sequence[str] = OUTER_CHANNELS,
    mirrored_path: str | None = None,
) -> Scenario:
    """``scenario`` with ``controller`` everywhere and the multipliers of ``point`` applied.

    PID takes only ``base_gain``. With ``error_sign = -1`` the fuzzy PID's tuner is
    ``mirrored_path`` (a file written by :func:`write_tuner` of :func:`mirrored_tuner`).
    """
    s = scenario.with_controller(controller)
    g = point["base_gain"]
    updates: dict[str, dict[str, float]] = {}
    for c in channels:
        ch = getattr(s.controller, c)
        u = {"kp": ch.kp * g, "ki": ch.ki * g, "kd": ch.kd * g}
        if controller == "fuzzy-pid":
            q, o = point["quantisation"], point["output_scale"]
            u.update(ke=ch.ke * q, kec=ch.kec * q, scale_kp=ch.scale_kp * o,
                     scale_ki=ch.scale_ki * o, scale_kd=ch.scale_kd * o)  # fmt: skip
        updates[c] = u
    s = update_channels(s, updates)
    if controller == "fuzzy-pid":
        tuner = s.tuner_path()
        if point["error_sign"] < 0:
            if mirrored_path is None:
                raise ConfigError("error_sign = -1 needs the mirrored tuner's path")
            tuner = mirrored_path
        s = s.model_copy(update={"controller": s.controller.model_copy(update={"tuner": tuner})})
    return s


@dataclass(frozen=True)
class SensitivityStudy:
    """Rows of every run, the pairwise comparisons and the per-metric win shares.

    Attributes
    ----------
    grid : SensitivityGrid
    pid_rows : list of dict
        One per base-gain level: ``base_gain`` and the run's figures.
    fuzzy_rows : list of dict
        One per grid point: the point's factors and the run's figures.
    pairs : list of dict
        One per (grid point, metric): factors, ``metric``, ``pid``, ``fuzzy_pid``,
        ``winner`` (``"fuzzy"``, ``"pid"`` or ``"tie"``).
    shares : dict
        Per metric ``{"n", "fuzzy_wins", "pid_wins", "ties", "share"}``.
    margin : float
        The relative margin a win needed.
    """

    grid: SensitivityGrid
    pid_rows: list[dict[str, Any]]
    fuzzy_rows: list[dict[str, Any]]
    pairs: list[dict[str, Any]]
    shares: dict[str, dict[str, float]]
    margin: float = 0.0

    @property
    def metrics(self) -> list[str]:
        """The compared metrics, in order."""
        return list(self.shares)

    def marginal_shares(self) -> dict[str, dict[float, dict[str, float]]]:
        """``{factor: {level: {metric: share}}}``: shares over the grid points at that level."""
        out: dict[str, dict[float, dict[str, float]]] = {}
        for f in FACTORS:
            out[f] = {}
            for level in getattr(self.grid, f):
                sub = win_shares([p for p in self.pairs if p[f] == level])
                out[f][level] = {m: s["share"] for m, s in sub.items()}
        return out

    def table(self) -> str:
        """Per metric, the share of the grid where fuzzy PID beats PID (Markdown)."""
        return shares_markdown(self.shares)


def run_sensitivity(
    scenario: Scenario,
    grid: SensitivityGrid | None = None,
    *,
    work: Work | None = None,
    duration: float | None = None,
    swing_weight: float = DEFAULT_SWING_WEIGHT,
    margin: float = 0.0,
) -> SensitivityStudy:
    """Compare PID and fuzzy PID at every point of ``grid`` (default 54 points, 57 runs).

    Parameters
    ----------
    scenario : Scenario
        The reference settings (multiplier 1, sign +1).
    grid : SensitivityGrid, optional
    work : Work, optional
        Runner, workers or scheduler, progress lines after every run (when no
        progress bar is shown), and the journal that keeps every finished run (and
        skips those it holds, so an interrupted study resumes to the same rows); see
        :class:`~slungload.studies.work.Work`.
    duration : float, optional
        Override of the simulated time, s.
    swing_weight : float
        ``w`` of the compared cost, m/rad.
    margin : float
        A win needs a figure lower by more than this fraction (default 0: strictly
        lower); see :func:`slungload.studies.common.outcome`.

    Returns
    -------
    SensitivityStudy
    """
    from slungload.studies.common import revalidated

    grid = grid or SensitivityGrid()
    margin = check_margin(margin)
    if duration is not None:
        scenario = revalidated(scenario, {"duration": duration}, "sensitivity --duration")
    points = grid.points()
    with tempfile.TemporaryDirectory(prefix="slungload-sensitivity-") as tmp:
        mirrored = None
        if any(p["error_sign"] < 0 for p in points):
            mirrored = str(write_tuner(mirrored_tuner(_tuner_of(scenario)), Path(tmp) / "m.toml"))
        pid_scen = [
            point_scenario(scenario, "pid", {"base_gain": g}, grid.channels) for g in grid.base_gain
        ]
        fz_scen = [
            point_scenario(scenario, "fuzzy-pid", p, grid.channels, mirrored) for p in points
        ]
        summaries = run_summaries(
            pid_scen + fz_scen, work=work, swing_weight=swing_weight, desc="sensitivity"
        )
    pid_rows = [
        {"base_gain": g, **s}
        for g, s in zip(grid.base_gain, summaries[: len(pid_scen)], strict=True)
    ]
    fuzzy_rows = [{**p, **s} for p, s in zip(points, summaries[len(pid_scen) :], strict=True)]
    metrics = compared_metrics(summaries)
    pid_by_gain = {r["base_gain"]: r for r in pid_rows}
    pairs: list[dict[str, Any]] = []
    for p, row in zip(points, fuzzy_rows, strict=True):
        pairs += pairwise(pid_by_gain[p["base_gain"]], row, metrics, p, margin)
    return SensitivityStudy(grid, pid_rows, fuzzy_rows, pairs, win_shares(pairs), margin)


def write_sensitivity(
    study: SensitivityStudy,
    folder: str | Path,
    overwrite: bool = False,
    scenario: Scenario | None = None,
) -> Path:
    """Write the study: CSVs of runs, pairs and shares, ``sensitivity.md``, the heat map.

    Files: ``sensitivity_runs.csv`` (every run), ``sensitivity_pairs.csv`` (per grid
    point and metric), ``sensitivity_shares.csv``, ``sensitivity.md``,
    ``sensitivity_heatmap.png`` and, given ``scenario``, ``tuner_mirrored.toml``
    (the tuner the ``error_sign = -1`` runs used).
    """
    from slungload.plots import flight
    from slungload.studies import figures as studies

    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        runs = [{"controller": "pid", **r} for r in study.pid_rows]
        runs += [{"controller": "fuzzy-pid", **r} for r in study.fuzzy_rows]
        write_text_atomic(tmp / "sensitivity_runs.csv", rows_csv(runs))
        write_text_atomic(tmp / "sensitivity_pairs.csv", rows_csv(study.pairs))
        share_rows = [{"metric": k, **v} for k, v in study.shares.items()]
        write_text_atomic(tmp / "sensitivity_shares.csv", rows_csv(share_rows))
        g = study.grid
        md = [
            "# Sensitivity of the claim: share of the grid where fuzzy PID beats PID",
            "",
            f"Output-scale multipliers {list(g.output_scale)}, quantisation multipliers "
            f"{list(g.quantisation)}, base-gain multipliers {list(g.base_gain)}, error signs "
            f"{list(g.error_sign)} on channels {', '.join(g.channels)}: "
            f"{len(study.fuzzy_rows)} fuzzy PID runs against {len(study.pid_rows)} PID runs. "
            f"A win needs a figure lower by more than {study.margin:.0%}.",
            "",
            study.table(),
            "",
        ]
        write_text_atomic(tmp / "sensitivity.md", "\n".join(md))
        flight.save_figure(studies.sensitivity_heatmap(study), tmp / "sensitivity_heatmap.png")
        if scenario is not None and -1.0 in g.error_sign:
            write_tuner(mirrored_tuner(_tuner_of(scenario)), tmp / "tuner_mirrored.toml")
    return folder
