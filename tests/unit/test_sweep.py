"""Sweeps: spec validation, grid and random runs, failures, parallel == serial, Parquet, Ctrl-C.

Rows are compared exactly (``==``, NaN equal to NaN): every run is a pure function of
the spec and its index, so any difference between backends is a bug, not round-off.
"""

import json
import math
import os
from types import SimpleNamespace

import numpy as np
import pyarrow.parquet as pq
import pytest

from slungload import cluster
from slungload.cli import main
from slungload.errors import ConfigError, OutputError, SlungloadError
from slungload.experiment import flat_metrics, load_timeseries, simulate
from slungload.studies.sweep import (
    NOT_REPRODUCIBLE,
    SweepInterrupted,
    SweepPlan,
    load_spec,
    metric_names,
    read_results,
    run_sweep,
    spec_from_dict,
    sweep_metadata,
)
from slungload.studies.work import Work

# Short PID runs: the metrics need at least their 10 s window.
SHORT = {"duration": 10.5}


def _spec(**kw):
    data = {"base": "paper", "overrides": dict(SHORT), **kw}
    return spec_from_dict(data, "test.toml")


def _rows(path):
    return [
        {k: v for k, v in r.items() if k not in NOT_REPRODUCIBLE}
        for r in read_results(path).to_pylist()
    ]


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def assert_rows_equal(rows_a, rows_b):
    assert len(rows_a) == len(rows_b)
    for ra, rb in zip(rows_a, rows_b, strict=True):
        assert ra.keys() == rb.keys()
        diff = [k for k in ra if not _same(ra[k], rb[k])]
        assert not diff, (ra["run"], {k: (ra[k], rb[k]) for k in diff})


# --- spec validation ------------------------------------------------------------------

LOAD = "plant.load_mass"  # a swept field of the examples below

BAD_SPECS = [
    ({"mode": "random"}, "needs samples"),
    ({"samples": 3}, "samples goes with mode = \"random\""),
    ({"mode": "sobol"}, "field 'mode'"),
    ({"parameter": [{"field": LOAD, "values": [1.0], "low": 0.1, "high": 1}]}, "not both"),
    ({"mode": "random", "samples": 2, "parameter": [{"field": LOAD, "low": 2, "high": 1}]},
     "must not exceed"),
    ({"mode": "random", "samples": 2,
      "parameter": [{"field": LOAD, "low": 0, "high": 1, "distribution": "loguniform"}]},
     "loguniform needs low > 0"),
    ({"parameter": [{"field": LOAD, "values": [0.1]}, {"field": LOAD, "values": [1]}]},
     "swept twice"),
    ({"parameter": [{"field": LOAD, "values": [0.1, "heavy"]}]}, "share one type"),
    ({"parameter": [{"field": LOAD, "low": 0.1, "high": 1.0}]}, "grid mode needs values"),
    ({"parameter": [{"field": LOAD, "value": [0.1]}]}, "unknown key"),
    ({"parameter": [{"field": "plant..m", "values": [0.1]}]}, "dotted path"),
    ({"parameter": [{"field": "status", "values": [0.1]}]}, "not a scenario field"),
    ({"colour": "red"}, "unknown key"),
    ({"mode": "random", "samples": True}, "field 'samples'"),  # not taken as 1
    ({"mode": "random", "samples": 2, "parameter": [{"field": LOAD, "low": 1, "high": 1}]},
     "a range needs low < high"),
]  # fmt: skip


@pytest.mark.parametrize(("data", "message"), BAD_SPECS)
def test_bad_spec_is_rejected_naming_file_and_field(data, message):
    with pytest.raises(ConfigError, match=r"^test\.toml: ") as exc:
        spec_from_dict(data, "test.toml")
    assert message in str(exc.value)


def test_spec_error_names_the_parameter_field():
    with pytest.raises(ConfigError) as exc:
        spec_from_dict(
            {"parameter": [{"field": "plant.load_mass", "values": [1.0], "low": 1}]}, "s.toml"
        )
    assert "parameter[0] (plant.load_mass)" in str(exc.value)


