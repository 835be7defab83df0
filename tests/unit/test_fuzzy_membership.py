"""Membership functions: hand-computed values, scikit-fuzzy's functions, properties, errors."""

import math

import numpy as np
import pytest
import skfuzzy as skf
from hypothesis import given, settings
from hypothesis import strategies as st

from slungload.errors import ConfigError
from slungload.fuzzy import (
    Bell,
    Gaussian,
    Gaussian2,
    Sigmoid,
    SShape,
    Trapezoid,
    Triangle,
    ZShape,
    make_mf,
)
from slungload.fuzzy.compiled import _mf
from tests.tolerances import FUZZY_MF_ATOL

# (function, x, hand-computed degree)
HAND = [
    (Triangle(-1.0, 0.0, 2.0), [-2.0, -1.0, -0.5, 0.0, 1.0, 2.0, 3.0], [0, 0, 0.5, 1, 0.5, 0, 0]),
    (Triangle(0.0, 0.0, 1.0), [-0.1, 0.0, 0.25, 1.0], [0, 1, 0.75, 0]),  # vertical left edge
    (
        Trapezoid(0.0, 1.0, 2.0, 4.0),
        [-1.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0],
        [0, 0.5, 1, 1, 1, 0.5, 0],
    ),
    (Gaussian(2.0, 1.0), [1.0, 3.0, -1.0], [1.0, math.exp(-0.5), math.exp(-0.5)]),
    (
        Gaussian2(1.0, 0.0, 2.0, 1.0),
        [-1.0, 0.0, 0.5, 1.0, 3.0],
        [math.exp(-0.5), 1, 1, 1, math.exp(-0.5)],
    ),
    (Bell(2.0, 3.0, 1.0), [1.0, 3.0, -1.0, 2.0], [1.0, 0.5, 0.5, 1 / (1 + 0.5**6)]),
    (Sigmoid(2.0, 1.0), [1.0, 2.0, 0.0], [0.5, 1 / (1 + math.exp(-2)), 1 / (1 + math.exp(2))]),
    (SShape(0.0, 2.0), [-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 5.0], [0, 0, 0.125, 0.5, 0.875, 1, 1]),
    (ZShape(0.0, 2.0), [-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 5.0], [1, 1, 0.875, 0.5, 0.125, 0, 0]),
]


@pytest.mark.parametrize(("mf", "x", "expected"), HAND, ids=lambda v: getattr(v, "matlab_name", ""))
def test_hand_computed_values(mf, x, expected):
    np.testing.assert_allclose(mf(np.array(x)), expected, rtol=0, atol=FUZZY_MF_ATOL)


@pytest.mark.parametrize(("mf", "x", "expected"), HAND, ids=lambda v: getattr(v, "matlab_name", ""))
def test_compiled_membership_equals_numpy(mf, x, expected):
    p = np.array([*mf.params] + [0.0] * (4 - len(mf.params)))
    xs = np.linspace(-4, 6, 2001)
    compiled = np.array([_mf(mf.code, *p, float(v)) for v in xs])
    np.testing.assert_allclose(compiled, mf(xs), rtol=0, atol=FUZZY_MF_ATOL)


def _skfuzzy(mf, x):
    """Scikit-fuzzy's function of the same name (its own parameter order)."""
    n, p = mf.matlab_name, mf.params
    return {
        "trimf": lambda: skf.trimf(x, list(p)),
        "trapmf": lambda: skf.trapmf(x, list(p)),
        "gaussmf": lambda: skf.gaussmf(x, p[1], p[0]),
        "gauss2mf": lambda: skf.gauss2mf(x, p[1], p[0], p[3], p[2]),
        "gbellmf": lambda: skf.gbellmf(x, p[0], p[1], p[2]),
        "sigmf": lambda: skf.sigmf(x, p[1], p[0]),
        "smf": lambda: skf.smf(x, p[0], p[1]),
        "zmf": lambda: skf.zmf(x, p[0], p[1]),
    }[n]()


