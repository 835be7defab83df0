"""Calibration with the real simulator: known choices recovered, the command end to end.

The recovery test builds a synthetic "paper" table from our own simulation at known
choices (a gain multiplier, an initial position and a set of metric definitions) and
asks the calibration, with a small budget, to find them again.
"""

from __future__ import annotations

import json
import math

import pytest

from slungload.cli import main
from slungload.experiment import simulate
from slungload.sim.scenario import load_scenario
from slungload.studies import calibration as cal
from slungload.studies.compare import PAPER_FIGURES
from slungload.studies.work import Work
from tests import tolerances as tol

SHORT = 20.0  # s: long enough for the metrics' 10 s final window and the x transient


@pytest.mark.slow
def test_recovers_known_choices_from_our_own_simulation():
    base = load_scenario("paper", controller="pid", overrides={"duration": SHORT})
    space = cal.calibration_space("pid", span=4.0, initial={"x": (0.0, 1.0)}, gains=("z.kp",))
    truth = [math.log10(2.0), 0.4]  # z.kp x 2, the UAV starting at x = 0.4 m
    variants = cal.figure_variants(simulate(space.apply(base, truth)))
    definition = {
        "position_response": "settling 5 %",
        "swing_error": "rms",
        "swing_response": "settling 2 %",
    }
    table = {}
    for group, name in definition.items():
        table.update(variants[group][name])
    res = cal.calibrate(base, "pid", 60, seed=0, paper=table, space=space, work=Work(workers=2))
    assert res.distance <= tol.CALIBRATION_RECOVERY_MAX_DISTANCE
    assert 10 ** res.x[0] == pytest.approx(2.0, rel=tol.CALIBRATION_RECOVERY_GAIN_RTOL)
    assert res.x[1] == pytest.approx(0.4, abs=tol.CALIBRATION_RECOVERY_POSITION_ATOL)
    # the definitions that change the figures are found again (the swing band is not
    # checked: on these runs 2 % and 5 % of the peak are both below the 0.5 deg floor)
    assert res.best.definition["position_response"] == "settling 5 %"
    assert res.best.definition["swing_error"] == "rms"
    # the distance of the start (z.kp x 1, x0 = 0) is far larger
    assert res.start.distance > 10 * res.distance


@pytest.mark.slow
def test_cli_calibrate_writes_a_reproducible_folder(tmp_path, capsys):
    args = ["calibrate", "--budget", "10", "--duration", "10", "--fuzzy-inference", "table",
            "--seed", "2"]  # fmt: skip
    out1, out2 = tmp_path / "a", tmp_path / "b"
    assert main([*args, "--workers", "1", "--out", str(out1)]) == 0
    text = capsys.readouterr().out
    assert "| controller | figure | paper | calibrated | residual |" in text
    assert main([*args, "--workers", "2", "--out", str(out2)]) == 0
    names = sorted(p.name for p in out1.iterdir())
    assert names == [
        "calibrated_fuzzy_pid.toml",
        "calibrated_pid.toml",
        "calibration.csv",
        "calibration.json",
        "calibration.md",
        "calibration.png",
    ]
    # the same seed gives the same search whatever the number of workers
    for name in ("calibration.json", "calibration.csv", "calibration.md", "calibrated_pid.toml"):
        assert (out1 / name).read_text() == (out2 / name).read_text(), name
    data = json.loads((out1 / "calibration.json").read_text())
    for kind in ("pid", "fuzzy-pid"):
        d = data[kind]
        assert len(d["history"]) == 10 and d["best_distance"] == min(d["history"])
        assert d["paper"] == {k: float(v) for k, v in PAPER_FIGURES[kind].items()}
        # the written scenario flies to the same distance, bit for bit
        s = load_scenario(out1 / cal.calibrated_filename(kind))
        assert s.simulation.fuzzy_inference == "table" and s.duration == 10.0
        again = cal.match(simulate(s), d["paper"])
        assert again.distance == d["best_distance"]
        assert again.definition == d["definition"]
    assert {r["definitions of"] for r in data["ordering"]} == {
        "PID",
        "fuzzy PID",
        "PID, fuzzy PID on PID's base",
    }
    # an existing folder is not replaced without --overwrite
    assert main([*args, "--out", str(out1)]) == 2
    assert "--overwrite" in capsys.readouterr().err


@pytest.mark.slow
def test_calibration_on_a_dask_cluster_equals_local(tmp_path):
    pytest.importorskip("distributed", reason="dask.distributed is not installed")
    from tests.integration.test_dask import local_cluster

    base = load_scenario("paper", overrides={"duration": 10.0})
    kw = {"budget": 10, "seed": 4}
    local = cal.calibrate(base, "pid", **kw, work=Work(workers=1))
    with local_cluster(tmp_path, 1) as (address, _, _):
        remote = cal.calibrate(base, "pid", **kw, work=Work(scheduler=address))
    assert remote.history.tolist() == local.history.tolist()
    assert remote.best.figures == local.best.figures
