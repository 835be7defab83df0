"""Trade-off fronts: every controller tuned for tracking against swing, on the same terms.

``slungload tune --objectives tracking,swing-peak[,effort]`` finds for each
controller the Pareto front of its parameter space (the space :func:`tune`
searches, :mod:`slungload.studies.tuning`) instead of the minimum of one weighted
cost: the runs no other run of that controller beats in every objective at once.

Objectives (``docs/metrics.md``, :data:`OBJECTIVES`)
----------------------------------------------------
* ``tracking``: ``sum_{x,y,z} ITAE(ref - pos)``, m s^2 (the position part of the
  tuning cost, :func:`slungload.studies.common.position_itae`);
* ``swing-peak``: ``max(max|alpha|, max|beta|)`` over the whole flight, start-up
  included, rad (:func:`slungload.metrics.peak_abs`; the figure the paper's Fig. 6
  reads);
* ``effort``: ``RMS(U1 - (M + m) g)``, the RMS thrust deviation from hover, N
  (:func:`slungload.metrics.rms`).

A run that does not complete is infeasible: its constraint violation is
``tracking_cost / FAILURE_PENALTY = 2 - t_end / duration`` (2 when it raised or an
objective is not finite), so NSGA-II ranks every completed run above every failed
one and the failed ones by how long they flew; no failed run is on a front.

Optimiser
---------
pymoo's NSGA-II (:class:`pymoo.algorithms.moo.nsga2.NSGA2`, SBX crossover,
polynomial mutation, rank and crowding survival), driven by ask and tell: the
population ``S`` and generations ``G`` are :func:`slungload.studies.tuning.de_schedule`'s
(``S * (G + 1) == budget`` simulations, exactly), the initial population is the
tuner's seeded Latin hypercube whose first member is the starting point, and the
algorithm's random generator is seeded from ``seed``. Each generation is flown by
the tuner's machinery (:func:`slungload.studies.tuning.journaled_points`: local
processes or the Dask scheduler, every evaluation journaled); a resumed run asks
the same seeded NSGA-II again and replays the journaled evaluations, so its front
is that of an uninterrupted run, bit for bit. The front of a controller is the
non-dominated set of *all* its completed evaluations (not only the last population).

Comparison (:func:`compare_fronts`)
-----------------------------------
* Hypervolume of each front against one reference point for all controllers:
  the nadir of the union of the fronts pushed out by 10 % of the union's range in
  each objective (:func:`reference_point`), or a point given (``--reference``); also
  as a share of the box from the union's ideal point to the reference (1: a front
  that holds the ideal point).
* Attainment: ``dominated[A][B]``, the share of A's front that some point of B's
  front dominates (0: B beats none of A's trade-offs; 1: B beats all of them).
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.conventions import SWING_CHANNELS
from slungload.errors import ConfigError, InputError, SlungloadError
from slungload.metrics import peak_abs, rms
from slungload.sim.scenario import Scenario
from slungload.studies.common import (
    DEFAULT_SWING_WEIGHT,
    FAILURE_PENALTY,
    executor,
    position_itae,
    progress_bar,
    rows_csv,
    rows_markdown,
    tracking_cost,
)
from slungload.studies.tuning import (
    DEFAULT_BUDGET,
    DEFAULT_SPAN,
    ParameterSpace,
    de_schedule,
    initial_population,
    journaled_points,
    tuning_start,
)
from slungload.studies.work import Runner, Work

__all__ = [
    "FRONTS_FILE",
    "OBJECTIVES",
    "FrontResult",
    "Objective",
    "check_reference",
    "compare_fronts",
    "comparison_text",
    "dominated_rows",
    "dominated_share",
    "front_search",
    "hypervolume",
    "nondominated",
    "parse_objectives",
    "read_fronts",
    "reference_point",
    "tune_front",
    "write_fronts",
]

FRONTS_FILE = "fronts.json"
"""The fronts' file in a ``tune --objectives`` folder (``compare --tuned`` looks for it)."""

ArrayLike2 = NDArray[np.float64] | Sequence[Sequence[float]]
"""Objectives of points, one row each: shape (m, k)."""

