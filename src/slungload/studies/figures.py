"""The studies' figures: the arrays of each heat map, built from a study, drawn by plots.

:mod:`slungload.plots` draws arrays it is given and imports no study; this module
is the glue on the studies' side. Both heat maps show, per compared metric (rows),
the share of pairs where fuzzy PID beats PID over the whole grid and restricted to
each level of each varied factor (columns): :func:`share_grid` builds them from
the pair rows (as in ``sensitivity_pairs.csv`` and ``robustness_pairs.csv``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from slungload.plots import studies as plots
from slungload.studies.common import win_shares

SENSITIVITY_COLUMNS: dict[str, str] = {
    "output_scale": "output scale ×{:g}",
    "quantisation": "ke, kec ×{:g}",
    "base_gain": "base gains K0 ×{:g}",
}
"""Column label of one level of each sensitivity factor (the error sign is named below)."""

ERROR_SIGN_COLUMNS: dict[float, str] = {
    1.0: "tuner as defined (e = ref - y)",
    -1.0: "tuner mirrored (e -> -e)",
}
"""What the two error-sign levels mean: the tuner read with our error sign, or mirrored."""


def factor_label(factor: str, level: float) -> str:
    """The column label of ``factor`` at ``level`` (a sensitivity factor or a robustness key)."""
    if factor == "error_sign":
        return ERROR_SIGN_COLUMNS.get(float(level), f"error sign {level:+g}")
    if factor in SENSITIVITY_COLUMNS:
        return SENSITIVITY_COLUMNS[factor].format(level)
    name, _, unit = factor.partition(" (")
    return f"{name} {level:g} {unit.rstrip(')')}".rstrip()


def grid_levels(points: Sequence[Mapping[str, float]]) -> dict[str, list[float]]:
    """``{factor: levels in grid order}`` of a grid given as its points (one dict each)."""
    if not points:
        return {}
    return {k: list(dict.fromkeys(float(p[k]) for p in points)) for k in points[0]}


def share_grid(
    pairs: Sequence[Mapping[str, Any]],
    factors: Mapping[str, Sequence[float]],
    whole: str = "whole grid",
) -> tuple[np.ndarray, list[str], list[str]]:
    """Shares where fuzzy PID wins: ``(values, metrics, columns)`` for :func:`share_heatmap`.

    Parameters
    ----------
    pairs : sequence of mapping
        Rows with ``metric``, ``winner`` ("fuzzy", "pid" or "tie") and a column per factor.
    factors : mapping
        ``{factor: levels}``; factors with fewer than two levels get no columns.
    whole : str
        Label of the first column (all pairs).

    Returns
    -------
    values : ndarray, shape (len(metrics), len(columns))
        Shares in [0, 1]; NaN where a level has no pair for a metric.
    metrics, columns : list of str
    """
    overall = win_shares(pairs)
    metrics = list(overall)
    cols = [whole]
    data = [[overall[m]["share"] for m in metrics]]
    for f, levels in factors.items():
        if len(levels) < 2:
            continue
        for level in levels:
            sub = win_shares([p for p in pairs if float(p[f]) == float(level)])
            cols.append(factor_label(f, level))
            data.append([sub.get(m, {}).get("share", np.nan) for m in metrics])
    return np.array(data, dtype=float).T, metrics, cols


def sensitivity_heatmap(study: Any, ax: Any = None) -> Any:
    """Per metric, the share of tuner settings where fuzzy PID beats PID, overall and per level.

    ``study`` is a :class:`~slungload.studies.sensitivity.SensitivityStudy`.
    """
    factors = grid_levels(study.grid.points())
    values, metrics, cols = share_grid(study.pairs, factors)
    title = f"Fuzzy PID vs PID over {len(study.fuzzy_rows)} tuner settings"
    return plots.share_heatmap(values, metrics, cols, title, ax)


def robustness_heatmap(study: Any, ax: Any = None) -> Any:
    """Per metric, the share of conditions where fuzzy PID beats PID, overall and per level.

    ``study`` is a :class:`~slungload.studies.robustness.RobustnessStudy`.
    """
    factors = grid_levels(study.grid.conditions())
    values, metrics, cols = share_grid(study.pairs, factors, whole="all conditions")
    title = "Fuzzy PID vs PID, unchanged, over conditions"
    return plots.share_heatmap(values, metrics, cols, title, ax)


def tuning_history(results: Mapping[str, Any], ax: Any = None) -> Any:
    """Best cost against simulations of ``{kind: TuneResult}`` (see plots.studies)."""
    return plots.tuning_history({k: r.history for k, r in results.items()}, ax)
