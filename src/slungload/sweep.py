"""Batch Monte Carlo: a grid or a random sample over scenario fields, one Parquet row per run.

A sweep is described by a TOML file (``slungload sweep SPEC.toml``; see
``docs/sweeps.md``)::

    base = "paper"            # a scenario file (relative to this file) or "paper"
    controller = "pid"        # optional: put this controller on every channel
    mode = "random"           # or "grid" (every combination of the values)
    samples = 10000           # random mode: number of runs
    seed = 1                  # the sweep's seed

    [overrides]               # deep-merged into the base scenario of every run
    duration = 20.0

    [[parameter]]
    field = "plant.m"         # a dotted scenario path
    low = 0.1
    high = 0.5                # random: uniform (or distribution = "loguniform")

    [[parameter]]
    field = "disturbance.wind_force_uav.0"   # one component of a vector
    values = [0.0, 1.0, 2.0]  # grid: these values; random: one of them, uniformly

Every run is reduced to one row: ``run`` (its index), one column per parameter
(named by its ``field``), ``seed`` (the run's scenario seed), ``status``,
``reason``, ``t_end`` (simulated time reached, s), the flattened metrics of
:func:`slungload.experiment.flat_metrics` and ``wall_time`` (s; the only column
that is not reproducible). A run that raises (a
:class:`~slungload.errors.SlungloadError`, an invalid combination of values, or a
bug met by that run only) is a row with status ``"error"`` and the message as
``reason``; a run that stops early keeps its status (``"diverged"``, ...). The
sweep goes on; only Ctrl-C (or a lost local worker process) stops it.

Determinism: run ``i`` depends only on the spec and ``i``. Its random parameter
values and its scenario seed come from ``numpy.random.SeedSequence(seed,
spawn_key=(i,))``, so results do not depend on the number of workers, on the
chunking, on the backend (local processes or Dask) or on the order runs finish.

Results stream into the Parquet file as chunks of runs finish (rows in
completion order; sort by ``run``, or read with :func:`read_results`). The file
is written under a temporary name and renamed when the sweep ends; an
interrupted sweep (Ctrl-C) closes the file and renames it too, so it holds
every finished run (and :class:`SweepInterrupted` is raised). Memory does not
grow with the number of runs: only a bounded number of chunks is in flight and
rows are written in row groups.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import sys
import tempfile
import time
import tomllib
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import BrokenExecutor
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from slungload import __version__
from slungload.errors import ConfigError, OutputError, SlungloadError
from slungload.sim.scenario import Scenario, load_scenario, scenario_from_dict, scenario_to_toml

__all__ = [
    "Parameter",
    "SweepInterrupted",
    "SweepPlan",
    "SweepSpec",
    "SweepSummary",
    "load_spec",
    "read_results",
    "run_sweep",
    "spec_from_dict",
]

Runner = Callable[[Scenario], Any]
"""``runner(scenario) -> result`` with ``status``, ``reason``, ``metrics``, ``t`` (and
``data``, ``labels`` when traces are recorded); default :func:`simulate_for_sweep`."""

ROW_GROUP_ROWS = 1000
"""Rows buffered before a row group is written to the Parquet file."""

FIXED_COLUMNS = ("run", "seed", "status", "reason", "t_end", "wall_time")
NOT_REPRODUCIBLE = ("wall_time",)
"""Columns that differ between two runs of the same sweep (left out of equality checks)."""

Scalar = bool | int | float | str


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Parameter(_Strict):
    """One swept scenario field.

    ``field`` is a dotted scenario path (``"plant.m"``, ``"controller.x.kp"``,
    ``"initial.alpha_deg"``, ``"seed"``; a vector component as
    ``"disturbance.wind_force_uav.0"``). Grid mode takes ``values``, or ``low``,
    ``high`` and ``num`` (evenly spaced; geometrically with ``distribution =
    "loguniform"``). Random mode draws from ``low`` to ``high`` (uniform or
    log-uniform; whole numbers for integer fields such as ``seed``), or picks one
    of ``values`` uniformly.
    """

    field: str = Field(min_length=1)
    values: list[Scalar | list[float]] | None = Field(default=None, min_length=1)
    low: float | None = None
    high: float | None = None
    num: int | None = Field(default=None, ge=1, strict=True)
    distribution: Literal["uniform", "loguniform"] = "uniform"

    @model_validator(mode="after")
    def _source(self) -> Parameter:
        has_range = self.low is not None or self.high is not None
        if self.values is not None and has_range:
            raise ValueError("give either values or low/high, not both")
        if self.values is None and not has_range:
            raise ValueError("give values = [...] or low and high")
        if has_range:
            if self.low is None or self.high is None:
                raise ValueError("give both low and high")
            if not self.low <= self.high:
                raise ValueError(f"low ({self.low}) must not exceed high ({self.high})")
            if self.low == self.high:
                raise ValueError(
                    f"low and high are both {self.low}; a range needs low < high "
                    f"(for a fixed value use values = [{self.low}] or [overrides])"
                )
            if self.distribution == "loguniform" and self.low <= 0:
                raise ValueError(f"loguniform needs low > 0, got {self.low}")
        if self.num is not None and not has_range:
            raise ValueError("num goes with low and high (grid mode)")
        if self.values is not None:
            kinds = {_kind(v) for v in self.values}
            if len(kinds) > 1 and kinds != {"int", "float"}:
                raise ValueError(f"values must share one type, got {sorted(kinds)}")
            for v in self.values:
                if isinstance(v, float) and not math.isfinite(v):
                    raise ValueError(f"values must be finite, got {v}")
        parts = self.field.split(".")
        if any(not p for p in parts):
            raise ValueError(f"field {self.field!r} is not a dotted path like 'plant.m'")
        return self

    def grid_values(self) -> list[Any]:
        """The values this parameter takes in grid mode."""
        if self.values is not None:
            return list(self.values)
        assert self.low is not None and self.high is not None and self.num is not None
        if self.distribution == "loguniform":
            return [float(v) for v in np.geomspace(self.low, self.high, self.num)]
        return [float(v) for v in np.linspace(self.low, self.high, self.num)]


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, int):
        return "int"
    if isinstance(v, float):
        return "float"
    if isinstance(v, str):
        return "str"
    return "list"


class SweepSpec(_Strict):
    """A sweep: base scenario, mode, parameters; see the module docstring and docs/sweeps.md."""

    name: str = "sweep"
    description: str = ""
    base: str = "paper"
    controller: Literal["pid", "fuzzy-pid"] | None = None
    mode: Literal["grid", "random"] = "grid"
    samples: int | None = Field(default=None, ge=1, strict=True)  # strict: true is not 1
    seed: int = Field(default=0, ge=0, strict=True)
    seeds: Literal["per-run", "base"] = "per-run"
    parameter: list[Parameter] = []
    overrides: dict[str, Any] = {}
    record_traces: bool = Field(default=False, strict=True)
    chunk_size: int | None = Field(default=None, ge=1, strict=True)
    # where the spec came from (messages) and where `base` is resolved; not part of the spec
    source: str = Field(default="<dict>", exclude=True)
    base_dir: str | None = Field(default=None, exclude=True)

    @model_validator(mode="after")
    def _mode(self) -> SweepSpec:
        if self.mode == "random" and self.samples is None:
            raise ValueError('mode = "random" needs samples = N (the number of runs)')
        if self.mode == "grid" and self.samples is not None:
            raise ValueError('samples goes with mode = "random"; a grid runs every combination')
        seen: set[str] = set()
        for k, p in enumerate(self.parameter):
            if p.field in seen:
                raise ValueError(f"parameter[{k}]: field {p.field!r} is swept twice")
            seen.add(p.field)
            if p.field in FIXED_COLUMNS[2:] or p.field == "run":
                raise ValueError(f"parameter[{k}]: {p.field!r} is not a scenario field")
            if self.mode == "grid" and p.values is None and p.num is None:
                raise ValueError(
                    f"parameter[{k}] ({p.field}): grid mode needs values = [...] or low, "
                    "high and num"
                )
            if self.mode == "random" and p.num is not None:
                raise ValueError(f"parameter[{k}] ({p.field}): num goes with grid mode")
        return self

    @property
    def n_runs(self) -> int:
        """Number of runs: the grid's size, or ``samples``."""
        if self.mode == "random":
            assert self.samples is not None
            return self.samples
        return math.prod(len(p.grid_values()) for p in self.parameter)

    def base_path(self) -> str:
        """``base`` resolved against the spec's folder.

        ``"paper"`` is the built-in scenario unless a file of that name is there.
        """
        p = Path(self.base)
        if self.base_dir is not None and not p.is_absolute():
            p = Path(self.base_dir) / p
        if self.base == "paper" and not p.exists():
            return self.base
        return str(p)


