"""The paper's gain tuner: its data file, set shapes, rule tables, bounds and symmetries."""

import copy
import math
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slungload.errors import ConfigError
from slungload.fuzzy import Gaussian, Triangle, load_engine, paper_tuner, save_engine
from tests.tolerances import (
    FUZZY_MF_ATOL,
    FUZZY_ROUNDOFF_ATOL,
    TUNER_BOUND_RTOL,
    TUNER_EULER_MACLAURIN_ATOL,
    TUNER_SYMMETRY_ATOL,
)

SETS = ["NB", "NM", "NS", "ZO", "PS", "PM", "PB"]
# The specified rule tables, rows e = NB..PB, columns ec = NB..PB (typed here independently
# of the shipped TOML file).
TABLES = {
    "dKp": "PB PB PM PM PS ZO ZO | PB PB PM PS PS ZO NS | PM PM PM PS ZO NS NS | "
    "PM PM PS ZO NS NM NM | PS PS ZO NS NS NM NM | PS ZO NS NM NM NM NB | ZO ZO NM NM NM NB NB",
    "dKi": "NB NB NM NM NS ZO ZO | NB NB NM NS NS ZO ZO | NB NM NS NS ZO PS PS | "
    "NM NM NS ZO PS PM PM | NM NS ZO PS PS PM PB | ZO ZO PS PS PM PB PB | ZO ZO PS PM PM PB PB",
    "dKd": "PS NS NB NB NB NM PS | PS NS NB NM NM NS ZO | ZO NS NM NM NS NS ZO | "
    "ZO NS NS NS NS NS ZO | ZO ZO ZO ZO ZO ZO ZO | PB NS PS PS PS PS PB | PB PM PM PM PS PS PB",
}
UNIVERSES = {"e": (-3, 3), "ec": (-3, 3), "dKp": (-3, 3), "dKi": (-0.5, 0.5), "dKd": (-5, 5)}


def table(name):
    return [row.split() for row in TABLES[name].split("|")]


@pytest.fixture(scope="module")
def tuner():
    return paper_tuner()


def test_structure(tuner):
    assert tuner.input_names == ("e", "ec")
    assert tuner.output_names == ("dKp", "dKi", "dKd")
    assert (tuner.and_method, tuner.or_method, tuner.implication, tuner.aggregation) == (
        "min",
        "max",
        "min",
        "max",
    )
    assert tuner.defuzzification == "centroid" and tuner.resolution == 1001
    assert len(tuner.rules) == 49
    for v in (*tuner.inputs, *tuner.outputs):
        assert v.universe == UNIVERSES[v.name]
        assert v.term_names == tuple(SETS)


@pytest.mark.parametrize("name", ["e", "ec", "dKp", "dKi", "dKd"])
def test_set_shapes(tuner, name):
    lo, hi = UNIVERSES[name]
    s = (hi - lo) / 6  # one unit of the [-3, 3] reference universe
    terms = tuner.variable(name).terms
    for k in (1, 2, 3, 4, 5):  # triangles: peaks -2..2, feet one unit either side
        assert isinstance(terms[k].mf, Triangle)
        np.testing.assert_allclose(
            terms[k].mf.params, [s * (k - 4), s * (k - 3), s * (k - 2)], rtol=0, atol=FUZZY_MF_ATOL
        )
    for k, c in ((0, lo), (6, hi)):  # Gaussians at the ends, sigma a tenth of the width
        assert isinstance(terms[k].mf, Gaussian)
        np.testing.assert_allclose(
            terms[k].mf.params, [(hi - lo) / 10, c], rtol=0, atol=FUZZY_MF_ATOL
        )


@pytest.mark.parametrize("out", ["dKp", "dKi", "dKd"])
def test_rule_tables(tuner, out):
    o = tuner.output_names.index(out)
    cells = {r.antecedent: SETS[r.consequent[o] - 1] for r in tuner.rules}
    assert all(r.weight == 1.0 and r.connective == "and" for r in tuner.rules)
    for i, row in enumerate(table(out)):
        for j, word in enumerate(row):
            assert cells[(i + 1, j + 1)] == word


def test_rule_at_a_peak_is_its_consequent(tuner):
    # At e = -1 (NS peak), ec = 1 (PS peak) the strongest rule is (NS, PS) with degree 1;
    # dKi there is ZO, dKp is ZO, so both outputs are near 0 (but not exactly: NB/PB
    # Gaussians fire everywhere a little, and neighbours clip at 0).
    y = tuner.evaluate({"e": -1.0, "ec": 1.0})
    assert abs(float(y["dKp"])) < 0.05 and abs(float(y["dKi"])) < 0.01


