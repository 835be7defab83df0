"""Cable events on a time axis: slack intervals shaded, snaps as labelled vertical lines.

The hybrid cable (``[cable] model = "hybrid"``) records its events as rows
``(time (s), kind (-1 slack, +1 snap), impulse (N s), separation speed (m/s))``
(:data:`slungload.model.plant.EVENT_COLUMNS`; ``Result.events``). This module reads
those plain arrays: :func:`slack_spans` and :func:`event_summary` say when the
cable was slack and how hard it snapped, :func:`mark_cable_events` draws that on
any matplotlib axis whose x axis is time in seconds.

How rows make intervals: a slack event opens an interval; the snaps that follow
it (a restitution above zero bounces the load: each bounce is a snap after which
the cable is slack again) up to the next slack event close it at the last of
them. A run whose first event is a snap started slack (at ``t_start``); an
interval with no snap after its slack event lasts to ``t_end``. Rows do not say
whether the last snap of a run caught the load for good, so a run that ends while
the load still bounces has its last interval end at its last snap.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "EventSummary",
    "event_summary",
    "mark_cable_events",
    "mark_runs",
    "plotly_shapes",
    "slack_spans",
    "summary_line",
]

SLACK_COLOUR = "tab:orange"
"""Colour of the slack shading and the snap lines unless told otherwise."""

MAX_LABELS = 12
"""At most this many snaps are labelled with their impulse on one axis."""

LABEL_SPACING = 0.06
"""Snap labels closer than this fraction of the axis' time span to the previous label
are left out (the line is still drawn)."""


def _rows(events: ArrayLike | None) -> NDArray[np.float64]:
    """``events`` as a float array of shape (k, 4) (an empty one for None)."""
    if events is None:
        return np.zeros((0, 4))
    a = np.asarray(events, dtype=float)
    if a.size == 0:
        return np.zeros((0, 4))
    if a.ndim != 2 or a.shape[1] < 3:
        raise ValueError(
            "cable events must be rows (time s, kind -1/+1, impulse N s[, speed m/s]), "
            f"got an array of shape {a.shape}"
        )
    return a


def slack_spans(
    events: ArrayLike | None, t_start: float = 0.0, t_end: float | None = None
) -> NDArray[np.float64]:
    """The intervals where the cable was slack, shape (n, 2), s (see the module docstring).

    Parameters
    ----------
    events : array_like, shape (k, 3 or 4), or None
        Event rows, time-ordered: time (s), kind (-1 slack, +1 snap), impulse (N s).
    t_start : float
        Start of the run, s: where an interval opens if the first event is a snap.
    t_end : float, optional
        End of the run, s: where an interval with no snap after it closes (None: at
        its slack event, an interval of length 0).
    """
    rows = _rows(events)
    spans: list[tuple[float, float]] = []
    start: float | None = None
    last_snap: float | None = None
    for t, kind in rows[:, :2]:
        if kind < 0:
            if start is not None:
                spans.append((start, last_snap if last_snap is not None else start))
            start, last_snap = float(t), None
        else:
            if start is None:
                start = float(t_start)
            last_snap = float(t)
    if start is not None:
        if last_snap is not None:
            spans.append((start, last_snap))
        else:
            spans.append((start, start if t_end is None else max(start, float(t_end))))
    return np.array(spans, dtype=float).reshape(-1, 2)


@dataclass(frozen=True)
class EventSummary:
    """How often and how long the cable went slack, and its hardest snap.

    Attributes
    ----------
    slack_intervals : int
        Intervals of :func:`slack_spans`.
    slack_time : float
        Their total length, s.
    snaps : int
        Snap events (every bounce counts).
    largest_impulse : float
        Largest snap impulse, N s (0 without snaps).
    largest_impulse_time : float
        When it happened, s (NaN without snaps).
    """

    slack_intervals: int
    slack_time: float
    snaps: int
    largest_impulse: float
    largest_impulse_time: float


def event_summary(
    events: ArrayLike | None, t_start: float = 0.0, t_end: float | None = None
) -> EventSummary:
    """The :class:`EventSummary` of event rows (arguments as :func:`slack_spans`)."""
    rows = _rows(events)
    spans = slack_spans(rows, t_start, t_end)
    snaps = rows[rows[:, 1] > 0]
    if snaps.shape[0]:
        i = int(np.argmax(snaps[:, 2]))
        big, when = float(snaps[i, 2]), float(snaps[i, 0])
    else:
        big, when = 0.0, float("nan")
    return EventSummary(
        slack_intervals=int(spans.shape[0]),
        slack_time=float(np.sum(spans[:, 1] - spans[:, 0])),
        snaps=int(snaps.shape[0]),
        largest_impulse=big,
        largest_impulse_time=when,
    )


def summary_line(summary: EventSummary) -> str:
    """One line for a run summary (empty when the cable never went slack or snapped)."""
    s = summary
    if s.slack_intervals == 0 and s.snaps == 0:
        return ""
    line = f"cable: slack {s.slack_intervals} interval(s), {s.slack_time:.4g} s in all"
    line += f"; snapped taut {s.snaps} time(s)"
    if s.snaps:
        j, t = s.largest_impulse, s.largest_impulse_time
        line += f", largest impulse {j:.4g} N s at t = {t:.4f} s"
    return line


def mark_cable_events(
    ax: Any,
    events: ArrayLike | None,
    t_start: float = 0.0,
    t_end: float | None = None,
    colour: str = SLACK_COLOUR,
    labels: bool = True,
) -> int:
    """Shade the slack intervals and draw the snaps of ``events`` on the time axis of ``ax``.

    Parameters
    ----------
    ax : matplotlib Axes
        An axis whose x axis is time, s.
    events : array_like, shape (k, 3 or 4), or None
        Event rows (``Result.events``); None or empty draws nothing.
    t_start, t_end : float
        Start and end of the run, s (:func:`slack_spans`); ``t_end`` None: the right
        end of the axis' data limits.
    colour : str
        Colour of the shading and the lines.
    labels : bool
        Write each snap's impulse (N s) at the top of its line, where there is room
        (at most :data:`MAX_LABELS`, none closer than :data:`LABEL_SPACING` of the
        span to the previous one).

    Returns
    -------
    int
        The number of artists added (spans, lines and labels).
    """
    rows = _rows(events)
    if rows.shape[0] == 0:
        return 0
    if t_end is None:
        t_end = float(ax.dataLim.x1) if np.isfinite(ax.dataLim.x1) else None
    added = 0
    for a, b in slack_spans(rows, t_start, t_end):
        ax.axvspan(a, b, color=colour, alpha=0.18, lw=0, zorder=0.5)
        added += 1
    snaps = rows[rows[:, 1] > 0]
    if snaps.shape[0]:
        ax.vlines(snaps[:, 0], 0, 1, transform=ax.get_xaxis_transform(), colors=colour,
                  lw=0.8, ls="--", zorder=0.6)  # fmt: skip
        added += 1
    if labels and snaps.shape[0]:
        lo, hi = ax.get_xlim()
        span = max(hi - lo, 1e-12)
        last = -np.inf
        written = 0
        for t, _, impulse in snaps[:, :3]:
            if written >= MAX_LABELS or not lo <= t <= hi or (t - last) < LABEL_SPACING * span:
                continue
            ax.text(t, 0.98, f"{impulse:.3g} N s", transform=ax.get_xaxis_transform(), rotation=90,
                    ha="right", va="top", fontsize="x-small", color=colour)  # fmt: skip
            last = t
            written += 1
            added += 1
    return added


def mark_runs(axes: Any, runs: Any, colours: Any = None) -> int:
    """Mark each run's cable events on every axis of ``axes`` (the flight figures' call).

    Parameters
    ----------
    axes : iterable of matplotlib Axes
        Time axes (s); the first gets the impulse labels.
    runs : mapping
        ``{label: run}``; a run with a non-empty ``events`` attribute (``Result``)
        is marked from its ``t[0]`` to its ``t[-1]``, others are skipped.
    colours : sequence of str, optional
        One colour per run; None or a single run: :data:`SLACK_COLOUR`.

    Returns
    -------
    int
        Artists added.
    """
    axes = list(np.ravel(np.asarray(axes, dtype=object)))
    added = 0
    for events, t0, t1, colour in _runs_with_events(runs, colours):
        for j, ax in enumerate(axes):
            added += mark_cable_events(ax, events, t0, t1, colour, labels=j == 0)
    return added


def _runs_with_events(runs: Any, colours: Any) -> Iterator[tuple[Any, float, float | None, Any]]:
    """``(events, t_start, t_end, colour)`` of each run of ``runs`` that has cable events."""
    for i, run in enumerate(runs.values()):
        events = getattr(run, "events", None)
        if events is None or np.size(events) == 0:
            continue
        t = np.asarray(run.t, dtype=float)
        t0, t1 = (float(t[0]), float(t[-1])) if t.size else (0.0, None)
        yield events, t0, t1, SLACK_COLOUR if colours is None or len(runs) == 1 else colours[i]


def plotly_shapes(runs: Any, colours: Any = None) -> list[dict[str, Any]]:
    """The cable events of ``runs`` as plotly layout shapes (dicts), for a shared time axis.

    Slack intervals become rectangles and snaps dashed lines over the figure's whole
    height (``yref = "paper"``) at the times of the x axis ``"x"`` (s); pass them as
    ``layout.shapes`` of a figure whose panels share that axis. Arguments as
    :func:`mark_runs` (plotly colour names: ``"tab:"`` prefixes are dropped).
    """
    shapes: list[dict[str, Any]] = []
    for events, t0, t1, colour in _runs_with_events(runs, colours):
        colour = str(colour).removeprefix("tab:")
        rows = _rows(events)
        for a, b in slack_spans(rows, t0, t1):
            shapes.append({"type": "rect", "xref": "x", "yref": "paper", "x0": float(a),
                           "x1": float(b), "y0": 0.0, "y1": 1.0, "fillcolor": colour,
                           "opacity": 0.18, "line": {"width": 0}, "layer": "below"})  # fmt: skip
        for t_snap in rows[rows[:, 1] > 0, 0]:
            shapes.append({"type": "line", "xref": "x", "yref": "paper", "x0": float(t_snap),
                           "x1": float(t_snap), "y0": 0.0, "y1": 1.0,
                           "line": {"color": colour, "width": 1, "dash": "dash"}})  # fmt: skip
    return shapes
