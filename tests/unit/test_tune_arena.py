"""Tuning every arena controller: the spaces, the fair optimiser, what each parameter moves.

A fake runner (a smooth cost of the searched values, minimum off the start) keeps
the optimiser tests cheap; what the parameters do to the built controller is held
against python-control's ``lqr`` (the LQR input weight) and the hand-computed
shaper and gains.
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

from slungload.cli import main
from slungload.errors import ConfigError, MissingExtra
from slungload.sim.build import scenario_controller
from slungload.sim.scenario import load_scenario
from slungload.studies import common, tuning
from slungload.studies.arena import arena_name, arena_scenario
from slungload.studies.work import Work
from tests.tolerances import BASELINE_RICCATI_RTOL
from tests.unit.test_studies import FakeResult

BASELINES = ("lqr", "adrc", "geometric", "mpc")
SHAPED = ("zvd+pid", "ei+lqr")


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


class ValueRunner:
    """A cost of the searched values alone: sum of log(value / (1.7 start))^2 + 0.1."""

    def __init__(self, space: tuning.ParameterSpace, start) -> None:
        self.space = space
        self.start = {
            (p.name, t): tuning.target_value(start, p, t)
            for p in space.parameters
            for t in p.targets()
        }

    def __call__(self, scenario):
        e = 0.1
        for p in self.space.parameters:
            for t in p.targets():
                e += (
                    math.log(tuning.target_value(scenario, p, t) / (1.7 * self.start[p.name, t]))
                    ** 2
                )
        return FakeResult(scenario, e)


def test_each_arena_name_has_a_space_of_three_to_eight_parameters():
    pid = tuning.parameter_space("pid").names
    for name in BASELINES:
        n = len(tuning.parameter_space(name).names)
        assert 3 <= n <= 8, (name, n)
    assert tuning.parameter_space("zvd+pid").names == (*pid, "shaper.frequency")
    assert "mpc.horizon" not in tuning.parameter_space("mpc").names
    for bad in ("lqx", "zz+pid", "all", "zvd+zv+pid"):
        with pytest.raises(ConfigError, match=r"unknown controller|--controllers"):
            tuning.parameter_space(bad)


@pytest.mark.parametrize("name", [*BASELINES, *SHAPED])
def test_tuned_cost_never_above_the_start_and_first_member_is_the_start(paper, name):
    if name == "mpc":
        pytest.importorskip("osqp")
    space = tuning.parameter_space(name)
    start = arena_scenario(paper, name)
    runner = ValueRunner(space, start)
    res = tuning.tune(paper, name, 10, seed=2, work=Work(workers=1, runner=runner))
    assert np.all(res.evaluated[0] == 0.0)
    assert res.start_cost == common.tracking_cost(runner(start))
    assert res.cost == res.history.min() <= res.start_cost
    assert arena_name(res.scenario) == name
    assert res.scenario.controller.phi == start.controller.phi  # attitude loop untouched


def _doubled(paper, name: str, pname: str):
    space = tuning.parameter_space(name)
    u = np.zeros(len(space.names))
    u[space.names.index(pname)] = math.log10(2.0)
    start = arena_scenario(paper, name)
    return scenario_controller(start), scenario_controller(space.apply(start, u))


def test_doubling_the_lqr_input_weight_changes_the_gain_as_python_control_says(paper):
    before, after = _doubled(paper, "lqr", "lqr.thrust")
    assert after.weights.thrust == 2.0 * before.weights.thrust
    d = after.design
    assert d.R[0, 0] == 2.0 * before.design.R[0, 0] and d.R[1, 1] == before.design.R[1, 1]
    K_ref, _, _ = control.lqr(d.A, d.B, d.Q, d.R)
    scale = np.abs(K_ref).max()
    np.testing.assert_allclose(d.K, K_ref, rtol=0, atol=BASELINE_RICCATI_RTOL * scale)
    assert np.abs(d.K - before.design.K).max() > 1e-3 * scale


def _lqr(c, field):
    return getattr(c.weights, field)


def _adrc(c, pname):
    group, _, which = pname.removeprefix("adrc.").partition("_")
    if pname.startswith("swing."):
        g = c.channels["alpha"].gains
        return g.kp if pname.endswith("kp") else g.kd
    if group == "b0":
        return c.channels["x"].config.b0
    ch = {"position": "x", "height": "z"}[group]
    return getattr(c.channels[ch].config, which)


def _geometric(c, pname):
    gains = c.law_gains
    parts = pname.split(".")
    if len(parts) == 2:
        return getattr(gains, parts[1])
    vector = getattr(gains, parts[1])
    return vector[0] if parts[2] == "xy" else vector[2]


def _mpc(c, pname):
    if pname == "mpc.ki.z":
        return c.ki[2]
    return getattr(c.weights, pname.split(".")[1])


GETTERS = {
    "lqr": lambda c, p: _lqr(c, p.split(".")[1]),
    "adrc": _adrc,
    "geometric": _geometric,
    "mpc": _mpc,
}


@pytest.mark.parametrize("name", BASELINES)
def test_every_parameter_of_a_space_reaches_the_controller(paper, name):
    """Doubling one multiplier doubles exactly the controller's value it names."""
    if name == "mpc":
        pytest.importorskip("osqp")
    get = GETTERS[name]
    for pname in tuning.parameter_space(name).names:
        before, after = _doubled(paper, name, pname)
        assert get(after, pname) == pytest.approx(2.0 * get(before, pname), rel=1e-15), pname
    # a vector gain's xy parameter moves x and y, not z
    if name == "geometric":
        before, after = _doubled(paper, name, "geometric.kx.xy")
        assert after.law_gains.kx[1] == 2.0 * before.law_gains.kx[1]
        assert after.law_gains.kx[2] == before.law_gains.kx[2]


