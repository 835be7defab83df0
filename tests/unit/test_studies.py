"""Studies with a fake runner: budgets, determinism, grids, shares, mirrored tuner, CLI."""

from __future__ import annotations

import argparse
import json
import math
import tomllib
from types import SimpleNamespace

import numpy as np
import pytest

from slungload.cli import compare as cli_compare
from slungload.cli import main
from slungload.errors import ConfigError, SlungloadError
from slungload.fuzzy import paper_tuner
from slungload.sim.scenario import load_scenario
from slungload.studies import common, robustness, sensitivity, tuning
from slungload.studies.work import Work
from tests import tolerances as tol

# --------------------------------------------------------------------------- #
# A fake runner: a cheap, deterministic, picklable stand-in for simulate()
# --------------------------------------------------------------------------- #

_T = np.linspace(0.0, 2.0, 21)
_TARGET = {"kp": 3.0, "ki": 0.5, "kd": 2.0}


class FakeResult:
    """What the studies read of a Result: status, t, columns, metrics, scenario."""

    def __init__(self, scenario, error: float, ok: bool = True) -> None:
        self.scenario = scenario
        self.ok = ok
        self.status = SimpleNamespace(value="completed" if ok else "diverged")
        self.reason = "" if ok else "fake divergence"
        self.t = _T if ok else _T[:5]
        n = self.t.size
        self._cols = {name: np.zeros(n) for name in ("x", "y", "z", "alpha", "beta", "phi")}
        self._cols.update(x_ref=np.full(n, error), y_ref=np.zeros(n), z_ref=np.zeros(n))
        self._cols.update(U1=np.full(n, 19.62), theta=np.zeros(n))
        self.metrics = {}

    def __getitem__(self, name: str) -> np.ndarray:
        return self._cols[name]


def fake_error(scenario) -> float:
    """A smooth function of the gains (and fuzzy settings) with its minimum off the start."""
    c = scenario.controller
    e = 0.1
    for ch in ("x", "z", "alpha"):
        g = getattr(c, ch)
        for k in ("kp", "kd"):
            e += math.log(getattr(g, k) / _TARGET[k]) ** 2
    if c.kind == "fuzzy-pid":
        e += math.log(c.x.ke / 2.0) ** 2 + 0.1 * math.log(1.0 + c.x.scale_kp)
    return e


def fake_runner(scenario):
    return FakeResult(scenario, fake_error(scenario))


def failing_runner(scenario):
    return FakeResult(scenario, 1.0, ok=False)


def raising_runner(scenario):
    raise SlungloadError("window longer than the record")


_CALLS: list[str] = []


def counting_runner(scenario):
    _CALLS.append(scenario.controller.kind)
    return fake_runner(scenario)


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


# --------------------------------------------------------------------------- #
# Cost
# --------------------------------------------------------------------------- #


def test_cost_is_itae_of_position_plus_weighted_swing(paper):
    r = FakeResult(paper, 0.5)
    r._cols["alpha"] = np.full(_T.size, 0.1)
    # ITAE of a constant c over [0, 2] s is c * 2^2 / 2 = 2 c (trapezoid exact for t)
    j = common.tracking_cost(r, swing_weight=3.0)
    assert j == pytest.approx(2 * 0.5 + 3.0 * 2 * 0.1, rel=tol.METRIC_ROUNDOFF_RTOL)


def test_failed_runs_get_a_large_finite_penalty(paper):
    j = common.tracking_cost(FakeResult(paper, 1.0, ok=False))
    assert math.isfinite(j)
    assert common.FAILURE_PENALTY < j <= 2 * common.FAILURE_PENALTY
    row = common._summary_task((raising_runner, paper, 1.0))
    assert row["status"] == "error" and row["cost"] == 2 * common.FAILURE_PENALTY


# --------------------------------------------------------------------------- #
# Parameter spaces and budgets
# --------------------------------------------------------------------------- #


def test_parameter_vectors():
    pid = tuning.parameter_space("pid")
    fz = tuning.parameter_space("fuzzy-pid")
    assert pid.names == ("xy.kp", "xy.ki", "xy.kd", "z.kp", "z.ki", "z.kd", "swing.kp", "swing.kd")
    assert fz.names == (*pid.names, "ke", "kec", "scale_kp", "scale_ki", "scale_kd")
    assert pid.bounds == [(-math.log10(4.0), math.log10(4.0))] * 8