REFERENCE_MARGIN = 0.1
"""How far past the union's nadir the hypervolume's reference lies, as a share of its range."""


def _swing_peak(result: Any) -> float:
    t = np.asarray(result.t, dtype=float)
    return max(peak_abs(t, result[a]) for a in SWING_CHANNELS)


def _thrust_rms(result: Any) -> float:
    p = result.scenario.plant.params()
    return rms(np.asarray(result.t, dtype=float), result["U1"] - (p.M + p.m) * p.g)


@dataclass(frozen=True)
class Objective:
    """One objective of the fronts (lower is better), computed from a completed run."""

    name: str
    unit: str
    label: str
    of: Callable[[Any], float] = field(repr=False)


OBJECTIVES: dict[str, Objective] = {
    o.name: o
    for o in (
        Objective("tracking", "m s²", "tracking: position ITAE (m s²)", position_itae),
        Objective("swing-peak", "rad", "swing peak max |α|, |β| (rad)", _swing_peak),
        Objective("effort", "N", "effort: RMS thrust deviation (N)", _thrust_rms),
    )
}
"""The objectives ``--objectives`` takes, by name (``docs/metrics.md``)."""


def parse_objectives(text: str | Sequence[str]) -> tuple[str, ...]:
    """``"tracking,swing-peak"`` -> ``("tracking", "swing-peak")``, checked.

    Raises
    ------
    ConfigError
        An unknown or repeated name, or fewer than two objectives; the message
        lists the allowed names.
    """
    names = [n.strip() for n in text.split(",")] if isinstance(text, str) else list(text)
    allowed = ", ".join(OBJECTIVES)
    bad = [n for n in names if n not in OBJECTIVES]
    if bad:
        raise ConfigError(f"--objectives: unknown objective {bad[0]!r}; allowed: {allowed}")
    if len(set(names)) != len(names) or len(names) < 2:
        raise ConfigError(
            f"--objectives: give two or three different objectives of {allowed} "
            f"(e.g. tracking,swing-peak), got {','.join(names)!r}"
        )
    return tuple(names)


def objective_values(result: Any, names: Sequence[str]) -> dict[str, Any]:
    """``{"f": [objective of each name], "cv": constraint violation}`` of one run.

    ``cv`` is 0 for a completed run with finite objectives, else
    ``tracking_cost / FAILURE_PENALTY`` (1 to 2: the share of the run not flown,
    plus 1), and every objective is then ``FAILURE_PENALTY * cv``.
    """
    if getattr(result, "ok", False):
        f = [float(OBJECTIVES[n].of(result)) for n in names]
        if all(math.isfinite(v) for v in f):
            return {"f": f, "cv": 0.0}
    cv = tracking_cost(result, DEFAULT_SWING_WEIGHT) / FAILURE_PENALTY if not result.ok else 2.0
    return {"f": [FAILURE_PENALTY * cv] * len(names), "cv": cv}


@dataclass(frozen=True)
class _Objectives:
    """The objectives of one parameter vector (top-level and picklable, for process pools)."""

    scenario: Scenario
    space: ParameterSpace
    runner: Runner
    names: tuple[str, ...]

    def __call__(self, u: NDArray[np.float64]) -> dict[str, Any]:
        try:
            result = self.runner(self.space.apply(self.scenario, u))
        except SlungloadError:
            return {"f": [2.0 * FAILURE_PENALTY] * len(self.names), "cv": 2.0}
        return objective_values(result, self.names)


def _front_point(func: Any, x: NDArray[np.float64]) -> dict[str, Any]:
    """One evaluation as the journal keeps it: the point, its objectives and violation."""
    return {"x": x, **func(x)}


