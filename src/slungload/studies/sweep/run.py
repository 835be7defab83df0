"""Running a sweep: chunks of runs on local processes or Dask, streamed into the file."""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import BrokenExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slungload.errors import ConfigError, OutputError, ServiceLost, SlungloadError
from slungload.studies.journal import StudyInterrupted
from slungload.studies.sweep.parquet import (
    RowWriter,
    partial_path,
    result_schema,
    sweep_metadata,
)
from slungload.studies.sweep.plan import RunOutput, SweepPlan, run_chunk
from slungload.studies.sweep.spec import SweepSpec, load_spec
from slungload.studies.work import Work


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did."""

    out: Path
    runs: int
    written: int
    failed: int
    wall_time: float
    state: str
    traces_dir: Path | None = None
    kept: int = 0
    """Rows copied from the earlier file when resuming (included in ``written``)."""

    @property
    def runs_per_second(self) -> float:
        """Runs finished by this call per second of wall time."""
        done = self.written - self.kept
        return done / self.wall_time if self.wall_time > 0 else math.nan


class SweepInterrupted(StudyInterrupted):
    """Ctrl-C stopped the sweep; ``summary`` says what was kept in the file."""

    def __init__(self, summary: SweepSummary) -> None:
        super().__init__("sweep", summary.written, summary.runs, summary.out, "runs")
        self.summary = summary


def default_chunk_size(n_runs: int, workers: int, record_traces: bool) -> int:
    """Runs per task: about eight tasks per worker, at most 32 runs (1 with traces)."""
    if record_traces or workers <= 1:
        return 1
    return max(1, min(32, -(-n_runs // (8 * workers))))


def _check_out(out: Path, overwrite: bool, traces_dir: Path | None, resume: bool) -> None:
    if out.exists() and out.is_dir():
        raise OutputError(f"{out}: output path is a folder; give a .parquet file name")
    if resume:
        if overwrite:
            raise ConfigError("give either resume (keep the finished runs) or overwrite, not both")
        return
    if out.exists() and not overwrite:
        raise OutputError(
            f"{out}: output file exists; pass overwrite=True to replace it "
            "(or resume=True to run only the runs it lacks)"
        )
    partial = partial_path(out)
    if partial.exists() and not overwrite:
        raise OutputError(
            f"{partial}: the rows of a sweep whose last write failed; pass resume=True to "
            "keep them and run the rest (or overwrite=True to start again)"
        )
    if traces_dir is not None and traces_dir.exists() and not overwrite:
        raise OutputError(f"{traces_dir}: traces folder exists; pass overwrite=True to replace it")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out}: cannot create its folder: {exc.strerror or exc}") from None
    if not os.access(out.parent, os.W_OK):
        raise OutputError(f"{out}: its folder is not writable")


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    *,
    work: Work | None = None,
    overwrite: bool = False,
    bar: bool = False,
    chunk_size: int | None = None,
    callback: Callable[[int, int], None] | None = None,
    resume: bool = False,
) -> SweepSummary:
    """Run every run of a sweep and stream one row per run into a Parquet file.

    Parameters
    ----------
    spec : SweepSpec, str or Path
        The sweep, or the path of its TOML file.
    out : str or Path
        The Parquet file to write (its folder is created).
    work : Work, optional
        ``runner(scenario) -> result`` (default :func:`simulate_for_sweep`; top-level
        and picklable for worker processes), the local worker processes (default
        ``os.cpu_count()``; 1 runs in this process) or the Dask scheduler
        ``"tcp://HOST:PORT"`` whose workers run the chunks (``workers`` is then
        ignored), and ``progress``, given a line per chunk written when no bar is
        shown. A sweep keeps its finished runs in ``out`` itself (``resume``), so
        ``work.journal`` must be None.
    overwrite : bool
        Replace an existing ``out`` (and traces folder).
    bar : bool
        Show a progress bar (runs/s, ETA) on stderr when it is a terminal.
    chunk_size : int, optional
        Runs per task (default: the spec's, else :func:`default_chunk_size`).
    callback : callable, optional
        ``callback(done, total)`` after each chunk is written (runs written so far).
    resume : bool
        If ``out`` exists (e.g. from an interrupted sweep of the same spec), keep its
        rows and run only the runs it lacks; the new file holds both.

    Returns
    -------
    SweepSummary

    Raises
    ------
    ConfigError
        A bad spec or scenario field, or a ``work.journal`` (before anything runs).
    OutputError
        ``out`` exists (without ``overwrite`` or ``resume``) or cannot be written.
    SweepInterrupted
        Ctrl-C: the file was closed and holds every finished run.
    """
    from slungload import cluster

    work = work or Work()
    if work.journal is not None:
        raise ConfigError(
            "run_sweep: a sweep keeps its finished runs in its Parquet file (resume=True), "
            "not in a journal; give work without one"
        )
    scheduler = work.scheduler
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    plan = SweepPlan.from_spec(spec, work.runner)
    out = Path(out)
    traces_dir = out.with_name(out.stem + ".traces") if spec.record_traces else None
    _check_out(out, overwrite, traces_dir, resume)
    partial = partial_path(out)
    sources = [p for p in (out, partial) if resume and p.exists()]
    for p in sources:
        _check_same_sweep(p, plan)
    resume_from = sources[0] if sources else None
    n = plan.n_runs
    n_workers = 1 if scheduler is not None else work.n_workers
    size = chunk_size or spec.chunk_size
    if size is None:
        size = default_chunk_size(n, 8 if scheduler is not None else n_workers, spec.record_traces)
    elif isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise ConfigError(f"chunk_size must be a whole number >= 1, got {size!r}")
    schema = result_schema(plan)
    if traces_dir is not None:
        if traces_dir.exists() and resume_from is None:
            shutil.rmtree(traces_dir)
        traces_dir.mkdir(parents=True, exist_ok=True)
    writer = RowWriter(out, schema, traces_dir, n)
    start = time.perf_counter()
    state = "failed"
    lost_worker = False
    lost_service = ""
    try:
        kept = sum(writer.copy_from(p) for p in sources)
    except BaseException:
        writer.discard()
        raise
    todo = np.flatnonzero(~writer.done)
    tasks = ((plan, todo[s : s + size].tolist()) for s in range(0, todo.size, size))
    n_workers = max(1, min(n_workers, -(-todo.size // size)))  # no idle processes
    progress = _progress_bar(n, bar, initial=kept)
    results: Iterator[RunOutput] = cluster.iter_unordered(
        run_chunk, tasks, workers=n_workers, scheduler=scheduler
    )
    try:
        with contextlib.closing(results):  # type: ignore[type-var]
            for output in results:
                new = writer.add(output)
                if progress is not None:
                    progress.update(new)
                    if writer.failed:
                        progress.set_postfix(failed=writer.failed, refresh=False)
                if progress is None or progress.disable:
                    work.say(f"{writer.written}/{n} runs written, {writer.failed} failed")
                if callback is not None:
                    callback(writer.written, n)
        state = "complete"
    except KeyboardInterrupt:
        state = "interrupted"
    except BrokenExecutor:
        lost_worker = True
    except ServiceLost as exc:
        lost_service = str(exc)
    finally:
        if progress is not None:
            progress.close()
        writer.close(state)
    if state == "complete" and partial.exists() and (resume or overwrite):
        partial.unlink()  # its rows are in the complete file (resume), or replaced
    if lost_service:
        raise ServiceLost(
            f"{lost_service}; the {writer.written} finished runs are in {out} (state = "
            "failed): run again with resume=True for the rest"
        )
    if lost_worker:
        raise SlungloadError(
            f"a worker process died (killed, or out of memory); the {writer.written} finished "
            f"runs are in {out}; run again with resume=True for the rest"
        )
    summary = SweepSummary(
        out, n, writer.written, writer.failed, time.perf_counter() - start, state, traces_dir, kept
    )
    if state == "interrupted":
        raise SweepInterrupted(summary)
    return summary


def _check_same_sweep(path: Path, plan: SweepPlan) -> None:
    """Refuse to resume from a file written by another spec."""
    try:
        meta = sweep_metadata(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(
            f"{path}: cannot resume from it: {exc} (pass overwrite=True to start again)"
        ) from None
    old = meta.get("slungload.sweep.spec")
    if old is None:
        raise ConfigError(f"{path}: not a slungload sweep file; cannot resume from it")
    ignore = ("chunk_size", "name", "description")
    a = {k: v for k, v in json.loads(old).items() if k not in ignore}
    b = {k: v for k, v in plan.spec.model_dump(mode="json").items() if k not in ignore}
    base_now = result_schema(plan).metadata[b"slungload.sweep.base_scenario"].decode()
    if meta.get("slungload.sweep.base_scenario") != base_now:
        a["base scenario"], b["base scenario"] = 0, 1
    if a != b:
        diff = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
        raise ConfigError(
            f"{path}: written by a different sweep spec (differs in: {', '.join(diff)}); "
            "cannot resume from it"
        )


def _progress_bar(total: int, enabled: bool, initial: int = 0) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="run",
        desc="sweep",
        file=sys.stderr,
        disable=None,  # off when stderr is not a terminal
        dynamic_ncols=True,
        smoothing=0.05,
    )