@pytest.mark.parametrize(
    "mf", [h[0] for h in HAND if h[0].params != (0.0, 0.0, 1.0)], ids=lambda m: m.matlab_name
)
def test_against_scikit_fuzzy(mf):
    x = np.random.default_rng(3).uniform(-4.0, 6.0, 500)
    np.testing.assert_allclose(mf(x), _skfuzzy(mf, x), rtol=0, atol=FUZZY_MF_ATOL)


finite = st.floats(-100, 100, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(
    kind=st.sampled_from(
        ["trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "zmf", "smf"]
    ),
    raw=st.lists(st.floats(-10, 10, allow_nan=False), min_size=4, max_size=4),
    x=st.lists(finite, min_size=1, max_size=20),
)
def test_degrees_in_unit_interval_and_shape_kept(kind, raw, x):
    n = {
        "trimf": 3,
        "trapmf": 4,
        "gaussmf": 2,
        "gauss2mf": 4,
        "gbellmf": 3,
        "sigmf": 2,
        "zmf": 2,
        "smf": 2,
    }[kind]
    params = raw[:n]
    if kind in ("trimf", "trapmf", "zmf", "smf"):
        params = sorted(params)
        if params[0] == params[-1] or (kind in ("zmf", "smf") and params[0] == params[1]):
            params[-1] += 1.0
    elif kind == "gaussmf":
        params[0] = abs(params[0]) + 0.1
    elif kind == "gauss2mf":
        params[0], params[2] = abs(params[0]) + 0.1, abs(params[2]) + 0.1
    elif kind == "gbellmf":
        params[0], params[1] = abs(params[0]) + 0.1, abs(params[1]) + 0.1
    mf = make_mf(kind, params)
    xs = np.array(x).reshape(-1, 1)
    y = mf(xs)
    assert y.shape == xs.shape
    assert np.all((y >= 0.0) & (y <= 1.0))


@pytest.mark.parametrize(
    ("kind", "params", "fragment"),
    [
        ("trimf", [1.0, 0.0, 2.0], "a <= b <= c"),
        ("trimf", [0.0, 0.0, 0.0], "non-zero width"),
        ("trapmf", [0.0, 2.0, 1.0, 3.0], "a <= b <= c <= d"),
        ("gaussmf", [0.0, 1.0], "sigma > 0"),
        ("gaussmf", [-1.0, 1.0], "sigma > 0"),
        ("gaussmf", [float("nan"), 1.0], "finite"),
        ("gauss2mf", [1.0, 0.0, -1.0, 1.0], "sig2 > 0"),
        ("gbellmf", [0.0, 1.0, 0.0], "a > 0"),
        ("zmf", [2.0, 1.0], "a < b"),
        ("smf", [1.0, 1.0], "a < b"),
        ("trimf", [0.0, 1.0], "takes 3 parameters"),
        ("pimf", [0.0, 1.0, 2.0, 3.0], "unknown membership function"),
    ],
)
def test_bad_parameters_name_the_set(kind, params, fragment):
    with pytest.raises(ConfigError, match=fragment) as info:
        make_mf(kind, params, where="input 'e', set 'NB'")
    assert "input 'e', set 'NB'" in str(info.value)


def test_scaling_maps_shape_affinely():
    g = Gaussian(0.6, -3.0).scaled((-3.0, 3.0), (-0.5, 0.5))
    assert isinstance(g, Gaussian)
    np.testing.assert_allclose(g.params, [0.1, -0.5], rtol=0, atol=FUZZY_MF_ATOL)
    t = Triangle(-3.0, -2.0, -1.0).scaled((-3.0, 3.0), (-5.0, 5.0))
    np.testing.assert_allclose(t.params, [-5.0, -10 / 3, -5 / 3], rtol=0, atol=FUZZY_MF_ATOL)
    s = Sigmoid(2.0, 1.0).scaled((0.0, 1.0), (0.0, 2.0))
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(s(2 * x), Sigmoid(2.0, 1.0)(x), rtol=0, atol=FUZZY_MF_ATOL)