def _format_spec_error(exc: ValidationError, source: str, data: Mapping[str, Any]) -> str:
    lines = []
    params = data.get("parameter") if isinstance(data, Mapping) else None
    for err in exc.errors()[:3]:
        loc_parts = [p for p in err["loc"] if not str(p).startswith("function-")]
        loc = ""
        for p in loc_parts:
            loc += f"[{p}]" if isinstance(p, int) else (f".{p}" if loc else str(p))
        if (
            len(loc_parts) >= 2
            and loc_parts[0] == "parameter"
            and isinstance(loc_parts[1], int)
            and isinstance(params, list)
            and loc_parts[1] < len(params)
            and isinstance(params[loc_parts[1]], Mapping)
            and "field" in params[loc_parts[1]]
        ):
            loc += f" ({params[loc_parts[1]]['field']})"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key (see docs/sweeps.md for the allowed keys)"
        elif err["type"] == "literal_error":
            msg = msg.replace("Input should be", "allowed:")
        got = err.get("input")
        got_txt = f" (got {got!r})" if got is not None and not isinstance(got, dict | list) else ""
        lines.append(f"{source}: {'field ' + repr(loc) if loc else 'top level'}: {msg}{got_txt}")
    more = len(exc.errors()) - 3
    if more > 0:
        lines.append(f"... and {more} more problem(s)")
    return "\n".join(lines)


