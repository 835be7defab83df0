"""Controllers tuned on the paper's plant, flown on a realistic one: which conclusions survive.

For each controller kind (``scenario.with_controller(kind)``: ``pid``,
``fuzzy-pid``, and any kind the scenario schema knows):

1. its **default** gains are the source scenario's (``paper``); its **tuned** gains
   come from :func:`slungload.studies.tuning.tune` on the source scenario (or from a
   folder written by ``slungload tune``);
2. both are flown on the **source** plant and on the **target** plant (``realistic``:
   the source scenario with the target's plant tables, see :func:`on_plant`), so the
   controller, trajectory and gains are the same and only the plant differs;
3. every run gives one row (:data:`COLUMNS`: cost, RMSE, swing peaks and RMS, effort,
   cable events, status), and every comparison the source plant supports, "A beats B
   on figure F" between kinds at the same gains and between tuned and default gains
   of one kind, is checked on both plants (:func:`claims`): a claim *survives* when
   the target plant gives the same winner.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from slungload._io import atomic_folder, write_text_atomic
from slungload.conventions import POSITION_CHANNELS, SWING_CHANNELS
from slungload.errors import ConfigError
from slungload.experiment import json_text
from slungload.sim.scenario import Scenario, load_scenario
from slungload.sim.scenario.io import saved_scenario_toml, scenario_from_dict
from slungload.studies.common import (
    DEFAULT_SWING_WEIGHT,
    FAILURE_PENALTY,
    fmt,
    rows_csv,
    rows_markdown,
    tracking_cost,
)
from slungload.studies.work import Runner, Work

__all__ = [
    "COLUMNS",
    "FIGURES",
    "TransferStudy",
    "claims",
    "on_plant",
    "run_transfer",
    "transfer_row",
    "write_transfer",
]

FIGURES: tuple[str, ...] = (
    "cost (m s^2)",
    "x RMSE (m)",
    "y RMSE (m)",
    "z RMSE (m)",
    "alpha peak (deg)",
    "beta peak (deg)",
    "alpha RMS (deg)",
    "beta RMS (deg)",
    "effort U1 (N s)",
)
"""The figures of a row, each lower-is-better: the claims compare these."""

COLUMNS: tuple[str, ...] = (
    "controller",
    "gains",
    "plant",
    *FIGURES,
    "slack intervals",
    "snaps",
    "largest snap (N s)",
    "status",
)
"""Columns of the study's table, in order."""

NOT_THE_PLANT = ("name", "description", "controller")
"""Scenario tables :func:`on_plant` never takes from the target."""


def on_plant(flown: Scenario, source: Scenario, target: Scenario) -> Scenario:
    """``flown`` (a scenario derived from ``source``) on ``target``'s plant.

    Every top-level table or key in which ``target`` differs from ``source`` (the plant
    options ``[plant] attitude``, ``[rotors]``, ``[air]``, ``[cable]`` for ``realistic``)
    is taken from ``target``; the rest (controller and its tuned tables, trajectory,
    rates, duration) stays ``flown``'s. ``target`` may not differ from ``source`` in
    its ``[controller]`` (the study flies the source's controllers): ConfigError.
    """
    a, b = source.to_dict(), target.to_dict()
    if a.get("controller") != b.get("controller"):
        raise ConfigError(
            f"transfer: target scenario {target.name!r} has another [controller] than the "
            f"source {source.name!r}; the study flies the source's controllers on the "
            "target's plant, so give a target that differs only in its plant"
        )
    d = flown.to_dict()
    for key in sorted(set(a) | set(b)):
        if key in NOT_THE_PLANT or a.get(key) == b.get(key):
            continue
        if key in b:
            d[key] = b[key]
        else:
            d.pop(key, None)
    d["name"] = f"{flown.name} on {target.name}"
    return scenario_from_dict(d, f"{flown.name} on the plant of {target.name}", flown.base_dir)


