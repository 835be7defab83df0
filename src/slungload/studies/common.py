"""What every study shares: the tracking cost, run summaries, parallel runs, win shares.

The cost (used to tune, and reported by every study as ``cost``)::

    J = sum_{i in x, y, z} ITAE(e_i) + w * sum_{a in alpha, beta} ITAE(a)

with ``ITAE(s) = integral (t - t0) |s(t)| dt`` (trapezoid rule on the recorded
samples), ``e_i = ref_i - pos_i`` in m, the swing angles in rad and the swing
weight ``w`` in m/rad (default 1: one radian of swing costs as much as one metre
of position error; on the paper scenario with its base gains the two sums are
about equal, 21.5 m s^2 and 21.5 rad s^2 for PID). A run that did not complete
costs ``FAILURE_PENALTY * (2 - t_end / duration)``: large and finite, and
smaller the longer the run survived, so the optimiser is still guided towards
stable gains; a run that raised :class:`~slungload.errors.SlungloadError`, or
whose cost is not finite, costs ``2 * FAILURE_PENALTY``.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from slungload.conventions import POSITION_CHANNELS, SWING_CHANNELS
from slungload.errors import ConfigError, SlungloadError
from slungload.metrics import cell_text as fmt
from slungload.metrics import itae
from slungload.studies.work import Work

DEFAULT_SWING_WEIGHT: float = 1.0
"""Weight ``w`` of the swing ITAE in the cost, m/rad."""

FAILURE_PENALTY: float = 1e6
"""Cost of a run that did not complete (scaled by the share of the run not flown)."""

STEADY_WINDOW: float = 10.0
"""Final window over which the steady thrust and tilt of a summary are averaged, s."""

EXTRA_FIGURES = ("steady thrust (N)", "steady pitch (deg)", "steady roll (deg)")
"""Physical figures in every summary that are not 'lower is better' (never compared)."""

NOT_COMPARED = ("status", "reason", *EXTRA_FIGURES)


def _run_ok(result: Any) -> bool:
    ok = getattr(result, "ok", None)
    if ok is not None:
        return bool(ok)
    return getattr(getattr(result, "status", None), "value", None) == "completed"


def tracking_cost(result: Any, swing_weight: float = DEFAULT_SWING_WEIGHT) -> float:
    """The tuning cost ``J`` of one run (see the module docstring).

    Parameters
    ----------
    result : Result
        A run (:class:`slungload.experiment.Result` or anything with ``t``,
        ``status``, ``scenario.duration`` and ``result[name]`` columns).
    swing_weight : float
        ``w``, m/rad.

    Returns
    -------
    float
        ``J`` in m s^2 (finite; failed runs get the penalty).
    """
    t = np.asarray(result.t, dtype=float)
    if not _run_ok(result):
        duration = float(result.scenario.duration)
        t_end = float(t[-1]) if t.size else 0.0
        flown = min(max(t_end / duration, 0.0), 1.0) if duration > 0 else 0.0
        return FAILURE_PENALTY * (2.0 - flown)
    if t.size < 2:
        return 2.0 * FAILURE_PENALTY
    cost = position_itae(result)
    for angle in SWING_CHANNELS:
        cost += swing_weight * itae(t, result[angle])
    return cost if math.isfinite(cost) else 2.0 * FAILURE_PENALTY


def position_itae(result: Any) -> float:
    """``sum_{x,y,z} ITAE(ref - pos)`` of a run, m s^2 (:func:`slungload.metrics.itae`)."""
    t = np.asarray(result.t, dtype=float)
    return sum(itae(t, result[f"{axis}_ref"] - result[axis]) for axis in POSITION_CHANNELS)


def _steady_mean(t: np.ndarray, x: np.ndarray, window: float) -> float:
    if t.size == 0:
        return math.nan
    sel = t >= t[-1] - window
    return float(np.mean(x[sel]))


def headline(result: Any) -> dict[str, float]:
    """Our figures under the paper's names, plus the ones the paper does not report."""
    pm, sm = result.metrics["position"], result.metrics["swing"]
    out: dict[str, float] = {}
    for ax in POSITION_CHANNELS:
        out[f"{ax} settling time (s)"] = pm[ax]["settling_time"]
    for a in SWING_CHANNELS:
        out[f"{a} swing error (deg)"] = math.degrees(sm[a]["peak"])
    for a in SWING_CHANNELS:
        out[f"{a} response time (s)"] = sm[a]["response_time"]
    for a in SWING_CHANNELS:
        out[f"{a} steady swing (deg)"] = math.degrees(sm[a]["steady"])
    for ax in POSITION_CHANNELS:
        out[f"{ax} overshoot (m)"] = pm[ax]["overshoot"]
    for ax in POSITION_CHANNELS:
        out[f"{ax} RMSE (m)"] = pm[ax]["rmse"]
    for ax in POSITION_CHANNELS:
        out[f"{ax} ITAE (m s^2)"] = pm[ax]["itae"]
    eff = result.metrics.get("effort", {})
    for k, v in eff.items():
        out[f"effort {k} (N s)"] = v
    return out