def test_apply_multiplies_the_starting_values_and_leaves_attitude_alone(paper):
    space = tuning.parameter_space("fuzzy-pid")
    u = np.zeros(len(space.names))
    u[space.names.index("xy.kp")] = math.log10(2.0)
    u[space.names.index("ke")] = -math.log10(2.0)
    s = space.apply(paper, u)
    assert s.controller.x.kp == pytest.approx(2 * paper.controller.x.kp)
    assert s.controller.y.kp == pytest.approx(2 * paper.controller.y.kp)
    assert s.controller.z.kp == paper.controller.z.kp
    assert s.controller.beta.ke == pytest.approx(paper.controller.beta.ke / 2)
    assert s.controller.phi == paper.controller.phi
    assert space.apply(paper, np.zeros(len(space.names))) == paper


def test_zero_starting_gain_is_rejected(paper):
    s = paper.model_copy(
        update={"controller": paper.controller.model_copy(
            update={"z": paper.controller.z.model_copy(update={"ki": 0.0})})}
    )  # fmt: skip
    with pytest.raises(ConfigError, match=r"controller\.z\.ki is 0"):
        tuning.tune(s, "pid", 10, work=Work(runner=fake_runner, workers=1))


@pytest.mark.parametrize("budget", [10, 12, 20, 24, 100, 200, 1000, 2000])
def test_schedule_splits_the_budget_exactly(budget):
    pop, gens = tuning.de_schedule(budget)
    assert pop * (gens + 1) == budget
    assert pop >= 5 and gens >= 1


@pytest.mark.parametrize("budget", [7, 11, 101, 0, -3])
def test_schedule_rejects_budgets_that_cannot_be_split(budget):
    with pytest.raises(ConfigError, match="budget"):
        tuning.de_schedule(budget)


def test_schedule_population_override():
    assert tuning.de_schedule(60, population=12) == (12, 4)
    with pytest.raises(ConfigError, match="population"):
        tuning.de_schedule(60, population=7)


def test_budget_is_exactly_equal_for_both_controllers(paper):
    counts = {}
    for kind in ("pid", "fuzzy-pid"):
        _CALLS.clear()
        res = tuning.tune(paper, kind, 30, seed=1, work=Work(workers=1, runner=counting_runner))
        counts[kind] = len(_CALLS)
        assert set(_CALLS) == {kind}
        assert res.n_simulations == len(_CALLS) == 30
        assert res.population * (res.generations + 1) == 30
    assert counts["pid"] == counts["fuzzy-pid"] == 30


def test_budget_is_exact_even_when_every_run_fails(paper):
    _CALLS.clear()
    res = tuning.tune(paper, "pid", 20, seed=0, work=Work(workers=1, runner=failing_runner))
    assert res.n_simulations == 20
    assert np.all(res.history > common.FAILURE_PENALTY)


def test_tuning_starts_at_the_scenario_and_never_ends_above_it(paper):
    res = tuning.tune(paper, "pid", 40, seed=3, work=Work(workers=1, runner=fake_runner))
    assert np.all(res.evaluated[0] == 0.0)
    assert res.start_cost == common.tracking_cost(fake_runner(paper.with_controller("pid")))
    assert res.cost == res.history.min() < res.start_cost
    assert np.all(np.diff(res.best_per_generation) <= 0)
    assert res.best_per_generation.size == res.generations + 1
    assert res.scenario.duration == paper.duration
    assert res.scenario.controller.kind == "pid"
    assert res.scenario.controller.phi == paper.with_controller("pid").controller.phi


def test_same_seed_same_result_regardless_of_workers(paper):
    a = tuning.tune(paper, "fuzzy-pid", 20, seed=5, work=Work(workers=1, runner=fake_runner))
    b = tuning.tune(paper, "fuzzy-pid", 20, seed=5, work=Work(workers=1, runner=fake_runner))
    c = tuning.tune(paper, "fuzzy-pid", 20, seed=5, work=Work(workers=2, runner=fake_runner))
    d = tuning.tune(paper, "fuzzy-pid", 20, seed=6, work=Work(workers=1, runner=fake_runner))
    np.testing.assert_array_equal(a.history, b.history)
    np.testing.assert_array_equal(a.history, c.history)
    np.testing.assert_array_equal(a.evaluated, c.evaluated)
    assert a.scenario == c.scenario
    assert not np.array_equal(a.history, d.history)


