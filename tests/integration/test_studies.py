"""Studies with the real simulator on short runs: tuning helps, physics of the robustness grid."""

from __future__ import annotations

import json
import math

import pytest

from slungload.cli import compare as cli_compare
from slungload.cli import main
from slungload.experiment import simulate
from slungload.sim.scenario import load_scenario
from slungload.studies import common, robustness, sensitivity, tuning
from slungload.studies.work import Work
from tests import tolerances as tol

SHORT = 10.0  # s: short, and still as long as the metrics' final window (10 s)


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


def _tune_and_check(paper, kind):
    res = tuning.tune(paper, kind, 20, seed=0, duration=SHORT, work=Work(workers=2))
    assert res.n_simulations == 20
    assert res.cost < res.start_cost
    # the written scenario, flown for the tuning duration, reproduces the tuned cost
    again = common.revalidated(res.scenario, {"duration": SHORT}, "test")
    assert common.tracking_cost(simulate(again)) == res.cost
    return res


def test_tuning_pid_reduces_the_cost(paper):
    _tune_and_check(paper, "pid")


@pytest.mark.slow
def test_tuning_fuzzy_pid_reduces_the_cost(paper):
    _tune_and_check(paper, "fuzzy-pid")


@pytest.fixture(scope="module")
def hover_study():
    hover = load_scenario(
        "paper",
        overrides={"trajectory": {"kind": "hover", "position": [0.0, 0.0, 0.0]}, "duration": 12.0},
    )
    grid = robustness.RobustnessGrid(masses=(0.05, 0.5), cables=(0.3, 1.0), winds=(0.0, 2.0))
    return hover, robustness.run_robustness(hover, grid, work=Work(workers=2))


def test_robustness_steady_thrust_carries_the_weight_and_the_wind(hover_study):
    """Hovering with wind F on the UAV: thrust = hypot((M + m) g, F), pitch = -atan(F / W)."""
    hover, study = hover_study
    assert len(study.rows) == 2 * 8
    M, g = hover.plant.uav_mass, hover.plant.gravity
    for r in study.rows:
        assert r["status"] == "completed"
        weight = (M + r["load mass (kg)"]) * g
        wind = r["wind x (N)"]
        assert r["steady thrust (N)"] == pytest.approx(
            math.hypot(weight, wind), rel=tol.STUDY_STEADY_THRUST_RTOL
        )
        expected_pitch = -math.degrees(math.atan2(wind, weight))
        assert r["steady pitch (deg)"] == pytest.approx(
            expected_pitch, abs=tol.STUDY_STEADY_PITCH_ATOL_DEG
        )
    # a heavier load needs a larger steady thrust, for every controller, cable and wind
    key = ("controller", "cable (m)", "wind x (N)")
    light = {tuple(r[k] for k in key): r for r in study.rows if r["load mass (kg)"] == 0.05}
    heavy = {tuple(r[k] for k in key): r for r in study.rows if r["load mass (kg)"] == 0.5}
    for k, r in light.items():
        assert heavy[k]["steady thrust (N)"] > r["steady thrust (N)"]


def test_sensitivity_centre_is_the_plain_comparison(paper):
    short = common.revalidated(paper, {"duration": SHORT}, "test")
    grid = sensitivity.SensitivityGrid(
        output_scale=(1.0,), quantisation=(1.0,), base_gain=(1.0,), error_sign=(1.0, -1.0)
    )
    study = sensitivity.run_sensitivity(short, grid, work=Work(workers=2))
    plain = {k: common.summarise(simulate(short.with_controller(k))) for k in ("pid", "fuzzy-pid")}
    assert study.pid_rows[0]["cost"] == plain["pid"]["cost"]
    centre = next(r for r in study.fuzzy_rows if r["error_sign"] == 1.0)
    flipped = next(r for r in study.fuzzy_rows if r["error_sign"] == -1.0)
    assert centre["cost"] == plain["fuzzy-pid"]["cost"]
    assert flipped["cost"] != centre["cost"]
    for s in study.shares.values():
        assert 0.0 <= s["share"] <= 1.0


def test_cli_tune_then_compare_tuned(tmp_path, capsys):
    out = tmp_path / "tuned"
    argv = ["tune", "--budget", "10", "--duration", str(SHORT), "--workers", "2"]
    assert main([*argv, "--out", str(out)]) == 0
    data = json.loads((out / "tuning.json").read_text())
    assert data["pid"]["n_simulations"] == data["fuzzy-pid"]["n_simulations"] == 10
    assert "compare --tuned" in capsys.readouterr().out

    import argparse

    p = argparse.ArgumentParser()
    p.add_argument("scenario", nargs="?", default="paper")
    p.add_argument("--out")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--no-ablation", action="store_true")
    cli_compare.add_compare_arguments(p)
    compared = tmp_path / "c"
    tuned = ["--tuned", str(out), "--duration", str(SHORT), "--no-ablation"]
    args = p.parse_args([*tuned, "--out", str(compared)])
    assert cli_compare.handle_compare_extras(args) == 0
    summary = json.loads((compared / "metrics.json").read_text())
    assert set(summary["ours"]) == {"pid", "fuzzy-pid"}
    assert "tuned against tuned" in capsys.readouterr().out


def test_a_clamped_z_integrator_leaves_the_steady_error_the_physics_predicts(paper):
    """m = 0.5 kg against a nominal 0.2 kg: z needs a_z = dm g / (M + m_nom) = 1.47 m/s^2.

    With the scenario's clamp (0.5 m/s^2) the PID holds only 0.5 of it, and the rest
    comes from the proportional term: steady error (a_z - 0.5) / kp = 0.324 m. With the
    limits sized for the grid the integrator carries it all and the error vanishes.
    """
    grid = robustness.RobustnessGrid()
    cond = {"load mass (kg)": 0.5, "cable (m)": 0.3, "wind x (N)": 0.0, "gust std (N)": 0.0}
    p = paper.plant.params()
    a_z = (0.5 - 0.2) * p.g / (p.M + 0.2)
    kp = paper.controller.z.kp
    clamp = paper.controller.z.integral_limit
    errors = {}
    for mode in ("scenario", "sized"):
        limits = robustness.integral_limits(paper, grid, mode)
        s = robustness.condition_scenario(paper, "pid", cond, 30.0, limits=limits)
        errors[mode] = simulate(s).metrics["position"]["z"]["steady_state_error"]
    assert errors["scenario"] == pytest.approx(
        (a_z - clamp) / kp, abs=tol.CLAMPED_STEADY_ERROR_ATOL
    )
    assert errors["sized"] < tol.CLAMPED_STEADY_ERROR_ATOL
