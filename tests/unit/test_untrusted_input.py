"""Files from strangers: bounded readers, honest messages, the command line's edge cases.

Each case is a file a stranger could send (a ``.fis`` that says two things, a count
of sets that would fill the memory, a tuner of the wrong shape, a value a megabyte
long) and the exact refusal :doc:`docs/errors.md` lists for it.
"""

from __future__ import annotations

import pytest

from slungload import fuzzy
from slungload.cli import main
from slungload.errors import FisError, SlungloadError, shown
from slungload.fuzzy.fis import MAX_RULES, MAX_SETS, MAX_VARIABLES, fis_text
from slungload.sim.scenario import load_scenario

PAPER_FIS = fis_text(fuzzy.paper_tuner())


def _lineno(text: str, fragment: str, nth: int = 1) -> int:
    found = [i for i, line in enumerate(text.splitlines(), start=1) if line == fragment]
    return found[nth - 1]


# ----------------------------------------------------------------- .fis duplicate keys
@pytest.mark.parametrize(
    ("after", "line", "where"),
    [
        ("Range=[-3 3]", "Range=[-1 1]", "[Input1]: key 'Range'"),
        ("DefuzzMethod='centroid'", "DefuzzMethod='bisector'", "[System]: key 'DefuzzMethod'"),
        ("MF1='NB':'gaussmf',[0.6 -3]", "MF1='NB':'trimf',[-3 -3 -2]", "[Input1]: key 'MF1'"),
    ],
)
def test_fis_duplicate_key_is_refused_naming_file_section_and_key(tmp_path, after, line, where):
    # MATLAB keeps the last of two equal keys; the answer would change silently
    text = PAPER_FIS.replace(after, f"{after}\n{line}", 1)
    p = tmp_path / "dup.fis"
    p.write_text(text, encoding="utf-8")
    first = _lineno(text, after)
    with pytest.raises(FisError) as exc:
        fuzzy.read_fis(p)
    assert str(exc.value) == (f"{p}:{first + 1}: {where} appears twice (first at line {first})")


@pytest.mark.parametrize("section", ["[System]", "[Rules]"])
def test_fis_section_given_twice_is_refused(tmp_path, section):
    text = PAPER_FIS + f"\n{section}\n"
    p = tmp_path / "twice.fis"
    p.write_text(text, encoding="utf-8")
    first, second = _lineno(text, section), _lineno(text, section, 2)
    with pytest.raises(FisError) as exc:
        fuzzy.read_fis(p)
    assert str(exc.value) == (
        f"{p}:{second}: {section}: the section appears twice (first at line {first})"
    )


def test_fis_duplicate_key_from_the_command_line(tmp_path, capsys):
    p = tmp_path / "dup.fis"
    p.write_text(PAPER_FIS.replace("Range=[-3 3]", "Range=[-3 3]\nRange=[-1 1]", 1))
    assert main(["fuzzy", "eval", "0.1", "0.2", "--tuner", str(p)]) == 2
    err = capsys.readouterr().err
    assert f"{p}:17: [Input1]: key 'Range' appears twice" in err and "Traceback" not in err


# ----------------------------------------------------------------- .fis counts bounded
@pytest.mark.parametrize(
    ("old", "new", "what", "most"),
    [
        ("NumMFs=7", "NumMFs=1e20", "NumMFs", MAX_SETS),
        ("NumMFs=7", "NumMFs=100000000", "NumMFs", MAX_SETS),
        ("NumMFs=7", "NumMFs=-3", "NumMFs", MAX_SETS),
        ("NumInputs=2", "NumInputs=1e18", "NumInputs", MAX_VARIABLES),
        ("NumOutputs=3", "NumOutputs=65", "NumOutputs", MAX_VARIABLES),
        ("NumRules=49", "NumRules=1e9", "NumRules", MAX_RULES),
    ],
)
def test_fis_counts_are_bounded_before_anything_is_built(tmp_path, old, new, what, most):
    p = tmp_path / "big.fis"
    p.write_text(PAPER_FIS.replace(old, new, 1), encoding="utf-8")
    line = _lineno(PAPER_FIS, old)
    value = new.split("=")[1]
    with pytest.raises(FisError) as exc:
        fuzzy.read_fis(p)
    assert str(exc.value) == f"{p}:{line}: {what} must be between 0 and {most}, got '{value}'"


def test_fis_with_1e20_sets_exits_2_from_the_command_line(tmp_path, capsys):
    p = tmp_path / "big.fis"
    p.write_text(PAPER_FIS.replace("NumMFs=7", "NumMFs=1e20", 1), encoding="utf-8")
    assert main(["fuzzy", "eval", "0", "0", "--tuner", str(p)]) == 2
    assert "NumMFs must be between 0 and 100" in capsys.readouterr().err