BAD_FIELDS = [
    ({"field": "plant.mass", "values": [0.1]}, "plant.mass", "unknown key"),
    ({"field": LOAD, "values": [0.2, -1.0]}, "plant.load_mass = -1.0", "greater than 0"),
    ({"field": "disturbance.wind_force_uav.3", "values": [1.0]}, "out of range", "length 3"),
    ({"field": "plant.load_mass.0", "values": [1.0]}, "not a vector", "plant.load_mass"),
    ({"field": "trajectory.kind", "values": ["spiral"]}, "trajectory", "allowed"),
]  # fmt: skip


@pytest.mark.parametrize(("param", "where", "message"), BAD_FIELDS)
def test_bad_scenario_field_is_found_before_the_sweep(param, where, message):
    spec = _spec(parameter=[param])
    with pytest.raises(ConfigError) as exc:
        SweepPlan.from_spec(spec)
    text = str(exc.value)
    assert text.startswith("test.toml: "), text
    assert where in text and message in text, text


def test_bad_overrides_and_base_name_the_spec(tmp_path):
    with pytest.raises(ConfigError, match=r"test.toml: base scenario .*plant.load_mass"):
        SweepPlan.from_spec(_spec(overrides={"plant": {"load_mass": -1}}))
    with pytest.raises(ConfigError, match="no such scenario file"):
        SweepPlan.from_spec(spec_from_dict({"base": "nope.toml"}, "s.toml", str(tmp_path)))


def test_controller_kind_in_overrides_keeps_the_gains():
    plan = SweepPlan.from_spec(_spec(overrides={**SHORT, "controller": {"kind": "fuzzy-pid"}}))
    sc = plan.scenario(0)
    assert sc.controller.channel_kind("x") == "fuzzy-pid" and sc.controller.x.kp == 2.5
    with pytest.raises(ConfigError, match="disagree"):
        SweepPlan.from_spec(
            _spec(controller="pid", overrides={"controller": {"kind": "fuzzy-pid"}})
        )


def test_load_spec_reads_toml_and_resolves_base_next_to_it(tmp_path):
    (tmp_path / "scen.toml").write_text("duration = 10.5\n[plant]\nload_mass = 0.3\n")
    (tmp_path / "s.toml").write_text(
        'base = "scen.toml"\n[[parameter]]\nfield = "plant.cable_length"\nvalues = [0.3, 0.6]\n'
    )
    plan = SweepPlan.from_spec(load_spec(tmp_path / "s.toml"))
    sc = plan.scenario(1)
    assert (sc.plant.load_mass, sc.plant.cable_length, sc.duration) == (0.3, 0.6, 10.5)
    (tmp_path / "bad.toml").write_text("mode = \n")
    with pytest.raises(ConfigError, match=r"bad\.toml: malformed TOML"):
        load_spec(tmp_path / "bad.toml")
    with pytest.raises(ConfigError, match="no such sweep spec"):
        load_spec(tmp_path / "missing.toml")


# --- expansion and determinism ----------------------------------------------------------


def test_grid_runs_every_combination_last_parameter_fastest():
    spec = _spec(
        parameter=[
            {"field": "plant.load_mass", "values": [0.1, 0.2]},
            {"field": "controller.x.kp", "low": 1.0, "high": 3.0, "num": 3},
        ]
    )
    plan = SweepPlan.from_spec(spec)
    assert plan.n_runs == 6
    got = [tuple(plan.values(i)[0].values()) for i in range(6)]
    assert got == [(m, kp) for m in (0.1, 0.2) for kp in (1.0, 2.0, 3.0)]
    sc = plan.scenario(5)
    assert sc.plant.load_mass == 0.2 and sc.controller.x.kp == 3.0
    assert sc.controller.y.kp == 2.5  # untouched fields keep the base's values


