"""The scenario schema as users meet it: descriptive keys, messages, written files, the doc.

Expectations are hand-written here (TOML texts, the meaning of each plant key, the
paper's physics), or come from the schema itself where the point is that the docs,
the messages and the written files say what the schema says.
"""

import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from slungload import fuzzy
from slungload.cli import main
from slungload.errors import ConfigError, OutputError
from slungload.experiment import load_timeseries
from slungload.sim.scenario import load_scenario, scenario_from_dict, scenario_to_toml
from slungload.sim.scenario import reference as ref
from slungload.studies.sweep import SweepPlan, spec_from_dict

ROOT = Path(__file__).parents[2]

# A scenario a user might write, far from the defaults, every key by hand.
HAND_WRITTEN = """\
name = "long cable"
duration = 4.0
seed = 7

[plant]
uav_mass = 2.0
load_mass = 0.5
cable_length = 1.0
arm_length = 0.25
inertia_x = 0.05
inertia_y = 0.06
inertia_z = 0.07
gravity = 9.80665

[initial]
alpha_deg = 10.0
z = 1.0

[trajectory]
kind = "waypoints"
points = [[0.0, 0.0, 1.0], [1.0, 2.0, 1.5], [0.0, 0.0, 2.0]]
segment_time = 2.0
yaw_deg = 30.0

[limits]
tilt_max_deg = 30.0

[controller]
kind = "fuzzy-pid"
swing_enabled = false

[controller.nominal]
load_mass = 0.4

[controller.z]
kp = 3.0
integral_limit = 2.0
kind = "pid"

[disturbance]
wind_force_uav = [0.5, 0.0, 0.0]
gust_std_load = 0.1
gust_tau = 0.5

[sensors]
noise_position = 0.01
noise_swing_deg = 0.2

[actuators]
motor_time_constant = 0.02
"""


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _key_lines(toml_text):
    """``(table, key, comment)`` of every key line of a TOML text."""
    table, out = "", []
    for line in toml_text.splitlines():
        if line.startswith("["):
            table = line.split("]")[0].strip("[")
        elif line and not line.startswith("#"):
            key = line.split("=")[0].strip()
            comment = line.split("  # ", 1)[1] if "  # " in line else ""
            out.append((table, key, comment))
    return out


# ----------------------------------------------------------------- descriptive plant keys
def test_plant_keys_reach_the_models_symbols(tmp_path):
    s = load_scenario(_write(tmp_path, HAND_WRITTEN))
    p = s.plant.params()
    assert (p.M, p.m, p.l, p.L, p.Ix, p.Iy, p.Iz, p.g) == (
        2.0, 0.5, 1.0, 0.25, 0.05, 0.06, 0.07, 9.80665,
    )  # fmt: skip
    # l is the cable, L the arm (the paper's symbols): the cable length sets the swing frequency
    assert p.swing_frequency == pytest.approx(math.sqrt((2.0 + 0.5) * 9.80665 / (2.0 * 1.0)))
    assert s.controller.nominal.load_mass == 0.4 and s.controller.nominal.uav_mass is None


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (
            "[plant]\nL = 1.0\n",
            ["field 'plant'", "rename L -> arm_length (arm length L",
             "the cable length is cable_length"],
        ),
        (
            "[plant]\nM = 1.0\nl = 0.5\ng = 9.8\n",
            ["rename M -> uav_mass (UAV body mass M, kg)", "l -> cable_length (cable length l",
             "g -> gravity"],
        ),
        ("[plant]\nIx = 0.1\n", ["rename Ix -> inertia_x"]),
        ("[controller.nominal]\nm = 0.3\n",
         ["field 'controller.nominal'", "rename m -> load_mass"]),
    ],
)  # fmt: skip
def test_the_papers_symbols_as_keys_say_what_to_rename(tmp_path, capsys, text, words):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    for w in words:
        assert w in str(info.value), (w, str(info.value))
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words) and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_a_sweep_field_with_a_symbol_says_what_to_rename():
    spec = spec_from_dict({"parameter": [{"field": "plant.l", "values": [0.5]}]}, "spec.toml")
    with pytest.raises(ConfigError, match=r"spec\.toml: parameter\[0\] plant\.l = 0\.5: .*"
                       r"rename l -> cable_length"):  # fmt: skip
        SweepPlan.from_spec(spec)
    ok = spec_from_dict({"parameter": [{"field": "plant.cable_length", "values": [0.5]}]})
    assert SweepPlan.from_spec(ok).scenario(0).plant.params().l == 0.5


def test_the_unknown_key_message_lists_every_key_with_its_meaning(tmp_path):
    with pytest.raises(ConfigError) as info:
        load_scenario(_write(tmp_path, "[plant]\ncable = 1.0\n"))
    msg = str(info.value)
    assert "field 'plant.cable': unknown key; did you mean 'cable_length'?" in msg
    for text in (
        "uav_mass (UAV body mass M, kg)",
        "load_mass (load mass m, kg)",
        "cable_length (cable length l, suspension point to load, m)",
        "arm_length (arm length L, body centre to rotor, m)",
        "inertia_z (UAV moment of inertia Iz about body z, kg m^2)",
        "gravity (gravitational acceleration g, m/s^2)",
    ):
        assert text in msg, (text, msg)


