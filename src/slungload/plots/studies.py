"""Figures of the studies: tuning convergence, the sensitivity heat map, robustness shares.

matplotlib is imported inside the functions; each returns a ``Figure`` and never
calls ``show()``. Colours follow the comparison figures: PID blue, fuzzy PID red
(in the heat maps, red cells are where fuzzy PID wins, blue where PID wins).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

_COLOURS = {"pid": "tab:blue", "fuzzy-pid": "tab:red"}
_LABELS = {"pid": "PID", "fuzzy-pid": "fuzzy PID"}
_FACTOR_LABELS = {
    "output_scale": "scale x",
    "quantisation": "ke, kec x",
    "base_gain": "K0 x",
    "error_sign": "sign",
}


def _figure(**kwargs: Any) -> Any:
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def tuning_history(results: Mapping[str, Any]) -> Any:
    """Best cost so far against the number of simulations, one line per tuned controller.

    ``results`` maps a controller kind to a :class:`~slungload.studies.tuning.TuneResult`.
    """
    fig = _figure(figsize=(6.5, 4.0), layout="constrained")
    ax = fig.add_subplot()
    for kind, res in results.items():
        h = np.asarray(res.history)
        n = np.arange(1, h.size + 1)
        colour = _COLOURS.get(kind)
        ax.plot(n, np.minimum.accumulate(h), color=colour, label=f"{_LABELS.get(kind, kind)}: best")
        ax.plot(n, h, ".", color=colour, alpha=0.25, ms=3)
    ax.set_yscale("log")
    ax.set_xlabel("simulations")
    ax.set_ylabel("cost J (ITAE + w ITAE swing)")
    ax.set_title("Tuning: same optimiser, budget and cost")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def share_heatmap(
    values: np.ndarray,
    rows: Sequence[str],
    columns: Sequence[str],
    title: str,
    ax: Any = None,
) -> Any:
    """A heat map of shares in [0, 1] (``values`` shape ``(len(rows), len(columns))``)."""
    if ax is None:
        fig = _figure(figsize=(1.0 + 0.75 * len(columns), 1.2 + 0.32 * len(rows)),
                      layout="constrained")  # fmt: skip
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    im = ax.imshow(values, cmap="RdBu_r", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(range(len(columns)), columns, rotation=45, ha="right")
    ax.set_yticks(range(len(rows)), rows)
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            v = values[i, j]
            if np.isfinite(v):
                ax.text(j, i, f"{v:.0%}", ha="center", va="center", fontsize=7,
                        color="white" if abs(v - 0.5) > 0.35 else "black")  # fmt: skip
    ax.set_title(title)
    fig.colorbar(im, ax=ax, label="share where fuzzy PID beats PID", shrink=0.6)
    return fig


def sensitivity_heatmap(study: Any, ax: Any = None) -> Any:
    """Per metric (rows), the share of grid points where fuzzy PID beats PID.

    The first column is the whole grid; the others restrict it to one level of one
    factor (output-scale, quantisation and base-gain multipliers, error sign).
    ``study`` is a :class:`~slungload.studies.sensitivity.SensitivityStudy`.
    """
    from slungload.studies.sensitivity import FACTORS

    metrics = study.metrics
    marg = study.marginal_shares()
    cols = ["whole grid"]
    data = [[study.shares[m]["share"] for m in metrics]]
    for f in FACTORS:
        for level, shares in marg[f].items():
            lab = f"{_FACTOR_LABELS[f]} {level:+g}" if f == "error_sign" else (
                f"{_FACTOR_LABELS[f]}{level:g}")  # fmt: skip
            cols.append(lab)
            data.append([shares.get(m, np.nan) for m in metrics])
    values = np.array(data, dtype=float).T
    n = len(study.fuzzy_rows)
    return share_heatmap(values, metrics, cols, f"Fuzzy PID vs PID over {n} tuner settings", ax)


def robustness_heatmap(study: Any, ax: Any = None) -> Any:
    """Per metric, the share of conditions where fuzzy PID beats PID, overall and per level.

    ``study`` is a :class:`~slungload.studies.robustness.RobustnessStudy`.
    """
    from slungload.studies.common import win_shares
    from slungload.studies.robustness import CONDITION_KEYS

    metrics = list(study.shares)
    cols = ["all"]
    data = [[study.shares[m]["share"] for m in metrics]]
    g = study.grid
    levels = dict(zip(CONDITION_KEYS, (g.masses, g.cables, g.winds, g.gusts), strict=True))
    for key, values in levels.items():
        if len(values) < 2:
            continue
        for v in values:
            sub = win_shares([p for p in study.pairs if p[key] == v])
            cols.append(f"{key.split(' (')[0]} {v:g}")
            data.append([sub.get(m, {}).get("share", np.nan) for m in metrics])
    arr = np.array(data, dtype=float).T
    return share_heatmap(arr, metrics, cols, "Fuzzy PID vs PID, unchanged, over conditions", ax)
