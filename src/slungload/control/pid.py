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

from slungload.errors import ConfigError

__all__ = ["PID", "PIDConfig", "PIDGains"]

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
        self.reset()

    def reset(self) -> None:
        """Forget the integral, the derivative history and the diagnostics."""
        self.p_term = 0.0
        self.i_term = 0.0
        self.d_term = 0.0
        self.gains = self.config.gains
        self.error = 0.0
        self.error_rate = 0.0
        self.output = 0.0
        self._prev_error: float | None = None
        self._prev_measurement: float | None = None
        self._filt_error_rate: float | None = None
        self._filt_meas_rate: float | None = None

    def _select_gains(self, error: float, error_rate: float) -> PIDGains:
        """Gains of this step; the fuzzy PID overrides this."""
        return self.config.gains

    def _filter(self, prev: float | None, raw: float, dt: float) -> float:
        tau = self.config.derivative_filter_tau
        if tau == 0.0 or prev is None:
            return raw
        return prev + dt / (tau + dt) * (raw - prev)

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
            raise ValueError(f"dt must be > 0 s, got {dt}")
        e = r - y
        if measurement_rate is not None:
            ydot = _finite("measurement_rate", measurement_rate)
            rdot = 0.0 if reference_rate is None else _finite("reference_rate", reference_rate)
            raw_de = rdot - ydot
            raw_dm = -ydot
        elif reference_rate is not None:
            raise ValueError("reference_rate given without measurement_rate; give both or neither")
        else:
            raw_de = 0.0 if self._prev_error is None else (e - self._prev_error) / dt
            raw_dm = 0.0 if self._prev_measurement is None else -(y - self._prev_measurement) / dt
        de = self._filter(self._filt_error_rate, raw_de, dt)
        dm = self._filter(self._filt_meas_rate, raw_dm, dt)
        self._filt_error_rate, self._filt_meas_rate = de, dm
        self._prev_error, self._prev_measurement = e, y

        gains = self._select_gains(e, de)
        cfg = self.config
        p = gains.kp * e
        d = gains.kd * (de if cfg.derivative_on == "error" else dm)
        increment = gains.ki * e * dt
        i_lo, i_hi = cfg.integral_limits
        u_lo, u_hi = cfg.output_limits
        candidate = min(max(self.i_term + increment, i_lo), i_hi)
        u_free = p + candidate + d
        if (u_free > u_hi and increment > 0.0) or (u_free < u_lo and increment < 0.0):
            candidate = min(max(self.i_term, i_lo), i_hi)  # hold: no integration into saturation
        u = min(max(p + candidate + d, u_lo), u_hi)

        self.p_term, self.i_term, self.d_term = p, candidate, d
        self.gains = gains
        self.error, self.error_rate = e, de
        self.output = u
        return u
