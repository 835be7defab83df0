"""The error contract (docs/errors.md): every bad input, on the command line and in Python.

Each case is a file (or files) written to a temporary folder and a command line.
On the command line: exit status 2, one or two lines on stderr naming the file,
the field (or line) and what is allowed, and no traceback. Through the Python
API: a :class:`slungload.errors.SlungloadError` (a ``ValueError``) with the
same words.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

import pytest

from slungload import fuzzy
from slungload._io import atomic_folder, check_output_folder
from slungload.cli import main
from slungload.errors import ConfigError, FisError, OutputError, SlungloadError
from slungload.fuzzy.fis import fis_text
from slungload.sim.scenario import load_scenario
from slungload.studies.work import Work

PAPER_FIS = fis_text(fuzzy.paper_tuner())
PAPER_TUNER_TOML = (
    resources.files("slungload").joinpath("data", "paper_tuner.toml").read_text(encoding="utf-8")
)
FUZZY = 'controller.kind = "fuzzy-pid"\n'


def _fis(old: str, new: str) -> str:
    assert old in PAPER_FIS, old
    return PAPER_FIS.replace(old, new, 1)


def _tuner(old: str, new: str) -> str:
    assert old in PAPER_TUNER_TOML, old
    return PAPER_TUNER_TOML.replace(old, new, 1)


# (id, files {name: text}, scenario file name, words the message must hold)
SCENARIO_CASES = [
    (
        "unknown key",
        {"s.toml": "[plant]\nmass = 1.0\n"},
        [
            "plant.mass",
            "unknown key",
            "uav_mass (UAV body mass M, kg); load_mass (load mass m, kg)",
        ],
    ),
    ("misspelt key", {"s.toml": "[limits]\ntilt_mx = 0.3\n"}, ["limits.tilt_mx", "tilt_max"]),
    ("unknown top key", {"s.toml": "durations = 3.0\n"}, ["durations", "did you mean 'duration'"]),
    (
        "string for number",
        {"s.toml": '[plant]\nuav_mass = "1.8"\n'},
        ["plant.uav_mass", "must be a number"],
    ),
    (
        "bool for number",
        {"s.toml": "[plant]\ncable_length = true\n"},
        ["plant.cable_length", "must be a number"],
    ),
    (
        "number for bool",
        {"s.toml": "[controller]\nswing_enabled = 1\n"},
        ["swing_enabled", "true or false"],
    ),
    ("float seed", {"s.toml": "seed = 1.5\n"}, ["seed", "whole number"]),
    ("negative seed", {"s.toml": "seed = -1\n"}, ["seed", "greater than or equal to 0"]),
    ("table for number", {"s.toml": "[duration]\nx = 1\n"}, ["duration", "number"]),
    ("number for table", {"s.toml": "plant = 3\n"}, ["plant", "must be a table"]),
    ("nan", {"s.toml": "[plant]\nload_mass = nan\n"}, ["plant.load_mass", "finite"]),
    ("inf", {"s.toml": "duration = inf\n"}, ["duration", "finite"]),
    (
        "nan in a vector",
        {"s.toml": '[trajectory]\nkind = "hover"\nposition = [0, 0, nan]\n'},
        ["trajectory.position.2", "finite"],
    ),
    (
        "short vector",
        {"s.toml": '[trajectory]\nkind = "hover"\nposition = [0, 0]\n'},
        ["trajectory.position", "too few values"],
    ),
    (
        "long vector",
        {"s.toml": '[trajectory]\nkind = "hover"\nposition = [0, 0, 1, 2]\n'},
        ["trajectory.position", "at most 3"],
    ),
    (
        "zero mass",
        {"s.toml": "[plant]\nuav_mass = 0.0\n"},
        ["plant.uav_mass", "greater than 0"],
    ),
    (
        "negative load mass",
        {"s.toml": "[plant]\nload_mass = -0.2\n"},
        ["plant.load_mass", "greater than 0"],
    ),
    (
        "negative cable",
        {"s.toml": "[plant]\ncable_length = -0.3\n"},
        ["plant.cable_length", "greater than 0"],
    ),
    (
        "zero inertia",
        {"s.toml": "[plant]\ninertia_z = 0\n"},
        ["plant.inertia_z", "greater than 0"],
    ),
    ("zero time step", {"s.toml": "[simulation]\ndt = 0.0\n"}, ["simulation.dt", "greater than 0"]),
    (
        "time step below its bound",
        {"s.toml": "[simulation]\ndt = 1e-300\n"},
        ["simulation.dt", "must be at least 1e-06 s", "got 1e-300"],
    ),
    (
        "more plant steps than the limit",
        {"s.toml": "duration = 300.0\n[simulation]\ndt = 1e-6\n"},
        ["simulation.dt", "3e+08 plant steps", "the limit is 1e+08", "lengthen dt"],
    ),
    (
        "inner period so small the ratio overflows",
        {"s.toml": "[controller]\ninner_period = 5e-324\n"},
        ["controller.outer_period", "whole multiple", "5e-324"],
    ),
    (
        "gravity below its bound",
        {"s.toml": "[plant]\ngravity = 1e-300\n"},
        ["plant.gravity", "greater than or equal to 0.001"],
    ),
    (
        "a record larger than the memory limit",
        {"s.toml": "duration = 10000.0\n"},
        ["duration", "1e+07 samples", "10.4 GB", "the limit is 4 GB", "lengthen controller"],
    ),
    (
        "a duration whose sample count overflows",
        {"s.toml": "duration = 1e306\n"},
        ["duration", "inf samples", "the limit is 4 GB"],
    ),
    ("negative duration", {"s.toml": "duration = -1.0\n"}, ["duration", "greater than 0"]),
    (
        "duration not a whole number of periods",
        {"s.toml": "duration = 1.0005\n"},
        ["duration", "whole multiple", "inner_period"],
    ),
    ("absurd duration", {"s.toml": "duration = 1e9\n"}, ["duration", "samples", "the limit is"]),
    (
        "control period not a multiple of dt",
        {"s.toml": "[simulation]\ndt = 0.0007\n"},
        ["controller.inner_period", "whole multiple", "simulation.dt"],
    ),
    (
        "outer period not a multiple",
        {"s.toml": "[controller]\nouter_period = 0.0015\n"},
        ["controller.outer_period", "whole multiple", "inner_period"],
    ),
    (
        "thrust limit below hover",
        {"s.toml": "[limits]\nthrust_max_ratio = 0.5\n"},
        ["limits.thrust_max_ratio", "greater than 1"],
    ),
    (
        "tilt limit past 90 deg",
        {"s.toml": "[limits]\ntilt_max_deg = 95\n"},
        ["limits.tilt_max", "below 90 deg", "95 deg"],
    ),
    (
        "zero output limit",
        {"s.toml": "[controller.x]\noutput_limit = 0.0\n"},
        ["controller.x.output_limit", "greater than 0"],
    ),
    (
        "degrees as text",
        {"s.toml": '[limits]\ntilt_max_deg = "35"\n'},
        ["limits.tilt_max_deg", "degrees"],
    ),
    (
        "rad and deg",
        {"s.toml": "[initial]\nalpha = 0.1\nalpha_deg = 3\n"},
        ["initial.alpha", "not both"],
    ),
    (
        "initial swing beyond its limit",
        {"s.toml": "[initial]\nbeta_deg = 88\n"},
        ["initial.beta", "beta_max"],
    ),
    (
        "initial tilt beyond its limit",
        {"s.toml": "[initial]\ntheta_deg = 86\n"},
        ["initial.theta", "attitude_max"],
    ),
    (
        "unknown controller",
        {"s.toml": '[controller]\nkind = "lqx"\n'},
        [
            "controller.kind",
            "'pid', 'fuzzy-pid', 'lqr', 'adrc', 'geometric', 'mpc' or 'python'",
            "lqx",
        ],
    ),
    # the baselines' tables (docs/controllers/): checked on load like every table
    ("lqr unknown weight", {"s.toml": "[lqr]\nswng = 1.0\n"}, ["lqr.swng", "'swing'"]),
    (
        "lqr zero input weight",
        {"s.toml": "[lqr]\nthrust = 0.0\n"},
        ["lqr.thrust", "must be greater than 0"],
    ),
    (
        "adrc negative bandwidth",
        {"s.toml": "[adrc]\ntilt_wo = -1.0\n"},
        ["adrc.tilt_wo", "must be greater than 0"],
    ),
    (
        "geometric cable loop frequency",
        {"s.toml": "[geometric]\ncable_frequency = 0\n"},
        ["geometric.cable_frequency", "greater than 0"],
    ),
    (
        "geometric gains too short",
        {"s.toml": "[geometric]\nkx = [1.0, 2.0]\n"},
        ["geometric.kx", "too few values"],
    ),
    (
        "mpc horizon",
        {"s.toml": "[mpc]\nhorizon = 0\n"},
        ["mpc.horizon", "greater than or equal to 1"],
    ),
    ("mpc fractional horizon", {"s.toml": "[mpc]\nhorizon = 2.5\n"}, ["mpc.horizon", "whole"]),
    (
        "mpc period",
        {"s.toml": '[controller]\nkind = "mpc"\n[mpc]\nperiod = 0.0015\n'},
        ["mpc.period", "whole multiple of controller.inner_period"],
    ),
    (
        "mpc disturbance time constant below the period",
        {"s.toml": '[controller]\nkind = "mpc"\n[mpc]\ndisturbance_time_constant = 0.01\n'},
        ["mpc.disturbance_time_constant", "0 (off) or at least mpc.period (0.05 s)"],
    ),
    (
        "mpc negative disturbance time constant",
        {"s.toml": "[mpc]\ndisturbance_time_constant = -1\n"},
        ["mpc.disturbance_time_constant", "greater than or equal to 0"],
    ),
    (
        "unknown shaper",
        {"s.toml": '[shaper]\nkind = "zz"\n'},
        ["shaper.kind", "'none', 'zv', 'zvd' or 'ei'"],
    ),
    (
        "shaper damping",
        {"s.toml": "[shaper]\ndamping = 1.0\n"},
        ["shaper.damping", "less than 1"],
    ),
    (
        "channel kind under a baseline",
        {"s.toml": '[controller]\nkind = "lqr"\n[controller.z]\nkind = "pid"\n'},
        ["controller.z.kind", "applies to the cascade", "'lqr'"],
    ),
    (
        "unknown channel controller",
        {"s.toml": '[controller.z]\nkind = "mpc"\n'},
        ["controller.z.kind", "fuzzy-pid"],
    ),
    (
        "unknown trajectory",
        {"s.toml": '[trajectory]\nkind = "spiral"\n'},
        ["trajectory.kind", "spiral", "helix, hover, step, figure8, waypoints"],
    ),
    (
        "key of another trajectory",
        {"s.toml": '[trajectory]\nkind = "hover"\nradius = 2.0\n'},
        ["trajectory.radius", "unknown key", "position"],
    ),
    (
        "no waypoints",
        {"s.toml": '[trajectory]\nkind = "waypoints"\npoints = []\n'},
        ["trajectory.points", "at least 1"],
    ),
    (
        "unknown integrator",
        {"s.toml": '[simulation]\nintegrator = "euler"\n'},
        ["simulation.integrator", "'rk4' or 'solve_ivp'"],
    ),
    (
        "integrator the engine lacks",
        {"s.toml": '[simulation]\nintegrator = "solve_ivp"\n'},
        ["simulation", 'engine = "python"'],
    ),
    (
        "unknown engine",
        {"s.toml": '[simulation]\nengine = "gpu"\n'},
        ["simulation.engine", "'compiled' or 'python'"],
    ),
    (
        "unknown slack policy",
        {"s.toml": '[simulation]\non_slack = "ignore"\n'},
        ["simulation.on_slack", "'flag' or 'stop'"],
    ),
    ("base_dir in a file", {"s.toml": 'base_dir = "/"\n'}, ["base_dir", "unknown key"]),
    # files of earlier versions: the paper's symbols as keys, refused with what to rename
    (
        "a paper symbol as a key",
        {"s.toml": "[plant]\nL = 1.0\n"},
        ["field 'plant'", "rename L -> arm_length", "the cable length is cable_length"],
    ),
    (
        "several symbols",
        {"s.toml": "[plant]\nM = 1.0\nl = 0.5\n"},
        ["rename M -> uav_mass (UAV body mass M, kg)", "l -> cable_length (cable length l"],
    ),
    (
        "a symbol in the nominal model",
        {"s.toml": "[controller.nominal]\nm = 0.3\n"},
        ["field 'controller.nominal'", "rename m -> load_mass"],
    ),
    ("malformed toml", {"s.toml": "duration = = 3\n"}, ["malformed TOML", "line 1"]),
    ("not utf-8", {"s.toml": b"name = '\xff\xfe'\n"}, ["cannot read scenario file"]),
    ("missing file", {}, ["no such scenario file", "paper"]),
    ("folder as file", {"s.toml/x": ""}, ["cannot read scenario file"]),
    # the fuzzy tuner a scenario names is read on load: its errors name both files
    (
        "tuner missing",
        {"s.toml": FUZZY + 'controller.tuner = "nope.fis"\n'},
        ["controller.tuner", "nope.fis", "no such file"],
    ),
    (
        "tuner of unknown type",
        {"s.toml": FUZZY + 'controller.tuner = "t.json"\n', "t.json": "{}"},
        ["controller.tuner", ".toml", ".fis"],
    ),
    (
        "fis malformed",
        {"s.toml": FUZZY + 'controller.tuner = "t.fis"\n', "t.fis": "[System]\nName='x'\n"},
        ["controller.tuner", "t.fis", "lacks Type"],
    ),
    (
        "fis unknown section",
        {"s.toml": FUZZY + 'controller.tuner = "t.fis"\n', "t.fis": _fis("[Rules]", "[Rulez]")},
        ["t.fis:", "unknown section", "[Rules]"],
    ),
    (
        "fis sugeno",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.fis"\n',
            "t.fis": _fis("Type='mamdani'", "Type='sugeno'"),
        },
        ["t.fis:3", "only 'mamdani'"],
    ),
    (
        "fis params out of order",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.fis"\n',
            "t.fis": _fis("MF2='NM':'trimf',[-3 -2 -1]", "MF2='NM':'trimf',[-1 -2 -3]"),
        },
        ["t.fis:19", "a <= b <= c"],
    ),
    (
        "fis universe reversed",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.fis"\n',
            "t.fis": _fis("Range=[-3 3]", "Range=[3 -3]"),
        },
        ["t.fis", "min < max"],
    ),
    (
        "fis rule index out of range",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.fis"\n',
            "t.fis": _fis("1 1, 7 1 5 (1) : 1", "1 9, 7 1 5 (1) : 1"),
        },
        ["t.fis:", "out of range", "1..7"],
    ),
    (
        "fis rule count",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.fis"\n',
            "t.fis": _fis("NumRules=49", "NumRules=48"),
        },
        ["t.fis:7", "NumRules=48", "49 rules"],
    ),
    (
        "fis unknown mf",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.fis"\n',
            "t.fis": _fis("'NM':'trimf'", "'NM':'cosmf'"),
        },
        ["t.fis:19", "cosmf", "allowed: trimf"],
    ),
    (
        "toml tuner malformed",
        {"s.toml": FUZZY + 'controller.tuner = "t.toml"\n', "t.toml": "[system\n"},
        ["controller.tuner", "t.toml", "not valid TOML"],
    ),
    (
        "tuner table too short",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.toml"\n',
            "t.toml": _tuner('  "ZO ZO NM NM NM NB NB",  # e = PB\n', ""),
        },
        ["t.toml", "rule_tables[0].table", "needs 7 rows"],
    ),
    (
        "tuner row too long",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.toml"\n',
            "t.toml": _tuner('"PB PB PM PM PS ZO ZO"', '"PB PB PM PM PS ZO ZO ZO"'),
        },
        ["rule_tables[0].table[0]", "needs 7 words"],
    ),
    (
        "tuner unknown label",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.toml"\n',
            "t.toml": _tuner('"PB PB PM PM PS ZO ZO"', '"PB PB PM PM PS ZO XL"'),
        },
        ["rule_tables[0].table[0] column 7", "no set 'XL'", "NB, NM"],
    ),
    (
        "tuner params out of order",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.toml"\n',
            "t.toml": _tuner("params = [-3.0, -2.0, -1.0]", "params = [-1.0, -2.0, -3.0]"),
        },
        ["t.toml", "term_sets.seven.terms[1]", "a <= b <= c"],
    ),
    (
        "tuner universe reversed",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.toml"\n',
            "t.toml": _tuner(
                'name = "dKd"\nuniverse = [-5.0, 5.0]', 'name = "dKd"\nuniverse = [5.0, -5.0]'
            ),
        },
        ["outputs[2].universe", "min < max"],
    ),
    (
        "tuner unknown key",
        {
            "s.toml": FUZZY + 'controller.tuner = "t.toml"\n',
            "t.toml": _tuner("[system]\n", "[system]\nspeed = 3\n"),
        },
        ["t.toml", "system", "speed", "allowed"],
    ),
]


def _write(tmp: Path, files: dict[str, str | bytes]) -> None:
    for name, text in files.items():
        p = tmp / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text, encoding="utf-8")


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _assert_contract(code: int, err: str, words: list[str]) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert 1 <= len(lines) <= 2, err
    for w in words:
        assert w in err, (w, err)


@pytest.mark.parametrize(
    ("files", "words"), [c[1:] for c in SCENARIO_CASES], ids=[c[0] for c in SCENARIO_CASES]
)
def test_bad_scenario_on_the_command_line(tmp_path, capsys, files, words):
    _write(tmp_path, files)
    scenario = tmp_path / "s.toml"
    out = tmp_path / "out"
    code, _, err = _run(["run", str(scenario), "--out", str(out)], capsys)
    _assert_contract(code, err, [str(scenario), *words])
    assert err.startswith("slungload run: error: ")
    assert not out.exists()


@pytest.mark.parametrize(
    ("files", "words"), [c[1:] for c in SCENARIO_CASES], ids=[c[0] for c in SCENARIO_CASES]
)
def test_bad_scenario_through_the_api(tmp_path, files, words):
    _write(tmp_path, files)
    scenario = tmp_path / "s.toml"
    with pytest.raises(SlungloadError) as info:
        load_scenario(scenario)
    assert isinstance(info.value, ValueError)
    msg = str(info.value)
    assert msg.startswith(str(scenario)), msg
    for w in words:
        assert w in msg, (w, msg)


# the tuner on its own: ``slungload fuzzy ...`` and fuzzy.read_fis / fuzzy.load_engine(path)
TUNER_CASES = [c for c in SCENARIO_CASES if "controller.tuner" in str(c[1].get("s.toml", ""))]


@pytest.mark.parametrize(
    ("files", "words"), [c[1:] for c in TUNER_CASES], ids=[c[0] for c in TUNER_CASES]
)
def test_bad_tuner_on_the_command_line(tmp_path, capsys, files, words):
    _write(tmp_path, files)
    name = next((n for n in files if n != "s.toml"), "nope.fis")
    code, _, err = _run(["fuzzy", "eval", "0.5", "0.5", "--tuner", str(tmp_path / name)], capsys)
    words = [w for w in words if w != "controller.tuner" and "no such file" not in w]
    _assert_contract(code, err, words)


@pytest.mark.parametrize(
    ("files", "words"), [c[1:] for c in TUNER_CASES], ids=[c[0] for c in TUNER_CASES]
)
def test_bad_tuner_through_the_api(tmp_path, files, words):
    _write(tmp_path, files)
    name = next((n for n in files if n != "s.toml"), None)
    if name is None or not name.endswith((".fis", ".toml")):
        pytest.skip("the readers take .fis or .toml files")
    reader = fuzzy.read_fis if name.endswith(".fis") else fuzzy.load_engine
    with pytest.raises(FisError if name.endswith(".fis") else ConfigError) as info:
        reader(tmp_path / name)
    assert isinstance(info.value, ValueError)
    for w in (w for w in words if w != "controller.tuner"):
        assert w in str(info.value), (w, str(info.value))


def test_missing_tuner_files_through_the_api(tmp_path):
    with pytest.raises(FisError, match=r"nope\.fis: cannot read"):
        fuzzy.read_fis(tmp_path / "nope.fis")
    with pytest.raises(ConfigError, match=r"nope\.toml: cannot read"):
        fuzzy.load_engine(tmp_path / "nope.toml")


# ---------------------------------------------------------------- output folders
def _out_cases(tmp: Path) -> list[tuple[list[str], list[str]]]:
    (tmp / "exists").mkdir()
    (tmp / "exists" / "keep.txt").write_text("old results")
    (tmp / "a_file").write_text("x")
    return [
        (["--out", str(tmp / "exists")], ["exists", "--overwrite"]),
        (["--out", str(tmp / "a_file")], ["a_file", "not a folder"]),
        (["--out", str(tmp / "a_file" / "sub")], ["a_file", "is not a folder"]),
        (["--out", str(tmp / "a_file"), "--overwrite"], ["a_file", "not a folder"]),
        (["--out", "/proc/slungload-cannot-write"], ["/proc", "cannot create output folder"]),
    ]


@pytest.mark.parametrize("case", range(5))
def test_output_folder_that_cannot_be_written(tmp_path, capsys, case):
    args, words = _out_cases(tmp_path)[case]
    code, _, err = _run(["run", "paper", *args], capsys)
    _assert_contract(code, err, words)
    assert "running" not in err  # refused before the run, not after it
    assert (tmp_path / "exists" / "keep.txt").read_text() == "old results"
    assert (tmp_path / "a_file").read_text() == "x"


def test_output_folder_errors_through_the_api(tmp_path):
    (tmp_path / "exists").mkdir()
    (tmp_path / "f").write_text("x")
    for folder, words in (
        (tmp_path / "exists", "pass overwrite=True"),
        (tmp_path / "f", "not a folder"),
        (tmp_path / "f" / "sub", "is not a folder"),
        (Path("/proc/slungload-cannot-write"), "cannot create output folder"),
    ):
        with pytest.raises(OutputError, match=words):
            check_output_folder(folder)
        with pytest.raises(OutputError, match=words), atomic_folder(folder):
            pytest.fail("atomic_folder must refuse before yielding")
    assert issubclass(OutputError, ValueError)


# ---------------------------------------------------------------- the command line itself
def test_usage_errors_exit_2_without_traceback(capsys):
    code, _, err = _run(["run", "paper", "--controller", "lqr"], capsys)
    assert code == 2 and "invalid choice: 'lqr'" in err and "Traceback" not in err
    code, _, err = _run(["nosuchcommand"], capsys)
    assert code == 2 and "invalid choice" in err
    assert main(["--help"]) == 0


@pytest.mark.parametrize("where", ["first", "last"])
def test_debug_shows_the_traceback(tmp_path, where):
    bad = tmp_path / "s.toml"
    bad.write_text("[plant]\nuav_mass = -1.0\n")
    argv = ["run", str(bad), "--out", str(tmp_path / "o")]
    argv = ["--debug", *argv] if where == "first" else [*argv, "--debug"]
    with pytest.raises(ConfigError, match=r"plant\.uav_mass"):
        main(argv)


def test_several_problems_fit_in_two_lines(tmp_path, capsys):
    bad = tmp_path / "s.toml"
    bad.write_text(
        "[plant]\nuav_mass = -1.0\nload_mass = -1.0\ncable_length = -1.0\ninertia_x = nan\n"
    )
    code, _, err = _run(["run", str(bad), "--out", str(tmp_path / "o")], capsys)
    _assert_contract(
        code, err, ["plant.uav_mass", "3 more problems", "'plant.load_mass'", "'plant.inertia_x'"]
    )


def test_internal_errors_are_reported_as_bugs(tmp_path, capsys, monkeypatch):
    import slungload.experiment

    def boom(_scenario):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(slungload.experiment, "simulate", boom)
    code, _, err = _run(["run", "paper", "--out", str(tmp_path / "o")], capsys)
    assert code == 3
    assert "internal error: ZeroDivisionError: a bug" in err and "--debug" in err
    assert "Traceback" not in err
    with pytest.raises(ZeroDivisionError):
        main(["--debug", "run", "paper", "--out", str(tmp_path / "o")])


def test_unreadable_file(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text("duration = 3.0\n")
    p.chmod(0)
    try:
        if os.access(p, os.R_OK):
            pytest.skip("running as root: permissions do not stop reading")
        code, _, err = _run(["run", str(p), "--out", str(tmp_path / "o")], capsys)
        _assert_contract(code, err, [str(p), "cannot read scenario file", "Permission denied"])
    finally:
        p.chmod(0o644)


# ---------------------------------------------------------------- sweep specs
SWEEP_CASES = [
    ("misspelt key", 'modes = "grid"\n', ["field 'modes'", "unknown key"]),
    (
        "misspelt parameter key",
        '[[parameter]]\nfeild = "plant.load_mass"\nvalues = [0.1]\n',
        ["parameter[0].feild", "unknown key"],
    ),
    (
        "unknown scenario field",
        '[[parameter]]\nfield = "plant.mass"\nvalues = [0.1]\n',
        ["plant.mass", "unknown key", "uav_mass (UAV body mass M, kg)"],
    ),
    (
        "value out of its domain",
        '[[parameter]]\nfield = "plant.load_mass"\nvalues = [-0.1, 0.2]\n',
        ["plant.load_mass", "greater than 0", "-0.1"],
    ),
    (
        "string for a number",
        '[[parameter]]\nfield = "plant.load_mass"\nvalues = ["heavy"]\n',
        ["plant.load_mass", "must be a number"],
    ),
    (
        "unknown trajectory",
        '[[parameter]]\nfield = "trajectory.kind"\nvalues = ["spiral"]\n',
        ["trajectory.kind", "spiral", "helix"],
    ),
    (
        "degrees past 90",
        '[[parameter]]\nfield = "limits.tilt_max_deg"\nvalues = [95]\n',
        ["limits.tilt_max", "below 90 deg"],
    ),
    (
        "low above high",
        'mode = "random"\nsamples = 3\n[[parameter]]\nfield = "plant.load_mass"\n'
        "low = 0.5\nhigh = 0.1\n",
        ["plant.load_mass", "low (0.5) must not exceed high (0.1)"],
    ),
    (
        "nan bound",
        '[[parameter]]\nfield = "plant.load_mass"\nlow = nan\nhigh = 1.0\nnum = 3\n',
        ["parameter[0].low", "finite"],
    ),
    ("unknown mode", 'mode = "grd"\n', ["field 'mode'", "'grid' or 'random'"]),
    (
        "no samples",
        'mode = "random"\nsamples = 0\n',
        ["field 'samples'", "greater than or equal to 1"],
    ),
    (
        "missing base",
        'base = "nope.toml"\n',
        ["base scenario", "nope.toml", "no such scenario file"],
    ),
    ("bad override", "[overrides]\nduration = -1.0\n", ["duration", "greater than 0"]),
    ("malformed toml", "mode = = 1\n", ["malformed TOML", "line 1"]),
]


@pytest.mark.parametrize(
    ("text", "words"), [c[1:] for c in SWEEP_CASES], ids=[c[0] for c in SWEEP_CASES]
)
def test_bad_sweep_spec_on_the_command_line(tmp_path, capsys, text, words):
    spec = tmp_path / "spec.toml"
    spec.write_text(text, encoding="utf-8")
    out = tmp_path / "out.parquet"
    code, _, err = _run(["sweep", str(spec), "--out", str(out), "--workers", "1"], capsys)
    _assert_contract(code, err, [str(spec), *words])
    assert not out.exists()


@pytest.mark.parametrize(
    ("text", "words"), [c[1:] for c in SWEEP_CASES], ids=[c[0] for c in SWEEP_CASES]
)
def test_bad_sweep_spec_through_the_api(tmp_path, text, words):
    from slungload.studies.sweep import SweepPlan, load_spec

    spec = tmp_path / "spec.toml"
    spec.write_text(text, encoding="utf-8")
    with pytest.raises(SlungloadError) as info:
        SweepPlan.from_spec(load_spec(spec))
    for w in [str(spec), *words]:
        assert w in str(info.value), (w, str(info.value))


def test_missing_sweep_spec(tmp_path, capsys):
    code, _, err = _run(["sweep", str(tmp_path / "nope.toml"), "--dry-run"], capsys)
    _assert_contract(code, err, ["nope.toml", "no such sweep spec file"])


def test_sweep_samples_must_not_be_a_boolean(tmp_path):
    from slungload.studies.sweep import load_spec

    spec = tmp_path / "spec.toml"
    spec.write_text('mode = "random"\nsamples = true\n')
    with pytest.raises(SlungloadError, match="samples"):
        load_spec(spec)


def test_sweep_range_needs_low_below_high(tmp_path):
    from slungload.studies.sweep import load_spec

    spec = tmp_path / "spec.toml"
    spec.write_text(
        'mode = "random"\nsamples = 3\n[[parameter]]\nfield = "plant.load_mass"\n'
        "low = 0.5\nhigh = 0.5\n"
    )
    with pytest.raises(SlungloadError, match="low"):
        load_spec(spec)


def _one_run_has_a_bug(scenario):
    from slungload.studies.sweep import simulate_for_sweep

    if scenario.plant.load_mass == 0.2:
        raise ZeroDivisionError("a bug that only this run meets")
    return simulate_for_sweep(scenario)


def test_a_sweep_survives_a_run_that_raises(tmp_path):
    import pyarrow.parquet as pq

    from slungload.studies.sweep import run_sweep

    spec = tmp_path / "spec.toml"
    spec.write_text(
        '[overrides]\nduration = 0.05\n[[parameter]]\nfield = "plant.load_mass"\n'
        "values = [0.1, 0.2, 0.3]\n"
    )
    out = tmp_path / "out.parquet"
    run_sweep(spec, out, work=Work(workers=1, runner=_one_run_has_a_bug))
    rows = pq.read_table(out).to_pydict()
    status = dict(zip(rows["plant.load_mass"], rows["status"], strict=True))
    assert status[0.1] == status[0.3] == "completed"
    assert status[0.2] != "completed"
