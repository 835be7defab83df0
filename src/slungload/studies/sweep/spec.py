"""Sweep specs: the TOML file that says which scenario fields a sweep varies, and how.

See :mod:`slungload.studies.sweep` and ``docs/sweeps.md``.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from slungload.errors import ConfigError, shown
from slungload.sim.scenario import BUILTIN_SCENARIOS, format_validation_error

FIXED_COLUMNS = ("run", "seed", "status", "reason", "t_end", "wall_time")
NOT_REPRODUCIBLE = ("wall_time",)
"""Columns that differ between two runs of the same sweep (left out of equality checks)."""

Scalar = bool | int | float | str
INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1
MAX_RUNS = 100_000_000
"""Most runs of one sweep (its bookkeeping takes a byte a run; at 10 runs/s, four months)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Parameter(_Strict):
    """One swept scenario field.

    ``field`` is a dotted scenario path (``"plant.load_mass"``, ``"controller.x.kp"``,
    ``"initial.alpha_deg"``, ``"seed"``; a vector component as
    ``"disturbance.wind_force_uav.0"``). Grid mode takes ``values``, or ``low``,
    ``high`` and ``num`` (evenly spaced; geometrically with ``distribution =
    "loguniform"``). Random mode draws from ``low`` to ``high`` (uniform or
    log-uniform; whole numbers for integer fields such as ``seed``), or picks one
    of ``values`` uniformly.
    """

    field: str = Field(
        min_length=1, description="dotted scenario path, e.g. plant.load_mass (the column name)"
    )
    values: list[Scalar | list[float]] | None = Field(
        default=None, min_length=1, description="the values (grid) or choices (random)"
    )
    low: float | None = Field(default=None, description="lower end of the range")
    high: float | None = Field(default=None, description="upper end of the range")
    num: int | None = Field(
        default=None, ge=1, le=MAX_RUNS, strict=True, description="grid points from low to high"
    )
    distribution: Literal["uniform", "loguniform"] = Field(
        default="uniform", description='"uniform" or "loguniform" over [low, high]'
    )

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
            kinds = {value_kind(v) for v in self.values}
            if len(kinds) > 1 and kinds != {"int", "float"}:
                raise ValueError(f"values must share one type, got {sorted(kinds)}")
            for i, v in enumerate(self.values):
                if isinstance(v, float) and not math.isfinite(v):
                    raise ValueError(f"values must be finite, got {v}")
                if (
                    isinstance(v, int)
                    and not isinstance(v, bool)
                    and not (INT64_MIN <= v <= INT64_MAX)
                ):
                    # the results file stores whole numbers as 64-bit integers
                    raise ValueError(
                        f"@values.{i}: the whole number {shown(v)} does not fit a 64-bit "
                        f"integer (-2^63 .. 2^63 - 1); write it as a float ({float(v):.3g})"
                    )
        parts = self.field.split(".")
        if any(not p for p in parts):
            raise ValueError(f"field {self.field!r} is not a dotted path like 'plant.load_mass'")
        return self

    def grid_values(self) -> list[Any]:
        """The values this parameter takes in grid mode."""
        if self.values is not None:
            return list(self.values)
        assert self.low is not None and self.high is not None and self.num is not None
        if self.distribution == "loguniform":
            return [float(v) for v in np.geomspace(self.low, self.high, self.num)]
        return [float(v) for v in np.linspace(self.low, self.high, self.num)]


def value_kind(v: Any) -> str:
    """The TOML type of a parameter value: bool, int, float, str or list."""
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
    """A sweep: base scenario, mode, parameters (see docs/sweeps.md)."""

    name: str = Field(default="sweep", description="label of the sweep")
    description: str = Field(default="", description="free text")
    base: str = Field(
        default="paper",
        description="base scenario: a file (relative to the spec) or a built-in name "
        '("paper", "realistic", "slack-catch")',
    )
    controller: Literal["pid", "fuzzy-pid"] | None = Field(
        default=None, description="put this controller on every channel"
    )
    mode: Literal["grid", "random"] = Field(
        default="grid", description='"grid" (every combination) or "random" (samples draws)'
    )
    samples: int | None = Field(  # strict: true is not 1
        default=None, ge=1, le=MAX_RUNS, strict=True, description="random mode: number of runs"
    )
    seed: int = Field(default=0, ge=0, strict=True, description="the sweep's seed")
    seeds: Literal["per-run", "base"] = Field(
        default="per-run", description='scenario seed: "per-run" (drawn) or "base" (the base\'s)'
    )
    parameter: list[Parameter] = Field(default=[], description="[[parameter]] tables")
    overrides: dict[str, Any] = Field(
        default={}, description="deep-merged into the base scenario of every run"
    )
    record_traces: bool = Field(
        default=False, strict=True, description="also write each run's time series"
    )
    chunk_size: int | None = Field(
        default=None, ge=1, strict=True, description="runs per task (default: automatic)"
    )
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
        if self.mode == "grid":
            sizes = [len(p.values) if p.values is not None else p.num or 1 for p in self.parameter]
            if math.prod(sizes) > MAX_RUNS:
                raise ValueError(
                    f"the grid has {' x '.join(map(str, sizes))} = {math.prod(sizes):.3g} runs; "
                    f'at most {MAX_RUNS:,}: fewer values, or mode = "random" with samples'
                )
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

        A built-in name (``"paper"`` ...) is that scenario unless a file of that name is there.
        """
        p = Path(self.base)
        if self.base_dir is not None and not p.is_absolute():
            p = Path(self.base_dir) / p
        if self.base in BUILTIN_SCENARIOS and not p.exists():
            return self.base
        return str(p)


def _parameter_field(data: Mapping[str, Any]) -> Any:
    """``annotate`` for the error formatter: ``" (plant.load_mass)"`` after ``parameter[k]``."""
    params = data.get("parameter")

    def annotate(loc: list[Any]) -> str:
        if len(loc) >= 2 and loc[0] == "parameter" and isinstance(loc[1], int):
            if isinstance(params, list) and loc[1] < len(params):
                p = params[loc[1]]
                if isinstance(p, Mapping) and "field" in p:
                    return f" ({p['field']})"
        return ""

    return annotate


def spec_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base_dir: str | None = None
) -> SweepSpec:
    """Validate ``data`` into a :class:`SweepSpec`; ConfigError names ``source`` and the field."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: a sweep spec must be a table, got {type(data).__name__}")
    try:
        return SweepSpec.model_validate({**data, "source": source, "base_dir": base_dir})
    except ValidationError as exc:
        raise ConfigError(
            format_validation_error(
                exc, source, SweepSpec, "docs/sweeps.md", True, _parameter_field(data)
            )
        ) from None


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
