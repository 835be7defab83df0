"""``--set TABLE.KEY=VALUE`` on the commands that read a scenario, and their help."""

import tomllib

import pytest

from slungload.cli import EXIT_BAD_INPUT, build_parser, main
from slungload.data import BUILTIN_SCENARIOS
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario, parse_setting, settings_overrides

SCENARIO_COMMANDS = ("run", "compare", "tune", "robustness", "calibrate", "transfer", "sweep")


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("plant.load_mass=0.5", {"plant": {"load_mass": 0.5}}),
        ("duration=2", {"duration": 2}),
        ("controller.swing_enabled=false", {"controller": {"swing_enabled": False}}),
        ('trajectory.kind="hover"', {"trajectory": {"kind": "hover"}}),
        ("trajectory.kind=hover", {"trajectory": {"kind": "hover"}}),  # a bare word
        ("trajectory.position=[0, 0, 1.5]", {"trajectory": {"position": [0, 0, 1.5]}}),
        ("controller.x.kp = 3.0", {"controller": {"x": {"kp": 3.0}}}),
    ],
)
def test_a_setting_is_a_toml_value_at_a_dotted_key(text, expected):
    assert parse_setting(text) == expected


@pytest.mark.parametrize("text", ["plant.load_mass", "plant.load_mass=", "=0.5", "plant..m=1"])
def test_a_malformed_setting_says_the_form(text):
    with pytest.raises(ConfigError, match=r"TABLE\.KEY=VALUE"):
        parse_setting(text)


def test_later_settings_win_and_merge_with_earlier():
    got = settings_overrides(["plant.load_mass=0.5", "plant.cable_length=1", "plant.load_mass=1"])
    assert got == {"plant": {"load_mass": 1, "cable_length": 1}}


def test_settings_are_typed_and_validated_like_the_file():
    s = load_scenario("paper", settings=["plant.load_mass=0.5", "controller.x.kp=3"])
    assert s.plant.load_mass == 0.5 and s.controller.x.kp == 3.0
    with pytest.raises(ConfigError) as info:
        load_scenario("paper", settings=['plant.load_mass="heavy"'])
    msg = str(info.value)
    assert "--set plant.load_mass" in msg and "field 'plant.load_mass'" in msg
    assert "must be a number" in msg


def test_an_error_of_the_file_names_the_file_not_the_settings(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[plant]\nload_mass = -1.0\n")
    with pytest.raises(ConfigError) as info:
        load_scenario(path, settings=["plant.load_mass=0.5"])
    assert str(info.value).startswith(f"{path}: field 'plant.load_mass'")


@pytest.mark.parametrize("command", SCENARIO_COMMANDS)
def test_every_scenario_command_takes_set(command):
    args = {"sweep": ["spec.toml"], "run": ["paper"]}.get(command, [])
    parsed = build_parser().parse_args(
        [command, *args, "--set", "plant.load_mass=0.5", "--set", "seed=3"]
    )
    assert parsed.settings == ["plant.load_mass=0.5", "seed=3"]


def test_run_records_the_setting_in_the_saved_scenario(tmp_path, capsys):
    out = tmp_path / "r"
    argv = ["run", "paper", "--out", str(out), "--no-figures", "--no-timeseries",
            "--set", "plant.load_mass=0.5", "--set", "duration=0.02",
            "--set", 'simulation.engine="python"']  # fmt: skip
    code, _, err = _run(argv, capsys)
    assert code == 0, err
    saved = tomllib.loads((out / "scenario.toml").read_text())
    assert saved["plant"]["load_mass"] == 0.5 and saved["duration"] == 0.02
    again = load_scenario(out / "scenario.toml")
    assert again.plant.load_mass == 0.5


def test_a_bad_setting_exits_2_naming_the_field(tmp_path, capsys):
    code, _, err = _run(["run", "paper", "--out", str(tmp_path / "r"),
                         "--set", "plant.load_mass=-1"], capsys)  # fmt: skip
    assert code == EXIT_BAD_INPUT
    assert "--set plant.load_mass=-1" in err and "field 'plant.load_mass'" in err
    assert "greater than 0" in err and "Traceback" not in err
    assert not (tmp_path / "r").exists()


def test_a_malformed_setting_is_a_usage_error(capsys):
    code, _, err = _run(["run", "paper", "--set", "plant.load_mass"], capsys)
    assert code == EXIT_BAD_INPUT and "TABLE.KEY=VALUE" in err


def test_sweep_set_changes_the_base_of_every_run(tmp_path):
    from slungload.studies.sweep import SweepPlan, load_spec

    spec_path = tmp_path / "s.toml"
    spec_path.write_text('[[parameter]]\nfield = "seed"\nvalues = [1, 2]\n')
    spec = load_spec(spec_path)
    args = build_parser().parse_args(["sweep", str(spec_path), "--set", "plant.load_mass=0.7"])
    from slungload.sim.scenario import deep_merge

    spec = spec.model_copy(
        update={"overrides": deep_merge(spec.overrides, settings_overrides(args.settings))}
    )
    plan = SweepPlan.from_spec(spec)
    assert plan.scenario(0).plant.load_mass == 0.7


def test_run_help_names_every_builtin_scenario(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")  # argparse may wrap "slack-catch" at its hyphen
    code, out, _ = _run(["run", "--help"], capsys)
    assert code == 0
    flat = " ".join(out.split())
    for name in BUILTIN_SCENARIOS:
        assert name in flat
    assert load_scenario(BUILTIN_SCENARIOS[-1]).name == BUILTIN_SCENARIOS[-1]


def test_compare_duration_applies_to_the_plain_comparison(tmp_path, capsys, monkeypatch):
    # the help offers --duration unconditionally: the plain comparison must fly it
    seen = {}

    def fake_run_comparison(scenario, *args, **kwargs):
        seen["duration"] = scenario.duration
        raise KeyboardInterrupt  # stop before flying: the scenario is what is tested

    monkeypatch.setattr("slungload.studies.compare.run_comparison", fake_run_comparison)
    code, _, err = _run(["compare", "--duration", "1", "--out", str(tmp_path / "c")], capsys)
    assert code == 130 and "only apply" not in err  # stopped by the fake, not refused
    assert seen == {"duration": 1.0}
    monkeypatch.setenv("COLUMNS", "200")
    code, out, _ = _run(["compare", "--help"], capsys)
    assert code == 0
    flat = " ".join(out.split())
    assert "results do not depend on it; only with --tuned or --sensitivity" in flat
