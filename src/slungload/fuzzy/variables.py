"""Linguistic variables: a universe [min, max] and named fuzzy sets (terms) on it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload.errors import ConfigError
from slungload.fuzzy.membership import MembershipFunction

__all__ = ["Term", "Variable", "output_grid"]


@dataclass(frozen=True)
class Term:
    """A named fuzzy set: ``name`` (e.g. ``"NB"``) and its membership function."""

    name: str
    mf: MembershipFunction

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip() or " " in self.name:
            raise ConfigError(f"set name must be a non-empty word, got {self.name!r}")
        if not isinstance(self.mf, MembershipFunction):
            raise ConfigError(f"set {self.name!r}: mf must be a MembershipFunction")


@dataclass(frozen=True)
class Variable:
    """A linguistic variable.

    Parameters
    ----------
    name : str
        Identifier (no spaces), e.g. ``"e"`` or ``"dKp"``.
    universe : tuple of float
        ``(min, max)`` with ``min < max``, in the variable's units. Crisp inputs
        outside it are clipped to it before fuzzification; outputs are
        defuzzified on it.
    terms : tuple of Term
        The fuzzy sets, in order (MATLAB's MF1, MF2, ...); names unique.

    """

    name: str
    universe: tuple[float, float]
    terms: tuple[Term, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or not self.name.isidentifier():
            raise ConfigError(f"variable name must be an identifier, got {self.name!r}")
        try:
            lo, hi = (float(v) for v in self.universe)
        except (TypeError, ValueError):
            raise ConfigError(
                f"variable {self.name!r}: universe must be [min, max], got {self.universe!r}"
            ) from None
        if not (math.isfinite(lo) and math.isfinite(hi) and math.isfinite(hi - lo) and lo < hi):
            raise ConfigError(
                f"variable {self.name!r}: universe needs finite min < max with a finite width, "
                f"got [{lo}, {hi}]"
            )
        object.__setattr__(self, "universe", (lo, hi))
        terms = tuple(self.terms)
        if not terms:
            raise ConfigError(f"variable {self.name!r}: needs at least one set")
        names = [t.name for t in terms]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ConfigError(f"variable {self.name!r}: duplicate set names {sorted(dup)}")
        object.__setattr__(self, "terms", terms)

    @property
    def term_names(self) -> tuple[str, ...]:
        """Names of the sets, in order."""
        return tuple(t.name for t in self.terms)

    def term_index(self, name: str) -> int:
        """Return the 0-based index of set ``name``; ConfigError naming the allowed sets."""
        try:
            return self.term_names.index(name)
        except ValueError:
            raise ConfigError(
                f"variable {self.name!r} has no set {name!r}; sets: {', '.join(self.term_names)}"
            ) from None

    def clip(self, x: ArrayLike) -> NDArray[np.float64]:
        """Clip crisp values to the universe."""
        return np.clip(np.asarray(x, dtype=np.float64), self.universe[0], self.universe[1])

    def fuzzify(self, x: ArrayLike) -> NDArray[np.float64]:
        """Membership degrees of the clipped crisp value(s): shape ``x.shape + (n_terms,)``."""
        xc = self.clip(x)
        return np.stack([t.mf(xc) for t in self.terms], axis=-1)


def output_grid(universe: tuple[float, float], resolution: int, rule: str) -> NDArray[np.float64]:
    """Discretisation points of an output universe.

    ``rule="trapezoid"`` or ``"sum"``: ``resolution`` points from min to max
    inclusive (MATLAB, skfuzzy). ``rule="midpoint"``: the centres of
    ``resolution`` equal cells (fuzzylite). Built as ``mid + half * u`` with
    ``u`` an exact ratio of integers, so a symmetric universe gets an exactly
    antisymmetric grid.
    """
    lo, hi = universe
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    j = np.arange(resolution, dtype=np.float64)
    if rule == "midpoint":
        u = (2.0 * j + 1.0 - resolution) / resolution
    else:
        u = (2.0 * j - (resolution - 1)) / (resolution - 1)
    z = mid + half * u
    z[0] = max(z[0], lo)
    z[-1] = min(z[-1], hi)
    return z
