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
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload._jit import njit
from slungload.control.interface import CompiledController, Controller, ReferencePoint
from slungload.control.kernels import controller_reset, controller_step, register_kernel
from slungload.conventions import pack_reference
from slungload.errors import ConfigError

__all__ = [
    "SHAPERS",
    "ShapedController",
    "Shaper",
    "ShaperMemory",
    "ShaperPacked",
    "make_shaper",
    "new_shaper_memory",
    "nominal_swing_frequency",
    "pack_shaper",
    "residual_vibration",
    "scenario_shaper",
    "shape_reference",
    "shaper_reset",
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


class ShaperPacked(NamedTuple):
    """A shaper as :func:`shape_reference` takes it (read-only by convention).

    ``amplitudes`` and ``times`` (n,) the impulse train (-, s); ``inner_period`` the
    time between two calls (s); ``size`` the length of the ring of past references
    (``ceil(duration / inner_period) + 2``).
    """

    amplitudes: NDArray[np.float64]
    times: NDArray[np.float64]
    inner_period: float
    size: int


class ShaperMemory(NamedTuple):
    """What :func:`shape_reference` keeps between calls.

    ``ring`` (size, 9) the past references' position, velocity and acceleration
    (call ``k`` in row ``k % size``); ``calls`` (1) the number of calls since the reset.
    """

    ring: NDArray[np.float64]
    calls: NDArray[np.int64]


def pack_shaper(shaper: Shaper, inner_period: float) -> ShaperPacked:
    """``shaper`` called every ``inner_period`` (s) as :func:`shape_reference` takes it."""
    return ShaperPacked(
        amplitudes=np.array(shaper.amplitudes, dtype=np.float64),
        times=np.array(shaper.times, dtype=np.float64),
        inner_period=float(inner_period),
        size=math.ceil(shaper.duration / inner_period) + 2,
    )


def new_shaper_memory(params: ShaperPacked) -> ShaperMemory:
    """Fresh :class:`ShaperMemory` for ``params`` (as after :func:`shaper_reset`)."""
    return ShaperMemory(ring=np.zeros((params.size, 9)), calls=np.zeros(1, dtype=np.int64))


@njit(cache=True, nogil=True)
def shape_reference(params, memory, ref):  # type: ignore[no-untyped-def]
    """Store the reference sample ``ref`` (12) and overwrite ``ref[0:9]`` with the shaped one.

    Call once per period, before the controller's step. ``ref`` is in
    :data:`~slungload.sim.trajectories.REFERENCE_SIZE` order; position, velocity and
    acceleration (0..8) become ``sum_i A_i r(t - t_i)``, the past references
    interpolated linearly between the periods, taken as the first one before the
    first call; yaw, its rate and acceleration (9..11) pass. No allocation.
    """
    amps, times, period, size = params.amplitudes, params.times, params.inner_period, params.size
    ring, calls = memory.ring, memory.calls
    k = calls[0]
    row = k % size
    for c in range(9):
        ring[row, c] = ref[c]
    if k == 0:  # the system at rest before the first reference
        for r in range(size):
            if r != row:
                for c in range(9):
                    ring[r, c] = ref[c]
    calls[0] = k + 1
    newest = k
    for c in range(9):
        ref[c] = 0.0
    for i in range(amps.size):
        steps = times[i] / period
        j = math.floor(steps)
        frac = steps - j
        i0 = max(newest - j, 0) % size
        i1 = max(newest - j - 1, 0) % size
        a = amps[i]
        if frac == 0.0 or i0 == i1:
            for c in range(9):
                ref[c] += a * ring[i0, c]
        else:
            for c in range(9):
                ref[c] += a * ((1.0 - frac) * ring[i0, c] + frac * ring[i1, c])


@njit(cache=True)
def shaper_reset(params, memory):  # type: ignore[no-untyped-def]
    """Memory as after a reset: no past references, the call counter at 0."""
    memory.ring[:] = 0.0
    memory.calls[0] = 0


class ShapedPacked(NamedTuple):
    """A shaper in front of a compiled kind: the shaper's bundle and the kind's."""

    shaper: ShaperPacked
    inner: Any


class ShapedMemory(NamedTuple):
    """The shaper's memory, the kind's and the shaped reference (12)."""

    shaper: ShaperMemory
    inner: Any
    ref: NDArray[np.float64]

    @property
    def outputs(self) -> NDArray[np.float64]:
        """The inner kind's channel outputs (8), which its step writes."""
        return self.inner.outputs

    @property
    def gains(self) -> NDArray[np.float64]:
        """The inner kind's channel gains (8, 3), which its step writes."""
        return self.inner.gains


@njit(cache=True, nogil=True)
def shaped_step(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
    """The inner kind's step on the shaped reference (``ref`` itself is left as it is)."""
    shaped = memory.ref
    for i in range(12):
        shaped[i] = ref[i]
    shape_reference(params.shaper, memory.shaper, shaped)
    controller_step(params.inner, memory.inner, y, shaped, u)


@njit(cache=True)
def shaped_reset(params, memory):  # type: ignore[no-untyped-def]
    """Reset the shaper and the inner kind."""
    shaper_reset(params.shaper, memory.shaper)
    controller_reset(params.inner, memory.inner)


register_kernel(ShapedPacked, shaped_step, shaped_reset)


def _as_controller(inner: Any, scenario: Any, options: dict[str, Any]) -> Controller:
    if not isinstance(inner, str):
        return inner
    from slungload.control.registry import KINDS
    from slungload.control.trust import check_allowed

    if inner not in {k.class_path for k in KINDS.values()}:
        check_allowed(inner, "controller.options.inner")  # a user's class runs its code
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
    :meth:`shaped` runs the kernel :func:`shape_reference` on
    :meth:`shaper_compiled`'s bundles, as the compiled loop does in front of the
    inner kind's step.
    """

    def __init__(self, inner: Controller, shaper: Shaper) -> None:
        self.inner = inner
        self.shaper = shaper
        self.inner_period = float(inner.inner_period)
        self._params = pack_shaper(shaper, self.inner_period)
        self._memory = new_shaper_memory(self._params)
        self._ref = np.zeros(12)

    def compiled(self) -> CompiledController | None:
        """The shaper in front of the inner kind's compiled step; None where it has none."""
        method = getattr(self.inner, "compiled", None)
        inner = method() if callable(method) else None
        if inner is None:
            return None
        params = ShapedPacked(self._params, inner.params)
        memory = ShapedMemory(self._memory, inner.memory, np.zeros(12))
        return CompiledController(shaped_step, shaped_reset, params, memory)

    def shaper_compiled(self) -> tuple[ShaperPacked, ShaperMemory]:
        """The bundles :func:`shape_reference` and :func:`shaper_reset` take (the ones in use)."""
        return self._params, self._memory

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
        shaper_reset(self._params, self._memory)
        self.inner.reset()

    def shaped(self, reference: ReferencePoint) -> ReferencePoint:
        """Store ``reference`` and return the shaped one (call once per period)."""
        ref = self._ref
        pack_reference(reference, ref)
        shape_reference(self._params, self._memory, ref)
        s = ref.tolist()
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
