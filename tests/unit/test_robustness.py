"""The robustness study over N controllers: aggregates by hand, names, tuned files, CLI.

The aggregates are held against values computed by hand on a tiny synthetic set of
rows (small integers and halves, so medians and maxima are exact in binary and are
compared with ``==``). Runs use the fake runner of ``test_studies`` (no simulation).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slungload.cli import main
from slungload.cli import robustness as cli_robustness
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario, scenario_to_toml
from slungload.studies import robustness
from slungload.studies.common import FAILURE_PENALTY
from slungload.studies.tuning import tuned_filename
from slungload.studies.work import Work
from tests.unit.test_studies import fake_runner


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


def _row(controller, mass, cost, status="completed", **figures):
    cond = {"load mass (kg)": mass, "cable (m)": 0.3, "wind x (N)": 0.0, "gust std (N)": 0.0}
    return {"controller": controller, **cond, "status": status, "cost": cost, **figures}


# Four conditions (masses 1..4) x two controllers. By hand:
#   mass 1: pid 3,  lqr 5                -> pid lowest cost
#   mass 2: pid 1,  lqr failed (penalty) -> pid (a failed run never has the lowest)
#   mass 3: pid 7,  lqr 4                -> lqr
#   mass 4: pid 2,  lqr 2                -> tie: no single lowest
# pid: 4 runs, 0 failures, cost median (2 + 3) / 2 = 2.5, max 7
# lqr: 4 runs, 1 failure, cost over the completed (5, 4, 2): median 4, max 5
ROWS = [
    _row("pid", 1.0, 3.0, **{"x RMSE (m)": 0.5, "effort U1 (N s)": 10.0}),
    _row("lqr", 1.0, 5.0, **{"x RMSE (m)": 0.25, "effort U1 (N s)": 12.0}),
    _row("pid", 2.0, 1.0, **{"x RMSE (m)": 1.5, "effort U1 (N s)": 11.0}),
    _row("lqr", 2.0, 1.5 * FAILURE_PENALTY, "diverged", **{"x RMSE (m)": 0.0}),
    _row("pid", 3.0, 7.0, **{"x RMSE (m)": 2.0, "effort U1 (N s)": 9.0}),
    _row("lqr", 3.0, 4.0, **{"x RMSE (m)": 1.0, "effort U1 (N s)": 8.0}),
    _row("pid", 4.0, 2.0, **{"x RMSE (m)": 1.0, "effort U1 (N s)": 10.0}),
    _row("lqr", 4.0, 2.0, **{"x RMSE (m)": 0.5, "effort U1 (N s)": 14.0}),
]


def test_key_figures_in_order_with_the_effort_columns():
    assert robustness.key_figures(ROWS) == ["cost", "x RMSE (m)", "effort U1 (N s)"]


def test_controller_stats_against_hand_computed_values():
    stats = robustness.controller_stats(ROWS, ["pid", "lqr"])
    pid, lqr = stats["pid"], stats["lqr"]
    assert (pid["runs"], pid["failures"]) == (4, 0)
    assert (lqr["runs"], lqr["failures"]) == (4, 1)
    assert pid["figures"]["cost"] == {"median": 2.5, "max": 7.0, "n": 4}
    assert lqr["figures"]["cost"] == {"median": 4.0, "max": 5.0, "n": 3}
    # x RMSE: pid (0.5, 1.5, 2, 1) -> median 1.25, max 2; lqr completed (0.25, 1, 0.5)
    assert pid["figures"]["x RMSE (m)"] == {"median": 1.25, "max": 2.0, "n": 4}
    assert lqr["figures"]["x RMSE (m)"] == {"median": 0.5, "max": 1.0, "n": 3}
    # effort: the failed run has none; lqr (12, 8, 14) -> median 12, max 14
    assert lqr["figures"]["effort U1 (N s)"] == {"median": 12.0, "max": 14.0, "n": 3}
    # a controller without rows: counts 0, NaN statistics
    none = robustness.controller_stats(ROWS, ["adrc"])["adrc"]
    assert (none["runs"], none["failures"]) == (0, 0)
    assert math.isnan(none["figures"]["cost"]["median"])


def test_lowest_cost_shares_against_hand_computed_values():
    r = robustness.lowest_shares(ROWS, ["pid", "lqr"])
    assert r["n"] == 4
    assert r["wins"] == {"pid": 2, "lqr": 1}
    assert r["none"] == 1
    assert r["share"] == {"pid": 0.5, "lqr": 0.25}
    # x RMSE: lqr lower at masses 1, 3, 4; at 2 its run failed -> pid
    x = robustness.lowest_shares(ROWS, ["pid", "lqr"], "x RMSE (m)")
    assert x["wins"] == {"pid": 1, "lqr": 3}
    # a margin of 50 %: 3 vs 5 (gap 2 < 2.5) and 7 vs 4 (3 < 3.5) no longer count
    m = robustness.lowest_shares(ROWS, ["pid", "lqr"], margin=0.5)
    assert m["wins"] == {"pid": 1, "lqr": 0}
    assert m["none"] == 3


def test_lowest_shares_of_three_controllers_need_every_other_beaten():
    rows = [
        _row("pid", 1.0, 3.0),
        _row("lqr", 1.0, 2.0),
        _row("adrc", 1.0, 2.0),  # ties lqr: nobody is lowest
        _row("pid", 2.0, 3.0),
        _row("lqr", 2.0, 4.0),
        _row("adrc", 2.0, 3.5),  # pid lowest
    ]
    r = robustness.lowest_shares(rows, ["pid", "lqr", "adrc"])
    assert r["wins"] == {"pid": 1, "lqr": 0, "adrc": 0}
    assert r["none"] == 1


def _study(controllers, limits, rows=ROWS):
    grid = robustness.RobustnessGrid(masses=(1.0, 2.0, 3.0, 4.0), cables=(0.3,), winds=(0.0,))
    lim = {key: {"x": 1.0, "y": 0.5, "z": 2.0} for key in limits}
    own = {key: {"x": 0.5, "y": 0.5, "z": 0.5} for key in limits}
    bound = {key: [] for key in limits}
    return robustness.RobustnessStudy(
        grid, list(rows), [], {}, 0.0, "sized", lim, own, bound, tuple(controllers)
    )


def test_the_headline_says_what_the_integral_limits_apply_to():
    study = _study(("pid", "lqr"), ("pid",))
    text = study.headline()
    assert "cascade channels (pid) sized for the grid: x 1, y 0.5, z 2 m/s^2" in text
    assert "The limits apply to the cascade only: lqr keep their own integral action" in text
    only = _study(("lqr",), ()).headline()
    assert "No cascade controller flown" in only and "does not apply" in only
    md = study.stats_markdown()
    assert "| cost: median (max) | 2.5 (7) | 4 (5) |" in md
    assert "| failures | 0 | 1 |" in md
    rank = study.ranking_markdown()
    assert "| pid | 2 | 50% |" in rank and "| lqr | 1 | 25% |" in rank
    assert "| no single lowest (tie or all failed) | 1 | 25% |" in rank


def test_cascade_kinds_come_from_the_channel_schema():
    assert set(robustness.cascade_kinds()) == {"pid", "fuzzy-pid"}


def test_unknown_controller_is_refused_before_any_run(paper):
    calls = []

    def runner(s):
        calls.append(s)
        return fake_runner(s)

    with pytest.raises(ConfigError, match=r"'nope': .*unknown controller 'nope'; allowed"):
        robustness.run_robustness(
            paper, controllers=("pid", "nope"), work=Work(runner=runner, workers=1)
        )
    with pytest.raises(ConfigError, match="at least one controller"):
        robustness.run_robustness(paper, controllers=(), work=Work(runner=runner, workers=1))
    assert calls == []


def test_a_shaper_is_set_in_the_scenarios_shaper_table(paper):
    s = robustness.controller_scenario(paper, "zvd+pid")
    assert s.shaper.kind == "zvd" and s.controller.kind == "pid"
    # a plain name is the unshaped controller, whatever the scenario's shaper
    plain = robustness.controller_scenario(s, "fuzzy-pid")
    assert plain.shaper.kind == "none" and plain.controller.kind == "fuzzy-pid"


def test_one_controller_alone_and_its_files(paper, tmp_path):
    grid = robustness.RobustnessGrid(masses=(0.1, 0.5), cables=(0.3,), winds=(0.0,))
    study = robustness.run_robustness(
        paper, grid, controllers=("pid",), work=Work(runner=fake_runner, workers=1)
    )
    assert [r["controller"] for r in study.rows] == ["pid", "pid"]
    assert study.pairs == [] and study.shares == {}
    out = robustness.write_robustness(study, tmp_path / "rob")
    assert {p.name for p in out.iterdir()} == {
        "robustness.csv", "robustness.md", "robustness.json", "robustness_costs.png"
    }  # fmt: skip
    data = json.loads((out / "robustness.json").read_text())
    assert data["controllers"] == ["pid"]
    assert data["integral_limits"]["applies_to"] == ["pid"]
    assert data["per_controller"]["pid"]["runs"] == 2
    costs = [r["cost"] for r in study.rows]
    assert data["per_controller"]["pid"]["figures"]["cost"]["max"] == max(costs)
    assert data["lowest"]["cost"]["wins"] == {"pid": 2}
    assert len(data["rows"]) == 2
    assert data["fuzzy_pid_vs_pid"] is None


def _write_tuned(folder, scenario, kind, kp):
    s = scenario.with_controller(kind)
    ctrl = s.controller.model_copy(update={"x": s.controller.x.model_copy(update={"kp": kp})})
    s = s.model_copy(update={"controller": ctrl})
    (folder / tuned_filename(kind)).write_text(scenario_to_toml(s))


def test_tuned_scenarios_fly_their_own_gains(paper, tmp_path):
    _write_tuned(tmp_path, paper, "pid", 4.25)
    _write_tuned(tmp_path, paper, "fuzzy-pid", 1.75)
    tuned = robustness.load_tuned(tmp_path, ["pid", "fuzzy-pid"])
    seen = []

    def runner(s):
        seen.append((s.controller.kind, s.controller.x.kp))
        return fake_runner(s)

    grid = robustness.RobustnessGrid(masses=(0.1,), cables=(0.3,), winds=(0.0, 1.0))
    study = robustness.run_robustness(
        paper,
        grid,
        scenarios={k: s for k, (s, _) in tuned.items()},
        work=Work(runner=runner, workers=1),
    )
    assert seen == [("pid", 4.25), ("fuzzy-pid", 1.75)] * 2
    assert len(study.pairs) == 2 * len(study.shares)


def test_missing_tuned_files_are_listed(paper, tmp_path):
    _write_tuned(tmp_path, paper, "pid", 4.0)
    with pytest.raises(ConfigError) as err:
        robustness.load_tuned(tmp_path, ["pid", "fuzzy-pid"])
    msg = str(err.value)
    assert "missing: tuned_fuzzy_pid.toml; found: tuned_pid.toml" in msg
    with pytest.raises(ConfigError, match="no such folder"):
        robustness.load_tuned(tmp_path / "nope", ["pid"])


def test_named_grids():
    assert tuple(robustness.GRIDS) == cli_robustness.GRID_NAMES
    assert robustness.GRIDS["full"] == robustness.RobustnessGrid()
    small = robustness.GRIDS["small"]
    assert len(small.conditions()) == 3 * 3 * 3
    # the same extremes as the full grid, so the sized integral limits are the same
    for levels in ("masses", "cables", "winds"):
        a, b = getattr(small, levels), getattr(robustness.GRIDS["full"], levels)
        assert (min(a), max(a)) == (min(b), max(b))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--controllers", "pid,nope"], "--controllers: unknown controller 'nope'; allowed:"),
        (["--controllers", ","], "--controllers: give at least one name, or all"),
        (["--grid", "huge"], "invalid choice: 'huge'"),
        (["my.toml", "--tuned", "somewhere"], "give either a scenario"),
    ],
)
def test_cli_bad_input_exits_2(argv, message, capsys, tmp_path):
    out = tmp_path / "o"
    if argv[0] == "my.toml":
        (tmp_path / "my.toml").write_text(scenario_to_toml(load_scenario("paper")))
        argv = [str(tmp_path / "my.toml"), *argv[1:]]
    assert main(["robustness", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_cli_missing_tuned_file_exits_2(paper, capsys, tmp_path):
    _write_tuned(tmp_path, paper, "pid", 4.0)
    out = tmp_path / "o"
    argv = ["robustness", "--tuned", str(tmp_path), "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "missing: tuned_fuzzy_pid.toml; found: tuned_pid.toml" in err
    assert not out.exists()


def test_cost_strip_draws_every_completed_cost():
    from slungload.plots import studies as plots

    costs = {"pid": np.array([3.0, 1.0, 7.0]), "lqr": np.array([5.0, 4.0])}
    fig = plots.cost_strip(costs, {"lqr": 1})
    ax = fig.axes[0]
    dots = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert [sorted(ln.get_ydata()) for ln in dots] == [[1.0, 3.0, 7.0], [4.0, 5.0]]
    # x positions: each box's dots spread around its index, in the order of their cost
    x_pid = dots[0].get_xdata()
    assert np.all(np.abs(x_pid - 0) <= 0.18) and np.argsort(x_pid).tolist() == [1, 0, 2]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["PID", "LQI\n(1 failed)"]  # the names of the printed tables


@pytest.fixture
def fake_study(monkeypatch):
    """``run_robustness`` on the fake runner, in this process, for the command line."""
    real = robustness.run_robustness
    calls = []

    def run(*args, **kwargs):
        calls.append(kwargs)
        work = (kwargs.get("work") or Work()).but(runner=fake_runner, workers=1)
        return real(*args, **{**kwargs, "work": work})

    monkeypatch.setattr(robustness, "run_robustness", run)
    return calls


def test_cli_small_grid_and_one_text_of_names(fake_study, tmp_path, capsys):
    out = tmp_path / "o"
    argv = ["robustness", "--grid", "small", "--winds", "0", "--controllers", "pid,pid",
            "--no-report", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    data = json.loads((out / "robustness.json").read_text())
    assert data["grid"]["conditions"] == 3 * 3 * 1  # --winds replaced the small grid's winds
    assert data["grid"]["load mass (kg)"] == [0.05, 0.2, 0.5]
    assert data["controllers"] == ["pid"]  # repeats dropped
    assert "robustness: 9 conditions x 1 controller = 9 runs" in capsys.readouterr().err
    paper = load_scenario("paper")
    grid = robustness.RobustnessGrid(masses=(0.1,), cables=(0.3,), winds=(0.0,))
    one = robustness.run_robustness(paper, grid, controllers="pid, fuzzy-pid")
    assert one.controllers == ("pid", "fuzzy-pid")


def test_cli_tuned_flies_the_tuned_files(fake_study, paper, tmp_path):
    _write_tuned(tmp_path, paper, "pid", 4.25)
    _write_tuned(tmp_path, paper, "fuzzy-pid", 1.75)
    out = tmp_path / "o"
    argv = ["robustness", "--tuned", str(tmp_path), "--masses", "0.1", "--cables", "0.3",
            "--winds", "0", "--no-report", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    scenarios = fake_study[0]["scenarios"]
    assert scenarios["pid"].controller.x.kp == 4.25
    assert scenarios["fuzzy-pid"].controller.x.kp == 1.75
    data = json.loads((out / "robustness.json").read_text())
    assert data["sources"] == {
        "pid": str(tmp_path / "tuned_pid.toml"),
        "fuzzy-pid": str(tmp_path / "tuned_fuzzy_pid.toml"),
    }
    assert "Scenarios flown: pid: " in (out / "robustness.md").read_text()
