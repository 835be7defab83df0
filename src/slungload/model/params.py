"""Physical parameters of the quadrotor with a cable-suspended load."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, NamedTuple

from slungload.conventions import TABLE1
from slungload.errors import ConfigError


class PlantPacked(NamedTuple):
    """:class:`Params` as the compiled kernels take it (same fields, same units)."""

    M: float
    m: float
    l: float
    L: float
    Ix: float
    Iy: float
    Iz: float
    g: float


@dataclass(frozen=True)
class Params:
    """Plant parameters; the defaults are Table 1 of Che et al.

    Field names are the paper's symbols so that formulas read like the paper.

    Attributes
    ----------
    M : float
        Mass of the UAV, kg.
    m : float
        Mass of the suspended point load, kg.
    l : float
        Cable length (UAV centre of mass to load), m.
    L : float
        Arm length: centre of mass to motor axis, m. Moments are ``L * U2`` etc.
    Ix, Iy, Iz : float
        Principal moments of inertia of the UAV about its body axes, kg m^2.
    g : float
        Gravitational acceleration, m/s^2 (acts along -z of the inertial frame).
    """

    M: float = TABLE1["M"]
    m: float = TABLE1["m"]
    l: float = TABLE1["l"]
    L: float = TABLE1["L"]
    Ix: float = TABLE1["Ix"]
    Iy: float = TABLE1["Iy"]
    Iz: float = TABLE1["Iz"]
    g: float = TABLE1["g"]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(
                    f"Params.{f.name} must be a real number, got {type(value).__name__}"
                )
            # g = 0 is allowed: the conservation checks switch gravity off.
            lower_ok = value >= 0 if f.name == "g" else value > 0
            if not math.isfinite(value) or not lower_ok:
                allowed = "finite and >= 0" if f.name == "g" else "finite and > 0"
                raise ConfigError(f"Params.{f.name} must be {allowed}, got {value!r}")

    @property
    def total_mass(self) -> float:
        """Mass of UAV plus load, kg."""
        return self.M + self.m

    @property
    def hover_thrust(self) -> float:
        """Total thrust that holds the system still, N: (M + m) g."""
        return (self.M + self.m) * self.g

    @property
    def swing_frequency(self) -> float:
        """Small-oscillation swing frequency at hover, rad/s: sqrt((M + m) g / (M l))."""
        return math.sqrt((self.M + self.m) * self.g / (self.M * self.l))

    def packed(self) -> PlantPacked:
        """The parameters as the compiled kernels take them."""
        return PlantPacked(*(float(getattr(self, f.name)) for f in fields(self)))

    def to_dict(self) -> dict[str, float]:
        """Return the parameters as a plain ``{name: value}`` dict."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


PARAM_NAMES: tuple[str, ...] = tuple(f.name for f in fields(Params))


def as_params(params: Params | Mapping[str, Any] | None) -> Params:
    """Coerce ``None`` (Table 1), a :class:`Params` or a dict of overrides to :class:`Params`.

    Raises
    ------
    ConfigError
        If a dict names a field that :class:`Params` does not have.
    """
    if params is None:
        return DEFAULT_PARAMS
    if isinstance(params, Params):
        return params
    if isinstance(params, Mapping):
        unknown = sorted(set(params) - set(PARAM_NAMES))
        if unknown:
            raise ConfigError(
                f"unknown plant parameter(s) {unknown}; allowed: {', '.join(PARAM_NAMES)}"
            )
        return replace(DEFAULT_PARAMS, **params)
    raise ConfigError(f"params must be None, Params or a dict, got {type(params).__name__}")


DEFAULT_PARAMS = Params()