# --------------------------------------------------------------------- written files
def test_every_written_key_carries_its_meaning_and_the_file_loads_back_identical(tmp_path):
    s = load_scenario(_write(tmp_path, HAND_WRITTEN))
    text = scenario_to_toml(s)
    lines = _key_lines(text)
    assert len(lines) > 100  # every key of every table is written
    assert all(comment for _, _, comment in lines), [x for x in lines if not x[2]]
    comments = {(t, k): c for t, k, c in lines}
    # hand-written expectations for the keys that misled a user
    assert comments["plant", "cable_length"] == "cable length l, suspension point to load, m"
    assert comments["plant", "arm_length"] == "arm length L, body centre to rotor, m"
    assert comments["plant", "uav_mass"] == "UAV body mass M, kg"
    assert comments["controller.z", "kp"].endswith(", (m/s^2)/m")
    assert comments["controller.phi", "kd"].endswith(", (rad/s^2) s/rad")
    assert comments["limits", "tilt_max"] == "largest commanded tilt, rad (= 30 deg)"
    assert comments["disturbance", "gust_tau"].endswith(", s")
    back = load_scenario(_write(tmp_path, text, "back.toml"))
    assert back.to_dict() == s.to_dict()
    assert back.model_copy(update={"base_dir": None}) == s.model_copy(update={"base_dir": None})
    assert scenario_to_toml(back) == text


def test_the_written_file_is_the_tomllib_reading_of_the_scenario(tmp_path):
    s = load_scenario(_write(tmp_path, HAND_WRITTEN))
    data = tomllib.loads(scenario_to_toml(s))
    assert data["plant"]["cable_length"] == 1.0
    assert data["trajectory"]["points"] == [[0.0, 0.0, 1.0], [1.0, 2.0, 1.5], [0.0, 0.0, 2.0]]
    assert data["initial"]["alpha"] == math.radians(10.0)
    assert data["sensors"]["noise_swing"] == math.radians(0.2)
    assert data["controller"]["nominal"] == {"load_mass": 0.4}
    assert scenario_from_dict(data).to_dict() == s.to_dict()


# --------------------------------------------------------------- the generated doc table
def test_the_committed_field_table_is_the_generated_one():
    page = (ROOT / "docs" / "scenario.md").read_text(encoding="utf-8")
    assert ref.render(page) == page, (
        "docs/scenario.md is stale: python -m slungload.sim.scenario.reference docs/scenario.md"
    )
    assert ref.main(["--check", str(ROOT / "docs" / "scenario.md")]) == 0


def test_the_table_covers_every_key_with_a_meaning_and_floats_with_a_unit():
    table = ref.field_table()
    for label, model in ref._tables(ref.Scenario, ""):
        for name, info in model.model_fields.items():
            if info.exclude or ref.submodel_of(info.annotation) is not None:
                continue
            assert info.description, (label, name)
            if "float" in str(info.annotation) or "Finite" in str(info.annotation):
                assert ref.unit_of(info), (label, name)
            assert f"`{name}`" in table, (label, name)
    # tables the generated reference must hold, listed by hand
    for head in ("`[sensors]`", "`[actuators]`", "`[disturbance]`", "`[controller.nominal]`"):
        assert head in table
    for key in ("gust_std_uav", "gust_std_load", "gust_tau", "motor_time_constant"):
        assert f"| `{key}` |" in table


def test_every_key_of_the_shipped_paper_file_is_documented():
    page = (ROOT / "docs" / "scenario.md").read_text(encoding="utf-8")
    data = tomllib.loads((ROOT / "src" / "slungload" / "data" / "paper.toml").read_text())

    def keys(d):
        for k, v in d.items():
            if isinstance(v, dict):
                yield from keys(v)
            else:
                yield k

    for key in keys(data):
        assert f"`{key}`" in page, key


def test_the_regeneration_tool_rewrites_a_stale_page(tmp_path):
    page = (ROOT / "docs" / "scenario.md").read_text(encoding="utf-8")
    stale = tmp_path / "scenario.md"
    stale.write_text(page.replace("| `[plant]` | `uav_mass`", "| `[plant]` | `M`"))
    assert ref.main(["--check", str(stale)]) == 1
    assert ref.main([str(stale)]) == 0
    assert stale.read_text() == page


# ------------------------------------------------------------------ one tuner loader
def test_one_tuner_loader_for_scenarios_the_simulator_and_the_cli(tmp_path):
    from slungload.sim import build

    assert build.load_tuner is fuzzy.load_tuner
    assert fuzzy.load_tuner("paper") == fuzzy.paper_tuner()
    fis, toml = tmp_path / "t.fis", tmp_path / "t.toml"
    fuzzy.write_fis(fuzzy.paper_tuner(), fis)
    fuzzy.save_engine(fuzzy.paper_tuner(), toml)
    assert fuzzy.load_tuner(fis) == fuzzy.read_fis(fis)
    assert fuzzy.load_tuner(str(toml)) == fuzzy.load_engine(toml)
    with pytest.raises(ConfigError, match=r"t\.json: a tuner must be a \.toml or \.fis file"):
        fuzzy.load_tuner(tmp_path / "t.json")
    with pytest.raises(ConfigError, match=r"no such file '.*nope\.fis' \(or use \"paper\"\)"):
        fuzzy.load_tuner(tmp_path / "nope.fis")


