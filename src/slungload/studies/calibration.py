"""Calibration: can any reasonable choice reproduce the paper's table.

The paper (Che et al., section 3) reports seven figures per controller (settling
times of x, y, z; swing "errors" and "response times" of alpha and beta) but not
the gains, the initial state or the definitions of its figures. This study
searches those open choices, within documented bounds, for the ones that bring
our figures closest to the paper's, separately for PID and for fuzzy PID, with
the tuner's optimiser (:func:`slungload.studies.tuning.evolve`) and the same
budget for both. See ``docs/calibration.md``.

What is searched
----------------
* The base gains of :func:`slungload.studies.tuning.parameter_space` (PID: 8;
  fuzzy PID: those 8 plus ``ke``, ``kec`` and the three output scales on the
  outer channels), as log10 multipliers of the scenario's values in
  ``[-log10(span), log10(span)]``, default ``span = 10`` (0.1x to 10x).
* The initial state (:data:`DEFAULT_INITIAL_BOUNDS`): the UAV's start
  ``x, y, z`` and the load's initial swing ``alpha, beta``, linearly.
* The metric definitions (:class:`DefinitionChoices`), exhaustively for every
  simulation, since they need no new run: the position "response time" as the
  2 % or 5 % settling time or the 0-90 % rise time; the swing "error" as the
  peak or the RMS over the run; the swing "response time" with a 2 % or 5 %
  band. One definition per group of figures (x, y and z share theirs).

The distance
------------
``D = sqrt(mean_i ln(ours_i / paper_i)^2)`` over the seven figures: the RMS of
the log-ratios, so a figure twice the paper's costs as much as one half of it,
and ``exp(D) - 1`` is a typical relative miss. Each ratio is clamped to
``[1 / RATIO_CLAMP, RATIO_CLAMP]`` so that a figure that is 0 (a response
already inside its band) or ``inf`` (never settles) counts as a large, finite
miss. A run that does not complete has ``D = ln(RATIO_CLAMP) * (2 - t_end /
duration)``, above every completed run; one that raises
:class:`~slungload.errors.SlungloadError` has ``2 ln(RATIO_CLAMP)``.

Plausibility
------------
``swing_peak_max`` (rad, off by default) bounds the largest ``|alpha|`` or ``|beta|``
over the flight (:func:`slungload.metrics.peak_abs`). A completed run above it is
infeasible and penalised, ``D = ln(RATIO_CLAMP) * (2 - bound / peak)``
(:func:`infeasible_distance`): above every feasible completed run, graded so that the
optimiser is led towards smaller swings, and within the range of the failed runs.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload import metrics as m
from slungload._io import atomic_folder, write_text_atomic
from slungload.conventions import SWING_CHANNELS
from slungload.errors import ConfigError, SlungloadError
from slungload.sim.scenario import ANGLE_STATES, InitialState, Scenario
from slungload.sim.scenario.io import saved_scenario_toml
from slungload.studies.common import rows_markdown
from slungload.studies.compare import LABELS, PAPER_FIGURES
from slungload.studies.tuning import ParameterSpace, evolve, parameter_space
from slungload.studies.work import Runner, Work

__all__ = [
    "DEFAULT_BUDGET",
    "DEFAULT_INITIAL_BOUNDS",
    "DEFAULT_SPAN",
    "FIGURES",
    "RATIO_CLAMP",
    "SWING_READINGS",
    "Calibration",
    "CalibrationBounds",
    "CalibrationResult",
    "CalibrationSpace",
    "DefinitionChoices",
    "Match",
    "calibrate",
    "calibration_space",
    "check_swing_peak_max",
    "distance",
    "figure_variants",
    "infeasible_distance",
    "load_bounds",
    "log_ratio",
    "match",
    "run_calibration",
    "swing_peak",
    "write_calibration",
]

DEFAULT_BUDGET: int = 1000
"""Simulations per controller when none is given."""

DEFAULT_SPAN: float = 10.0
"""Each gain multiplier lies in ``[1 / span, span]``."""

RATIO_CLAMP: float = 100.0
"""Each ratio ours / paper is clamped to ``[1 / RATIO_CLAMP, RATIO_CLAMP]``."""

DEFAULT_INITIAL_BOUNDS: dict[str, tuple[float, float]] = {
    "x": (0.0, 1.0),  # m: from the origin to the helix's start x_d(0) = 1
    "y": (-1.0, 1.0),  # m: y_d(0) = 0, up to one radius either side
    "z": (0.0, 3.0),  # m: from the ground to the helix's start z_d(0) = 3
    "alpha": (-math.radians(5.0), math.radians(5.0)),  # rad: a small initial swing
    "beta": (-math.radians(5.0), math.radians(5.0)),
}
"""Bounds of the searched initial state (SI: m and rad); the UAV starts at rest."""

POSITION_FIGURES = ("x settling time (s)", "y settling time (s)", "z settling time (s)")
SWING_ERROR_FIGURES = ("alpha swing error (deg)", "beta swing error (deg)")
SWING_RESPONSE_FIGURES = ("alpha response time (s)", "beta response time (s)")
FIGURES = POSITION_FIGURES + SWING_ERROR_FIGURES + SWING_RESPONSE_FIGURES
"""The paper's seven figures per controller (names of
:data:`slungload.studies.compare.PAPER_FIGURES`)."""

POSITION_RESPONSES: dict[str, tuple[float, bool]] = {
    "settling 2 %": (0.02, False),
    "settling 5 %": (0.05, False),
    "rise 0-90 %": (0.10, True),
}
"""Position response: ``(band_rel, first_entry)`` of :func:`slungload.metrics.settling_time`."""

SWING_ERRORS = ("peak", "rms")
"""Swing error: :func:`slungload.metrics.peak_abs` or :func:`slungload.metrics.rms` (whole run)."""

SWING_READINGS: dict[str, tuple[str, ...]] = {
    "rms": ("rms",),
    "peak": ("peak",),
    "either": SWING_ERRORS,
}
"""``--swing-reading``: the swing-error definitions each reading allows."""

SWING_RESPONSES: dict[str, float] = {"settling 2 %": 0.02, "settling 5 %": 0.05}
"""Swing response time: ``band_rel`` of :func:`slungload.metrics.swing_response_time`."""

GROUPS = ("position_response", "swing_error", "swing_response")
_GROUP_FIGURES = dict(
    zip(GROUPS, (POSITION_FIGURES, SWING_ERROR_FIGURES, SWING_RESPONSE_FIGURES), strict=True)
)


@dataclass(frozen=True)
class DefinitionChoices:
    """The metric definitions the calibration may pick from, per group of figures.

    Attributes
    ----------
    position_response : tuple of str
        Keys of :data:`POSITION_RESPONSES` (x, y, z settling times).
    swing_error : tuple of str
        Members of :data:`SWING_ERRORS` (alpha, beta swing errors).
    swing_response : tuple of str
        Keys of :data:`SWING_RESPONSES` (alpha, beta response times).
    """

    position_response: tuple[str, ...] = tuple(POSITION_RESPONSES)
    swing_error: tuple[str, ...] = SWING_ERRORS
    swing_response: tuple[str, ...] = tuple(SWING_RESPONSES)

    def __post_init__(self) -> None:
        allowed: dict[str, tuple[str, ...]] = {
            "position_response": tuple(POSITION_RESPONSES),
            "swing_error": SWING_ERRORS,
            "swing_response": tuple(SWING_RESPONSES),
        }
        for group in GROUPS:
            options = getattr(self, group)
            if not options:
                raise ConfigError(f"field 'definitions.{group}': give at least one definition")
            for o in options:
                if o not in allowed[group]:
                    raise ConfigError(
                        f"field 'definitions.{group}': unknown definition {o!r}; allowed: "
                        f"{', '.join(repr(a) for a in allowed[group])}"
                    )

    def options(self, group: str) -> tuple[str, ...]:
        """The allowed definitions of ``group``."""
        return tuple(getattr(self, group))


def figure_variants(
    result: Any, choices: DefinitionChoices | None = None
) -> dict[str, dict[str, dict[str, float]]]:
    """The paper's figures of one run under every allowed definition.

    Parameters
    ----------
    result : Result
        A completed run (``t`` and the columns ``x, y, z, x_ref, y_ref, z_ref,
        alpha, beta``).
    choices : DefinitionChoices, optional
        Which definitions (default: all).

    Returns
    -------
    dict
        ``{group: {definition: {figure: value}}}``, times in s, angles in deg.
    """
    choices = choices or DefinitionChoices()
    t = np.asarray(result.t, dtype=float)
    out: dict[str, dict[str, dict[str, float]]] = {g: {} for g in GROUPS}
    for name in choices.position_response:
        band_rel, first = POSITION_RESPONSES[name]
        out["position_response"][name] = {
            f: m.settling_time(t, result[f"{ax}_ref"] - result[ax], band_rel, first_entry=first)
            for ax, f in zip("xyz", POSITION_FIGURES, strict=True)
        }
    for name in choices.swing_error:
        fn = m.peak_abs if name == "peak" else m.rms
        out["swing_error"][name] = {
            f: math.degrees(fn(t, result[a]))
            for a, f in zip(SWING_CHANNELS, SWING_ERROR_FIGURES, strict=True)
        }
    for name in choices.swing_response:
        out["swing_response"][name] = {
            f: m.swing_response_time(t, result[a], band_rel=SWING_RESPONSES[name])
            for a, f in zip(SWING_CHANNELS, SWING_RESPONSE_FIGURES, strict=True)
        }
    return out


def log_ratio(ours: float, paper: float) -> float:
    """``ln(ours / paper)`` with the ratio clamped to ``[1/RATIO_CLAMP, RATIO_CLAMP]``.

    ``ours`` of 0 counts as ``paper / RATIO_CLAMP``; ``inf`` or NaN as ``RATIO_CLAMP * paper``.

    Examples
    --------
    >>> round(log_ratio(10.0, 5.0), 6)
    0.693147
    >>> log_ratio(math.inf, 5.0) == math.log(RATIO_CLAMP)
    True
    """
    if not paper > 0:
        raise ConfigError(f"paper figures must be > 0, got {paper!r}")
    limit = math.log(RATIO_CLAMP)
    if not math.isfinite(ours) or ours < 0:
        return limit
    if ours == 0:
        return -limit
    return min(max(math.log(ours / paper), -limit), limit)


def distance(ours: Mapping[str, float], paper: Mapping[str, float]) -> float:
    """``sqrt(mean ln(ours_i / paper_i)^2)`` over the figures of ``paper`` (:func:`log_ratio`)."""
    if not paper:
        raise ConfigError("the paper table has no figures")
    return math.sqrt(sum(log_ratio(ours[f], p) ** 2 for f, p in paper.items()) / len(paper))


@dataclass(frozen=True)
class Match:
    """How close one run comes to the paper, at its best metric definitions.

    Attributes
    ----------
    distance : float
        ``D`` (dimensionless); the failure value when the run did not complete.
    definition : dict
        ``{group: chosen definition}`` (empty for a failed run).
    figures : dict
        ``{figure: value}`` under ``definition`` (s, deg).
    variants : dict
        Every figure under every allowed definition (:func:`figure_variants`).
    status : str
        The run's exit status.
    swing_peak : float
        The largest ``|alpha|`` or ``|beta|`` over the flight, rad (NaN for a failed run).
    feasible : bool
        False when ``swing_peak`` exceeds the bound given to :func:`match`.
    """

    distance: float
    definition: dict[str, str]
    figures: dict[str, float]
    variants: dict[str, dict[str, dict[str, float]]]
    status: str
    swing_peak: float = math.nan
    feasible: bool = True


def _failure_distance(result: Any) -> float:
    duration = float(result.scenario.duration)
    t = np.asarray(result.t, dtype=float)
    flown = min(max(float(t[-1]) / duration, 0.0), 1.0) if t.size and duration > 0 else 0.0
    return math.log(RATIO_CLAMP) * (2.0 - flown)


def swing_peak(result: Any) -> float:
    """The largest ``|alpha|`` or ``|beta|`` of a run, rad (:func:`slungload.metrics.peak_abs`)."""
    t = np.asarray(result.t, dtype=float)
    return max(m.peak_abs(t, result[a]) for a in SWING_CHANNELS)


def check_swing_peak_max(bound: float | None) -> float | None:
    """``bound`` (rad) if it is None or a finite angle > 0; else :class:`ConfigError`."""
    if bound is None:
        return None
    ok = isinstance(bound, int | float) and not isinstance(bound, bool)
    if not (ok and 0 < bound < math.inf):
        shown = f"{bound!r} rad" if not ok else f"{bound!r} rad ({math.degrees(bound):g} deg)"
        raise ConfigError(f"swing_peak_max must be a finite angle > 0, got {shown}")
    return float(bound)


def infeasible_distance(peak: float, bound: float) -> float:
    """``ln(RATIO_CLAMP) * (2 - bound / peak)``: the distance of a run swinging past ``bound``.

    Above ``ln(RATIO_CLAMP)``, the largest distance of a completed run, for any
    ``peak > bound``, and rising with the peak towards ``2 ln(RATIO_CLAMP)`` (rad, or
    any one unit for both).

    Examples
    --------
    >>> infeasible_distance(2.0, 1.0) == 1.5 * math.log(RATIO_CLAMP)
    True
    """
    return math.log(RATIO_CLAMP) * (2.0 - bound / peak)


def match(
    result: Any,
    paper: Mapping[str, float],
    choices: DefinitionChoices | None = None,
    swing_peak_max: float | None = None,
) -> Match:
    """The distance of one run to ``paper`` at the definitions that minimise it.

    The squared distance is a sum over groups of figures, each depending on its
    own definition only, so the best definition of each group is found alone
    (the first listed wins a tie). A completed run whose :func:`swing_peak`
    exceeds ``swing_peak_max`` (rad) keeps its figures and definitions but has
    the distance :func:`infeasible_distance`.
    """
    status = getattr(result.status, "value", str(result.status))
    if not result.ok:
        return Match(_failure_distance(result), {}, {}, {}, status)
    peak = swing_peak(result)
    variants = figure_variants(result, choices)
    definition: dict[str, str] = {}
    figures: dict[str, float] = {}
    for group, by_def in variants.items():
        wanted = [f for f in _GROUP_FIGURES[group] if f in paper]

        def sq(name: str, wanted: list[str] = wanted, by_def: Any = by_def) -> float:
            return sum(log_ratio(by_def[name][f], paper[f]) ** 2 for f in wanted)

        best = min(by_def, key=sq)
        definition[group] = best
        figures.update(by_def[best])
    if swing_peak_max is not None and peak > swing_peak_max:
        d = infeasible_distance(peak, swing_peak_max)
        return Match(d, definition, figures, variants, status, peak, False)
    return Match(distance(figures, paper), definition, figures, variants, status, peak)


@dataclass(frozen=True)
class CalibrationSpace:
    """The searched vector: gain multipliers (log10) then initial-state values (SI).

    Attributes
    ----------
    gains : ParameterSpace
        The tuner's gain parameters and their log bounds.
    initial : tuple of (str, float, float)
        ``(state name, low, high)`` in m or rad, searched linearly.
    """

    gains: ParameterSpace
    initial: tuple[tuple[str, float, float], ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        """Component names, in vector order (``initial.<state>`` for the state)."""
        return self.gains.names + tuple(f"initial.{n}" for n, _, _ in self.initial)

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """Bounds of every component."""
        return self.gains.bounds + [(lo, hi) for _, lo, hi in self.initial]

    def start(self, scenario: Scenario) -> NDArray[np.float64]:
        """The scenario's own choice: multipliers 1, its initial state clipped into bounds."""
        init = [min(max(getattr(scenario.initial, n), lo), hi) for n, lo, hi in self.initial]
        return np.array([0.0] * len(self.gains.parameters) + init, dtype=float)

    def apply(self, scenario: Scenario, u: Sequence[float] | NDArray[np.float64]) -> Scenario:
        """``scenario`` with the gains scaled and the initial state set from ``u``."""
        ng = len(self.gains.parameters)
        if len(u) != ng + len(self.initial):
            raise ConfigError(f"expected {ng + len(self.initial)} parameters, got {len(u)}")
        out = self.gains.apply(scenario, list(u[:ng]))
        if self.initial:
            state = {n: float(v) for (n, _, _), v in zip(self.initial, u[ng:], strict=True)}
            out = out.model_copy(update={"initial": out.initial.model_copy(update=state)})
        return out

    def values(self, u: Sequence[float] | NDArray[np.float64]) -> dict[str, float]:
        """``{name: multiplier or initial value}`` of ``u`` (readable form)."""
        ng = len(self.gains.parameters)
        out = self.gains.multipliers(list(u[:ng]))
        out.update(
            {f"initial.{n}": float(v) for (n, _, _), v in zip(self.initial, u[ng:], strict=True)}
        )
        return out