def transfer_row(result: Any, swing_weight: float = DEFAULT_SWING_WEIGHT) -> dict[str, Any]:
    """The figures of one run (:data:`FIGURES` and the cable columns), SI but angles in deg."""
    from slungload.plots.events import event_summary

    status = getattr(result.status, "value", str(result.status))
    row: dict[str, Any] = {"status": status, "cost (m s^2)": tracking_cost(result, swing_weight)}
    metrics = getattr(result, "metrics", None) or {}
    pos, swing = metrics.get("position", {}), metrics.get("swing", {})
    for axis in POSITION_CHANNELS:
        row[f"{axis} RMSE (m)"] = pos.get(axis, {}).get("rmse", math.nan)
    for angle in SWING_CHANNELS:
        row[f"{angle} peak (deg)"] = math.degrees(swing.get(angle, {}).get("peak", math.nan))
        row[f"{angle} RMS (deg)"] = math.degrees(swing.get(angle, {}).get("rms", math.nan))
    row["effort U1 (N s)"] = metrics.get("effort", {}).get("U1", math.nan)
    t = result.t
    ev = event_summary(
        getattr(result, "events", None),
        float(t[0]) if len(t) else 0.0,
        float(t[-1]) if len(t) else None,
    )
    row["slack intervals"] = ev.slack_intervals
    row["snaps"] = ev.snaps
    row["largest snap (N s)"] = ev.largest_impulse
    return row


def _row_task(task: tuple[Runner, Scenario, float]) -> dict[str, Any]:
    from slungload.errors import SlungloadError

    runner, scenario, swing_weight = task
    try:
        return transfer_row(runner(scenario), swing_weight)
    except SlungloadError as exc:
        return {"status": f"error: {exc}", "cost (m s^2)": 2.0 * FAILURE_PENALTY}


def _better(a: float, b: float) -> int:
    """+1 when ``a`` is lower (better), -1 when ``b`` is, 0 when equal or not comparable."""
    if not (math.isfinite(a) and math.isfinite(b)) or a == b:
        return 0
    return 1 if a < b else -1


def claims(rows: Sequence[Mapping[str, Any]], source: str, target: str) -> list[dict[str, Any]]:
    """Every "A beats B on F" the source plant shows, checked on the target plant.

    Two families: between two controller kinds at the same gains (``default`` or
    ``tuned``), and between the tuned and the default gains of one kind. A claim
    needs both runs of a pair completed on the source plant; ``survives`` is
    ``"yes"`` when the target gives the same winner, ``"no"`` when it gives the
    other (or a tie), ``"not flown"`` when a target run did not complete.
    """
    table = {(r["controller"], r["gains"], r["plant"]): r for r in rows}
    kinds = list(dict.fromkeys(r["controller"] for r in rows))
    pairs: list[tuple[tuple[str, str], tuple[str, str]]] = []
    for gains in ("default", "tuned"):
        for i, a in enumerate(kinds):
            for b in kinds[i + 1 :]:
                pairs.append(((a, gains), (b, gains)))
    pairs += [((k, "tuned"), (k, "default")) for k in kinds]
    out = []
    for (ka, ga), (kb, gb) in pairs:
        ra, rb = table.get((ka, ga, source)), table.get((kb, gb, source))
        if ra is None or rb is None or not ra["status"] == rb["status"] == "completed":
            continue
        ta, tb = table.get((ka, ga, target)), table.get((kb, gb, target))
        flown = (
            ta is not None
            and tb is not None
            and ta["status"] == "completed"
            and tb["status"] == "completed"
        )
        for figure in FIGURES:
            s = _better(float(ra.get(figure, math.nan)), float(rb.get(figure, math.nan)))
            if s == 0:
                continue
            (wk, wg), (lk, lg) = ((ka, ga), (kb, gb)) if s > 0 else ((kb, gb), (ka, ga))
            row: dict[str, Any] = {
                "claim": f"{wk} {wg} beats {lk} {lg}",
                "figure": figure,
                source: _ratio(table[(wk, wg, source)], table[(lk, lg, source)], figure),
            }
            if flown:
                assert ta is not None and tb is not None
                t = _better(float(ta.get(figure, math.nan)), float(tb.get(figure, math.nan)))
                row[target] = _ratio(table[(wk, wg, target)], table[(lk, lg, target)], figure)
                row["survives"] = "yes" if t == s else "no"
            else:
                row[target] = math.nan
                row["survives"] = "not flown"
            out.append(row)
    return out


def _ratio(winner: Mapping[str, Any], loser: Mapping[str, Any], figure: str) -> float:
    """``winner / loser`` of ``figure`` (< 1: the claim holds), NaN where not defined."""
    w, v = float(winner.get(figure, math.nan)), float(loser.get(figure, math.nan))
    return w / v if math.isfinite(w) and math.isfinite(v) and v != 0 else math.nan


