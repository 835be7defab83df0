"""Bounded fuzzing of the readers: scenario TOML, tuner TOML and MATLAB ``.fis``.

Arbitrary text and bytes, and structured mutations of valid files (a line
dropped, duplicated or cut; a token or value replaced by another type, NaN,
inf, a huge or negative number; a table replaced by a value). Whatever the
input, a reader either returns or raises one of our errors
(:class:`slungload.errors.SlungloadError`, a ``ValueError``): never another
exception. Bounded (``max_examples``) so it runs in CI in seconds; ``tools/fuzz_readers.py``
runs the same tests with many more examples and a seed of your choice.

The command-line cases go through ``main`` as a user would (``sweep --dry-run``
checks a spec and its base scenario without running it, ``fuzzy eval`` reads a
tuner): exit status 0 or 2, never a traceback, and a refusal names the file.
"""

from __future__ import annotations

import copy
import math
import os
import tomllib
from importlib import resources
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from slungload import fuzzy
from slungload.cli import main
from slungload.errors import SlungloadError
from slungload.fuzzy.fis import fis_text
from slungload.sim.scenario import load_scenario, scenario_from_dict, scenario_to_toml
from slungload.studies.sweep import SweepPlan, load_spec, spec_from_dict

_SEED = os.environ.get("SLUNGLOAD_FUZZ_SEED")  # set by tools/fuzz_readers.py
FUZZ = settings(
    max_examples=int(os.environ.get("SLUNGLOAD_FUZZ_EXAMPLES", "100")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    derandomize=_SEED is None,  # the same cases on every CI run: failures reproduce
    database=None,
)
CLI_FUZZ = settings(FUZZ, max_examples=max(10, FUZZ.max_examples // 5))
"""The command-line cases cost more per example (a parser, a scenario build)."""

PAPER_FIS = fis_text(fuzzy.paper_tuner())
PAPER_TUNER_TOML = (
    resources.files("slungload").joinpath("data", "paper_tuner.toml").read_text(encoding="utf-8")
)
PAPER_SCENARIO_TOML = (
    resources.files("slungload").joinpath("data", "paper.toml").read_text(encoding="utf-8")
)
PAPER_TUNER = tomllib.loads(PAPER_TUNER_TOML)
PAPER_SCENARIO = tomllib.loads(PAPER_SCENARIO_TOML)
SWEEP_SPEC_TOML = """\
base = "paper"
mode = "random"
samples = 20
seed = 1
seeds = "per-run"
record_traces = false
chunk_size = 4

[overrides]
duration = 20.0
disturbance = { gust_std_uav = 0.3, gust_tau = 0.5 }

[[parameter]]
field = "plant.load_mass"
low = 0.05
high = 0.5

[[parameter]]
field = "plant.cable_length"
low = 0.2
high = 1.0
distribution = "loguniform"

[[parameter]]
field = "controller.x.kp"
values = [1.5, 2.5, 3.5]

[[parameter]]
field = "seed"
low = 0
high = 1000
"""
SWEEP_SPEC = tomllib.loads(SWEEP_SPEC_TOML)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def _only_our_errors(fn, *args) -> None:
    try:
        fn(*args)
    except SlungloadError:
        pass


# ------------------------------------------------------------------ strategies
SPECIAL_NUMBERS = st.sampled_from(
    [0, -1, 1, 2**63 - 1, -(2**63), 0.0, -0.0, 1e308, -1e308, 5e-324, math.inf, -math.inf, math.nan]
)
TOML_SCALARS = st.one_of(
    st.booleans(),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    SPECIAL_NUMBERS,
    st.text(max_size=12),
    st.sampled_from(["NB", "ZO", "PB", "not NB", "-", "trimf", "gaussmf", "e", "ec", "dKp", ""]),
)
TOML_VALUES = st.recursive(
    TOML_SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=8,
)
FIS_TOKENS = st.one_of(
    st.sampled_from(
        [
            "",
            "0",
            "-1",
            "1e309",
            "nan",
            "inf",
            "-inf",
            "[",
            "]",
            "[1 2]",
            "[]",
            "'",
            "''",
            "'x'",
            ":",
            ",",
            "(",
            ")",
            "=",
            "[System]",
            "[Input9]",
            "[Rules]",
            "1.5",
            "99",
        ]
    ),
    st.text(max_size=6),
)


def _paths(data, prefix=()):
    """Every path (tuple of keys / indices) into a nested dict/list, the root first."""
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, (*prefix, i))


def _replace(data, path, value):
    out = copy.deepcopy(data)
    if not path:
        return value
    node = out
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return out


def _delete(data, path):
    out = copy.deepcopy(data)
    node = out
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]
    return out


@st.composite
def mutated(draw, base):
    """``base`` (a parsed TOML document) with one to three random changes."""
    data = base
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(data))[1:]  # not the root: a TOML document is always a table
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "delete":
            data = _delete(data, path)
        elif action == "add":
            node = data
            for p in path:
                node = node[p]
            if isinstance(node, dict):
                key = draw(st.text(max_size=8))
                data = _replace(data, (*path, key), draw(TOML_VALUES))
            elif isinstance(node, list):
                data = _replace(data, path, [*node, draw(TOML_VALUES)])
        else:
            data = _replace(data, path, draw(TOML_VALUES))
    return data


