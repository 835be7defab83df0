"""The Mamdani engine: defuzzifiers and small systems by hand, compiled vs numpy, inputs."""

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from slungload.errors import ConfigError
from slungload.fuzzy import (
    Bell,
    FuzzyEngine,
    Gaussian,
    Gaussian2,
    Rule,
    Sigmoid,
    SShape,
    Term,
    Trapezoid,
    Triangle,
    Variable,
    ZShape,
    evaluate_packed,
    evaluate_packed_n,
    make_mf,
)
from slungload.fuzzy.defuzzify import defuzzify, quadrature_weights
from tests.tolerances import FUZZY_HAND_ATOL, FUZZY_ROUNDOFF_ATOL


def _dz(method, x, mu, rule="sum", default=-99.0):
    x = np.asarray(x, float)
    return float(
        defuzzify(
            method, x, np.asarray(mu, float)[None, :], quadrature_weights(x.size, rule), default
        )[0]
    )


# ------------------------------------------------------------------ defuzzifiers
def test_centroid_sum_and_trapezoid_by_hand():
    x = [0, 1, 2, 3, 4]
    assert _dz("centroid", x, [0, 1, 1, 0.5, 0]) == pytest.approx(4.5 / 2.5, abs=FUZZY_HAND_ATOL)
    # ends carry weight: plain sum (0 + 1) / 2, trapezoid (0.5*0 + 1) / (0.5 + 1)
    assert _dz("centroid", x, [1, 1, 0, 0, 0], "sum") == pytest.approx(0.5, abs=FUZZY_HAND_ATOL)
    assert _dz("centroid", x, [1, 1, 0, 0, 0], "trapezoid") == pytest.approx(
        2 / 3, abs=FUZZY_HAND_ATOL
    )


def test_centroid_matlab_documentation_example():
    # MATLAB's defuzz page: x = -10:0.1:10; mf = trapmf(x,[-10 -8 -4 7]) -> -3.2857 (4 decimals),
    # and the exact centroid of that trapezoid is -34.5 / 10.5 = -23/7.
    x = np.round(np.arange(-100, 101) * 0.1, 12)
    mf = Trapezoid(-10, -8, -4, 7)(x)
    assert _dz("centroid", x, mf, "sum") == pytest.approx(-3.2857, abs=5e-5)
    # on a fine grid the trapezoid rule approaches the exact centroid: its error on the
    # quadratic x * mu is about 17 h^2 / 12 / 10.5 = 1.3e-7 at h = 1e-3
    fine = np.linspace(-10.0, 10.0, 20001)
    exact = _dz("centroid", fine, Trapezoid(-10, -8, -4, 7)(fine), "trapezoid")
    assert exact == pytest.approx(-23 / 7, abs=1e-6)


def test_bisector_and_maxima_by_hand():
    x = [0, 1, 2, 3, 4]
    assert _dz("bisector", x, [0, 1, 1, 1, 0]) == 2.0
    assert _dz("bisector", x, [0, 3, 1, 1, 1]) == 1.0  # half of 6 reached at x = 1
    # MATLAB Answers 368956: x = -1:0.5:1, mf = [0.1 0.8 0.8 0.8 0.1]
    x = [-1, -0.5, 0, 0.5, 1]
    mf = [0.1, 0.8, 0.8, 0.8, 0.1]
    assert _dz("mom", x, mf) == 0.0
    assert _dz("som", x, mf) == -0.5
    assert _dz("lom", x, mf) == 0.5


@pytest.mark.parametrize("method", ["centroid", "bisector", "mom", "som", "lom"])
def test_empty_set_gives_default(method):
    assert _dz(method, [0, 1, 2], [0, 0, 0]) == -99.0


# ------------------------------------------------------------- a small system
def dimmer(resolution=4, rule="midpoint"):
    """fuzzylite's built-in Mamdani example (``fuzzylite -example m``)."""
    amb = Variable(
        "ambient",
        (0.0, 1.0),
        (
            Term("DARK", Triangle(0.0, 0.25, 0.5)),
            Term("MEDIUM", Triangle(0.25, 0.5, 0.75)),
            Term("BRIGHT", Triangle(0.5, 0.75, 1.0)),
        ),
    )
    power = Variable(
        "power",
        (0.0, 2.0),
        (
            Term("LOW", Triangle(0.0, 0.5, 1.0)),
            Term("MEDIUM", Triangle(0.5, 1.0, 1.5)),
            Term("HIGH", Triangle(1.0, 1.5, 2.0)),
        ),
    )
    rules = (Rule((1,), (3,)), Rule((2,), (2,)), Rule((3,), (1,)))
    return FuzzyEngine("dimmer", (amb,), (power,), rules, resolution=resolution, centroid_rule=rule)


