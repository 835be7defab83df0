"""A results folder carries what its scenario reads: copies with their SHA-256, checked on rerun.

The reference is the first run itself: after the original ``.fis`` is edited (and
the edit is shown to change the flight), the folder's ``scenario.toml`` still
reruns that first run bit for bit from its copy; a tampered or missing copy is
refused, naming the file.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
import warnings
from importlib import resources
from pathlib import Path

import pytest

from slungload.cli import main
from slungload.errors import ConfigError
from slungload.experiment import load_timeseries, simulate
from slungload.fuzzy import paper_tuner
from slungload.fuzzy.fis import write_fis
from slungload.sim.scenario import load_scenario, scenario_from_dict
from slungload.sim.scenario.inputs import InputChangedWarning

PAPER_TOML = resources.files("slungload").joinpath("data", "paper.toml").read_text("utf-8")


def _project(tmp_path: Path) -> Path:
    """``project/short.toml``: the paper's flight for 1 s, fuzzy PID with ``my.fis``."""
    src = tmp_path / "project"
    src.mkdir()
    write_fis(paper_tuner(), src / "my.fis")
    text = PAPER_TOML.replace("duration = 60.0", "duration = 1.0")
    text = text.replace('tuner = "paper"', 'tuner = "my.fis"')
    assert 'tuner = "my.fis"' in text and "duration = 1.0" in text
    (src / "short.toml").write_text(text, encoding="utf-8")
    return src


def _series(folder: Path) -> bytes:
    t, data, _ = load_timeseries(folder)
    return t.tobytes() + data.tobytes()


@pytest.mark.slow
def test_the_folder_reruns_from_its_copy_after_the_original_is_edited(tmp_path, capsys):
    src = _project(tmp_path)
    first, second, edited = (tmp_path / n for n in ("first", "second", "edited"))
    run = ["run", "--controller", "fuzzy-pid", "--full-rate"]
    assert main([*run, str(src / "short.toml"), "--out", str(first)]) == 0
    original = (src / "my.fis").read_bytes()
    assert (first / "inputs" / "my.fis").read_bytes() == original
    saved = tomllib.loads((first / "scenario.toml").read_text())
    assert saved["controller"]["tuner"] == "inputs/my.fis"
    meta = json.loads((first / "metadata.json").read_text())
    rec = meta["inputs"]["controller.tuner"]
    assert rec["file"] == "inputs/my.fis"
    assert rec["sha256"] == hashlib.sha256(original).hexdigest()
    assert rec["copied from"] == str((src / "my.fis").absolute())
    manifest = json.loads((first / "inputs" / "manifest.json").read_text())
    assert manifest["files"]["my.fis"] == {k: rec[k] for k in ("sha256", "copied from")}

    # edit the original: the product t-norm instead of min changes the fuzzy gains
    text = original.decode().replace("AndMethod='min'", "AndMethod='prod'")
    assert text != original.decode()
    (src / "my.fis").write_text(text)
    assert main([*run, str(src / "short.toml"), "--out", str(edited)]) == 0
    assert _series(edited) != _series(first)  # the edit matters to the flight

    assert main(["run", "--full-rate", str(first / "scenario.toml"), "--out", str(second)]) == 0
    capsys.readouterr()
    assert _series(second) == _series(first)
    # the rerun's folder carries the same copy
    assert (second / "inputs" / "my.fis").read_bytes() == original


def test_a_tampered_or_missing_copy_is_refused_naming_the_file(tmp_path, capsys):
    src = _project(tmp_path)
    first = tmp_path / "first"
    argv = ["run", "--controller", "fuzzy-pid", "--no-timeseries"]
    assert main([*argv, str(src / "short.toml"), "--out", str(first)]) == 0
    copy = first / "inputs" / "my.fis"
    copy.write_text(copy.read_text().replace("AndMethod='min'", "AndMethod='prod'"))
    capsys.readouterr()
    assert main(["run", str(first / "scenario.toml"), "--out", str(tmp_path / "again")]) == 2
    err = capsys.readouterr().err
    assert str(copy) in err and "changed since it was saved" in err
    assert "inputs/manifest.json" in err and "Traceback" not in err
    assert not (tmp_path / "again").exists()
    copy.unlink()
    assert main(["run", str(first / "scenario.toml"), "--out", str(tmp_path / "again")]) == 2
    err = capsys.readouterr().err
    assert str(copy) in err and "missing" in err