def test_fields_set_degrees_vector_components_seed_and_kind():
    spec = _spec(
        controller="fuzzy-pid",
        seeds="base",
        parameter=[
            {"field": "initial.alpha_deg", "values": [10.0]},
            {"field": "disturbance.wind_force_uav.1", "values": [0.5]},
            {"field": "disturbance.wind_force_load", "values": [[0.1, 0.2, 0.3]]},
            {"field": "trajectory.kind", "values": ["hover"]},
            {"field": "controller.swing_enabled", "values": [False]},
        ],
    )
    plan = SweepPlan.from_spec(spec)
    sc = plan.scenario(0)
    assert sc.initial.alpha == pytest.approx(math.radians(10.0), rel=1e-15)
    assert sc.disturbance.wind_force_uav == (0.0, 0.5, 0.0)
    assert sc.disturbance.wind_force_load == (0.1, 0.2, 0.3)
    assert sc.trajectory.kind == "hover" and not sc.controller.swing_enabled
    assert sc.controller.kind == "fuzzy-pid" and sc.seed == 0  # base seed kept


def test_random_sample_is_deterministic_and_does_not_depend_on_the_sample_size():
    params = [
        {"field": "plant.load_mass", "low": 0.1, "high": 0.5},
        {"field": "plant.cable_length", "low": 0.2, "high": 2.0, "distribution": "loguniform"},
        {"field": "disturbance.wind_force_uav.0", "values": [0.0, 1.0, 2.0]},
    ]
    small = SweepPlan.from_spec(_spec(mode="random", samples=5, seed=7, parameter=params))
    large = SweepPlan.from_spec(_spec(mode="random", samples=50, seed=7, parameter=params))
    other = SweepPlan.from_spec(_spec(mode="random", samples=5, seed=8, parameter=params))
    assert [small.values(i) for i in range(5)] == [large.values(i) for i in range(5)]
    assert [small.values(i) for i in range(5)] != [other.values(i) for i in range(5)]
    vals = [large.values(i) for i in range(50)]
    m = [v["plant.load_mass"] for v, _ in vals]
    ell = [v["plant.cable_length"] for v, _ in vals]
    assert all(0.1 <= x <= 0.5 for x in m) and all(0.2 <= x <= 2.0 for x in ell)
    assert {v["disturbance.wind_force_uav.0"] for v, _ in vals} == {0.0, 1.0, 2.0}
    seeds = [s for _, s in vals]
    assert len(set(seeds)) == 50  # every run meets its own gusts and noise


def test_seed_as_parameter_draws_whole_numbers():
    plan = SweepPlan.from_spec(
        _spec(mode="random", samples=20, parameter=[{"field": "seed", "low": 0, "high": 3}])
    )
    seeds = [plan.values(i)[1] for i in range(20)]
    assert set(seeds) <= {0, 1, 2, 3} and all(isinstance(s, int) for s in seeds)
    assert plan.values(3)[0]["seed"] == plan.values(3)[1] == plan.scenario(3).seed
    with pytest.raises(ConfigError, match="needs a whole number between"):
        SweepPlan.from_spec(
            _spec(mode="random", samples=2, parameter=[{"field": "seed", "low": 0.2, "high": 0.8}])
        )


def test_integer_field_on_a_grid_from_low_high_num_takes_whole_numbers(tmp_path):
    spec = _spec(parameter=[{"field": "seed", "low": 0, "high": 5, "num": 3}])
    plan = SweepPlan.from_spec(spec)
    assert [plan.values(i)[1] for i in range(3)] == [0, 2, 5]  # round(2.5) == 2
    run_sweep(spec, tmp_path / "s.parquet", work=Work(workers=1, runner=fake_runner))
    assert [r["seed"] for r in _rows(tmp_path / "s.parquet")] == [0, 2, 5]


# --- running: fake runners ------------------------------------------------------------


def fake_runner(scenario):
    """A run in microseconds: one metric that is a function of the plant, no simulation."""
    if scenario.plant.load_mass > 0.45:
        raise SlungloadError(f"too heavy: m = {scenario.plant.load_mass}")
    status = "diverged" if scenario.plant.load_mass > 0.35 else "completed"
    return SimpleNamespace(
        status=status,
        reason="went away" if status == "diverged" else "",
        t=np.array([0.0, scenario.duration]),
        metrics={
            "position": {"x": {"rmse": scenario.plant.load_mass * scenario.plant.cable_length}}
        },
    )


