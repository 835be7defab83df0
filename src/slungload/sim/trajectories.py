"""Reference trajectories: position, velocity, acceleration and yaw as functions of time.

Every trajectory gives, at time ``t`` (s), a :class:`ReferencePoint` with position
(m), velocity (m/s), acceleration (m/s^2), yaw (rad), yaw rate (rad/s) and yaw
acceleration (rad/s^2), all analytic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from slungload.control.interface import ReferencePoint


class Trajectory(Protocol):
    """Anything with ``reference(t) -> ReferencePoint``."""

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        ...


@dataclass(frozen=True)
class Helix:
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

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        r, w = self.radius, self.omega
        c, s = math.cos(w * t), math.sin(w * t)
        a, wy = self.yaw_amplitude, self.yaw_omega
        cy, sy = math.cos(wy * t), math.sin(wy * t)
        return ReferencePoint(
            (r * c, r * s, self.z0 + self.climb_rate * t),
            (-r * w * s, r * w * c, self.climb_rate),
            (-r * w * w * c, -r * w * w * s, 0.0),
            a * cy,
            -a * wy * sy,
            -a * wy * wy * cy,
        )


@dataclass(frozen=True)
class Hover:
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

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        p = tuple(float(v) for v in self.position)
        return ReferencePoint(p, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), self.yaw, 0.0, 0.0)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Step:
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

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        p = self.end if t >= self.t_step else self.start
        zero = (0.0, 0.0, 0.0)
        return ReferencePoint(tuple(map(float, p)), zero, zero, self.yaw, 0.0, 0.0)  # type: ignore[arg-type]


@dataclass(frozen=True)
class FigureEight:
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

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        a, w = self.amplitude, self.omega
        s1, c1 = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        return ReferencePoint(
            (self.center[0] + a * s1, self.center[1] + 0.5 * a * s2, self.height),
            (a * w * c1, a * w * c2, 0.0),
            (-a * w * w * s1, -2.0 * a * w * w * s2, 0.0),
            self.yaw,
            0.0,
            0.0,
        )


@dataclass(frozen=True)
class Waypoints:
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
            raise ValueError(f"waypoints must be a list of [x, y, z], got shape {pts.shape}")
        if not self.segment_time > 0:
            raise ValueError(f"segment_time must be > 0, got {self.segment_time!r}")
        object.__setattr__(self, "_array", pts)

    def reference(self, t: float) -> ReferencePoint:
        """Reference at time ``t`` (s)."""
        pts = self._array
        T = self.segment_time
        k = int(t // T) if t > 0 else 0
        if k >= len(pts) - 1:
            p = tuple(map(float, pts[-1]))
            zero = (0.0, 0.0, 0.0)
            return ReferencePoint(p, zero, zero, self.yaw, 0.0, 0.0)  # type: ignore[arg-type]
        s = (t - k * T) / T
        # minimum-jerk blend h(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives
        h = s**3 * (10 - 15 * s + 6 * s * s)
        hd = 30 * s * s * (1 - s) ** 2 / T
        hdd = 60 * s * (1 - s) * (1 - 2 * s) / (T * T)
        d = pts[k + 1] - pts[k]
        pos = pts[k] + h * d
        return ReferencePoint(
            tuple(map(float, pos)),  # type: ignore[arg-type]
            tuple(map(float, hd * d)),  # type: ignore[arg-type]
            tuple(map(float, hdd * d)),  # type: ignore[arg-type]
            self.yaw,
            0.0,
            0.0,
        )


TRAJECTORIES: dict[str, type] = {
    "helix": Helix,
    "hover": Hover,
    "step": Step,
    "figure8": FigureEight,
    "waypoints": Waypoints,
}
"""Trajectory kinds by the name scenarios use."""