def test_a_compare_folder_holds_one_copy_for_all_its_runs(tmp_path, capsys):
    src = _project(tmp_path)
    out = tmp_path / "c"
    assert main(["compare", str(src / "short.toml"), "--out", str(out), "--no-ablation",
                 "--no-timeseries", "--no-report"]) in (0, 1)  # fmt: skip
    capsys.readouterr()
    assert sorted(p.name for p in (out / "inputs").iterdir()) == ["manifest.json", "my.fis"]
    for tag in ("pid", "fuzzy_pid"):
        saved = tomllib.loads((out / f"scenario_{tag}.toml").read_text())
        assert saved["controller"]["tuner"] == "inputs/my.fis"
        meta = json.loads((out / f"metadata_{tag}.json").read_text())
        assert meta["inputs"]["controller.tuner"]["file"] == "inputs/my.fis"


def test_a_user_controller_is_recorded_by_module_and_version_and_a_change_warns(
    tmp_path, monkeypatch
):
    monkeypatch.setenv("SLUNGLOAD_ALLOW_PYTHON_CONTROLLERS", "*")  # the file names a class
    d = scenario_from_dict(tomllib.loads(PAPER_TOML.replace("duration = 60.0", "duration = 0.2")))
    data = d.to_dict()
    user = "tests.integration.test_any_controller:FromScenario"
    data["controller"] = {"kind": "python", "class": user, "options": {"inner_period": 0.005}}
    r = simulate(scenario_from_dict(data))
    r.save(tmp_path / "run", timeseries=False)
    meta = json.loads((tmp_path / "run" / "metadata.json").read_text())
    rec = meta["inputs"]["controller.class"]
    source = Path(__file__).with_name("test_any_controller.py")
    assert rec["module"] == "tests.integration.test_any_controller"
    assert rec["sha256"] == hashlib.sha256(source.read_bytes()).hexdigest()
    assert "version" in rec and "distribution" in rec
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # unchanged: silent
        load_scenario(tmp_path / "run" / "scenario.toml")
    rec["sha256"] = "0" * 64
    (tmp_path / "run" / "metadata.json").write_text(json.dumps(meta))
    with pytest.warns(InputChangedWarning, match="test_any_controller:FromScenario"):
        load_scenario(tmp_path / "run" / "scenario.toml")


def test_a_tuner_file_edited_while_the_process_runs_is_read_again(tmp_path):
    from slungload.fuzzy import load_tuner

    path = tmp_path / "t.fis"
    write_fis(paper_tuner(), path)
    assert load_tuner(path).and_method == "min"
    path.write_text(path.read_text().replace("AndMethod='min'", "AndMethod='prod'"))
    assert load_tuner(path).and_method == "prod"


def test_a_tune_folder_carries_its_tuner_and_its_scenario_reads_the_copy(tmp_path, capsys):
    src = _project(tmp_path)
    out = tmp_path / "tuned"
    argv = ["tune", str(src / "short.toml"), "--controller", "fuzzy-pid", "--budget", "10",
            "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    saved = tomllib.loads((out / "tuned_fuzzy_pid.toml").read_text())
    assert saved["controller"]["tuner"] == "inputs/my.fis"
    assert (out / "inputs" / "my.fis").read_bytes() == (src / "my.fis").read_bytes()
    (src / "my.fis").unlink()  # the folder does not need the original
    tuned = load_scenario(out / "tuned_fuzzy_pid.toml")
    assert Path(tuned.tuner_path()) == (out / "inputs" / "my.fis").resolve()
    (out / "inputs" / "my.fis").write_text("changed")
    capsys.readouterr()
    with pytest.raises(ConfigError, match=r"inputs/my.fis: changed since it was saved"):
        load_scenario(out / "tuned_fuzzy_pid.toml")