def spec_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base_dir: str | None = None
) -> SweepSpec:
    """Validate ``data`` into a :class:`SweepSpec`; ConfigError names ``source`` and the field."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: a sweep spec must be a table, got {type(data).__name__}")
    try:
        return SweepSpec.model_validate({**data, "source": source, "base_dir": base_dir})
    except ValidationError as exc:
        raise ConfigError(_format_spec_error(exc, source, data)) from None


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec TOML file (``base`` is resolved against its folder)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such sweep spec file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read sweep spec: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: malformed TOML: {exc}") from None
    return spec_from_dict(data, str(path), str(path.resolve().parent))


# --- setting one dotted field in scenario data ---------------------------------------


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


# --- the plan: what every run of a sweep is --------------------------------------------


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
                if self._is_integer_field(p) and math.ceil(p.low) > math.floor(p.high):
                    raise ConfigError(
                        f"{src}: parameter[{k}] {p.field}: an integer field needs a whole "
                        f"number between low ({p.low}) and high ({p.high})"
                    )
                candidates = self._bounds(p)
            for v in candidates:
                where = f"{src}: parameter[{k}] {p.field} = {v!r}"
                try:
                    self._scenario({p.field: v}, None, where)
                except ConfigError as exc:
                    msg = str(exc)
                    raise ConfigError(msg if msg.startswith(where) else f"{where}: {msg}") from None
        if self.n_runs > 0:
            values, seed = self.values(0)
            self._scenario(values, seed, f"{src}: run 0")

    def _is_integer_field(self, p: Parameter) -> bool:
        v = _resolved_value(self.base_data, p.field)
        return p.field == "seed" or (isinstance(v, int) and not isinstance(v, bool))

    def _bounds(self, p: Parameter) -> list[Any]:
        """The smallest and largest value a random draw of ``p`` can take."""
        assert p.low is not None and p.high is not None
        if self._is_integer_field(p):
            return [math.ceil(p.low), math.floor(p.high)]
        return [float(p.low), float(p.high)]

    def _draw_range(self, p: Parameter, rng: np.random.Generator) -> Any:
        assert p.low is not None and p.high is not None
        integer = self._is_integer_field(p)
        if integer:
            return int(rng.integers(math.ceil(p.low), math.floor(p.high), endpoint=True))
        if p.distribution == "loguniform":
            return float(math.exp(rng.uniform(math.log(p.low), math.log(p.high))))
        return float(rng.uniform(p.low, p.high))

    def grid_values(self, p: Parameter) -> list[Any]:
        """The grid values of ``p`` (whole numbers for an integer field such as ``seed``)."""
        values = p.grid_values()
        if p.values is None and self._is_integer_field(p):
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


# --- the Parquet file -------------------------------------------------------------------


def _arrow_type(p: Parameter, plan: SweepPlan) -> Any:
    import pyarrow as pa

    if p.values is None:
        return pa.int64() if plan._is_integer_field(p) else pa.float64()
    kinds = {_kind(v) for v in p.values}
    if kinds == {"int"}:
        return pa.int64()
    if kinds <= {"int", "float"}:
        return pa.float64()
    return {"bool": pa.bool_(), "str": pa.string(), "list": pa.list_(pa.float64())}[kinds.pop()]


def result_schema(plan: SweepPlan) -> Any:
    """The Arrow schema of the sweep's rows (with the spec and base scenario as metadata)."""
    import pyarrow as pa

    fields = [pa.field("run", pa.int64(), nullable=False)]
    for p in plan.spec.parameter:
        if p.field != "seed":
            fields.append(pa.field(p.field, _arrow_type(p, plan)))
    fields += [
        pa.field("seed", pa.int64()),
        pa.field("status", pa.string()),
        pa.field("reason", pa.string()),
        pa.field("t_end", pa.float64()),
    ]
    fields += [pa.field(name, pa.float64()) for name in metric_names()]
    fields.append(pa.field("wall_time", pa.float64()))
    meta = {
        "slungload.version": __version__,
        "slungload.sweep.spec": json.dumps(plan.spec.model_dump(mode="json")),
        "slungload.sweep.source": plan.spec.source,
        "slungload.sweep.base_scenario": scenario_to_toml(
            scenario_from_dict(plan.base_data, "base", plan.base_dir)
        ),
        "slungload.sweep.runs": str(plan.n_runs),
    }
    return pa.schema(fields, metadata=meta)


