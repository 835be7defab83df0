"""Reference trajectories: position, velocity, acceleration and yaw as functions of time.

Every trajectory gives, at time ``t`` (s), a :class:`ReferencePoint` with position
(m), velocity (m/s), acceleration (m/s^2), yaw (rad), yaw rate (rad/s) and yaw
acceleration (rad/s^2), all analytic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.control.interface import ReferencePoint
from slungload.conventions import (
    REF_ACC,
    REF_POS,
    REF_VEL,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
    REFERENCE_SIZE,
)
from slungload.errors import InputError

HELIX, HOVER, STEP, FIGURE8, WAYPOINTS = range(5)


_NO_TABLE = np.zeros((0, REFERENCE_SIZE))


class TrajectoryPacked(NamedTuple):
    """A trajectory as :func:`reference_kernel` takes it: kind code, parameters, points (n, 3).

    ``table`` (rows, 12), where it has rows, holds the reference at every multiple of
    ``table_period`` (s), row ``k`` the sample of ``k * table_period``
    (:func:`tabulated`): :func:`sample_reference` reads it instead of evaluating. Many
    plants flying one trajectory (the vector env) share one table.
    """

    kind: int
    par: NDArray[np.float64]
    points: NDArray[np.float64]
    table: NDArray[np.float64] = _NO_TABLE
    table_period: float = 0.0


class Trajectory(Protocol):
    """A reference: ``reference(t) -> ReferencePoint``, and its kernel form ``packed()``."""

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        ...

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        ...


@njit(cache=True)
def reference_kernel(tr, t, out):  # type: ignore[no-untyped-def]
    """Write the reference of trajectory ``tr`` at ``t`` (s) into ``out`` (12).

    The order is :data:`REFERENCE_SIZE`'s; the formulas are those of the classes below.
    """
    par = tr.par
    for i in range(REFERENCE_SIZE):
        out[i] = 0.0
    if tr.kind == HELIX:  # radius, omega, climb_rate, z0, yaw_amplitude, yaw_omega
        r, w, c, z0, a, wy = par[0], par[1], par[2], par[3], par[4], par[5]
        cw, sw = math.cos(w * t), math.sin(w * t)
        cy, sy = math.cos(wy * t), math.sin(wy * t)
        out[0], out[1], out[2] = r * cw, r * sw, z0 + c * t
        out[3], out[4], out[5] = -r * w * sw, r * w * cw, c
        out[6], out[7], out[8] = -r * w * w * cw, -r * w * w * sw, 0.0
        out[REF_YAW], out[REF_YAW_RATE], out[REF_YAW_ACC] = a * cy, -a * wy * sy, -a * wy * wy * cy
    elif tr.kind == HOVER:  # x, y, z, yaw
        out[0], out[1], out[2], out[REF_YAW] = par[0], par[1], par[2], par[3]
    elif tr.kind == STEP:  # start (3), end (3), t_step, yaw
        off = 3 if t >= par[6] else 0
        out[0], out[1], out[2] = par[off], par[off + 1], par[off + 2]
        out[REF_YAW] = par[7]
    elif tr.kind == FIGURE8:  # amplitude, omega, height, centre x, centre y, yaw
        a, w = par[0], par[1]
        s1, c1 = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        out[0], out[1], out[2] = par[3] + a * s1, par[4] + 0.5 * a * s2, par[2]
        out[3], out[4] = a * w * c1, a * w * c2
        out[6], out[7] = -a * w * w * s1, -2.0 * a * w * w * s2
        out[REF_YAW] = par[5]
    else:  # waypoints: segment_time, yaw; points (n, 3)
        pts = tr.points
        T = par[0]
        out[REF_YAW] = par[1]
        n = pts.shape[0]
        k = int(t // T) if t > 0 else 0
        if k >= n - 1:
            out[0], out[1], out[2] = pts[n - 1, 0], pts[n - 1, 1], pts[n - 1, 2]
        else:
            s = (t - k * T) / T
            # minimum-jerk blend h(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives
            h = s**3 * (10 - 15 * s + 6 * s * s)
            hd = 30 * s * s * (1 - s) ** 2 / T
            hdd = 60 * s * (1 - s) * (1 - 2 * s) / (T * T)
            for i in range(3):
                d = pts[k + 1, i] - pts[k, i]
                out[i] = pts[k, i] + h * d
                out[3 + i] = hd * d
                out[6 + i] = hdd * d


@njit(cache=True, inline="always")
def sample_reference(tr, k, period, out):  # type: ignore[no-untyped-def]
    """Write the reference of ``tr`` at ``k * period`` (s) into ``out`` (12).

    Row ``k`` of its table where it has that row for this ``period``, else
    :func:`reference_kernel`: the same numbers either way.
    """
    table = tr.table
    if k < table.shape[0] and tr.table_period == period:
        for i in range(REFERENCE_SIZE):
            out[i] = table[k, i]
    else:
        reference_kernel(tr, k * period, out)


@njit(cache=True)
def _fill_table(tr, period, table):  # type: ignore[no-untyped-def]
    for k in range(table.shape[0]):
        reference_kernel(tr, k * period, table[k])


def tabulated(tr: TrajectoryPacked, period: float, rows: int) -> TrajectoryPacked:
    """``tr`` with its table: the reference at ``k * period`` (s) for ``k < rows``."""
    table = np.empty((rows, REFERENCE_SIZE))
    _fill_table(tr._replace(table=_NO_TABLE), float(period), table)
    return tr._replace(table=table, table_period=float(period))


def reference_point(sample: NDArray[np.float64]) -> ReferencePoint:
    """A :class:`ReferencePoint` from a 12-sample of :func:`reference_kernel`."""
    v = [float(x) for x in sample]
    p, d, a = REF_POS, REF_VEL, REF_ACC
    return ReferencePoint(
        (v[p], v[p + 1], v[p + 2]),
        (v[d], v[d + 1], v[d + 2]),
        (v[a], v[a + 1], v[a + 2]),
        v[REF_YAW],
        v[REF_YAW_RATE],
        v[REF_YAW_ACC],
    )


class _Sampled:
    """``reference(t)`` through :func:`reference_kernel` for a class with ``packed()``."""

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        raise NotImplementedError

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        out = np.empty(REFERENCE_SIZE)
        reference_kernel(self.packed(), float(t), out)
        return reference_point(out)


_NO_POINTS = np.zeros((1, 3))


def _packed(
    kind: int, par: list[float], points: NDArray[np.float64] = _NO_POINTS
) -> TrajectoryPacked:
    return TrajectoryPacked(
        kind, np.array(par, dtype=float), np.ascontiguousarray(points, dtype=float)
    )


@dataclass(frozen=True)
class Helix(_Sampled):
    """Helix; by default the paper's eq. (20).

    x = r cos(w t), y = r sin(w t), z = z0 + c t, psi = A cos(wy t).

    Attributes
    ----------
    radius : float
        Helix radius ``r``, m.
    omega : float
        Angular rate of the circle ``w``, rad/s.
    climb_rate : float
        Vertical speed ``c``, m/s.
    z0 : float
        Height at ``t = 0``, m.
    yaw_amplitude : float
        Yaw amplitude ``A``, rad.
    yaw_omega : float
        Yaw angular frequency ``wy``, rad/s.
    """

    radius: float = 1.0
    omega: float = 0.3
    climb_rate: float = 0.4
    z0: float = 3.0
    yaw_amplitude: float = 1.0
    yaw_omega: float = 1.0

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        return _packed(
            HELIX,
            [self.radius, self.omega, self.climb_rate, self.z0, self.yaw_amplitude, self.yaw_omega],
        )


@dataclass(frozen=True)
class Hover(_Sampled):
    """Hold a fixed point and yaw.

    Attributes
    ----------
    position : tuple of 3 float
        Point to hold, m.
    yaw : float
        Yaw to hold, rad.
    """

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        return _packed(HOVER, [*self.position, self.yaw])


@dataclass(frozen=True)
class Step(_Sampled):
    """Jump from ``start`` to ``end`` at ``t_step``; the derivatives are zero.

    Attributes
    ----------
    start, end : tuple of 3 float
        Positions before and after the step, m.
    t_step : float
        Time of the step, s.
    yaw : float
        Constant yaw, rad.
    """

    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    end: tuple[float, float, float] = (1.0, 1.0, 1.0)
    t_step: float = 1.0
    yaw: float = 0.0

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        return _packed(STEP, [*self.start, *self.end, self.t_step, self.yaw])


@dataclass(frozen=True)
class FigureEight(_Sampled):
    """Lemniscate of Gerono at constant height: x = a sin(w t), y = (a/2) sin(2 w t).

    Attributes
    ----------
    amplitude : float
        Half-width ``a`` along x, m.
    omega : float
        Angular rate ``w``, rad/s.
    height : float
        Constant height, m.
    center : tuple of 2 float
        Centre (x, y), m.
    yaw : float
        Constant yaw, rad.
    """

    amplitude: float = 1.0
    omega: float = 0.5
    height: float = 1.0
    center: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        return _packed(FIGURE8, [self.amplitude, self.omega, self.height, *self.center, self.yaw])


@dataclass(frozen=True)
class Waypoints(_Sampled):
    """Minimum-jerk (quintic) segments through waypoints, at rest at each one.

    Attributes
    ----------
    points : tuple of (x, y, z) tuples
        Waypoints, m; the first is the position at ``t = 0``.
    segment_time : float
        Duration of each segment, s; after the last the reference holds still.
    yaw : float
        Constant yaw, rad.
    """

    points: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 1.0), (1.0, 0.0, 1.0))
    segment_time: float = 5.0
    yaw: float = 0.0
    _array: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 1:
            raise InputError(f"waypoints must be a list of [x, y, z], got shape {pts.shape}")
        if not self.segment_time > 0:
            raise InputError(f"segment_time must be > 0, got {self.segment_time!r}")
        object.__setattr__(self, "_array", pts)

    def packed(self) -> TrajectoryPacked:
        """The trajectory as :func:`reference_kernel` takes it."""
        return _packed(WAYPOINTS, [self.segment_time, self.yaw], self._array)


TRAJECTORIES: dict[str, type] = {
    "helix": Helix,
    "hover": Hover,
    "step": Step,
    "figure8": FigureEight,
    "waypoints": Waypoints,
}
"""Trajectory kinds by the name scenarios use."""