def test_the_tuned_scenario_has_the_duration_that_was_tuned(paper):
    seen = []

    def runner(s):
        seen.append(s.duration)
        return fake_runner(s)

    res = tuning.tune(paper, "pid", 10, duration=12.0, work=Work(workers=1, runner=runner))
    assert set(seen) == {12.0}
    # compare --tuned must fly what was tuned: the written scenario keeps the 12 s
    assert res.duration == 12.0 and res.scenario.duration == 12.0


def test_progress_counts_the_initial_population_then_each_generation(paper):
    lines: list[str] = []
    tuning.tune(paper, "pid", 20, work=Work(workers=1, runner=fake_runner, progress=lines.append))
    pop, gens = tuning.de_schedule(20)
    assert (pop, gens) == (5, 3)  # 20 = 5 x (3 + 1): four populations, three generations
    stages = [line.split(":")[0] for line in lines]
    assert stages == ["initial population", "generation 1/3", "generation 2/3", "generation 3/3"]
    assert lines[-1].endswith("after 20 simulations")


def test_write_tuning_round_trips(paper, tmp_path):
    res = {
        k: tuning.tune(paper, k, 10, seed=0, work=Work(workers=1, runner=fake_runner))
        for k in ("pid", "fuzzy-pid")
    }
    out = tuning.write_tuning(res, tmp_path / "tuned")
    names = sorted(p.name for p in out.iterdir())
    assert names == ["tuned_fuzzy_pid.toml", "tuned_pid.toml", "tuning.json", "tuning.png"]
    for k, r in res.items():
        back = load_scenario(out / tuning.tuned_filename(k))
        assert back.to_dict() == r.scenario.to_dict()
    data = json.loads((out / "tuning.json").read_text())
    assert data["pid"]["n_simulations"] == data["fuzzy-pid"]["n_simulations"] == 10
    assert len(data["fuzzy-pid"]["history"]) == 10
    assert data["pid"]["gains"]["xy.kp"]["x"]["start"] == paper.controller.x.kp
    with pytest.raises(SlungloadError, match="exists"):
        tuning.write_tuning(res, out)


# --------------------------------------------------------------------------- #
# Robustness
# --------------------------------------------------------------------------- #


def test_robustness_grid_shape_and_conditions(paper):
    seen = []

    def runner(s):
        seen.append(s)
        return fake_runner(s)

    study = robustness.run_robustness(paper, work=Work(runner=runner, workers=1))
    assert len(study.grid.conditions()) == 5 * 5 * 3
    assert len(study.rows) == len(seen) == 2 * 75
    for row, s in zip(study.rows, seen, strict=True):
        assert s.controller.kind == row["controller"]
        assert s.plant.load_mass == row["load mass (kg)"]
        assert s.plant.cable_length == row["cable (m)"]
        assert s.disturbance.wind_force_uav == (row["wind x (N)"], 0.0, 0.0)
        # the controller is unchanged ...
        assert s.controller.nominal.load_mass == paper.plant.load_mass
        # ... but for its position integral limits, sized for the grid (same everywhere)
        assert s.controller.x == paper.controller.x.model_copy(update={"integral_limit": 1.5})
        assert s.controller.z.integral_limit == study.integral_limits[row["controller"]]["z"]
    assert {r["load mass (kg)"] for r in study.rows} == {0.05, 0.1, 0.2, 0.35, 0.5}
    assert list(study.shares) == ["cost"]  # the fake runs have no headline figures
    assert len(study.pairs) == 75 * len(study.shares)


def test_robustness_rejects_bad_levels():
    with pytest.raises(ConfigError, match="masses"):
        robustness.RobustnessGrid(masses=(0.1, -0.2))
    with pytest.raises(ConfigError, match="gusts"):
        robustness.RobustnessGrid(gusts=(-1.0,))


_COND = {"load mass (kg)": 0.5, "cable (m)": 0.3, "wind x (N)": 2.0, "gust std (N)": 0.0}


