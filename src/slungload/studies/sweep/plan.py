"""The plan of a sweep: the exact scenario, parameter values and seed of every run.

``SweepPlan.row(i)`` is a pure function of the plan and ``i``; see
:mod:`slungload.studies.sweep` for the determinism this gives.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from slungload.control.trust import check_allowed
from slungload.errors import ConfigError, SlungloadError, shown
from slungload.sim.scenario import Scenario, load_scenario, scenario_from_dict
from slungload.studies.sweep.spec import Parameter, SweepSpec

Runner = Callable[[Scenario], Any]
"""``runner(scenario) -> result`` with ``status``, ``reason``, ``metrics``, ``t`` (and
``data``, ``labels`` when traces are recorded); default :func:`simulate_for_sweep`."""


def _set_field(data: dict[str, Any], path: str, value: Any) -> None:
    """Set the dotted ``path`` of nested scenario ``data`` (in place) to ``value``."""
    parts = path.split(".")
    index: int | None = None
    if len(parts) >= 2 and parts[-1].isdigit():
        index = int(parts[-1])
        parts = parts[:-1]
    node = data
    for p in parts[:-1]:
        child = node.get(p)
        if child is None:
            child = {}
        elif not isinstance(child, Mapping):
            raise ConfigError(f"'{p}' is a value, not a table")
        node[p] = child = dict(child)
        node = child
    key = parts[-1]
    if index is not None:
        current = node.get(key)
        if not isinstance(current, list | tuple):
            raise ConfigError(f"'{'.'.join(parts)}' is not a vector; drop the index .{index}")
        if index >= len(current):
            raise ConfigError(
                f"index {index} is out of range for '{'.'.join(parts)}' (length {len(current)})"
            )
        vec = list(current)
        vec[index] = value
        node[key] = vec
        return
    if key == "kind" and parts[:-1] == ["trajectory"] and node.get("kind") != value:
        node.clear()  # the fields of one trajectory kind mean nothing to another
    if key.endswith("_deg"):
        node.pop(key[:-4], None)
    else:
        node.pop(f"{key}_deg", None)
    node[key] = value


def _resolved_value(data: Mapping[str, Any], path: str) -> Any:
    """The value at ``path`` in resolved scenario data, or None if absent."""
    node: Any = data
    for p in path.split("."):
        if isinstance(node, Mapping):
            node = node.get(p)
        elif isinstance(node, list | tuple) and p.isdigit() and int(p) < len(node):
            node = node[int(p)]
        else:
            return None
    return node


@lru_cache(maxsize=1)
def metric_names() -> tuple[str, ...]:
    """Names of the flattened metrics of a run (the metric columns), in their order."""
    from slungload import metrics as m
    from slungload.experiment import flat_metrics

    t = np.arange(0.0, 2.0 * m.DEFAULT_WINDOW + 0.005, 0.01)
    z = np.zeros((t.size, 3))
    names = flat_metrics(m.all_metrics(t, z, z + 1.0, z[:, :2], np.ones((t.size, 4)), 1.0))
    return tuple(names)


def simulate_for_sweep(scenario: Scenario) -> Any:
    """One run, as :func:`slungload.simulate` does it, that keeps its exit status.

    If the metrics cannot be computed (e.g. a run that stopped before the metrics'
    window), the run keeps its status and the reason says why it has no metrics.
    """
    from slungload.experiment import Result, compute_metrics, run_record

    record = run_record(scenario)
    reason = record.reason
    try:
        metrics = compute_metrics(record, scenario)
    except SlungloadError as exc:
        metrics = {}
        reason = f"{reason}; no metrics: {exc}" if reason else f"no metrics: {exc}"
    return Result(
        t=record.t,
        data=record.data,
        labels=record.labels,
        status=record.status,
        reason=reason,
        slack_intervals=record.slack_intervals,
        metrics=metrics,
        scenario=scenario,
    )


@dataclass(frozen=True)
class RunOutput:
    """What one chunk task returns: the rows and, when recorded, the traces by run index."""

    rows: list[dict[str, Any]]
    traces: dict[int, tuple[np.ndarray, np.ndarray, tuple[str, ...]]] = field(default_factory=dict)


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep, ready to run: the resolved base scenario and the parameters.

    Picklable and small; every chunk task gets a copy. ``row(i)`` is a pure
    function of the plan and ``i``.
    """

    spec: SweepSpec
    base_data: dict[str, Any]
    base_dir: str | None
    base_seed: int
    runner: Runner | None = None

    @classmethod
    def from_spec(cls, spec: SweepSpec, runner: Runner | None = None) -> SweepPlan:
        """Load the base scenario, apply ``controller`` and ``overrides``, check every field."""
        src = spec.source
        overrides = dict(spec.overrides)
        controller = spec.controller
        ctrl = overrides.get("controller")
        if isinstance(ctrl, Mapping) and "kind" in ctrl:
            # load_scenario's deep merge would replace the whole [controller] table (gains
            # and all) when its kind changes; a kind in the overrides means `controller`
            if controller is not None and controller != ctrl["kind"]:
                raise ConfigError(
                    f"{src}: controller = {controller!r} and overrides.controller.kind = "
                    f"{ctrl['kind']!r} disagree"
                )
            controller = ctrl["kind"]
            overrides["controller"] = {k: v for k, v in ctrl.items() if k != "kind"}
        try:
            base = load_scenario(
                spec.base_path(), controller=controller, overrides=overrides or None
            )
        except ConfigError as exc:
            raise ConfigError(f"{src}: base scenario (with [overrides]): {exc}") from None
        if base.controller.class_path is not None:  # a class of the user's: its code runs
            try:
                check_allowed(base.controller.class_path)
            except ConfigError as exc:
                raise ConfigError(f"{src}: base scenario: {exc}") from None
        plan = cls(spec, base.to_dict(), base.base_dir, base.seed, runner)
        plan._check_fields()
        return plan

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return self.spec.n_runs

    def _check_fields(self) -> None:
        """Validate every parameter's values and the first run's scenario.

        Each value (grid values; low, high and choices of a random sample) is applied
        alone to the base scenario, before anything runs.
        """
        src = self.spec.source
        for k, p in enumerate(self.spec.parameter):
            if p.values is not None:
                candidates = p.values
            elif self.spec.mode == "grid":
                candidates = self.grid_values(p)
            else:
                assert p.low is not None and p.high is not None
                if self.is_integer_field(p) and math.ceil(p.low) > math.floor(p.high):
                    raise ConfigError(
                        f"{src}: parameter[{k}] {p.field}: an integer field needs a whole "
                        f"number between low ({p.low}) and high ({p.high})"
                    )
                candidates = self._bounds(p)
            for v in candidates:
                where = f"{src}: parameter[{k}] {p.field} = {shown(v)}"
                try:
                    self._scenario({p.field: v}, None, where)
                except ConfigError as exc:
                    msg = str(exc)
                    raise ConfigError(msg if msg.startswith(where) else f"{where}: {msg}") from None
        if self.n_runs > 0:
            values, seed = self.values(0)
            self._scenario(values, seed, f"{src}: run 0")

    def is_integer_field(self, p: Parameter) -> bool:
        """True if ``p`` sets a whole-number field (``seed``, or an integer in the base)."""
        v = _resolved_value(self.base_data, p.field)
        return p.field == "seed" or (isinstance(v, int) and not isinstance(v, bool))

    def _bounds(self, p: Parameter) -> list[Any]:
        """The smallest and largest value a random draw of ``p`` can take."""
        assert p.low is not None and p.high is not None
        if self.is_integer_field(p):
            return [math.ceil(p.low), math.floor(p.high)]
        return [float(p.low), float(p.high)]

    def _draw_range(self, p: Parameter, rng: np.random.Generator) -> Any:
        assert p.low is not None and p.high is not None
        integer = self.is_integer_field(p)
        if integer:
            return int(rng.integers(math.ceil(p.low), math.floor(p.high), endpoint=True))
        if p.distribution == "loguniform":
            return float(math.exp(rng.uniform(math.log(p.low), math.log(p.high))))
        return float(rng.uniform(p.low, p.high))

    def grid_values(self, p: Parameter) -> list[Any]:
        """The grid values of ``p`` (whole numbers for an integer field such as ``seed``)."""
        values = p.grid_values()
        if p.values is None and self.is_integer_field(p):
            return [round(v) for v in values]
        return values

    def values(self, i: int) -> tuple[dict[str, Any], int]:
        """Run ``i``'s parameter values ``{field: value}`` and its scenario seed."""
        if not 0 <= i < self.n_runs:
            raise IndexError(f"run {i} is outside the sweep (0..{self.n_runs - 1})")
        ss = np.random.SeedSequence(self.spec.seed, spawn_key=(i,))
        param_ss, seed_ss = ss.spawn(2)
        values: dict[str, Any] = {}
        if self.spec.mode == "grid":
            rest = i
            grids = [self.grid_values(p) for p in self.spec.parameter]
            for p, g in zip(reversed(self.spec.parameter), reversed(grids), strict=True):
                rest, j = divmod(rest, len(g))
                values[p.field] = g[j]
            values = {p.field: values[p.field] for p in self.spec.parameter}
        else:
            rng = np.random.default_rng(param_ss)
            for p in self.spec.parameter:
                if p.values is not None:
                    values[p.field] = p.values[int(rng.integers(len(p.values)))]
                else:
                    values[p.field] = self._draw_range(p, rng)
        if "seed" in values:
            seed = int(values["seed"])
        elif self.spec.seeds == "per-run":
            seed = int(seed_ss.generate_state(1, np.uint32)[0])
        else:
            seed = self.base_seed
        return values, seed

    def _scenario(self, values: Mapping[str, Any], seed: int | None, source: str) -> Scenario:
        data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.base_data.items()}
        for path, v in values.items():
            try:
                _set_field(data, path, v)
            except ConfigError as exc:
                raise ConfigError(f"{source}: field '{path}': {exc}") from None
        if seed is not None:
            data["seed"] = seed
        return scenario_from_dict(data, source, self.base_dir)

    def scenario(self, i: int) -> Scenario:
        """The exact scenario of run ``i`` (e.g. to run it again and look at its traces)."""
        values, seed = self.values(i)
        return self._scenario(values, seed, f"{self.spec.source}: run {i}")

    def row(self, i: int) -> tuple[dict[str, Any], Any]:
        """Run ``i``: its row and its result (None if it raised)."""
        from slungload.experiment import flat_metrics

        values, seed = self.values(i)
        row: dict[str, Any] = {"run": i, **values, "seed": seed}
        start = time.perf_counter()
        result = None
        try:
            scenario = self._scenario(values, seed, f"run {i}")
            result = (self.runner or simulate_for_sweep)(scenario)
        except SlungloadError as exc:
            row.update(status="error", reason=str(exc))
        except Exception as exc:  # a bug met by this run only: record it, go on
            row.update(
                status="error",
                reason=f"internal error (a bug in slungload; please report it): "
                f"{type(exc).__name__}: {exc}",
            )
            result = None
        else:
            status = result.status
            row["status"] = str(getattr(status, "value", status))
            row["reason"] = str(result.reason or "")
            t = np.asarray(result.t)
            row["t_end"] = float(t[-1]) if t.size else None
            row.update(flat_metrics(result.metrics or {}))
        row["wall_time"] = time.perf_counter() - start
        return row, result


def run_chunk(plan: SweepPlan, indices: Sequence[int]) -> RunOutput:
    """Run the sweep's runs ``indices`` (one task); a pure function of its arguments."""
    rows = []
    traces = {}
    for i in indices:
        row, result = plan.row(i)
        rows.append(row)
        if plan.spec.record_traces and result is not None:
            traces[i] = (np.asarray(result.t), np.asarray(result.data), tuple(result.labels))
    return RunOutput(rows, traces)