class InterruptAfter:
    """A runner that is "Ctrl-C'd" while running its (k+1)-th run."""

    def __init__(self, k):
        self.k, self.calls = k, 0

    def __call__(self, scenario):
        self.calls += 1
        if self.calls > self.k:
            raise KeyboardInterrupt
        return fake_runner(scenario)


def _fake_spec(samples=20):
    return _spec(
        mode="random",
        samples=samples,
        parameter=[{"field": "plant.load_mass", "low": 0.1, "high": 0.5}],
    )


def test_work_progress_gets_a_line_per_chunk_and_a_journal_is_refused(tmp_path):
    lines = []
    work = Work(workers=1, runner=fake_runner, progress=lines.append)
    summary = run_sweep(_fake_spec(), tmp_path / "s.parquet", work=work, chunk_size=8)
    # 20 runs in chunks of 8, 8 and 4: one line after each chunk is written
    assert summary.written == 20 and len(lines) == 3
    assert lines[0].startswith("8/20 runs written") and lines[-1].startswith("20/20 runs written")
    out = tmp_path / "j.parquet"
    with pytest.raises(ConfigError, match="keeps its finished runs in its Parquet file"):
        run_sweep(_fake_spec(), out, work=work.but(journal=object()))
    assert not out.exists()


def test_failing_runs_are_recorded_and_the_sweep_goes_on(tmp_path):
    out = tmp_path / "s.parquet"
    summary = run_sweep(_fake_spec(), out, work=Work(workers=1, runner=fake_runner))
    rows = _rows(out)
    assert summary.written == len(rows) == 20 and summary.state == "complete"
    by_status = {r["status"] for r in rows}
    assert by_status == {"completed", "diverged", "error"}
    for r in rows:
        if r["plant.load_mass"] > 0.45:
            assert r["status"] == "error" and r["reason"].startswith("too heavy")
            assert r["position.x.rmse"] is None
        elif r["plant.load_mass"] > 0.35:
            assert r["status"] == "diverged" and r["reason"] == "went away"
        else:
            assert r["status"] == "completed" and r["position.x.rmse"] == r["plant.load_mass"] * 0.3
    assert summary.failed == sum(r["status"] != "completed" for r in rows)


def buggy_runner(scenario):
    if scenario.plant.load_mass > 0.4:
        raise ZeroDivisionError("a bug only heavy loads meet")
    return fake_runner(scenario)


def test_a_bug_in_one_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    run_sweep(_fake_spec(), tmp_path / "s.parquet", work=Work(workers=1, runner=buggy_runner))
    rows = _rows(tmp_path / "s.parquet")
    assert len(rows) == 20
    heavy = [r for r in rows if r["plant.load_mass"] > 0.4]
    assert heavy and all(r["status"] == "error" for r in heavy)
    assert all(r["reason"].startswith("internal error") for r in heavy)
    assert all("ZeroDivisionError: a bug only heavy loads meet" in r["reason"] for r in heavy)


def test_invalid_combination_is_a_failed_run_not_a_crash(tmp_path):
    # each value is valid alone; beta = 80 deg with beta_max = 70 deg is not
    spec = _spec(
        parameter=[
            {"field": "initial.beta_deg", "values": [0.0, 80.0]},
            {"field": "simulation.beta_max_deg", "values": [70.0]},
        ]
    )
    run_sweep(spec, tmp_path / "s.parquet", work=Work(workers=1, runner=fake_runner))
    rows = _rows(tmp_path / "s.parquet")
    assert [r["status"] for r in rows] == ["completed", "error"]
    assert "beta_max" in rows[1]["reason"]


def test_ctrl_c_keeps_a_valid_file_of_the_finished_runs(tmp_path):
    out = tmp_path / "s.parquet"
    with pytest.raises(SweepInterrupted) as exc:
        run_sweep(_fake_spec(), out, work=Work(workers=1, runner=InterruptAfter(7)))
    assert isinstance(exc.value, KeyboardInterrupt)
    assert exc.value.summary.written == 7 and exc.value.summary.state == "interrupted"
    rows = _rows(out)  # a valid Parquet file with exactly the finished runs
    assert [r["run"] for r in rows] == list(range(7))
    run_sweep(_fake_spec(), tmp_path / "ref.parquet", work=Work(workers=1, runner=fake_runner))
    assert_rows_equal(rows, _rows(tmp_path / "ref.parquet")[:7])
    assert sweep_metadata(out)["slungload.sweep.state"] == "interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.parquet", "s.parquet"]  # no temp


