"""The sweep's Parquet file: its schema, a streaming writer that renames into place, readers."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from slungload import __version__
from slungload.errors import ConfigError, OutputError
from slungload.sim.scenario import scenario_from_dict, scenario_to_toml
from slungload.studies.sweep.plan import RunOutput, SweepPlan, metric_names
from slungload.studies.sweep.spec import Parameter, value_kind

ROW_GROUP_ROWS = 1000
"""Rows buffered before a row group is written to the Parquet file."""


def _arrow_type(p: Parameter, plan: SweepPlan) -> Any:
    import pyarrow as pa

    if p.values is None:
        return pa.int64() if plan.is_integer_field(p) else pa.float64()
    kinds = {value_kind(v) for v in p.values}
    if kinds == {"int"}:
        return pa.int64()
    if kinds <= {"int", "float"}:
        return pa.float64()
    return {"bool": pa.bool_(), "str": pa.string(), "list": pa.list_(pa.float64())}[kinds.pop()]


def result_schema(plan: SweepPlan) -> Any:
    """The Arrow schema of the sweep's rows (with the spec and base scenario as metadata)."""
    import pyarrow as pa

    fields = [pa.field("run", pa.int64(), nullable=False)]
    for p in plan.spec.parameter:
        if p.field != "seed":
            fields.append(pa.field(p.field, _arrow_type(p, plan)))
    fields += [
        pa.field("seed", pa.int64()),
        pa.field("status", pa.string()),
        pa.field("reason", pa.string()),
        pa.field("t_end", pa.float64()),
    ]
    fields += [pa.field(name, pa.float64()) for name in metric_names()]
    fields.append(pa.field("wall_time", pa.float64()))
    meta = {
        "slungload.version": __version__,
        "slungload.sweep.spec": json.dumps(plan.spec.model_dump(mode="json")),
        "slungload.sweep.source": plan.spec.source,
        "slungload.sweep.base_scenario": scenario_to_toml(
            scenario_from_dict(plan.base_data, "base", plan.base_dir)
        ),
        "slungload.sweep.runs": str(plan.n_runs),
    }
    return pa.schema(fields, metadata=meta)


def partial_path(out: Path) -> Path:
    """Where the rows of a sweep whose last write failed are kept: ``NAME.partial.parquet``."""
    return out.with_name(f"{out.stem}.partial{out.suffix or '.parquet'}")


