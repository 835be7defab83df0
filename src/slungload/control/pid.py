"""Discrete PID controller (parallel form) with anti-windup and a filtered derivative.

The control law at step ``k`` (``dt`` the step, ``e = reference - measurement``)::

    u_k = clip(Kp e_k + I_k + Kd D_k, output_limits)
    I_k = clip(I_{k-1} + Ki e_k dt, integral_limits)     (unless conditional integration holds it)

``I`` is stored in output units, as the running sum of ``Ki e dt`` with the
gain of each step, so a change of ``Ki`` changes the future slope of the
integral but never makes the output jump. ``D`` is the derivative of the error
(``derivative_on="error"``) or of minus the measurement (``"measurement"``,
no derivative kick on reference steps), taken from the rates when the caller
passes them and otherwise from a backward difference (zero on the first call
after a reset), then optionally low-pass filtered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from slungload.control.channel import (
    KIND_PID,
    NO_TUNER,
    ChannelBank,
    TunerPacked,
    channel_update,
    new_memory,
    reset_memory,
)
from slungload.errors import ConfigError, InputError

__all__ = ["PID", "PIDConfig", "PIDGains", "pid_bank"]

_INF = math.inf


def _finite(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def _limits(name: str, value: tuple[float, float]) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be (low, high), got {value!r}") from None
    if math.isnan(lo) or math.isnan(hi) or not lo < hi:
        raise ConfigError(f"{name} needs low < high (infinite allowed), got ({lo}, {hi})")
    return lo, hi


@dataclass(frozen=True)
class PIDGains:
    """PID gains of the parallel form ``u = kp e + ki int e dt + kd de/dt``.

    Parameters
    ----------
    kp : float
        Proportional gain, output units per error unit.
    ki : float
        Integral gain, output units per (error unit * s).
    kd : float
        Derivative gain, output units per (error unit / s).

    """

    kp: float
    ki: float
    kd: float

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd"):
            object.__setattr__(self, name, _finite(f"PIDGains.{name}", getattr(self, name)))


@dataclass(frozen=True)
class PIDConfig:
    """Configuration of a :class:`PID` (and the base of a fuzzy PID).

    Parameters
    ----------
    gains : PIDGains
        The gains (for a fuzzy PID: the initial gains K0).
    output_limits : tuple of float
        ``(low, high)`` clamp of the command, output units; infinite allowed.
    integral_limits : tuple of float
        ``(low, high)`` clamp of the stored integral term, output units.
    derivative_on : {"error", "measurement"}
        Differentiate the error, or minus the measurement (no kick on reference steps).
    derivative_filter_tau : float
        Time constant of a first-order low-pass on the derivative, s; 0 = no filter.

    """

    gains: PIDGains
    output_limits: tuple[float, float] = (-_INF, _INF)
    integral_limits: tuple[float, float] = (-_INF, _INF)
    derivative_on: Literal["error", "measurement"] = "error"
    derivative_filter_tau: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.gains, PIDGains):
            raise ConfigError(f"PIDConfig.gains must be PIDGains, got {self.gains!r}")
        object.__setattr__(
            self, "output_limits", _limits("PIDConfig.output_limits", self.output_limits)
        )
        object.__setattr__(
            self, "integral_limits", _limits("PIDConfig.integral_limits", self.integral_limits)
        )
        if self.derivative_on not in ("error", "measurement"):
            raise ConfigError(
                f"PIDConfig.derivative_on must be 'error' or 'measurement', "
                f"got {self.derivative_on!r}"
            )
        tau = _finite("PIDConfig.derivative_filter_tau", self.derivative_filter_tau)
        if tau < 0.0:
            raise ConfigError(f"PIDConfig.derivative_filter_tau must be >= 0 s, got {tau}")
        object.__setattr__(self, "derivative_filter_tau", tau)


class PID:
    """Discrete parallel-form PID.

    Parameters
    ----------
    config : PIDConfig

    Attributes
    ----------
    p_term, i_term, d_term : float
        The three terms of the last command (output units); ``i_term`` is the
        stored integral.
    gains : PIDGains
        The gains used at the last step (for a plain PID, ``config.gains``).
    error : float
        Last error ``reference - measurement``.
    error_rate : float
        Last (filtered) error rate de/dt, error units per s.
    output : float
        Last command.

    Notes
    -----
    The step is :func:`slungload.control.channel.channel_update`, the kernel the
    cascade and the compiled loop run too.

    Derivative. With ``measurement_rate`` given, the rates are used exactly:
    de/dt = ``reference_rate - measurement_rate`` (``reference_rate`` defaults
    to 0) and the measurement-side derivative is ``-measurement_rate``.
    Otherwise backward differences over ``dt`` are used, zero on the first call
    after construction or :meth:`reset`. With ``derivative_filter_tau > 0`` both
    go through ``y_k = y_{k-1} + dt / (tau + dt) (x_k - y_{k-1})`` (backward
    Euler of ``tau y' + y = x``), started at the first raw value.

    Anti-windup. The candidate integral ``I + Ki e dt`` is clamped to
    ``integral_limits``; if the unclamped command with it exceeds an output
    limit and the increment pushes further that way, the integral is held
    (conditional integration).

    """

    def __init__(self, config: PIDConfig) -> None:
        if not isinstance(config, PIDConfig):
            raise ConfigError(f"{type(self).__name__} needs a PIDConfig, got {config!r}")
        self.config = config
        self.bank = self._bank()
        self.tuner_packed = self._tuner()
        self.memory = new_memory(self.bank)
        self.reset()

    def _bank(self) -> ChannelBank:
        """The settings as a one-channel bank; the fuzzy PID extends it."""
        return pid_bank(self.config)

    def _tuner(self) -> TunerPacked | tuple[()]:
        """The tuner the kernel is given: none for a PID; the fuzzy PID's own."""
        return NO_TUNER

    def reset(self) -> None:
        """Forget the integral, the derivative history and the diagnostics."""
        reset_memory(self.bank, self.memory)
        self.p_term = 0.0
        self.i_term = 0.0
        self.d_term = 0.0
        self.gains = self.config.gains
        self.error = 0.0
        self.error_rate = 0.0
        self.output = 0.0
        self._prev_error: float | None = None
        self._prev_measurement: float | None = None

    def update(
        self,
        reference: float,
        measurement: float,
        dt: float,
        reference_rate: float | None = None,
        measurement_rate: float | None = None,
    ) -> float:
        """Advance one step and return the command.

        Parameters
        ----------
        reference, measurement : float
            Set point and measured value (same units).
        dt : float
            Time since the last update, s (> 0).
        reference_rate, measurement_rate : float, optional
            Their time derivatives, units per s; if ``measurement_rate`` is given
            the derivative uses them exactly (``reference_rate`` defaults to 0).

        Returns
        -------
        float
            The command, within ``output_limits``.

        """
        r = _finite("reference", reference)
        y = _finite("measurement", measurement)
        dt = _finite("dt", dt)
        if dt <= 0.0:
            raise InputError(f"dt must be > 0 s, got {dt}")
        e = r - y
        if measurement_rate is not None:
            ydot = _finite("measurement_rate", measurement_rate)
            rdot = 0.0 if reference_rate is None else _finite("reference_rate", reference_rate)
            raw_de = rdot - ydot
            raw_dm = -ydot
        elif reference_rate is not None:
            raise InputError("reference_rate given without measurement_rate; give both or neither")
        else:
            raw_de = 0.0 if self._prev_error is None else (e - self._prev_error) / dt
            raw_dm = 0.0 if self._prev_measurement is None else -(y - self._prev_measurement) / dt
        self._prev_error, self._prev_measurement = e, y
        mem = self.memory
        u = float(channel_update(self.bank, self.tuner_packed, mem, 0, e, raw_de, raw_dm, dt))
        mem = self.memory
        self.p_term, self.i_term, self.d_term = (float(v) for v in mem.terms[0])
        self.gains = self._gains_used()
        self.error, self.error_rate = e, float(mem.rates[0, 0])
        self.output = u
        return u

    def _gains_used(self) -> PIDGains:
        return self.config.gains


def pid_bank(config: PIDConfig) -> ChannelBank:
    """``config`` as a one-channel :class:`~slungload.control.channel.ChannelBank` (a PID)."""
    g = config.gains
    (i_lo, i_hi), (u_lo, u_hi) = config.integral_limits, config.output_limits
    return ChannelBank(
        kind=np.array([KIND_PID], dtype=np.int64),
        gains=np.array([[g.kp, g.ki, g.kd]]),
        limits=np.array([[i_lo, i_hi, u_lo, u_hi]]),
        on_measurement=np.array([int(config.derivative_on == "measurement")], dtype=np.int64),
        tau=np.array([config.derivative_filter_tau]),
        ke=np.ones(1),
        kec=np.ones(1),
        scale=np.zeros((1, 3)),
    )