def front_search(
    objectives: Any,
    n_obj: int,
    bounds: Sequence[tuple[float, float]],
    x0: Sequence[float] | NDArray[np.float64],
    budget: int,
    seed: int,
    *,
    work: Work | None = None,
    population: int | None = None,
    desc: str = "fronts",
    part: str = "",
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], int, int]:
    """Seeded NSGA-II with exactly ``budget`` evaluations, asked and told a generation at a time.

    Parameters
    ----------
    objectives : callable
        ``objectives(x) -> {"f": [n_obj floats], "cv": float}`` (``cv > 0``:
        infeasible); top-level and picklable when ``work.workers > 1`` or
        ``work.scheduler``.
    n_obj : int
        Number of objectives.
    bounds, x0, budget, seed, work, population, part :
        As in :func:`slungload.studies.tuning.evolve` (``work.progress`` gets a line
        after each generation when no bar is shown; ``work.journal`` keeps every
        evaluation ``{"x", "f", "cv"}``); ``x0`` is the first member of the initial
        population.
    desc : str
        The progress bar's title.

    Returns
    -------
    X : ndarray, shape (budget, n)
        Every evaluated vector, in order.
    F : ndarray, shape (budget, n_obj)
        Their objectives.
    CV : ndarray, shape (budget,)
        Their constraint violations (0: completed).
    population, generations : int
    """
    from slungload._extras import require_extra

    require_extra("fronts", "tune --objectives")
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.core.termination import NoTermination
    from pymoo.problems.static import StaticProblem

    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed must be a whole number >= 0, got {seed!r}")
    pop, gens = de_schedule(budget, population)
    init_seq, nsga_seq = np.random.SeedSequence(seed).spawn(2)
    init = initial_population(bounds, x0, pop, init_seq)
    lo, hi = np.array(bounds, dtype=float).T
    problem = Problem(n_var=len(lo), n_obj=n_obj, n_ieq_constr=1, xl=lo, xu=hi)
    algorithm = NSGA2(pop_size=pop, sampling=init, seed=int(nsga_seq.generate_state(1)[0]))
    algorithm.setup(problem, termination=NoTermination())
    point = functools.partial(_front_point, objectives)
    xs: list[NDArray[np.float64]] = []
    records: list[dict[str, Any]] = []
    work = work or Work()
    with executor(work.n_workers if work.scheduler is None else 1, pop) as pool, \
            progress_bar(budget, desc) as bar:  # fmt: skip
        while len(records) < budget:
            infills = algorithm.ask()
            infills = infills[: budget - len(records)]
            batch = [np.array(x, dtype=float) for x in infills.get("X")]
            got = journaled_points(point, batch, len(records), pool, work, part, bar)
            F = np.array([r["f"] for r in got], dtype=float)
            G = np.array([[r["cv"]] for r in got], dtype=float)
            Evaluator().eval(StaticProblem(problem, F=F, G=G), infills)
            algorithm.tell(infills=infills)
            xs += batch
            records += got
            if work.progress is not None and bar.disable:
                n_front = int(nondominated(_feasible(records)).sum())
                gen = len(records) // pop - 1
                stage = "initial population" if gen == 0 else f"generation {gen}/{gens}"
                work.say(f"{stage}: {n_front} runs on the front after {len(records)} simulations")
    X = np.array(xs, dtype=float)
    F = np.array([r["f"] for r in records], dtype=float)
    CV = np.array([r["cv"] for r in records], dtype=float)
    return X, F, CV, pop, gens


def _feasible(records: Sequence[Mapping[str, Any]]) -> NDArray[np.float64]:
    """The objectives of the completed evaluations among ``records``, shape (m, k)."""
    k = len(records[0]["f"]) if records else 0
    return np.array([r["f"] for r in records if r["cv"] <= 0], dtype=float).reshape(-1, k)


