"""Trade-off fronts of every controller in one plot (the arrays a study gives).

Each front is drawn as its points joined by a staircase (the region it dominates
lies above and to the right of the stairs); an axis whose values span more than
:data:`LOG_SPAN` is logarithmic. Colours and labels are the registry's
(:mod:`slungload.plots.style`).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from slungload.plots import style
from slungload.plots.flight import new_figure
from slungload.plots.style import controller_colour, controller_dash, controller_label, styled

NARROW_IN = 5.0
"""Below this figure width (in) the panels of three objectives are stacked, not side by side."""

LOG_SPAN = 10.0
"""Ratio of the largest to the smallest (positive) value above which an axis is logarithmic."""


def _log_axis(values: np.ndarray) -> bool:
    v = values[np.isfinite(values)]
    return bool(v.size and v.min() > 0 and v.max() / v.min() > LOG_SPAN)


@styled
def fronts(
    points: Mapping[str, Any],
    labels: Sequence[str],
    reference: Sequence[float] | None = None,
    fig: Any = None,
) -> Any:
    """Every controller's front; one panel per pair of objectives (one panel for two).

    Panels stand side by side, or one under another in a figure narrower than
    :data:`NARROW_IN` (a journal column).

    Parameters
    ----------
    points : mapping
        ``{controller: array (m, k)}``: the objectives of each front's members.
    labels : sequence of str
        The axis label of each of the ``k`` objectives (with its unit).
    reference : sequence of float, optional
        The hypervolume's reference point, marked with a cross.
    fig : Figure, optional
        Where to draw; a new figure when None.
    """
    k = len(labels)
    pairs = list(itertools.combinations(range(k), 2))
    n = len(pairs)
    s = style.current()
    stacked = s.width is not None and s.width < NARROW_IN  # a column: one panel under another
    if fig is None:
        height = (lambda w: 0.75 * w * n) if stacked else (lambda w: 0.7 * w / n + 0.6)
        fig = new_figure(figsize=s.size((6.5 if n == 1 else 12.0, 4.5), height))
    axes = (
        fig.subplots(n, 1, squeeze=False)[:, 0] if stacked else fig.subplots(1, n, squeeze=False)[0]
    )
    arrays = {name: np.asarray(p, dtype=float).reshape(-1, k) for name, p in points.items()}
    union = np.vstack([*arrays.values(), np.asarray(reference, dtype=float).reshape(-1, k)]
                      if reference is not None else list(arrays.values()))  # fmt: skip
    for ax, (i, j) in zip(axes, pairs, strict=True):
        for name, F in arrays.items():
            if not F.shape[0]:  # named in the legend all the same: its every run failed
                ax.plot([], [], "o", mfc="none", color=controller_colour(name),
                        label=f"{controller_label(name)}: no completed run")  # fmt: skip
                continue
            order = np.lexsort((F[:, j], F[:, i]))
            xs, ys = F[order, i], F[order, j]
            colour = controller_colour(name)
            ax.step(xs, np.minimum.accumulate(ys), where="post", color=colour,
                    linestyle=controller_dash(name), lw=1.2, alpha=0.8)  # fmt: skip
            ax.plot(xs, ys, "o", color=colour, ms=3.5, label=controller_label(name))
        if reference is not None:
            ax.plot(reference[i], reference[j], "kx", ms=6, label="reference point")
        if _log_axis(union[:, i]):
            ax.set_xscale("log")
        if _log_axis(union[:, j]):
            ax.set_yscale("log")
        ax.set_xlabel(labels[i])
        ax.set_ylabel(labels[j])
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    if s.titles:
        fig.suptitle("Trade-off fronts: same optimiser, budget and scenario")
    return fig
