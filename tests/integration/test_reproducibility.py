"""Results that can be trusted: reproducible bit for bit, deterministic, never half-written.

- ``slungload run FILE --out A`` then ``slungload run A/scenario.toml --out B``:
  the same time series, bit for bit (and the same metrics).
- The results folder holds the resolved scenario, package and dependency versions
  and the seed.
- Same seed, same run, with gusts and sensor noise on; in this process and in
  worker processes alike. A different seed gives a different run.
- An interrupted save leaves the old folder as it was and no temporary files;
  an existing folder is never replaced without ``--overwrite``.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import slungload.experiment as experiment
from slungload import __version__
from slungload._io import atomic_folder, write_text_atomic
from slungload.cli import main
from slungload.errors import OutputError
from slungload.experiment import load_timeseries, simulate
from slungload.fuzzy import paper_tuner, save_engine
from slungload.sim.scenario import load_scenario, scenario_from_dict

PAPER_TOML = resources.files("slungload").joinpath("data", "paper.toml").read_text("utf-8")
SHORT = 3.0  # s simulated: a few seconds of the paper's helix


def _short_scenario(folder: Path, extra: str = "", name: str = "short.toml") -> Path:
    text = PAPER_TOML.replace("duration = 60.0", f"duration = {SHORT}")
    assert text != PAPER_TOML
    p = folder / name
    p.write_text(text + extra, encoding="utf-8")
    return p


def _tree(folder: Path) -> dict[str, str]:
    """SHA-256 of every file under ``folder``, by relative path."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _leftovers(folder: Path) -> list[str]:
    """Temporary files or folders of the atomic writers left in ``folder``."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".") and
                  (p.name.endswith((".tmp", ".old")) or ".slungload-check." in p.name))  # fmt: skip


GUSTY = """
[disturbance]
wind_force_uav = [0.3, 0.0, 0.0]
gust_std_uav = 0.4
gust_std_load = 0.05
gust_tau = 0.5

