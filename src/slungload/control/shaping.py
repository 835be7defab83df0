"""Input shaping of the reference (ZV, ZVD, EI) in front of any controller.

A shaper is a train of impulses ``(A_i, t_i)`` with ``sum A_i = 1``; the shaped
reference is the convolution ``r_s(t) = sum_i A_i r(t - t_i)`` (position, velocity
and acceleration alike, so they stay consistent; yaw is not shaped). For a lightly
damped mode of frequency ``w`` and damping ``z`` the residual vibration after the
last impulse, relative to one unit impulse, is (Singer and Seering 1990)::

    V(w, z) = exp(-z w t_n) sqrt(C^2 + S^2),
    C = sum_i A_i exp(z w t_i) cos(w_d t_i),  S = sum_i A_i exp(z w t_i) sin(w_d t_i),

with ``w_d = w sqrt(1 - z^2)``: the vibration relative to one unit impulse at the
time of the last impulse ``t_n``. Against an unshaped command that starts with the
first impulse (a shaped step against the plain step) the ratio is
``V exp(z w t_n)`` (:meth:`Shaper.ratio_to_unshaped`). ZV makes ``V = 0`` at the
design mode, ZVD also ``dV/dw = 0``, EI holds ``V`` at a tolerance ``V_tol`` there and zero at two
neighbouring frequencies (wider insensitivity). ``docs/controllers/shaping.md``.
"""

from __future__ import annotations

import importlib
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload.control.interface import Controller, ReferencePoint
from slungload.errors import ConfigError

__all__ = [
    "SHAPERS",
    "ShapedController",
    "Shaper",
    "make_shaper",
    "nominal_swing_frequency",
    "residual_vibration",
    "scenario_shaper",
]

SHAPERS: tuple[str, ...] = ("zv", "zvd", "ei")
"""Names of the shapers :func:`make_shaper` builds."""


@dataclass(frozen=True)
class Shaper:
    """A train of impulses: amplitudes (sum 1) at times (s, the first 0).

    Attributes
    ----------
    amplitudes : tuple of float
        Impulse amplitudes, dimensionless, summing to 1.
    times : tuple of float
        Impulse times, s, increasing from 0.
    name : str
        ``"zv"``, ``"zvd"``, ``"ei"`` or ``"custom"``.
    """

    amplitudes: tuple[float, ...]
    times: tuple[float, ...]
    name: str = "custom"

    def __post_init__(self) -> None:
        a, t = self.amplitudes, self.times
        if len(a) != len(t) or not a:
            raise ConfigError("shaper: amplitudes and times must have the same, non-zero length")
        backwards = any(t1 < t0 for t0, t1 in itertools.pairwise(t))
        if abs(sum(a) - 1.0) > 1e-9 or t[0] != 0.0 or backwards:
            raise ConfigError(
                f"shaper: amplitudes must sum to 1 and times increase from 0; got {a}, {t}"
            )

    @property
    def duration(self) -> float:
        """Time of the last impulse, s: the delay the shaper adds."""
        return self.times[-1]

    def residual(self, omega: ArrayLike, damping: float = 0.0) -> NDArray[np.float64]:
        """Residual vibration of a mode ``omega`` (rad/s), ``damping`` (-); see the module."""
        return residual_vibration(self.amplitudes, self.times, omega, damping)

    def ratio_to_unshaped(self, omega: ArrayLike, damping: float = 0.0) -> NDArray[np.float64]:
        """Residual of the shaped command over the unshaped one started at the same time (-).

        ``V exp(z w t_n)``: both decay from their start, the unshaped one from 0.
        """
        w = np.asarray(omega, dtype=float)
        return self.residual(w, damping) * np.exp(damping * w * self.duration)


def residual_vibration(
    amplitudes: Sequence[float], times: Sequence[float], omega: ArrayLike, damping: float = 0.0
) -> NDArray[np.float64]:
    """Singer and Seering's residual vibration of an impulse train, relative to one impulse.

    Parameters
    ----------
    amplitudes, times : sequence of float
        Impulses (-) and their times (s).
    omega : array_like
        Natural frequency of the mode, rad/s.
    damping : float
        Damping ratio of the mode, in [0, 1).

    Returns
    -------
    ndarray
        ``V`` (shape of ``omega``), dimensionless.
    """
    w = np.asarray(omega, dtype=float)[..., None]
    a = np.asarray(amplitudes, dtype=float)
    t = np.asarray(times, dtype=float)
    wd = w * math.sqrt(1.0 - damping * damping)
    decay = np.exp(damping * w * (t - t[-1]))
    c = np.sum(a * decay * np.cos(wd * t), axis=-1)
    s = np.sum(a * decay * np.sin(wd * t), axis=-1)
    return np.hypot(c, s)


