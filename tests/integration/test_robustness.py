"""``slungload robustness --controllers`` with the real simulator on a 2 x 1 x 1 grid.

The written statistics are checked against runs flown here, one by one, with
``simulate`` on the study's own condition scenarios: the rows must be those runs
bit for bit, and the median, worst case and lowest-cost count follow by hand.
"""

from __future__ import annotations

import json
import math

import pytest

from slungload.cli import main
from slungload.experiment import simulate
from slungload.sim.scenario import load_scenario
from slungload.studies import common, robustness
from tests import tolerances as tol

DURATION = 3.0  # s: short; every figure of the table is defined on it


@pytest.mark.slow
def test_robustness_cli_two_controllers_on_a_real_grid(tmp_path, capsys):
    out = tmp_path / "rob"
    argv = ["robustness", "--controllers", "pid,fuzzy-pid", "--masses", "0.1,0.5",
            "--cables", "0.3", "--winds", "0", "--duration", str(DURATION), "--workers", "1",
            "--no-report", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "cascade channels (pid, fuzzy-pid) sized for the grid" in printed
    data = json.loads((out / "robustness.json").read_text())
    assert data["controllers"] == ["pid", "fuzzy-pid"]
    assert data["grid"]["conditions"] == 2
    assert {"robustness_pairs.csv", "robustness_heatmap.png", "robustness_costs.png"} <= {
        p.name for p in out.iterdir()
    }

    paper = load_scenario("paper")
    grid = robustness.RobustnessGrid(masses=(0.1, 0.5), cables=(0.3,), winds=(0.0,))
    limits = robustness.integral_limits(paper, grid)
    costs: dict[str, list[float]] = {"pid": [], "fuzzy-pid": []}
    rmse: dict[str, list[float]] = {"pid": [], "fuzzy-pid": []}
    for cond in grid.conditions():
        for kind in costs:
            s = robustness.condition_scenario(paper, kind, cond, DURATION, limits=limits)
            result = simulate(s)
            assert result.status.value == "completed"
            row = next(
                r for r in data["rows"]
                if r["controller"] == kind and r["load mass (kg)"] == cond["load mass (kg)"]
            )  # fmt: skip
            assert row["cost"] == common.tracking_cost(result)  # the same run, bit for bit
            assert row["alpha swing RMS (deg)"] == math.degrees(
                result.metrics["swing"]["alpha"]["rms"]
            )
            costs[kind].append(common.tracking_cost(result))
            rmse[kind].append(result.metrics["position"]["z"]["rmse"])

    for kind in costs:
        stats = data["per_controller"][kind]
        assert (stats["runs"], stats["failures"]) == (2, 0)
        cost = stats["figures"]["cost"]
        assert cost["median"] == pytest.approx(sum(costs[kind]) / 2, rel=tol.METRIC_ROUNDOFF_RTOL)
        assert cost["max"] == max(costs[kind])
        assert stats["figures"]["z RMSE (m)"]["max"] == max(rmse[kind])
    # lowest cost per condition, by hand
    wins = {"pid": 0, "fuzzy-pid": 0}
    for p, f in zip(costs["pid"], costs["fuzzy-pid"], strict=True):
        if p != f:
            wins["pid" if p < f else "fuzzy-pid"] += 1
    assert data["lowest"]["cost"]["wins"] == wins
    # the pairwise section agrees with the ranking on the cost
    assert data["fuzzy_pid_vs_pid"]["cost"]["fuzzy_wins"] == wins["fuzzy-pid"]
