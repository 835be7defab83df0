"""MATLAB .fis files: lossless round trip, files written by others, errors naming the line."""

import pytest

from slungload.errors import FisError
from slungload.fuzzy import paper_tuner, read_fis, write_fis
from slungload.fuzzy.fis import fis_text
from tests.tolerances import FUZZY_ROUNDOFF_ATOL
from tests.unit.test_fuzzy_engine import dimmer, rich_engine

# A file in the form MATLAB's writefis produces (R2018b and later), typed by hand.
MATLAB_TIPPER = """\
[System]
Name='tipper'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='service'
Range=[0 10]
NumMFs=3
MF1='poor':'gaussmf',[1.5 0]
MF2='good':'gaussmf',[1.5 5]
MF3='excellent':'gaussmf',[1.5 10]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='rancid':'trapmf',[0 0 1 3]
MF2='delicious':'trapmf',[7 9 10 10]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=3
MF1='cheap':'trimf',[0 5 10]
MF2='average':'trimf',[10 15 20]
MF3='generous':'trimf',[20 25 30]

[Rules]
1 1, 1 (1) : 2
2 0, 2 (1) : 1
3 2, 3 (1) : 2
"""


@pytest.mark.parametrize("make", [paper_tuner, dimmer, rich_engine])
def test_round_trip_is_lossless(tmp_path, make):
    eng = make()
    p = tmp_path / "x.fis"
    write_fis(eng, p)
    back = read_fis(p, resolution=eng.resolution, centroid_rule=eng.centroid_rule)
    assert back == eng
    assert fis_text(back) == p.read_text()


def test_matlab_file_reads_and_evaluates(tmp_path):
    p = tmp_path / "tipper.fis"
    p.write_text(MATLAB_TIPPER)
    eng = read_fis(p)
    assert eng.input_names == ("service", "food") and eng.output_names == ("tip",)
    assert eng.rules[0].connective == "or" and eng.rules[1].antecedent == (2, 0)
    # service = 5 (good = 1, poor = excellent = exp(-5.56)), food = 5 (neither set):
    # rule 2 fires at 1 -> 'average' alone, a symmetric triangle: tip = 15, up to the
    # tails of rules 1 and 3 (degree exp(-25/4.5) = 0.0039 each, mirror images about 15).
    y = float(eng.evaluate([5.0, 5.0])["tip"])
    assert y == pytest.approx(15.0, abs=FUZZY_ROUNDOFF_ATOL)


def test_file_written_by_fuzzylite_reads(tmp_path):
    # fuzzylite writes a comment line and decimals in the rules ("1.000 , 3.000 (1.000) : 1").
    text = """#Code automatically generated with fuzzylite 6.0.

[System]
Name='simple-dimmer'
Type='mamdani'
Version=6.0
NumInputs=1
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='ambient'
Range=[0.000 1.000]
NumMFs=3
MF1='DARK':'trimf',[0.000 0.250 0.500]
MF2='MEDIUM':'trimf',[0.250 0.500 0.750]
MF3='BRIGHT':'trimf',[0.500 0.750 1.000]

[Output1]
Name='power'
Range=[0.000 2.000]
NumMFs=3
MF1='LOW':'trimf',[0.000 0.500 1.000]
MF2='MEDIUM':'trimf',[0.500 1.000 1.500]
MF3='HIGH':'trimf',[1.000 1.500 2.000]

[Rules]
1.000 , 3.000 (1.000) : 1
2.000 , 2.000 (1.000) : 1
3.000 , 1.000 (1.000) : 1
"""
    p = tmp_path / "dimmer.fis"
    p.write_text(text)
    eng = read_fis(p, resolution=4, centroid_rule="midpoint")
    assert eng == dimmer().replace(name="simple-dimmer")


def _bad(old, new):
    assert old in MATLAB_TIPPER
    return MATLAB_TIPPER.replace(old, new, 1)


def _line_of(text, fragment):
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


