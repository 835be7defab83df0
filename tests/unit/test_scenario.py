import math
import tomllib

import pytest

from slungload.errors import ConfigError
from slungload.sim.scenario import (
    Scenario,
    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)


def test_paper_scenario_is_table_1_and_eq_20():
    s = load_scenario("paper")
    p = s.plant.params()
    assert (p.M, p.m, p.l, p.L, p.Ix, p.Iy, p.Iz, p.g) == (
        1.8,
        0.2,
        0.3,
        0.2,
        0.03,
        0.03,
        0.04,
        9.81,
    )
    tr = s.trajectory
    assert (tr.kind, tr.radius, tr.omega, tr.climb_rate, tr.z0) == ("helix", 1.0, 0.3, 0.4, 3.0)
    assert s.duration == 60.0
    assert s.initial.vector().tolist() == [0.0] * 16
    assert s.simulation.beta_max == pytest.approx(math.radians(85))


def test_controller_selection():
    assert load_scenario("paper").controller.channel_kind("x") == "pid"
    fz = load_scenario("paper", controller="fuzzy-pid")
    assert all(
        fz.controller.channel_kind(c) == "fuzzy-pid"
        for c in ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")
    )
    lqr = load_scenario("paper", controller="lqr")
    assert lqr.controller.kind == "lqr" and lqr.controller.x == fz.controller.x.model_copy(
        update={"kind": None}
    )
    with pytest.raises(ConfigError, match="allowed: pid, fuzzy-pid, lqr, adrc, geometric, mpc"):
        load_scenario("paper", controller="lqx")


def test_toml_round_trip_is_exact():
    s = load_scenario("paper", controller="fuzzy-pid")
    again = scenario_from_dict(tomllib.loads(scenario_to_toml(s)))
    assert again == s.model_copy(update={"base_dir": None})


def test_degrees_are_converted_at_the_edge():
    s = scenario_from_dict({"initial": {"alpha_deg": 10.0}, "limits": {"tilt_max_deg": 20}})
    assert s.initial.alpha == pytest.approx(math.radians(10))
    assert s.limits.tilt_max == pytest.approx(math.radians(20))


@pytest.mark.parametrize(
    ("data", "words"),
    [
        ({"plant": {"uav_mass": -1.0}}, ["plant.uav_mass", "greater than 0"]),
        ({"plant": {"mass": 1.0}}, ["plant.mass", "unknown key"]),
        ({"plant": {"cable_length": "long"}}, ["plant.cable_length", "number"]),
        ({"plant": {"load_mass": math.nan}}, ["plant.load_mass", "finite"]),
        ({"duration": math.inf}, ["duration", "finite"]),
        ({"simulation": {"dt": 0.0}}, ["simulation.dt", "greater than 0"]),
        ({"simulation": {"integrator": "euler"}}, ["simulation.integrator", "rk4"]),
        ({"simulation": {"dt": 0.003}}, ["inner_period", "whole multiple", "simulation.dt"]),
        ({"controller": {"outer_period": 0.0015}}, ["outer_period", "whole multiple"]),
        ({"controller": {"kind": "lqx"}}, ["controller.kind", "fuzzy-pid"]),
        ({"controller": {"x": {"kp": -2.0}}}, ["controller.x.kp", "greater than or equal"]),
        ({"controller": {"x": {"output_limit": math.nan}}}, ["controller.x.output_limit"]),
        ({"trajectory": {"kind": "spiral"}}, ["trajectory", "helix"]),
        ({"limits": {"tilt_max_deg": 95}}, ["limits.tilt_max", "90 deg"]),
        ({"limits": {"thrust_max_ratio": 0.5}}, ["limits.thrust_max_ratio", "greater than 1"]),
        ({"initial": {"beta_deg": 88}}, ["initial.beta", "beta_max"]),
        ({"initial": {"alpha": 0.1, "alpha_deg": 3}}, ["alpha", "not both"]),
    ],
)
def test_bad_fields_name_the_file_and_field(data, words):
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(data, source="my.toml")
    msg = str(info.value)
    assert msg.startswith("my.toml: ")
    for w in words:
        assert w in msg, (w, msg)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = = 3\n")
    with pytest.raises(ConfigError, match=r"bad\.toml: malformed TOML"):
        load_scenario(bad)


def test_errors_are_value_errors():
    assert issubclass(ConfigError, ValueError)
    with pytest.raises(ValueError):
        Scenario.model_validate({"duration": -1.0})


def test_overriding_the_controller_kind_keeps_the_gains():
    s = load_scenario("paper", overrides={"controller": {"kind": "fuzzy-pid"}})
    base = load_scenario("paper")
    assert s.controller.kind == "fuzzy-pid"
    assert s.controller.x == base.controller.x
    # a trajectory of another kind replaces the table instead of merging into it
    h = load_scenario("paper", overrides={"trajectory": {"kind": "hover"}})
    assert h.trajectory.kind == "hover" and h.trajectory.position == (0.0, 0.0, 0.0)