def _polyline_centroid(pts):
    """Exact centroid of the area under a polyline through ``pts`` (x, y)."""
    area = moment = 0.0
    for (x0, y0), (x1, y1) in itertools.pairwise(pts):
        h = x1 - x0
        area += h * (y0 + y1) / 2
        moment += h * (x0 * (2 * y0 + y1) + x1 * (y0 + 2 * y1)) / 6
    return moment / area


@pytest.mark.parametrize("backend", ["compiled", "numpy"])
def test_dimmer_by_hand_on_four_midpoints(backend):
    # ambient 0.3: DARK 0.8 -> HIGH, MEDIUM 0.2 -> MEDIUM. Midpoints 0.25, 0.75, 1.25,
    # 1.75 carry 0, 0.2, 0.5, 0.5: centroid (0.15 + 0.625 + 0.875) / 1.2 = 1.375
    # (also what fuzzylite prints with Centroid 4).
    y = dimmer().evaluate({"ambient": 0.3}, backend=backend)["power"]
    assert float(y) == pytest.approx(1.375, abs=FUZZY_HAND_ATOL)


@pytest.mark.parametrize("rule", ["trapezoid", "midpoint", "sum"])
def test_dimmer_converges_to_exact_centroid(rule):
    # aggregated set at ambient 0.3 is the polyline below (MEDIUM clipped at 0.2,
    # HIGH clipped at 0.8); all three quadratures converge to its exact centroid.
    exact = _polyline_centroid([(0.5, 0), (0.6, 0.2), (1.1, 0.2), (1.4, 0.8), (1.6, 0.8), (2.0, 0)])
    y = float(dimmer(20001, rule).evaluate([0.3])["power"])
    h = 2.0 / 20000
    # trapezoid/midpoint: second order (kinks cost ~h^2); plain sum: first order (end weights)
    bound = 10 * h**2 if rule != "sum" else 10 * h
    assert abs(y - exact) < bound


def test_no_rule_fires_gives_middle_of_universe():
    x = Variable("x", (0.0, 10.0), (Term("A", Triangle(0.0, 1.0, 2.0)),))
    out = Variable("u", (-1.0, 3.0), (Term("B", Triangle(0.0, 1.0, 2.0)),))
    eng = FuzzyEngine("gap", (x,), (out,), (Rule((1,), (1,)),))
    for backend in ("compiled", "numpy"):
        assert float(eng.evaluate([5.0], backend=backend)["u"]) == 1.0


def test_inputs_are_clipped_to_universe():
    eng = dimmer(101, "trapezoid")
    y = eng.evaluate({"ambient": np.array([-5.0, 0.0, 1.0, 7.0])})["power"]
    assert y[0] == y[1] and y[2] == y[3]


# ------------------------------------------------------- a system using everything
def rich_engine(**kw):
    a = Variable(
        "a",
        (-2.0, 2.0),
        (
            Term("N", ZShape(-1.5, 0.0)),
            Term("Z", Gaussian(0.5, 0.0)),
            Term("P", SShape(0.0, 1.5)),
            Term("W", Bell(1.0, 2.0, 0.5)),
        ),
    )
    b = Variable(
        "b",
        (0.0, 1.0),
        (
            Term("L", Trapezoid(0.0, 0.0, 0.2, 0.6)),
            Term("H", Sigmoid(10.0, 0.6)),
            Term("M", Gaussian2(0.1, 0.4, 0.2, 0.5)),
        ),
    )
    u = Variable(
        "u",
        (-1.0, 1.0),
        (
            Term("NEG", Triangle(-1.0, -1.0, 0.0)),
            Term("MID", Gaussian2(0.2, -0.1, 0.3, 0.1)),
            Term("POS", Trapezoid(0.0, 0.5, 1.0, 1.0)),
        ),
    )
    v = Variable(
        "v",
        (0.0, 5.0),
        (
            Term("S", Bell(1.0, 1.5, 1.0)),
            Term("T", SShape(2.0, 4.5)),
        ),
    )
    rules = (
        Rule((1, 1), (1, 1)),
        Rule((2, 0), (2, 0), 0.7),
        Rule((3, -2), (3, 2), 1.0, "or"),
        Rule((-4, 3), (-2, 1), 0.5),
        Rule((4, 2), (0, -2), 0.9, "or"),
        Rule((-1, -3), (1, 2)),
    )
    return FuzzyEngine("rich", (a, b), (u, v), rules, resolution=kw.pop("resolution", 257), **kw)