def test_resume_runs_only_the_missing_runs_and_equals_an_uninterrupted_sweep(tmp_path):
    out = tmp_path / "s.parquet"
    with pytest.raises(SweepInterrupted):
        run_sweep(_fake_spec(), out, work=Work(workers=1, runner=InterruptAfter(7)))
    counting = InterruptAfter(10**6)
    summary = run_sweep(_fake_spec(), out, resume=True, work=Work(workers=1, runner=counting))
    assert (summary.kept, summary.written, summary.state) == (7, 20, "complete")
    assert counting.calls == 13  # the 7 finished runs were not run again
    run_sweep(_fake_spec(), tmp_path / "ref.parquet", work=Work(workers=1, runner=fake_runner))
    assert_rows_equal(_rows(out), _rows(tmp_path / "ref.parquet"))
    assert sweep_metadata(out)["slungload.sweep.state"] == "complete"


def test_resume_refuses_a_file_of_another_sweep(tmp_path):
    out = tmp_path / "s.parquet"
    run_sweep(_fake_spec(), out, work=Work(workers=1, runner=fake_runner))
    with pytest.raises(ConfigError, match=r"different sweep spec .*samples"):
        run_sweep(_fake_spec(21), out, resume=True, work=Work(workers=1, runner=fake_runner))
    other_base = _spec(
        mode="random", samples=20, overrides={"duration": 11.0},
        parameter=[{"field": "plant.load_mass", "low": 0.1, "high": 0.5}],
    )  # fmt: skip
    with pytest.raises(ConfigError, match=r"differs in: .*overrides"):
        run_sweep(other_base, out, resume=True, work=Work(workers=1, runner=fake_runner))
    with pytest.raises(ConfigError, match="not both"):
        run_sweep(_fake_spec(), out, resume=True, overwrite=True, work=Work(workers=1))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.parquet"]  # no temp files left


def test_ctrl_c_from_the_cli_exits_130_and_says_what_was_kept(tmp_path, monkeypatch, capsys):
    import slungload.studies.sweep as sweep_mod

    real = sweep_mod.run_sweep
    monkeypatch.setattr(
        sweep_mod,
        "run_sweep",
        lambda spec, out, **kw: real(spec, out, work=Work(workers=1, runner=InterruptAfter(3))),
    )
    spec = tmp_path / "s.toml"
    spec.write_text('mode = "random"\nsamples = 9\n[[parameter]]\nfield = "plant.load_mass"\n'
                    "low = 0.1\nhigh = 0.3\n")  # fmt: skip
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o.parquet"), "--quiet"]) == 130
    assert "3 of 9 runs kept" in capsys.readouterr().err
    assert pq.read_table(tmp_path / "o.parquet").num_rows == 3


def test_existing_output_is_not_replaced_without_overwrite(tmp_path):
    out = tmp_path / "s.parquet"
    out.write_bytes(b"keep me")
    with pytest.raises(OutputError, match=r"pass overwrite=True to replace it \(or resume=True"):
        run_sweep(_fake_spec(3), out, work=Work(workers=1, runner=fake_runner))
    assert out.read_bytes() == b"keep me"
    run_sweep(_fake_spec(3), out, overwrite=True, work=Work(workers=1, runner=fake_runner))
    assert pq.read_table(out).num_rows == 3
    umask = os.umask(0o022)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600


# --- running: real simulations --------------------------------------------------------


def _real_spec(samples=8, **kw):
    return _spec(
        mode="random",
        samples=samples,
        seed=11,
        overrides={
            **SHORT,
            "disturbance": {"gust_std_uav": 0.3},
            "sensors": {"noise_position": 0.01},
        },
        parameter=[
            {"field": "plant.load_mass", "low": 0.1, "high": 0.5},
            {"field": "plant.cable_length", "low": 0.2, "high": 1.0},
            {"field": "disturbance.wind_force_uav.0", "low": 0.0, "high": 2.0},
        ],
        **kw,
    )


