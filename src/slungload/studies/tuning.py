"""Tune every arena controller with the same optimiser, the same budget and the same cost.

A fair comparison: each controller (PID, fuzzy PID, and the
baselines of the arena: LQI, ADRC, geometric, MPC, any of them behind a shaper)
gets its parameters from the same seeded differential evolution
(:func:`scipy.optimize.differential_evolution`), the same number of simulations
and the same cost, then ``slungload compare --tuned`` flies tuned against tuned.

Cost
----
``J = sum_{x,y,z} ITAE(ref - pos) + w * sum_{alpha,beta} ITAE(angle)`` with ITAE
``integral (t - t0) |s| dt``, ``w`` = ``swing_weight`` m/rad (default 1); a run
that does not complete costs ``1e6 * (2 - t_end / duration)``, one that raises
costs ``2e6`` (:func:`slungload.studies.common.tracking_cost`).

Parameters searched
-------------------
Every parameter is a multiplier ``10**u`` of the scenario's starting value, with
``u`` in ``[-log10(span), log10(span)]`` (default ``span = 4``: 0.25x to 4x):

* PID (8): ``xy.kp xy.ki xy.kd`` (x and y share them), ``z.kp z.ki z.kd``,
  ``swing.kp swing.kd`` (alpha and beta share them). Attitude gains are fixed.
* fuzzy PID (13): the same 8 base gains K0, plus ``ke``, ``kec``, ``scale_kp``,
  ``scale_ki``, ``scale_kd``, each one multiplier applied to the five outer
  channels (x, y, z, alpha, beta). Attitude channels are left as they are.
* LQI (7): the ``[lqr]`` weights ``position``, ``velocity``, ``swing``,
  ``swing_rate``, ``integral`` (state, Q) and ``thrust``, ``moment`` (input, R).
* ADRC (7): ``[adrc]`` ``position_wc``, ``position_wo``, ``height_wc``,
  ``height_wo``, ``b0``, and the swing PD it keeps, ``swing.kp swing.kd``.
* geometric (8): ``[geometric]`` ``kx`` (x and y together, z), ``kv`` (likewise),
  ``cable_frequency``, ``cable_damping`` (``wq``, ``zq`` of the cable loop, whose
  ``kq = M l wq^2``, ``kw = 2 zq M l wq`` follow the cable: the same search on any cable,
  and a tuned file that flies any cable; the scenario must leave ``kq``, ``kw`` out),
  ``ki`` (x and y together, z).
* MPC (6): the ``[mpc]`` weights ``position``, ``velocity``, ``swing``,
  ``swing_rate``, ``force`` and ``ki`` of z (the horizon and period are not searched).
* ``SHAPER+NAME``: NAME's parameters plus ``shaper.frequency`` (starting at the
  nominal hover swing frequency when the scenario leaves it out).

The attitude loops are fixed throughout (the inner loop is the airframe's, not the
anti-swing law's).

Budget
------
Differential evolution with a population of ``S`` and ``G`` generations runs
exactly ``S * (G + 1)`` simulations (the initial population, then ``S`` trials
per generation; ``polish=False``, ``tol=0`` and ``atol=-inf`` so it never stops
early). :func:`de_schedule` splits the budget ``B`` as ``S * (G + 1) = B`` with
``S`` the divisor of ``B`` nearest ``sqrt(B)`` (at least 5, at least one
generation), the same ``S`` and ``G`` for both controllers. The initial
population is a seeded Latin hypercube whose first member is the starting point
(every multiplier 1), so the tuned cost is never above the starting cost.
Evaluation is ``updating="deferred"`` through an order-preserving map over
``workers`` processes: the result is the same for any ``workers``.
"""

from __future__ import annotations

import functools
import inspect
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload._io import atomic_folder, write_text_atomic
from slungload.control import registry
from slungload.errors import ConfigError, SlungloadError
from slungload.sim.scenario import Scenario
from slungload.sim.scenario.io import saved_scenario_toml
from slungload.studies.common import (
    DEFAULT_SWING_WEIGHT,
    FAILURE_PENALTY,
    executor,
    revalidated,
    tracking_cost,
    update_channels,
)
from slungload.studies.work import Runner, Work