def test_steady_corrections_follow_from_the_force_balance(paper):
    p = paper.plant.params()
    g, big_m, m_nom = p.g, p.M, p.m  # 9.81, 1.8, 0.2
    need = robustness.steady_correction(paper, _COND)
    assert need["z"] == pytest.approx((0.5 - m_nom) * g / (big_m + m_nom), rel=1e-12)
    assert need["x"] == pytest.approx(2.0 / (big_m + m_nom), rel=1e-12)
    assert need["y"] == 0.0
    knows = robustness.steady_correction(paper, _COND, controller_knows_load=True)
    assert knows["z"] == pytest.approx(0.0, abs=1e-12)
    assert knows["x"] == pytest.approx(2.0 / (big_m + 0.5), rel=1e-12)


def test_integral_limits_sized_for_the_grid_and_where_the_scenarios_bind(paper):
    grid = robustness.RobustnessGrid()
    own = robustness.integral_limits(paper, grid, "scenario")
    assert own == {"x": 0.5, "y": 0.5, "z": 0.5}
    sized = robustness.integral_limits(paper, grid)
    assert sized["x"] == pytest.approx(0.5 + 2.0 / 2.0, rel=1e-12)
    assert sized["y"] == 0.5
    assert sized["z"] == pytest.approx(0.5 + 0.3 * 9.81 / 2.0, rel=1e-12)
    assert robustness.clamp_bound_conditions(paper, grid, sized) == []
    # by hand: z binds at m = 0.05, 0.35, 0.5 kg (|dm| g / 2 kg = 0.74, 0.74, 1.47 m/s^2
    # > 0.5), not at 0.1 kg (0.49); x binds at 2 N (1.0 > 0.5), 1 N sits on the clamp.
    # 3 masses x 5 cables x 3 winds + 2 masses x 5 cables x 1 wind = 55 of 75
    bound = robustness.clamp_bound_conditions(paper, grid, own)
    assert len(bound) == 55
    s = robustness.condition_scenario(paper, "pid", _COND, limits=sized)
    assert s.controller.z.integral_limit == sized["z"] and s.controller.x.integral_limit == 1.5
    with pytest.raises(ConfigError, match="integral_limits must be one of sized, scenario"):
        robustness.integral_limits(paper, grid, "none")


def test_the_robustness_headline_says_when_a_limit_drives_it(paper):
    grid = robustness.RobustnessGrid(masses=(0.05, 0.2), cables=(0.3,), winds=(0.0,))
    sized = robustness.run_robustness(paper, grid, work=Work(runner=fake_runner, workers=1))
    assert "sized for the grid" in sized.headline() and "No limit binds" in sized.headline()
    kept = robustness.run_robustness(
        paper, grid, limits="scenario", work=Work(runner=fake_runner, workers=1)
    )
    assert "driven by these limits: in 1 of 2 conditions (50%) the z integrator" in (
        kept.headline()
    )


