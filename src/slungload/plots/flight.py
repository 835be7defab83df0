"""Figures of closed-loop runs: the paper's Figs. 4-6, fuzzy gains and tracking errors.

Each function takes runs as a mapping ``{name: run}``, where a run is anything
with ``.t`` (s) and ``run[name]`` giving a recorded signal (see
:data:`slungload.sim.simulator.SIGNAL_NAMES`), and ``name`` is what the study
calls the run (a controller kind such as ``"pid"``, or its label). Each run's
legend label and colour come from :mod:`slungload.plots.style`
(:func:`~slungload.plots.style.controller_label`,
:func:`~slungload.plots.style.controller_colour`): the same in every figure. The
desired path is black. Angles are plotted in degrees.

Multi-panel figures take ``fig=None`` (a ``Figure`` or ``SubFigure`` to draw
into) and return the figure. A figure made here (``fig=None``) gets a fixed
layout, margins and gaps in inches (:func:`fixed_layout`), not matplotlib's
constrained layout: these layouts are known in advance, and constrained layout
measured every text of the figure, then drew it twice, which was two thirds of
the time a figure took to save. Sizes follow
:func:`slungload.plots.style.figure_style` (journal column widths, text at the
journal's size, titles off); margins scale with the text.
Figs. 5 and 6 add a panel that zooms on the start-up transient (0-3 s by
default), where the controllers differ most, and, for two runs, a panel of their
difference (drawn on top of each other at the scale of a 60 s run, two
controllers that differ by millimetres cannot be told apart).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from slungload.conventions import (
    INNER_CHANNELS,
    OUTER_CHANNELS,
    POSITION_CHANNELS,
    SWING_CHANNELS,
)
from slungload.plots import events, style
from slungload.plots.style import controller_colour, controller_dash, controller_label, styled

CHANNEL_LABELS = {
    "x": "x",
    "y": "y",
    "z": "z",
    "phi": "roll φ",
    "theta": "pitch θ",
    "psi": "yaw ψ",
    "alpha": "swing α",
    "beta": "swing β",
}
"""Legend names of the control channels (physical meaning plus the paper's symbol)."""

POSITION_LABELS = {
    "x": "x position (m)",
    "y": "y position (m)",
    "z": "altitude z (m)",
}
SWING_LABELS = {
    "alpha": "swing α, y-z plane (deg)",
    "beta": "swing β, towards x (deg)",
}
SHORT_LABELS = {
    "x": "x (m)",
    "y": "y (m)",
    "z": "z (m)",
    "alpha": "α (deg)",
    "beta": "β (deg)",
}
"""y labels of the zoom and difference panels (and of every panel at one column)."""

TRANSIENT = (0.0, 3.0)
"""Default start-up window (s) shown zoomed in Figs. 5 and 6 and in Fig. 4."""

FORMATS = ("png", "pdf", "svg")
"""File formats :func:`save_figure` writes (pdf and svg are vector)."""

NARROW_IN = 5.0
"""Figures narrower than this (inches; one journal column) stack their panels."""


def load_matplotlib() -> None:
    """Import what drawing a figure needs (matplotlib, its Agg backend, 3-D axes).

    The figures import it on first use; a command can call this ahead, in another
    thread while its simulations run, so that drawing does not wait for it.
    """
    import matplotlib.backends.backend_agg
    import matplotlib.figure
    import matplotlib.ticker  # noqa: F401
    import mpl_toolkits.mplot3d  # noqa: F401


def new_figure(**kwargs: Any) -> Any:
    """A ``matplotlib.figure.Figure`` not attached to pyplot (nothing to close)."""
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    return Figure(**kwargs)


def _target(fig: Any, figsize: tuple[float, float]) -> tuple[Any, bool]:
    """``(fig, made)``: the figure given, or a new one without layout engine (made=True)."""
    if fig is None:
        return new_figure(figsize=figsize, layout=None), True
    return fig, False


def fixed_layout(
    fig: Any,
    left: float,
    right: float,
    bottom: float,
    top: float,
    wspace: float = 0.0,
    hspace: float = 0.0,
) -> None:
    """Place the subplot grid of ``fig`` with margins and gaps given in inches.

    Parameters
    ----------
    fig : Figure
        A figure whose axes share one grid (``fig.subplots`` or ``add_subplot``).
    left, right, bottom, top : float
        Margins between the figure edge and the grid of axes, inches.
    wspace, hspace : float
        Gaps between columns and between rows of axes, inches.

    Notes
    -----
    matplotlib takes the gaps as fractions of the mean axes width (height);
    with ``n`` columns in a figure ``W`` wide, an axes is
    ``(W - left - right - (n - 1) wspace) / n`` wide.
    """
    w, h = fig.get_size_inches()
    grid = fig.axes[0].get_subplotspec().get_gridspec()
    nrows, ncols = grid.get_geometry()
    ax_w = (w - left - right - (ncols - 1) * wspace) / ncols
    ax_h = (h - top - bottom - (nrows - 1) * hspace) / nrows
    fig.subplots_adjust(
        left=left / w,
        right=1.0 - right / w,
        bottom=bottom / h,
        top=1.0 - top / h,
        wspace=wspace / ax_w,
        hspace=hspace / ax_h,
    )


def _em() -> float:
    """Margins (inches, set for 10 pt text) times this fit the current style's text."""
    return style.current().em()


def _title(title: Any) -> Any:
    """``title`` unless the style drops titles (:func:`slungload.plots.style.figure_style`)."""
    return title if style.current().titles else None


def _suptitle(fig: Any, title: str, made: bool) -> None:
    """The figure title, 0.12 in below the top edge of a figure made here."""
    if made:
        h = fig.get_size_inches()[1]
        fig.suptitle(title, y=1.0 - 0.12 * _em() / h, va="top")
    else:
        fig.suptitle(title)


def _root(fig: Any) -> Any:
    """The top-level ``Figure`` of a figure or subfigure."""
    return getattr(fig, "figure", None) or fig


def run_colour(name: str) -> str:
    """The colour of the run named ``name`` (:func:`slungload.plots.style.controller_colour`)."""
    return controller_colour(name)


def run_colours(runs: Mapping[str, Any]) -> list[str]:
    """:func:`run_colour` of each run of ``runs``, in order."""
    return [run_colour(k) for k in runs]


def _line_height_in() -> float:
    """Height of one line of legend text, inches."""
    return 1.45 * style.current().font("small") / 72.0


def _legend_rows(labels: Sequence[str], width_in: float) -> int:
    """Rows a legend of ``labels`` needs across ``width_in`` inches (entries side by side)."""
    fs = style.current().font("small")
    entry = max((len(s) for s in labels), default=1) * 0.55 * fs / 72.0 + 0.45
    per_row = max(1, int(width_in // entry))
    return math.ceil(len(labels) / per_row)


def _legend_below(fig: Any, axes: Any, width_in: float) -> float:
    """A figure legend of ``axes``' lines along the bottom edge; returns the height it takes, in."""
    handles, labels = axes.get_legend_handles_labels()
    if not labels:
        return 0.0
    rows = _legend_rows(labels, width_in)
    ncol = math.ceil(len(labels) / rows)
    h = fig.get_size_inches()[1]
    fig.legend(handles, labels, loc="lower center", ncol=ncol, frameon=False,
               bbox_to_anchor=(0.5, 0.02 / h), borderaxespad=0.0, columnspacing=1.2,
               handlelength=1.8, fontsize=style.current().font("small"))  # fmt: skip
    return rows * _line_height_in() + 0.08


def _plot_run(ax: Any, name: str, x: Any, y: Any, **kw: Any) -> Any:
    """Draw run ``name``'s line in its colour, dash and label."""
    kw.setdefault("lw", 1.0)
    return ax.plot(x, y, color=controller_colour(name), ls=controller_dash(name),
                   label=controller_label(name), **kw)  # fmt: skip


@styled
def trajectory_views(
    runs: Mapping[str, Any],
    fig: Any = None,
    transient: tuple[float, float] = TRANSIENT,
    title: str | None = "Spatial trajectory",
) -> Any:
    """The paper's Fig. 4 as a reader can read it: top view, start-up, load under the UAV.

    Three panels, equal scales on both axes: (a) the top view of the desired path
    (black, dashed) and each run's UAV path over the whole run; (b) the same over
    the start-up window, where the controllers differ, each start marked; (c) the
    load's path relative to the UAV, ``(x_load - x, y_load - y)`` (cm), the swing
    seen from above (the cross is the load hanging straight down). Altitude
    against time is Fig. 5.

    Parameters
    ----------
    runs : mapping
        ``{name: run}`` with the ``x, y`` (m), ``x_ref, y_ref`` and ``x_load, y_load``
        signals.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.
    transient : (float, float)
        The start-up window (s) of panel (b).
    title : str or None
        Figure title.
    """
    s = style.current()
    narrow = s.width is not None and s.width < NARROW_IN
    ncols = 2 if narrow else 3
    nrows = 2 if narrow else 1
    em = _em()
    left, right, wspace, hspace = 0.7 * em, 0.15 * em, 0.75 * em, 0.75 * em
    top = (0.45 if _title(title) else 0.15) * em + 0.25 * em  # panel titles
    legend_h = 2 * _line_height_in() + 0.1 if narrow else _line_height_in() + 0.1

    def height(w: float) -> float:
        side = (w - left - right - (ncols - 1) * wspace) / ncols
        return top + nrows * side + (nrows - 1) * hspace + 0.5 * em + legend_h

    fig, made = _target(fig, s.size((10.5, 4.4), height))
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    first = next(iter(runs.values()))
    ax_top, ax_start, ax_rel = axes[0], axes[1], axes[2]
    for ax in (ax_top, ax_start):
        ax.plot(first["x_ref"], first["y_ref"], color="black", lw=1.0, ls=(0, (4, 3)),
                label="desired", zorder=3)  # fmt: skip
    t_lo, t_hi = transient
    for name, r in runs.items():
        t = np.asarray(r.t)
        _plot_run(ax_top, name, r["x"], r["y"], lw=0.9)
        sel = (t >= t_lo) & (t <= t_hi)
        _plot_run(ax_start, name, np.asarray(r["x"])[sel], np.asarray(r["y"])[sel], lw=1.0)
        ax_start.plot(r["x"][0], r["y"][0], "o", ms=3.5, color=controller_colour(name))
        dx = 100.0 * (np.asarray(r["x_load"]) - np.asarray(r["x"]))
        dy = 100.0 * (np.asarray(r["y_load"]) - np.asarray(r["y"]))
        ax_rel.plot(dx, dy, color=controller_colour(name), ls=controller_dash(name), lw=0.7)
    sel = (np.asarray(first.t) >= t_lo) & (np.asarray(first.t) <= t_hi)
    ax_start.set_xlim(*_span(np.concatenate([np.asarray(r["x"])[sel] for r in runs.values()]
                                            + [np.asarray(first["x_ref"])[sel]])))  # fmt: skip
    ax_start.set_ylim(*_span(np.concatenate([np.asarray(r["y"])[sel] for r in runs.values()]
                                            + [np.asarray(first["y_ref"])[sel]])))  # fmt: skip
    ax_rel.plot(0.0, 0.0, "+", color="black", ms=7, mew=1.0)
    t_end = float(np.asarray(first.t)[-1])
    heads = (f"top view, 0-{t_end:g} s", f"start-up, {t_lo:g}-{t_hi:g} s", "load under the UAV")
    for ax, head in zip((ax_top, ax_start, ax_rel), heads, strict=True):
        ax.set_title(head, fontsize=s.font("normal"))
        # the start-up keeps its limits (the window's samples): its box gives way instead
        ax.set_aspect("equal", adjustable="box" if ax is ax_start else "datalim")
        ax.grid(True, alpha=0.3)
        ax.locator_params(nbins=4)
    for ax in (ax_top, ax_start):
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    ax_rel.set_xlabel("x_load - x (cm)")
    ax_rel.set_ylabel("y_load - y (cm)")
    if narrow:
        axes[3].set_visible(False)
    if _title(title):
        _suptitle(fig, str(title), made)
    if made:
        w = fig.get_size_inches()[0]
        below = _legend_below(fig, ax_top, w - 0.2)
        fixed_layout(fig, left, right, 0.5 * em + below, top, wspace=wspace, hspace=hspace)
    else:
        ax_top.legend(loc="best", fontsize=s.font("small"))
    return fig


def _span(v: np.ndarray, pad: float = 0.08) -> tuple[float, float]:
    """Limits around the finite values of ``v`` with ``pad`` of their range on each side."""
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (-1.0, 1.0)
    lo, hi = float(v.min()), float(v.max())
    d = (hi - lo) * pad if hi > lo else max(abs(hi), 0.01) * 0.1
    return (lo - d, hi + d)


def _time_panels(
    fig: Any,
    rows: int,
    transient: tuple[float, float] | None,
) -> tuple[list[Any], list[Any]]:
    """Rows of (full run, zoomed start-up) axes; the zoom column is empty without transient."""
    if transient is None:
        axes = fig.subplots(rows, 1, sharex=True, squeeze=False)
        return [a[0] for a in axes], []
    axes = fig.subplots(
        rows, 2, sharex="col", squeeze=False, gridspec_kw={"width_ratios": (3.0, 1.3)}
    )
    return [a[0] for a in axes], [a[1] for a in axes]


def _zoom_limits(ax: Any, lines: list[tuple[np.ndarray, np.ndarray]], window: tuple) -> None:
    """Fit the y range of ``ax`` to the samples of ``lines`` inside the time ``window``."""
    lo, hi = np.inf, -np.inf
    for t, y in lines:
        sel = (t >= window[0]) & (t <= window[1]) & np.isfinite(y)
        if np.any(sel):
            lo, hi = min(lo, float(np.min(y[sel]))), max(hi, float(np.max(y[sel])))
    if np.isfinite(lo):
        pad = 0.06 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(*window)


DIFFERENCE_STYLES = ("-", "--", ":")
"""Dash of each signal in the difference panel (black: not a run's colour)."""


def difference(a: Any, b: Any, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(t, b[name] - a[name])`` on ``a``'s time grid (``b`` interpolated if the grids differ)."""
    ta, tb = np.asarray(a.t, dtype=float), np.asarray(b.t, dtype=float)
    va, vb = np.asarray(a[name], dtype=float), np.asarray(b[name], dtype=float)
    if ta.shape != tb.shape or not np.array_equal(ta, tb):
        vb = np.interp(ta, tb, vb)
    return ta, vb - va


def _response_figure(
    runs: Mapping[str, Any],
    series: Mapping[str, tuple[str, Any]],
    reference: bool,
    fig: Any,
    screen_width: float,
    transient: tuple[float, float] | None,
    title: str | None,
    show_difference: bool | None,
) -> Any:
    s = style.current()
    title = _title(title)
    names = tuple(series)
    diff = len(runs) == 2 if show_difference is None else bool(show_difference and len(runs) == 2)
    nrows = len(names) + int(diff)
    narrow = s.width is not None and s.width < NARROW_IN
    em = _em()
    left, right, wspace, hspace = 0.85 * em, 0.15 * em, 0.75 * em, 0.2 * em
    row_h = 0.95 if narrow else (1.25 if s.journal else 1.75)
    top = (0.4 * em if title else 0.1 * em) + (0.25 * em if transient is not None else 0.0)
    labels = [controller_label(k) for k in runs] + (["desired"] if reference else [])
    width = s.width if s.width is not None else screen_width
    legend_h = _legend_rows(labels, width - 0.2) * _line_height_in() + 0.08
    bottom = 0.5 * em + legend_h
    height = top + bottom + nrows * row_h + (nrows - 1) * hspace
    fig, made = _target(fig, (width, height))
    full, zoom = _time_panels(fig, nrows, transient)
    first = next(iter(runs.values()))
    short = narrow or not made
    for row, name in enumerate(names):
        ylabel, convert = series[name]
        drawn: list[tuple[np.ndarray, np.ndarray]] = []
        targets = [full[row], *([zoom[row]] if zoom else [])]
        for ax in targets:
            if reference:
                ax.plot(first.t, convert(first[f"{name}_ref"]), color="black", lw=1.3,
                        label="desired")  # fmt: skip
            for k, r in runs.items():
                _plot_run(ax, k, r.t, convert(r[name]))
            ax.grid(True, alpha=0.3)
        if zoom and transient is not None:
            if reference:
                drawn.append((first.t, convert(first[f"{name}_ref"])))
            drawn += [(r.t, convert(r[name])) for r in runs.values()]
            _zoom_limits(zoom[row], drawn, transient)
            full[row].axvspan(*transient, color="0.85", alpha=0.5, lw=0, zorder=0)
            zoom[row].set_ylabel(SHORT_LABELS.get(name, ylabel))
        full[row].set_ylabel(SHORT_LABELS.get(name, ylabel) if short else ylabel)
    if diff:
        (ka, a), (kb, b) = runs.items()
        unit = series[names[0]][0].rpartition("(")[2].rstrip(")")
        targets = [full[-1], *([zoom[-1]] if zoom else [])]
        lines = []
        for j, name in enumerate(names):
            t, d = difference(a, b, name)
            d = series[name][1](d)
            lines.append((t, d))
            for ax in targets:
                ax.plot(t, d, color="black", lw=0.9, ls=DIFFERENCE_STYLES[j % 3],
                        label=SHORT_LABELS.get(name, name).partition(" ")[0])  # fmt: skip
        for ax in targets:
            ax.axhline(0.0, color="0.5", lw=0.6)
            ax.grid(True, alpha=0.3)
        if zoom and transient is not None:
            _zoom_limits(zoom[-1], lines, transient)
            full[-1].axvspan(*transient, color="0.85", alpha=0.5, lw=0, zorder=0)
            zoom[-1].set_ylabel(f"Δ ({unit})")
        what = f"{controller_label(kb)} - {controller_label(ka)}"
        if short:  # narrow: the label says what is subtracted, the legend only the signals
            full[-1].set_ylabel(f"{what} ({unit})")
            full[-1].legend(loc="best", ncol=len(names), fontsize=s.font("small"),
                            handlelength=1.6, columnspacing=0.8, borderpad=0.3)  # fmt: skip
        else:
            full[-1].set_ylabel(f"difference Δ ({unit})")
            full[-1].legend(loc="upper right", ncol=len(names), fontsize=s.font("small"),
                            title=f"Δ = {what}", title_fontsize=s.font("small"))  # fmt: skip
    colours = run_colours(runs)
    panels = [*full, *zoom]
    events.mark_runs(panels[: len(names)] + zoom[: len(names)], runs, colours)
    full[-1].set_xlabel("time t (s)")
    if zoom and transient is not None:
        zoom[0].set_title(f"start-up, {transient[0]:g}-{transient[1]:g} s",
                          fontsize=s.font("normal"))  # fmt: skip
        zoom[-1].set_xlabel("time t (s)")
    if title:
        _suptitle(fig, title, made)
    if made:
        below = _legend_below(fig, full[0], width - 0.2)
        fixed_layout(fig, left, right, 0.5 * em + below, top, wspace=wspace, hspace=hspace)
    else:
        full[0].legend(loc="best", fontsize=s.font("small"))
    return fig


def _identity(v: np.ndarray) -> np.ndarray:
    return v


@styled
def position_responses(
    runs: Mapping[str, Any],
    fig: Any = None,
    transient: tuple[float, float] | None = TRANSIENT,
    title: str | None = "UAV position response",
    show_difference: bool | None = None,
) -> Any:
    """The paper's Fig. 5: x, y, z (m) against time; desired black, one colour per run.

    Parameters
    ----------
    runs : mapping
        ``{name: run}``.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.
    transient : (float, float) or None
        Time window (s) of the zoomed start-up column; None for no zoom.
    title : str or None
        Figure title; None for none (a caption in the paper instead).
    show_difference : bool or None
        A last panel with the second run minus the first, per signal (m); None:
        when there are exactly two runs.
    """
    series = {n: (POSITION_LABELS[n], _identity) for n in POSITION_CHANNELS}
    return _response_figure(runs, series, True, fig, 9.0, transient, title, show_difference)


@styled
def swing_responses(
    runs: Mapping[str, Any],
    fig: Any = None,
    transient: tuple[float, float] | None = TRANSIENT,
    title: str | None = "Load swing angles",
    show_difference: bool | None = None,
) -> Any:
    """The paper's Fig. 6: swing angles alpha and beta (deg) against time, one colour per run.

    Parameters are those of :func:`position_responses` (the difference in degrees).
    """
    series = {n: (SWING_LABELS[n], np.degrees) for n in SWING_CHANNELS}
    return _response_figure(runs, series, False, fig, 9.0, transient, title, show_difference)


@styled
def tracking_errors(
    runs: Mapping[str, Any], fig: Any = None, title: str | None = "Tracking errors"
) -> Any:
    """Tracking errors ``reference - position`` (m) per axis, symmetric log scale, per run."""
    s = style.current()
    title = _title(title)
    em = _em()
    width = s.width if s.width is not None else 8.0
    labels = [controller_label(k) for k in runs]
    legend_h = _legend_rows(labels, width - 0.2) * _line_height_in() + 0.08
    row_h = 1.3 if (s.width is not None and s.width < NARROW_IN) else 1.9
    top = (0.5 if title else 0.15) * em
    bottom = 0.55 * em + legend_h
    fig, made = _target(fig, (width, top + bottom + 3 * row_h + 2 * 0.2 * em))
    axes = fig.subplots(3, 1, sharex=True)
    for ax, name in zip(axes, POSITION_CHANNELS, strict=True):
        for k, r in runs.items():
            _plot_run(ax, k, r.t, r[f"{name}_ref"] - r[name], lw=0.9)
        ax.set_ylabel(f"{name}_ref - {name} (m)")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.grid(True, alpha=0.3)
    events.mark_runs(axes, runs, run_colours(runs))  # slack shaded, snaps (plots/events.py)
    axes[-1].set_xlabel("time t (s)")
    if title:
        _suptitle(fig, f"{title} (symmetric log scale, linear within ±1 mm)", made)
    if made:
        below = _legend_below(fig, axes[0], width - 0.2)
        fixed_layout(fig, 1.0 * em, 0.15 * em, 0.55 * em + below, top, hspace=0.2 * em)
    else:
        axes[0].legend(loc="best", fontsize=s.font("small"))
    return fig


GAIN_STYLES = {
    "x": ("tab:blue", "-"),
    "y": ("tab:orange", "-"),
    "z": ("tab:green", "-"),
    "phi": ("tab:red", "--"),
    "theta": ("tab:purple", "--"),
    "psi": ("tab:brown", ":"),
    "alpha": ("tab:pink", "-."),
    "beta": ("tab:gray", "-."),
}
"""Colour and dash per channel in :func:`fuzzy_gains` (told apart without colour too)."""
GAIN_GROUPS = ("position and swing channels", "attitude channels")
GAIN_GROUP_CHANNELS = (OUTER_CHANNELS, INNER_CHANNELS)


def gain_panels(
    base_gains: Mapping[str, tuple[float, float, float]],
) -> list[tuple[int, int, list[str]]]:
    """The panels :func:`fuzzy_gains` draws: ``(group, gain index, channels)`` with data.

    A panel exists for a group (:data:`GAIN_GROUPS`) and a gain (0 Kp, 1 Ki, 2 Kd)
    when at least one of the group's channels has a base gain above 0.
    """
    out = []
    for g, group in enumerate(GAIN_GROUP_CHANNELS):
        for j in range(3):
            chans = [c for c in group if base_gains.get(c, (0.0, 0.0, 0.0))[j] > 0]
            if chans:
                out.append((g, j, chans))
    return out


@styled
def fuzzy_gains(
    run: Any,
    base_gains: Mapping[str, tuple[float, float, float]],
    fig: Any = None,
    title: str | None = "Fuzzy-corrected gains relative to the base gains",
) -> Any:
    """Gains ``K / K0`` of each channel over time (the fuzzy tuner's corrections).

    Parameters
    ----------
    run
        A run with the ``kp_<channel>``, ``ki_<channel>``, ``kd_<channel>`` signals.
    base_gains : mapping
        ``{channel: (kp0, ki0, kd0)}``; channels whose base gain is 0 are skipped,
        and a panel none of whose channels has data is not drawn (:func:`gain_panels`).
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.
    title : str or None
        Figure title.

    Notes
    -----
    The attitude gains chatter from one sample to the next (the yaw gain by about
    +-0.6 % at the sampling rate); drawn sample by sample such a trace paints a
    solid band over the others. Each trace is therefore drawn as its mean over
    short windows (line) and its min-max range within each window (shaded, see
    :func:`envelope`), the attitude channels in their own column (one column under
    the other at one journal column), each with its own dash, the busiest lowest.
    """
    s = style.current()
    title = _title(title)
    panels = gain_panels(base_gains)
    if not panels:
        raise ValueError("fuzzy_gains: no channel has a base gain above 0")
    narrow = s.width is not None and s.width < NARROW_IN
    em = _em()
    if narrow:
        slots = [(i, 0) for i in range(len(panels))]
        nrows, ncols = len(panels), 1
    else:  # a row per gain (Kp, Ki, Kd) that some channel has, a column per group
        gains = sorted({j for _, j, _ in panels})
        groups = sorted({g for g, _, _ in panels})
        nrows, ncols = len(gains), len(groups)
        slots = [(gains.index(j), groups.index(g)) for g, j, _ in panels]
    width = s.width if s.width is not None else 10.0
    row_h = 0.95 if narrow else (1.3 if s.journal else 2.0)
    top = (0.75 if title else 0.4) * em if ncols == 2 else (0.5 if title else 0.15) * em
    hspace = (0.3 if ncols == 2 else 0.2) * em
    fig, made = _target(fig, (width, top + 0.55 * em + nrows * row_h + (nrows - 1) * hspace))
    grid = fig.subplots(nrows, ncols, sharex=True, squeeze=False)
    used = set(slots)
    for r in range(nrows):
        for c in range(ncols):
            if (r, c) not in used:
                grid[r][c].set_visible(False)
    drawn = []
    for (g, j, chans), (r, c) in zip(panels, slots, strict=True):
        ax = grid[r][c]
        k = ("kp", "ki", "kd")[j]
        traces = []
        for ch in chans:
            ratio = run[f"{k}_{ch}"] / base_gains[ch][j]
            traces.append((float(np.sum(np.abs(np.diff(ratio)))), ch, ratio))
        # the busiest trace lowest, so it cannot hide the calmer ones
        rank = {ch: i for i, (_, ch, _) in enumerate(sorted(traces, key=lambda v: -v[0]))}
        for _, ch, ratio in traces:
            colour, dash = GAIN_STYLES[ch]
            tm, lo, hi, mean = envelope(run.t, ratio)
            z = 2 + rank[ch] / 10
            ax.fill_between(tm, lo, hi, color=colour, alpha=0.25, lw=0, zorder=z)
            ax.plot(tm, mean, color=colour, ls=dash, lw=0.9, label=CHANNEL_LABELS[ch],
                    zorder=z)  # fmt: skip
        sym = f"{k[0].upper()}{k[1]}"
        ax.set_ylabel(f"{sym} / {sym}0 (-)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=s.font("tiny"), ncol=len(traces),
                  handlelength=1.5, columnspacing=0.8)  # fmt: skip
        if ncols == 2 and r == 0:
            ax.set_title(GAIN_GROUPS[g], fontsize=s.font("normal"))
        drawn.append(ax)
    for c in range(ncols):
        column = [grid[r][c] for r in range(nrows) if (r, c) in used]
        column[-1].set_xlabel("time t (s)")
        column[-1].xaxis.set_tick_params(labelbottom=True)
    events.mark_runs(drawn, {"run": run})  # slack shaded, snaps (plots/events.py)
    if title:
        _suptitle(fig, title, made)
    if made:
        wspace = 0.95 * em
        fixed_layout(fig, 0.85 * em, 0.15 * em, 0.55 * em, top, wspace=wspace, hspace=hspace)
    return fig


def envelope(
    t: np.ndarray, y: np.ndarray, windows: int = 600
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Window-wise time, minimum, maximum and mean of ``y(t)`` over ``windows`` equal slices.

    Shorter signals are returned as they are (min = max = mean = y).

    Returns
    -------
    t_mid, lo, hi, mean : ndarray, shape (min(windows, N),)
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.size <= windows:
        return t, y, y, y
    starts = np.linspace(0, t.size, windows + 1).astype(int)[:-1]
    ends = np.append(starts[1:], t.size)
    return (
        0.5 * (t[starts] + t[ends - 1]),
        np.minimum.reduceat(y, starts),
        np.maximum.reduceat(y, starts),
        np.add.reduceat(y, starts) / (ends - starts),
    )


def figure_bytes(fig: Any, fmt: str = "png", dpi: float = 150.0) -> bytes:
    """Render ``fig`` as ``fmt`` (png, pdf or svg); ``dpi`` sets the resolution of PNG.

    PDF and SVG are vector (text kept as text in SVG, fonts embedded as Type 42 in
    PDF); ``dpi`` then only applies to rasterised parts such as 3-D surfaces.
    """
    import io

    if fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    import matplotlib

    buf = io.BytesIO()
    rc: dict[str, Any] = {"svg.fonttype": "none", "pdf.fonttype": 42, "svg.hashsalt": "slungload"}
    with matplotlib.rc_context(rc):  # type: ignore[arg-type]
        _root(fig).savefig(buf, format=fmt, dpi=dpi, metadata=_metadata(fmt))
    return buf.getvalue()


def _metadata(fmt: str) -> dict[str, Any]:
    # no creation date: the same run gives the same file, bit for bit
    if fmt == "pdf":
        return {"CreationDate": None}
    if fmt == "svg":
        return {"Date": None}
    if fmt == "png":
        return {"Software": None}
    return {}


DEFAULT_DPI = 150.0
"""Resolution of saved figures unless told otherwise, dots per inch."""

_OUTPUT: contextvars.ContextVar[tuple[str | None, float | None]] = contextvars.ContextVar(
    "slungload_figure_output", default=(None, None)
)


@contextlib.contextmanager
def figure_output(fmt: str | None = None, dpi: float | None = None) -> Iterator[None]:
    """Within this block, :func:`save_figure` writes ``fmt`` files at ``dpi``.

    The commands use it so that every figure a study writes (``fig5_position.png``
    ...) comes out as ``fig5_position.pdf`` with ``--format pdf``, without each
    writer taking format arguments.

    Parameters
    ----------
    fmt : {"png", "pdf", "svg"}, optional
        File format (the suffix of each saved file is replaced); None keeps the suffix.
    dpi : float, optional
        Resolution, dots per inch; None keeps :data:`DEFAULT_DPI`.
    """
    if fmt is not None and fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if dpi is not None and not dpi > 0:
        raise ValueError(f"dpi must be > 0, got {dpi!r}")
    token = _OUTPUT.set((fmt, dpi))
    try:
        yield
    finally:
        _OUTPUT.reset(token)


def save_figure(fig: Any, path: Any, dpi: float | None = None, fmt: str | None = None) -> Path:
    """Save ``fig`` to ``path`` atomically (temporary file, then rename); return the path.

    Parameters
    ----------
    fig : Figure
    path : str or Path
        Target file; its suffix gives the format unless ``fmt`` (or an enclosing
        :func:`figure_output`) sets one, which then replaces the suffix.
    dpi : float, optional
        Resolution, dots per inch (PNG; rasterised parts of PDF/SVG); default from
        :func:`figure_output`, else :data:`DEFAULT_DPI`.
    fmt : {"png", "pdf", "svg"}, optional
        File format.
    """
    from slungload._io import write_bytes_atomic

    ctx_fmt, ctx_dpi = _OUTPUT.get()
    path = Path(path)
    fmt = fmt or ctx_fmt or path.suffix.lstrip(".").lower() or "png"
    path = path.with_suffix(f".{fmt}")
    write_bytes_atomic(path, figure_bytes(fig, fmt, dpi or ctx_dpi or DEFAULT_DPI))
    return path
