"""One run of a scenario, its result, and saving it so that it can be reproduced.

``simulate(scenario) -> Result`` is the Python twin of ``slungload run``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import platform
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload import __version__
from slungload import metrics as m
from slungload._io import atomic_folder, write_bytes_atomic, write_text_atomic
from slungload.control.interface import Controller
from slungload.conventions import (
    INNER_CHANNELS,
    POSITION_CHANNELS,
    STATE_NAMES,
    STATE_UNITS,
    SWING_CHANNELS,
)
from slungload.errors import ConfigError, shown
from slungload.sim.run import RunInterrupted, run_record
from slungload.sim.scenario import Scenario, load_scenario
from slungload.sim.scenario.io import saved_scenario_toml
from slungload.sim.simulator import ExitStatus, LabelledColumns, RunRecord

DEPENDENCIES = ("numpy", "scipy", "matplotlib", "numba", "pydantic", "tomli_w", "pyarrow", "tqdm")

DEFAULT_RATE_HZ: float = 100.0
"""Rate at which time series are saved by default, Hz (metrics use every sample)."""

DEFAULT_CSV_RATE_HZ: float = 10.0
"""Rate of the spreadsheet copy ``timeseries_<rate>hz.csv``, Hz."""


@dataclass(frozen=True)
class Result(LabelledColumns):
    """The outcome of one run.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times (every controller period), s.
    data : ndarray, shape (N, len(labels))
        Time-first recorded signals, SI units.
    labels : tuple of str
        Column names of ``data`` (:data:`~slungload.sim.simulator.SIGNAL_NAMES`).
    status : ExitStatus
        Why the run ended; ``reason`` says more.
    reason : str
        Empty when the run completed.
    slack_intervals : list of (float, float)
        Intervals (s) where the cable tension was <= 0.
    metrics : dict
        Figures of :func:`slungload.metrics.all_metrics` (position, swing, effort).
    scenario : Scenario
        The exact scenario that produced the run.
    metadata : dict
        Package and dependency versions, seed, platform; with ``controller_error``
        from an exception, ``controller_traceback``: the traceback to the line that raised.
    events : ndarray, shape (k, 4)
        Cable events of the hybrid cable (``[cable] model = "hybrid"``): rows
        ``(time (s), kind (-1 slack, +1 snap), impulse (N s), separation speed (m/s))``;
        empty otherwise. Saved in ``metadata.json`` as ``cable_events``.
    """

    t: NDArray[np.float64]
    data: NDArray[np.float64]
    labels: tuple[str, ...]
    status: ExitStatus
    reason: str
    slack_intervals: list[tuple[float, float]]
    metrics: dict[str, Any]
    scenario: Scenario
    metadata: dict[str, Any] = field(default_factory=dict)
    events: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4)))

    @property
    def ok(self) -> bool:
        """True when the run completed."""
        return self.status is ExitStatus.COMPLETED

    def save(
        self,
        folder: str | Path,
        overwrite: bool = False,
        *,
        rate_hz: float | None = DEFAULT_RATE_HZ,
        timeseries: bool = True,
        csv_rate_hz: float | None = DEFAULT_CSV_RATE_HZ,
    ) -> Path:
        """Write the run to ``folder`` atomically; see :func:`save_result`.

        By default the time series are saved at 100 Hz (Parquet, float32) with a
        10 Hz CSV copy; ``rate_hz=None`` saves every sample (float64),
        ``timeseries=False`` none.
        """
        return save_result(
            self,
            folder,
            overwrite=overwrite,
            rate_hz=rate_hz,
            timeseries=timeseries,
            csv_rate_hz=csv_rate_hz,
        )

    def decimated(self, rate_hz: float | None) -> Result:
        """The run with its time series kept at ``rate_hz``; see :func:`decimated`."""
        return decimated(self, rate_hz)


def versions() -> dict[str, str]:
    """Versions of slungload, Python and the runtime dependencies."""
    return dict(_versions())


@lru_cache(maxsize=1)
def _versions() -> tuple[tuple[str, str], ...]:
    # read once per process: parsing the packages' metadata costs ~30 ms a run
    out = {"slungload": __version__, "python": platform.python_version()}
    for name in DEPENDENCIES:
        try:
            out[name] = importlib_metadata.version(name.replace("_", "-"))
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return tuple(out.items())


def tuner_fingerprint(scenario: Scenario) -> dict[str, str]:
    """The tuner a run used: its reference and the SHA-256 of the file (so edits show)."""
    ref = scenario.tuner_path()
    if ref == "paper":
        from importlib import resources

        data = resources.files("slungload.data").joinpath("paper_tuner.toml").read_bytes()
    else:
        try:
            data = Path(ref).read_bytes()
        except OSError:
            return {"tuner": ref, "sha256": "unreadable"}
    return {"tuner": ref, "sha256": hashlib.sha256(data).hexdigest()}


def compute_metrics(record: RunRecord, scenario: Scenario) -> dict[str, Any]:
    """All figures of a run (position, swing, control effort), JSON-ready."""
    # a run stopped by a failed check ends with a row holding only the offending state;
    # the diagnostic columns (out_*, gains) are NaN for controllers that have none
    ok = np.all(np.isfinite(record.data[:, : record.labels.index("U4") + 1]), axis=1)
    whole = bool(ok.all())  # the usual case: no copy of the record
    t = record.t if whole else record.t[ok]
    if t.size < 2:
        return {}
    data = record.data if whole else record.data[ok]
    cols = lambda names: data[:, [record.labels.index(n) for n in names]]  # noqa: E731
    # the steady figures average over the last 10 s, or the last half of a shorter record
    window = min(m.DEFAULT_WINDOW, 0.5 * (t[-1] - t[0]))
    p = scenario.plant.params()
    return m.all_metrics(
        t,
        cols(POSITION_CHANNELS),
        cols(("x_ref", "y_ref", "z_ref")),
        cols(SWING_CHANNELS),
        cols(("U1", "U2", "U3", "U4")),
        (p.M + p.m) * p.g,
        window=window,
    )


def simulate(scenario: Scenario | str | Path, controller: Controller | None = None) -> Result:
    """Run one scenario (a :class:`Scenario`, a TOML path or a built-in name).

    Parameters
    ----------
    scenario : Scenario, str or Path
        The plant, trajectory, disturbances, duration and checks (and the
        controller, unless one is given).
    controller : Controller, optional
        Any object with ``inner_period``, ``reset()`` and ``update(t, measurement,
        reference) -> [U1, U2, U3, U4]`` (:mod:`slungload.control.interface`); it
        replaces the scenario's controller. Its results are recorded, checked and
        saved like a built-in's, but the saved ``scenario.toml`` reproduces the run
        only where the scenario names the class (``[controller] kind = "python"``).

    Notes
    -----
    The run stops early (``status`` not COMPLETED, ``reason`` set) when the
    state diverges, the swing approaches its singularity, the cable goes
    slack with ``simulation.on_slack = "stop"``, or the controller raises or
    returns an unusable command (``controller_error``).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    try:
        record = run_record(scenario, controller)
    except RunInterrupted as exc:
        raise SimulationInterrupted(_result(exc.record, scenario, controller)) from None
    return _result(record, scenario, controller)


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`simulate`; ``result`` is the run so far (status ``interrupted``)."""

    def __init__(self, result: Result) -> None:
        end = float(result.t[-1]) if result.t.size else 0.0
        super().__init__(f"interrupted at t = {end:.3f} s")
        self.result = result


def _result(record: Any, scenario: Scenario, controller: Controller | None) -> Result:
    """The :class:`Result` of a run's record: metadata and metrics added."""
    meta = {
        "versions": versions(),
        "seed": scenario.seed,
        "platform": platform.platform(),
        "tuner": tuner_fingerprint(scenario),
    }
    if controller is not None:
        cls = type(controller)
        meta["controller"] = f"{cls.__module__}:{cls.__qualname__} (object given to simulate)"
    if record.traceback:  # what the controller raised, to its line (slungload --debug)
        meta["controller_traceback"] = record.traceback
    interrupted = record.status is ExitStatus.INTERRUPTED
    return Result(
        t=record.t,
        data=record.data,
        labels=record.labels,
        status=record.status,
        reason=record.reason,
        slack_intervals=record.slack_intervals,
        metrics=compute_metrics(record, scenario) if not interrupted or record.t.size > 1 else {},
        scenario=scenario,
        metadata=meta,
        events=record.events,
    )


