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

from slungload.plots import style
from slungload.plots.flight import new_figure
from slungload.plots.style import styled

if TYPE_CHECKING:
    from slungload.fuzzy import FuzzyEngine

__all__ = ["plot_sets", "plot_surfaces", "plot_variable"]


@styled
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
        fig = new_figure(figsize=style.current().size((4.4, 2.9), lambda w: 0.66 * w))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    lo, hi = var.universe
    x = np.linspace(lo, hi, points)
    s = style.current()
    # in a narrow panel neighbouring names would touch: every other one a line higher
    stagger = s.width is not None and s.width < 5.0
    for k, t in enumerate(var.terms):
        y = t.mf(x)
        (line,) = ax.plot(x, y, lw=1.4, label=t.name)
        j = int(np.argmax(y))
        where = (x[j] - lo) / (hi - lo) if hi > lo else 0.5
        ha = "left" if where < 0.06 else ("right" if where > 0.94 else "center")
        lift = 2 + (s.font("tiny") + 1 if stagger and k % 2 else 0)
        ax.annotate(t.name, (x[j], y[j]), textcoords="offset points", xytext=(0, lift), ha=ha,
                    va="bottom", fontsize=style.current().font("tiny"),
                    color=line.get_color())  # fmt: skip
    ax.set_title(f"{role} {var.name}  [{lo:g}, {hi:g}]".strip(),
                 fontsize=style.current().font("normal"))  # fmt: skip
    ax.set_xlim(lo, hi)
    ax.set_ylim(0.0, 1.45 if stagger else 1.18)
    if stagger:
        ax.locator_params(axis="x", nbins=3)
        ax.set_yticks([0.0, 0.5, 1.0])
    ax.set_ylabel("membership μ (-)")
    ax.grid(alpha=0.3)
    return fig


@styled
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
    s = style.current()
    cols = min(n, 2 if s.width is not None and s.width < 5.0 else 3)
    rows = -(-n // cols)
    if fig is None:
        fig = new_figure(figsize=s.size((4.4 * cols, 2.9 * rows), lambda w: 0.7 * w / cols * rows))
    for k, var in enumerate(variables):
        ax = fig.add_subplot(rows, cols, k + 1)
        role = "input" if k < len(engine.inputs) else "output"
        plot_variable(var, ax=ax, role=role, points=points)
    if s.titles:
        fig.suptitle(f"{engine.name}: fuzzy sets")
    return fig


@styled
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
    s = style.current()
    cols = 1 if s.width is not None and s.width < 5.0 else n  # one under the other at one column
    rows = -(-n // cols)
    if fig is None:
        size = s.size((5.0 * n, 4.6), lambda w: rows * 0.8 * w / cols + 0.3)
        fig = new_figure(figsize=size)
    for k, name in enumerate(engine.output_names):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        ax.plot_surface(a, b, out[name], cmap="viridis", linewidth=0, antialiased=True)
        # interior ticks only: the x and y end ticks meet at the front corner
        ax.set_xticks(np.linspace(*ua, 5)[1:-1])
        ax.set_yticks(np.linspace(*ub, 5)[2:-1])  # not at the corner the x ticks meet
        ax.zaxis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize=s.font("small"))
        ax.set_xlabel(a_name)
        ax.set_ylabel(b_name)
        ax.set_zlabel(name)
        ax.set_title(f"{name}({a_name}, {b_name})", pad=14)
        if cols == 1 and n > 1:
            ax.set_box_aspect(None, zoom=0.78)  # room for the z label inside the column
    if s.titles:
        fig.suptitle(f"{engine.name}: control surfaces")
    return fig