def test_the_cli_takes_the_paper_tuner_by_name(capsys):
    assert main(["fuzzy", "eval", "0.5", "-1.25", "--tuner", "paper"]) == 0
    out = capsys.readouterr().out
    ref_out = fuzzy.paper_tuner().evaluate({"e": 0.5, "ec": -1.25})
    assert f"dKp = {float(ref_out['dKp']):.12g}" in out


# ------------------------------------------------------------------- the command line
@pytest.mark.parametrize(
    ("command", "words"),
    [("run", "Simulate one scenario and write its results folder"),
     ("compare", "Fly a scenario (default: the paper's experiment) with PID and with fuzzy")],
)  # fmt: skip
def test_run_and_compare_help_have_a_description(capsys, command, words):
    assert main([command, "--help"]) == 0
    assert words in " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize(
    ("argv", "usage", "words"),
    [
        (["run", "paper", "--bogus"], "usage: slungload run ", "unrecognized arguments: --bogus"),
        (["run", "paper", "--duration", "0"], "usage: slungload run ", "must be finite and > 0"),
        (["run", "paper", "--duration", "x"], "usage: slungload run ", "must be a number"),
        (["fuzzy", "eval", "1", "1", "--bogus"], "usage: slungload fuzzy eval ", "--bogus"),
        (["sweep", "s.toml", "--bogus"], "usage: slungload sweep ", "--bogus"),
    ],
)
def test_a_usage_error_shows_the_commands_usage(capsys, argv, usage, words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(usage), err
    assert words in err and "Traceback" not in err


def test_result_save_says_overwrite_true_in_python(tmp_path):
    from slungload.experiment import Result
    from slungload.sim.simulator import ExitStatus

    (tmp_path / "exists").mkdir()
    result = Result(
        t=np.zeros(1), data=np.zeros((1, 0)), labels=(), status=ExitStatus.COMPLETED,
        reason="", slack_intervals=[], metrics={}, scenario=load_scenario("paper"),
    )  # fmt: skip
    with pytest.raises(OutputError, match="pass overwrite=True to replace it") as info:
        result.save(tmp_path / "exists")
    assert "--overwrite" not in str(info.value)


def test_the_cli_words_the_same_error_as_its_option(tmp_path, capsys):
    (tmp_path / "exists").mkdir()
    assert main(["run", "paper", "--out", str(tmp_path / "exists")]) == 2
    err = capsys.readouterr().err
    assert "pass --overwrite to replace it" in err and "overwrite=True" not in err


@pytest.mark.slow
def test_run_writes_figures_and_prints_swing_in_degrees(tmp_path, capsys):
    out = tmp_path / "r"
    argv = ["run", "paper", "--duration", "2", "--controller", "fuzzy-pid", "--full-rate"]
    code = main([*argv, "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    for name in ("fig4_trajectory", "fig5_position", "fig6_swing", "tracking_errors",
                 "fuzzy_gains"):  # fmt: skip
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert tomllib.loads((out / "scenario.toml").read_text())["duration"] == 2.0
    t, data, labels = load_timeseries(out / "timeseries.parquet")
    labels = list(labels)
    assert t[-1] == pytest.approx(2.0, abs=1e-12)
    for name in ("alpha", "beta"):
        peak = np.degrees(np.max(np.abs(data[:, labels.index(name)])))  # by hand, from the file
        line = next(ln for ln in text.splitlines() if ln.startswith(f"{name}: "))
        shown = float(re.search(r"peak swing ([-0-9.]+) deg", line).group(1))
        assert shown == pytest.approx(peak, abs=5e-4), line  # printed to 0.001 deg
        assert "steady swing" in line
    assert {ln.split(":")[0] for ln in text.splitlines()} >= {"x", "y", "z", "alpha", "beta"}


# ------------------------------------------------------------------------- the extra
def test_the_linearisation_example_names_its_extra():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    extras = data["project"]["optional-dependencies"]
    assert any(d.startswith("control") for d in extras["linear"])
    assert any(d.startswith("control") for d in extras["test"])
    script = ROOT / "examples" / "python_control_linearisation.py"
    blocked = (
        "import runpy, sys; sys.modules['control'] = None; "
        f"runpy.run_path({str(script)!r}, run_name='__main__')"
    )
    out = subprocess.run([sys.executable, "-c", blocked], capture_output=True, text=True,
                         timeout=120)  # fmt: skip
    assert out.returncode == 1
    assert "pip install 'slungload[linear]'" in out.stderr and "Traceback" not in out.stderr