def _lone_end_gaussian_centroid(tuner, name):
    v = tuner.variable(name)
    lo, hi = v.universe
    z = np.linspace(lo, hi, tuner.resolution)
    q = np.ones_like(z)
    q[[0, -1]] = 0.5
    g = np.exp(-((z - hi) ** 2) / (2 * ((hi - lo) / 10) ** 2))
    return float((q * z * g).sum() / (q * g).sum())


@pytest.mark.parametrize("name", ["dKp", "dKi", "dKd"])
def test_bound_equals_half_gaussian_centroid(tuner, name):
    # Closed form of the centroid of exp(-(z-hi)^2 / 2 s^2) on [lo, hi]: hi - s sqrt(2/pi)
    # (truncated-normal mean; the far tail at 10 sigma is ~1e-23), plus the trapezoid
    # rule's Euler-Maclaurin term: the moment integrand z g has slope 1 at hi, 0 at lo,
    # so the grid moment is larger by h^2/12, the area (slopes 0) is exact to O(h^4).
    lo, hi = UNIVERSES[name]
    s = (hi - lo) / 10
    h = (hi - lo) / (tuner.resolution - 1)
    area = s * math.sqrt(math.pi / 2)
    predicted = hi - s * math.sqrt(2 / math.pi) + h**2 / 12 / area
    assert _lone_end_gaussian_centroid(tuner, name) == pytest.approx(
        predicted, abs=TUNER_EULER_MACLAURIN_ATOL
    )
    # the quoted centroids, about 2.521, 0.4202, 4.202: equal to half a unit of their last digit
    quoted, half_unit = {"dKp": (2.521, 5e-4), "dKi": (0.4202, 5e-5), "dKd": (4.202, 5e-4)}[name]
    assert abs(quoted - predicted) <= half_unit


def test_bounds_are_reached_at_the_corners(tuner):
    # e, ec = NB, NB -> dKp PB alone at degree 1; PB, PB -> dKp NB; NB, NB -> dKi NB.
    for (e, ec), name, sign in (
        ((-3, -3), "dKp", 1),
        ((3, 3), "dKp", -1),
        ((-3, -3), "dKi", -1),
        ((3, 3), "dKi", 1),
    ):
        y = float(tuner.evaluate({"e": e, "ec": ec})[name])
        assert y == pytest.approx(
            sign * _lone_end_gaussian_centroid(tuner, name), abs=FUZZY_ROUNDOFF_ATOL
        )


@settings(max_examples=300, deadline=None)
@given(e=st.floats(-4, 4), ec=st.floats(-4, 4))
def test_outputs_within_bounds_and_universes(tuner, e, ec):
    y = tuner.evaluate({"e": e, "ec": ec})
    for name in tuner.output_names:
        lo, hi = UNIVERSES[name]
        b = _lone_end_gaussian_centroid(tuner, name)
        assert lo <= float(y[name]) <= hi
        assert abs(float(y[name])) <= b * (1 + TUNER_BOUND_RTOL)


# ------------------------------------------------------------------ symmetries
# Every input set k has a mirror image 6-k (x -> -x), the same for the outputs.
# If T[6-i][6-j] = -T[i][j] for every rule (i, j) that fires at (e, ec), the point
# reflection (e, ec) -> (-e, -ec) negates the output (odd symmetry); a rule (i, j)
# fires iff both sets are nonzero there (Gaussians: everywhere; triangles: the
# open support). Transposition (e <-> ec) maps rule (i, j) to (j, i).
def _support(k, x):
    if k in (0, 6):
        return True
    return abs(x - (k - 3)) < 1.0


def _mirror(word):
    return SETS[6 - SETS.index(word)]


SYMMETRIES = {
    # name: (map of points, map of rule cells, output relation)
    "odd": (lambda e, ec: (-e, -ec), lambda i, j: (6 - i, 6 - j), _mirror),
    "transpose": (lambda e, ec: (ec, e), lambda i, j: (j, i), lambda w: w),
    "odd-transpose": (lambda e, ec: (-ec, -e), lambda i, j: (6 - j, 6 - i), _mirror),
    "ec-mirror": (lambda e, ec: (e, -ec), lambda i, j: (i, 6 - j), lambda w: w),
}


