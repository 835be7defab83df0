"""Saved results: format, rates, sizes, round trips; figures in the tables' units.

Every expectation is computed by hand from signals built here (no simulation):
a swing of known amplitude, a thrust of known excess over hover, random data
whose size cannot be compressed away.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from slungload import metrics as m
from slungload.errors import ConfigError, SlungloadError
from slungload.experiment import Result, compute_metrics, load_timeseries
from slungload.sim.scenario import load_scenario
from slungload.sim.simulator import SIGNAL_NAMES, ExitStatus, RunRecord
from tests import tolerances as tol

PERIOD = 1e-3  # s, the paper's controller.inner_period: one recorded sample per ms
AMPLITUDE = 0.05  # rad, alpha's swing amplitude
EXCESS = 1.0  # N, U1 above hover


def built_result(n: int = 2001, rng: np.random.Generator | None = None) -> Result:
    """A 2 s record: alpha = A sin(2 pi t), U1 = hover + 1 N, the rest zero (or random)."""
    scenario = load_scenario("paper", overrides={"duration": (n - 1) * PERIOD})
    t = np.arange(n) * PERIOD
    if rng is None:
        data = np.zeros((n, len(SIGNAL_NAMES)))
    else:
        data = rng.standard_normal((n, len(SIGNAL_NAMES)))
    col = SIGNAL_NAMES.index
    p = scenario.plant.params()
    data[:, col("alpha")] = AMPLITUDE * np.sin(2 * np.pi * t)
    data[:, col("U1")] = (p.M + p.m) * p.g + EXCESS
    data[:, col("U2")] = data[:, col("U3")] = data[:, col("U4")] = 0.0
    record = RunRecord(t=t, data=data, status=ExitStatus.COMPLETED)
    return Result(
        t=t,
        data=data,
        labels=SIGNAL_NAMES,
        status=ExitStatus.COMPLETED,
        reason="",
        slack_intervals=[],
        metrics=compute_metrics(record, scenario),
        scenario=scenario,
        metadata={"seed": 0},
    )


@pytest.fixture(scope="module")
def result() -> Result:
    return built_result()


# --------------------------------------------------------------------------- #
# Figures at the edge: units and precision
# --------------------------------------------------------------------------- #


def test_tidy_removes_float_noise():
    assert m.tidy(3.1710000000000003) == 3.171
    assert m.tidy(-2.355e-19) == 0.0
    assert math.copysign(1.0, m.tidy(-0.0)) == 1.0  # no "-0." in a file
    assert m.tidy(123456789.0) == 123457000.0  # 6 significant digits
    assert math.isinf(m.tidy(math.inf)) and math.isnan(m.tidy(math.nan))
    assert m.format_value(-0.0) == "0.0" and m.format_value(math.inf) == "inf"


def test_angles_go_to_degrees_at_the_edge():
    assert m.to_display(math.pi / 2, "rad") == (90.0, "deg")
    assert m.to_display(math.pi, "rad/s") == (180.0, "deg/s")
    assert m.to_display(2.5, "m s^2") == (2.5, "m s^2")


def test_every_figure_has_a_unit(result):
    from slungload.experiment import flat_metrics

    units = {name: m.metric_unit(name) for name in flat_metrics(result.metrics)}
    assert units["swing.alpha.peak"] == "rad" and units["swing.tilt.response_time"] == "s"
    assert units["position.z.itae"] == "m s^2" and units["effort.U1"] == "N s"
    assert units["position.x.overshoot_percent"] == "%"
    with pytest.raises(SlungloadError, match=r"no figure 'swing\.alpha\.bogus'"):
        m.metric_unit("swing.alpha.bogus")


def test_metrics_files_hold_hand_computed_figures_with_units(result, tmp_path):
    out = result.save(tmp_path / "run")
    data = json.loads((out / "metrics.json").read_text())
    # peak |A sin(2 pi t)| sampled every ms hits t = 0.25 s exactly: A rad, in degrees
    assert data["swing"]["alpha"]["peak_deg"] == m.tidy(math.degrees(AMPLITUDE))
    # |U1 - hover| = 1 N for 2 s: 2 N s (trapezoid of a constant is exact)
    assert data["effort"]["U1_N_s"] == pytest.approx(2.0, rel=tol.METRIC_ROUNDOFF_RTOL)
    assert data["position"]["x"]["itae_m_s2"] == 0.0
    with (out / "metrics.csv").open() as fh:
        rows = {r["metric"]: r for r in csv.DictReader(fh)}
    assert rows["swing.alpha.peak"]["unit"] == "deg"
    assert float(rows["swing.alpha.peak"]["value"]) == m.tidy(math.degrees(AMPLITUDE))
    assert rows["effort.U1"]["unit"] == "N s"
    assert all(r["unit"] for r in rows.values())  # one unit per figure, everywhere
    assert "e-1" not in (out / "metrics.csv").read_text()  # no round-off noise
    # the Python object keeps SI (radians) inside
    assert result.metrics["swing"]["alpha"]["peak"] == AMPLITUDE


# --------------------------------------------------------------------------- #
# Time series: rates, round trips, sizes
# --------------------------------------------------------------------------- #


def test_default_save_is_100_hz_float32_parquet_and_a_10_hz_csv(result, tmp_path):
    out = result.save(tmp_path / "run")
    names = {p.name for p in out.iterdir()}
    assert {"timeseries.parquet", "timeseries_10hz.csv", "metadata.json"} <= names
    assert not any(n.endswith(".npz") for n in names)
    t, data, labels = load_timeseries(out)
    keep = np.arange(0, 2001, 10)  # 1 kHz -> 100 Hz: every 10th sample, t = 0 .. 2 s
    assert labels == SIGNAL_NAMES
    assert t.tobytes() == result.t[keep].tobytes()  # time stays float64, exact
    expected = result.data[keep].astype(np.float32).astype(np.float64)
    assert data.tobytes() == expected.tobytes()
    meta = json.loads((out / "metadata.json").read_text())["timeseries"]
    assert meta["rate_hz"] == 100.0 and meta["decimation"] == 10 and meta["dtype"] == "float32"
    assert meta["units"]["alpha"] == "rad" and meta["units"]["kp_x"] == "(m/s^2)/(m)"
    assert meta["units"]["kd_alpha"] == "(m/s^2)/(rad/s)" and meta["units"]["U1"] == "N"
    with (out / "timeseries_10hz.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", *SIGNAL_NAMES]
    csv_data = np.array(rows[1:], dtype=float)
    every_100 = np.arange(0, 2001, 100)
    assert csv_data.shape == (every_100.size, 1 + len(SIGNAL_NAMES))
    ref = np.column_stack([result.t[every_100], result.data[every_100]])
    np.testing.assert_allclose(csv_data, ref, rtol=tol.TIMESERIES_CSV_RTOL, atol=0)


def test_full_rate_round_trips_bit_for_bit(result, tmp_path):
    out = result.save(tmp_path / "full", rate_hz=None)
    t, data, _ = load_timeseries(out / "timeseries.parquet")
    assert t.tobytes() == result.t.tobytes() and data.tobytes() == result.data.tobytes()
    meta = json.loads((out / "metadata.json").read_text())["timeseries"]
    assert meta["rate_hz"] == 1000.0 and meta["dtype"] == "float64"


def test_an_early_stop_keeps_its_last_row(tmp_path):
    r = built_result(n=2005)  # 2004 is not a multiple of 10: the last row is kept too
    t, _, _ = load_timeseries(r.save(tmp_path / "run"))
    np.testing.assert_array_equal(t, r.t[[*range(0, 2005, 10), 2004]])


def test_no_timeseries_option(result, tmp_path):
    out = result.save(tmp_path / "run", timeseries=False)
    assert sorted(p.name for p in out.iterdir()) == [
        "metadata.json", "metrics.csv", "metrics.json", "scenario.toml",
    ]  # fmt: skip
    assert json.loads((out / "metadata.json").read_text())["timeseries"]["saved"] is False


def test_sizes_follow_from_samples_and_bytes(tmp_path):
    # random data does not compress: the file sizes are the raw bytes of what is kept
    r = built_result(n=20001, rng=np.random.default_rng(0))
    cols = len(SIGNAL_NAMES)
    full = r.save(tmp_path / "full", rate_hz=None, csv_rate_hz=None) / "timeseries.parquet"
    small = r.save(tmp_path / "small", csv_rate_hz=None) / "timeseries.parquet"
    raw_full = 20001 * (8 + 8 * cols)
    raw_small = 2001 * (8 + 4 * cols)
    assert 0.8 * raw_full <= full.stat().st_size <= raw_full + tol.PARQUET_OVERHEAD_BYTES
    assert small.stat().st_size <= raw_small + tol.PARQUET_OVERHEAD_BYTES
    assert full.stat().st_size / small.stat().st_size > 15  # 10x fewer rows, half the bytes


def test_parquet_columns_are_zstd_and_byte_stream_split(result, tmp_path):
    """What the files hold, read from their own metadata: every float column split, zstd."""
    import pyarrow.parquet as pq

    for kw in ({}, {"rate_hz": None}):
        path = result.save(tmp_path / "run", overwrite=True, csv_rate_hz=None, **kw)
        meta = pq.ParquetFile(path / "timeseries.parquet").metadata
        assert meta.num_columns == 1 + len(SIGNAL_NAMES)
        for i in range(meta.num_columns):
            col = meta.row_group(0).column(i)
            assert col.compression == "ZSTD", col.path_in_schema
            assert "BYTE_STREAM_SPLIT" in col.encodings, col.path_in_schema
            assert "RLE_DICTIONARY" not in col.encodings, col.path_in_schema


def test_a_rate_that_does_not_divide_the_record_is_refused(result, tmp_path):
    with pytest.raises(ConfigError, match=r"rate_hz = 300 Hz does not divide .* 1000 Hz"):
        result.save(tmp_path / "run", rate_hz=300.0)
    with pytest.raises(ConfigError, match="rate_hz must be a number > 0"):
        result.save(tmp_path / "run", rate_hz=-1.0)
    assert not (tmp_path / "run").exists()  # nothing half-written
    # at or above the record's rate: every sample
    t, _, _ = load_timeseries(result.save(tmp_path / "fast", rate_hz=5000.0))
    assert t.size == result.t.size


def test_old_npz_files_still_load(result, tmp_path):
    path = tmp_path / "timeseries.npz"
    np.savez_compressed(path, t=result.t, data=result.data, labels=np.array(result.labels))
    _, data, labels = load_timeseries(path)
    assert labels == SIGNAL_NAMES and data.tobytes() == result.data.tobytes()


# --------------------------------------------------------------------------- #
# compare: the paper's columns only beside the paper's experiment
# --------------------------------------------------------------------------- #


def test_the_paper_experiment_is_recognised_whatever_the_gains():
    from slungload.studies.compare import differences_from_paper

    paper = load_scenario("paper")
    assert differences_from_paper(paper) == []
    assert differences_from_paper(paper.with_controller("fuzzy-pid")) == []
    tuned = load_scenario("paper", overrides={"controller": {"x": {"kp": 9.0}}})
    assert differences_from_paper(tuned) == []
    key = "load_mass" if "load_mass" in type(paper.plant).model_fields else "m"  # schema names
    heavy = load_scenario("paper", overrides={"plant": {key: 0.5}, "duration": 20.0})
    assert set(differences_from_paper(heavy)) == {f"plant.{key}", "duration"}


def test_paper_columns_only_for_the_paper_experiment(result):
    from dataclasses import replace

    from slungload.studies.compare import comparison_table, paper_note, table_markdown

    other = {"pid": result, "fuzzy-pid": result}  # a 2 s run is not the paper's experiment
    text = comparison_table(other)
    assert "(paper)" not in text and "PID (ours)" in text
    assert "(paper)" not in table_markdown(other)
    assert "differs in duration" in paper_note(other)
    own = replace(result, scenario=load_scenario("paper"))
    both = {"pid": own, "fuzzy-pid": own}
    assert "PID (paper)" in comparison_table(both) and paper_note(both) == ""
    assert "effort U1 (N s)" in comparison_table(both)


def test_the_cli_refuses_a_bad_rate_before_running(tmp_path, capsys):
    from slungload.cli import main

    out = tmp_path / "out"
    assert main(["run", "paper", "--rate", "300", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "slungload run: error: rate_hz = 300 Hz does not divide" in err
    assert "running" not in err and not out.exists()  # refused before the 60 s run