@dataclass(frozen=True)
class TransferStudy:
    """The study's runs and claims.

    Attributes
    ----------
    source, target : str
        Names of the plant scenarios (``paper``, ``realistic``).
    rows : list of dict
        One per run, :data:`COLUMNS`.
    claims : list of dict
        :func:`claims` of ``rows``.
    scenarios : dict
        ``{(controller, gains, plant): Scenario}`` flown.
    settings : dict
        Budget, seed, swing weight, duration, where the tuned gains came from.
    tuning : dict
        ``{controller: TuneResult.to_dict()}`` when the study tuned.
    """

    source: str
    target: str
    rows: list[dict[str, Any]]
    claims: list[dict[str, Any]]
    scenarios: dict[tuple[str, str, str], Scenario] = field(repr=False)
    settings: dict[str, Any] = field(default_factory=dict)
    tuning: dict[str, Any] = field(default_factory=dict, repr=False)

    def table(self) -> str:
        """The runs as a Markdown table."""
        return rows_markdown(self.rows, COLUMNS)

    def claims_table(self) -> str:
        """The claims as a Markdown table (ratios winner / loser of the figure)."""
        return rows_markdown(self.claims, ("claim", "figure", self.source, self.target, "survives"))

    def survival(self) -> dict[str, int]:
        """How many claims survive, do not, or were not flown."""
        out = {"yes": 0, "no": 0, "not flown": 0}
        for c in self.claims:
            out[c["survives"]] += 1
        return out


def run_transfer(
    controllers: Sequence[str] = ("pid", "fuzzy-pid"),
    source: Scenario | str = "paper",
    target: Scenario | str = "realistic",
    *,
    budget: int = 60,
    seed: int = 0,
    tuned: Mapping[str, Scenario] | None = None,
    work: Work | None = None,
    duration: float | None = None,
    swing_weight: float = DEFAULT_SWING_WEIGHT,
    tune_fn: Callable[..., Any] | None = None,
) -> TransferStudy:
    """Tune each controller on ``source``, fly defaults and tuned on both plants.

    Parameters
    ----------
    controllers : sequence of str
        Controller kinds, each put on the scenario with ``scenario.with_controller``.
    source, target : Scenario or str
        The plant the gains are tuned on and the one they are transferred to (built-in
        names or TOML paths); ``target`` must differ from ``source`` only in its plant.
    budget, seed : int
        Simulations per controller and seed of :func:`~slungload.studies.tuning.tune`.
    tuned : mapping, optional
        ``{kind: tuned scenario}`` (e.g. ``tuned_pid.toml`` of ``slungload tune``)
        instead of tuning here; kinds missing from it are tuned.
    work : Work, optional
        The runner (default :func:`slungload.experiment.simulate`), processes or Dask
        scheduler for the tuning and the flights (results do not depend on them), a
        line of progress per step, and the journal that keeps every finished tuning
        evaluation (part ``tune KIND``) and flight (part ``flights``), so that an
        interrupted study resumes to the same files (:mod:`slungload.studies.journal`).
    duration : float, optional
        Simulated time of every run (tuning and flights), s; default the source's.
    swing_weight : float
        ``w`` of the cost, m/rad.
    tune_fn : callable, optional
        Stand-in for :func:`~slungload.studies.tuning.tune` (tests), called as
        ``tune_fn(source, kind, budget, seed, work=..., swing_weight=..., part=...)``.
    """
    from slungload.studies.common import revalidated
    from slungload.studies.journal import run_indexed
    from slungload.studies.tuning import tune

    work = work or Work()
    say, runner = work.say, work.run()
    work = work.but(runner=runner, workers=work.n_workers)
    src = load_scenario(source) if isinstance(source, str | Path) else source
    tgt = load_scenario(target) if isinstance(target, str | Path) else target
    if duration is not None:
        src = revalidated(src, {"duration": duration}, "transfer --duration")
        tgt = revalidated(tgt, {"duration": duration}, "transfer --duration")
    from slungload.studies.arena import arena_scenario

    kinds = list(dict.fromkeys(controllers))
    if not kinds:
        raise ConfigError("transfer: give at least one controller")
    tune_fn = tune_fn or tune
    given = dict(tuned or {})
    flights: dict[tuple[str, str, str], Scenario] = {}
    tuning: dict[str, Any] = {}
    origin: dict[str, str] = {}
    for kind in kinds:
        default = arena_scenario(src, kind)
        if kind in given:
            best = arena_scenario(given[kind], kind)
            if duration is not None:
                best = revalidated(best, {"duration": duration}, "transfer --duration")
            origin[kind] = "given"
        else:
            say(f"tuning {kind} on {src.name}: {budget} simulations ...")
            res = tune_fn(src, kind, budget, seed, work=work, swing_weight=swing_weight,
                          part=f"tune {kind}")  # fmt: skip
            best = res.scenario
            tuning[kind] = res.to_dict()
            origin[kind] = f"tuned here (budget {budget}, seed {seed})"
        for gains, sc in (("default", default), ("tuned", best)):
            flights[(kind, gains, src.name)] = sc
            flights[(kind, gains, tgt.name)] = on_plant(sc, src, tgt)
    keys = list(flights)
    say(f"flying {len(keys)} runs ({', '.join(kinds)} x default/tuned x {src.name}/{tgt.name}) ...")
    results: list[dict[str, Any]] = [{} for _ in keys]
    tasks = [(runner, flights[k], swing_weight) for k in keys]
    for i, row in run_indexed(_row_task, tasks, journal=work.journal, part="flights",
                              workers=work.n_workers, scheduler=work.scheduler):  # fmt: skip
        results[i] = row
    rows = []
    for (kind, gains, plant), r in zip(keys, results, strict=True):
        rows.append({"controller": kind, "gains": gains, "plant": plant, **r})
    settings = {
        "controllers": kinds,
        "source": src.name,
        "target": tgt.name,
        "budget": budget,
        "seed": seed,
        "swing_weight": swing_weight,
        "duration": src.duration,
        "tuned gains": origin,
    }
    return TransferStudy(
        src.name, tgt.name, rows, claims(rows, src.name, tgt.name), flights, settings, tuning
    )


