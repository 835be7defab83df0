"""A results folder from a stranger makes no reader open a file outside it.

``metadata.json`` names its time series (``timeseries.file``); a folder may also hold
symlinks. Absolute names, ``..`` and links that lead out are refused with the file
and field, exit status 2; a truncated or foreign time series is bad input too (2),
not a bug (3).
"""

from __future__ import annotations

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from slungload.cli import main
from slungload.errors import ConfigError
from slungload.results_folder import inside, read_results
from slungload.sim.scenario import load_scenario, scenario_to_toml


def _series(path, n=5):
    t = np.arange(n) * 0.01
    pq.write_table(pa.table({"t": t, "x": np.sin(t)}), path)


def _folder(root, series_name="timeseries.parquet"):
    folder = root / "results"
    folder.mkdir()
    (folder / "scenario.toml").write_text(scenario_to_toml(load_scenario("paper")))
    (folder / "metadata.json").write_text(json.dumps({"timeseries": {"file": series_name}}))
    return folder


def _outside(root):
    secret = root / "secret"
    secret.mkdir()
    _series(secret / "outside.parquet")
    return secret / "outside.parquet"


def test_a_folder_of_its_own_files_reads(tmp_path):
    folder = _folder(tmp_path)
    _series(folder / "timeseries.parquet")
    run = read_results(folder).runs[""]
    assert run.labels == ("x",) and run.t.tolist() == (np.arange(5) * 0.01).tolist()


@pytest.mark.parametrize("name", ["../secret/outside.parquet", "/etc/passwd", "a/../../x"])
def test_timeseries_named_outside_the_folder_is_refused(tmp_path, capsys, name):
    _outside(tmp_path)
    folder = _folder(tmp_path, name)
    meta = folder / "metadata.json"
    with pytest.raises(ConfigError) as exc:
        read_results(folder)
    assert str(exc.value).startswith(f"{meta}: field 'timeseries.file': {name!r} is not a file")
    assert main(["report", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "field 'timeseries.file'" in err and "Traceback" not in err
    assert not (folder / "report.html").exists()


def test_a_symlink_out_of_the_folder_is_refused(tmp_path, capsys):
    outside = _outside(tmp_path)
    folder = _folder(tmp_path)
    (folder / "timeseries.parquet").symlink_to(outside)
    with pytest.raises(ConfigError, match=r"leads outside the results folder .*; not read"):
        read_results(folder)
    assert main(["report", str(folder)]) == 2
    assert "leads outside the results folder" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["scenario.toml", "metadata.json", "metrics.csv"])
def test_other_files_linked_out_are_refused(tmp_path, name):
    outside = tmp_path / "elsewhere"
    outside.write_text("")
    folder = _folder(tmp_path)
    _series(folder / "timeseries.parquet")
    (folder / name).unlink(missing_ok=True)
    (folder / name).symlink_to(outside)
    with pytest.raises(ConfigError, match=rf"{name}: leads outside the results folder"):
        read_results(folder)


def test_a_symlink_inside_the_folder_is_followed(tmp_path):
    folder = _folder(tmp_path, "link.parquet")
    _series(folder / "timeseries.parquet")
    (folder / "link.parquet").symlink_to(folder / "timeseries.parquet")
    assert inside(folder, "link.parquet") == folder / "link.parquet"
    assert read_results(folder).runs[""].t.size == 5


def test_a_truncated_time_series_is_bad_input_naming_the_file(tmp_path, capsys):
    folder = _folder(tmp_path)
    _series(folder / "timeseries.parquet")
    data = (folder / "timeseries.parquet").read_bytes()
    (folder / "timeseries.parquet").write_bytes(data[: len(data) // 2])
    assert main(["report", str(folder)]) == 2
    err = capsys.readouterr().err
    assert f"{folder / 'timeseries.parquet'}: not a readable time series" in err


def test_an_object_array_npz_is_bad_input_naming_the_file(tmp_path, capsys):
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / "scenario.toml").write_text(scenario_to_toml(load_scenario("paper")))
    (folder / "metadata.json").write_text("{}")
    labels = np.array([{"evil": 1}], dtype=object)  # unpickled only with allow_pickle=True
    np.savez(folder / "timeseries.npz", t=np.zeros(1), data=np.zeros((1, 1)), labels=labels)
    assert main(["report", str(folder)]) == 2
    err = capsys.readouterr().err
    assert f"{folder / 'timeseries.npz'}: not a readable time series" in err
    assert "allow_pickle" in err


@pytest.mark.parametrize("tuner", ["../elsewhere.fis", "/etc/elsewhere.fis"])
def test_a_saved_scenario_whose_tuner_is_outside_is_refused_before_it_is_read(tmp_path, tuner):
    folder = _folder(tmp_path)
    _series(folder / "timeseries.parquet")
    text = (folder / "scenario.toml").read_text()
    (folder / "scenario.toml").write_text(text.replace('tuner = "paper"', f'tuner = "{tuner}"'))
    with pytest.raises(ConfigError) as exc:
        read_results(folder)
    assert str(exc.value).startswith(
        f"{folder / 'scenario.toml'}: field 'controller.tuner': {tuner!r} is not a file of the "
        "results folder"
    )