def test_write_robustness(paper, tmp_path):
    grid = robustness.RobustnessGrid(masses=(0.1, 0.5), cables=(0.3,), winds=(0.0, 1.0))
    study = robustness.run_robustness(paper, grid, work=Work(runner=fake_runner, workers=1))
    out = robustness.write_robustness(study, tmp_path / "rob")
    assert {p.name for p in out.iterdir()} == {
        "robustness.csv", "robustness_pairs.csv", "robustness.md", "robustness_heatmap.png",
        "robustness.json", "robustness_costs.png",
    }  # fmt: skip
    lines = (out / "robustness.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 4


# --------------------------------------------------------------------------- #
# Sensitivity
# --------------------------------------------------------------------------- #


def test_sensitivity_grid_shares_and_pairs(paper):
    seen = []

    def runner(s):
        seen.append(s)
        return fake_runner(s)

    study = sensitivity.run_sensitivity(paper, work=Work(runner=runner, workers=1))
    assert len(study.pid_rows) == 3 and len(study.fuzzy_rows) == 54 and len(seen) == 57
    assert [s.controller.kind for s in seen] == ["pid"] * 3 + ["fuzzy-pid"] * 54
    # recompute every share from the pairwise rows
    for metric, share in study.shares.items():
        rows = [p for p in study.pairs if p["metric"] == metric]
        assert len(rows) == 54
        wins = sum(p["fuzzy_pid"] < p["pid"] for p in rows)
        assert 0.0 <= share["share"] <= 1.0
        assert share["share"] == wins / 54
        assert share["fuzzy_wins"] + share["pid_wins"] + share["ties"] == 54
    # and every pair from the runs
    pid = {r["base_gain"]: r for r in study.pid_rows}
    for p in study.pairs:
        fz = next(r for r in study.fuzzy_rows if all(r[f] == p[f] for f in sensitivity.FACTORS))
        assert p["pid"] == common.figure_value(pid[p["base_gain"]], p["metric"])
        assert p["fuzzy_pid"] == common.figure_value(fz, p["metric"])
    marg = study.marginal_shares()
    assert set(marg) == set(sensitivity.FACTORS)
    assert all(0.0 <= v <= 1.0 for lv in marg.values() for d in lv.values() for v in d.values())


def test_sensitivity_scenarios(paper, tmp_path):
    pt = {"output_scale": 2.0, "quantisation": 0.5, "base_gain": 1.4, "error_sign": -1.0}
    s = sensitivity.point_scenario(paper, "fuzzy-pid", pt, mirrored_path=str(tmp_path / "m.toml"))
    c0, c = paper.controller, s.controller
    assert c.x.kp == pytest.approx(1.4 * c0.x.kp) and c.alpha.kd == pytest.approx(1.4 * c0.alpha.kd)
    assert c.z.kec == pytest.approx(0.5 * c0.z.kec) and c.y.scale_kd == pytest.approx(
        2 * c0.y.scale_kd
    )
    assert c.phi == c0.phi.model_copy(update={"kind": None})
    assert c.tuner == str(tmp_path / "m.toml")
    p = sensitivity.point_scenario(paper, "pid", {"base_gain": 0.7})
    assert p.controller.kind == "pid" and p.controller.z.ki == pytest.approx(0.7 * c0.z.ki)


def test_failed_fuzzy_run_loses_and_two_never_settling_runs_tie():
    ok = {"status": "completed", "a": 1.0, "b": math.inf}
    bad = {"status": "diverged", "a": 0.5, "b": math.inf}
    pairs = common.pairwise(ok, bad, ["a", "b"])
    assert [p["winner"] for p in pairs] == ["pid", "tie"]
    pairs = common.pairwise(ok, {**ok, "a": 0.9}, ["a", "b"])
    assert [p["winner"] for p in pairs] == ["fuzzy", "tie"]


def test_mirrored_tuner_is_the_original_at_minus_e_minus_ec():
    tuner = paper_tuner()
    mirrored = sensitivity.mirrored_tuner(tuner)
    e, ec = np.meshgrid(np.linspace(-3.5, 3.5, 57), np.linspace(-3.5, 3.5, 43))
    a = mirrored.evaluate({"e": e, "ec": ec})
    b = tuner.evaluate({"e": -e, "ec": -ec})
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=tol.FUZZY_ROUNDOFF_ATOL)
    # the table rule: row i, column j takes the original's row 6 - i, column 6 - j
    rules = {r.antecedent: r.consequent for r in tuner.rules}
    for r in mirrored.rules:
        assert r.consequent == rules[(8 - r.antecedent[0], 8 - r.antecedent[1])]


def test_mirrored_tuner_file_round_trips(tmp_path):
    from slungload.sim.build import load_tuner

    mirrored = sensitivity.mirrored_tuner(paper_tuner())
    path = sensitivity.write_tuner(mirrored, tmp_path / "mirrored.toml")
    back = load_tuner(str(path))
    x = np.linspace(-3, 3, 25)
    a, b = back.evaluate({"e": x, "ec": 0.3 * x}), mirrored.evaluate({"e": x, "ec": 0.3 * x})
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=tol.FUZZY_ROUNDOFF_ATOL)
    assert tomllib.loads(path.read_text())["format"] == "slungload-fuzzy"


def test_mirroring_an_asymmetric_tuner_is_refused():
    from slungload.fuzzy import Variable

    tuner = paper_tuner()
    e = tuner.inputs[0]
    skewed = Variable(e.name, (-3.0, 4.0), e.terms)
    with pytest.raises(ConfigError, match="symmetric"):
        sensitivity.mirrored_tuner(tuner.replace(inputs=(skewed, tuner.inputs[1])))


def test_write_sensitivity(paper, tmp_path):
    grid = sensitivity.SensitivityGrid(output_scale=(1.0, 2.0), quantisation=(1.0,),
                                       base_gain=(1.0,), error_sign=(1.0, -1.0))  # fmt: skip
    study = sensitivity.run_sensitivity(paper, grid, work=Work(runner=fake_runner, workers=1))
    out = sensitivity.write_sensitivity(study, tmp_path / "sens", scenario=paper)
    assert {p.name for p in out.iterdir()} == {
        "sensitivity_runs.csv", "sensitivity_pairs.csv", "sensitivity_shares.csv",
        "sensitivity.md", "sensitivity_heatmap.png", "tuner_mirrored.toml",
    }  # fmt: skip
    assert len((out / "sensitivity_runs.csv").read_text().splitlines()) == 1 + 1 + 4