__all__ = [
    "DEFAULT_BUDGET",
    "DEFAULT_SPAN",
    "Parameter",
    "ParameterSpace",
    "TuneResult",
    "de_schedule",
    "evolve",
    "parameter_space",
    "tune",
    "tuned_filename",
    "write_tuning",
]

DEFAULT_BUDGET: int = 200
"""Simulations per controller when none is given."""

DEFAULT_SPAN: float = 4.0
"""Each multiplier lies in ``[1 / span, span]``."""

Parameter = registry.Parameter


def target_label(target: tuple[str, str, int | None], table: bool) -> str:
    """The key of ``target`` in :meth:`TuneResult.gains`: a channel, or ``table.field[i]``."""
    where, name, i = target
    if not table:
        return where
    return f"{where}.{name}" + (f"[{i}]" if i is not None else "")


def target_value(
    scenario: Scenario, param: Parameter, target: tuple[str, str, int | None]
) -> float:
    """The current value of ``target`` of ``param`` in ``scenario``.

    A default the table leaves to the scenario (the shaper's frequency) is resolved:
    the nominal hover swing frequency.
    """
    where, name, i = target
    if where == "options":  # a user's class: an entry of [controller.options]
        options = scenario.controller.options or {}
        if name not in options:
            raise ConfigError(
                f"{scenario.name}: controller.options.{name} is not set; a tuned option "
                "needs a starting value in [controller.options]"
            )
        value = options[name]
        return float(value[i] if i is not None else value)
    holder = getattr(scenario.controller if param.table is None else scenario, where)
    value = getattr(holder, name)
    if value is None and (where, name) == ("shaper", "frequency"):
        from slungload.control.shaping import nominal_swing_frequency

        value = nominal_swing_frequency(scenario)
    return float(value[i] if i is not None else value)


SPACES: dict[str, tuple[Parameter, ...]] = {k.name: k.tuning for k in registry.KINDS.values()}
"""The searched parameters of each kind (the registry's); ``SHAPER+NAME`` adds the shaper's."""