class RowWriter:
    """Rows into a temporary Parquet file, renamed into place by :meth:`close`."""

    def __init__(self, out: Path, schema: Any, traces_dir: Path | None, n_runs: int) -> None:
        import pyarrow.parquet as pq

        self.out, self.schema, self.traces_dir = out, schema, traces_dir
        self.done = np.zeros(n_runs, dtype=bool)
        self.written = 0
        self.failed = 0
        self.in_file = 0  # rows whose row group was written: what the file holds if closed now
        self._buffer: list[dict[str, Any]] = []
        self._width = max(6, len(str(n_runs - 1)))
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
        except OSError as exc:
            raise OutputError(f"{out}: cannot write here: {exc.strerror or exc}") from None
        os.close(fd)
        self.tmp = Path(tmp)
        self._pq = pq.ParquetWriter(self.tmp, schema)

    def copy_from(self, path: Path) -> int:
        """Copy the rows of an earlier (interrupted) file of the same sweep; count them."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            old = pq.ParquetFile(path)
        except (OSError, ValueError, pa.ArrowException) as exc:
            raise ConfigError(
                f"{path}: cannot resume from it: {exc} (pass overwrite=True to start again)"
            ) from None
        if not old.schema_arrow.remove_metadata().equals(self.schema.remove_metadata()):
            raise ConfigError(f"{path}: its columns are not this sweep's; cannot resume")
        copied = 0
        for batch in old.iter_batches(batch_size=ROW_GROUP_ROWS):
            runs = batch.column("run").to_numpy()
            keep = ~self.done[runs]
            self.done[runs] = True
            batch = batch.filter(pa.array(keep))
            if batch.num_rows:
                status = batch.column("status").to_pylist()
                self.failed += sum(s != "completed" for s in status)
                self._pq.write_table(pa.Table.from_batches([batch], schema=self.schema))
                copied += batch.num_rows
                self.in_file += batch.num_rows
        self.written += copied
        return copied

    def add(self, output: RunOutput) -> int:
        """Buffer the chunk's new rows (a re-run chunk's duplicates are dropped); count them."""
        from slungload._io import write_bytes_atomic

        new = 0
        for row in output.rows:
            i = row["run"]
            if self.done[i]:
                continue
            self.done[i] = True
            self._buffer.append(row)
            new += 1
            self.failed += row.get("status") != "completed"
            trace = output.traces.get(i)
            if trace is not None and self.traces_dir is not None:
                import io

                buf = io.BytesIO()
                t, data, labels = trace
                np.savez_compressed(buf, t=t, data=data, labels=np.array(labels))
                write_bytes_atomic(self.traces_dir / f"run_{i:0{self._width}d}.npz", buf.getvalue())
        self.written += new
        if len(self._buffer) >= ROW_GROUP_ROWS:
            self.flush()
        return new

    def flush(self) -> None:
        """Write the buffered rows as one row group."""
        import pyarrow as pa

        if self._buffer:
            known = set(self.schema.names)
            rows = [{k: v for k, v in r.items() if k in known} for r in self._buffer]
            self._pq.write_table(pa.Table.from_pylist(rows, schema=self.schema))
            self.in_file += len(rows)
            self._buffer = []

    def discard(self) -> None:
        """Close and remove the temporary file (nothing is renamed into place)."""
        with contextlib.suppress(Exception):
            self._pq.close()
        with contextlib.suppress(OSError):
            self.tmp.unlink()

    def close(self, state: str) -> None:
        """Flush, record ``state`` (complete, interrupted, failed) and rename into place.

        The file at ``out`` is only ever a whole Parquet file whose metadata tells the
        truth. If the last rows cannot be written (a value that does not fit its column,
        a full disk, Ctrl-C during the write), nothing is renamed to ``out``: the rows
        written before are kept in :func:`partial_path` (``state = failed`` or
        ``interrupted``, with their count), where ``resume=True`` finds them; if the
        file cannot be finished at all, the temporary is removed. Either way ``out`` is
        left as it was and :class:`~slungload.errors.OutputError` says so.

        Raises
        ------
        OutputError
            The buffered rows or the file could not be written.
        """
        lost, why, stopped = 0, "", None
        try:
            self.flush()
        except Exception as exc:  # a row that does not fit, or the disk: keep what was written
            lost, why = len(self._buffer), f"{type(exc).__name__}: {exc}"
            self._buffer, state = [], "failed"
        except BaseException as exc:  # Ctrl-C during the flush: keep what was written
            self._buffer, state, stopped = [], "interrupted", exc
        try:
            self._pq.add_key_value_metadata(
                {"slungload.sweep.state": state, "slungload.sweep.rows": str(self.in_file)}
            )
            self._pq.close()
            _check_whole(self.tmp, self.in_file)
            umask = os.umask(0o022)
            os.umask(umask)
            os.chmod(self.tmp, 0o666 & ~umask)  # not mkstemp's private 0600
            target = self.out if not (lost or stopped) else partial_path(self.out)
            os.replace(self.tmp, target)
        except BaseException as exc:
            self.discard()
            if not isinstance(exc, Exception):
                raise
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            raise OutputError(
                f"{self.out}: cannot write the results file: {reason}; nothing was "
                f"replaced ({self.written} runs finished, none saved)"
            ) from None
        if stopped is not None:
            raise stopped
        if lost:
            raise OutputError(
                f"{self.out}: cannot write the last {lost} rows ({why}); nothing was written "
                f"there: the {self.in_file} rows written before are in {target} (state = "
                "failed): run again with resume=True to keep them and run the rest"
            )


def _check_whole(path: Path, rows: int) -> None:
    """Raise unless ``path`` reads back as a Parquet file of ``rows`` rows."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        found = pq.ParquetFile(path).metadata.num_rows
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise OutputError(f"{path}: not a whole Parquet file after writing: {exc}") from None
    if found != rows:
        raise OutputError(f"{path}: holds {found} rows after writing, not {rows}")


def read_results(path: str | Path) -> Any:
    """A sweep's Parquet file as a :class:`pyarrow.Table` sorted by ``run``."""
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{path}: cannot read sweep results: {exc}") from None
    return table.sort_by("run")


def sweep_metadata(path: str | Path) -> dict[str, str]:
    """The ``slungload.*`` metadata of a sweep's Parquet file.

    Keys: ``slungload.version``, ``slungload.sweep.spec`` (JSON),
    ``slungload.sweep.base_scenario`` (TOML), ``slungload.sweep.runs``,
    ``slungload.sweep.rows`` and ``slungload.sweep.state`` (complete, interrupted, failed).
    """
    import pyarrow.parquet as pq

    meta = dict(pq.read_schema(path).metadata or {})
    meta.update(pq.ParquetFile(path).metadata.metadata or {})
    out = {k.decode(): v.decode() for k, v in meta.items()}
    return {k: v for k, v in out.items() if k.startswith("slungload.")}