def calibration_space(
    controller: str,
    span: float = DEFAULT_SPAN,
    initial: Mapping[str, tuple[float, float]] | None = None,
    gains: Sequence[str] | None = None,
) -> CalibrationSpace:
    """The searched choices of ``controller``.

    Parameters
    ----------
    controller : {"pid", "fuzzy-pid"}
    span : float
        Gain multipliers lie in ``[1 / span, span]``, > 1.
    initial : mapping, optional
        ``{state: (low, high)}`` in m or rad (default :data:`DEFAULT_INITIAL_BOUNDS`;
        ``{}`` keeps the scenario's initial state).
    gains : sequence of str, optional
        A subset of the tuner's parameter names (default: all of ``controller``'s).

    Raises
    ------
    ConfigError
        Unknown controller, gain or state name, a span <= 1, or bounds that are
        not finite with ``low <= high``.
    """
    full = parameter_space(controller, span)
    params = full.parameters
    if gains is not None:
        unknown = [g for g in gains if g not in full.names]
        if unknown:
            raise ConfigError(
                f"unknown gain parameter {unknown[0]!r} for {controller}; allowed: "
                f"{', '.join(full.names)}"
            )
        params = tuple(p for p in params if p.name in set(gains))
    bounds = DEFAULT_INITIAL_BOUNDS if initial is None else initial
    states = tuple(InitialState.model_fields)
    init: list[tuple[str, float, float]] = []
    for name, pair in bounds.items():
        if name not in states:
            raise ConfigError(
                f"field 'initial.{name}': unknown state; allowed: {', '.join(states)}"
            )
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ConfigError(
                f"field 'initial.{name}': bounds must be two numbers [low, high], got {pair!r}"
            ) from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ConfigError(
                f"field 'initial.{name}': bounds must be finite with low <= high, "
                f"got [{lo!r}, {hi!r}]"
            )
        if name in ("alpha", "beta", "phi", "theta") and max(abs(lo), abs(hi)) >= math.pi / 2:
            raise ConfigError(
                f"field 'initial.{name}': bounds must lie inside (-90, 90) deg, got "
                f"[{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg"
            )
        init.append((name, lo, hi))
    return CalibrationSpace(ParameterSpace(controller, params, full.span), tuple(init))