COMBOS = list(
    itertools.product(["min", "prod"], ["max", "probor"], ["min", "prod"], ["max", "sum", "probor"])
)


@pytest.mark.parametrize(("and_m", "or_m", "imp", "agg"), COMBOS)
@pytest.mark.parametrize("defuzz", ["centroid", "bisector", "mom", "som", "lom"])
def test_compiled_equals_numpy_for_every_operator(and_m, or_m, imp, agg, defuzz):
    eng = rich_engine(
        and_method=and_m, or_method=or_m, implication=imp, aggregation=agg, defuzzification=defuzz
    )
    rng = np.random.default_rng(7)
    x = [rng.uniform(-2.5, 2.5, 200), rng.uniform(-0.2, 1.2, 200)]
    c = eng.evaluate(x)
    n = eng.evaluate(x, backend="numpy")
    pts = np.column_stack(x)
    for o, name in enumerate(eng.output_names):
        lo, hi = eng.variable(name).universe
        assert np.all((c[name] >= lo) & (c[name] <= hi))
        if defuzz == "centroid":
            np.testing.assert_allclose(c[name], n[name], rtol=0, atol=FUZZY_ROUNDOFF_ATOL)
            continue
        # Grid-valued results jump where two grid values tie, and the two backends'
        # memberships may differ in the last ulp (exp, pow), so ties can break either
        # way: check that the compiled answer is a valid answer for the numpy set.
        z = eng.output_grids[o]
        q = quadrature_weights(z.size, eng.centroid_rule)
        acc = eng.aggregated(np.clip(pts, [-2, 0], [2, 1]), o)
        eps = FUZZY_ROUNDOFF_ATOL
        for k in range(pts.shape[0]):
            j = int(np.argmin(np.abs(z - c[name][k])))
            a = acc[k]
            if not a.max() > 0:
                assert c[name][k] == 0.5 * (lo + hi)
                continue
            near = np.flatnonzero(a >= a.max() - eps)
            if defuzz in ("som", "lom"):
                assert z[j] == c[name][k] and a[j] >= a.max() - eps
            elif defuzz == "mom":
                assert z[near].min() - eps <= c[name][k] <= z[near].max() + eps
            else:  # bisector
                cum = np.cumsum(q * a)
                assert cum[j] >= cum[-1] / 2 - eps
                assert j == 0 or cum[j - 1] < cum[-1] / 2 + eps
        assert np.mean(c[name] == n[name]) > 0.9  # and mostly the very same grid value


def test_firing_strengths_by_hand():
    eng = rich_engine()
    a, b = 0.3, 0.5
    A = [t.mf(a) for t in eng.inputs[0].terms]
    B = [t.mf(b) for t in eng.inputs[1].terms]
    expected = [
        min(A[0], B[0]),
        0.7 * A[1],
        max(A[2], 1 - B[1]),
        0.5 * min(1 - A[3], B[2]),
        0.9 * max(A[3], B[1]),
        min(1 - A[0], 1 - B[2]),
    ]
    w = eng.firing_strengths(np.array([[a, b]]))[0]
    np.testing.assert_allclose(w, expected, rtol=0, atol=FUZZY_HAND_ATOL)


def test_single_point_equals_batch_and_njit_loop():
    eng = rich_engine()
    packed = eng.compiled()
    rng = np.random.default_rng(11)
    x = np.column_stack([rng.uniform(-2, 2, 50), rng.uniform(0, 1, 50)])
    batch = eng.evaluate([x[:, 0], x[:, 1]])

    @njit
    def loop(p, x):
        out = np.empty((x.shape[0], 2))
        for k in range(x.shape[0]):
            evaluate_packed(p, x[k, 0], x[k, 1], out[k])
        return out

    got = loop(packed, x)
    single = np.empty(2)
    evaluate_packed_n(packed, x[3], single)
    for o, name in enumerate(eng.output_names):
        np.testing.assert_array_equal(got[:, o], batch[name])
        assert single[o] == batch[name][3]


