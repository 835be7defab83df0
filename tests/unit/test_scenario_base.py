"""A scenario builds on another (``base``), and a controller that cannot fly is refused."""

import math
import tomllib

import pytest

from slungload.errors import ConfigError
from slungload.sim.scenario import (
    CHANNELS,
    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)


def _write(tmp_path, text, name="mine.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_a_file_of_one_change_flies_the_papers_cascade_with_it(tmp_path):
    paper = load_scenario("paper")
    s = load_scenario(_write(tmp_path, "[plant]\nload_mass = 0.5\n"))
    assert s.plant.load_mass == 0.5
    for c in CHANNELS:  # the paper's tuned gains, not the schema's zeros
        assert getattr(s.controller, c) == getattr(paper.controller, c)
    assert s.trajectory == paper.trajectory
    assert s.duration == paper.duration
    # everything else is the paper's; the label is the file's, not "paper"
    same = paper.model_copy(update={"plant": s.plant, "name": s.name, "description": ""})
    assert s.model_copy(update={"description": ""}).model_dump() == same.model_dump()
    assert s.name == "mine"
    assert '"paper"' in s.description


def test_base_paper_written_out_is_the_default(tmp_path):
    implicit = load_scenario(_write(tmp_path, "[plant]\nload_mass = 0.5\n", "a.toml"))
    explicit = load_scenario(
        _write(tmp_path, 'base = "paper"\n[plant]\nload_mass = 0.5\n', "a2.toml")
    )
    assert explicit.model_copy(update={"name": "a"}).model_dump() == implicit.model_dump()


def test_a_dict_builds_on_the_paper_too():
    s = scenario_from_dict({"plant": {"load_mass": 0.5}})
    assert s.controller.x.kp == load_scenario("paper").controller.x.kp > 0
    assert s.name == "custom"


def test_base_none_with_zero_position_gains_is_refused_naming_what_to_set(tmp_path):
    path = _write(tmp_path, 'base = "none"\n[plant]\nload_mass = 0.5\n')
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert str(path) in msg
    assert "controller.x" in msg and "kp = ki = kd = 0" in msg
    assert "kp > 0" in msg and 'base = "none"' in msg


def test_base_none_with_gains_is_the_schema_defaults_plus_the_file(tmp_path):
    text = 'base = "none"\n[controller.x]\nkp = 1.0\n'
    s = load_scenario(_write(tmp_path, text))
    assert s.controller.x.kp == 1.0
    assert s.controller.z.kp == 0.0  # the schema's default, not the paper's 3.0
    assert s.trajectory.radius == 1.0 and s.plant.load_mass == 0.2


def test_unknown_base_lists_what_is_allowed(tmp_path):
    path = _write(tmp_path, 'base = "papper"\n')
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert str(path) in msg and "field 'base'" in msg
    for allowed in ('"paper"', '"realistic"', '"slack-catch"', '"none"'):
        assert allowed in msg


def test_builtins_build_on_the_paper_by_the_same_key():
    paper, catch = load_scenario("paper"), load_scenario("slack-catch")
    assert catch.controller == paper.controller
    assert catch.initial.alpha == pytest.approx(math.radians(80.0))
    again = load_scenario("realistic")
    assert again.controller == paper.controller and again.rotors is not None


def test_a_file_may_build_on_another_builtin(tmp_path):
    s = load_scenario(_write(tmp_path, 'base = "slack-catch"\nduration = 5.0\n'))
    catch = load_scenario("slack-catch")
    assert s.duration == 5.0
    assert s.cable == catch.cable and s.initial == catch.initial


def test_an_angle_in_the_other_unit_replaces_the_bases(tmp_path):
    # paper.toml gives beta_max_deg; a file giving beta_max in rad must not clash with it
    s = load_scenario(_write(tmp_path, "[simulation]\nbeta_max = 1.2\n"))
    assert s.simulation.beta_max == 1.2


@pytest.mark.parametrize("name", ["paper", "slack-catch", "realistic"])
def test_saved_scenario_rereads_bit_for_bit(tmp_path, name):
    s = load_scenario(_write(tmp_path, f'base = "{name}"\n[plant]\nload_mass = 0.3\n'))
    text = scenario_to_toml(s)
    assert tomllib.loads(text)["base"] == "none"
    saved = _write(tmp_path, text, "scenario.toml")
    again = load_scenario(saved)
    assert again.model_dump() == s.model_dump()
    assert scenario_to_toml(again) == text


def test_base_cannot_be_overridden():
    with pytest.raises(ConfigError, match="field 'base'"):
        load_scenario("paper", overrides={"base": "none"})


@pytest.mark.parametrize("kind", ["mpc", "geometric"])
def test_a_baseline_on_zero_attitude_gains_is_refused_naming_the_fields(tmp_path, kind):
    text = f'[controller]\nkind = "{kind}"\n[controller.phi]\nkp = 0.0\n'
    with pytest.raises(ConfigError) as info:
        load_scenario(_write(tmp_path, text))
    msg = str(info.value)
    assert "controller.phi.kp" in msg and "kp > 0" in msg
    assert "controller.theta.kp" not in msg  # the paper's theta gain is kept


def test_mpc_design_refuses_zero_roll_gain_itself():
    from slungload.control.mpc import MPCController

    s = load_scenario("paper")
    zero = s.controller.model_copy(
        update={"phi": s.controller.phi.model_copy(update={"kp": 0.0}), "kind": "mpc"}
    )
    pytest.importorskip("osqp")
    with pytest.raises(ConfigError, match=r"controller\.phi\.kp > 0 or mpc\.lag"):
        MPCController.from_scenario(s.model_copy(update={"controller": zero}))


def test_switching_a_zero_gain_file_to_the_cascade_is_refused(tmp_path):
    # an LQR file from scratch is valid; flying its (zero) cascade gains is not
    s = load_scenario(_write(tmp_path, 'base = "none"\n[controller]\nkind = "lqr"\n'))
    assert s.controller.kind == "lqr"
    with pytest.raises(ConfigError) as info:
        s.with_controller("pid")
    assert "controller.x" in str(info.value) and "kp = ki = kd = 0" in str(info.value)


def test_a_sweep_builds_on_any_builtin_and_on_a_file_with_its_own_base(tmp_path):
    from slungload.studies.sweep import SweepPlan, load_spec

    spec = tmp_path / "s.toml"
    spec.write_text('base = "slack-catch"\n[[parameter]]\nfield = "seed"\nvalues = [1]\n')
    assert SweepPlan.from_spec(load_spec(spec)).scenario(0).cable.model == "hybrid"
    _write(tmp_path, "[plant]\nload_mass = 0.5\n", "heavy.toml")
    spec.write_text('base = "heavy.toml"\n[[parameter]]\nfield = "seed"\nvalues = [1]\n')
    run = SweepPlan.from_spec(load_spec(spec)).scenario(0)
    assert run.plant.load_mass == 0.5
    assert run.controller.x == load_scenario("paper").controller.x  # the file's base