@dataclass(frozen=True)
class CalibrationBounds:
    """What the calibration may choose, and within which bounds (defaults: the documented ones).

    Attributes
    ----------
    span : float
        Gain multipliers lie in ``[1 / span, span]``.
    initial : dict
        ``{state: (low, high)}``, m or rad.
    gains : tuple of str or None
        A subset of the tuner's parameter names (None: all of each controller's).
    choices : DefinitionChoices
        The allowed metric definitions.
    swing_peak_max : float or None
        The bound on the largest swing over the flight, rad (None: no bound).
    """

    span: float = DEFAULT_SPAN
    initial: dict[str, tuple[float, float]] = field(
        default_factory=lambda: dict(DEFAULT_INITIAL_BOUNDS)
    )
    gains: tuple[str, ...] | None = None
    choices: DefinitionChoices = field(default_factory=DefinitionChoices)
    swing_peak_max: float | None = None

    def __post_init__(self) -> None:
        check_swing_peak_max(self.swing_peak_max)

    def but(
        self, swing_reading: str | None = None, swing_peak_max: float | None = None
    ) -> CalibrationBounds:
        """These bounds with the swing error read as ``swing_reading`` and the swing bounded.

        Parameters
        ----------
        swing_reading : {"rms", "peak", "either"}, optional
            Replaces ``choices.swing_error`` (:data:`SWING_READINGS`); None keeps it.
        swing_peak_max : float, optional
            Replaces :attr:`swing_peak_max`, rad; None keeps it.

        Raises
        ------
        ConfigError
            An unknown reading or a bound that is not a finite angle > 0.
        """
        choices = self.choices
        if swing_reading is not None:
            if swing_reading not in SWING_READINGS:
                raise ConfigError(
                    f"unknown swing reading {swing_reading!r}; allowed: {', '.join(SWING_READINGS)}"
                )
            choices = replace(choices, swing_error=SWING_READINGS[swing_reading])
        bound = self.swing_peak_max if swing_peak_max is None else swing_peak_max
        return replace(self, choices=choices, swing_peak_max=check_swing_peak_max(bound))

    def space(self, controller: str) -> CalibrationSpace:
        """The searched vector of ``controller`` (gains of other controllers are skipped)."""
        gains = self.gains
        if gains is not None:
            known = parameter_space(controller, self.span).names
            gains = tuple(g for g in gains if g in known)
        return calibration_space(controller, self.span, self.initial, gains)