def make_shaper(name: str, omega: float, damping: float = 0.0, tolerance: float = 0.05) -> Shaper:
    """The ZV, ZVD or EI shaper for a mode ``omega`` (rad/s) with ``damping`` (-).

    Parameters
    ----------
    name : {"zv", "zvd", "ei"}
        Which shaper.
    omega : float
        Natural frequency of the mode, rad/s.
    damping : float
        Damping ratio, in [0, 1).
    tolerance : float
        EI only: the residual vibration allowed at the design mode, ``V_tol`` (-).

    Notes
    -----
    With ``K = exp(-z pi / sqrt(1 - z^2))`` and the damped period ``T_d``: ZV is
    ``[1, K] / (1 + K)`` at ``[0, T_d / 2]`` and ZVD ``[1, 2K, K^2] / (1 + K)^2`` at
    ``[0, T_d / 2, T_d]`` (Singer and Seering 1990). EI uses the curve fits of
    Singhose, Seering and Singer (1997), exact at ``z = 0``:
    ``[(1 + V)/4, (1 - V)/2, (1 + V)/4]`` at ``[0, T_d / 2, T_d]``.
    """
    if name not in SHAPERS:
        raise ConfigError(f"shaper: unknown kind {name!r}; allowed: {', '.join(SHAPERS)}")
    if not (math.isfinite(omega) and omega > 0):
        raise ConfigError(f"shaper: frequency must be a finite number > 0 rad/s, got {omega!r}")
    if not 0.0 <= damping < 1.0:
        raise ConfigError(f"shaper: damping must be in [0, 1), got {damping!r}")
    if not 0.0 < tolerance < 1.0:
        raise ConfigError(f"shaper: tolerance must be in (0, 1), got {tolerance!r}")
    root = math.sqrt(1.0 - damping * damping)
    period = 2.0 * math.pi / (omega * root)
    k = math.exp(-damping * math.pi / root)
    if name == "zv":
        return Shaper((1.0 / (1.0 + k), k / (1.0 + k)), (0.0, period / 2.0), name)
    if name == "zvd":
        d = (1.0 + k) ** 2
        return Shaper((1.0 / d, 2.0 * k / d, k * k / d), (0.0, period / 2.0, period), name)
    v, z = tolerance, damping
    a1 = 0.24968 + 0.24961 * v + (0.80008 + 1.23328 * v) * z + (0.49599 + 3.17316 * v) * z * z
    a3 = 0.25149 + 0.21474 * v + (-0.83249 + 1.41498 * v) * z + (0.85181 - 4.90094 * v) * z * z
    t2 = (
        0.4999
        + (0.46159 * v + 8.57843 * v * v) * z
        + (4.26169 * v - 108.644 * v * v) * z * z
        + (1.75601 * v + 336.989 * v * v) * z**3
    )
    if z == 0.0:  # the exact undamped EI (the fits agree to 3e-4)
        a1 = a3 = (1.0 + v) / 4.0
        t2 = 0.5
    return Shaper((a1, 1.0 - a1 - a3, a3), (0.0, t2 * period, period), name)


def nominal_swing_frequency(scenario: Any) -> float:
    """The hover swing frequency ``sqrt((M + m) g / (M l))`` of ``scenario``'s nominal plant, rad/s.

    The nominal plant is ``[plant]`` with ``[controller.nominal]`` applied (what the
    controller knows; :func:`slungload.control.baselines.scenario_data`).
    """
    from slungload.control.baselines import scenario_data

    return float(scenario_data(scenario)["params"].swing_frequency)


def scenario_shaper(scenario: Any) -> Shaper | None:
    """The shaper of ``scenario``'s ``[shaper]`` table (None for ``kind = "none"``).

    ``frequency`` defaults to :func:`nominal_swing_frequency`.
    """
    table = scenario.shaper
    if table.kind == "none":
        return None
    w = table.frequency if table.frequency is not None else nominal_swing_frequency(scenario)
    return make_shaper(table.kind, w, table.damping, table.tolerance)


def _as_controller(inner: Any, scenario: Any, options: dict[str, Any]) -> Controller:
    if not isinstance(inner, str):
        return inner
    module_name, _, attr = inner.partition(":")
    try:
        cls = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError, ValueError):
        raise ConfigError(
            f"controller.options.inner: cannot import {inner!r} (want 'package.module:Name')"
        ) from None
    factory = getattr(cls, "from_scenario", None)
    if callable(factory) and scenario is not None:
        return factory(scenario, **options)
    return cls(**options)