def test_more_rule_lines_than_the_bound_are_refused(tmp_path):
    rule = PAPER_FIS.splitlines()[-1]
    p = tmp_path / "rules.fis"
    p.write_text(PAPER_FIS + "\n".join([rule] * MAX_RULES) + "\n", encoding="utf-8")
    with pytest.raises(FisError, match=rf"more than {MAX_RULES} rules"):
        fuzzy.read_fis(p)


# ----------------------------------------------------------------- tuner of the wrong shape
ONE_BY_ONE = """\
[[inputs]]
name = "e"
universe = [-1, 1]
terms = [{name = "A", mf = "trimf", params = [-1, 0, 1]}]
[[outputs]]
name = "u"
universe = [-1, 1]
terms = [{name = "A", mf = "trimf", params = [-1, 0, 1]}]
[[rules]]
if = {e = "A"}
then = {u = "A"}
"""


def test_tuner_of_the_wrong_shape_names_the_scenario_field_and_tuner_file(tmp_path, capsys):
    (tmp_path / "t1.toml").write_text(ONE_BY_ONE)
    s = tmp_path / "s.toml"
    s.write_text('[controller]\nkind = "fuzzy-pid"\ntuner = "t1.toml"\n')
    expected = (
        f"{s}: field 'controller.tuner': {tmp_path / 't1.toml'}: a tuner needs 2 inputs "
        "(e, ec) and 3 outputs (dKp, dKi, dKd); got inputs ('e',) and outputs ('u',)"
    )
    with pytest.raises(SlungloadError) as exc:
        load_scenario(s)
    assert str(exc.value) == expected
    assert main(["run", str(s), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == f"slungload run: error: {expected}\n"
    assert not (tmp_path / "o").exists()


# ----------------------------------------------------------------- values shown bounded
def test_shown_cuts_a_long_value_and_says_how_long_it_was():
    assert shown([1, 2]) == "[1, 2]"
    assert shown("x" * 80) == repr("x" * 80)[:50] + "... (82 characters)"
    long = list(range(200_000))
    assert shown(long) == repr(long)[:50] + f"... ({len(repr(long)):,} characters)"


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("name = [{big}]\n", "name"),
        ('seed = "{big}"\n', "seed"),
        ("[plant]\nload_mass = [{big}]\n", "plant.load_mass"),
    ],
)
def test_a_megabyte_value_is_echoed_in_one_short_line(tmp_path, capsys, text, field):
    big = ", ".join(["0"] * 200_000)
    s = tmp_path / "s.toml"
    s.write_text(text.format(big=big))
    assert main(["run", str(s), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"field '{field}'" in err and len(err) < 400, err[:400]


def test_an_offending_fis_line_is_echoed_cut(tmp_path):
    p = tmp_path / "long.fis"
    p.write_text(PAPER_FIS.replace("Range=[-3 3]", "Range=[-3 3]\n" + "x" * 10**6, 1))
    with pytest.raises(FisError) as exc:
        fuzzy.read_fis(p)
    assert "expected key=value" in str(exc.value) and len(str(exc.value)) < 300


# ----------------------------------------------------------------- fuzzy eval negatives
@pytest.mark.parametrize("values", [["-1e-3", "0.5"], ["-.5e+1", "-2"], ["-1E2", "-0.25"]])
def test_fuzzy_eval_reads_negative_numbers_with_exponents(capsys, values):
    assert main(["fuzzy", "eval", *values]) == 0
    # the values reach the engine as the numbers typed (not dropped as options)
    want = fuzzy.paper_tuner().evaluate([float(v) for v in values])
    names = fuzzy.paper_tuner().output_names
    assert capsys.readouterr().out == "".join(f"{n} = {float(want[n]):.12g}\n" for n in names)


def test_a_study_switching_to_fuzzy_pid_checks_the_tuner_before_it_runs(tmp_path, capsys):
    # the scenario flies PID, so loading it reads no tuner; compare flies fuzzy PID too
    (tmp_path / "t1.toml").write_text(ONE_BY_ONE)
    s = tmp_path / "s.toml"
    s.write_text('[controller]\nkind = "pid"\ntuner = "t1.toml"\n')
    scenario = load_scenario(s)
    with pytest.raises(SlungloadError) as exc:
        scenario.with_controller("fuzzy-pid", str(s))
    assert str(exc.value).startswith(
        f"{s}: field 'controller.tuner': {tmp_path / 't1.toml'}: a tuner needs 2 inputs"
    )
    assert main(["compare", str(s), "--out", str(tmp_path / "o"), "--no-ablation"]) == 2
    err = capsys.readouterr().err
    assert f"field 'controller.tuner': {tmp_path / 't1.toml'}: a tuner needs 2 inputs" in err
    assert not (tmp_path / "o").exists()
