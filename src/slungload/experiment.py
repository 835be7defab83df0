"""One run of a scenario, its result, and saving it so that it can be reproduced.

``simulate(scenario) -> Result`` is the Python twin of ``slungload run``.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import platform
from dataclasses import dataclass, field
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload import __version__
from slungload import metrics as m
from slungload._io import atomic_folder, write_bytes_atomic, write_text_atomic
from slungload.control.interface import Controller
from slungload.sim.run import run_record
from slungload.sim.scenario import Scenario, load_scenario, scenario_to_toml
from slungload.sim.simulator import ExitStatus, LabelledColumns, RunRecord

DEPENDENCIES = ("numpy", "scipy", "matplotlib", "numba", "pydantic", "tomli_w", "pyarrow", "tqdm")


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
        Package and dependency versions, seed, platform.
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

    def save(self, folder: str | Path, overwrite: bool = False, csv_every: int = 10) -> Path:
        """Write the run to ``folder`` atomically; see :func:`save_result`."""
        return save_result(self, folder, overwrite=overwrite, csv_every=csv_every)


def versions() -> dict[str, str]:
    """Versions of slungload, Python and the runtime dependencies."""
    out = {"slungload": __version__, "python": platform.python_version()}
    for name in DEPENDENCIES:
        try:
            out[name] = importlib_metadata.version(name.replace("_", "-"))
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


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
    t = record.t[ok]
    if t.size < 2:
        return {}
    data = record.data[ok]
    cols = lambda names: data[:, [record.labels.index(n) for n in names]]  # noqa: E731
    # the steady figures average over the last 10 s, or the last half of a shorter record
    window = min(m.DEFAULT_WINDOW, 0.5 * (t[-1] - t[0]))
    p = scenario.plant
    return m.all_metrics(
        t,
        cols(("x", "y", "z")),
        cols(("x_ref", "y_ref", "z_ref")),
        cols(("alpha", "beta")),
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
    record = run_record(scenario, controller)
    meta = {
        "versions": versions(),
        "seed": scenario.seed,
        "platform": platform.platform(),
        "tuner": tuner_fingerprint(scenario),
    }
    if controller is not None:
        cls = type(controller)
        meta["controller"] = f"{cls.__module__}:{cls.__qualname__} (object given to simulate)"
    return Result(
        t=record.t,
        data=record.data,
        labels=record.labels,
        status=record.status,
        reason=record.reason,
        slack_intervals=record.slack_intervals,
        metrics=compute_metrics(record, scenario),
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


def _json_ready(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, np.floating | np.integer):
        return _json_ready(obj.item())
    return obj


def flat_metrics(metrics: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """``{"position.x.settling_time": 3.2, ...}`` from the nested metrics dict."""
    out: dict[str, float] = {}
    for k, v in metrics.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat_metrics(v, key + "."))
        else:
            out[key] = float(v)
    return out


def timeseries_csv(result: Result, every: int = 1) -> str:
    """The recorded signals as CSV text (header ``t`` plus :attr:`Result.labels`)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(("t", *result.labels))
    for i in range(0, result.t.size, max(1, every)):
        w.writerow((repr(float(result.t[i])), *(repr(float(v)) for v in result.data[i])))
    return buf.getvalue()


def save_result(
    result: Result, folder: str | Path, overwrite: bool = False, csv_every: int = 10
) -> Path:
    """Write a run into ``folder``, atomically.

    Files: ``scenario.toml`` (the exact resolved scenario: ``slungload run
    folder/scenario.toml`` reproduces the run bit for bit), ``metrics.json``,
    ``metrics.csv``, ``timeseries.npz`` (every sample, float64),
    ``timeseries.csv`` (every ``csv_every``-th sample), ``metadata.json``
    (status, reason, slack intervals, versions, seed).
    """
    folder = Path(folder)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        write_run_files(result, tmp, csv_every=csv_every)
    return folder


def write_run_files(result: Result, folder: Path, csv_every: int = 10, tag: str = "") -> None:
    """Write one run's files into an existing ``folder`` (names suffixed with ``tag``)."""
    sfx = f"_{tag}" if tag else ""
    write_text_atomic(folder / f"scenario{sfx}.toml", scenario_to_toml(result.scenario))
    write_text_atomic(
        folder / f"metrics{sfx}.json", json.dumps(_json_ready(result.metrics), indent=2) + "\n"
    )
    flat = flat_metrics(result.metrics)
    write_text_atomic(
        folder / f"metrics{sfx}.csv",
        "metric,value\n" + "".join(f"{k},{v!r}\n" for k, v in flat.items()),
    )
    buf = io.BytesIO()
    np.savez_compressed(buf, t=result.t, data=result.data, labels=np.array(result.labels))
    write_bytes_atomic(folder / f"timeseries{sfx}.npz", buf.getvalue())
    write_text_atomic(folder / f"timeseries{sfx}.csv", timeseries_csv(result, csv_every))
    meta = {
        **result.metadata,
        "status": result.status.value,
        "reason": result.reason,
        "slack_intervals": result.slack_intervals,
    }
    if result.events.shape[0]:
        meta["cable_events"] = cable_events(result.events)
    write_text_atomic(
        folder / f"metadata{sfx}.json", json.dumps(_json_ready(meta), indent=2) + "\n"
    )


def load_timeseries(path: str | Path) -> tuple[NDArray, NDArray, tuple[str, ...]]:
    """Read ``timeseries.npz``: ``(t, data, labels)``."""
    with np.load(path) as z:
        return z["t"], z["data"], tuple(str(s) for s in z["labels"])
