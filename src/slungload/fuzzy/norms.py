"""Fuzzy operators: t-norms (AND, implication), s-norms (OR, aggregation), by MATLAB name.

========================  =====================  ===========================
role                      names                  formula
========================  =====================  ===========================
AND (t-norm)              ``min``, ``prod``      min(a, b), a b
OR (s-norm)               ``max``, ``probor``    max(a, b), a + b - a b
implication               ``min``, ``prod``      min(w, mu), w mu
aggregation               ``max``, ``sum``,      max, a + b (MATLAB's sum,
                          ``probor``             unbounded), a + b - a b
========================  =====================  ===========================
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["AGGREGATION", "AND_METHODS", "IMPLICATION", "OR_METHODS", "method_code"]

Op = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def _probor(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return a + b - a * b


AND_METHODS: dict[str, Op] = {"min": np.minimum, "prod": np.multiply}
OR_METHODS: dict[str, Op] = {"max": np.maximum, "probor": _probor}
IMPLICATION: dict[str, Op] = {"min": np.minimum, "prod": np.multiply}
AGGREGATION: dict[str, Op] = {"max": np.maximum, "sum": np.add, "probor": _probor}
DEFUZZIFIERS: tuple[str, ...] = ("centroid", "bisector", "mom", "som", "lom")
CENTROID_RULES: tuple[str, ...] = ("trapezoid", "sum", "midpoint", "exact")

# Integer codes of the compiled evaluator.
_CODES = {
    "and": {"min": 0, "prod": 1},
    "or": {"max": 0, "probor": 1},
    "implication": {"min": 0, "prod": 1},
    "aggregation": {"max": 0, "sum": 1, "probor": 2},
    "defuzzification": {name: i for i, name in enumerate(DEFUZZIFIERS)},
    "centroid_rule": {name: i for i, name in enumerate(CENTROID_RULES)},
}


def method_code(role: str, name: str) -> int:
    """Integer code of operator ``name`` in ``role`` for the compiled evaluator."""
    return _CODES[role][name]