def nondominated(F: ArrayLike2) -> NDArray[np.bool_]:
    """Which rows of ``F`` (n, k) no other row dominates (lower is better in every column).

    Row ``b`` dominates row ``a`` when ``b <= a`` in every objective and ``b < a``
    in one; equal rows do not dominate each other (both are kept).
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 2 or F.shape[0] == 0:
        return np.zeros(F.shape[0] if F.ndim else 0, dtype=bool)
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)  # le[b, a]: b <= a everywhere
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    return ~np.any(le & lt, axis=0)


def dominated_share(front: ArrayLike2, other: ArrayLike2) -> float:
    """Share of the points of ``front`` that some point of ``other`` dominates (0 to 1).

    NaN for an empty ``front``.
    """
    A, B = np.asarray(front, dtype=float), np.asarray(other, dtype=float)
    if A.shape[0] == 0:
        return math.nan
    if B.shape[0] == 0:
        return 0.0
    le = np.all(B[:, None, :] <= A[None, :, :], axis=2)
    lt = np.any(B[:, None, :] < A[None, :, :], axis=2)
    return float(np.mean(np.any(le & lt, axis=0)))


def reference_point(
    fronts: Sequence[ArrayLike2],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(ideal, reference)`` of the union of ``fronts``: its best values, and the hypervolume's.

    The reference is the union's nadir (worst value of each objective over every
    front) plus :data:`REFERENCE_MARGIN` of its range (``nadir - ideal``), so that
    every front's extreme points add to its hypervolume; an objective of zero
    range gets 10 % of its magnitude (or 0.1 at 0).
    """
    U = np.vstack([np.asarray(f, dtype=float) for f in fronts if len(f)])
    ideal, nadir = U.min(axis=0), U.max(axis=0)
    span = nadir - ideal
    span = np.where(span > 0, span, np.where(nadir != 0, np.abs(nadir), 1.0))
    return ideal, nadir + REFERENCE_MARGIN * span


def hypervolume(front: ArrayLike2, reference: Sequence[float] | NDArray[np.float64]) -> float:
    """The volume ``front`` dominates up to ``reference`` (pymoo's exact hypervolume).

    In the product of the objectives' units (m s² rad for tracking and swing peak);
    points not better than ``reference`` in every objective add nothing.
    """
    from pymoo.indicators.hv import HV

    F = np.asarray(front, dtype=float)
    r = np.asarray(reference, dtype=float)
    if F.shape[0] == 0:
        return 0.0
    inside = F[np.all(F < r, axis=1)]
    return float(HV(ref_point=r)(inside)) if inside.shape[0] else 0.0


