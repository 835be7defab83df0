"""One closed-loop run: its exit status, safety limits, record and failure messages.

The plant is integrated at ``dt`` with RK4 and the controller runs every
``control_period`` (a whole multiple of ``dt``), its command held in between
(zero-order hold). Everything is recorded at every control period. The loop itself
is :mod:`slungload.sim.loop`: compiled whole for the built-in cascade, or calling any
controller object from Python between the same compiled plant kernels.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from slungload.conventions import IBETA, STATE_NAMES
from slungload.sim import loop
from slungload.sim.loop import SIGNAL_NAMES, SafetyPacked

__all__ = [
    "SIGNAL_NAMES", "ExitStatus", "LabelledColumns", "RunRecord", "SafetyLimits",
    "failure_reason", "slack_intervals",
]  # fmt: skip


class ExitStatus(enum.Enum):
    """Why a run ended."""

    COMPLETED = "completed"
    DIVERGED = "diverged"
    SINGULAR_SWING = "singular_swing"
    SLACK_CABLE = "slack_cable"
    CONTROLLER_ERROR = "controller_error"
    INTERRUPTED = "interrupted"


@dataclass(frozen=True)
class SafetyLimits:
    """When a run is stopped rather than integrated into nonsense.

    Attributes
    ----------
    beta_max : float
        Largest |beta|, rad; the swing parametrisation is singular at 90 deg.
    position_error_max : float
        Largest distance of the UAV from its reference, m.
    attitude_max : float
        Largest |roll| or |pitch|, rad (the Euler form is singular at 90 deg pitch).
    stop_on_slack : bool
        Stop when the cable tension drops to zero or below; otherwise only flag it.
    rate_max : float
        Largest |angular rate| of the attitude and swing angles, rad/s.
    """

    beta_max: float = math.radians(85.0)
    position_error_max: float = 100.0
    attitude_max: float = math.radians(85.0)
    stop_on_slack: bool = False
    rate_max: float = 100.0

    def packed(self) -> SafetyPacked:
        """The limits as the loop's kernels take them."""
        return SafetyPacked(
            float(self.beta_max), float(self.attitude_max), float(self.position_error_max),
            bool(self.stop_on_slack), float(self.rate_max),
        )  # fmt: skip


class LabelledColumns:
    """Column access by label for time-first records with ``data`` and ``labels``."""

    data: NDArray[np.float64]
    labels: tuple[str, ...]

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        """Column ``name`` of :attr:`data`."""
        try:
            return self.data[:, self.labels.index(name)]
        except ValueError:
            raise KeyError(f"no signal {name!r}; available: {', '.join(self.labels)}") from None

    def columns(self, names: tuple[str, ...] | list[str]) -> NDArray[np.float64]:
        """Columns ``names`` of :attr:`data`, shape (N, len(names))."""
        return self.data[:, [self.labels.index(n) for n in names]]


@dataclass(frozen=True)
class RunRecord(LabelledColumns):
    """Time-first arrays of one run.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    data : ndarray, shape (N, len(SIGNAL_NAMES))
        Recorded signals, SI units (see :data:`SIGNAL_NAMES`).
    status : ExitStatus
        Why the run ended.
    reason : str
        Human-readable reason (empty when completed).
    slack_intervals : list of (float, float)
        Time intervals (s) where the cable tension was <= 0 (with the hybrid cable:
        where it was slack).
    events : ndarray, shape (k, 4)
        Cable events of the hybrid cable, rows ``(time (s), kind (-1 slack, +1 snap),
        impulse (N s), separation speed (m/s))``; empty otherwise.
    """

    t: NDArray[np.float64]
    data: NDArray[np.float64]
    status: ExitStatus
    reason: str = ""
    slack_intervals: list[tuple[float, float]] = field(default_factory=list)
    labels: tuple[str, ...] = SIGNAL_NAMES
    events: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4)))


STATUS_BY_CODE = {
    loop.COMPLETED: ExitStatus.COMPLETED,
    loop.DIVERGED: ExitStatus.DIVERGED,
    loop.SINGULAR_SWING: ExitStatus.SINGULAR_SWING,
    loop.SLACK_CABLE: ExitStatus.SLACK_CABLE,
    loop.CONTROLLER_ERROR: ExitStatus.CONTROLLER_ERROR,
}
"""Exit status of each status code of the loop's kernels."""


def slack_intervals(t: NDArray, tension: NDArray) -> list[tuple[float, float]]:
    """Intervals (s) where ``tension`` <= 0, each closed at the first sample that is not.

    An interval still open at the end closes at the last sample.
    """
    slack = np.asarray(tension) <= 0.0
    if not slack.any():
        return []
    edges = np.diff(slack.astype(np.int8), prepend=0, append=0)
    starts = np.flatnonzero(edges == 1)
    ends = np.minimum(np.flatnonzero(edges == -1), t.size - 1)
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def failure_reason(
    t: float, x: NDArray, reference_position: NDArray, safety: SafetyLimits
) -> tuple[ExitStatus, str] | None:
    """Return ``(status, reason)`` if ``x`` fails a check of :func:`loop.check_state`."""
    ref = np.asarray(reference_position, dtype=float)
    check = loop.check_state(np.asarray(x, dtype=float), ref, safety.packed())
    if check == loop.CHECK_OK:
        return None
    if check == loop.CHECK_NOT_FINITE:
        bad = ", ".join(f"{STATE_NAMES[i]} = {x[i]}" for i in np.flatnonzero(~np.isfinite(x)))
        return ExitStatus.DIVERGED, f"state not finite at t = {t:.3f} s: {bad}"
    if check == loop.CHECK_BETA:
        return ExitStatus.SINGULAR_SWING, (
            f"|beta| = {math.degrees(abs(x[IBETA])):.4g} deg exceeds simulation.beta_max = "
            f"{math.degrees(safety.beta_max):.4g} deg at t = {t:.3f} s "
            "(the swing parametrisation is singular at 90 deg)"
        )
    if check == loop.CHECK_ATTITUDE:
        i = 3 if abs(x[3]) > safety.attitude_max else 4
        return ExitStatus.DIVERGED, (
            f"|{STATE_NAMES[i]}| = {math.degrees(abs(x[i])):.4g} deg exceeds "
            f"simulation.attitude_max = {math.degrees(safety.attitude_max):.4g} deg "
            f"at t = {t:.3f} s"
        )
    if check == loop.CHECK_RATE:
        i = next(i for i in range(11, 16) if abs(x[i]) > safety.rate_max)
        return ExitStatus.DIVERGED, (
            f"|{STATE_NAMES[i]}| = {abs(x[i]):.4g} rad/s exceeds simulation.rate_max = "
            f"{safety.rate_max:.4g} rad/s at t = {t:.3f} s"
        )
    err = math.dist(ref, (x[0], x[1], x[2]))
    return ExitStatus.DIVERGED, (
        f"UAV at ({x[0]:.4g}, {x[1]:.4g}, {x[2]:.4g}) m is {err:.4g} m from its reference "
        f"({ref[0]:.4g}, {ref[1]:.4g}, {ref[2]:.4g}) m at t = {t:.3f} s "
        f"(simulation.position_error_max = {safety.position_error_max:.4g} m)"
    )