def summarise(result: Any, swing_weight: float = DEFAULT_SWING_WEIGHT) -> dict[str, Any]:
    """One run as a flat row: status, cost, the headline figures and steady thrust and tilt.

    The headline figures are those of :func:`headline` (settling
    times, swing peaks, response times, steady swing, overshoot, RMSE, ITAE, effort;
    lower is better for every one). ``steady thrust (N)`` and ``steady pitch/roll
    (deg)`` are means of ``U1``, ``theta`` and ``phi`` over the final
    :data:`STEADY_WINDOW` s (or the whole run if shorter).
    """
    status = getattr(result.status, "value", str(result.status))
    row: dict[str, Any] = {
        "status": status,
        "reason": getattr(result, "reason", ""),
        "cost": tracking_cost(result, swing_weight),
    }
    metrics = getattr(result, "metrics", None) or {}
    if "position" in metrics and "swing" in metrics:
        row.update(headline(result))
    t = np.asarray(result.t, dtype=float)
    if t.size:
        row["steady thrust (N)"] = _steady_mean(t, result["U1"], STEADY_WINDOW)
        row["steady pitch (deg)"] = math.degrees(_steady_mean(t, result["theta"], STEADY_WINDOW))
        row["steady roll (deg)"] = math.degrees(_steady_mean(t, result["phi"], STEADY_WINDOW))
    return row


Summary = Callable[[Any, float], dict[str, Any]]
"""A function ``summary(result, swing_weight) -> row`` (default :func:`summarise`)."""


def _summary_task(task: tuple[Any, ...]) -> dict[str, Any]:
    runner, scenario, swing_weight, *rest = task  # (runner, scenario, w[, summary])
    summary: Summary = rest[0] if rest else summarise
    try:
        result = runner(scenario)
    except SlungloadError as exc:
        return {"status": "error", "reason": str(exc), "cost": 2.0 * FAILURE_PENALTY}
    return summary(result, swing_weight)


@contextlib.contextmanager
def executor(workers: int, tasks: int) -> Iterator[ProcessPoolExecutor | None]:
    """A process pool of ``min(workers, tasks)`` processes, or None for serial work.

    Its workers ignore Ctrl-C (the parent stops them): :func:`slungload.cluster.local_pool`.
    """
    from slungload.cluster import local_pool

    with local_pool(min(workers, tasks)) as pool:
        yield pool


def progress_bar(total: int, desc: str) -> Any:
    """A tqdm bar with an ETA on stderr when it is a terminal; a silent counter otherwise."""
    import sys

    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="run", disable=not sys.stderr.isatty(),
                dynamic_ncols=True, leave=False)  # fmt: skip


def run_summaries(
    scenarios: Sequence[Any],
    *,
    work: Work | None = None,
    swing_weight: float = DEFAULT_SWING_WEIGHT,
    desc: str = "runs",
    summary: Summary | None = None,
    part: str = "runs",
) -> list[dict[str, Any]]:
    """Run every scenario and return its :func:`summarise` row, in the order given.

    ``summary`` replaces :func:`summarise` (a top-level function, so that it pickles).

    Runs go through :func:`slungload.cluster.iter_unordered`: ``work.workers`` local
    processes, or the Dask cluster at ``work.scheduler`` (``work.runner`` and the
    scenarios must pickle: a top-level function). The rows do not depend on where they
    ran. On a terminal a progress bar with an ETA is shown; ``work.progress`` (if given)
    gets one line per finished run otherwise. With ``work.journal``, each row is kept in
    its ``part`` as its run finishes, and the rows it already holds (an interrupted
    study resumed) are not run again; every row is the one read back from JSON either
    way (:func:`slungload.studies.journal.run_indexed`).
    """
    from slungload.studies.journal import run_indexed

    work = work or Work()
    runner, journal = work.run(), work.journal
    n_workers = work.n_workers
    tasks = [(runner, s, swing_weight, summary or summarise) for s in scenarios]
    rows: list[dict[str, Any]] = [{} for _ in tasks]
    kept = len(journal.done(part)) if journal is not None else 0
    with progress_bar(len(tasks), desc) as bar:
        done = run_indexed(_summary_task, tasks, journal=journal, part=part,
                           workers=n_workers, scheduler=work.scheduler)  # fmt: skip
        for k, (i, row) in enumerate(done, start=1):
            rows[i] = row
            bar.update(1)
            if bar.disable and k > kept:  # no bar: a line per run
                work.say(f"run {k}/{len(tasks)}: {row['status']}, cost {row['cost']:.4g}")
    return rows