@dataclass(frozen=True)
class ParameterSpace:
    """The searched vector of one controller: log10 multipliers of starting values."""

    controller: str
    parameters: tuple[Parameter, ...]
    span: float = DEFAULT_SPAN

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names, in vector order."""
        return tuple(p.name for p in self.parameters)

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """Bounds of each log10 multiplier."""
        b = math.log10(self.span)
        return [(-b, b)] * len(self.parameters)

    def check(self, scenario: Scenario) -> None:
        """Raise ConfigError if a searched value starts at zero (log space cannot leave it).

        Or if it would not reach the flight: the geometric cable loop's ``cable_frequency``
        and ``cable_damping`` give ``kq``, ``kw`` only when the scenario leaves them out.
        """
        searched = {t[:2] for p in self.parameters for t in p.targets()}
        cable = {("geometric", "cable_frequency"), ("geometric", "cable_damping")}
        given = [k for k in ("kq", "kw") if getattr(scenario.geometric, k) is not None]
        if searched & cable and given:
            raise ConfigError(
                f"{scenario.name}: geometric.{' and geometric.'.join(given)} set; tuning searches "
                "geometric.cable_frequency and geometric.cable_damping, from which kq and kw "
                "follow: leave kq and kw out of [geometric]"
            )
        for p in self.parameters:
            for t in p.targets():
                if p.positive and target_value(scenario, p, t) <= 0:
                    where = f"controller.{t[0]}.{t[1]}" if p.table is None else f"{t[0]}.{t[1]}"
                    raise ConfigError(
                        f"{scenario.name}: {where} is 0; tuning searches "
                        f"multipliers of the starting values in log space, so each tuned value "
                        f"({', '.join(self.names)}) needs a positive starting value"
                    )

    def multipliers(self, u: Sequence[float] | NDArray[np.float64]) -> dict[str, float]:
        """``{name: 10**u_i}``."""
        return {p.name: float(10.0 ** float(v)) for p, v in zip(self.parameters, u, strict=True)}

    def apply(self, scenario: Scenario, u: Sequence[float] | NDArray[np.float64]) -> Scenario:
        """``scenario`` with every searched value multiplied by ``10**u_i``."""
        if len(u) != len(self.parameters):
            raise ConfigError(f"expected {len(self.parameters)} parameters, got {len(u)}")
        channels: dict[str, dict[str, float]] = {}
        tables: dict[str, dict[str, Any]] = {}
        for p, v in zip(self.parameters, u, strict=True):
            mult = 10.0 ** float(v)
            for t in p.targets():
                where, name, i = t
                value = target_value(scenario, p, t) * mult
                if p.table is None:
                    channels.setdefault(where, {})[name] = value
                elif i is None:
                    tables.setdefault(where, {})[name] = value
                else:
                    table = tables.setdefault(where, {})
                    vector = list(table.get(name, getattr(getattr(scenario, where), name)))
                    vector[i] = value
                    tables[where][name] = tuple(vector)
        out = update_channels(scenario, channels) if channels else scenario
        if "options" in tables:
            options = {**(out.controller.options or {}), **tables.pop("options")}
            ctrl = out.controller.model_copy(update={"options": options})
            out = out.model_copy(update={"controller": ctrl})
        if tables:
            update = {k: getattr(out, k).model_copy(update=v) for k, v in tables.items()}
            out = out.model_copy(update=update)
        return out


def parameter_space(controller: str, span: float = DEFAULT_SPAN) -> ParameterSpace:
    """The searched parameters of ``controller``: an arena name (``pid``, ``lqr``, ``zvd+pid`` ...).

    See the module docstring (and ``docs/studies.md``) for each space.
    """
    from slungload.studies.arena import arena_names

    shaper, _, base = controller.rpartition("+")
    user = registry.is_class_path(base)
    if (base not in SPACES and not user) or controller.count("+") > 1:
        raise ConfigError(
            f"unknown controller {controller!r}; allowed: {', '.join(SPACES)}, a class of yours "
            "as package.module:Name (with a tuning_options attribute), or SHAPER+NAME "
            "(e.g. zvd+pid)"
        )
    arena_names(controller)  # a shaper it does not know raises the arena's message
    if not (isinstance(span, int | float) and math.isfinite(span) and span > 1):
        raise ConfigError(f"span must be a finite number > 1, got {span!r}")
    params = user_space(base) if user else SPACES[base]
    params += registry.SHAPER_PARAMETERS if shaper else ()
    return ParameterSpace(controller, params, float(span))


def user_space(class_path: str) -> tuple[Parameter, ...]:
    """The tuning space a user's class declares: its ``tuning_options`` attribute.

    ``tuning_options`` is a sequence of keys of ``[controller.options]``; each is
    searched as a multiplier of its starting value, like a built-in's parameters
    (``docs/controllers.md``, "Your own controller in the arena").
    """
    from slungload.sim.build import controller_class

    cls = controller_class(class_path)
    names = getattr(cls, "tuning_options", None)
    if (
        not isinstance(names, list | tuple)
        or not names
        or not all(isinstance(n, str) and n for n in names)
    ):
        raise ConfigError(
            f"{class_path}: tuning needs a class attribute tuning_options, a list of the "
            "[controller.options] keys to search (each started from its value in the "
            f"scenario), got {names!r}"
        )
    return tuple(Parameter(f"options.{n}", field=n, table="options") for n in names)


def de_schedule(budget: int, population: int | None = None) -> tuple[int, int]:
    """Split ``budget`` simulations into a population ``S`` and ``G`` generations.

    Differential evolution then runs exactly ``S * (G + 1) == budget`` simulations.

    Parameters
    ----------
    budget : int
        Simulations, >= 10.
    population : int, optional
        Force ``S`` (>= 5, a divisor of ``budget`` with ``budget / S >= 2``).
        Default: the valid divisor nearest ``sqrt(budget)`` (the larger on a tie).

    Returns
    -------
    (S, G) : tuple of int

    Raises
    ------
    ConfigError
        A budget or population that cannot be split so; the message suggests budgets that can.
    """
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 10:
        raise ConfigError(f"budget must be a whole number >= 10 simulations, got {budget!r}")

    def valid(s: int) -> bool:
        return s >= 5 and budget % s == 0 and budget // s >= 2

    if population is not None:
        if not isinstance(population, int) or not valid(population):
            raise ConfigError(
                f"population {population!r} must be >= 5 and divide budget {budget} into at "
                f"least 2 populations (initial + 1 generation)"
            )
        return population, budget // population - 1
    candidates = [s for s in range(5, budget // 2 + 1) if valid(s)]
    if not candidates:
        near = [b for b in range(budget - 6, budget + 7) if b >= 10 and b != budget]
        ok = [b for b in near if any(s >= 5 and b % s == 0 and b // s >= 2 for s in range(5, b))]
        nearest = sorted(ok, key=lambda b: abs(b - budget))[:4]
        raise ConfigError(
            f"budget {budget} cannot be split into population x (generations + 1) with a "
            f"population >= 5 and at least one generation; try {', '.join(map(str, nearest))}"
        )
    target = math.sqrt(budget)
    s = min(candidates, key=lambda c: (abs(c - target), -c))
    return s, budget // s - 1


@dataclass(frozen=True)
class _Objective:
    """The cost of one parameter vector (top-level and picklable, for process pools)."""

    scenario: Scenario
    space: ParameterSpace
    runner: Runner
    swing_weight: float

    def __call__(self, u: NDArray[np.float64]) -> float:
        try:
            result = self.runner(self.space.apply(self.scenario, u))
        except SlungloadError:
            return 2.0 * FAILURE_PENALTY
        return tracking_cost(result, self.swing_weight)


def _evaluate_point(func: Any, x: NDArray[np.float64]) -> dict[str, Any]:
    """One optimiser evaluation as the journal keeps it: the point and its objective."""
    return {"x": x, "f": float(func(x))}


def journaled_points(
    point: Any,
    xs: Sequence[NDArray[np.float64]],
    start: int,
    pool: Any,
    work: Work,
    part: str,
    bar: Any = None,
) -> list[dict[str, Any]]:
    """Evaluate an optimiser's points ``start, start + 1 ...``: journaled, replayed on a resume.

    Parameters
    ----------
    point : callable
        ``point(x) -> {"x": x, ...}``, top-level and picklable (the record journaled).
    xs : sequence of ndarray
        The points the optimiser proposes, in its order; ``xs[k]`` is evaluation
        ``start + k`` of ``part``.
    start : int
        Evaluations already made by this optimisation.
    pool : executor, optional
        The local processes (:func:`slungload.studies.common.executor`).
    work : Work
        Its ``scheduler`` (a Dask cluster instead of ``pool``) and ``journal``: keeps
        each record as it finishes; a record it holds is not evaluated again but must
        be at the point proposed now, bit for bit (else ConfigError).
    part : str
        The journal's part of this optimisation.
    bar : tqdm, optional
        Advanced by one per evaluation.

    Returns
    -------
    list of dict
        The record of every point, in the order of ``xs``, as read back from JSON.
    """
    from slungload.studies.journal import run_indexed

    journal = work.journal
    records: list[dict[str, Any]] = [{} for _ in xs]
    for i, rec in run_indexed(point, xs, journal=journal, part=part, start=start,
                              scheduler=work.scheduler, pool=pool):  # fmt: skip
        if not np.array_equal(np.asarray(rec["x"], dtype=float), xs[i - start]):
            where = journal.path if journal is not None else "the journal"
            raise ConfigError(
                f"{where}: evaluation {i} of {part or 'the optimiser'} was at another point "
                "than the optimiser proposes now (other settings, scipy, pymoo or slungload "
                "version); cannot resume"
            )
        records[i - start] = rec
        if bar is not None:
            bar.update(1)
    return records


def initial_population(
    bounds: Sequence[tuple[float, float]],
    x0: Sequence[float] | NDArray[np.float64],
    size: int,
    seed: np.random.SeedSequence,
) -> NDArray[np.float64]:
    """A seeded Latin hypercube of ``size`` points in ``bounds`` whose first member is ``x0``."""
    from scipy.stats import qmc

    lo, hi = np.array(bounds, dtype=float).T
    lhs = qmc.LatinHypercube(d=len(lo), **_rng_kw(qmc.LatinHypercube, np.random.default_rng(seed)))
    init = lo + lhs.random(size) * (hi - lo)
    init[0] = np.asarray(x0, dtype=float)
    return init


class _Stopped(Exception):
    """Carries a SlungloadError through scipy, which rewraps a ValueError as RuntimeError."""

    def __init__(self, error: SlungloadError) -> None:
        super().__init__(str(error))
        self.error = error


class _RecordingMap:
    """A map-like for ``differential_evolution(workers=...)`` that records every evaluation.

    With a journal, evaluation ``k`` (in the optimiser's order) is kept in ``part``
    as it finishes; one the journal holds is not run again but replayed: the
    optimiser must propose the journaled point (bit for bit), and gets its value.
    """

    def __init__(
        self,
        pool: Any,
        population: int,
        generations: int,
        work: Work,
        label: str = "cost",
        part: str = "",
    ):
        self.pool = pool
        self.label = label
        self.work = work
        self.population = population
        self.generations = generations
        self.progress = work.progress
        self.part = part
        self.x: list[NDArray[np.float64]] = []
        self.f: list[float] = []
        self.bar: Any = None  # a progress bar (tqdm) updated per population, if set

    def __call__(self, func: Any, iterable: Any) -> list[float]:
        try:
            return self._evaluate(func, iterable)
        except SlungloadError as exc:  # bad input found by a run: the CLI's exit 2, not a bug
            raise _Stopped(exc) from None

    def _evaluate(self, func: Any, iterable: Any) -> list[float]:
        xs = [np.array(x, dtype=float) for x in iterable]
        fn = functools.partial(_evaluate_point, func)
        records = journaled_points(fn, xs, len(self.f), self.pool, self.work, self.part, self.bar)
        ys = [float(rec["f"]) for rec in records]
        self.x += xs
        self.f += ys
        if self.bar is not None:
            self.bar.set_postfix_str(f"best {self.label} {min(self.f):.4g}", refresh=False)
        if self.progress is not None and (self.bar is None or self.bar.disable):
            gen = len(self.f) // self.population - 1  # 0: the initial population
            stage = "initial population" if gen == 0 else f"generation {gen}/{self.generations}"
            self.progress(
                f"{stage}: best {self.label} {min(self.f):.6g} after {len(self.f)} simulations"
            )
        return ys


def _rng_kw(func: Any, rng: np.random.Generator) -> dict[str, Any]:
    # scipy >= 1.15 takes rng=; older releases take seed=
    return {"rng": rng} if "rng" in inspect.signature(func).parameters else {"seed": rng}


@dataclass(frozen=True)
class TuneResult:
    """The outcome of :func:`tune` for one controller.

    Attributes
    ----------
    controller : str
        The arena name tuned (``"pid"``, ``"lqr"``, ``"zvd+pid"`` ...).
    space : ParameterSpace
        The searched parameters and their bounds.
    x : ndarray, shape (n,)
        Best log10 multipliers.
    cost, start_cost : float
        Cost of the best vector and of the starting gains (all multipliers 1).
    population, generations : int
        ``S`` and ``G``; ``n_simulations == S * (G + 1) == budget``.
    history : ndarray, shape (budget,)
        Cost of every simulation, in evaluation order (the first is the start).
    evaluated : ndarray, shape (budget, n)
        The log10 multipliers of every simulation.
    scenario : Scenario
        The tuned scenario: tuned gains, and the duration the tuning runs flew
        (``duration`` when given), so that it reruns exactly what was tuned.
    seed, budget : int
    duration : float
        Simulated time of each tuning run, s.
    swing_weight : float
        ``w`` of the cost, m/rad.
    start_scenario : Scenario
        The starting point (the scenario flown by ``controller``, its values).
    """

    controller: str
    space: ParameterSpace
    x: NDArray[np.float64]
    cost: float
    start_cost: float
    population: int
    generations: int
    history: NDArray[np.float64]
    evaluated: NDArray[np.float64]
    scenario: Scenario
    seed: int
    budget: int
    duration: float
    swing_weight: float
    start_scenario: Scenario = field(repr=False)

    @property
    def n_simulations(self) -> int:
        """How many simulations the tuning ran (== budget)."""
        return int(self.history.size)

    @property
    def multipliers(self) -> dict[str, float]:
        """``{parameter: multiplier of its starting value}``."""
        return self.space.multipliers(self.x)

    @property
    def best_per_generation(self) -> NDArray[np.float64]:
        """Best cost so far after the initial population and after each generation."""
        best = np.minimum.accumulate(self.history)
        return best[self.population - 1 :: self.population]

    def gains(self) -> dict[str, dict[str, dict[str, float]]]:
        """``{parameter: {where: {"start": v0, "tuned": v}}}`` of the searched values.

        ``where`` is the channel of a channel parameter (``"x"``), else the table's
        field (``"lqr.thrust"``, ``"geometric.kx[0]"``).
        """
        out: dict[str, dict[str, dict[str, float]]] = {}
        for p in self.space.parameters:
            out[p.name] = {
                target_label(t, p.table is not None): {
                    "start": target_value(self.start_scenario, p, t),
                    "tuned": target_value(self.scenario, p, t),
                }
                for t in p.targets()
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary with the cost history."""
        return {
            "controller": self.controller,
            "budget": self.budget,
            "n_simulations": self.n_simulations,
            "population": self.population,
            "generations": self.generations,
            "seed": self.seed,
            "duration": self.duration,
            "swing_weight": self.swing_weight,
            "span": self.space.span,
            "optimiser": "scipy.optimize.differential_evolution(strategy='best1bin', "
            "mutation=(0.5, 1), recombination=0.7, polish=False, updating='deferred', "
            "tol=0, atol=-inf, init=seeded Latin hypercube with x0 = start)",
            "cost": "sum ITAE(x,y,z error) + swing_weight * sum ITAE(alpha, beta); "
            "failed run 1e6 * (2 - t_end / duration)",
            "start_cost": self.start_cost,
            "best_cost": self.cost,
            "parameters": self.space.names,
            "log10_multipliers": [float(v) for v in self.x],
            "multipliers": self.multipliers,
            "gains": self.gains(),
            "best_per_generation": [float(v) for v in self.best_per_generation],
            "history": [float(v) for v in self.history],
        }


def evolve(
    objective: Any,
    bounds: Sequence[tuple[float, float]],
    x0: Sequence[float] | NDArray[np.float64],
    budget: int,
    seed: int,
    *,
    work: Work | None = None,
    population: int | None = None,
    label: str = "cost",
    desc: str = "optimising",
    part: str = "",
) -> tuple[NDArray[np.float64], NDArray[np.float64], int, int]:
    """Minimise ``objective`` with exactly ``budget`` evaluations: the tuner's optimiser.

    Seeded differential evolution (``best1bin``, ``mutation=(0.5, 1)``,
    ``recombination=0.7``, ``polish=False``, ``updating="deferred"``, ``tol=0``,
    ``atol=-inf``) from a seeded Latin hypercube whose first member is ``x0``, with
    population ``S`` and ``G`` generations from :func:`de_schedule`. Used by
    :func:`tune` and by :func:`slungload.studies.calibration.calibrate`.

    Parameters
    ----------
    objective : callable
        ``objective(x) -> float`` on a vector of shape (n,); top-level and picklable
        when ``work.workers > 1`` or ``work.scheduler`` is given.
    bounds : sequence of (float, float)
        Lower and upper bound of each component (n pairs).
    x0 : sequence of float, shape (n,)
        The starting point, inside ``bounds``: the first member of the population.
    budget, seed : int
        Evaluations, exactly (see :func:`de_schedule`), and the seed of the
        initial population and the optimiser.
    work : Work, optional
        Where a generation is evaluated (``workers`` local processes, or each
        member a task on the Dask cluster at ``scheduler``; the result does not
        depend on it), ``progress`` (a line of text after each generation when no
        bar is shown) and ``journal``: it keeps every evaluation ``{"x", "f"}`` in
        ``part`` as it finishes; when it already holds some (an interrupted run
        resumed), the same seeded optimiser replays them (no simulation) and
        proposes the same next points, so the result is bit for bit that of an
        uninterrupted run (:mod:`slungload.studies.journal`). ``work.runner`` is not
        used: ``objective`` runs what it runs.
    population : int, optional
        Force ``S`` (see :func:`de_schedule`).
    label : str
        What ``objective`` is called in the progress lines.
    desc : str
        The progress bar's title (a bar with an ETA is shown when stderr is a
        terminal; otherwise ``work.progress`` gets one line per generation).
    part : str
        The journal's part for this optimisation (one per controller).

    Returns
    -------
    history : ndarray, shape (budget,)
        ``objective`` of every evaluation, in order (the first is ``x0``).
    evaluated : ndarray, shape (budget, n)
        Every evaluated vector.
    population, generations : int
        ``S`` and ``G``.
    """
    from scipy.optimize import differential_evolution

    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed must be a whole number >= 0, got {seed!r}")
    pop, gens = de_schedule(budget, population)
    init_seq, de_seq = np.random.SeedSequence(seed).spawn(2)
    init = initial_population(bounds, x0, pop, init_seq)
    from slungload.studies.common import progress_bar

    work = work or Work()
    with (
        executor(work.n_workers if work.scheduler is None else 1, pop) as pool,
        progress_bar(budget, desc) as bar,
    ):
        mapper = _RecordingMap(pool, pop, gens, work, label, part)
        mapper.bar = bar
        try:
            differential_evolution(
                objective,
                list(bounds),
                maxiter=gens,
                init=init,
                x0=np.asarray(x0, dtype=float),
                polish=False,
                tol=0.0,
                atol=-math.inf,
                updating="deferred",
                workers=mapper,
                **_rng_kw(differential_evolution, np.random.default_rng(de_seq)),
            )
        except _Stopped as stop:
            raise stop.error from None
    history = np.array(mapper.f)
    evaluated = np.array(mapper.x)
    if history.size != budget:  # pragma: no cover - guarded by de_schedule and atol=-inf
        raise SlungloadError(f"optimiser ran {history.size} evaluations, expected {budget}")
    return history, evaluated, pop, gens


def tuning_start(
    scenario: Scenario,
    controller: str,
    span: float,
    duration: float | None,
) -> tuple[ParameterSpace, Scenario, Scenario]:
    """What a tuning of ``controller`` starts from (:func:`tune`, the fronts' tuning).

    Returns
    -------
    space : ParameterSpace
    start : Scenario
        ``scenario`` flown by ``controller`` (:func:`slungload.studies.arena.arena_scenario`),
        its tuner path made absolute so that a written file runs anywhere.
    evaluated : Scenario
        ``start`` with ``duration`` (s) when given: what every evaluation flies.

    Raises
    ------
    ConfigError
        An unknown controller, a span not > 1, a searched value starting at 0, a
        controller that cannot be built (MPC without its extra), a bad duration.
    """
    from slungload.studies.arena import arena_scenario

    space = parameter_space(controller, span)
    start = arena_scenario(scenario, controller)
    if start.controller.tuner != "paper":  # absolute, so the written file runs anywhere
        ctrl = start.controller.model_copy(update={"tuner": start.tuner_path()})
        start = start.model_copy(update={"controller": ctrl})
    space.check(start)
    from slungload.sim.build import scenario_controller

    scenario_controller(start)  # a controller that cannot be built (mpc without osqp) fails now
    evaluated = start
    if duration is not None:
        evaluated = revalidated(start, {"duration": duration}, "tune --duration")
    return space, start, evaluated


def tune(
    scenario: Scenario,
    controller: str = "pid",
    budget: int = DEFAULT_BUDGET,
    seed: int = 0,
    *,
    work: Work | None = None,
    duration: float | None = None,
    swing_weight: float = DEFAULT_SWING_WEIGHT,
    span: float = DEFAULT_SPAN,
    population: int | None = None,
    part: str | None = None,
) -> TuneResult:
    """Tune ``controller``'s gains on ``scenario`` by seeded differential evolution.

    Parameters
    ----------
    scenario : Scenario
        The starting point: its gains are the multipliers' reference values.
    controller : str
        An arena name (``"pid"``, ``"fuzzy-pid"``, ``"lqr"``, ``"adrc"``,
        ``"geometric"``, ``"mpc"``, ``"SHAPER+NAME"``), flown as
        :func:`slungload.studies.arena.arena_scenario` makes it; see the module
        docstring for what is searched.
    budget : int
        Simulations, exactly (see :func:`de_schedule`).
    seed : int
        Seeds the initial population and the optimiser.
    work : Work, optional
        The runner (default :func:`slungload.experiment.simulate`; it must pickle
        when ``workers > 1``), the processes evaluating a generation (default
        ``os.cpu_count()``) or the Dask cluster (``scheduler``: each member of a
        generation one task), progress lines after the initial population and after
        each generation (when no progress bar is shown, i.e. stderr is not a
        terminal), and the journal that keeps every evaluation and resumes an
        interrupted tuning bit for bit (see :func:`evolve`). The result does not
        depend on where it ran.
    duration : float, optional
        Simulated time of each tuning run, s (default the scenario's); the tuned
        scenario has this duration too (``compare --tuned`` flies what was tuned).
    swing_weight : float
        ``w`` of the cost, m/rad.
    span : float
        Multipliers lie in ``[1 / span, span]``.
    population : int, optional
        Force the population size (see :func:`de_schedule`).
    part : str, optional
        The journal's part (default ``controller``).

    Returns
    -------
    TuneResult
    """
    work = work or Work()
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed must be a whole number >= 0, got {seed!r}")
    if not (math.isfinite(swing_weight) and swing_weight >= 0):
        raise ConfigError(f"swing_weight must be finite and >= 0 (m/rad), got {swing_weight!r}")
    space, start, evaluated_scenario = tuning_start(scenario, controller, span, duration)
    objective = _Objective(evaluated_scenario, space, work.run(), float(swing_weight))
    history, evaluated, pop, gens = evolve(
        objective,
        space.bounds,
        np.zeros(len(space.parameters)),
        budget,
        seed,
        work=work,
        population=population,
        desc=f"tuning {controller}",
        part=controller if part is None else part,
    )
    best = int(np.argmin(history))
    x_best = evaluated[best]
    # the tuned scenario is the one evaluated (its --duration too): compare --tuned
    # then flies exactly what was tuned
    tuned = space.apply(evaluated_scenario, x_best)
    tuned = tuned.model_copy(
        update={
            "name": f"{start.name}-tuned-{controller}",
            "description": (
                f"{start.name} with {controller} gains tuned by slungload tune "
                f"(budget {budget}, seed {seed}, cost {history[best]:.6g} vs "
                f"{history[0]:.6g} at the start, {evaluated_scenario.duration:g} s runs)"
            ),
        }
    )
    return TuneResult(
        controller=controller,
        space=space,
        x=x_best,
        cost=float(history[best]),
        start_cost=float(history[0]),
        population=pop,
        generations=gens,
        history=history,
        evaluated=evaluated,
        scenario=tuned,
        seed=seed,
        budget=budget,
        duration=float(evaluated_scenario.duration),
        swing_weight=float(swing_weight),
        start_scenario=start,
    )


def tuned_filename(controller: str) -> str:
    """``tuned_pid.toml``, ``tuned_fuzzy_pid.toml``, ``tuned_lqr.toml``, ``tuned_zvd_pid.toml``."""
    from slungload.studies.arena import arena_tag

    return f"tuned_{arena_tag(controller)}.toml"


def write_tuning(
    results: Mapping[str, TuneResult], folder: str | Path, overwrite: bool = False
) -> Path:
    """Write the tuned scenarios, ``tuning.json`` (settings, gains, cost history) and a figure.

    Files: ``tuned_NAME.toml`` per controller (:func:`tuned_filename`; full scenario
    files: run them with ``slungload run``; ``slungload compare --tuned FOLDER``
    flies them),
    ``tuning.json``, ``tuning.png`` (best cost against simulations).
    """
    from slungload.plots import flight
    from slungload.studies import figures as studies

    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        for kind, res in results.items():
            text = saved_scenario_toml(res.scenario, tmp)[0]  # its tuner copied into inputs/
            write_text_atomic(tmp / tuned_filename(kind), text)
        data = {kind: res.to_dict() for kind, res in results.items()}
        write_text_atomic(tmp / "tuning.json", json.dumps(data, indent=2) + "\n")
        flight.save_figure(studies.tuning_history(results), tmp / "tuning.png")
    return folder
