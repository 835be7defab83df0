"""How a study's runs are done, apart from what the study is: :class:`Work`.

Every study entry point (:func:`~slungload.studies.tuning.tune`,
:func:`~slungload.studies.robustness.run_robustness`,
:func:`~slungload.studies.calibration.calibrate`,
:func:`~slungload.studies.transfer.run_transfer`,
:func:`~slungload.studies.sensitivity.run_sensitivity`,
:func:`~slungload.studies.sweep.run_sweep`, ...) takes one ``work=Work(...)`` keyword
for the runner, the processes or cluster, the progress lines and the journal; its
other parameters say what is studied. No result depends on ``work`` (the runner aside,
which is what flies each scenario).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from slungload.cluster import check_workers

if TYPE_CHECKING:
    from slungload.studies.journal import Journal

Runner = Callable[[Any], Any]
"""A function ``runner(scenario) -> Result`` (default :func:`slungload.experiment.simulate`)."""

Progress = Callable[[str], None]
"""A function given one line of text per finished step of a study."""


@dataclasses.dataclass(frozen=True)
class Work:
    """Where and how a study's runs are done: the same for every study.

    Attributes
    ----------
    runner : callable, optional
        ``runner(scenario) -> Result``; None: the study's default
        (:func:`slungload.experiment.simulate`; a sweep's
        :func:`~slungload.studies.sweep.simulate_for_sweep`). Top-level and
        picklable when the runs go to other processes or a cluster.
    workers : int, optional
        Local worker processes, >= 1 (default ``os.cpu_count()``; 1 runs in this
        process); ignored with ``scheduler``.
    scheduler : str, optional
        A Dask scheduler ``"tcp://HOST:PORT"``: the runs go to its workers
        (:mod:`slungload.cluster`).
    progress : callable, optional
        ``progress(line)`` after each run or generation, when no progress bar is shown
        (stderr is not a terminal).
    journal : Journal, optional
        Keeps every finished run or evaluation and skips those it already holds, so an
        interrupted study resumes to the same results (:mod:`slungload.studies.journal`).

    Raises
    ------
    ConfigError
        ``workers`` not a whole number >= 1.
    """

    runner: Runner | None = None
    workers: int | None = None
    scheduler: str | None = None
    progress: Progress | None = None
    journal: Journal | None = None

    def __post_init__(self) -> None:
        if self.workers is not None:
            check_workers(self.workers)

    @property
    def n_workers(self) -> int:
        """``workers``, or the number of CPUs when it is None."""
        return check_workers(self.workers)

    def run(self) -> Runner:
        """The runner: ``runner``, or :func:`slungload.experiment.simulate` when it is None."""
        if self.runner is not None:
            return self.runner
        from slungload.experiment import simulate

        return simulate

    def say(self, line: str) -> None:
        """Give ``line`` to ``progress`` (nothing without one)."""
        if self.progress is not None:
            self.progress(line)

    def but(self, **changes: Any) -> Work:
        """A copy with some fields replaced (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)