@st.composite
def mutated_lines(draw, text):
    """``text`` with one to three line-level changes: drop, duplicate, cut, retoken."""
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        if not lines:
            lines = [draw(st.text(max_size=20))]
            continue
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["drop", "dup", "cut", "token", "swap", "insert"]))
        line = lines[i]
        if action == "drop":
            del lines[i]
        elif action == "dup":
            lines.insert(i, line)
        elif action == "cut":
            lines[i] = line[: draw(st.integers(0, len(line)))]
        elif action == "token":
            parts = [p for p in _split_tokens(line)]
            if parts:
                k = draw(st.integers(0, len(parts) - 1))
                parts[k] = draw(FIS_TOKENS)
            lines[i] = "".join(parts)
        elif action == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        else:
            lines.insert(i, draw(st.text(max_size=30)))
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\r\n"]))


def _split_tokens(line: str) -> list[str]:
    """Split into runs of word characters and single other characters, keeping all."""
    out, word = [], ""
    for ch in line:
        if ch.isalnum() or ch in ".-+_":
            word += ch
        else:
            if word:
                out.append(word)
                word = ""
            out.append(ch)
    if word:
        out.append(word)
    return out


# ------------------------------------------------------------------ .fis
@FUZZ
@given(text=st.text(max_size=300))
def test_read_fis_arbitrary_text(folder, text):
    p = folder / "t.fis"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(fuzzy.read_fis, p)


@FUZZ
@given(data=st.binary(max_size=300))
def test_read_fis_arbitrary_bytes(folder, data):
    p = folder / "b.fis"
    p.write_bytes(data)
    _only_our_errors(fuzzy.read_fis, p)


@FUZZ
@given(text=mutated_lines(PAPER_FIS))
def test_read_fis_mutated_file(folder, text):
    p = folder / "m.fis"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(fuzzy.read_fis, p)


# ------------------------------------------------------------------ tuner TOML
@FUZZ
@given(text=st.text(max_size=300))
def test_tuner_toml_arbitrary_text(folder, text):
    p = folder / "t.toml"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(fuzzy.load_engine, p)
    _only_our_errors(fuzzy.load_engine, p)


@FUZZ
@given(data=st.binary(max_size=300))
def test_tuner_toml_arbitrary_bytes(folder, data):
    p = folder / "b.toml"
    p.write_bytes(data)
    _only_our_errors(fuzzy.load_engine, p)


@FUZZ
@given(text=mutated_lines(PAPER_TUNER_TOML))
def test_tuner_toml_mutated_lines(folder, text):
    p = folder / "ml.toml"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(fuzzy.load_engine, p)


