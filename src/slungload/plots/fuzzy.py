"""Figures of a fuzzy system: membership functions of every variable, control surfaces.

matplotlib is imported inside the functions; each returns a
``matplotlib.figure.Figure`` (not attached to pyplot, so nothing to close) and
never calls ``show()``. Save it with ``fig.savefig("x.png")``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from slungload.fuzzy import FuzzyEngine

__all__ = ["plot_sets", "plot_surfaces"]


def _figure(**kwargs: Any) -> Any:
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def plot_sets(engine: FuzzyEngine, points: int = 601) -> Any:
    """Plot the membership functions of every input and output, one panel per variable.

    Parameters
    ----------
    engine : FuzzyEngine
    points : int
        Samples per universe.

    Returns
    -------
    matplotlib.figure.Figure
    """
    variables = (*engine.inputs, *engine.outputs)
    n = len(variables)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig = _figure(figsize=(4.2 * cols, 2.8 * rows), layout="constrained")
    for k, var in enumerate(variables):
        ax = fig.add_subplot(rows, cols, k + 1)
        x = np.linspace(*var.universe, points)
        for t in var.terms:
            y = t.mf(x)
            (line,) = ax.plot(x, y, lw=1.4, label=t.name)
            j = int(np.argmax(y))
            ax.annotate(
                t.name,
                (x[j], y[j]),
                textcoords="offset points",
                xytext=(0, 3),
                ha="center",
                fontsize=7,
                color=line.get_color(),
            )
        role = "input" if k < len(engine.inputs) else "output"
        ax.set_title(f"{role} {var.name}  [{var.universe[0]:g}, {var.universe[1]:g}]")
        ax.set_xlim(*var.universe)
        ax.set_ylim(0.0, 1.12)
        ax.set_ylabel("membership")
        ax.grid(alpha=0.3)
    fig.suptitle(f"{engine.name}: fuzzy sets")
    return fig


def plot_surfaces(engine: FuzzyEngine, points: int = 61) -> Any:
    """Plot every output of a two-input engine as a surface over its input universes.

    Parameters
    ----------
    engine : FuzzyEngine
        Exactly two inputs.
    points : int
        Grid points along each input.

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
    n = len(engine.outputs)
    fig = _figure(figsize=(5.0 * n, 4.6), layout="constrained")
    for k, name in enumerate(engine.output_names):
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        ax.plot_surface(a, b, out[name], cmap="viridis", linewidth=0, antialiased=True)
        ax.set_xlabel(a_name)
        ax.set_ylabel(b_name)
        ax.set_zlabel(name)
        ax.set_title(f"{name}({a_name}, {b_name})")
    fig.suptitle(f"{engine.name}: control surfaces")
    return fig
