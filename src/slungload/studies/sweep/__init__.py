"""Batch Monte Carlo: a grid or a random sample over scenario fields, one Parquet row per run.

A sweep is described by a TOML file (``slungload sweep SPEC.toml``; see
``docs/sweeps.md``)::

    base = "paper"            # a scenario file (relative to this file) or "paper"
    controller = "pid"        # optional: put this controller on every channel
    mode = "random"           # or "grid" (every combination of the values)
    samples = 10000           # random mode: number of runs
    seed = 1                  # the sweep's seed

    [overrides]               # deep-merged into the base scenario of every run
    duration = 20.0

    [[parameter]]
    field = "plant.load_mass" # a dotted scenario path
    low = 0.1
    high = 0.5                # random: uniform (or distribution = "loguniform")

    [[parameter]]
    field = "disturbance.wind_force_uav.0"   # one component of a vector
    values = [0.0, 1.0, 2.0]  # grid: these values; random: one of them, uniformly

Every run is reduced to one row: ``run`` (its index), one column per parameter
(named by its ``field``), ``seed`` (the run's scenario seed), ``status``,
``reason``, ``t_end`` (simulated time reached, s), the flattened metrics of
:func:`slungload.experiment.flat_metrics` and ``wall_time`` (s; the only column
that is not reproducible). A run that raises (a
:class:`~slungload.errors.SlungloadError`, an invalid combination of values, or a
bug met by that run only) is a row with status ``"error"`` and the message as
``reason``; a run that stops early keeps its status (``"diverged"``, ...). The
sweep goes on; only Ctrl-C (or a lost local worker process) stops it.

Determinism: run ``i`` depends only on the spec and ``i``. Its random parameter
values and its scenario seed come from ``numpy.random.SeedSequence(seed,
spawn_key=(i,))``, so results do not depend on the number of workers, on the
chunking, on the backend (local processes or Dask) or on the order runs finish.

Results stream into the Parquet file as chunks of runs finish (rows in
completion order; sort by ``run``, or read with :func:`read_results`). The file
is written under a temporary name and renamed when the sweep ends; an
interrupted sweep (Ctrl-C) closes the file and renames it too, so it holds
every finished run (and :class:`SweepInterrupted` is raised). Memory does not
grow with the number of runs: only a bounded number of chunks is in flight and
rows are written in row groups.
"""

from slungload.studies.sweep.parquet import (
    ROW_GROUP_ROWS,
    read_results,
    result_schema,
    sweep_metadata,
)
from slungload.studies.sweep.plan import (
    Runner,
    RunOutput,
    SweepPlan,
    metric_names,
    run_chunk,
    simulate_for_sweep,
)
from slungload.studies.sweep.run import (
    SweepInterrupted,
    SweepSummary,
    default_chunk_size,
    run_sweep,
)
from slungload.studies.sweep.spec import (
    FIXED_COLUMNS,
    NOT_REPRODUCIBLE,
    Parameter,
    SweepSpec,
    load_spec,
    spec_from_dict,
)

__all__ = [
    "FIXED_COLUMNS",
    "NOT_REPRODUCIBLE",
    "ROW_GROUP_ROWS",
    "Parameter",
    "RunOutput",
    "Runner",
    "SweepInterrupted",
    "SweepPlan",
    "SweepSpec",
    "SweepSummary",
    "default_chunk_size",
    "load_spec",
    "metric_names",
    "read_results",
    "result_schema",
    "run_chunk",
    "run_sweep",
    "simulate_for_sweep",
    "spec_from_dict",
    "sweep_metadata",
]