@FUZZ
@given(data=mutated(PAPER_TUNER))
def test_tuner_toml_mutated_structure(data):
    _only_our_errors(fuzzy.engine_from_dict, data, "fuzz.toml")


# ------------------------------------------------------------------ scenario TOML
@FUZZ
@given(text=st.text(max_size=300))
def test_scenario_arbitrary_text(folder, text):
    p = folder / "s.toml"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(load_scenario, p)


@FUZZ
@given(data=st.binary(max_size=300))
def test_scenario_arbitrary_bytes(folder, data):
    p = folder / "sb.toml"
    p.write_bytes(data)
    _only_our_errors(load_scenario, p)


@FUZZ
@given(text=mutated_lines(PAPER_SCENARIO_TOML))
def test_scenario_mutated_lines(folder, text):
    p = folder / "sl.toml"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(load_scenario, p)


@FUZZ
@given(data=mutated(PAPER_SCENARIO))
def test_scenario_mutated_structure(data):
    try:
        s = scenario_from_dict(data, "fuzz.toml")
    except SlungloadError:
        return
    # what validates must also save and load back equal
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(s))) == s


@FUZZ
@given(data=mutated(PAPER_SCENARIO))
def test_scenario_mutated_structure_through_a_file(folder, data):
    p = folder / "sm.toml"
    try:
        text = tomli_w.dumps(data)
    except (TypeError, ValueError):
        return  # not representable in TOML (a non-table root)
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(load_scenario, p)


# ------------------------------------------------------------------ sweep specs
def _plan(spec_or_path) -> None:
    spec = load_spec(spec_or_path) if isinstance(spec_or_path, Path) else spec_or_path
    SweepPlan.from_spec(spec)


@FUZZ
@given(text=mutated_lines(SWEEP_SPEC_TOML))
def test_sweep_spec_mutated_lines(folder, text):
    p = folder / "sw.toml"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _only_our_errors(_plan, p)


@FUZZ
@given(data=mutated(SWEEP_SPEC))
def test_sweep_spec_mutated_structure(data):
    try:
        spec = spec_from_dict(data, "fuzz.toml")
    except SlungloadError:
        return
    _only_our_errors(_plan, spec)