def test_shaper_frequency_parameter_starts_at_the_nominal_swing_frequency(paper):
    before, after = _doubled(paper, "zvd+pid", "shaper.frequency")
    w = math.sqrt((1.8 + 0.2) * 9.81 / (1.8 * 0.3))  # hand-computed hover swing frequency
    # ZVD: impulses at 0, pi / w, 2 pi / w (undamped)
    assert before.shaper.times[1] == pytest.approx(math.pi / w, rel=1e-12)
    assert after.shaper.times[1] == pytest.approx(math.pi / (2.0 * w), rel=1e-12)


def test_write_tuning_names_the_files_and_keeps_the_old_ones(paper, tmp_path):
    results = {}
    for name in ("pid", "lqr", "zvd+pid"):
        space = tuning.parameter_space(name)
        runner = ValueRunner(space, arena_scenario(paper, name))
        results[name] = tuning.tune(paper, name, 10, seed=0, work=Work(workers=1, runner=runner))
    out = tuning.write_tuning(results, tmp_path / "tuned")
    files = sorted(p.name for p in out.glob("tuned_*.toml"))
    assert files == ["tuned_lqr.toml", "tuned_pid.toml", "tuned_zvd_pid.toml"]
    for name, res in results.items():
        back = load_scenario(out / tuning.tuned_filename(name))
        assert back.to_dict() == res.scenario.to_dict() and arena_name(back) == name
    data = json.loads((out / "tuning.json").read_text())
    assert data["pid"]["gains"]["xy.kp"]["x"]["start"] == paper.controller.x.kp
    assert data["lqr"]["gains"]["lqr.thrust"]["lqr.thrust"]["start"] == paper.lqr.thrust
    assert set(data["zvd+pid"]["gains"]["shaper.frequency"]) == {"shaper.frequency"}


def test_tune_cli_refuses_an_unknown_controller(tmp_path, capsys):
    rc = main(["tune", "--controller", "pid,lqx", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err
    assert "--controller: unknown controller 'lqx'" in err and "both" in err
    assert not (tmp_path / "o").exists()


def test_compare_tuned_refuses_a_file_whose_name_and_content_disagree(paper, tmp_path):
    from slungload.cli.compare import tuned_scenarios
    from slungload.errors import SlungloadError
    from slungload.sim.scenario import scenario_to_toml

    (tmp_path / "tuned_lqr.toml").write_text(scenario_to_toml(paper.with_controller("adrc")))
    with pytest.raises(SlungloadError, match=r"flies 'adrc'.*expected tuned_adrc\.toml"):
        tuned_scenarios(tmp_path)
    (tmp_path / "tuned_lqr.toml").unlink()
    with pytest.raises(SlungloadError, match="no tuned files"):
        tuned_scenarios(tmp_path)


def test_a_design_the_table_makes_impossible_is_a_config_error_naming_the_table(paper):
    from slungload.sim.build import build_run

    zero = dict.fromkeys(
        ("position", "velocity", "tilt", "yaw", "body_rate", "swing", "swing_rate", "integral",
         "yaw_integral"), 0.0,
    )  # fmt: skip
    s = paper.model_copy(update={"lqr": paper.lqr.model_copy(update=zero)})
    with pytest.raises(
        ConfigError, match=r"^\[lqr\]: building the LQI controller from the scenario failed"
    ):
        build_run(s.with_controller("lqr"))


def test_tuning_an_mpc_without_osqp_fails_before_any_run(paper, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "osqp", None)
    calls = []
    with pytest.raises(MissingExtra, match=r"pip install 'slungload\[arena\]'"):
        tuning.tune(paper, "mpc", 10, work=Work(workers=1, runner=calls.append))
    assert calls == []
