"""Mamdani rules: ``if e is NB and ec is PS then dKp is PB (weight)``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from slungload.errors import ConfigError

__all__ = ["Rule"]


@dataclass(frozen=True)
class Rule:
    """One rule, in MATLAB's index form.

    Parameters
    ----------
    antecedent : tuple of int
        One entry per input: the 1-based index of the input's set, ``0`` for
        "don't care", negative for NOT (``-2`` means "is not set 2"), exactly
        as in a ``.fis`` rule line.
    consequent : tuple of int
        One entry per output, same convention (``0``: the rule says nothing
        about that output; negative: the complement ``1 - mu`` of the set).
    weight : float
        In [0, 1]; the firing strength is multiplied by it.
    connective : {"and", "or"}
        How the antecedent's clauses are combined.

    """

    antecedent: tuple[int, ...]
    consequent: tuple[int, ...]
    weight: float = 1.0
    connective: Literal["and", "or"] = "and"

    def __post_init__(self) -> None:
        ante = tuple(int(v) for v in self.antecedent)
        cons = tuple(int(v) for v in self.consequent)
        if all(v == 0 for v in ante):
            raise ConfigError(f"rule {self}: the antecedent names no set")
        if all(v == 0 for v in cons):
            raise ConfigError(f"rule {self}: the consequent names no set")
        w = float(self.weight)
        if not (math.isfinite(w) and 0.0 <= w <= 1.0):
            raise ConfigError(f"rule weight must be in [0, 1], got {self.weight!r}")
        if self.connective not in ("and", "or"):
            raise ConfigError(f"rule connective must be 'and' or 'or', got {self.connective!r}")
        object.__setattr__(self, "antecedent", ante)
        object.__setattr__(self, "consequent", cons)
        object.__setattr__(self, "weight", w)
