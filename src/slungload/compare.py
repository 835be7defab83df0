"""Moved to :mod:`slungload.studies.compare`; this name re-exports it for old imports."""

from slungload.studies.compare import (
    LABELS,
    PAPER_FIGURES,
    Comparison,
    compare_scenarios,
    comparison_table,
    differences_from_paper,
    headline,
    is_paper_experiment,
    run_comparison,
    table_markdown,
    without_swing_loop,
    write_comparison,
)

__all__ = [
    "LABELS",
    "PAPER_FIGURES",
    "Comparison",
    "compare_scenarios",
    "comparison_table",
    "differences_from_paper",
    "headline",
    "is_paper_experiment",
    "run_comparison",
    "table_markdown",
    "without_swing_loop",
    "write_comparison",
]
