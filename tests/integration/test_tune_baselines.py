"""Tuning a baseline for real: the tuned file reproduces its recorded cost, compare --tuned.

Short runs (0.5 s) and the smallest budget (10) keep it cheap; the cost recorded by
the optimiser must be what ``simulate`` of the written ``tuned_NAME.toml`` gives,
bit for bit (the file is the whole scenario, nothing else is needed).
"""

from __future__ import annotations

import json

import pytest

import slungload
from slungload.cli import main
from slungload.studies import common, tuning
from slungload.studies.arena import arena_name
from slungload.studies.work import Work

SHORT = {"duration": 0.5}


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    paper = slungload.load_scenario("paper", overrides=SHORT)
    results = {
        name: tuning.tune(paper, name, 10, seed=1, work=Work(workers=1))
        for name in ("lqr", "zvd+pid")
    }
    folder = tmp_path_factory.mktemp("tuned") / "tuned"
    return results, tuning.write_tuning(results, folder)


def test_tuned_file_reproduces_its_cost_bit_for_bit(tuned):
    results, folder = tuned
    for name, res in results.items():
        assert res.cost <= res.start_cost
        scenario = slungload.load_scenario(folder / tuning.tuned_filename(name))
        assert arena_name(scenario) == name
        again = common.tracking_cost(slungload.simulate(scenario), res.swing_weight)
        assert again == res.cost, name


@pytest.mark.slow
def test_compare_tuned_flies_every_tuned_file_in_one_table(tuned, tmp_path, capsys):
    _, folder = tuned
    out = tmp_path / "cmp"
    rc = main(["compare", "--tuned", str(folder), "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 0
    assert "LQI" in text and "ZVD + PID" in text and "x ITAE (m s^2)" in text
    assert list(json.loads((out / "arena.json").read_text())["ours"]) == ["lqr", "zvd+pid"]
    # --controllers picks; a name without its tuned file is refused before any run
    rc = main(
        ["compare", "--tuned", str(folder), "--controllers", "lqr", "--out", str(tmp_path / "one")]
    )
    assert rc == 0 and set(json.loads((tmp_path / "one" / "arena.json").read_text())["ours"]) == {
        "lqr"
    }
    rc = main(
        ["compare", "--tuned", str(folder), "--controllers", "adrc", "--out", str(tmp_path / "no")]
    )
    err = capsys.readouterr().err
    assert rc == 2 and "tuned_adrc.toml: missing" in err and not (tmp_path / "no").exists()