# ------------------------------------------------------------------ the command line
def _exits_cleanly(capsys, argv, *files: Path) -> None:
    """``main(argv)`` exits 0 or 2, without a traceback; a refusal names one of ``files``."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err and "internal error" not in err, err
    if code == 2:
        assert any(str(f) in err for f in files), err


@CLI_FUZZ
@given(text=mutated_lines(PAPER_SCENARIO_TOML))
def test_cli_scenario_mutated_lines(folder, capsys, text):
    scenario = folder / "cli_s.toml"
    scenario.write_text(text, encoding="utf-8", errors="surrogatepass")
    spec = folder / "cli_sw.toml"
    spec.write_text('base = "cli_s.toml"\n')
    _exits_cleanly(capsys, ["sweep", str(spec), "--dry-run"], scenario, spec)


@CLI_FUZZ
@given(text=mutated_lines(SWEEP_SPEC_TOML))
def test_cli_sweep_spec_mutated_lines(folder, capsys, text):
    spec = folder / "cli_sw2.toml"
    spec.write_text(text, encoding="utf-8", errors="surrogatepass")
    _exits_cleanly(capsys, ["sweep", str(spec), "--dry-run"], spec)


@CLI_FUZZ
@given(text=mutated_lines(PAPER_FIS))
def test_cli_fis_mutated_lines(folder, capsys, text):
    p = folder / "cli.fis"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    _exits_cleanly(capsys, ["fuzzy", "eval", "0.5", "-1e-3", "--tuner", str(p)], p)


# ------------------------------------------------------------------ found by fuzzing
# Each was a crash (an exception other than a SlungloadError) in src/slungload/fuzzy/
# that these fuzzers found, kept as regression tests.
def _free_tuner(**changes) -> dict:
    """A one-input, one-output tuner with free-form rules, with ``changes`` applied."""
    term = {"name": "A", "mf": "trimf", "params": [-1, 0, 1]}
    data = {
        "inputs": [{"name": "e", "universe": [-1, 1], "terms": [dict(term)]}],
        "outputs": [{"name": "u", "universe": [-1, 1], "terms": [dict(term)]}],
        "rules": [{"if": {"e": "A"}, "then": {"u": "A"}}],
    }
    for path, value in changes.items():
        node = data
        keys = [int(k) if k.isdigit() else k for k in path.split("__")]
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return data


TUNER_DICT_CRASHES = [
    pytest.param(_replace(PAPER_TUNER, ("term_sets",), []), id="term_sets-a-list"),
    pytest.param(
        _replace(PAPER_TUNER, ("rule_tables", 0, "output"), {}), id="table-output-a-table"
    ),
    pytest.param(_replace(PAPER_TUNER, ("rule_tables", 0, "rows"), []), id="table-rows-a-list"),
    pytest.param(
        _replace(PAPER_TUNER, ("term_sets", "seven", "terms", 0, "mf"), []), id="mf-name-a-list"
    ),
    pytest.param(_free_tuner(rules__0__if="e"), id="rule-if-a-string"),
    pytest.param(_free_tuner(rules__0__then=3), id="rule-then-a-number"),
    pytest.param(_free_tuner(rules__0__if__e=5), id="rule-set-a-number"),
    pytest.param(_free_tuner(rules__0__weight="abc"), id="rule-weight-a-string"),
    pytest.param(_free_tuner(rules__0__weight=[]), id="rule-weight-a-list"),
    pytest.param(_free_tuner(rules__0__connective=[]), id="rule-connective-a-list"),
]


@pytest.mark.parametrize("data", TUNER_DICT_CRASHES)
def test_found_tuner_dict_crashes(data):
    with pytest.raises(SlungloadError):
        fuzzy.engine_from_dict(data, "t.toml")


def test_found_tuner_file_not_utf8(folder):
    p = folder / "latin1.toml"
    p.write_bytes(b"\x80")
    with pytest.raises(SlungloadError, match=r"latin1\.toml"):
        fuzzy.load_engine(p)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("NumInputs=2", "NumInputs=inf"),
        ("NumMFs=7", "NumMFs=1e400"),
        ("1 1, 7 1 5 (1) : 1", "1 inf, 7 1 5 (1) : 1"),
        ("1 1, 7 1 5 (1) : 1", "1 1, 7 1 5 (1) : inf"),
    ],
)
def test_found_fis_infinite_integers(folder, old, new):
    p = folder / "inf.fis"
    p.write_text(PAPER_FIS.replace(old, new, 1), encoding="utf-8")
    with pytest.raises(SlungloadError, match=r"inf\.fis:\d+"):
        fuzzy.read_fis(p)


def test_found_universe_whose_width_overflows(folder):
    text = PAPER_FIS.replace("Range=[-5 5]", "Range=[-1.7e308 1.7e308]", 1)
    p = folder / "wide.fis"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(SlungloadError, match=r"wide\.fis"):
        fuzzy.read_fis(p)


def test_found_resolution_without_bound():
    data = _replace(PAPER_TUNER, ("system", "resolution"), 10**9)
    with pytest.raises(SlungloadError, match="resolution"):
        fuzzy.engine_from_dict(data, "t.toml")


def test_found_scaled_set_error_names_the_file():
    data = _replace(PAPER_TUNER, ("inputs", 0, "universe"), [-1e308, 1e308])
    with pytest.raises(SlungloadError, match=r"^t\.toml: "):
        fuzzy.engine_from_dict(data, "t.toml")


def test_scenario_with_a_non_utf8_tuner_is_our_error(folder):
    (folder / "bin.toml").write_bytes(b"\x80\x81")
    s = folder / "uses_bin.toml"
    s.write_text('controller.kind = "fuzzy-pid"\ncontroller.tuner = "bin.toml"\n')
    with pytest.raises(SlungloadError, match=r"controller\.tuner.*not a UTF-8"):
        load_scenario(s)