def compared_metrics(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The 'lower is better' figures present in ``rows``, in first-seen order."""
    names: list[str] = []
    for row in rows:
        for k in row:
            if k not in NOT_COMPARED and k not in names:
                names.append(k)
    return names


def figure_value(row: Mapping[str, Any], metric: str) -> float:
    """``row[metric]`` for comparisons: inf when the run failed or the figure is missing/NaN."""
    if row.get("status") != "completed":
        return math.inf
    v = row.get(metric)
    if v is None:
        return math.inf
    v = float(v)
    return math.inf if math.isnan(v) else v


def outcome(pid: float, fuzzy: float, margin: float = 0.0) -> str:
    """Which controller's figure is lower: ``"fuzzy"``, ``"pid"`` or ``"tie"``.

    A controller wins when its figure is below the other's by more than ``margin``
    times the larger of the two magnitudes (``margin = 0``: strictly lower wins);
    equal figures, and two infinite ones, tie. A finite figure beats an infinite one.
    """
    if math.isinf(pid) or math.isinf(fuzzy):
        return "tie" if pid == fuzzy else ("fuzzy" if fuzzy < pid else "pid")
    gap = margin * max(abs(pid), abs(fuzzy))
    if fuzzy < pid - gap:
        return "fuzzy"
    if pid < fuzzy - gap:
        return "pid"
    return "tie"


def pairwise(
    pid_row: Mapping[str, Any],
    fuzzy_row: Mapping[str, Any],
    metrics: Sequence[str],
    key: Mapping[str, Any] | None = None,
    margin: float = 0.0,
) -> list[dict[str, Any]]:
    """One row per metric: ``{**key, metric, pid, fuzzy_pid, winner}`` (see :func:`outcome`)."""
    out = []
    for metric in metrics:
        p, f = figure_value(pid_row, metric), figure_value(fuzzy_row, metric)
        out.append({**(key or {}), "metric": metric, "pid": p, "fuzzy_pid": f,
                    "winner": outcome(p, f, margin)})  # fmt: skip
    return out


def check_margin(margin: float) -> float:
    """``margin`` validated: a fraction in [0, 1)."""
    if not (isinstance(margin, int | float) and 0.0 <= margin < 1.0):
        raise ConfigError(f"margin must be a fraction in [0, 1), got {margin!r}")
    return float(margin)


def win_shares(pairs: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    """Per metric: ``n``, ``fuzzy_wins``, ``pid_wins``, ``ties`` and ``share`` = fuzzy_wins / n."""
    out: dict[str, dict[str, float]] = {}
    for p in pairs:
        s = out.setdefault(p["metric"], {"n": 0, "fuzzy_wins": 0, "pid_wins": 0, "ties": 0})
        s["n"] += 1
        s[{"fuzzy": "fuzzy_wins", "pid": "pid_wins", "tie": "ties"}[p["winner"]]] += 1
    for s in out.values():
        s["share"] = s["fuzzy_wins"] / s["n"]
    return out


def _cell(v: Any) -> str:
    if isinstance(v, float):
        from slungload.metrics import format_value

        return format_value(v)  # 6 significant digits, no round-off noise, no -0
    return str(v)


def rows_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """``rows`` as CSV text; the header is the union of the keys in first-seen order."""
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([_cell(r.get(c, "")) for c in cols])
    return buf.getvalue()


def rows_markdown(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A Markdown table of ``columns`` of ``rows``."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r.get(c, "-")) for c in columns) + " |")
    return "\n".join(lines)


def shares_markdown(shares: Mapping[str, Mapping[str, float]]) -> str:
    """Per metric: the share of comparisons fuzzy PID wins, with counts."""
    rows = [
        {"metric": k, "fuzzy PID wins": f"{s['share']:.0%}", "fuzzy": int(s["fuzzy_wins"]),
         "PID": int(s["pid_wins"]), "ties": int(s["ties"]), "n": int(s["n"])}
        for k, s in shares.items()
    ]  # fmt: skip
    return rows_markdown(rows, ("metric", "fuzzy PID wins", "fuzzy", "PID", "ties", "n"))


def update_channels(scenario: Any, updates: Mapping[str, Mapping[str, Any]]) -> Any:
    """A copy of ``scenario`` with fields of some controller channels replaced.

    ``updates`` is ``{channel: {field: value}}``, e.g. ``{"x": {"kp": 3.0}}``; the
    values must already be valid (positive gains and factors).
    """
    ctrl = scenario.controller
    channels = {c: getattr(ctrl, c).model_copy(update=dict(u)) for c, u in updates.items()}
    return scenario.model_copy(update={"controller": ctrl.model_copy(update=channels)})


def revalidated(scenario: Any, overrides: Mapping[str, Any], source: str) -> Any:
    """``scenario`` with nested ``overrides`` merged in and validated again.

    Raises :class:`~slungload.errors.ConfigError` naming ``source`` and the field.
    """
    from slungload.sim.scenario import deep_merge, scenario_from_dict

    data = deep_merge(scenario.to_dict(), overrides)
    return scenario_from_dict(data, source=source, base_dir=scenario.base_dir)
