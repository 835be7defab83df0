"""Linear ADRC (Gao's bandwidth parameterisation) on the channels of the cascade.

Each channel is taken as ``yd d = f + b0 u``: ``u`` the channel's output (an
acceleration the cascade scales by the nominal mass or inertia, so ``b0 = 1`` on a
nominal plant) and ``f`` everything else (coupling, disturbances, model error). A
third-order extended state observer (ESO) of bandwidth ``wo`` estimates ``y``,
``yd`` and ``f``::

    e = y - z1
    z1' = z2 + 3 wo e,   z2' = z3 + b0 u + 3 wo^2 e,   z3' = wo^3 e

(all observer poles at ``-wo``), integrated by forward Euler each period, and the
law cancels ``f`` and places both controller poles at ``-wc``::

    u = (wc^2 (r - z1) + 2 wc (rd - z2) + rdd - z3) / b0

``rdd`` is the backward difference of the reference rate (the channel interface
gives ``r`` and ``rd``). With a perfect estimate the tracking error obeys
``e'' + 2 wc e' + wc^2 e = 0``. Source: Z. Gao, "Scaling and bandwidth-
parameterization based controller tuning", ACC 2003. ``docs/controllers/adrc.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.control.baselines import AttitudeLoop, limits_for, scenario_data
from slungload.control.cascade import CHANNELS, Limits
from slungload.control.pid import PID, PIDConfig, PIDGains
from slungload.conventions import IALPHA, IALPHAD, IBETA, IBETAD, IPSI, IVX, IVY, IVZ, IX, IY, IZ
from slungload.errors import ConfigError
from slungload.model.params import Params

__all__ = ["ADRC", "ADRCBandwidths", "ADRCConfig", "ADRCController", "eso_error_2pct_time"]

ADRC_CHANNELS: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi")
"""The channels ADRC replaces; the swing channels keep the paper's PD."""