def test_sensitivity_rejects_bad_levels():
    with pytest.raises(ConfigError, match="error_sign"):
        sensitivity.SensitivityGrid(error_sign=(1.0, 0.5))
    with pytest.raises(ConfigError, match="output_scale"):
        sensitivity.SensitivityGrid(output_scale=(0.0,))


# --------------------------------------------------------------------------- #
# Parallel runs and the command line
# --------------------------------------------------------------------------- #


def test_run_summaries_same_rows_for_any_workers(paper):
    scen = [paper.with_controller(k) for k in ("pid", "fuzzy-pid", "pid")]
    a = common.run_summaries(scen, work=Work(runner=fake_runner, workers=1))
    b = common.run_summaries(scen, work=Work(runner=fake_runner, workers=2))
    assert a == b
    with pytest.raises(ConfigError, match="workers"):
        common.run_summaries(scen, work=Work(runner=fake_runner, workers=0))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["tune", "--budget", "11"], "budget 11"),
        (["tune", "nonexistent.toml"], "no such scenario file"),
        (["tune", "--span", "0.5"], "span"),
        (["robustness", "--masses", "0.1,-1"], "masses"),
    ],
)
def test_cli_bad_input_exits_2(argv, message, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    assert message in capsys.readouterr().err


def test_cli_existing_output_folder(tmp_path, capsys):
    assert main(["tune", "--out", str(tmp_path)]) == 2
    assert "--overwrite" in capsys.readouterr().err


def _compare_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    p.add_argument("scenario", nargs="?", default="paper")
    p.add_argument("--out", default="results")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--no-ablation", action="store_true")
    cli_compare.add_compare_arguments(p)
    return p


def test_compare_extras_only_act_when_asked(tmp_path):
    p = _compare_parser()
    assert cli_compare.handle_compare_extras(p.parse_args([])) is None
    with pytest.raises(SlungloadError, match="no such folder"):
        cli_compare.handle_compare_extras(p.parse_args(["--tuned", str(tmp_path / "none")]))
    with pytest.raises(SlungloadError, match=r"tuned_pid\.toml"):
        cli_compare.handle_compare_extras(p.parse_args(["--tuned", str(tmp_path)]))
    with pytest.raises(SystemExit):
        p.parse_args(["--tuned", "x", "--sensitivity"])
    with pytest.raises(SlungloadError, match="only apply with"):
        cli_compare.handle_compare_extras(p.parse_args(["--margin", "0.1"]))
    # --duration shortens every form of compare (its help offers it unconditionally)
    assert cli_compare.handle_compare_extras(p.parse_args(["--duration", "5"])) is None


def test_margin_turns_small_differences_into_ties():
    assert common.outcome(1.0, 0.995) == "fuzzy"
    assert common.outcome(1.0, 0.995, margin=0.01) == "tie"
    assert common.outcome(1.0, 0.98, margin=0.01) == "fuzzy"
    assert common.outcome(0.98, 1.0, margin=0.01) == "pid"
    assert common.outcome(math.inf, 5.0, margin=0.5) == "fuzzy"
    assert common.outcome(math.inf, math.inf) == "tie"
    with pytest.raises(ConfigError, match="margin"):
        common.check_margin(1.5)


def test_sensitivity_with_a_margin_has_fewer_decided_pairs(paper):
    grid = sensitivity.SensitivityGrid(output_scale=(0.5, 2.0), quantisation=(1.0,),
                                       base_gain=(1.0,), error_sign=(1.0,))  # fmt: skip
    strict = sensitivity.run_sensitivity(paper, grid, work=Work(runner=fake_runner, workers=1))
    loose = sensitivity.run_sensitivity(
        paper, grid, margin=0.5, work=Work(runner=fake_runner, workers=1)
    )
    assert loose.margin == 0.5
    for m, s in strict.shares.items():
        assert loose.shares[m]["ties"] >= s["ties"]
        assert loose.shares[m]["fuzzy_wins"] <= s["fuzzy_wins"]
