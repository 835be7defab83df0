"""Defuzzifiers on a discretised output universe, vectorised over a batch axis.

Every function takes the grid ``z`` (shape ``(R,)``), the aggregated membership
``mu`` (shape ``(N, R)``), the quadrature weights ``q`` (shape ``(R,)``; see
:func:`quadrature_weights`) and the value ``default`` returned where ``mu`` is
zero everywhere (MATLAB returns the middle of the universe there).

Notes
-----
centroid
    ``sum(q z mu) / sum(q mu)``, the discretised form of the paper's
    ``z0 = int z mu dz / int mu dz``. With ``q`` all ones this is MATLAB's (and
    simpful's) plain sum; with trapezoid weights (ends halved) it is the
    trapezoidal rule; with the midpoint grid it is fuzzylite's rule.
bisector
    The first grid point where the cumulative ``q mu`` reaches half its total
    (MATLAB's definition when ``q`` is all ones).
mom, som, lom
    Mean, smallest and largest grid value where ``mu`` equals its maximum
    (smallest and largest by value, as in MATLAB's documentation and fuzzylite).

"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["bisector", "centroid", "defuzzify", "lom", "mom", "quadrature_weights", "som"]

F = NDArray[np.float64]


def quadrature_weights(resolution: int, rule: str) -> F:
    """Weights ``q`` of the centroid sums: ``"trapezoid"`` halves the two ends, else ones."""
    q = np.ones(resolution)
    if rule in ("trapezoid", "exact"):
        q[0] = q[-1] = 0.5
    return q


def centroid(z: F, mu: F, q: F, default: float) -> F:
    """Centre of gravity ``sum(q z mu) / sum(q mu)`` per row of ``mu``."""
    num = mu @ (q * z)
    den = mu @ q
    with np.errstate(invalid="ignore", divide="ignore"):
        out = num / den
    return np.where(den > 0.0, out, default)


def bisector(z: F, mu: F, q: F, default: float) -> F:
    """First grid point at which the cumulative area reaches half the total."""
    c = np.cumsum(mu * q, axis=1)
    total = c[:, -1]
    idx = np.argmax(c >= 0.5 * total[:, None], axis=1)
    return np.where(total > 0.0, z[idx], default)


def _maxima(mu: F) -> tuple[F, NDArray[np.bool_]]:
    m = mu.max(axis=1)
    return m, mu == m[:, None]


def mom(z: F, mu: F, q: F, default: float) -> F:
    """Mean of the grid values where ``mu`` is maximal."""
    m, mask = _maxima(mu)
    out = (mask * z).sum(axis=1) / mask.sum(axis=1)
    return np.where(m > 0.0, out, default)


def som(z: F, mu: F, q: F, default: float) -> F:
    """Smallest grid value where ``mu`` is maximal."""
    m, mask = _maxima(mu)
    return np.where(m > 0.0, z[np.argmax(mask, axis=1)], default)


def lom(z: F, mu: F, q: F, default: float) -> F:
    """Largest grid value where ``mu`` is maximal."""
    m, mask = _maxima(mu)
    idx = mu.shape[1] - 1 - np.argmax(mask[:, ::-1], axis=1)
    return np.where(m > 0.0, z[idx], default)


_FUNCS = {"centroid": centroid, "bisector": bisector, "mom": mom, "som": som, "lom": lom}


def defuzzify(method: str, z: F, mu: F, q: F, default: float) -> F:
    """Dispatch to the defuzzifier named ``method`` (MATLAB's names)."""
    return _FUNCS[method](z, np.atleast_2d(mu), q, default)