class _Writer:
    """Rows into a temporary Parquet file, renamed into place by :meth:`close`."""

    def __init__(self, out: Path, schema: Any, traces_dir: Path | None, n_runs: int) -> None:
        import pyarrow.parquet as pq

        self.out, self.schema, self.traces_dir = out, schema, traces_dir
        self.done = np.zeros(n_runs, dtype=bool)
        self.written = 0
        self.failed = 0
        self._buffer: list[dict[str, Any]] = []
        self._width = max(6, len(str(n_runs - 1)))
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
        except OSError as exc:
            raise OutputError(f"{out}: cannot write here: {exc.strerror or exc}") from None
        os.close(fd)
        self.tmp = Path(tmp)
        self._pq = pq.ParquetWriter(self.tmp, schema)

    def copy_from(self, path: Path) -> int:
        """Copy the rows of an earlier (interrupted) file of the same sweep; count them."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            old = pq.ParquetFile(path)
        except (OSError, ValueError, pa.ArrowException) as exc:
            raise ConfigError(f"{path}: cannot resume from it: {exc}") from None
        if not old.schema_arrow.remove_metadata().equals(self.schema.remove_metadata()):
            raise ConfigError(f"{path}: its columns are not this sweep's; cannot resume")
        copied = 0
        for batch in old.iter_batches(batch_size=ROW_GROUP_ROWS):
            runs = batch.column("run").to_numpy()
            keep = ~self.done[runs]
            self.done[runs] = True
            batch = batch.filter(pa.array(keep))
            if batch.num_rows:
                status = batch.column("status").to_pylist()
                self.failed += sum(s != "completed" for s in status)
                self._pq.write_table(pa.Table.from_batches([batch], schema=self.schema))
                copied += batch.num_rows
        self.written += copied
        return copied

    def add(self, output: RunOutput) -> int:
        """Buffer the chunk's new rows (a re-run chunk's duplicates are dropped); count them."""
        from slungload._io import write_bytes_atomic

        new = 0
        for row in output.rows:
            i = row["run"]
            if self.done[i]:
                continue
            self.done[i] = True
            self._buffer.append(row)
            new += 1
            self.failed += row.get("status") != "completed"
            trace = output.traces.get(i)
            if trace is not None and self.traces_dir is not None:
                import io

                buf = io.BytesIO()
                t, data, labels = trace
                np.savez_compressed(buf, t=t, data=data, labels=np.array(labels))
                write_bytes_atomic(self.traces_dir / f"run_{i:0{self._width}d}.npz", buf.getvalue())
        self.written += new
        if len(self._buffer) >= ROW_GROUP_ROWS:
            self.flush()
        return new

    def flush(self) -> None:
        """Write the buffered rows as one row group."""
        import pyarrow as pa

        if self._buffer:
            known = set(self.schema.names)
            rows = [{k: v for k, v in r.items() if k in known} for r in self._buffer]
            self._pq.write_table(pa.Table.from_pylist(rows, schema=self.schema))
            self._buffer = []

    def discard(self) -> None:
        """Close and remove the temporary file (nothing is renamed into place)."""
        with contextlib.suppress(Exception):
            self._pq.close()
        with contextlib.suppress(OSError):
            self.tmp.unlink()

    def close(self, state: str) -> None:
        """Flush, record ``state`` (complete, interrupted, failed) and rename into place."""
        try:
            self.flush()
        finally:
            self._pq.add_key_value_metadata(
                {"slungload.sweep.state": state, "slungload.sweep.rows": str(self.written)}
            )
            self._pq.close()
            umask = os.umask(0o022)
            os.umask(umask)
            os.chmod(self.tmp, 0o666 & ~umask)  # not mkstemp's private 0600
            os.replace(self.tmp, self.out)


# --- running ----------------------------------------------------------------------------


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did."""

    out: Path
    runs: int
    written: int
    failed: int
    wall_time: float
    state: str
    traces_dir: Path | None = None
    kept: int = 0
    """Rows copied from the earlier file when resuming (included in ``written``)."""

    @property
    def runs_per_second(self) -> float:
        """Runs finished by this call per second of wall time."""
        done = self.written - self.kept
        return done / self.wall_time if self.wall_time > 0 else math.nan


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped the sweep; ``summary`` says what was kept in the file."""

    def __init__(self, summary: SweepSummary) -> None:
        super().__init__(
            f"sweep interrupted: {summary.written} of {summary.runs} runs kept in {summary.out}"
        )
        self.summary = summary


def default_chunk_size(n_runs: int, workers: int, record_traces: bool) -> int:
    """Runs per task: about eight tasks per worker, at most 32 runs (1 with traces)."""
    if record_traces or workers <= 1:
        return 1
    return max(1, min(32, -(-n_runs // (8 * workers))))


def _check_out(out: Path, overwrite: bool, traces_dir: Path | None, resume: bool) -> None:
    if out.exists() and out.is_dir():
        raise OutputError(f"{out}: output path is a folder; give a .parquet file name")
    if resume:
        if overwrite:
            raise ConfigError("give either resume (keep the finished runs) or overwrite, not both")
        return
    if out.exists() and not overwrite:
        raise OutputError(
            f"{out}: output file exists; pass --overwrite to replace it "
            "(or --resume to run only the runs it lacks)"
        )
    if traces_dir is not None and traces_dir.exists() and not overwrite:
        raise OutputError(f"{traces_dir}: traces folder exists; pass --overwrite to replace it")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out}: cannot create its folder: {exc.strerror or exc}") from None
    if not os.access(out.parent, os.W_OK):
        raise OutputError(f"{out}: its folder is not writable")


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    overwrite: bool = False,
    progress: bool = False,
    chunk_size: int | None = None,
    runner: Runner | None = None,
    callback: Callable[[int, int], None] | None = None,
    resume: bool = False,
) -> SweepSummary:
    """Run every run of a sweep and stream one row per run into a Parquet file.

    Parameters
    ----------
    spec : SweepSpec, str or Path
        The sweep, or the path of its TOML file.
    out : str or Path
        The Parquet file to write (its folder is created).
    workers : int, optional
        Local worker processes (default ``os.cpu_count()``; 1 runs in this process).
    scheduler : str, optional
        A Dask scheduler, ``"tcp://HOST:PORT"``: the chunks run on its workers
        (``workers`` is then ignored).
    overwrite : bool
        Replace an existing ``out`` (and traces folder).
    progress : bool
        Show a progress bar (runs/s, ETA) on stderr when it is a terminal.
    chunk_size : int, optional
        Runs per task (default: the spec's, else :func:`default_chunk_size`).
    runner : callable, optional
        ``runner(scenario) -> result`` (default :func:`simulate_for_sweep`); top-level
        and picklable for worker processes.
    callback : callable, optional
        ``callback(done, total)`` after each chunk is written (runs written so far).
    resume : bool
        If ``out`` exists (e.g. from an interrupted sweep of the same spec), keep its
        rows and run only the runs it lacks; the new file holds both.

    Returns
    -------
    SweepSummary

    Raises
    ------
    ConfigError
        A bad spec or scenario field (before anything runs).
    OutputError
        ``out`` exists (without ``overwrite`` or ``resume``) or cannot be written.
    SweepInterrupted
        Ctrl-C: the file was closed and holds every finished run.
    """
    from slungload import cluster

    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    plan = SweepPlan.from_spec(spec, runner)
    out = Path(out)
    traces_dir = out.with_name(out.stem + ".traces") if spec.record_traces else None
    _check_out(out, overwrite, traces_dir, resume)
    resume_from = out if resume and out.exists() else None
    if resume_from is not None:
        _check_same_sweep(resume_from, plan)
    n = plan.n_runs
    n_workers = 1 if scheduler is not None else cluster.check_workers(workers)
    size = chunk_size or spec.chunk_size
    if size is None:
        size = default_chunk_size(n, 8 if scheduler is not None else n_workers, spec.record_traces)
    elif isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise ConfigError(f"chunk_size must be a whole number >= 1, got {size!r}")
    schema = result_schema(plan)
    if traces_dir is not None:
        if traces_dir.exists() and resume_from is None:
            shutil.rmtree(traces_dir)
        traces_dir.mkdir(parents=True, exist_ok=True)
    writer = _Writer(out, schema, traces_dir, n)
    start = time.perf_counter()
    state = "failed"
    lost_worker = False
    try:
        kept = writer.copy_from(resume_from) if resume_from is not None else 0
    except BaseException:
        writer.discard()
        raise
    todo = np.flatnonzero(~writer.done)
    tasks = ((plan, todo[s : s + size].tolist()) for s in range(0, todo.size, size))
    n_workers = max(1, min(n_workers, -(-todo.size // size)))  # no idle processes
    bar = _progress_bar(n, progress, initial=kept)
    results: Iterator[RunOutput] = cluster.iter_unordered(
        run_chunk, tasks, workers=n_workers, scheduler=scheduler
    )
    try:
        with contextlib.closing(results):  # type: ignore[type-var]
            for output in results:
                new = writer.add(output)
                if bar is not None:
                    bar.update(new)
                    if writer.failed:
                        bar.set_postfix(failed=writer.failed, refresh=False)
                if callback is not None:
                    callback(writer.written, n)
        state = "complete"
    except KeyboardInterrupt:
        state = "interrupted"
    except BrokenExecutor:
        lost_worker = True
    finally:
        if bar is not None:
            bar.close()
        writer.close(state)
    if lost_worker:
        raise SlungloadError(
            f"a worker process died (killed, or out of memory); the {writer.written} finished "
            f"runs are in {out}; run again with --resume (resume=True) for the rest"
        )
    summary = SweepSummary(
        out, n, writer.written, writer.failed, time.perf_counter() - start, state, traces_dir, kept
    )
    if state == "interrupted":
        raise SweepInterrupted(summary)
    return summary


def _check_same_sweep(path: Path, plan: SweepPlan) -> None:
    """Refuse to resume from a file written by another spec."""
    try:
        meta = sweep_metadata(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{path}: cannot resume from it: {exc}") from None
    old = meta.get("slungload.sweep.spec")
    if old is None:
        raise ConfigError(f"{path}: not a slungload sweep file; cannot resume from it")
    ignore = ("chunk_size", "name", "description")
    a = {k: v for k, v in json.loads(old).items() if k not in ignore}
    b = {k: v for k, v in plan.spec.model_dump(mode="json").items() if k not in ignore}
    base_now = result_schema(plan).metadata[b"slungload.sweep.base_scenario"].decode()
    if meta.get("slungload.sweep.base_scenario") != base_now:
        a["base scenario"], b["base scenario"] = 0, 1
    if a != b:
        diff = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
        raise ConfigError(
            f"{path}: written by a different sweep spec (differs in: {', '.join(diff)}); "
            "cannot resume from it"
        )


def _progress_bar(total: int, enabled: bool, initial: int = 0) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="run",
        desc="sweep",
        file=sys.stderr,
        disable=None,  # off when stderr is not a terminal
        dynamic_ncols=True,
        smoothing=0.05,
    )


def read_results(path: str | Path) -> Any:
    """A sweep's Parquet file as a :class:`pyarrow.Table` sorted by ``run``."""
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{path}: cannot read sweep results: {exc}") from None
    return table.sort_by("run")


def sweep_metadata(path: str | Path) -> dict[str, str]:
    """The ``slungload.*`` metadata of a sweep's Parquet file.

    Keys: ``slungload.version``, ``slungload.sweep.spec`` (JSON),
    ``slungload.sweep.base_scenario`` (TOML), ``slungload.sweep.runs``,
    ``slungload.sweep.rows`` and ``slungload.sweep.state`` (complete, interrupted, failed).
    """
    import pyarrow.parquet as pq

    meta = dict(pq.read_schema(path).metadata or {})
    meta.update(pq.ParquetFile(path).metadata.metadata or {})
    out = {k.decode(): v.decode() for k, v in meta.items()}
    return {k: v for k, v in out.items() if k.startswith("slungload.")}
