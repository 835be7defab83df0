"""Studies built on many runs: the paper's experiment, the arena, tuning, robustness and more.

* :mod:`~slungload.studies.compare`: the paper's experiment, PID against fuzzy PID
  (``slungload compare``).
* :mod:`~slungload.studies.arena`: every named controller on one scenario, one table
  (``slungload compare --controllers NAMES``).
* :mod:`~slungload.studies.tuning`: tune any controller with the same optimiser,
  budget and cost (``slungload tune``).
* :mod:`~slungload.studies.fronts`: every controller's trade-off front of tracking
  against swing, compared by hypervolume (``slungload tune --objectives``).
* :mod:`~slungload.studies.robustness`: controllers, unchanged, over load mass,
  cable length and wind (``slungload robustness``).
* :mod:`~slungload.studies.sensitivity`: in what share of a grid of fuzzy-tuner
  settings fuzzy PID beats PID, per metric (``slungload compare --sensitivity``).
* :mod:`~slungload.studies.calibration`: gains, initial state and metric definitions
  searched for the paper's table (``slungload calibrate``).
* :mod:`~slungload.studies.transfer`: tuned on the paper's plant, flown on a realistic
  one (``slungload transfer``).
* :mod:`~slungload.studies.sweep`: grid or random Monte Carlo over any scenario field, to
  Parquet (``slungload sweep``).

:mod:`~slungload.studies.common` holds what they share (the cost, run summaries, win
shares, the cell format), :mod:`~slungload.studies.figures` the arrays their heat maps
draw. Every study takes one :class:`~slungload.studies.work.Work` (``work=``): its runner
(default :func:`slungload.experiment.simulate`), workers or Dask scheduler, progress lines
and journal; results do not depend on where they ran. See ``docs/studies.md``.
"""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    "Runner": "work", "Work": "work", "run_summaries": "common", "summarise": "common",
    "tracking_cost": "common", "win_shares": "common",
    "RobustnessGrid": "robustness", "run_robustness": "robustness",
    "write_robustness": "robustness",
    "SensitivityGrid": "sensitivity", "SensitivityStudy": "sensitivity",
    "mirrored_tuner": "sensitivity", "run_sensitivity": "sensitivity",
    "write_sensitivity": "sensitivity",
    "ParameterSpace": "tuning", "TuneResult": "tuning", "de_schedule": "tuning",
    "parameter_space": "tuning", "tune": "tuning", "write_tuning": "tuning",
    "tune_front": "fronts", "compare_fronts": "fronts", "write_fronts": "fronts",
    "Comparison": "compare", "run_comparison": "compare", "write_comparison": "compare",
}  # fmt: skip

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    # lazy, so that ``slungload compare`` does not import the optimiser of ``tune``
    if name in _WHERE:
        return getattr(importlib.import_module(f"slungload.studies.{_WHERE[name]}"), name)
    raise AttributeError(f"module 'slungload.studies' has no attribute {name!r}")