def test_parallel_equals_serial_run_for_run(tmp_path):
    spec = _real_spec()
    run_sweep(spec, tmp_path / "serial.parquet", work=Work(workers=1))
    run_sweep(spec, tmp_path / "parallel.parquet", chunk_size=3, work=Work(workers=2))
    serial, parallel = _rows(tmp_path / "serial.parquet"), _rows(tmp_path / "parallel.parquet")
    assert [r["run"] for r in serial] == list(range(8))
    assert all(r["status"] == "completed" for r in serial)
    assert_rows_equal(serial, parallel)


def test_parquet_holds_the_parameters_status_and_metrics_of_each_run(tmp_path):
    spec = _real_spec(samples=3, record_traces=True)
    out = tmp_path / "s.parquet"
    summary = run_sweep(spec, out, work=Work(workers=1))
    table = pq.read_table(out)
    names = table.column_names
    assert names[:4] == [
        "run",
        "plant.load_mass",
        "plant.cable_length",
        "disturbance.wind_force_uav.0",
    ]
    assert names[4:8] == ["seed", "status", "reason", "t_end"]
    assert names[8:-1] == list(metric_names()) and names[-1] == "wall_time"
    assert str(table.schema.field("seed").type) == "int64"
    meta = sweep_metadata(out)
    assert meta["slungload.sweep.state"] == "complete" and meta["slungload.sweep.rows"] == "3"
    assert spec_from_dict(json.loads(meta["slungload.sweep.spec"])) == spec.model_copy(
        update={"source": "<dict>"}
    )
    # row 2 is exactly what simulate() gives for the plan's scenario of run 2
    plan = SweepPlan.from_spec(spec)
    result = simulate(plan.scenario(2))
    row = _rows(out)[2]
    assert row["seed"] == plan.scenario(2).seed and row["t_end"] == result.t[-1]
    for k, v in flat_metrics(result.metrics).items():
        assert _same(row[k], v), k
    # and its traces are in <out>.traces/, in the results' timeseries format
    t, data, labels = load_timeseries(summary.traces_dir / "run_000002.npz")
    np.testing.assert_array_equal(t, result.t)
    np.testing.assert_array_equal(data, result.data)
    assert labels == result.labels


def test_cli_sweep_writes_the_file_and_reports(tmp_path, capsys):
    spec = tmp_path / "grid.toml"
    spec.write_text(
        'base = "paper"\n[overrides]\nduration = 10.5\n'
        '[[parameter]]\nfield = "plant.load_mass"\nvalues = [0.1, 0.3]\n'
    )
    out = tmp_path / "r.parquet"
    assert main(["sweep", str(spec), "--dry-run"]) == 0
    assert "2 runs (grid) over plant.load_mass" in capsys.readouterr().out
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "2 runs in" in text and "2 completed" in text and str(out) in text
    assert [r["plant.load_mass"] for r in _rows(out)] == [0.1, 0.3]
    assert main(["sweep", str(spec), "--out", str(out), "--quiet"]) == 2  # exists
    assert "pass --overwrite to replace it (or --resume" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "missing.toml"), "--quiet"]) == 2


# --- map_chunks -------------------------------------------------------------------------


def _square(x):
    return x * x, os.getpid()


def test_map_chunks_keeps_the_order_of_the_items():
    items = list(range(23))
    serial = cluster.map_chunks(_square, items, workers=1)
    assert [v for v, _ in serial] == [x * x for x in items]
    parallel = cluster.map_chunks(_square, items, workers=2, chunk_size=4)
    assert [v for v, _ in parallel] == [x * x for x in items]
    assert {p for _, p in serial} == {os.getpid()} != {p for _, p in parallel}
    assert cluster.map_chunks(_square, [], workers=2) == []
    with pytest.raises(ConfigError, match="workers"):
        cluster.map_chunks(_square, items, workers=0)
