"""Figures of the studies: tuning convergence, share heat maps, sweeps.

These functions draw the arrays they are given; building those arrays from a
study lives with the studies (:mod:`slungload.studies.figures`). Each controller
has its colour and label of every figure (:mod:`slungload.plots.style`; in the
share heat maps, red cells are where fuzzy PID wins, blue where PID wins). Sizes
follow :func:`slungload.plots.style.figure_style`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from slungload.plots import style
from slungload.plots.flight import new_figure
from slungload.plots.style import controller_colour, controller_label, styled


def _axes(ax: Any, figsize: tuple[float, float], aspect: float = 0.68) -> tuple[Any, Any]:
    """A new figure and its one axes, or ``ax`` and its figure.

    ``figsize`` at screen size; at a journal width, ``aspect`` = height / width.
    """
    if ax is None:
        fig = new_figure(figsize=style.current().size(figsize, lambda w: aspect * w))
        return fig, fig.add_subplot()
    return ax.figure, ax


def _short_cost(label: str) -> str:
    """``label`` without its definition in a narrow figure: ``cost J (m s²)``."""
    s = style.current()
    if s.width is None or s.width >= 5.0 or " = " not in label:
        return label
    name, _, rest = label.partition(" = ")
    unit = rest[rest.rfind(" (") :] if rest.endswith(")") and " (" in rest else ""
    return f"{name}{unit}"


@styled
def tuning_history(histories: Mapping[str, Any], ax: Any = None) -> Any:
    """Best cost so far against the number of simulations, one line per tuned controller.

    Parameters
    ----------
    histories : mapping
        ``{controller kind: costs in evaluation order}`` (a sequence of float, or an
        object with a ``history`` attribute such as a tuning result).
    ax : Axes, optional
        Where to draw; a new figure when None.
    """
    fig, ax = _axes(ax, (6.5, 4.0))
    for kind, res in histories.items():
        h = np.asarray(getattr(res, "history", res), dtype=float)
        n = np.arange(1, h.size + 1)
        colour = controller_colour(kind)
        ax.plot(n, np.minimum.accumulate(h), color=colour, label=f"{controller_label(kind)}: best")
        ax.plot(n, h, ".", color=colour, alpha=0.25, ms=3)
    ax.set_yscale("log")
    ax.set_xlabel("simulations")
    ax.set_ylabel(_short_cost("cost J = ITAE + w ITAE swing (m s²)"))
    if style.current().titles:
        ax.set_title("Tuning: same optimiser, budget and cost")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


@styled
def share_heatmap(
    values: np.ndarray,
    rows: Sequence[str],
    columns: Sequence[str],
    title: str | None,
    ax: Any = None,
    colorbar_label: str = "share where fuzzy PID beats PID",
) -> Any:
    """A heat map of shares in [0, 1] (``values`` shape ``(len(rows), len(columns))``).

    Each cell is written as a percentage; NaN cells (no data) are left blank.
    """
    values = np.asarray(values, dtype=float)
    if values.shape != (len(rows), len(columns)):
        raise ValueError(f"values has shape {values.shape}, expected ({len(rows)}, {len(columns)})")
    longest_row = max((len(r) for r in rows), default=0)
    longest_col = max((len(c) for c in columns), default=0)  # column labels stand upright
    size = (1.6 + 0.075 * longest_row + 0.62 * len(columns), 1.2 + 0.34 * len(rows)
            + 0.075 * longest_col)  # fmt: skip
    fig, ax = _axes(ax, size, aspect=size[1] / size[0])
    im = ax.imshow(values, cmap="RdBu_r", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(range(len(columns)), columns, rotation=90)
    ax.set_yticks(range(len(rows)), rows)
    tiny = style.current().font("tiny")
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            v = values[i, j]
            if np.isfinite(v):
                ax.text(j, i, f"{v:.0%}", ha="center", va="center", fontsize=tiny,
                        color="white" if abs(v - 0.5) > 0.35 else "black")  # fmt: skip
    if title and style.current().titles:
        ax.set_title(title)
    fig.colorbar(im, ax=ax, label=colorbar_label, shrink=0.8)
    return fig


@styled
def sweep_scatter(
    x: np.ndarray,
    y: np.ndarray,
    xlabel: str,
    ylabel: str,
    failed: np.ndarray | None = None,
    ax: Any = None,
    title: str | None = None,
) -> Any:
    """A metric (y) against one swept parameter (x): one dot per run, failed runs as crosses.

    Parameters
    ----------
    x, y : ndarray, shape (N,)
        Parameter and metric of each run (units in the labels).
    xlabel, ylabel : str
        Axis labels with units.
    failed : ndarray of bool, shape (N,), optional
        Runs that did not complete, drawn as crosses at the bottom of the axis.
    ax : Axes, optional
        Where to draw; a new figure when None.
    title : str, optional
    """
    fig, ax = _axes(ax, (6.5, 4.2))
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    bad = np.zeros(x.shape, bool) if failed is None else np.asarray(failed, bool)
    good = ~bad & np.isfinite(y)
    ax.plot(x[good], y[good], "o", ms=3.5, alpha=0.6, color="tab:blue", label="completed")
    if np.any(bad):
        floor = np.nanmin(y[good]) if np.any(good) else 0.0
        ax.plot(x[bad], np.full(int(bad.sum()), floor), "x", color="tab:red", label="failed")
        ax.legend(fontsize=style.current().font("small"))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if title and style.current().titles:
        ax.set_title(title)
    return fig


@styled
def sweep_heatmap(
    grid: np.ndarray,
    x_levels: Sequence[float],
    y_levels: Sequence[float],
    xlabel: str,
    ylabel: str,
    zlabel: str,
    ax: Any = None,
    title: str | None = None,
) -> Any:
    """A metric over two swept parameters on a grid (mean over runs that share a cell).

    Parameters
    ----------
    grid : ndarray, shape (len(y_levels), len(x_levels))
        The metric per cell; NaN where no run completed.
    x_levels, y_levels : sequence of float
        The parameter levels along the columns and rows.
    xlabel, ylabel, zlabel : str
        Labels (with units) of the two parameters and of the metric.
    ax : Axes, optional
        Where to draw; a new figure when None.
    title : str, optional
    """
    grid = np.asarray(grid, dtype=float)
    size = (2.8 + 0.55 * len(x_levels), 1.8 + 0.4 * len(y_levels))
    fig, ax = _axes(ax, size, aspect=min(1.0, size[1] / size[0]))
    tiny = style.current().font("tiny")
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(x_levels)), [f"{v:.3g}" for v in x_levels], rotation=90)
    ax.set_yticks(range(len(y_levels)), [f"{v:.3g}" for v in y_levels])
    finite = grid[np.isfinite(grid)]
    mid = 0.5 * (finite.min() + finite.max()) if finite.size else 0.0
    for i in range(grid.shape[0]):
        for j in range(grid.shape[1]):
            v = grid[i, j]
            txt = "-" if not np.isfinite(v) else f"{v:.3g}"
            ax.text(j, i, txt, ha="center", va="center", fontsize=tiny,
                    color="black" if np.isfinite(v) and v > mid else "white")  # fmt: skip
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title and style.current().titles:
        ax.set_title(title)
    fig.colorbar(im, ax=ax, label=zlabel, shrink=0.8)
    return fig


@styled
def cost_strip(
    costs: Mapping[str, np.ndarray],
    failures: Mapping[str, int] | None = None,
    ax: Any = None,
    title: str | None = None,
    ylabel: str = "cost J = ITAE + w ITAE swing (m s²)",
) -> Any:
    """One box per controller with every run's cost drawn over it as a dot.

    Parameters
    ----------
    costs : mapping
        ``{label: costs}``, each a 1-D array of the completed runs' costs (m s²), one
        per condition; the boxes appear in the mapping's order.
    failures : mapping, optional
        ``{label: count}`` of runs that did not complete (not drawn; the count is
        added to the tick label).
    ax : Axes, optional
        Where to draw; a new figure when None.
    title : str, optional
    ylabel : str
        Label of the cost axis, with its unit.

    Notes
    -----
    The dots are spread across each box by their rank (no random jitter), so the
    figure is the same on every call. The cost axis is logarithmic when the costs
    span more than a factor of 20.
    """
    labels = list(costs)
    fig, ax = _axes(ax, (max(4.5, 1.8 + 1.1 * len(labels)), 4.2))
    data = [np.asarray(costs[k], dtype=float) for k in labels]
    data = [d[np.isfinite(d)] for d in data]
    shown = [i for i, d in enumerate(data) if d.size]
    if shown:
        ax.boxplot([data[i] for i in shown], positions=shown, widths=0.55, showfliers=False,
                   medianprops={"color": "black"})  # fmt: skip
    for i, d in enumerate(data):
        if d.size:
            spread = np.linspace(-0.18, 0.18, d.size) if d.size > 1 else np.zeros(1)
            order = np.argsort(np.argsort(d, kind="stable"), kind="stable")
            ax.plot(i + spread[order], d, "o", ms=3, alpha=0.6,
                    color=controller_colour(labels[i]))  # fmt: skip
    ticks = []
    for k in labels:
        n = int((failures or {}).get(k, 0))
        ticks.append(f"{controller_label(k)}\n({n} failed)" if n else controller_label(k))
    w = fig.get_size_inches()[0]
    upright = w / max(len(labels), 1) < 0.8  # names side by side would touch
    ax.set_xticks(range(len(labels)), ticks, rotation=90 if upright else 0)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    finite = np.concatenate(data) if data else np.zeros(0)
    if finite.size and finite.min() > 0 and finite.max() > 20 * finite.min():
        ax.set_yscale("log")
    ax.set_ylabel(_short_cost(ylabel))
    ax.grid(True, axis="y", alpha=0.3)
    if title and style.current().titles:
        ax.set_title(title)
    return fig