_BOUNDS_KEYS = ("span", "gains", "initial", "definitions")


def load_bounds(path: str | Path) -> CalibrationBounds:
    """Read a bounds file (TOML; see ``docs/calibration.md``).

    Keys (all optional): ``span`` (> 1); ``gains`` (a list of the tuner's parameter
    names); ``[initial]`` with ``state = [low, high]`` in m or rad, or
    ``state_deg = [low, high]`` for an angle; ``[definitions]`` with
    ``position_response``, ``swing_error``, ``swing_response`` lists. Missing
    tables keep their defaults (a given ``[initial]`` replaces the default bounds).

    Raises
    ------
    ConfigError
        Unreadable or malformed file, an unknown key or a bad value; the message
        names the file, the field and what is allowed.
    """
    import tomllib

    src = str(path)
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{src}: no such bounds file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{src}: cannot read bounds file: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{src}: malformed TOML: {exc}") from None
    for k in data:
        if k not in _BOUNDS_KEYS:
            raise ConfigError(f"{src}: unknown field {k!r}; allowed: {', '.join(_BOUNDS_KEYS)}")
    kw: dict[str, Any] = {}
    try:
        if "span" in data:
            span = data["span"]
            ok = isinstance(span, int | float) and not isinstance(span, bool)
            if not (ok and math.isfinite(span) and span > 1):
                raise ConfigError(f"field 'span': must be a finite number > 1, got {span!r}")
            kw["span"] = float(span)
        if "gains" in data:
            gains = data["gains"]
            if not isinstance(gains, list) or not all(isinstance(g, str) for g in gains):
                raise ConfigError(f"field 'gains': must be a list of names, got {gains!r}")
            names = set(parameter_space("fuzzy-pid").names)
            for g in gains:
                if g not in names:
                    raise ConfigError(
                        f"field 'gains': unknown parameter {g!r}; allowed: "
                        f"{', '.join(parameter_space('fuzzy-pid').names)}"
                    )
            kw["gains"] = tuple(gains)
        if "initial" in data:
            table = data["initial"]
            if not isinstance(table, dict):
                raise ConfigError("field 'initial': must be a table of state = [low, high]")
            initial: dict[str, tuple[float, float]] = {}
            for key, pair in table.items():
                deg = key.endswith("_deg")
                name = key.removesuffix("_deg")
                if deg and name not in ANGLE_STATES:
                    raise ConfigError(
                        f"field 'initial.{key}': _deg is for angles ({', '.join(ANGLE_STATES)})"
                    )
                ok = (
                    isinstance(pair, list)
                    and len(pair) == 2
                    and all(isinstance(v, int | float) and not isinstance(v, bool) for v in pair)
                )
                if not ok:
                    raise ConfigError(
                        f"field 'initial.{key}': must be two numbers [low, high], got {pair!r}"
                    )
                lo, hi = (math.radians(v) if deg else float(v) for v in pair)
                initial[name] = (lo, hi)
            kw["initial"] = initial
        if "definitions" in data:
            table = data["definitions"]
            if not isinstance(table, dict):
                raise ConfigError("field 'definitions': must be a table of lists")
            for key, options in table.items():
                if key not in GROUPS:
                    raise ConfigError(
                        f"field 'definitions.{key}': unknown group; allowed: {', '.join(GROUPS)}"
                    )
                if not isinstance(options, list) or not all(isinstance(o, str) for o in options):
                    raise ConfigError(
                        f"field 'definitions.{key}': must be a list of names, got {options!r}"
                    )
            kw["choices"] = DefinitionChoices(**{k: tuple(v) for k, v in table.items()})
        bounds = CalibrationBounds(**kw)
        for kind in ("pid", "fuzzy-pid"):  # validates span, states and their bounds
            bounds.space(kind)
    except ConfigError as exc:
        raise ConfigError(f"{src}: {exc}") from None
    return bounds