def _law_points(out, sym):
    """Grid points where the tables make symmetry ``sym`` of ``out`` exact."""
    _pmap, cmap, omap = SYMMETRIES[sym]
    t = table(out)
    broken = {
        (i, j)
        for i in range(7)
        for j in range(7)
        if t[cmap(i, j)[0]][cmap(i, j)[1]] != omap(t[i][j])
    }
    g = np.linspace(-3, 3, 121)
    pts = [
        (e, ec)
        for e in g
        for ec in g
        if not any(_support(i, e) and _support(j, ec) for (i, j) in broken)
    ]
    return broken, pts


# (dKd has no exact odd or transpose region and dKp, dKi no ec-mirror region: a
# Gaussian end set sits in a cell that breaks them, and Gaussians fire everywhere.)
APPLICABLE = [(o, s) for o in ("dKp", "dKi", "dKd") for s in SYMMETRIES if _law_points(o, s)[1]]


def test_symmetry_laws_apply_somewhere():
    assert len(APPLICABLE) >= 5


@pytest.mark.parametrize(("out", "sym"), APPLICABLE)
def test_surface_symmetries_implied_by_the_tables(tuner, out, sym):
    pmap, _cmap, omap = SYMMETRIES[sym]
    broken, pts = _law_points(out, sym)
    g = np.linspace(-3, 3, 121)
    pts = np.array(pts)
    img = np.array([pmap(e, ec) for e, ec in pts])
    y = tuner.evaluate([pts[:, 0], pts[:, 1]])[out]
    y_img = tuner.evaluate([img[:, 0], img[:, 1]])[out]
    sign = -1.0 if omap is _mirror else 1.0
    np.testing.assert_allclose(y_img, sign * y, rtol=0, atol=TUNER_SYMMETRY_ATOL)
    # and where the table breaks it, the surface does too somewhere (the law is sharp)
    if broken:
        allp = np.array([(e, ec) for e in g for ec in g])
        alli = np.array([pmap(e, ec) for e, ec in allp])
        d = (
            tuner.evaluate([alli[:, 0], alli[:, 1]])[out]
            - sign * tuner.evaluate([allp[:, 0], allp[:, 1]])[out]
        )
        assert np.abs(d).max() > 1e3 * TUNER_SYMMETRY_ATOL


def test_dki_is_odd_for_large_errors(tuner):
    # dKi's table breaks the odd symmetry only in cells (NS, PB) and (PS, NB): for
    # |e| >= 2 neither NS nor PS fires, so there dKi(-e, -ec) = -dKi(e, ec) exactly.
    rng = np.random.default_rng(5)
    e = rng.uniform(2, 3, 200) * rng.choice([-1, 1], 200)
    ec = rng.uniform(-3, 3, 200)
    a = tuner.evaluate({"e": e, "ec": ec})["dKi"]
    b = tuner.evaluate({"e": -e, "ec": -ec})["dKi"]
    np.testing.assert_allclose(b, -a, rtol=0, atol=TUNER_SYMMETRY_ATOL)


# ------------------------------------------------------------------ files
def test_shipped_file_is_the_default_and_loads_by_path(tmp_path, tuner):
    ref = resources.files("slungload").joinpath("data", "paper_tuner.toml")
    p = tmp_path / "mine.toml"
    p.write_text(ref.read_text(encoding="utf-8"), encoding="utf-8")
    assert load_engine(p) == tuner


def test_user_file_changes_the_tuner(tmp_path):
    ref = resources.files("slungload").joinpath("data", "paper_tuner.toml").read_text()
    p = tmp_path / "wide.toml"
    p.write_text(ref.replace("params = [0.6, -3.0]", "params = [1.2, -3.0]"))
    t = load_engine(p)
    assert t.variable("dKi").terms[0].mf.sigma == pytest.approx(0.2)


def test_save_and_load_round_trip(tmp_path, tuner):
    p = tmp_path / "explicit.toml"
    save_engine(tuner, p)
    back = load_engine(p)
    assert back == tuner
    data = tomllib.loads(p.read_text())
    assert len(data["rules"]) == 49


