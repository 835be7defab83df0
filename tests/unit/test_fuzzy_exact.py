"""The exact (closed-form) centroid for triangular and trapezoidal output sets."""

import itertools

import numpy as np
import pytest

from slungload.errors import ConfigError
from slungload.fuzzy import FuzzyEngine, Rule, Term, Trapezoid, Triangle, Variable, paper_tuner
from tests.tolerances import EXACT_CENTROID_CONVERGENCE_MIN_RATIO, FUZZY_HAND_ATOL
from tests.unit.test_fuzzy_engine import _polyline_centroid, dimmer


def test_dimmer_exact_centroid_by_hand():
    # ambient 0.3: MEDIUM clipped at 0.2 and HIGH at 0.8, the polyline below
    exact = _polyline_centroid([(0.5, 0), (0.6, 0.2), (1.1, 0.2), (1.4, 0.8), (1.6, 0.8), (2.0, 0)])
    y = float(dimmer(101, "exact").evaluate([0.3])["power"])
    assert y == pytest.approx(exact, abs=FUZZY_HAND_ATOL)


def test_sum_and_prod_by_hand():
    # ambient 0.3, product implication, sum aggregation: 0.8 HIGH + 0.2 MEDIUM, two
    # scaled triangles: centroid (0.8 * 0.5 * 1.5 + 0.2 * 0.5 * 1.0) / (0.8 * 0.5 + 0.2 * 0.5)
    eng = dimmer(101, "exact").replace(implication="prod", aggregation="sum")
    y = float(eng.evaluate([0.3])["power"])
    assert y == pytest.approx((0.8 * 1.5 + 0.2 * 1.0) / 1.0, abs=FUZZY_HAND_ATOL)


def triangular_tuner(**kw):
    """The paper tuner with triangular end sets on the outputs, plus NOT and OR rules."""
    t = paper_tuner()

    def tri(v):
        lo, hi = v.universe
        s = (hi - lo) / 6
        terms = list(v.terms)
        terms[0] = Term("NB", Trapezoid(lo, lo, lo, lo + s))
        terms[-1] = Term("PB", Triangle(hi - s, hi, hi))
        return Variable(v.name, v.universe, tuple(terms))

    rules = (*t.rules, Rule((3, 0), (-4, -2, 1), 0.6), Rule((0, 5), (2, 0, -7), 0.3, "or"))
    return FuzzyEngine(
        "tri", t.inputs, tuple(tri(v) for v in t.outputs), rules, centroid_rule="exact", **kw
    )


@pytest.mark.parametrize("imp", ["min", "prod"])
@pytest.mark.parametrize("agg", ["max", "sum"])
def test_grid_centroids_converge_to_exact_at_second_order(imp, agg):
    eng = triangular_tuner(implication=imp, aggregation=agg)
    x = np.random.default_rng(0).uniform(-3.5, 3.5, (100, 2))
    exact = eng.evaluate([x[:, 0], x[:, 1]])
    diffs = []
    for res in (1001, 10001, 100001):
        grid = eng.replace(centroid_rule="trapezoid", resolution=res).evaluate([x[:, 0], x[:, 1]])
        diffs.append({k: np.abs(grid[k] - exact[k]).max() for k in exact})
    for k in exact:
        lo, hi = eng.variable(k).universe
        assert np.all((exact[k] >= lo) & (exact[k] <= hi))
        for coarse, fine in itertools.pairwise(diffs):
            assert coarse[k] / fine[k] >= EXACT_CENTROID_CONVERGENCE_MIN_RATIO, (k, diffs)


def test_exact_needs_piecewise_linear_sets_and_the_compiled_backend():
    with pytest.raises(ConfigError, match="triangular or trapezoidal output sets"):
        paper_tuner().replace(centroid_rule="exact")  # Gaussian end sets
    with pytest.raises(ConfigError, match="max or sum aggregation"):
        triangular_tuner(aggregation="probor")
    with pytest.raises(ConfigError, match="applies to centroid"):
        triangular_tuner(defuzzification="mom")
    with pytest.raises(ValueError, match="compiled backend only"):
        triangular_tuner().evaluate([0.0, 0.0], backend="numpy")