def test_reused_scratch_keeps_nothing_from_the_previous_point():
    """One working array through points that fire different sets, against fresh ones.

    The per-step form reuses the aggregated set; a point that fires only the middle
    sets after one that fired the end sets must not see the end sets again.
    """
    from slungload.fuzzy import paper_tuner
    from slungload.fuzzy.compiled import engine_scratch, evaluate_packed_with

    packed = paper_tuner().compiled()

    @njit
    def reused(p, s, x, out):
        for k in range(x.shape[0]):
            evaluate_packed_with(p, s, x[k, 0], x[k, 1], out[k])

    @njit
    def fresh(p, x, out):
        for k in range(x.shape[0]):
            evaluate_packed(p, x[k, 0], x[k, 1], out[k])

    rng = np.random.default_rng(3)
    x = np.vstack([[[3.0, 3.0], [0.0, 0.0], [-3.0, 2.5], [0.2, -0.1]], rng.uniform(-3, 3, (60, 2))])
    a, b = np.empty((x.shape[0], 3)), np.empty((x.shape[0], 3))
    reused(packed, engine_scratch(packed), x, a)
    fresh(packed, x, b)
    np.testing.assert_array_equal(a, b)


def test_packed_header_points_at_the_engine_tables():
    """The flat layout read back at its offsets gives the paper tuner's own description."""
    from slungload.fuzzy import compiled as C
    from slungload.fuzzy import paper_tuner

    eng = paper_tuner()
    ints, reals = eng.compiled().ints, eng.compiled().reals
    assert (ints[C.N_IN], ints[C.N_OUT], ints[C.N_RULES], ints[C.RES]) == (2, 3, 49, 1001)
    ante = ints[ints[C.ANTE] : ints[C.ANTE] + 49 * 2].reshape(49, 2)
    cons = ints[ints[C.CONS] : ints[C.CONS] + 49 * 3].reshape(49, 3)
    for r, rule in enumerate(eng.rules):  # sets of input 1 follow the 7 of input 0
        assert tuple(ante[r]) == (rule.antecedent[0] - 1, 7 + rule.antecedent[1] - 1)
        assert tuple(cons[r]) == tuple(c - 1 for c in rule.consequent)
    assert tuple(reals[ints[C.IN_LO] : ints[C.IN_LO] + 2]) == (-3.0, -3.0)
    assert tuple(reals[ints[C.DEFAULT] : ints[C.DEFAULT] + 3]) == (0.0, 0.0, 0.0)
    par = reals[ints[C.MF_PAR] : ints[C.MF_PAR] + 14 * 4].reshape(14, 4)
    assert tuple(par[0, :2]) == (0.6, -3.0)  # e is NB: gaussmf [0.6 -3]
    assert tuple(par[10, :3]) == (-1.0, 0.0, 1.0)  # ec is ZO: trimf [-1 0 1]
    order = ints[ints[C.SLOT_ORDER] : ints[C.SLOT_ORDER] + 14]
    assert set(order[:2]) == {0, 6}  # the Gaussians NB, PB span the whole grid


def test_evaluate_packed_rejects_wrong_input_count():
    packed = dimmer().compiled()
    with pytest.raises(ValueError, match="two-input"):
        evaluate_packed(packed, 0.1, 0.2, np.empty(1))


# ------------------------------------------------------------------ input handling
def test_shapes_and_forms_of_inputs():
    eng = rich_engine()
    s = eng.evaluate({"a": 0.1, "b": 0.4})
    assert s["u"].shape == () and s["v"].shape == ()
    grid = eng.evaluate({"a": np.zeros((3, 4)), "b": np.full((3, 4), 0.4)})
    assert grid["u"].shape == (3, 4)
    assert np.all(grid["u"] == s["u"] * 0 + eng.evaluate([0.0, 0.4])["u"])
    bc = eng.evaluate([np.linspace(-1, 1, 5), 0.4])  # a scalar broadcasts
    assert bc["v"].shape == (5,)
    assert eng.evaluate([np.empty(0), np.empty(0)])["u"].shape == (0,)