BAD = [
    ("resolution = 1001", 'resolution = "many"', "resolution must be an integer"),
    ('aggregation = "max"', 'aggregation = "mean"', "aggregation must be one of"),
    ("params = [0.6, -3.0]", "params = [-0.6, -3.0]", "term_sets.seven.terms\\[0\\].*sigma > 0"),
    (
        'mf = "trimf", params = [-3.0, -2.0, -1.0]',
        'mf = "trimf", params = [-1.0, -2.0, -3.0]',
        "set 'NM'.*a <= b <= c",
    ),
    (
        '"PB PB PM PM PS ZO ZO",  # e = NB',
        '"PB PB PM PM PS ZO XX",  # e = NB',
        "rule_tables\\[0\\].table\\[0\\] column 7: 'dKp' has no set 'XX'",
    ),
    ('"PB PB PM PM PS ZO ZO",  # e = NB', '"PB PB PM PM PS ZO",  # e = NB', "needs 7 words"),
    ('output = "dKp"', 'output = "dKx"', "unknown output 'dKx'"),
    (
        'name = "e"\nuniverse = [-3.0, 3.0]\nterms = "seven"',
        'name = "e"\nuniverse = [-3.0, 3.0]\nterms = "eight"',
        "unknown term set 'eight'",
    ),
    (
        "universe = [-0.5, 0.5]",
        "universe = [0.5, -0.5]",
        "outputs\\[1\\].universe: needs min < max",
    ),
    ("[system]", "[sytem]", "unknown keys \\['sytem'\\]"),
]


@pytest.mark.parametrize(("old", "new", "fragment"), BAD)
def test_bad_files_name_file_and_field(tmp_path, old, new, fragment):
    ref = resources.files("slungload").joinpath("data", "paper_tuner.toml").read_text()
    assert old in ref
    p = tmp_path / "bad.toml"
    p.write_text(ref.replace(old, new, 1))
    with pytest.raises(ConfigError, match=fragment) as info:
        load_engine(p)
    assert str(p) in str(info.value)


def test_unreadable_and_invalid_toml(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_engine(tmp_path / "missing.toml")
    p = tmp_path / "x.toml"
    p.write_text("[system\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_engine(p)


def test_data_file_ships_in_the_package():
    path = Path(str(resources.files("slungload").joinpath("data", "paper_tuner.toml")))
    assert path.is_file()


def _free(**over):
    term = {"name": "A", "mf": "trimf", "params": [-1, 0, 1]}
    rule = {"if": {"e": "A"}, "then": {"u": "A"}, **over}
    return {
        "inputs": [{"name": "e", "universe": [-1, 1], "terms": [dict(term)]}],
        "outputs": [{"name": "u", "universe": [-1, 1], "terms": [dict(term)]}],
        "rules": [rule],
    }


@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        ({**_free(), "term_sets": []}, "term_sets: must be a table"),
        ({**_free(), "rules": {}}, "rules: must be an array of tables"),
        (_free(weight="abc"), r"rules\[0\].weight: must be a number"),
        (_free(weight=[]), r"rules\[0\].weight: must be a number"),
        (_free(connective=[]), r"rules\[0\].connective: must be 'and' or 'or'"),
        (_free(**{"if": "e"}), r"rules\[0\].if: must be a non-empty table"),
        (_free(then=3), r"rules\[0\].then: must be a non-empty table"),
        (_free(**{"if": {"e": 5}}), r"rules\[0\].if.e: must be a string"),
    ],
)
def test_wrong_types_in_a_tuner_are_config_errors(data, fragment):
    with pytest.raises(ConfigError, match=fragment):
        load_from_dict(data)


def load_from_dict(data):
    from slungload.fuzzy import engine_from_dict

    return engine_from_dict(data, "t.toml")


def test_wrong_types_in_the_shipped_layout():
    ref = tomllib.loads(
        resources.files("slungload").joinpath("data", "paper_tuner.toml").read_text()
    )
    for path, value, fragment in (
        (("rule_tables", 0, "output"), {}, r"rule_tables\[0\].output: must be a string"),
        (("rule_tables", 0, "rows"), [], r"rule_tables\[0\].rows: must be a string"),
        (("term_sets", "seven", "terms", 0, "mf"), [], r"terms\[0\].mf: must be a string"),
        (("system", "resolution"), 10**9, "resolution must be from 3 to 100001"),
        (("inputs", 0, "universe"), [-1e308, 1e308], r"^t\.toml: inputs\[0\].universe: .*width"),
    ):
        data = copy.deepcopy(ref)
        node = data
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
        with pytest.raises(ConfigError, match=fragment):
            load_from_dict(data)


def test_non_utf8_file(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(b"name = '\xe9'\n")
    with pytest.raises(ConfigError, match=r"latin1\.toml: not a UTF-8 text file"):
        load_engine(p)