@dataclass(frozen=True)
class ADRCConfig:
    """One ADRC channel.

    Attributes
    ----------
    wc : float
        Controller bandwidth, rad/s (both closed-loop poles at ``-wc``).
    wo : float
        Observer bandwidth, rad/s (all three ESO poles at ``-wo``).
    b0 : float
        Input gain: channel acceleration per unit output (1 on a nominal plant).
    output_limit : float
        Clamp of ``|u|``, output units (infinite allowed).
    """

    wc: float
    wo: float
    b0: float = 1.0
    output_limit: float = math.inf

    def __post_init__(self) -> None:
        for name in ("wc", "wo", "b0"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"adrc: {name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"adrc: {name} must be finite and > 0, got {value!r}")
        if not self.output_limit > 0:
            raise ConfigError(f"adrc: output_limit must be > 0, got {self.output_limit!r}")


def eso_error_2pct_time(wo: float) -> float:
    """Time (s) for the ESO's estimate of a step in ``f`` to come within 2 % of it.

    The error of the disturbance estimate after a step ``d`` in ``f`` is
    ``d exp(-wo t) (1 + wo t + (wo t)^2 / 2)`` (the (3, 3) entry of the observer's
    resolvent, ``(s^2 + 3 wo s + 3 wo^2) / (s + wo)^3``); this returns the ``t``
    where that factor is 0.02, found by bisection: ``wo t = 7.517``.
    """

    def factor(tau: float) -> float:
        return math.exp(-tau) * (1.0 + tau + 0.5 * tau * tau) - 0.02

    lo, hi = 0.0, 50.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if factor(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi) / wo


class ADRC:
    """A linear ADRC channel with the :class:`~slungload.control.cascade.Channel` interface.

    Parameters
    ----------
    config : ADRCConfig

    Attributes
    ----------
    z : ndarray, shape (3,)
        ESO state: estimates of ``y``, ``yd`` and ``f``.
    p_term, i_term, d_term : float
        The law's terms of the last output: ``wc^2 (r - z1)``, ``-z3`` (the
        disturbance rejection) and ``2 wc (rd - z2)``, divided by ``b0``.
    """

    def __init__(self, config: ADRCConfig) -> None:
        self.config = config
        self.z = np.zeros(3)
        self.p_term = self.i_term = self.d_term = 0.0
        self._u = 0.0
        self._known = 0.0
        self._rd_prev: float | None = None
        self._started = False

    def reset(self) -> None:
        """Clear the observer and the reference memory."""
        self.z[:] = 0.0
        self.p_term = self.i_term = self.d_term = 0.0
        self._u = 0.0
        self._known = 0.0
        self._rd_prev = None
        self._started = False

    def update(
        self,
        reference: float,
        measurement: float,
        dt: float,
        reference_rate: float | None = None,
        measurement_rate: float | None = None,
        known_input: float | None = None,
    ) -> float:
        """Advance the ESO by ``dt`` (s) with the last input and return the new output.

        Parameters
        ----------
        reference, measurement : float
            ``r`` and ``y``, channel units.
        dt : float
            Period, s.
        reference_rate : float, optional
            ``rd``; 0 if not given.
        measurement_rate : float, optional
            Only used to start the observer; the ESO estimates the rate.
        known_input : float, optional
            Acceleration the caller adds to this output before it reaches the
            plant (reference feed-forward, swing compensation), channel units. It
            enters the observer's model, so ``f`` excludes it; and the law then adds
            no ``rdd`` of its own (the caller feeds the reference acceleration).
        """
        c = self.config
        wo, wc, b0 = c.wo, c.wc, c.b0
        z = self.z
        if not self._started:  # start the observer on the first measurement
            z[:] = (measurement, 0.0 if measurement_rate is None else measurement_rate, 0.0)
            self._started = True
        else:
            e = measurement - z[0]
            z0 = z[0] + dt * (z[1] + 3.0 * wo * e)
            z1 = z[1] + dt * (z[2] + b0 * self._u + self._known + 3.0 * wo * wo * e)
            z2 = z[2] + dt * (wo**3 * e)
            z[0], z[1], z[2] = z0, z1, z2
        rd = 0.0 if reference_rate is None else reference_rate
        rdd = 0.0 if self._rd_prev is None else (rd - self._rd_prev) / dt
        if known_input is not None:
            rdd = 0.0
        self._known = 0.0 if known_input is None else known_input
        self._rd_prev = rd
        self.p_term = wc * wc * (reference - z[0]) / b0
        self.d_term = 2.0 * wc * (rd - z[1]) / b0
        self.i_term = -z[2] / b0
        u = self.p_term + self.d_term + self.i_term + rdd / b0
        u = min(max(u, -c.output_limit), c.output_limit)
        self._u = u
        return u


@dataclass(frozen=True)
class ADRCBandwidths:
    """Default bandwidths (rad/s) per channel for the Table 1 airframe.

    Chosen to match the paper scenario's PID: ``wc`` near each PID's natural
    frequency ``sqrt(kp)`` (1.6 on x, y; 1.7 on z; 20 on roll and pitch; 10 on yaw),
    ``wo`` five to six times ``wc``.
    """

    position: tuple[float, float] = (1.6, 10.0)
    height: tuple[float, float] = (1.7, 10.0)
    tilt: tuple[float, float] = (20.0, 100.0)
    yaw: tuple[float, float] = (10.0, 60.0)


@dataclass
class ADRCController:
    """The paper's cascade with ADRC on x, y, z, roll, pitch and yaw.

    Parameters
    ----------
    params : Params
        Nominal plant (data).
    limits : Limits, optional
        Thrust, tilt and moment limits (default 2 (M + m) g, 35 deg, 2 N m).
    bandwidths : ADRCBandwidths or dict
        ``(wc, wo)`` per group (rad/s).
    b0 : float
        Input gain of every channel (1: nominal).
    position_limit : float
        Output clamp of the position channels, m/s^2 (the paper scenario's 6).
    swing : tuple of float
        ``(kp, kd)`` of the swing PD channels (paper: 0.5, 2.0), output limit 5 m/s^2.
    outer_period, inner_period : float
        Loop periods, s.
    swing_enabled : bool
        False switches the swing compensation off.

    Notes
    -----
    The outer loop composes the force as the cascade does,
    ``F = Mt (a_ref + u_x - u_beta, a_ref + u_y + u_alpha, a_ref + g + u_z)``; each
    position ESO is told the known part (``a_ref - u_beta`` etc.), so its ``f`` is
    the unknown rest (the load's pull, wind, model error) and the swing loop is not
    cancelled as a disturbance. The limits and the attitude loop are the cascade's
    own kernels (through :class:`~slungload.control.baselines.AttitudeLoop`), with
    ADRC channels.
    """

    params: Params = field(default_factory=Params)
    limits: Limits | None = None
    bandwidths: ADRCBandwidths | dict[str, Any] = field(default_factory=ADRCBandwidths)
    b0: float = 1.0
    position_limit: float = 6.0
    swing: tuple[float, float] = (0.5, 2.0)
    outer_period: float = 0.01
    inner_period: float = 0.001
    swing_enabled: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.bandwidths, dict):
            try:
                self.bandwidths = ADRCBandwidths(
                    **{k: tuple(v) for k, v in self.bandwidths.items()}
                )
            except TypeError as exc:
                names = ", ".join(ADRCBandwidths.__dataclass_fields__)
                raise ConfigError(f"adrc bandwidths: {exc}; allowed: {names}") from None
        bw = self.bandwidths
        ratio = self.outer_period / self.inner_period
        if not (self.inner_period > 0 and ratio >= 1 and abs(ratio - round(ratio)) < 1e-9):
            raise ConfigError("adrc: outer_period must be a whole multiple of inner_period")
        self.outer_every = round(ratio)
        self.limits = self.limits or limits_for(self.params)
        groups = {
            "x": (bw.position, self.position_limit),
            "y": (bw.position, self.position_limit),
            "z": (bw.height, self.position_limit),
            "phi": (bw.tilt, math.inf),
            "theta": (bw.tilt, math.inf),
            "psi": (bw.yaw, math.inf),
        }
        self.channels: dict[str, Any] = {
            name: ADRC(ADRCConfig(wc=wc, wo=wo, b0=self.b0, output_limit=lim))
            for name, ((wc, wo), lim) in groups.items()
        }
        kp, kd = self.swing
        for name in ("alpha", "beta"):
            self.channels[name] = PID(
                PIDConfig(gains=PIDGains(kp, 0.0, kd), output_limits=(-5.0, 5.0))
            )
        self.loop = AttitudeLoop(
            self.params,
            self.limits,
            self.inner_period,
            channels={c: self.channels[c] for c in ("phi", "theta", "psi")},
        )
        self.outputs = np.zeros(len(CHANNELS))
        self._k = 0

    @classmethod
    def from_scenario(cls, scenario: Any, **options: Any) -> ADRCController:
        """Nominal plant, limits, periods and the ``[adrc]`` table from ``scenario``.

        The swing PD is ``[controller.alpha]``'s, the position clamp
        ``controller.x.output_limit``; ``options`` as the class override them (a
        ``bandwidths`` dict only the groups it names).
        """
        data = scenario_data(scenario)
        ctrl = scenario.controller
        kwargs: dict[str, Any] = {
            "params": data["params"],
            "limits": data["limits"],
            "outer_period": data["outer_period"],
            "inner_period": data["inner_period"],
            "swing_enabled": ctrl.swing_enabled,
            "position_limit": ctrl.x.output_limit,
            "swing": (ctrl.alpha.kp, ctrl.alpha.kd),
        }
        table = getattr(scenario, "adrc", None)
        if table is not None:
            kwargs["bandwidths"] = table.bandwidths()
            kwargs["b0"] = table.b0
        if isinstance(options.get("bandwidths"), dict) and "bandwidths" in kwargs:
            options = {**options, "bandwidths": {**kwargs["bandwidths"], **options["bandwidths"]}}
        return cls(**{**kwargs, **options})

    def reset(self) -> None:
        """Reset every channel and the rate counter."""
        for ch in self.channels.values():
            ch.reset()
        self.loop.reset()
        self._k = 0
        self.outputs[:] = 0.0

    def _outer(self, y: NDArray[np.float64], ref: tuple) -> None:
        ch, out = self.channels, self.outputs
        dt = self.outer_period
        pos, vel, acc = ref[0], ref[1], ref[2]
        if self.swing_enabled:
            ua = ch["alpha"].update(0.0, y[IALPHA], dt, 0.0, y[IALPHAD])
            ub = ch["beta"].update(0.0, y[IBETA], dt, 0.0, y[IBETAD])
        else:
            ua = ub = 0.0
        known = (acc[0] - ub, acc[1] + ua, acc[2])
        ax = ch["x"].update(pos[0], y[IX], dt, vel[0], y[IVX], known[0])
        ay = ch["y"].update(pos[1], y[IY], dt, vel[1], y[IVY], known[1])
        az = ch["z"].update(pos[2], y[IZ], dt, vel[2], y[IVZ], known[2])
        out[0], out[1], out[2], out[6], out[7] = ax, ay, az, ua, ub
        self.loop.set_accelerations(acc, ax, ay, az, ua, ub, y[IPSI])

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
        """Return ``[U1, U2, U3, U4]`` (N) for this inner period."""
        if self._k % self.outer_every == 0:
            self._outer(measurement, reference)
        self._k += 1
        return self.loop.command(measurement, reference, self.outputs)

    def gains(self) -> NDArray[np.float64]:
        """Not PID gains: all NaN, shape (8, 3)."""
        return np.full((len(CHANNELS), 3), np.nan)