def report_markdown(study: TransferStudy) -> str:
    """The study as a Markdown page: settings, the runs, the claims and the count."""
    s = study.settings
    n = study.survival()
    lines = [
        f"# Tuned on {study.source}, flown on {study.target}",
        "",
        f"Controllers: {', '.join(s['controllers'])}; runs of {fmt(s['duration'])} s; cost "
        f"ITAE of the position error + {fmt(s['swing_weight'])} m/rad x swing ITAE.",
        "Tuned gains: "
        + "; ".join(f"{k}: {v}" for k, v in s["tuned gains"].items())
        + " (slungload.studies.tuning, seeded differential evolution on the source plant).",
        "",
        "## Runs",
        "",
        study.table(),
        "",
        f"## Claims of the {study.source} plant, on the {study.target} plant",
        "",
        f"Ratios: the claim's winner over its loser (below 1: it wins). Survive: {n['yes']}, "
        f"do not: {n['no']}, not flown: {n['not flown']}.",
        "",
        study.claims_table(),
        "",
    ]
    return "\n".join(lines)


def write_transfer(study: TransferStudy, folder: str | Path, overwrite: bool = False) -> Path:
    """Write the study's folder atomically; return its path.

    Files: ``transfer.md`` (the page), ``transfer.csv`` (runs), ``claims.csv``,
    ``transfer.json`` (settings, runs, claims, tuning histories) and every flown
    scenario, ``scenario_<controller>_<gains>_<plant>.toml``.
    """
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        tmp = Path(tmp)
        write_text_atomic(tmp / "transfer.md", report_markdown(study))
        write_text_atomic(tmp / "transfer.csv", rows_csv(study.rows))
        write_text_atomic(tmp / "claims.csv", rows_csv(study.claims))
        doc = {
            "settings": study.settings,
            "rows": study.rows,
            "claims": study.claims,
            "survival": study.survival(),
            "tuning": study.tuning,
        }
        write_text_atomic(tmp / "transfer.json", json_text(doc))
        for (kind, gains, plant), sc in study.scenarios.items():
            name = f"scenario_{kind}_{gains}_{plant}.toml".replace("-", "_")
            write_text_atomic(tmp / name, saved_scenario_toml(sc, tmp)[0])
    return Path(folder)