class ShapedController:
    """Any controller flying the shaped reference.

    Parameters
    ----------
    inner : Controller
        The controller that gets the shaped reference.
    shaper : Shaper
        The impulse train.

    Notes
    -----
    The references of past periods are kept (a ring of ``duration / inner_period
    + 2`` samples) and interpolated linearly at ``t - t_i``; before the first call
    the reference is taken as the first one (the system at rest there). The
    shaped position, velocity and acceleration are the same convolution, so they
    remain each other's derivatives; yaw, its rate and acceleration pass unshaped.
    """

    def __init__(self, inner: Controller, shaper: Shaper) -> None:
        self.inner = inner
        self.shaper = shaper
        self.inner_period = float(inner.inner_period)
        self._size = math.ceil(shaper.duration / self.inner_period) + 2
        self._ring = np.zeros((self._size, 9))
        self._k = 0

    @classmethod
    def from_scenario(
        cls,
        scenario: Any,
        inner: str = "slungload.control.lqr:LQIController",
        shaper: str | None = None,
        frequency: float | None = None,
        damping: float | None = None,
        tolerance: float | None = None,
        inner_options: dict[str, Any] | None = None,
    ) -> ShapedController:
        """A shaped ``inner`` controller for ``scenario``.

        What is not given comes from the scenario's ``[shaper]`` table.

        Parameters
        ----------
        scenario : Scenario
            Read for ``[shaper]``, the nominal plant (the default frequency) and by
            ``inner``.
        inner : str
            ``"package.module:Name"`` of the controller behind the shaper.
        shaper : {"zv", "zvd", "ei"}, optional
            Which shaper; default ``shaper.kind``, or ``"zvd"`` where that is ``"none"``.
        frequency : float, optional
            Mode to shape against, rad/s; default ``shaper.frequency``, else the hover
            swing frequency ``sqrt((M + m) g / (M l))`` of the nominal plant
            (:func:`nominal_swing_frequency`).
        damping, tolerance : float, optional
            As :func:`make_shaper`; default ``shaper.damping``, ``shaper.tolerance``.
        inner_options : dict, optional
            Options of ``inner``.
        """
        table = getattr(scenario, "shaper", None)
        if table is not None:
            shaper = shaper or (table.kind if table.kind != "none" else None)
            frequency = table.frequency if frequency is None else frequency
            damping = table.damping if damping is None else damping
            tolerance = table.tolerance if tolerance is None else tolerance
        if frequency is None:
            frequency = nominal_swing_frequency(scenario)
        ctrl = _as_controller(inner, scenario, dict(inner_options or {}))
        given = {"damping": damping, "tolerance": tolerance}
        kw = {k: v for k, v in given.items() if v is not None}  # else make_shaper's defaults
        return cls(ctrl, make_shaper(shaper or "zvd", frequency, **kw))

    @property
    def outputs(self) -> NDArray[np.float64]:
        """The inner controller's channel outputs, shape (8,) (NaN if it has none)."""
        out = getattr(self.inner, "outputs", None)
        return np.full(8, np.nan) if out is None else out

    def gains(self) -> NDArray[np.float64]:
        """The inner controller's gains, shape (8, 3) (NaN if it has none)."""
        g = getattr(self.inner, "gains", None)
        return np.full((8, 3), np.nan) if g is None else g()

    def reset(self) -> None:
        """Forget the reference history and reset the inner controller."""
        self._k = 0
        self.inner.reset()

    def _past(self, lag: float) -> NDArray[np.float64]:
        """The stored reference ``lag`` seconds ago (linear interpolation)."""
        steps = lag / self.inner_period
        j = math.floor(steps)
        frac = steps - j
        newest = self._k - 1
        i0 = max(newest - j, 0)
        i1 = max(newest - j - 1, 0)
        r0 = self._ring[i0 % self._size]
        if frac == 0.0 or i0 == i1:
            return r0
        return (1.0 - frac) * r0 + frac * self._ring[i1 % self._size]

    def shaped(self, reference: ReferencePoint) -> ReferencePoint:
        """Store ``reference`` and return the shaped one (call once per period)."""
        row = self._ring[self._k % self._size]
        row[0:3], row[3:6], row[6:9] = reference[0], reference[1], reference[2]
        if self._k == 0:
            self._ring[:] = row
        self._k += 1
        s = np.zeros(9)
        for a, t in zip(self.shaper.amplitudes, self.shaper.times, strict=True):
            s += a * self._past(t)
        return ReferencePoint(
            (s[0], s[1], s[2]),
            (s[3], s[4], s[5]),
            (s[6], s[7], s[8]),
            reference[3],
            reference[4],
            reference[5],
        )

    def update(self, t: float, measurement: NDArray[np.float64], reference: ReferencePoint) -> Any:
        """The inner controller's command for the shaped reference, ``[U1..U4]`` (N)."""
        return self.inner.update(t, measurement, self.shaped(reference))
