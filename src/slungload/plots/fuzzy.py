"""Figures of a fuzzy system: membership functions of every variable, control surfaces.

matplotlib is imported inside the functions; each returns a
``matplotlib.figure.Figure`` (not attached to pyplot, so nothing to close) and
never calls ``show()``. :func:`plot_variable` draws into ``ax`` (a new figure when
None); the multi-panel :func:`plot_sets` and :func:`plot_surfaces` draw into
``fig`` (a ``Figure`` or ``SubFigure``; a new one when None).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from slungload.plots.flight import new_figure

if TYPE_CHECKING:
    from slungload.fuzzy import FuzzyEngine

__all__ = ["plot_sets", "plot_surfaces", "plot_variable"]


def plot_variable(var: Any, ax: Any = None, role: str = "", points: int = 601) -> Any:
    """The membership functions of one linguistic variable, each term named at its peak.

    A term whose peak sits at an end of the universe (NB, PB) gets its name aligned
    inwards, so it is not clipped by the axes.

    Parameters
    ----------
    var : Variable
        A fuzzy variable with ``name``, ``universe`` and ``terms``.
    ax : Axes, optional
        Where to draw; a new figure when None.
    role : str
        "input" or "output", shown in the title.
    points : int
        Samples per universe.
    """
    if ax is None:
        fig = new_figure(figsize=(4.4, 2.9))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    lo, hi = var.universe
    x = np.linspace(lo, hi, points)
    for t in var.terms:
        y = t.mf(x)
        (line,) = ax.plot(x, y, lw=1.4, label=t.name)
        j = int(np.argmax(y))
        where = (x[j] - lo) / (hi - lo) if hi > lo else 0.5
        ha = "left" if where < 0.06 else ("right" if where > 0.94 else "center")
        ax.annotate(t.name, (x[j], y[j]), textcoords="offset points", xytext=(0, 2), ha=ha,
                    va="bottom", fontsize=7, color=line.get_color())  # fmt: skip
    ax.set_title(f"{role} {var.name}  [{lo:g}, {hi:g}]".strip(), fontsize="medium")
    ax.set_xlim(lo, hi)
    ax.set_ylim(0.0, 1.18)
    ax.set_ylabel("membership μ (-)")
    ax.grid(alpha=0.3)
    return fig


def plot_sets(engine: FuzzyEngine, points: int = 601, fig: Any = None) -> Any:
    """Plot the membership functions of every input and output, one panel per variable.

    Parameters
    ----------
    engine : FuzzyEngine
    points : int
        Samples per universe.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
    """
    variables = (*engine.inputs, *engine.outputs)
    n = len(variables)
    cols = min(n, 3)
    rows = -(-n // cols)
    if fig is None:
        fig = new_figure(figsize=(4.4 * cols, 2.9 * rows))
    for k, var in enumerate(variables):
        ax = fig.add_subplot(rows, cols, k + 1)
        role = "input" if k < len(engine.inputs) else "output"
        plot_variable(var, ax=ax, role=role, points=points)
    fig.suptitle(f"{engine.name}: fuzzy sets")
    return fig


def plot_surfaces(engine: FuzzyEngine, points: int = 61, fig: Any = None) -> Any:
    """Plot every output of a two-input engine as a surface over its input universes.

    Parameters
    ----------
    engine : FuzzyEngine
        Exactly two inputs.
    points : int
        Grid points along each input.
    fig : Figure or SubFigure, optional
        Where to draw; a new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if len(engine.inputs) != 2:
        raise ValueError(
            f"a control surface needs 2 inputs, {engine.name!r} has {len(engine.inputs)}"
        )
    (a_name, b_name), (ua, ub) = engine.input_names, engine.input_universes
    a, b = np.meshgrid(np.linspace(*ua, points), np.linspace(*ub, points), indexing="ij")
    out = engine.evaluate({a_name: a, b_name: b})
    from matplotlib.ticker import MaxNLocator

    n = len(engine.outputs)
    if fig is None:
        fig = new_figure(figsize=(5.0 * n, 4.6))
    for k, name in enumerate(engine.output_names):
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        ax.plot_surface(a, b, out[name], cmap="viridis", linewidth=0, antialiased=True)
        # interior ticks only: the x and y end ticks meet at the front corner
        ax.set_xticks(np.linspace(*ua, 5)[1:-1])
        ax.set_yticks(np.linspace(*ub, 5)[1:-1])
        ax.zaxis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize=8)
        ax.set_xlabel(a_name)
        ax.set_ylabel(b_name)
        ax.set_zlabel(name)
        ax.set_title(f"{name}({a_name}, {b_name})", pad=14)
    fig.suptitle(f"{engine.name}: control surfaces")
    return fig
