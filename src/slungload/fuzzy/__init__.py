"""Fuzzy logic: membership functions, Mamdani engine, compiled evaluator, .fis and TOML io.

The public API::

    from slungload.fuzzy import paper_tuner
    tuner = paper_tuner()                       # the paper's gain tuner
    tuner.evaluate({"e": 0.5, "ec": -1.0})      # {'dKp': array(...), 'dKi': ..., 'dKd': ...}

See ``docs/fuzzy.md``.
"""

from slungload.fuzzy.compiled import (
    PackedEngine,
    evaluate_batch,
    evaluate_packed,
    evaluate_packed_n,
)
from slungload.fuzzy.engine import FuzzyEngine
from slungload.fuzzy.fis import read_fis, write_fis
from slungload.fuzzy.loader import load_tuner
from slungload.fuzzy.membership import (
    Bell,
    Gaussian,
    Gaussian2,
    MembershipFunction,
    Sigmoid,
    SShape,
    Trapezoid,
    Triangle,
    ZShape,
    make_mf,
)
from slungload.fuzzy.rules import Rule
from slungload.fuzzy.tuner import (
    engine_from_dict,
    engine_to_dict,
    load_engine,
    paper_tuner,
    save_engine,
)
from slungload.fuzzy.variables import Term, Variable

__all__ = [
    "Bell",
    "FuzzyEngine",
    "Gaussian",
    "Gaussian2",
    "MembershipFunction",
    "PackedEngine",
    "Rule",
    "SShape",
    "Sigmoid",
    "Term",
    "Trapezoid",
    "Triangle",
    "Variable",
    "ZShape",
    "engine_from_dict",
    "engine_to_dict",
    "evaluate_batch",
    "evaluate_packed",
    "evaluate_packed_n",
    "load_engine",
    "load_tuner",
    "make_mf",
    "paper_tuner",
    "read_fis",
    "save_engine",
    "write_fis",
]
