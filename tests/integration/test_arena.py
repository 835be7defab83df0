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
from slungload.control.trust import ENV_VAR
from slungload.errors import ConfigError, MissingExtra
from slungload.studies.arena import ALL, STEP_TIMING_CALLS, arena_names, run_arena, write_arena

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
    # each controller's update timed on the run's first periods
    assert all(t.size == min(STEP_TIMING_CALLS, own.t.size) for t in arena.step_times.values())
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
def test_scenario_file_reaches_each_baseline(cls, monkeypatch):
    monkeypatch.setenv(ENV_VAR, cls)  # a file naming a class runs only when allowed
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


def test_scenario_file_reaches_a_shaped_baseline(monkeypatch):
    """kind = "python" with the shaper's class and an inner controller by name."""
    monkeypatch.setenv(ENV_VAR, "slungload.control.shaping:ShapedController")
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


# ---- the baselines as controller kinds: flown from the scenario alone


def test_lqr_kind_in_a_file_is_the_arenas_lqi_bit_for_bit(tmp_path):
    """A file with kind = "lqr" flies exactly what the arena flew before the kind existed:
    ``simulate(scenario, controller=LQIController.from_scenario(scenario))``."""
    from slungload.control.lqr import LQIController
    from slungload.sim.scenario import scenario_to_toml

    scenario = slungload.load_scenario("paper", overrides=SHORT)
    before = slungload.simulate(scenario, controller=LQIController.from_scenario(scenario))
    path = tmp_path / "lqr.toml"
    path.write_text(scenario_to_toml(scenario.with_controller("lqr")))
    assert 'kind = "lqr"' in path.read_text()
    file_run = slungload.simulate(path)
    assert file_run.ok and file_run.scenario.controller.kind == "lqr"
    np.testing.assert_array_equal(file_run.t, before.t)
    np.testing.assert_array_equal(file_run.data, before.data)


def test_table_values_reach_the_flight():
    base = slungload.load_scenario("paper", overrides={**SHORT, "duration": 1.0})
    default = slungload.simulate(base.with_controller("lqr"))
    heavier = base.model_copy(update={"lqr": base.lqr.model_copy(update={"swing": 400.0})})
    changed = slungload.simulate(heavier.with_controller("lqr"))
    assert not np.array_equal(default.data[:, :16], changed.data[:, :16])


@pytest.mark.parametrize("kind", ["adrc", "geometric", "mpc"])
def test_each_baseline_kind_flies_as_its_from_scenario(kind):
    """with_controller(kind), as sweeps and robustness use it, flies the class's object."""
    from slungload.control.registry import KINDS
    from slungload.sim.build import controller_class

    if kind == "mpc":
        pytest.importorskip("osqp")
    scenario = slungload.load_scenario("paper", overrides={**SHORT, "duration": 1.0})
    via_kind = slungload.simulate(scenario.with_controller(kind))
    obj = controller_class(KINDS[kind].class_path, trusted=True).from_scenario(scenario)
    via_object = slungload.simulate(scenario, controller=obj)
    assert via_kind.ok
    np.testing.assert_array_equal(via_kind.data, via_object.data)


def test_shaper_table_wraps_the_cascade():
    from slungload.control.shaping import ShapedController, make_shaper
    from slungload.sim.build import build_controller

    over = {**SHORT, "duration": 1.0}
    pid = slungload.load_scenario("paper", overrides=over)
    shaped = pid.model_copy(update={"shaper": pid.shaper.model_copy(update={"kind": "zvd"})})
    w = pid.plant.params().swing_frequency  # nominal = plant in the paper scenario
    obj = ShapedController(build_controller(pid), make_shaper("zvd", w))
    np.testing.assert_array_equal(
        slungload.simulate(shaped).data, slungload.simulate(pid, controller=obj).data
    )


def test_mpc_without_osqp_says_how_to_install_it(monkeypatch):
    import sys

    from slungload.sim.build import build_run

    monkeypatch.setitem(sys.modules, "osqp", None)  # import osqp raises ImportError
    scenario = slungload.load_scenario("paper", controller="mpc")
    with pytest.raises(MissingExtra, match=r"pip install 'slungload\[arena\]'"):
        build_run(scenario)


def test_run_command_flies_a_baseline_kind(tmp_path, capsys):
    path = tmp_path / "adrc.toml"
    path.write_text('duration = 0.5\n[controller]\nkind = "adrc"\n[adrc]\ntilt_wc = 22.0\n')
    rc = main(["run", str(path), "--out", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr().err
    saved = slungload.load_scenario(tmp_path / "out" / "scenario.toml")
    assert saved.controller.kind == "adrc" and saved.adrc.tilt_wc == 22.0


@pytest.mark.slow
def test_cli_arena_writes_its_report_with_the_printed_names(tmp_path, capsys):
    """compare --controllers writes report.html as compare does; names as in the table."""
    pytest.importorskip("plotly")
    from slungload.sim.scenario import scenario_to_toml

    path = tmp_path / "short.toml"
    path.write_text(scenario_to_toml(slungload.load_scenario("paper", overrides=SHORT)))
    out = tmp_path / "arena"
    argv = ["compare", str(path), "--controllers", "pid,lqr,zvd+pid", "--out", str(out),
            "--width", "one-column"]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    header = next(line for line in printed.splitlines() if "PID" in line)
    for name in ("PID", "LQI", "ZVD + PID"):
        assert name in header
    html = (out / "report.html").read_text(encoding="utf-8")
    for name in ("PID (ours)", "LQI (ours)", "ZVD + PID (ours)"):
        assert name in html
    assert '<td class="best"' in html and 'id="answer"' in html
    assert "interactive report written to" in printed
    from PIL import Image

    with Image.open(out / "swing.png") as im:  # --width one-column: 3.5 in at 150 dpi
        assert im.size[0] == round(3.5 * 150)