[sensors]
noise_position = 0.01
noise_attitude = 0.002
noise_swing = 0.003
noise_velocity = 0.02
"""


def _with_gusts(text: str) -> str:
    # the paper scenario has a [disturbance] table: replace it by the gusty one
    head, _, tail = text.partition("\n[disturbance]")
    rest = tail.split("\n[", 1)
    return head + GUSTY + ("\n[" + rest[1] if len(rest) > 1 else "")


@pytest.mark.parametrize("controller", ["pid", "fuzzy-pid"])
def test_a_results_folder_reruns_bit_for_bit(tmp_path, capsys, controller):
    scenario = _short_scenario(tmp_path)
    first, second = tmp_path / "first", tmp_path / "second"
    args = ["--controller", controller]
    assert main(["run", str(scenario), "--out", str(first), *args]) == 0
    assert main(["run", str(first / "scenario.toml"), "--out", str(second)]) == 0
    capsys.readouterr()
    t1, d1, l1 = load_timeseries(first / "timeseries.parquet")
    t2, d2, l2 = load_timeseries(second / "timeseries.parquet")
    assert l1 == l2
    assert t1.tobytes() == t2.tobytes() and d1.tobytes() == d2.tobytes()
    assert t1[-1] == pytest.approx(SHORT)
    for name in ("scenario.toml", "metrics.json", "metrics.csv", "timeseries_10hz.csv"):
        assert (first / name).read_bytes() == (second / name).read_bytes(), name
    # the saved scenario is the resolved one: it loads to the very scenario that ran
    ran = load_scenario(scenario, controller=controller)
    saved = load_scenario(first / "scenario.toml")
    assert saved.model_copy(update={"base_dir": None}) == ran.model_copy(update={"base_dir": None})


def test_a_results_folder_holds_what_reproduces_it(tmp_path, capsys):
    scenario = _short_scenario(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    capsys.readouterr()
    names = {p.name for p in out.iterdir()}
    assert {"scenario.toml", "metadata.json", "metrics.json", "timeseries.parquet"} <= names
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["seed"] == 0
    assert meta["versions"]["slungload"] == __version__
    for dep in ("python", "numpy", "scipy", "numba", "pydantic"):
        assert meta["versions"][dep] not in ("", "not installed"), dep
    assert meta["status"] == "completed" and meta["reason"] == ""
    assert tomllib.loads((out / "scenario.toml").read_text())["seed"] == 0
    assert _leftovers(tmp_path) == []


def test_a_relative_tuner_file_still_resolves_from_the_results_folder(tmp_path, capsys):
    src = tmp_path / "project"
    src.mkdir()
    save_engine(paper_tuner(), src / "my_tuner.toml")
    scenario = (
        _short_scenario(src).read_text().replace('tuner = "paper"', 'tuner = "my_tuner.toml"')
    )
    (src / "short.toml").write_text(scenario)
    first, second = tmp_path / "results" / "a", tmp_path / "results" / "b"
    argv = ["run", str(src / "short.toml"), "--controller", "fuzzy-pid", "--out", str(first)]
    assert main(argv) == 0
    assert main(["run", str(first / "scenario.toml"), "--out", str(second)]) == 0
    capsys.readouterr()
    a, b = load_timeseries(first), load_timeseries(second)
    assert a[1].tobytes() == b[1].tobytes()


# ---------------------------------------------------------------- determinism
def _gusty(seed: int) -> dict:
    data = tomllib.loads(_with_gusts(PAPER_TOML.replace("duration = 60.0", f"duration = {SHORT}")))
    data["seed"] = seed
    return data


def _run_bytes(data: dict) -> bytes:
    """The recorded time series of one run, as bytes (top level: picklable for workers)."""
    r = simulate(scenario_from_dict(data, "gusty"))
    assert r.ok, r.reason
    return r.t.tobytes() + r.data.tobytes()


def test_same_seed_same_run_with_gusts_and_noise():
    s = scenario_from_dict(_gusty(7), "gusty")
    assert s.disturbance.gust_std_uav > 0 and s.sensors.noise_position > 0
    a, b = _run_bytes(_gusty(7)), _run_bytes(_gusty(7))
    assert a == b
    assert _run_bytes(_gusty(8)) != a


def test_same_seed_same_run_in_serial_and_in_parallel():
    from slungload.cluster import map_chunks

    items = [_gusty(seed) for seed in (1, 2, 1, 3)]
    serial = [_run_bytes(d) for d in items]
    parallel = map_chunks(_run_bytes, items, workers=2, chunk_size=1)
    assert parallel == serial
    assert serial[0] == serial[2] and serial[0] != serial[1]


def test_runs_in_threads_at_once_are_the_runs_in_turn():
    """The compiled loop runs without the GIL, so runs in threads overlap; each fuzzy
    cascade evaluates its tuner with working arrays of its own, so they cannot mix:
    fuzzy PID (exact and table) and PID, four runs at once, equal the runs in turn."""
    from concurrent.futures import ThreadPoolExecutor

    from slungload.sim.scenario import load_scenario

    def run(args):
        kind, inference = args
        s = load_scenario("paper", controller=kind, overrides={
            "duration": 3.0, "simulation": {"fuzzy_inference": inference}})  # fmt: skip
        return simulate(s).data

    jobs = [("fuzzy-pid", "exact"), ("fuzzy-pid", "exact"), ("fuzzy-pid", "table"),
            ("pid", "exact")]  # fmt: skip
    in_turn = [run(j) for j in jobs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        at_once = list(pool.map(run, jobs))
    for a, b in zip(in_turn, at_once, strict=True):
        assert np.array_equal(a, b)


def test_the_python_reference_engine_is_deterministic_too():
    data = _gusty(5)
    data["duration"] = 0.5
    data["simulation"] = {**data.get("simulation", {}), "engine": "python"}
    assert _run_bytes(data) == _run_bytes(data)


# ---------------------------------------------------------------- nothing half-written
@pytest.fixture(scope="module")
def short_result(tmp_path_factory):
    folder = tmp_path_factory.mktemp("short")
    data = tomllib.loads(_short_scenario(folder).read_text())
    data["duration"] = 0.5
    return simulate(scenario_from_dict(data, "short"))


def test_an_interrupted_save_leaves_the_old_folder(tmp_path, monkeypatch, short_result):
    out = tmp_path / "out"
    short_result.save(out)
    before = _tree(out)
    calls = {"n": 0}
    real = experiment.write_bytes_atomic

    def dies_midway(path, data):
        calls["n"] += 1
        real(path, data[: len(data) // 2])  # half a file, then the process "dies"
        raise KeyboardInterrupt

    monkeypatch.setattr(experiment, "write_bytes_atomic", dies_midway)
    with pytest.raises(KeyboardInterrupt):
        short_result.save(out, overwrite=True)
    assert calls["n"] == 1
    assert _tree(out) == before
    assert _leftovers(tmp_path) == []


def test_an_interrupted_save_of_a_new_folder_leaves_nothing(tmp_path, monkeypatch, short_result):
    def disk_full(path, text):
        raise OutputError(f"{path}: cannot write: No space left on device")

    monkeypatch.setattr(experiment, "write_text_atomic", disk_full)
    with pytest.raises(OutputError, match="No space left"):
        short_result.save(tmp_path / "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_an_interrupted_file_write_leaves_the_old_file(tmp_path, monkeypatch):
    p = tmp_path / "metrics.json"
    write_text_atomic(p, "old\n")

    def torn(fd):
        raise OSError(5, "Input/output error")

    import slungload._io as io_mod

    monkeypatch.setattr(io_mod.os, "fsync", torn)
    with pytest.raises(OutputError, match=r"metrics\.json: cannot write: Input/output error"):
        write_text_atomic(p, "new, but never complete\n")
    assert p.read_text() == "old\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["metrics.json"]


def test_ctrl_c_while_saving_from_the_command_line(tmp_path, monkeypatch, capsys):
    scenario = _short_scenario(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    before = _tree(out)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(experiment, "write_run_files", interrupted)
    assert main(["run", str(scenario), "--out", str(out), "--overwrite"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert _tree(out) == before
    assert _leftovers(tmp_path) == []


def test_an_existing_folder_needs_overwrite(tmp_path, capsys):
    scenario = _short_scenario(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    (out / "my_notes.txt").write_text("keep me")
    before = _tree(out)
    capsys.readouterr()
    assert main(["run", str(scenario), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "output folder exists; pass --overwrite" in err and "Traceback" not in err
    assert _tree(out) == before
    # with --overwrite the folder is replaced as a whole: the new run's files only
    assert main(["run", str(scenario), "--out", str(out), "--overwrite"]) == 0
    assert not (out / "my_notes.txt").exists()
    assert _leftovers(tmp_path) == []


def test_atomic_folder_keeps_the_old_results_when_the_body_fails(tmp_path):
    out = tmp_path / "out"
    with atomic_folder(out) as tmp:
        (tmp / "a.txt").write_text("first")
    with pytest.raises(RuntimeError), atomic_folder(out, overwrite=True) as tmp:
        (tmp / "a.txt").write_text("second")
        raise RuntimeError("the run crashed while saving")
    assert (out / "a.txt").read_text() == "first"
    assert _leftovers(tmp_path) == []
    assert np.array_equal(sorted(p.name for p in tmp_path.iterdir()), ["out"])
