"""The transfer study (studies/transfer.py): plants swapped, claims checked, with fakes.

The real numbers (tuning and eight 60 s runs) are measured in docs/studies.md; here a
fake runner whose figures are known functions of the scenario and a fake tuner make
every row and claim computable by hand.
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from slungload.cli import main
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario
from slungload.studies.common import update_channels
from slungload.studies.transfer import FIGURES, claims, on_plant, run_transfer, write_transfer
from slungload.studies.work import Work

_T = np.linspace(0.0, 1.0, 11)


class _Result:
    """What the study reads of a Result; figures from the scenario (see _figure)."""

    def __init__(self, scenario):
        self.scenario = scenario
        self.ok = True
        self.status = SimpleNamespace(value="completed")
        self.t = _T
        self.events = np.array([[0.2, -1.0, 0.0, 0.0], [0.5, 1.0, 0.25, 1.0]])
        v = _figure(scenario)
        self.metrics = {
            "position": {a: {"rmse": v} for a in "xyz"},
            "swing": {a: {"peak": v, "rms": v / 2} for a in ("alpha", "beta")},
            "effort": {"U1": v},
        }

    def __getitem__(self, name):
        return np.zeros(_T.size)


def _figure(scenario) -> float:
    """fuzzy PID 1, PID 2; the realistic plant (air on) doubles; tuned (x kp > 2.5) halves."""
    v = 1.0 if scenario.controller.kind == "fuzzy-pid" else 2.0
    v *= 2.0 if scenario.air is not None else 1.0
    return v / 2.0 if scenario.controller.x.kp > 2.5 else v


def _runner(scenario):
    return _Result(scenario)


def _tune(src, kind, budget, seed, **kw):
    tuned = update_channels(src.with_controller(kind), {"x": {"kp": 5.0}})
    return SimpleNamespace(scenario=tuned, to_dict=lambda: {"budget": budget, "seed": seed})


def test_on_plant_takes_the_plant_and_keeps_the_controller():
    paper, real = load_scenario("paper"), load_scenario("realistic")
    for kind in ("pid", "fuzzy-pid"):
        moved = on_plant(paper.with_controller(kind), paper, real)
        expected = real.with_controller(kind).to_dict()
        got = moved.to_dict()
        for key in ("name", "description"):  # labels: the flown scenario keeps its own
            got.pop(key, None), expected.pop(key, None)
        assert got == expected
    tuned = update_channels(paper, {"x": {"kp": 5.0}})
    moved = on_plant(tuned, paper, real)
    assert moved.controller.x.kp == 5.0 and moved.air == real.air and moved.rotors == real.rotors
    assert on_plant(real, real, paper).air is None  # a table the target lacks is dropped
    with pytest.raises(ConfigError, match="another \\[controller\\]"):
        on_plant(paper, paper, update_channels(paper, {"x": {"kp": 1.0}}))


def test_claims_by_hand():
    rows = [
        {"controller": "a", "gains": "default", "plant": "P", "status": "completed"},
        {"controller": "b", "gains": "default", "plant": "P", "status": "completed"},
        {"controller": "a", "gains": "default", "plant": "R", "status": "completed"},
        {"controller": "b", "gains": "default", "plant": "R", "status": "completed"},
    ]
    for r, (cost, rmse) in zip(rows, [(1.0, 2.0), (2.0, 1.0), (3.0, 1.0), (4.0, 5.0)], strict=True):
        r.update({"cost (m s^2)": cost, "x RMSE (m)": rmse})
    out = {c["figure"]: c for c in claims(rows, "P", "R")}
    assert set(out) == {"cost (m s^2)", "x RMSE (m)"}  # the other figures are missing: NaN
    assert out["cost (m s^2)"]["claim"] == "a default beats b default"
    assert out["cost (m s^2)"]["survives"] == "yes" and out["cost (m s^2)"]["R"] == 0.75
    assert out["x RMSE (m)"]["claim"] == "b default beats a default"
    assert out["x RMSE (m)"]["survives"] == "no" and out["x RMSE (m)"]["P"] == 0.5
    rows[3]["status"] = "diverged"
    assert {c["survives"] for c in claims(rows, "P", "R")} == {"not flown"}
    rows[1]["status"] = "diverged"
    assert claims(rows, "P", "R") == []  # no claim the source plant cannot make


def test_run_transfer_with_fakes(tmp_path):
    study = run_transfer(
        ("pid", "fuzzy-pid"), tune_fn=_tune, budget=10, seed=3, work=Work(runner=_runner, workers=1)
    )
    assert len(study.rows) == 8
    by = {(r["controller"], r["gains"], r["plant"]): r for r in study.rows}
    for (kind, gains, plant), r in by.items():
        sc = study.scenarios[(kind, gains, plant)]
        assert sc.controller.kind == kind and (sc.air is not None) == (plant == "realistic")
        assert (sc.controller.x.kp == 5.0) == (gains == "tuned")
        v = _figure(sc)
        assert r["x RMSE (m)"] == v and r["alpha peak (deg)"] == pytest.approx(math.degrees(v))
        assert r["alpha RMS (deg)"] == pytest.approx(math.degrees(v / 2))
        assert (r["slack intervals"], r["snaps"], r["largest snap (N s)"]) == (1, 1, 0.25)
    # every claim holds on both plants (the fake plant doubles every figure)
    assert study.survival() == {"yes": len(study.claims), "no": 0, "not flown": 0}
    figures = [f for f in FIGURES if f != "cost (m s^2)"]  # cost: zero columns, a tie
    # fuzzy PID beats PID (default, tuned gains); tuned beats default (each kind)
    assert len(study.claims) == 4 * len(figures)
    assert study.settings["tuned gains"]["pid"] == "tuned here (budget 10, seed 3)"
    write_transfer(study, tmp_path / "t")
    doc = json.loads((tmp_path / "t" / "transfer.json").read_text())
    assert len(doc["rows"]) == 8 and doc["tuning"]["pid"] == {"budget": 10, "seed": 3}
    assert (tmp_path / "t" / "scenario_fuzzy_pid_tuned_realistic.toml").exists()
    again = load_scenario(tmp_path / "t" / "scenario_pid_tuned_realistic.toml")
    assert again.to_dict() | {"name": 0} == study.scenarios[
        ("pid", "tuned", "realistic")
    ].to_dict() | {"name": 0}


def test_cli_refuses_unknown_controllers(capsys):
    assert main(["transfer", "--controllers", "pid,nope"]) == 2
    err = capsys.readouterr().err
    assert "--controllers: unknown controller 'nope'; allowed: pid, fuzzy-pid" in err
    assert "Traceback" not in err


def test_cli_refuses_a_missing_tuned_file(tmp_path, capsys):
    assert main(["transfer", "--tuned", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path}/tuned_pid.toml: missing (write it with slungload tune --out)" in err
    assert not (tmp_path / "o").exists()