@dataclass(frozen=True)
class _Distance:
    """The distance of one parameter vector (top-level and picklable, for process pools)."""

    scenario: Scenario
    space: CalibrationSpace
    runner: Runner
    paper: tuple[tuple[str, float], ...]
    choices: DefinitionChoices
    swing_peak_max: float | None = None

    def __call__(self, u: NDArray[np.float64]) -> float:
        try:
            result = self.runner(self.space.apply(self.scenario, u))
        except SlungloadError:
            return 2.0 * math.log(RATIO_CLAMP)
        return match(result, dict(self.paper), self.choices, self.swing_peak_max).distance


@dataclass(frozen=True)
class CalibrationResult:
    """The outcome of :func:`calibrate` for one controller.

    Attributes
    ----------
    controller : str
    space : CalibrationSpace
    x : ndarray, shape (n,)
        The best vector (log10 gain multipliers, then initial values in m or rad).
    best : Match
        The best run: distance, chosen definitions, figures.
    start : Match
        The scenario's own choices (the first simulation).
    paper : dict
        The target figures (s, deg).
    history : ndarray, shape (budget,)
        ``D`` of every simulation, in evaluation order.
    evaluated : ndarray, shape (budget, n)
    population, generations, seed, budget : int
    scenario : Scenario
        The calibrated scenario (best gains and initial state).
    choices : DefinitionChoices
    swing_peak_max : float or None
        The bound on the largest swing, rad (None: none).
    """

    controller: str
    space: CalibrationSpace
    x: NDArray[np.float64]
    best: Match
    start: Match
    paper: dict[str, float]
    history: NDArray[np.float64]
    evaluated: NDArray[np.float64]
    population: int
    generations: int
    seed: int
    budget: int
    scenario: Scenario
    choices: DefinitionChoices = field(default_factory=DefinitionChoices)
    swing_peak_max: float | None = None

    @property
    def distance(self) -> float:
        """``D`` of the best run."""
        return self.best.distance

    @property
    def best_per_generation(self) -> NDArray[np.float64]:
        """Best ``D`` so far after the initial population and after each generation."""
        return np.minimum.accumulate(self.history)[self.population - 1 :: self.population]

    def rows(self) -> list[dict[str, Any]]:
        """Per figure: ``paper``, ``calibrated``, ``residual`` and ``log_ratio``.

        ``residual = calibrated / paper - 1``; values in s or deg.
        """
        out = []
        for f, p in self.paper.items():
            v = self.best.figures.get(f, math.nan)
            out.append({"controller": self.controller, "figure": f, "paper": p,
                        "calibrated": v, "residual": v / p - 1.0,
                        "log_ratio": log_ratio(v, p)})  # fmt: skip
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary with the convergence history."""
        return {
            "controller": self.controller,
            "budget": self.budget,
            "population": self.population,
            "generations": self.generations,
            "seed": self.seed,
            "optimiser": "slungload.studies.tuning.evolve (differential evolution, best1bin, "
            "mutation=(0.5, 1), recombination=0.7, polish=False, updating='deferred', "
            "tol=0, atol=-inf, seeded Latin hypercube with x0 = the scenario's choices)",
            "distance": "sqrt(mean_i ln(ours_i / paper_i)^2), ratios clamped to "
            f"[1/{RATIO_CLAMP:g}, {RATIO_CLAMP:g}]; failed run ln({RATIO_CLAMP:g}) * "
            "(2 - t_end / duration)",
            "span": self.space.gains.span,
            "parameters": list(self.space.names),
            "bounds": [list(b) for b in self.space.bounds],
            "initial_units": {
                n: "rad" if n in ANGLE_STATES else "m" for n, _, _ in self.space.initial
            },
            "definition_choices": {g: list(self.choices.options(g)) for g in GROUPS},
            "swing_peak_max_deg": _deg_or_none(self.swing_peak_max),
            "best_swing_peak_deg": _deg_or_none(self.best.swing_peak),
            "best_feasible": self.best.feasible,
            "start_distance": self.start.distance,
            "best_distance": self.best.distance,
            "x": [float(v) for v in self.x],
            "values": self.space.values(self.x),
            "definition": self.best.definition,
            "figures": self.best.figures,
            "paper": self.paper,
            "table": self.rows(),
            "start": {"definition": self.start.definition, "figures": self.start.figures},
            "best_per_generation": [float(v) for v in self.best_per_generation],
            "history": [float(v) for v in self.history],
        }


def _deg_or_none(angle: float | None) -> float | None:
    return None if angle is None or not math.isfinite(angle) else math.degrees(angle)


def _check_paper(paper: Mapping[str, float]) -> dict[str, float]:
    out: dict[str, float] = {}
    for f, v in paper.items():
        if f not in FIGURES:
            raise ConfigError(f"paper figure {f!r} unknown; allowed: {', '.join(FIGURES)}")
        if isinstance(v, bool) or not isinstance(v, int | float) or not (0 < v < math.inf):
            raise ConfigError(f"paper figure {f!r} must be a finite number > 0, got {v!r}")
        out[f] = float(v)
    if not out:
        raise ConfigError("the paper table has no figures")
    return out


def calibrate(
    scenario: Scenario,
    controller: str = "pid",
    budget: int = DEFAULT_BUDGET,
    seed: int = 0,
    *,
    work: Work | None = None,
    paper: Mapping[str, float] | None = None,
    space: CalibrationSpace | None = None,
    choices: DefinitionChoices | None = None,
    population: int | None = None,
    swing_peak_max: float | None = None,
) -> CalibrationResult:
    """Search the open choices that bring ``controller``'s figures closest to ``paper``.

    Parameters
    ----------
    scenario : Scenario
        The starting point (its gains are the multipliers' reference values).
    controller : {"pid", "fuzzy-pid"}
        Put on every channel.
    budget : int
        Simulations, exactly (see :func:`slungload.studies.tuning.de_schedule`).
    seed : int
        Seeds the optimiser; the same seed gives the same result wherever it runs.
    work : Work, optional
        The runner (default :func:`slungload.experiment.simulate`), processes
        (default ``os.cpu_count()``) or Dask scheduler, a line of progress after each
        generation, and the journal that keeps every evaluation (part
        ``controller``) and resumes an interrupted calibration bit for bit (see
        :func:`slungload.studies.tuning.evolve`).
    paper : mapping, optional
        Target ``{figure: value}`` (s, deg; names of :data:`FIGURES`). Default the
        paper's, :data:`slungload.studies.compare.PAPER_FIGURES` ``[controller]``.
    space : CalibrationSpace, optional
        Default :func:`calibration_space` ``(controller)``.
    choices : DefinitionChoices, optional
        Allowed metric definitions (default: all).
    population : int, optional
        Force the population size.
    swing_peak_max : float, optional
        Bound on the largest ``|alpha|`` or ``|beta|`` over the flight, rad; a
        run above it is penalised (:func:`infeasible_distance`). Default: no bound.

    Returns
    -------
    CalibrationResult
        Two more simulations than ``budget`` are run: the best and the starting
        vectors again, to read their figures and definitions (the same runs, so
        the same ``D``).
    """
    work = work or Work()
    runner = work.run()
    target = _check_paper(PAPER_FIGURES.get(controller, {}) if paper is None else paper)
    space = space or calibration_space(controller)
    if space.gains.controller != controller:
        raise ConfigError(
            f"the calibration space is for {space.gains.controller}, not {controller}"
        )
    choices = choices or DefinitionChoices()
    bound = check_swing_peak_max(swing_peak_max)
    start = scenario.with_controller(controller)
    space.gains.check(start)
    objective = _Distance(start, space, runner, tuple(target.items()), choices, bound)
    history, evaluated, pop, gens = evolve(
        objective,
        space.bounds,
        space.start(start),
        budget,
        seed,
        work=work,
        population=population,
        label="D",
        desc=f"calibrating {controller}",
        part=controller,
    )
    i_best = int(np.argmin(history))
    x_best = evaluated[i_best]
    calibrated = space.apply(start, x_best)
    best = match(runner(calibrated), target, choices, bound)
    start_match = match(runner(space.apply(start, evaluated[0])), target, choices, bound)
    definition = ", ".join(f"{g.replace('_', ' ')} {d}" for g, d in best.definition.items())
    plausible = (
        ""
        if bound is None
        else f", largest swing {math.degrees(best.swing_peak):.3g} deg (bound "
        f"{math.degrees(bound):.3g} deg{'' if best.feasible else ', exceeded'})"
    )
    calibrated = calibrated.model_copy(
        update={
            "name": f"{scenario.name}-calibrated-{controller}",
            "description": (
                f"{scenario.name} with {controller} gains and initial state calibrated to the "
                f"paper's table by slungload calibrate (budget {budget}, seed {seed}): "
                f"D = {best.distance:.4g} vs {start_match.distance:.4g} at the start, with "
                f"the figures read as: {definition or 'none (the run failed)'}{plausible}"
            ),
        }
    )
    return CalibrationResult(
        controller=controller,
        space=space,
        x=x_best,
        best=best,
        start=start_match,
        paper=target,
        history=history,
        evaluated=evaluated,
        population=pop,
        generations=gens,
        seed=seed,
        budget=budget,
        scenario=calibrated,
        choices=choices,
        swing_peak_max=bound,
    )


@dataclass(frozen=True)
class Calibration:
    """Both controllers calibrated, and the paper's ordering checked at their choices.

    Attributes
    ----------
    results : dict
        ``{controller: CalibrationResult}``.
    paired : Match or None
        Fuzzy PID flown on PID's calibrated scenario (its gains as K0, its initial
        state), read with PID's definitions: the paper's own set-up of one base
        for both. None unless both controllers were calibrated.
    """

    results: dict[str, CalibrationResult]
    paired: Match | None = None

    def ordering(self) -> list[dict[str, Any]]:
        """Per figure and definition set: PID, fuzzy PID and whether fuzzy PID is lower.

        The paper has fuzzy PID lower on all seven figures. Each controller's
        calibrated run is read with PID's chosen definitions and with fuzzy PID's
        (the figures under a definition come from :attr:`Match.variants`).
        """
        if not {"pid", "fuzzy-pid"} <= set(self.results):
            return []
        pid, fuzzy = self.results["pid"].best, self.results["fuzzy-pid"].best
        rows: list[dict[str, Any]] = []
        for source, res in (("pid", pid), ("fuzzy-pid", fuzzy)):
            if not res.definition or not pid.variants or not fuzzy.variants:
                continue
            for group, name in res.definition.items():
                for f in _GROUP_FIGURES[group]:
                    p = pid.variants[group][name][f]
                    z = fuzzy.variants[group][name][f]
                    rows.append({"definitions of": LABELS[source], "figure": f,
                                 "definition": name, "PID": p, "fuzzy PID": z,
                                 "fuzzy PID lower": bool(z < p)})  # fmt: skip
        if self.paired is not None and pid.definition and self.paired.variants:
            for group, name in pid.definition.items():
                for f in _GROUP_FIGURES[group]:
                    p = pid.variants[group][name][f]
                    z = self.paired.variants[group][name][f]
                    rows.append({"definitions of": "PID, fuzzy PID on PID's base",
                                 "figure": f, "definition": name, "PID": p,
                                 "fuzzy PID": z, "fuzzy PID lower": bool(z < p)})  # fmt: skip
        return rows

    def table_markdown(self) -> str:
        """Per controller and figure: paper, calibrated, relative residual."""
        rows = []
        for res in self.results.values():
            for r in res.rows():
                rows.append({"controller": LABELS[res.controller], "figure": r["figure"],
                             "paper": r["paper"], "calibrated": r["calibrated"],
                             "residual": f"{r['residual']:+.0%}"
                             if math.isfinite(r["residual"]) else "never"})  # fmt: skip
        return rows_markdown(rows, ("controller", "figure", "paper", "calibrated", "residual"))

    def summary_markdown(self) -> str:
        """Distances, chosen definitions and values of every controller."""
        lines = []
        for res in self.results.values():
            d = ", ".join(f"{g.replace('_', ' ')}: {n}" for g, n in res.best.definition.items())
            peak = _deg_or_none(res.best.swing_peak)
            swing = "" if peak is None else f"; largest swing {peak:.3g} deg"
            if res.swing_peak_max is not None:
                swing += (
                    f" (bound {math.degrees(res.swing_peak_max):.3g} deg"
                    f"{'' if res.best.feasible else ', exceeded: no feasible run found'})"
                )
            lines.append(
                f"- {LABELS[res.controller]}: D = {res.distance:.3f} "
                f"(start {res.start.distance:.3f}; "
                f"typical miss exp(D) - 1 = {math.expm1(res.distance):.0%}), "
                f"{res.budget} simulations, seed {res.seed}; definitions: {d or '-'}{swing}"
            )
            vals = res.space.values(res.x)
            lines.append("  - " + ", ".join(f"{k} {_value(k, v)}" for k, v in vals.items()))
        return "\n".join(lines)

    def ordering_markdown(self) -> str:
        """The ordering rows as Markdown."""
        rows = self.ordering()
        if not rows:
            return ""
        return rows_markdown(
            rows, ("definitions of", "figure", "definition", "PID", "fuzzy PID", "fuzzy PID lower")
        )


def _value(name: str, v: float) -> str:
    if name.startswith("initial."):
        state = name.removeprefix("initial.")
        return f"= {math.degrees(v):.3g} deg" if state in ANGLE_STATES else f"= {v:.3g} m"
    return f"x {v:.3g}"


def _labelled(say: Callable[[str], object], label: str, msg: str) -> None:
    say(f"{label}: {msg}")


def run_calibration(
    scenario: Scenario,
    controllers: Sequence[str] = ("pid", "fuzzy-pid"),
    budget: int = DEFAULT_BUDGET,
    seed: int = 0,
    *,
    work: Work | None = None,
    bounds: CalibrationBounds | None = None,
    population: int | None = None,
) -> Calibration:
    """Calibrate each of ``controllers`` with the same optimiser, budget and seed.

    With both controllers, one more run: fuzzy PID on PID's calibrated scenario
    (:attr:`Calibration.paired`). ``bounds`` defaults to :class:`CalibrationBounds`
    ``()``; the other parameters are those of :func:`calibrate` (one ``work.journal``
    for all the controllers, a part each; each controller's progress lines begin with
    its name).
    """
    bounds = bounds or CalibrationBounds()
    choices = bounds.choices
    work = work or Work()
    runner = work.run()
    say = work.say
    results: dict[str, CalibrationResult] = {}
    for kind in controllers:
        space = bounds.space(kind)
        say(f"calibrating {LABELS.get(kind, kind)}: {budget} simulations ...")
        labelled = functools.partial(_labelled, say, LABELS.get(kind, kind))
        results[kind] = calibrate(
            scenario, kind, budget, seed, space=space, choices=choices, population=population,
            work=work.but(runner=runner, progress=labelled),
            swing_peak_max=bounds.swing_peak_max,
        )  # fmt: skip
    paired = None
    if {"pid", "fuzzy-pid"} <= set(results):
        base = results["pid"].scenario.with_controller("fuzzy-pid")
        paired = match(runner(base), results["pid"].paper, choices, bounds.swing_peak_max)
    return Calibration(results, paired)


def calibrated_filename(controller: str) -> str:
    """``calibrated_pid.toml`` or ``calibrated_fuzzy_pid.toml``."""
    return f"calibrated_{controller.replace('-', '_')}.toml"


def write_calibration(
    calibration: Calibration, folder: str | Path, overwrite: bool = False
) -> Path:
    """Write the calibrated scenarios, the tables and the convergence history, atomically.

    Files: ``calibrated_pid.toml`` / ``calibrated_fuzzy_pid.toml`` (complete
    scenarios), ``calibration.md`` (summary, table paper / calibrated / residual,
    ordering), ``calibration.csv`` (the table), ``calibration.json`` (settings,
    bounds, best vector, definitions, figures, ``D`` of every simulation and the
    best per generation), ``calibration.png`` (best ``D`` against simulations).
    """
    from slungload.experiment import json_text
    from slungload.plots import flight, studies
    from slungload.studies.common import rows_csv

    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        for kind, res in calibration.results.items():
            text = saved_scenario_toml(res.scenario, tmp)[0]  # its tuner copied into inputs/
            write_text_atomic(tmp / calibrated_filename(kind), text)
        data: dict[str, Any] = {k: r.to_dict() for k, r in calibration.results.items()}
        data["ordering"] = calibration.ordering()
        if calibration.paired is not None:
            data["paired"] = {
                "distance": calibration.paired.distance,
                "figures_at_pid_definitions": calibration.paired.figures,
            }
        write_text_atomic(tmp / "calibration.json", json_text(data))
        rows = [r for res in calibration.results.values() for r in res.rows()]
        write_text_atomic(tmp / "calibration.csv", rows_csv(rows))
        md = ["# Calibration against the paper's table", "", calibration.summary_markdown(),
              "", calibration.table_markdown()]  # fmt: skip
        order = calibration.ordering_markdown()
        if order:
            md += ["", "The paper's ordering (fuzzy PID lower on every figure):", "", order]
        write_text_atomic(tmp / "calibration.md", "\n".join(md) + "\n")
        fig = studies.tuning_history(calibration.results)
        ax = fig.axes[0]
        ax.set_ylabel("distance D (RMS log-ratio to the paper)")
        if ax.get_title():  # not with --no-title
            ax.set_title("Calibration: same optimiser and budget")
        flight.save_figure(fig, tmp / "calibration.png")
    return folder
