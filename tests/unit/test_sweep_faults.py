"""A sweep that fails while writing never leaves a corrupt or falsely complete file.

The results file at the output path is always a whole Parquet file whose metadata
(``slungload.sweep.state``, ``slungload.sweep.rows``) says what it holds: a full disk
or a row that does not fit its column leaves the rows written before, marked
``failed`` and resumable, or nothing at all; never the "complete" of a file of 0 rows.
"""

from __future__ import annotations

import errno

import pyarrow.parquet as pq
import pytest

from slungload.cli import main
from slungload.errors import ConfigError, OutputError
from slungload.studies.sweep import SweepPlan, parquet, read_results, run_sweep, sweep_metadata
from slungload.studies.sweep.parquet import RowWriter, result_schema
from slungload.studies.sweep.plan import RunOutput
from slungload.studies.work import Work
from tests.unit.test_sweep import _fake_spec, _rows, _spec, assert_rows_equal, fake_runner


def full_disk_after(real, k):
    """``ParquetWriter.write_table`` that fills the disk after ``k`` row groups."""
    calls = []

    def write_table(writer, table, *args, **kwargs):
        calls.append(1)
        if len(calls) > k:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(writer, table, *args, **kwargs)

    return write_table


def _no_temporaries(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_whole_number_too_large_for_its_column_is_refused_naming_the_field(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(f'[[parameter]]\nfield = "plant.load_mass"\nvalues = [1, 2, {10**30}]\n')
    out = tmp_path / "o.parquet"
    assert main(["sweep", str(spec), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{spec}: field 'parameter[0].values.2 (plant.load_mass)'" in err
    assert "does not fit a 64-bit integer" in err and "write it as a float (1e+30)" in err
    assert not out.exists() and _no_temporaries(tmp_path) == []


def test_full_disk_keeps_the_rows_written_before_marked_failed_and_resumable(tmp_path, monkeypatch):
    monkeypatch.setattr(parquet, "ROW_GROUP_ROWS", 5)
    full = full_disk_after(pq.ParquetWriter.write_table, 2)
    monkeypatch.setattr(pq.ParquetWriter, "write_table", full)
    out = tmp_path / "s.parquet"
    partial = tmp_path / "s.partial.parquet"
    with pytest.raises(OutputError) as exc:
        run_sweep(_fake_spec(), out, work=Work(workers=1, runner=fake_runner))
    assert str(exc.value).startswith(f"{out}: cannot write the last 5 rows (OSError: ")
    assert str(exc.value).endswith(
        f"nothing was written there: the 10 rows written before are in {partial} (state = "
        "failed): run again with resume=True to keep them and run the rest"
    )
    assert not out.exists()  # no file that looks like results
    meta = sweep_metadata(partial)
    assert (meta["slungload.sweep.state"], meta["slungload.sweep.rows"]) == ("failed", "10")
    assert [r["run"] for r in _rows(partial)] == list(range(10))
    assert _no_temporaries(tmp_path) == []
    with pytest.raises(OutputError, match=r"s\.partial\.parquet: the rows of a sweep whose"):
        run_sweep(
            _fake_spec(), out, work=Work(workers=1, runner=fake_runner)
        )  # neither resume nor not

    monkeypatch.undo()  # space again: resume keeps the 10 and runs the 10 others
    summary = run_sweep(_fake_spec(), out, resume=True, work=Work(workers=1, runner=fake_runner))
    assert (summary.kept, summary.written, summary.state) == (10, 20, "complete")
    assert not partial.exists()
    run_sweep(_fake_spec(), tmp_path / "ref.parquet", work=Work(workers=1, runner=fake_runner))
    assert_rows_equal(_rows(out), _rows(tmp_path / "ref.parquet"))


def test_file_that_cannot_be_finished_leaves_the_old_one(tmp_path, monkeypatch):
    out = tmp_path / "s.parquet"
    out.write_bytes(b"the results of last week")

    def footer_fails(writer):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pq.ParquetWriter, "close", footer_fails)
    with pytest.raises(OutputError) as exc:
        run_sweep(_fake_spec(3), out, overwrite=True, work=Work(workers=1, runner=fake_runner))
    assert str(exc.value) == (
        f"{out}: cannot write the results file: No space left on device; nothing was "
        "replaced (3 runs finished, none saved)"
    )
    assert out.read_bytes() == b"the results of last week"
    assert _no_temporaries(tmp_path) == []


def test_a_row_that_does_not_fit_is_not_written_as_complete(tmp_path):
    # a whole number past 2^63 in the 64-bit column (the spec refuses it before any run)
    plan = SweepPlan.from_spec(_spec(parameter=[{"field": "plant.load_mass", "values": [1, 2]}]))
    out = tmp_path / "s.parquet"
    writer = RowWriter(out, result_schema(plan), None, 3)
    rows = [{"run": i, "plant.load_mass": v, "status": "completed"} for i, v in enumerate(
        [1, 2, 10**30])]  # fmt: skip
    writer.add(RunOutput(rows, {}))
    with pytest.raises(OutputError) as exc:
        writer.close("complete")
    partial = tmp_path / "s.partial.parquet"
    assert str(exc.value) == (
        f"{out}: cannot write the last 3 rows (OverflowError: Python int too large to convert "
        f"to C long); nothing was written there: the 0 rows written before are in {partial} "
        "(state = failed): run again with resume=True to keep them and run the rest"
    )
    assert not out.exists()
    meta = sweep_metadata(partial)
    assert (meta["slungload.sweep.state"], meta["slungload.sweep.rows"]) == ("failed", "0")
    assert read_results(partial).num_rows == 0
    assert _no_temporaries(tmp_path) == []


def test_resume_from_a_truncated_file_names_it(tmp_path, capsys):
    out = tmp_path / "s.parquet"
    run_sweep(_fake_spec(3), out, work=Work(workers=1, runner=fake_runner))
    out.write_bytes(out.read_bytes()[:-20])
    with pytest.raises(ConfigError, match=rf"^{out}: cannot resume from it: .*overwrite=True"):
        run_sweep(_fake_spec(3), out, resume=True, work=Work(workers=1, runner=fake_runner))
    spec = tmp_path / "spec.toml"
    spec.write_text("overrides = {duration = 10.5}\n")
    assert main(["sweep", str(spec), "--out", str(out), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{out}: cannot resume from it" in err and "--overwrite to start again" in err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            'mode = "random"\nsamples = 1000000000000\n',
            "field 'samples': must be less than or equal to 100000000 (got 1000000000000)",
        ),
        (
            '[[parameter]]\nfield = "plant.load_mass"\nlow = 0.1\nhigh = 0.5\n'
            "num = 1000000000000\n",
            "field 'parameter[0].num (plant.load_mass)': must be less than or equal to 100000000",
        ),
        (
            '[[parameter]]\nfield = "plant.load_mass"\nlow = 0.1\nhigh = 0.5\nnum = 100000\n'
            '[[parameter]]\nfield = "plant.cable_length"\nlow = 0.1\nhigh = 0.5\n'
            "num = 100000\n",
            "the grid has 100000 x 100000 = 1e+10 runs; at most 100,000,000",
        ),
    ],
)
def test_a_sweep_too_large_to_keep_track_of_is_refused_before_it_starts(
    tmp_path, capsys, text, message
):
    # refused before the grid or the table of runs is allocated (not "out of memory")
    spec = tmp_path / "big.toml"
    spec.write_text(text)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o.parquet"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{spec}: " in err and message in err, err
    assert not (tmp_path / "o.parquet").exists()


def test_ctrl_c_while_the_last_rows_are_written_keeps_a_whole_file(tmp_path, monkeypatch):
    real = pq.ParquetWriter.write_table
    out = tmp_path / "s.parquet"
    monkeypatch.setattr(parquet, "ROW_GROUP_ROWS", 5)
    calls = []

    def interrupted_on_the_last(writer, table, *args, **kwargs):
        calls.append(1)
        if len(calls) >= 4:  # the fourth row group, and again as close() writes it
            raise KeyboardInterrupt
        return real(writer, table, *args, **kwargs)

    monkeypatch.setattr(pq.ParquetWriter, "write_table", interrupted_on_the_last)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(_fake_spec(), out, work=Work(workers=1, runner=fake_runner))
    monkeypatch.undo()
    assert not out.exists()
    partial = tmp_path / "s.partial.parquet"
    meta = sweep_metadata(partial)
    assert (meta["slungload.sweep.state"], meta["slungload.sweep.rows"]) == ("interrupted", "15")
    assert [r["run"] for r in _rows(partial)] == list(range(15))
    assert _no_temporaries(tmp_path) == []
