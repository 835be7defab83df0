"""Studies built on many runs: fair tuning, robustness grids, sensitivity of the claim.

* :mod:`~slungload.studies.tuning`: tune PID and fuzzy PID with the same optimiser,
  budget and cost (``slungload tune``).
* :mod:`~slungload.studies.robustness`: both controllers, unchanged, over load mass,
  cable length and wind (``slungload robustness``).
* :mod:`~slungload.studies.sensitivity`: in what share of a grid of fuzzy-tuner
  settings fuzzy PID beats PID, per metric (``slungload compare --sensitivity``).

Every study takes a ``runner`` (default :func:`slungload.experiment.simulate`) and a
``workers`` count; results do not depend on ``workers``. See ``docs/studies.md``.
"""

from slungload.studies.common import Runner, run_summaries, summarise, tracking_cost, win_shares
from slungload.studies.robustness import RobustnessGrid, run_robustness, write_robustness
from slungload.studies.sensitivity import (
    SensitivityGrid,
    SensitivityStudy,
    mirrored_tuner,
    run_sensitivity,
    write_sensitivity,
)
from slungload.studies.tuning import (
    ParameterSpace,
    TuneResult,
    de_schedule,
    parameter_space,
    tune,
    write_tuning,
)

__all__ = [
    "ParameterSpace",
    "RobustnessGrid",
    "Runner",
    "SensitivityGrid",
    "SensitivityStudy",
    "TuneResult",
    "de_schedule",
    "mirrored_tuner",
    "parameter_space",
    "run_robustness",
    "run_sensitivity",
    "run_summaries",
    "summarise",
    "tracking_cost",
    "tune",
    "win_shares",
    "write_robustness",
    "write_sensitivity",
    "write_tuning",
]