@pytest.mark.parametrize(
    ("inputs", "fragment"),
    [
        ({"a": 0.0}, "missing \\['b'\\]"),
        ({"a": 0.0, "b": 0.0, "c": 1.0}, "unknown \\['c'\\]"),
        ([0.0], "expected 2 inputs"),
        ({"a": np.nan, "b": 0.0}, "NaN"),
    ],
)
def test_bad_inputs(inputs, fragment):
    with pytest.raises(ValueError, match=fragment):
        rich_engine().evaluate(inputs)


def test_engine_is_immutable_and_validated():
    eng = dimmer()
    with pytest.raises(dataclasses.FrozenInstanceError):
        eng.resolution = 5
    with pytest.raises(ConfigError, match="aggregation must be one of"):
        eng.replace(aggregation="mean")
    with pytest.raises(ConfigError, match="rule 1: set index 4"):
        eng.replace(rules=(Rule((4,), (1,)),))
    with pytest.raises(ConfigError, match="resolution"):
        eng.replace(resolution=2)


# ------------------------------------------------------------------ random engines
_MF_DRAW = {
    "trimf": lambda r: sorted(r[:3]),
    "trapmf": lambda r: sorted(r[:4]),
    "gaussmf": lambda r: [abs(r[0]) / 4 + 0.05, r[1]],
    "gbellmf": lambda r: [abs(r[0]) / 4 + 0.05, abs(r[1]) + 0.5, r[2]],
    "sigmf": lambda r: [r[0] * 4, r[1]],
    "smf": lambda r: [min(r[:2]), max(r[:2]) + 0.1],
}


@st.composite
def random_engines(draw):
    def var(name):
        n = draw(st.integers(1, 4))
        terms = []
        for k in range(n):
            kind = draw(st.sampled_from(sorted(_MF_DRAW)))
            raw = draw(st.lists(st.floats(-1.5, 1.5), min_size=4, max_size=4))
            p = _MF_DRAW[kind](raw)
            if kind in ("trimf", "trapmf") and p[0] == p[-1]:
                p[-1] += 0.5
            terms.append(Term(f"T{k}", make_mf(kind, p)))
        return Variable(name, (-1.0, 1.0), tuple(terms))

    ins = (var("a"), var("b"))
    outs = (var("u"), var("v"))
    rules = []
    for _ in range(draw(st.integers(1, 6))):
        ante = [draw(st.integers(-len(v.terms), len(v.terms))) for v in ins]
        cons = [draw(st.integers(-len(v.terms), len(v.terms))) for v in outs]
        if not any(ante):
            ante[0] = 1
        if not any(cons):
            cons[0] = 1
        rules.append(
            Rule(
                tuple(ante),
                tuple(cons),
                draw(st.floats(0, 1)),
                draw(st.sampled_from(["and", "or"])),
            )
        )
    return FuzzyEngine(
        "random",
        ins,
        outs,
        tuple(rules),
        and_method=draw(st.sampled_from(["min", "prod"])),
        or_method=draw(st.sampled_from(["max", "probor"])),
        implication=draw(st.sampled_from(["min", "prod"])),
        aggregation=draw(st.sampled_from(["max", "sum", "probor"])),
        defuzzification=draw(st.sampled_from(["centroid", "bisector", "mom", "som", "lom"])),
        resolution=draw(st.integers(3, 301)),
        centroid_rule=draw(st.sampled_from(["trapezoid", "sum", "midpoint"])),
    )


@settings(max_examples=80, deadline=None)
@given(
    eng=random_engines(),
    x=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=1, max_size=8),
)
def test_random_engines_stay_in_universe_and_single_equals_batch(eng, x):
    pts = np.array(x)
    batch = eng.evaluate([pts[:, 0], pts[:, 1]])
    packed = eng.compiled()
    out = np.empty(2)
    for k, (a, b) in enumerate(pts):
        evaluate_packed(packed, a, b, out)
        for o, name in enumerate(eng.output_names):
            assert out[o] == batch[name][k]
    for name in eng.output_names:
        lo, hi = eng.variable(name).universe
        assert np.all((batch[name] >= lo) & (batch[name] <= hi))