BAD = [
    ("Type='mamdani'", "Type='sugeno'", "Type='sugeno'", "only 'mamdani'"),
    ("AndMethod='min'", "AndMethod='mymin'", "AndMethod", "allowed: min, prod"),
    ("DefuzzMethod='centroid'", "DefuzzMethod='wtaver'", "DefuzzMethod", "allowed: centroid"),
    (
        "MF2='good':'gaussmf',[1.5 5]",
        "MF2='good':'pimf',[1 2 3 4]",
        "MF2='good'",
        "unknown membership function 'pimf'",
    ),
    (
        "MF2='good':'gaussmf',[1.5 5]",
        "MF2='good':'gaussmf',[0 5]",
        "MF2='good'",
        "set 'good'.*sigma > 0",
    ),
    (
        "MF2='good':'gaussmf',[1.5 5]",
        "MF2='good':'gaussmf',[1.5]",
        "MF2='good'",
        "takes 2 parameters",
    ),
    ("MF2='good':'gaussmf',[1.5 5]", "MF2='good' 'gaussmf' [1.5 5]", "MF2='good'", "expected MFk="),
    ("2 0, 2 (1) : 1", "2 0, 4 (1) : 1", "2 0, 4", "out of range for 'tip'"),
    ("2 0, 2 (1) : 1", "2 0 2 (1) : 1", "2 0 2", "expected 'i1 i2"),
    ("2 0, 2 (1) : 1", "2 0, 2 (1) : 3", "2 0, 2 (1) : 3", "connection must be 1"),
    ("2 0, 2 (1) : 1", "2 0, 2 (1.5) : 1", "2 0, 2 (1.5)", "weight must be in \\[0, 1\\]"),
    ("2 0, 2 (1) : 1", "2, 2 (1) : 1", "2, 2 (1)", "needs 2 input and 1 output"),
    ("NumRules=3", "NumRules=4", "NumRules=4", "NumRules=4 but \\[Rules\\] has 3"),
    ("Range=[0 30]", "Range=[30 0]", "[Output1]", "min < max"),
    ("[Rules]", "[Rulez]", "[Rulez]", "unknown section"),
    ("Name='food'", "Label='food'", "Label=", "unknown key 'Label'"),
    ("NumInputs=2", "NumInputs=inf", "NumInputs=inf", "NumInputs must be an integer"),
    ("NumMFs=2", "NumMFs=1e400", "NumMFs=1e400", "NumMFs must be an integer"),
    ("3 2, 3 (1) : 2", "3 inf, 3 (1) : 2", "3 inf", "must be an integer"),
    ("3 2, 3 (1) : 2", "3 2, 3 (1) : inf", "3 2, 3 (1) : inf", "must be an integer"),
    ("Range=[0 30]", "Range=[-1.7e308 1.7e308]", "[Output1]", "finite width"),
]


@pytest.mark.parametrize(("old", "new", "line_fragment", "message"), BAD)
def test_errors_name_file_and_line(tmp_path, old, new, line_fragment, message):
    text = _bad(old, new)
    p = tmp_path / "bad.fis"
    p.write_text(text)
    with pytest.raises(FisError, match=message) as info:
        read_fis(p)
    assert f"{p}:{_line_of(text, line_fragment)}:" in str(info.value)


def test_missing_section_and_unreadable(tmp_path):
    p = tmp_path / "short.fis"
    p.write_text(MATLAB_TIPPER.split("[Output1]")[0] + "[Rules]\n")
    with pytest.raises(FisError, match="no \\[Output1\\] section"):
        read_fis(p)
    with pytest.raises(FisError, match="cannot read"):
        read_fis(tmp_path / "nope.fis")


def test_text_is_matlab_shaped():
    text = fis_text(paper_tuner())
    assert "MF1='NB':'gaussmf',[0.6 -3]" in text
    assert "\n1 1, 7 1 5 (1) : 1\n" in text  # NB, NB -> dKp PB, dKi NB, dKd PS
    assert text.count("\n", text.index("[Rules]")) == 50
