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
``e'' + 2 wc e' + wc^2 e = 0``.

With an input lag ``tau > 0`` (the actuator's first-order time constant) the observer's
``b0 u`` is ``b0 v``, ``v`` the command through that lag (``v' = (u - v) / tau``,
sampled exactly for a held command): the ESO then models the input the plant gets,
and ``f`` holds no lag error, which at ``wo`` above ``1 / tau`` would feed back into the
law and destabilise it (``docs/controllers/adrc.md``, "Input lag").

Source: Z. Gao, "Scaling and bandwidth-parameterization based controller tuning",
ACC 2003. ``docs/controllers/adrc.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from slungload._jit import kernel, njit
from slungload.control.baselines import (
    attitude_setpoints,
    limits_for,
    packed_vehicle,
    scenario_data,
)
from slungload.control.cascade import CHANNELS, Limits, allocate_thrust, attitude_moments
from slungload.control.channel import (
    ChannelBank,
    ChannelMemory,
    channel_law,
    channel_rates,
    new_memory,
    reset_memory,
    stack_banks,
)
from slungload.control.interface import CompiledController
from slungload.control.kernels import register_kernel
from slungload.control.pid import PID, PIDConfig, PIDGains, pid_bank
from slungload.conventions import (
    CH_ALPHA,
    CH_BETA,
    CH_PHI,
    CH_PSI,
    CH_THETA,
    CH_X,
    CH_Y,
    CH_Z,
    IALPHA,
    IALPHAD,
    IBETA,
    IBETAD,
    IP,
    IPSI,
    IQ,
    IR,
    IVX,
    IVY,
    IVZ,
    IX,
    IY,
    IZ,
    REF_YAW_ACC,
    pack_reference,
)
from slungload.errors import ConfigError
from slungload.model.params import Params

__all__ = [
    "ADRC", "ADRCBandwidths", "ADRCConfig", "ADRCController", "ADRCMemory", "ADRCPacked",
    "ESOMemory", "adrc_reset", "adrc_step", "eso_error_2pct_time", "eso_law", "eso_settings",
    "eso_update", "new_eso_memory", "reset_eso",
]  # fmt: skip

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
    input_lag : float
        Time constant of the actuator's first-order lag between ``u`` and the plant,
        s (0: none); the ESO models it (module docstring).
    """

    wc: float
    wo: float
    b0: float = 1.0
    output_limit: float = math.inf
    input_lag: float = 0.0

    def __post_init__(self) -> None:
        for name in ("wc", "wo", "b0"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"adrc: {name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"adrc: {name} must be finite and > 0, got {value!r}")
        if not self.output_limit > 0:
            raise ConfigError(f"adrc: output_limit must be > 0, got {self.output_limit!r}")
        lag = self.input_lag
        if isinstance(lag, bool) or not isinstance(lag, int | float) or not 0 <= lag < math.inf:
            raise ConfigError(f"adrc: input_lag must be a finite number >= 0 s, got {lag!r}")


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


class ESOMemory(NamedTuple):
    """State of ``n`` ADRC channels, one row each, mutated by :func:`eso_law`.

    ``z`` (n, 3) the ESO's estimates of ``y``, ``yd`` and ``f``; ``last`` (n, 3) the
    last output ``u`` (with an input lag: its lagged value ``v``), the known input
    of that period and the reference rate ``rd``;
    ``started`` (n,) 1 once the observer has seen a measurement; ``terms`` (n, 3)
    the law's terms ``wc^2 (r - z1)``, ``-z3`` and ``2 wc (rd - z2)`` over ``b0``.
    """

    z: NDArray[np.float64]
    last: NDArray[np.float64]
    started: NDArray[np.int64]
    terms: NDArray[np.float64]


def eso_settings(configs: list[ADRCConfig]) -> NDArray[np.float64]:
    """Rows ``[wc, wo, b0, output_limit, wo^3, input_lag]`` of ``configs`` (:func:`eso_law`)."""
    # wo^3 by Python's pow, once: the same number the observer has always used
    rows = [[c.wc, c.wo, c.b0, c.output_limit, c.wo**3, c.input_lag] for c in configs]
    return np.array(rows, dtype=float)


def new_eso_memory(n: int) -> ESOMemory:
    """Fresh memory of ``n`` ADRC channels (as after a reset)."""
    return ESOMemory(np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n, dtype=np.int64),
                     np.zeros((n, 3)))  # fmt: skip


@njit(cache=True, inline="always")
def reset_eso(z, last, started, terms):  # type: ignore[no-untyped-def]
    """Clear the observers and the reference memory of every row."""
    for c in range(started.shape[0]):
        started[c] = 0
        for j in range(3):
            z[c, j] = 0.0
            last[c, j] = 0.0
            terms[c, j] = 0.0


@njit(cache=True, inline="always")
def eso_law(settings, z, last, started, terms, c, reference, measurement, dt, rd, md, known,
            has_known):  # type: ignore[no-untyped-def]  # fmt: skip
    """One period of ADRC channel ``c`` (the module docstring's law); return its output.

    ``settings`` rows are :func:`eso_settings`'; ``z``, ``last``, ``started``,
    ``terms`` the fields of :class:`ESOMemory`. The ESO advances by ``dt`` (s) with
    the last output and known input, then the law gives the new output from the
    reference ``reference``, ``rd`` and the measurement ``measurement``; ``md``, the
    measured rate, only starts the observer. ``has_known``: the caller adds ``known``
    to this output before the plant (and feeds the reference acceleration itself,
    so the law adds no ``rdd``).
    """
    wc, wo, b0, limit, wo3 = (
        settings[c, 0], settings[c, 1], settings[c, 2], settings[c, 3], settings[c, 4]
    )  # fmt: skip
    if started[c] == 0:  # start the observer on the first measurement
        z[c, 0], z[c, 1], z[c, 2] = measurement, md, 0.0
        started[c] = 1
        rdd = 0.0
    else:
        e = measurement - z[c, 0]
        z0 = z[c, 0] + dt * (z[c, 1] + 3.0 * wo * e)
        z1 = z[c, 1] + dt * (z[c, 2] + b0 * last[c, 0] + last[c, 1] + 3.0 * wo * wo * e)
        z2 = z[c, 2] + dt * (wo3 * e)
        z[c, 0], z[c, 1], z[c, 2] = z0, z1, z2
        rdd = (rd - last[c, 2]) / dt
    if has_known:
        rdd = 0.0
        last[c, 1] = known
    else:
        last[c, 1] = 0.0
    last[c, 2] = rd
    p = wc * wc * (reference - z[c, 0]) / b0
    d = 2.0 * wc * (rd - z[c, 1]) / b0
    i = -z[c, 2] / b0
    terms[c, 0], terms[c, 1], terms[c, 2] = p, i, d
    u = min(max(p + d + i + rdd / b0, -limit), limit)
    lag = settings[c, 5]
    if lag > 0.0:  # the lag's state at the end of this period, the command held over it
        last[c, 0] = last[c, 0] + (1.0 - math.exp(-dt / lag)) * (u - last[c, 0])
    else:
        last[c, 0] = u
    return u


@njit(cache=True)
def eso_update(settings, mem, c, reference, measurement, dt, rd, md, known, has_known):  # type: ignore[no-untyped-def]
    """:func:`eso_law` on an :class:`ESOMemory` (what :meth:`ADRC.update` calls)."""
    return eso_law(
        settings, mem.z, mem.last, mem.started, mem.terms, c, reference, measurement, dt, rd,
        md, known, has_known,
    )  # fmt: skip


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

    Notes
    -----
    The step is :func:`eso_law`, the kernel :func:`adrc_step` runs too; the channel
    is row ``index`` of ``settings`` and ``memory`` (its own one-row bundles, or a
    row of an :class:`ADRCController`'s, see :meth:`in_bank`).
    """

    def __init__(self, config: ADRCConfig) -> None:
        self._bind(config, eso_settings([config]), new_eso_memory(1), 0)

    @classmethod
    def in_bank(
        cls, config: ADRCConfig, settings: NDArray[np.float64], memory: ESOMemory, index: int
    ) -> ADRC:
        """The channel of row ``index`` of ``settings`` and ``memory`` (shared, not copied)."""
        ch = cls.__new__(cls)
        ch._bind(config, settings, memory, index)
        return ch

    def _bind(
        self, config: ADRCConfig, settings: NDArray[np.float64], memory: ESOMemory, index: int
    ) -> None:
        self.config = config
        self.settings = settings
        self.memory = memory
        self.index = index
        self.z = memory.z[index]  # a view: the row the kernel advances

    @property
    def p_term(self) -> float:
        """``wc^2 (r - z1) / b0`` of the last output."""
        return float(self.memory.terms[self.index, 0])

    @property
    def i_term(self) -> float:
        """``-z3 / b0`` of the last output (the disturbance rejection)."""
        return float(self.memory.terms[self.index, 1])

    @property
    def d_term(self) -> float:
        """``2 wc (rd - z2) / b0`` of the last output."""
        return float(self.memory.terms[self.index, 2])

    def reset(self) -> None:
        """Clear the observer and the reference memory."""
        mem, c = self.memory, self.index
        mem.z[c] = 0.0
        mem.last[c] = 0.0
        mem.started[c] = 0
        mem.terms[c] = 0.0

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
        return float(
            eso_update(
                self.settings,
                self.memory,
                self.index,
                float(reference),
                float(measurement),
                float(dt),
                0.0 if reference_rate is None else float(reference_rate),
                0.0 if measurement_rate is None else float(measurement_rate),
                0.0 if known_input is None else float(known_input),
                known_input is not None,
            )
        )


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


class ADRCPacked(NamedTuple):
    """An :class:`ADRCController` as :func:`adrc_step` takes it (read-only by convention).

    ``vehicle`` = [total mass (kg), g (m/s^2), L (m), Ix, Iy, Iz (kg m^2)];
    ``limits`` = [thrust_max (N), tilt_max (rad), moment_max (N m)]; the outer loop
    runs every ``outer_every`` calls with period ``outer_period`` (s), the attitude
    loop every call with ``inner_period`` (s); ``eso`` the :func:`eso_settings` rows
    of the ADRC channels x, y, z, phi, theta, psi (:data:`ADRC_CHANNELS`);
    ``swing`` the PD channels alpha, beta (rows 0, 1), run when ``swing_enabled``.
    """

    vehicle: NDArray[np.float64]
    limits: NDArray[np.float64]
    outer_every: int
    outer_period: float
    inner_period: float
    swing_enabled: bool
    eso: NDArray[np.float64]
    swing: ChannelBank


class ADRCMemory(NamedTuple):
    """What :func:`adrc_step` keeps between calls.

    ``eso`` the ADRC channels' memory (rows :data:`ADRC_CHANNELS`), ``swing`` the
    swing channels', ``force`` (3, N) and ``held`` = [U1 (N), phi_d (rad), theta_d
    (rad)] of the last outer period, the call counter ``calls``, scratch ``r``,
    ``m``, ``rd``, ``md`` (3 each: roll, pitch, yaw), and the recorded ``outputs``
    (8, :data:`~slungload.conventions.CHANNELS` order, m/s^2 and rad/s^2) and
    ``gains`` (8, 3; NaN: ADRC has no PID gains).
    """

    eso: ESOMemory
    swing: ChannelMemory
    force: NDArray[np.float64]
    held: NDArray[np.float64]
    calls: NDArray[np.int64]
    r: NDArray[np.float64]
    m: NDArray[np.float64]
    rd: NDArray[np.float64]
    md: NDArray[np.float64]
    outputs: NDArray[np.float64]
    gains: NDArray[np.float64]


@njit(cache=True, inline="always")
def adrc_outer(settings, z, last, started, terms, swing, sm, period, swing_enabled, veh, lim, y,
               ref, force, held, outputs):  # type: ignore[no-untyped-def]  # fmt: skip
    """The outer loop of :func:`adrc_step` on its parts (arguments as its fields).

    The swing PD (through the cascade's channel kernels), the position ESOs told the
    known part of their acceleration, the cascade's composition and limits
    (``allocate_thrust``).
    """
    ua = ub = 0.0
    if swing_enabled:  # rows 0, 1: alpha, beta; references 0
        channel_rates(swing, sm, 0, 0.0 - y[IALPHAD], -y[IALPHAD], period)
        ua = channel_law(swing, sm, 0, 0.0 - y[IALPHA], period)
        channel_rates(swing, sm, 1, 0.0 - y[IBETAD], -y[IBETAD], period)
        ub = channel_law(swing, sm, 1, 0.0 - y[IBETA], period)
    ax = eso_law(settings, z, last, started, terms, 0, ref[0], y[IX], period, ref[3], y[IVX],
                 ref[6] - ub, True)  # fmt: skip
    ay = eso_law(settings, z, last, started, terms, 1, ref[1], y[IY], period, ref[4], y[IVY],
                 ref[7] + ua, True)  # fmt: skip
    az = eso_law(settings, z, last, started, terms, 2, ref[2], y[IZ], period, ref[5], y[IVZ],
                 ref[8], True)  # fmt: skip
    outputs[CH_X], outputs[CH_Y], outputs[CH_Z] = ax, ay, az
    outputs[CH_ALPHA], outputs[CH_BETA] = ua, ub
    allocate_thrust(veh, lim, ref[6:9], ax, ay, az, ua, ub, y[IPSI], force, held)


@njit(cache=True, inline="always")
def adrc_attitude(settings, z, last, started, terms, r, m, rd, md, period, veh, lim, y, ref, held,
                  u, outputs):  # type: ignore[no-untyped-def]  # fmt: skip
    """The attitude loop of :func:`adrc_step`: ``AttitudeLoop``'s, with ADRC channels."""
    attitude_setpoints(held, y, ref, r, m, rd, md)
    for c in range(3):
        outputs[CH_PHI + c] = eso_law(settings, z, last, started, terms, 3 + c, r[c], m[c],
                                      period, rd[c], md[c], 0.0, False)  # fmt: skip
    u[0] = held[0]
    attitude_moments(veh, lim, outputs[CH_PHI], outputs[CH_THETA], outputs[CH_PSI], y[IP], y[IQ],
                     y[IR], ref[REF_YAW_ACC], u)  # fmt: skip


@kernel
def adrc_step(p, mem, y, ref, u):  # type: ignore[no-untyped-def]
    """One call of the ADRC cascade; writes ``u`` (4) = [U1, U2, U3, U4], N.

    ``y`` (16) is the measurement, ``ref`` (12) the reference sample in
    :data:`~slungload.sim.trajectories.REFERENCE_SIZE` order. The outer loop runs on
    every ``outer_every``-th call, starting with the first, and its results are held
    in between; the attitude loop runs every call. Writes ``mem.outputs``.
    """
    # the bundles' fields taken out in the calls themselves (docs/controllers.md)
    if mem.calls[0] % p.outer_every == 0:
        adrc_outer(
            p.eso, mem.eso.z, mem.eso.last, mem.eso.started, mem.eso.terms, p.swing, mem.swing,
            p.outer_period, p.swing_enabled, p.vehicle, p.limits, y, ref, mem.force, mem.held,
            mem.outputs,
        )  # fmt: skip
    mem.calls[0] += 1
    adrc_attitude(
        p.eso, mem.eso.z, mem.eso.last, mem.eso.started, mem.eso.terms, mem.r, mem.m, mem.rd,
        mem.md, p.inner_period, p.vehicle, p.limits, y, ref, mem.held, u, mem.outputs,
    )  # fmt: skip


@njit(cache=True)
def adrc_reset(p, mem):  # type: ignore[no-untyped-def]
    """``mem`` as fresh: observers, swing channels, held results, counter, scratch, records."""
    e = mem.eso
    reset_eso(e.z, e.last, e.started, e.terms)
    reset_memory(p.swing, mem.swing)
    for i in range(3):
        mem.force[i] = mem.held[i] = 0.0
        mem.r[i] = mem.m[i] = mem.rd[i] = mem.md[i] = 0.0
    mem.calls[0] = 0
    for i in range(mem.outputs.shape[0]):
        mem.outputs[i] = 0.0
        for j in range(3):
            mem.gains[i, j] = np.nan


def _row_memory(mem: ChannelMemory, i: int) -> ChannelMemory:
    """Row ``i`` of ``mem`` as a one-channel memory of views (the scratch ``dk`` shared)."""
    row = slice(i, i + 1)
    return mem._replace(
        integral=mem.integral[row], rates=mem.rates[row], started=mem.started[row],
        used=mem.used[row], terms=mem.terms[row], quantised=mem.quantised[row],
        output=mem.output[row],
    )  # fmt: skip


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
    input_lag : float
        Time constant of the first-order lag between the attitude channels' commands
        and the moments the plant gets, s (0: none): the rotors' motor time constant.
        The roll, pitch and yaw ESOs model it (:class:`ADRCConfig`); ``from_scenario``
        takes the scenario's (``[rotors] time_constant`` or
        ``actuators.motor_time_constant``) unless ``[adrc] input_lag`` is given.

    Notes
    -----
    The outer loop composes the force as the cascade does,
    ``F = Mt (a_ref + u_x - u_beta, a_ref + u_y + u_alpha, a_ref + g + u_z)``; each
    position ESO is told the known part (``a_ref - u_beta`` etc.), so its ``f`` is
    the unknown rest (the load's pull, wind, model error) and the swing loop is not
    cancelled as a disturbance. The limits and the attitude loop are the cascade's
    own kernels (``allocate_thrust``, and ``AttitudeLoop``'s setpoints and
    ``attitude_moments``), with ADRC channels. The roll, pitch and yaw outputs are
    clamped at ``moment_max / I`` (rad/s^2, the nominal inertia of the axis): the
    angular acceleration the moment limit lets through, so the ESO's input is the
    one the plant gets and its ``f`` does not wind up while the moment saturates.
    :meth:`update` runs :func:`adrc_step`, the kernel :meth:`compiled` hands the
    compiled loop;
    ``channels`` holds the channels as objects sharing its memory.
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
    input_lag: float = 0.0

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
        # the attitude outputs clamped at the angular acceleration the moment limit lets
        # through, so each ESO models the input the plant gets (ADRC's anti-windup)
        moment, p = self.limits.moment_max, self.params
        groups = {
            "x": (bw.position, self.position_limit),
            "y": (bw.position, self.position_limit),
            "z": (bw.height, self.position_limit),
            "phi": (bw.tilt, moment / p.Ix),
            "theta": (bw.tilt, moment / p.Iy),
            "psi": (bw.yaw, moment / p.Iz),
        }
        configs = [
            ADRCConfig(
                wc=wc, wo=wo, b0=self.b0, output_limit=lim,
                input_lag=self.input_lag if name in ("phi", "theta", "psi") else 0.0,
            )
            for name, ((wc, wo), lim) in groups.items()
        ]  # fmt: skip
        kp, kd = self.swing
        swing_config = PIDConfig(gains=PIDGains(kp, 0.0, kd), output_limits=(-5.0, 5.0))
        swing_bank = stack_banks([pid_bank(swing_config)] * 2)
        veh, lim = packed_vehicle(self.params, self.limits)
        self._params = ADRCPacked(
            veh, lim, self.outer_every, float(self.outer_period), float(self.inner_period),
            bool(self.swing_enabled), eso_settings(configs), swing_bank,
        )  # fmt: skip
        self._memory = ADRCMemory(
            eso=new_eso_memory(len(ADRC_CHANNELS)), swing=new_memory(swing_bank),
            force=np.zeros(3), held=np.zeros(3), calls=np.zeros(1, dtype=np.int64),
            r=np.zeros(3), m=np.zeros(3), rd=np.zeros(3), md=np.zeros(3),
            outputs=np.zeros(len(CHANNELS)), gains=np.full((len(CHANNELS), 3), np.nan),
        )  # fmt: skip
        self.channels: dict[str, Any] = {
            name: ADRC.in_bank(cfg, self._params.eso, self._memory.eso, i)
            for i, (name, cfg) in enumerate(zip(ADRC_CHANNELS, configs, strict=True))
        }
        for i, name in enumerate(("alpha", "beta")):
            pid = PID(swing_config)
            pid.memory = _row_memory(self._memory.swing, i)
            self.channels[name] = pid
        self._ref = np.zeros(12)
        self._u = np.zeros(4)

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
        rotors = getattr(scenario, "rotors", None)
        actuators = getattr(scenario, "actuators", None)
        if rotors is not None:
            kwargs["input_lag"] = rotors.time_constant
        elif actuators is not None:
            kwargs["input_lag"] = actuators.motor_time_constant
        table = getattr(scenario, "adrc", None)
        if table is not None:
            kwargs["bandwidths"] = table.bandwidths()
            kwargs["b0"] = table.b0
            if table.input_lag is not None:
                kwargs["input_lag"] = table.input_lag
        if isinstance(options.get("bandwidths"), dict) and "bandwidths" in kwargs:
            options = {**options, "bandwidths": {**kwargs["bandwidths"], **options["bandwidths"]}}
        return cls(**{**kwargs, **options})

    @property
    def outputs(self) -> NDArray[np.float64]:
        """Each channel's last output, shape (8,), :data:`CHANNELS` order (m/s^2, rad/s^2)."""
        return self._memory.outputs

    @property
    def force(self) -> NDArray[np.float64]:
        """The limited force of the last outer period, inertial frame, N, shape (3,)."""
        return self._memory.force

    def compiled(self) -> CompiledController:
        """:func:`adrc_step`, :func:`adrc_reset` and this controller's bundles (shared)."""
        return CompiledController(adrc_step, adrc_reset, self._params, self._memory)

    def reset(self) -> None:
        """Reset every channel and the rate counter."""
        adrc_reset(self._params, self._memory)

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
        """Return ``[U1, U2, U3, U4]`` (N) for this inner period."""
        pack_reference(reference, self._ref)
        y = np.ascontiguousarray(measurement, dtype=np.float64)
        adrc_step(self._params, self._memory, y, self._ref, self._u)
        return self._u.copy()

    def gains(self) -> NDArray[np.float64]:
        """Not PID gains: all NaN, shape (8, 3)."""
        return self._memory.gains.copy()


register_kernel(ADRCPacked, adrc_step, adrc_reset)