@dataclass(frozen=True)
class FrontResult:
    """The outcome of :func:`tune_front` for one controller.

    Attributes
    ----------
    controller : str
        The arena name (``"pid"``, ``"zvd+pid"`` ...).
    space : ParameterSpace
    objectives : tuple of str
        Names of :data:`OBJECTIVES`, in the columns' order.
    X : ndarray, shape (budget, n)
        Log10 multipliers of every simulation, in evaluation order (the first is
        the start).
    F : ndarray, shape (budget, k)
        Their objectives (in the units of :data:`OBJECTIVES`).
    CV : ndarray, shape (budget,)
        Constraint violation (0: the run completed).
    population, generations, seed, budget : int
    duration : float
        Simulated time of each run, s.
    """

    controller: str
    space: ParameterSpace
    objectives: tuple[str, ...]
    X: NDArray[np.float64]
    F: NDArray[np.float64]
    CV: NDArray[np.float64]
    population: int
    generations: int
    seed: int
    budget: int
    duration: float

    @property
    def front(self) -> NDArray[np.intp]:
        """Indices of the evaluations on the front: completed and non-dominated, by tracking."""
        ok = np.flatnonzero(self.CV <= 0)
        idx = ok[nondominated(self.F[ok])] if ok.size else ok
        return idx[np.lexsort(self.F[idx].T[::-1])] if idx.size else idx

    def front_rows(self) -> list[dict[str, Any]]:
        """One row per front member: its evaluation number, objectives and multipliers."""
        rows = []
        for i in self.front:
            row: dict[str, Any] = {"evaluation": int(i)}
            row.update({f"{n} ({OBJECTIVES[n].unit})": float(v)
                        for n, v in zip(self.objectives, self.F[i], strict=True)})  # fmt: skip
            row.update({f"x {k}": v for k, v in self.space.multipliers(self.X[i]).items()})
            rows.append(row)
        return rows

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: settings, every evaluation and the front."""
        return {
            "controller": self.controller,
            "objectives": list(self.objectives),
            "units": [OBJECTIVES[n].unit for n in self.objectives],
            "budget": self.budget,
            "population": self.population,
            "generations": self.generations,
            "seed": self.seed,
            "duration": self.duration,
            "span": self.space.span,
            "optimiser": "pymoo NSGA2 (SBX, polynomial mutation, rank and crowding), "
            "ask/tell, init = seeded Latin hypercube with x0 = start; infeasible = run "
            "not completed",
            "parameters": list(self.space.names),
            "front": [int(i) for i in self.front],
            "front_objectives": self.F[self.front].tolist(),
            "log10_multipliers": self.X.tolist(),
            "objective_values": self.F.tolist(),
            "constraint_violation": self.CV.tolist(),
        }


def tune_front(
    scenario: Scenario,
    controller: str = "pid",
    objectives: Sequence[str] = ("tracking", "swing-peak"),
    budget: int = DEFAULT_BUDGET,
    seed: int = 0,
    *,
    work: Work | None = None,
    duration: float | None = None,
    span: float = DEFAULT_SPAN,
    population: int | None = None,
    part: str | None = None,
) -> FrontResult:
    """The Pareto front of ``controller``'s parameter space on ``scenario``.

    Parameters as in :func:`slungload.studies.tuning.tune` (the same starting
    point, parameter space, budget split and ``work``: runner, processes or
    cluster, progress, journal), with ``objectives`` names of :data:`OBJECTIVES`
    instead of a swing weight.

    Returns
    -------
    FrontResult
    """
    names = parse_objectives(objectives)
    work = work or Work()
    space, _, evaluated = tuning_start(scenario, controller, span, duration)
    X, F, CV, pop, gens = front_search(
        _Objectives(evaluated, space, work.run(), names),
        len(names),
        space.bounds,
        np.zeros(len(space.parameters)),
        budget,
        seed,
        work=work,
        population=population,
        desc=f"front of {controller}",
        part=controller if part is None else part,
    )
    return FrontResult(controller, space, names, X, F, CV, pop, gens, seed, budget,
                       float(evaluated.duration))  # fmt: skip


def compare_fronts(
    fronts: Mapping[str, ArrayLike2],
    objectives: Sequence[str],
    reference: Sequence[float] | None = None,
) -> dict[str, Any]:
    """Hypervolumes and attainment of the fronts ``{controller: (m, k) objectives}``.

    ``reference`` is the hypervolume's reference point, one value per objective in
    its unit (default :func:`reference_point` of the fronts). The hypervolume
    share is the hypervolume over the box from the fronts' ideal point to the
    reference (NaN when the reference is not worse than the ideal in every objective).

    Returns
    -------
    dict
        ``{"objectives", "ideal", "reference", "rows": [{controller, points,
        hypervolume, hypervolume share, best of each objective}],
        "dominated": {A: {B: share of A's front B dominates}}}``.
    """
    arrays = {k: np.asarray(v, dtype=float).reshape(-1, len(objectives)) for k, v in fronts.items()}
    if not any(a.shape[0] for a in arrays.values()):
        raise SlungloadError("no front has a point: every run failed")
    ideal, ref = reference_point(list(arrays.values()))
    if reference is not None:
        ref = np.asarray(check_reference(reference, objectives), dtype=float)
    box = float(np.prod(ref - ideal)) if np.all(ref > ideal) else math.nan
    hv_unit = " ".join(OBJECTIVES[n].unit for n in objectives)
    rows = []
    for kind, F in arrays.items():
        hv = hypervolume(F, ref)
        row: dict[str, Any] = {
            "controller": kind,
            "points": int(F.shape[0]),
            f"hypervolume ({hv_unit})": hv,
            "hypervolume share": hv / box,
        }
        for j, n in enumerate(objectives):
            row[f"best {n} ({OBJECTIVES[n].unit})"] = float(F[:, j].min()) if F.size else math.nan
        rows.append(row)
    dominated = {a: {b: dominated_share(arrays[a], arrays[b]) for b in arrays if b != a}
                 for a in arrays}  # fmt: skip
    return {"objectives": list(objectives), "ideal": ideal.tolist(), "reference": ref.tolist(),
            "rows": rows, "dominated": dominated}  # fmt: skip


def check_reference(values: Sequence[float] | str, objectives: Sequence[str]) -> tuple[float, ...]:
    """A reference point given by a user (``"30,0.1"`` or numbers), one finite value per objective.

    Raises
    ------
    ConfigError
        Another count of values, or a value that is not a finite number.
    """
    parts = values.split(",") if isinstance(values, str) else list(values)
    units = ", ".join(f"{n} ({OBJECTIVES[n].unit})" for n in objectives)
    try:
        out = tuple(float(v) for v in parts)
    except (TypeError, ValueError):
        out = ()
    if len(out) != len(objectives) or not all(math.isfinite(v) for v in out):
        raise ConfigError(
            f"--reference: give one finite number per objective, {units}, comma-separated "
            f"(e.g. {','.join('1' for _ in objectives)}), got {values!r}"
        )
    return out


def dominated_rows(comparison: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per front: the share of it each other front dominates (NaN: itself)."""
    dominated = comparison["dominated"]
    return [{"front of": a, **{f"dominated by {b}": dominated[a].get(b, math.nan)
                               for b in dominated}}
            for a in dominated]  # fmt: skip


def comparison_text(comparison: Mapping[str, Any]) -> str:
    """The hypervolume and attainment tables of :func:`compare_fronts`, as Markdown."""
    rows = comparison["rows"]
    cols = list(rows[0])
    named = zip(comparison["objectives"], comparison["reference"], strict=True)
    ref = ", ".join(f"{n} {v:.4g} {OBJECTIVES[n].unit}" for n, v in named)
    dom = dominated_rows(comparison)
    return (f"{rows_markdown(rows, cols)}\n\nreference point: {ref}\n\n"
            f"share of each front dominated by another's front:\n\n"
            f"{rows_markdown(dom, list(dom[0]))}\n")  # fmt: skip


def write_fronts(
    results: Mapping[str, FrontResult],
    folder: str | Path,
    overwrite: bool = False,
    reference: Sequence[float] | None = None,
) -> Path:
    """Write the fronts, their comparison and their figure to ``folder`` (atomically).

    ``fronts.json``: every evaluation of every controller and the comparison;
    ``fronts.csv``: the hypervolume table (:func:`compare_fronts`);
    ``fronts_dominated.csv``: the attainment table; ``front_NAME.csv``: the members
    of each front (objectives and multipliers); ``fronts.png``: every front in one plot.
    """
    from slungload._io import atomic_folder, write_text_atomic
    from slungload.plots import fronts as plot_fronts
    from slungload.plots.flight import save_figure
    from slungload.studies.arena import arena_tag

    objectives = next(iter(results.values())).objectives
    fronts = {k: r.F[r.front] for k, r in results.items()}
    comparison = compare_fronts(fronts, objectives, reference)
    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        data = {"fronts": {k: r.to_dict() for k, r in results.items()}, "comparison": comparison}
        write_text_atomic(tmp / FRONTS_FILE, json.dumps(data, indent=2) + "\n")
        write_text_atomic(tmp / "fronts.csv", rows_csv(comparison["rows"]))
        write_text_atomic(tmp / "fronts_dominated.csv", rows_csv(dominated_rows(comparison)))
        for k, r in results.items():
            write_text_atomic(tmp / f"front_{arena_tag(k)}.csv", rows_csv(r.front_rows()))
        labels = [OBJECTIVES[n].label for n in objectives]
        save_figure(plot_fronts.fronts(fronts, labels, comparison["reference"]), tmp / "fronts.png")
    return folder


def read_fronts(
    folder: str | Path, reference: Sequence[float] | str | None = None
) -> dict[str, Any] | None:
    """The comparison in ``folder/fronts.json`` (None when the folder holds no fronts).

    With ``reference`` (see :func:`compare_fronts`) the comparison is made again from
    the fronts the file holds, against that point.

    Raises
    ------
    InputError
        The file is not one :func:`write_fronts` wrote.
    """
    path = Path(folder) / FRONTS_FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        comparison = data["comparison"]
        for key in ("objectives", "rows", "dominated", "reference"):
            comparison[key]  # a file without them is not ours
        fronts = {k: v["front_objectives"] for k, v in data["fronts"].items()}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(
            f"{path}: not a fronts file of slungload tune --objectives ({exc}); write it again"
        ) from None
    if reference is not None:
        return compare_fronts(
            fronts, comparison["objectives"], check_reference(reference, comparison["objectives"])
        )
    return dict(comparison)
