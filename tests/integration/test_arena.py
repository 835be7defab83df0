"""The arena: every named controller on the same scenario, one table, one folder.

Independent expectations: the arena's PID run is the scenario's own PID run (the
built-in reference loop), bit for bit in the plant state; each
baseline reached through a scenario file (kind = "python") flies exactly as the
object built by the arena; and the error contract of docs/errors.md.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import slungload
from slungload.cli import main
from slungload.errors import ConfigError
from slungload.studies.arena import ALL, arena_names, run_arena, write_arena

SHORT = {"duration": 2.0, "simulation": {"engine": "python"}}


def test_names():
    assert arena_names("pid, lqr,zvd+pid,lqr") == ("pid", "lqr", "zvd+pid")
    assert arena_names("all") == ALL
    for bad in ("lqx", "zz+pid", "zvd+", ""):
        with pytest.raises(ConfigError, match="--controllers"):
            arena_names(bad)


def test_arena_pid_is_the_scenarios_pid(tmp_path):
    scenario = slungload.load_scenario("paper", overrides=SHORT)
    arena = run_arena(scenario, ("pid", "lqr", "zv+lqr"))
    own = slungload.simulate(scenario.with_controller("pid"))
    np.testing.assert_array_equal(arena.results["pid"].data[:, :16], own.data[:, :16])
    assert all(r.status.value == "completed" for r in arena.results.values())
    assert all(t.size == own.t.size for t in arena.step_times.values())
    table = arena.table()
    for row in ("x RMSE (m)", "beta swing RMS (deg)", "compute per step, p99 (us)", "PID (paper)"):
        assert row in table
    out = write_arena(arena, tmp_path / "arena")
    summary = json.loads((out / "arena.json").read_text())
    assert set(summary["ours"]) == {"pid", "lqr", "zv+lqr"}
    assert (out / "swing.png").stat().st_size > 0
    assert (out / "scenario_zv_lqr.toml").exists()


@pytest.mark.parametrize(
    "cls",
    [
        "slungload.control.lqr:LQIController",
        "slungload.control.adrc:ADRCController",
        "slungload.control.geometric:GeometricController",
    ],
)
def test_scenario_file_reaches_each_baseline(cls):
    from slungload.studies.arena import arena_controller

    over = {**SHORT, "controller": {"kind": "python", "class": cls}}
    via_file = slungload.simulate(slungload.load_scenario("paper", overrides=over))
    scenario = slungload.load_scenario("paper", overrides=SHORT)
    name = cls.split(".")[2].split(":")[0]
    via_object = slungload.simulate(scenario, controller=arena_controller(scenario, name))
    np.testing.assert_array_equal(via_file.data[:, :16], via_object.data[:, :16])


def test_cli_refuses_an_unknown_controller(tmp_path, capsys):
    rc = main(["compare", "--controllers", "pid,lqx", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "unknown controller 'lqx'" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_scenario_file_reaches_a_shaped_baseline():
    """kind = "python" with the shaper's class and an inner controller by name."""
    from slungload.control.lqr import LQIController
    from slungload.control.shaping import ShapedController, make_shaper

    options = {"shaper": "zv", "inner": "slungload.control.lqr:LQIController"}
    over = {
        **SHORT,
        "controller": {
            "kind": "python",
            "class": "slungload.control.shaping:ShapedController",
            "options": options,
        },
    }
    via_file = slungload.simulate(slungload.load_scenario("paper", overrides=over))
    scenario = slungload.load_scenario("paper", overrides=SHORT)
    w = scenario.plant.params().swing_frequency
    obj = ShapedController(LQIController.from_scenario(scenario), make_shaper("zv", w))
    via_object = slungload.simulate(scenario, controller=obj)
    np.testing.assert_array_equal(via_file.data[:, :16], via_object.data[:, :16])