def cable_events(events: NDArray[np.float64]) -> list[dict[str, float | str]]:
    """Cable event rows as JSON-ready records (``metadata.json``'s ``cable_events``)."""
    return [
        {
            "t": float(t),
            "kind": "snap" if kind > 0 else "slack",
            "impulse": float(j),
            "separation_speed": float(v),
        }
        for t, kind, j, v in events.tolist()
    ]


def events_from_records(records: list[dict[str, Any]]) -> NDArray[np.float64]:
    """:func:`cable_events`' records back as rows, shape (k, 4) (``Result.events``' layout)."""
    rows = [
        (float(e["t"]), 1.0 if e["kind"] == "snap" else -1.0, float(e["impulse"]),
         float(e["separation_speed"]))
        for e in records
    ]  # fmt: skip
    return np.array(rows, dtype=float).reshape(-1, 4)


def json_ready(obj: Any) -> Any:
    """``obj`` with what JSON cannot hold replaced: the one convention of every JSON file.

    Dicts and lists are walked (tuples become lists), numpy scalars become Python numbers,
    NaN becomes ``null`` and an infinity the string ``"inf"`` or ``"-inf"`` (a figure that
    never settles), so :func:`json.dumps` writes standard JSON.
    """
    if isinstance(obj, dict):
        return {k: json_ready(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_ready(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, np.floating | np.integer):
        return json_ready(obj.item())
    return obj


def json_text(obj: Any) -> str:
    """``obj`` as the text of a JSON file: :func:`json_ready`, indented by 2, a final newline."""
    return json.dumps(json_ready(obj), indent=2) + "\n"


def flat_metrics(metrics: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """``{"position.x.settling_time": 3.2, ...}`` from the nested metrics dict (SI units)."""
    out: dict[str, float] = {}
    for k, v in metrics.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat_metrics(v, key + "."))
        else:
            out[key] = float(v)
    return out


def metrics_at_the_edge(metrics: dict[str, Any]) -> list[tuple[str, float, str]]:
    """Every figure of ``metrics`` as ``(name, value, unit)`` in the units the tables use.

    Angles go to degrees, everything else stays SI; values are rounded to
    their meaningful precision (:func:`slungload.metrics.tidy`). The unit of each
    figure comes from :func:`slungload.metrics.metric_unit`.
    """
    rows = []
    for name, v in flat_metrics(metrics).items():
        value, unit = m.to_display(v, m.metric_unit(name))
        rows.append((name, value, unit))
    return rows


def metrics_json(metrics: dict[str, Any]) -> str:
    """``metrics.json`` text: the nested figures, each key suffixed with its unit.

    ``{"position": {"x": {"settling_time_s": 7.59, "rmse_m": ...}}, "swing":
    {"alpha": {"peak_deg": 4.53, ...}}, "effort": {"U1_N_s": ...}}``; angles in
    degrees (as in every table), the rest SI, numbers to their meaningful precision.
    """
    out: dict[str, Any] = {}
    for name, value, unit in metrics_at_the_edge(metrics):
        *path, leaf = name.split(".")
        node = out
        for part in path:
            node = node.setdefault(part, {})
        node[f"{leaf}_{m.unit_suffix(unit)}" if unit else leaf] = value
    return json_text(out)


def metrics_csv(metrics: dict[str, Any]) -> str:
    """``metrics.csv`` text: ``metric,value,unit``, one row per figure, units as in the tables."""
    rows = "".join(f"{n},{m.format_value(v)},{u}\n" for n, v, u in metrics_at_the_edge(metrics))
    return "metric,value,unit\n" + rows


_CHANNEL_UNITS = {  # (error unit, output unit) of each cascade channel
    **{c: ("m", "m/s^2") for c in POSITION_CHANNELS},
    **{c: ("rad", "rad/s^2") for c in INNER_CHANNELS},
    **{c: ("rad", "m/s^2") for c in SWING_CHANNELS},
}


_STATE_UNIT = dict(zip(STATE_NAMES, STATE_UNITS, strict=True))


def _gain_unit(kind: str, channel: str) -> str:
    err, out = _CHANNEL_UNITS[channel]
    per = {"kp": f"({err})", "ki": f"({err} s)", "kd": f"({err}/s)"}[kind]
    return f"({out})/{per}"


_GROUP_UNIT: dict[str, Callable[[str], str]] = {
    "state": lambda name: _STATE_UNIT[name],
    "reference": lambda name: _STATE_UNIT[name.removesuffix("_ref")],  # x_ref: x's unit
    "input": lambda name: "N",  # U1 the thrust, U2..U4 the moments divided by the arm length
    "output": lambda name: _CHANNEL_UNITS[name.removeprefix("out_")][1],
    "gains": lambda name: _gain_unit(*name.split("_", 1)),  # kp_x: kind, channel
    "tension": lambda name: "N",
    "load": lambda name: _STATE_UNIT[name.removesuffix("_load")],  # the load's x, y, z: m
}
"""The unit of a recorded signal by its group of :data:`slungload.sim.loop.SIGNAL_GROUPS`."""


@lru_cache(maxsize=1)
def _signal_unit_table() -> dict[str, str]:
    from slungload.sim.loop import SIGNAL_GROUPS

    table = {"t": "s"}
    for group, names in SIGNAL_GROUPS:
        if group not in _GROUP_UNIT:
            raise ValueError(
                f"recorded group {group!r} has no unit: give it one in "
                "slungload.experiment._GROUP_UNIT"
            )
        table |= {name: _GROUP_UNIT[group](name) for name in names}
    return table


def signal_units(labels: tuple[str, ...]) -> dict[str, str]:
    """SI unit of every recorded signal (and ``t``), by label.

    Read from the record's one declaration, :data:`slungload.sim.loop.SIGNAL_GROUPS`,
    group by group: states as in :data:`slungload.conventions.STATE_UNITS`; each
    reference and load coordinate its state's unit (m, m/s, rad); ``U1..U4`` N (``U2..U4``
    are moments divided by the arm length); ``out_<channel>`` the channel's output
    (m/s^2 or rad/s^2); ``kp/ki/kd_<channel>`` output per error, per error-second, per
    error-rate; tension N.

    Raises
    ------
    ValueError
        A label that is not a recorded signal, or a group with no unit here: a signal
        added to the record needs its unit in :data:`_GROUP_UNIT`.
    """
    table = _signal_unit_table()
    out: dict[str, str] = {"t": "s"}
    for label in labels:
        if label not in table:
            raise ValueError(
                f"recorded signal {label!r} has no unit: give its group one in "
                "slungload.experiment._GROUP_UNIT"
            )
        out[label] = table[label]
    return out


def decimation(result: Result | Scenario, rate_hz: float | None) -> int:
    """Keep every ``k``-th recorded sample to save at ``rate_hz``; 1 for the full rate.

    The record holds one sample per ``controller.inner_period``; ``rate_hz`` must
    divide its rate (1 kHz for the paper: 500, 250, 200, 100, 50 ... Hz), or be
    None (or at least the record's rate) for every sample. Takes a result or the
    scenario (to check a rate before the run).

    Raises
    ------
    ConfigError
        If ``rate_hz`` is not positive or does not divide the record's rate.
    """
    if rate_hz is None:
        return 1
    scenario = result if isinstance(result, Scenario) else result.scenario
    period = float(scenario.controller.inner_period)
    if not (isinstance(rate_hz, int | float) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ConfigError(
            f"rate_hz must be a number > 0 (Hz) or None (every sample), got {rate_hz!r}"
        )
    ratio = 1.0 / (float(rate_hz) * period)
    if ratio <= 1.0 + 1e-9:
        return 1
    k = round(ratio)
    if abs(ratio - k) > 1e-6 * ratio:
        full = 1.0 / period
        allowed = ", ".join(f"{full / j:g}" for j in (1, 2, 4, 5, 10, 20) if full / j >= 1)
        raise ConfigError(
            f"rate_hz = {rate_hz:g} Hz does not divide the record's rate of {full:g} Hz "
            f"(one sample per controller.inner_period = {period:g} s); allowed: {full:g}/k Hz, "
            f"e.g. {allowed}, or None for every sample"
        )
    return k


def _kept_rows(n: int, every: int) -> NDArray[np.intp]:
    """Indices ``0, k, 2k, ...`` plus the last row (where an early stop is recorded)."""
    idx = np.arange(0, n, max(1, every))
    if n and idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx


def decimated(result: Result, rate_hz: float | None) -> Result:
    """``result`` with its time series kept at ``rate_hz`` (every k-th sample, plus the last).

    The metrics are not recomputed: they stay those of the full-rate record.
    """
    k = decimation(result, rate_hz)
    if k == 1:
        return result
    idx = _kept_rows(result.t.size, k)
    return dataclasses.replace(result, t=result.t[idx], data=result.data[idx])


def timeseries_csv(result: Result, every: int = 1) -> str:
    """The recorded signals as CSV text: ``t`` and :attr:`Result.labels`, SI units.

    Values are written with 7 significant digits (float32 precision, far below
    any figure's resolution); every ``every``-th sample.
    """
    idx = _kept_rows(result.t.size, every)
    block = np.column_stack([result.t[idx], result.data[idx]])
    buf = io.StringIO()
    buf.write(",".join(("t", *result.labels)) + "\n")
    np.savetxt(buf, block, fmt="%.7g", delimiter=",")
    return buf.getvalue().replace("-0,", "0,").replace("nan", "NaN")


def timeseries_parquet(result: Result, every: int = 1) -> bytes:
    """The recorded signals as a Parquet file (bytes): zstd, byte-stream split floats.

    Columns ``t`` (float64, s) and one per label. At the full rate (``every = 1``)
    every column is float64, bit for bit the run's record; decimated records are
    stored as float32 (7 significant digits: 2 micrometres at 30 m, 2e-8 rad;
    the metrics come from the full-rate float64 record). The schema metadata holds
    ``units`` (JSON, label -> SI unit), ``rate_hz`` and ``decimation``.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    idx = _kept_rows(result.t.size, every)
    dtype = np.float64 if every == 1 else np.float32
    cols = {"t": result.t[idx]}
    data = result.data[idx]
    for j, label in enumerate(result.labels):
        cols[label] = data[:, j].astype(dtype)
    rate = 1.0 / (float(result.scenario.controller.inner_period) * every)
    meta = {
        "units": json.dumps(signal_units(result.labels)),
        "rate_hz": repr(rate),
        "decimation": str(every),
        "dtype": np.dtype(dtype).name,
    }
    table = pa.table(cols).replace_schema_metadata(meta)
    sink = pa.BufferOutputStream()
    # No dictionary pages: float signals rarely repeat, and zstd packs constant
    # columns. Byte-stream split (each float's bytes regrouped by significance)
    # lets zstd find the slowly varying high bytes: the four 100 Hz records of a
    # compare, 3.66 MB at zstd 9 without it, are 2.51 MB at zstd 3 with it, in
    # the same time (zstd 9: 2.47 MB, 1.6x the time; zstd 19: 2.39 MB, 15x).
    pq.write_table(
        table,
        sink,
        compression="zstd",
        compression_level=3,
        use_dictionary=False,
        use_byte_stream_split=True,
    )
    return sink.getvalue().to_pybytes()


def save_result(
    result: Result,
    folder: str | Path,
    overwrite: bool = False,
    *,
    rate_hz: float | None = DEFAULT_RATE_HZ,
    timeseries: bool = True,
    csv_rate_hz: float | None = DEFAULT_CSV_RATE_HZ,
) -> Path:
    """Write a run into ``folder``, atomically.

    Files: ``scenario.toml`` (the exact resolved scenario: ``slungload run
    folder/scenario.toml`` reproduces the run bit for bit; the files it reads, such
    as a fuzzy tuner, are copied into ``inputs/`` and the scenario reads the copies,
    see :mod:`slungload.sim.scenario.inputs`), ``metrics.json``
    and ``metrics.csv`` (every figure with its unit, angles in degrees),
    ``metadata.json`` (status, reason, slack intervals, versions, seed, the
    saved time series' rate, file names and signal units, and the copied inputs
    with their SHA-256 and a user controller's module and version), and, unless
    ``timeseries=False``, ``timeseries.parquet`` (at ``rate_hz``; see
    :func:`timeseries_parquet`) and ``timeseries_<csv rate>hz.csv`` (at
    ``csv_rate_hz``; None: no CSV).

    Parameters
    ----------
    result : Result
        The run.
    folder : str or Path
        Output folder; it must not exist unless ``overwrite``.
    overwrite : bool
        Replace an existing folder.
    rate_hz : float or None
        Rate of the saved time series, Hz (default 100: every outer-loop
        update of the paper scenario); None saves every recorded sample, float64.
    timeseries : bool
        False writes no time series (scenario, metrics and metadata only).
    csv_rate_hz : float or None
        Rate of the CSV copy, Hz (default 10); None writes no CSV.
    """
    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        write_run_files(
            result, tmp, rate_hz=rate_hz, timeseries=timeseries, csv_rate_hz=csv_rate_hz
        )
    return folder


def _hz_name(rate: float) -> str:
    return f"{rate:g}".replace(".", "p") + "hz"


def write_run_files(
    result: Result,
    folder: Path,
    tag: str = "",
    *,
    rate_hz: float | None = DEFAULT_RATE_HZ,
    timeseries: bool = True,
    csv_rate_hz: float | None = DEFAULT_CSV_RATE_HZ,
) -> None:
    """Write one run's files into an existing ``folder`` (names suffixed with ``tag``).

    The arguments after ``tag`` are those of :func:`save_result`.
    """
    sfx = f"_{tag}" if tag else ""
    every = decimation(result, rate_hz)
    csv_every = decimation(result, csv_rate_hz) if csv_rate_hz is not None else None
    # the files the scenario reads are copied in, and the saved scenario reads the copies
    text, inputs = saved_scenario_toml(result.scenario, folder)
    write_text_atomic(folder / f"scenario{sfx}.toml", text)
    write_text_atomic(folder / f"metrics{sfx}.json", metrics_json(result.metrics))
    write_text_atomic(folder / f"metrics{sfx}.csv", metrics_csv(result.metrics))
    full_rate = 1.0 / float(result.scenario.controller.inner_period)
    saved: dict[str, Any] = {"saved": bool(timeseries)}
    if timeseries:
        name = f"timeseries{sfx}.parquet"
        write_bytes_atomic(folder / name, timeseries_parquet(result, every))
        saved |= {"file": name, "rate_hz": full_rate / every, "decimation": every,
                  "dtype": "float64" if every == 1 else "float32"}  # fmt: skip
        if csv_every is not None:
            csv_name = f"timeseries{sfx}_{_hz_name(full_rate / csv_every)}.csv"
            write_text_atomic(folder / csv_name, timeseries_csv(result, csv_every))
            saved |= {"csv": csv_name, "csv_rate_hz": full_rate / csv_every}
        saved["units"] = signal_units(result.labels)
    saved["recorded_rate_hz"] = full_rate
    meta = {
        **result.metadata,
        "status": result.status.value,
        "reason": result.reason,
        "slack_intervals": result.slack_intervals,
        "timeseries": saved,
    }
    if inputs:
        meta["inputs"] = inputs
    if result.events.shape[0]:
        meta["cable_events"] = cable_events(result.events)
    write_text_atomic(folder / f"metadata{sfx}.json", json_text(meta))


def load_timeseries(path: str | Path) -> tuple[NDArray, NDArray, tuple[str, ...]]:
    """Read saved time series: ``(t, data, labels)``, data as float64.

    ``path`` is a ``timeseries.parquet`` file, a results folder holding one, or
    a ``.npz`` file of the older format (and of sweep traces).

    Raises
    ------
    ConfigError
        The file is missing, truncated or not a time series (no ``t`` column, columns
        that are not numbers, object arrays in a ``.npz``); the message names it.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "timeseries.parquet"
    try:
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                t, data, labels = z["t"], z["data"], tuple(str(s) for s in z["labels"])
        else:
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            names = tuple(table.column_names)
            t = table.column("t").to_numpy()
            labels = tuple(n for n in names if n != "t")
            data = np.column_stack([table.column(n).to_numpy().astype(np.float64) for n in labels])
        t, data = np.asarray(t, dtype=np.float64), np.asarray(data, dtype=np.float64)
    except MemoryError:
        raise
    except Exception as exc:  # pyarrow's, numpy's and zipfile's errors of a bad file
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ConfigError(
            f"{path}: not a readable time series ({type(exc).__name__}: {shown(why)})"
        ) from None
    if t.ndim != 1 or data.ndim != 2 or data.shape != (t.size, len(labels)):
        raise ConfigError(
            f"{path}: not a time series: t of shape {t.shape}, data of shape {data.shape}, "
            f"{len(labels)} labels"
        )
    return t, data, labels
