"""The eight-channel anti-swing cascade of the paper (section 2.1, Fig. 2).

Three subsystems:

* position x, y, z -> commanded accelerations, with feed-forward of the reference
  acceleration and of gravity on z, times the total mass: virtual forces Ux, Uy, Uz;
* swing alpha, beta -> compensation added to the horizontal forces (beta, which
  moves the load along +x, feeds Ux; alpha, which moves it along -y, feeds Uy);
* (Ux, Uy, Uz) and yaw -> total thrust U1 and desired roll and pitch (the
  decoupling of the underactuated translation), then attitude phi, theta, psi ->
  U2, U3, U4.

The controller sees measurements and references only, never the plant: its
knowledge of the vehicle is the nominal :class:`VehicleConstants` it is given.
The measurement is a 16-vector in the plant's state order (``docs/conventions.md``).

Error convention for every channel: ``e = reference - measurement``; the swing
references are zero. Sign of the swing compensation: linearising the swing
equations at hover gives ``M l betadd = -Fx - (M + m) g beta`` and
``M l alphadd = Fy - (M + m) g alpha``, so a force along ``+betad`` in x and along
``-alphad`` in y removes swing energy. With ``e_beta = -beta`` and
``e_alpha = -alpha`` a PD on each error gives ``u_beta = -kd betad - ...`` and
``u_alpha = -kd alphad - ...``; hence ``Ux -= Mt u_beta`` and ``Uy += Mt u_alpha``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.control.channel import (
    KIND_FUZZY,
    NO_TUNER,
    ChannelBank,
    ChannelMemory,
    ExactTuner,
    TunerPacked,
    channel_law,
    channel_rates,
    new_memory,
    reset_memory,
    stack_banks,
    tuned_gains,
)
from slungload.control.interface import CompiledController, ReferencePoint
from slungload.control.kernels import register_kernel
from slungload.conventions import (
    CH_ALPHA,
    CH_BETA,
    CH_PHI,
    CH_PSI,
    CH_THETA,
    CH_X,
    CH_Y,
    CH_Z,
    CHANNELS,
    IALPHA,
    IALPHAD,
    IBETA,
    IBETAD,
    INNER_CHANNELS,
    IP,
    IPHI,
    IPSI,
    IQ,
    IR,
    ITHETA,
    IVX,
    IX,
    OUTER_CHANNELS,
    REF_ACC,
    REF_POS,
    REF_VEL,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
    TABLE1,
    pack_reference,
)
from slungload.errors import InputError
from slungload.fuzzy.compiled import engine_scratch

__all__ = [
    "CHANNELS", "INNER_CHANNELS", "OUTER_CHANNELS", "CascadeConfig", "CascadeController",
    "CascadeMemory", "CascadePacked", "Channel", "Limits", "VehicleConstants",
    "allocate_thrust", "attitude_moments", "attitude_step", "cascade_step", "new_cascade_memory",
    "pack_cascade", "reset_cascade_memory",
]  # fmt: skip


class Channel(Protocol):
    """A channel of the cascade: :class:`~slungload.control.pid.PID` or fuzzy PID.

    The cascade runs its channels through their packed settings (``bank``, a
    one-channel :class:`~slungload.control.channel.ChannelBank`), in one kernel.
    """

    bank: ChannelBank
    tuner_packed: TunerPacked | tuple[()]

    def reset(self) -> None:
        """Clear integrator and derivative memory."""
        ...


@dataclass(frozen=True)
class VehicleConstants:
    """The controller's nominal knowledge of the vehicle.

    Attributes
    ----------
    total_mass : float
        UAV plus load, kg.
    g : float
        Gravitational acceleration, m/s^2.
    L : float
        Arm length, m (moments are ``L * U2`` etc.).
    Ix, Iy, Iz : float
        Moments of inertia, kg m^2.
    """

    total_mass: float = TABLE1["M"] + TABLE1["m"]
    g: float = TABLE1["g"]
    L: float = TABLE1["L"]
    Ix: float = TABLE1["Ix"]
    Iy: float = TABLE1["Iy"]
    Iz: float = TABLE1["Iz"]

    def packed(self) -> NDArray[np.float64]:
        """``[total mass (kg), g (m/s^2), L (m), Ix, Iy, Iz (kg m^2)]``, as the kernels take it."""
        return np.array([self.total_mass, self.g, self.L, self.Ix, self.Iy, self.Iz])


@dataclass(frozen=True)
class Limits:
    """Actuator and attitude limits of a real airframe.

    Attributes
    ----------
    thrust_max : float
        Maximum total thrust, N (thrust is also >= 0).
    tilt_max : float
        Largest commanded tilt from vertical, rad.
    moment_max : float
        Largest roll, pitch or yaw moment magnitude, N m.
    """

    thrust_max: float = 2.0 * (TABLE1["M"] + TABLE1["m"]) * TABLE1["g"]
    tilt_max: float = math.radians(35.0)
    moment_max: float = 2.0

    def packed(self) -> NDArray[np.float64]:
        """``[thrust_max (N), tilt_max (rad), moment_max (N m)]``, as the kernels take it."""
        return np.array([self.thrust_max, self.tilt_max, self.moment_max])

    def __post_init__(self) -> None:
        if not (self.thrust_max > 0 and 0 < self.tilt_max < math.pi / 2 and self.moment_max > 0):
            raise InputError(
                "limits must satisfy thrust_max > 0, 0 < tilt_max < 90 deg, moment_max > 0; "
                f"got {self}"
            )


@dataclass(frozen=True)
class CascadeConfig:
    """Structure and rates of the cascade.

    Attributes
    ----------
    vehicle : VehicleConstants
        Nominal vehicle constants.
    limits : Limits
        Thrust, tilt and moment limits.
    outer_period : float
        Period of the position and swing loops, s.
    inner_period : float
        Period of the attitude loops, s; ``outer_period`` must be a whole multiple.
    swing_enabled : bool
        False switches the swing compensation off (ablation).
    """

    vehicle: VehicleConstants = VehicleConstants()
    limits: Limits = Limits()
    outer_period: float = 0.01
    inner_period: float = 0.001
    swing_enabled: bool = True

    @property
    def outer_every(self) -> int:
        """Inner periods per outer period."""
        return round(self.outer_period / self.inner_period)

    def __post_init__(self) -> None:
        ratio = self.outer_period / self.inner_period
        if not (self.inner_period > 0 and ratio >= 1 and abs(ratio - round(ratio)) < 1e-9):
            raise InputError(
                "outer_period must be a whole multiple (>= 1) of inner_period, got "
                f"{self.outer_period!r} and {self.inner_period!r}"
            )


class CascadePacked(NamedTuple):
    """A cascade as :func:`cascade_step` takes it (read-only by convention).

    ``vehicle`` = [total mass (kg), g (m/s^2), L (m), Ix, Iy, Iz (kg m^2)];
    ``limits`` = [thrust_max (N), tilt_max (rad), moment_max (N m)]; the outer loop
    runs every ``outer_every`` calls with period ``outer_period`` (s), the attitude
    loop every call with ``inner_period`` (s); ``channels`` holds the eight channels
    in :data:`~slungload.conventions.CHANNELS` order and ``tuner`` the tuner of its
    fuzzy channels.
    """

    vehicle: NDArray[np.float64]
    limits: NDArray[np.float64]
    outer_every: int
    outer_period: float
    inner_period: float
    swing_enabled: bool
    channels: ChannelBank
    tuner: TunerPacked | tuple[()]


class CascadeMemory(NamedTuple):
    """What :func:`cascade_step` keeps between calls.

    The channels' memory, the held outer-loop results ``held`` = [U1 (N), phi_d
    (rad), theta_d (rad)], the force ``force`` (3, N), the call counter ``calls``
    and scratch (8 each, by channel) for the channels' references ``reference``,
    measurements ``measured`` and their rates ``reference_rate``, ``measured_rate``.
    """

    channels: ChannelMemory
    held: NDArray[np.float64]
    force: NDArray[np.float64]
    calls: NDArray[np.int64]
    reference: NDArray[np.float64]
    measured: NDArray[np.float64]
    reference_rate: NDArray[np.float64]
    measured_rate: NDArray[np.float64]

    @property
    def outputs(self) -> NDArray[np.float64]:
        """Each channel's last output (8): what the loop records as ``out_*``."""
        return self.channels.output

    @property
    def gains(self) -> NDArray[np.float64]:
        """The gains each channel used last (8, 3): what the loop records as ``kp_*`` ..."""
        return self.channels.used


@njit(cache=True, inline="always")
def allocate_thrust(veh, lim, acc_ref, ax, ay, az, ua, ub, psi, force, held):  # type: ignore[no-untyped-def]
    """Turn the outer channels' accelerations into thrust and roll/pitch references.

    ``acc_ref`` (3) is the reference acceleration (m/s^2) fed forward; ``ax, ay, az``
    the position channels' and ``ua, ub`` the swing channels' outputs (m/s^2);
    ``psi`` the measured yaw (rad). Writes the force (N) into ``force`` (3) and
    ``[U1, phi_d, theta_d]`` into ``held`` (N, rad, rad). The signs of the swing
    compensation are derived in the module docstring.
    """
    mt, g = veh[0], veh[1]
    thrust_max, tilt_max = lim[0], lim[1]
    fx = mt * (acc_ref[0] + ax - ub)
    fy = mt * (acc_ref[1] + ay + ua)
    fz = mt * (acc_ref[2] + g + az)
    # thrust >= 0 and <= max; vertical force has priority over horizontal, and the
    # horizontal part is cut to the tilt limit
    fz = min(max(fz, 1e-6 * mt * g), thrust_max)
    h = math.hypot(fx, fy)
    h_max = min(fz * math.tan(tilt_max), math.sqrt(max(thrust_max**2 - fz * fz, 0.0)))
    if h > h_max:
        fx, fy = fx * h_max / h, fy * h_max / h
    force[0], force[1], force[2] = fx, fy, fz
    u1 = math.sqrt(fx * fx + fy * fy + fz * fz)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    held[0] = u1
    held[1] = math.asin(max(-1.0, min(1.0, (fx * spsi - fy * cpsi) / u1)))
    held[2] = math.atan2(fx * cpsi + fy * spsi, fz)


@njit(cache=True, inline="always")
def attitude_moments(veh, lim, a_phi, a_theta, a_psi, p, q, r, yaw_acc, u):  # type: ignore[no-untyped-def]
    """Write ``U2, U3, U4`` (N) into ``u[1:4]`` from the attitude channels' outputs.

    ``a_*`` are angular accelerations (rad/s^2), ``p, q, r`` the measured rates
    (rad/s), ``yaw_acc`` the reference yaw acceleration fed forward (rad/s^2). The
    gyroscopic terms of the paper's attitude equations are cancelled with the
    nominal inertias; each moment is cut to ``moment_max``.
    """
    L, Ix, Iy, Iz = veh[2], veh[3], veh[4], veh[5]
    u_max = lim[2] / L
    u2 = (Ix * a_phi - q * r * (Iy - Iz)) / L
    u3 = (Iy * a_theta - p * r * (Iz - Ix)) / L
    u4 = (Iz * (yaw_acc + a_psi) - p * q * (Ix - Iy)) / L
    u[1] = min(max(u2, -u_max), u_max)
    u[2] = min(max(u3, -u_max), u_max)
    u[3] = min(max(u4, -u_max), u_max)


@njit(cache=True, inline="always")
def _channels(bank, tuner, mem, first, last, r, y, rdot, ydot, dt):  # type: ignore[no-untyped-def]
    """Step channels ``first`` to ``last - 1`` with references ``r`` and measurements ``y``.

    ``r``, ``y`` and their rates ``rdot``, ``ydot`` are indexed by channel; ``dt`` is
    the period (s); the outputs land in ``mem.output``.
    """
    kind = bank.kind
    for c in range(first, last):
        e = r[c] - y[c]
        de = channel_rates(bank, mem, c, rdot[c] - ydot[c], -ydot[c], dt)
        if kind[c] == KIND_FUZZY:
            tuned_gains(bank, tuner, mem, c, e, de)
        channel_law(bank, mem, c, e, dt)


@njit(cache=True, inline="always")
def outer_kernel(bank, tuner, cm, r, m, rd, md, period, swing, veh, lim, y, ref, force, held):  # type: ignore[no-untyped-def]
    """The outer loop of :func:`cascade_step` on its parts (arguments as its fields).

    ``bank``, ``tuner``: the cascade's channels and tuner; ``cm`` the channels' memory;
    ``r``, ``m``, ``rd``, ``md`` the scratch :attr:`CascadeMemory.reference`,
    ``measured``, ``reference_rate``, ``measured_rate``; ``veh``, ``lim`` the vehicle
    and the limits.
    """
    # references, measurements and their rates of x, y, z; the swing references are 0
    for i in range(3):
        r[i], m[i] = ref[REF_POS + i], y[IX + i]
        rd[i], md[i] = ref[REF_VEL + i], y[IVX + i]
    r[CH_ALPHA], m[CH_ALPHA], rd[CH_ALPHA], md[CH_ALPHA] = 0.0, y[IALPHA], 0.0, y[IALPHAD]
    r[CH_BETA], m[CH_BETA], rd[CH_BETA], md[CH_BETA] = 0.0, y[IBETA], 0.0, y[IBETAD]
    _channels(bank, tuner, cm, CH_X, CH_Z + 1, r, m, rd, md, period)
    if swing:
        _channels(bank, tuner, cm, CH_ALPHA, CH_BETA + 1, r, m, rd, md, period)
    out = cm.output
    allocate_thrust(
        veh, lim, ref[REF_ACC : REF_ACC + 3], out[CH_X], out[CH_Y], out[CH_Z], out[CH_ALPHA],
        out[CH_BETA], y[IPSI], force, held,
    )  # fmt: skip


@njit(cache=True, inline="always")
def attitude_kernel(bank, tuner, cm, r, m, rd, md, period, veh, lim, y, ref, held, u):  # type: ignore[no-untyped-def]
    """The attitude loop of :func:`attitude_step` on its parts (arguments: :func:`outer_kernel`)."""
    r[CH_PHI], m[CH_PHI], rd[CH_PHI], md[CH_PHI] = held[1], y[IPHI], 0.0, y[IP]
    r[CH_THETA], m[CH_THETA], rd[CH_THETA], md[CH_THETA] = held[2], y[ITHETA], 0.0, y[IQ]
    r[CH_PSI], m[CH_PSI] = ref[REF_YAW], y[IPSI]
    rd[CH_PSI], md[CH_PSI] = ref[REF_YAW_RATE], y[IR]
    _channels(bank, tuner, cm, CH_PHI, CH_PSI + 1, r, m, rd, md, period)
    out = cm.output
    u[0] = held[0]
    attitude_moments(
        veh, lim, out[CH_PHI], out[CH_THETA], out[CH_PSI], y[IP], y[IQ], y[IR], ref[REF_YAW_ACC], u
    )


# Why the two kernels above take their bundles' fields one by one: where a kernel is
# compiled with numba's reference counts (called from Python, by CascadeController),
# numba counts a reference for every array it takes out of a tuple and removes those
# counts only where it can see a take and its release together, as in a call's own
# arguments. The loop compiles without counts (slungload._jit.kernel).


@njit(cache=True, inline="always")
def cascade_step(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
    """One call of the cascade ``params`` with its ``memory``; writes ``u`` (4) = [U1..U4], N.

    ``y`` (16) is the measurement, ``ref`` (12) the reference sample in
    :data:`~slungload.sim.trajectories.REFERENCE_SIZE` order. The outer loop
    (position and swing) runs on every ``outer_every``-th call, starting with the
    first, and its results are held in between; the attitude loop runs every call.
    The yaw reference is sampled here, at the attitude loop's rate.
    """
    if memory.calls[0] % params.outer_every == 0:
        outer_kernel(
            params.channels, params.tuner, memory.channels, memory.reference, memory.measured,
            memory.reference_rate, memory.measured_rate, params.outer_period,
            params.swing_enabled, params.vehicle, params.limits, y, ref, memory.force,
            memory.held,
        )  # fmt: skip
    memory.calls[0] += 1
    attitude_step(params, memory, y, ref, u)


@njit(cache=True, inline="always")
def attitude_step(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
    """The attitude loop of :func:`cascade_step` alone; writes ``u`` (4), N.

    Flies the held ``memory.held`` = [U1 (N), phi_d (rad), theta_d (rad)] and the yaw
    reference ``ref[REF_YAW:]`` (rad, rad/s, rad/s^2); the outer loop and the call
    counter are left alone. ``slungload.envs``'s ``"attitude"`` action mode writes
    ``memory.held`` itself and calls this.
    """
    attitude_kernel(
        params.channels, params.tuner, memory.channels, memory.reference, memory.measured,
        memory.reference_rate, memory.measured_rate, params.inner_period, params.vehicle,
        params.limits, y, ref, memory.held, u,
    )  # fmt: skip


class CascadeController:
    """Eight channels, position and swing outside, attitude inside.

    Parameters
    ----------
    config : CascadeConfig
        Structure, rates, limits.
    channels : mapping of str to Channel
        One :class:`~slungload.control.pid.PID` or fuzzy PID per name in
        :data:`CHANNELS`. Position and swing channels output accelerations (m/s^2),
        attitude channels angular accelerations (rad/s^2); the cascade multiplies by
        mass or inertia. The fuzzy channels must share one tuner.

    Notes
    -----
    Call :meth:`update` once per ``inner_period``; the outer loop runs on every
    ``outer_every``-th call, starting with the first, and its outputs are held
    in between. The attitude loops cancel the gyroscopic terms of the simplified
    attitude equations with the nominal inertias and feed the yaw reference's
    acceleration forward. :meth:`update` runs :func:`cascade_step`, the kernel of
    the compiled loop, on :meth:`packed`.
    """

    def __init__(self, config: CascadeConfig, channels: Mapping[str, Channel]) -> None:
        missing = [c for c in CHANNELS if c not in channels]
        if missing:
            raise InputError(f"cascade needs a controller for every channel; missing {missing}")
        self.config = config
        self.channels = {c: channels[c] for c in CHANNELS}
        chans = [self.channels[c] for c in CHANNELS]
        fuzzy = [ch.tuner_packed for ch in chans if ch.bank.kind[0] == KIND_FUZZY]
        if any(t is not fuzzy[0] for t in fuzzy):
            raise InputError("the fuzzy channels of one cascade must share one tuner")
        tuner = fuzzy[0] if fuzzy else NO_TUNER
        if isinstance(tuner, ExactTuner):
            # working arrays of its own: the compiled loop runs without the GIL, so two
            # cascades may evaluate at once in two threads
            tuner = tuner._replace(scratch=engine_scratch(tuner.engine))
        self._packed = pack_cascade(config, stack_banks([ch.bank for ch in chans]), tuner)
        self.memory = new_cascade_memory(self._packed)
        self._u = np.zeros(4)
        self._ref = np.zeros(12)

    def packed(self) -> CascadePacked:
        """The cascade as :func:`cascade_step` and the compiled loop take it."""
        return self._packed

    def compiled(self) -> CompiledController:
        """The cascade as the compiled loop flies it: its kernels on its own bundles."""
        return CompiledController(cascade_step, reset_cascade_memory, self._packed, self.memory)

    @property
    def inner_period(self) -> float:
        """Time between two calls of :meth:`update`, s."""
        return self.config.inner_period

    @property
    def outputs(self) -> NDArray[np.float64]:
        """Each channel's last output, shape (8,), :data:`CHANNELS` order."""
        return self.memory.channels.output

    @property
    def force(self) -> NDArray[np.float64]:
        """The force the outer loop asked for, inertial frame, N, shape (3,)."""
        return self.memory.force

    @property
    def thrust(self) -> float:
        """Total thrust U1 of the last outer step, N."""
        return float(self.memory.held[0])

    @property
    def attitude_ref(self) -> NDArray[np.float64]:
        """Roll and pitch references of the last outer step, rad, shape (2,)."""
        return self.memory.held[1:3]

    def reset(self) -> None:
        """Reset every channel and the rate counter."""
        reset_cascade_memory(self._packed, self.memory)

    def update(
        self, t: float, measurement: NDArray[np.float64], reference: ReferencePoint
    ) -> NDArray[np.float64]:
        """Return ``u = [U1, U2, U3, U4]`` (N) for this inner period.

        Parameters
        ----------
        t : float
            Time, s (from the simulator, never the wall clock).
        measurement : ndarray, shape (16,)
            Measured state, plant state order, SI units.
        reference : ReferencePoint
            Reference (position, velocity, acceleration, yaw, yaw rate, yaw acceleration).
        """
        pack_reference(reference, self._ref)
        y = np.ascontiguousarray(measurement, dtype=np.float64)
        cascade_step(self._packed, self.memory, y, self._ref, self._u)
        return self._u.copy()

    def gains(self) -> NDArray[np.float64]:
        """Gains each channel used last, shape (8, 3): rows :data:`CHANNELS`, cols (kp, ki, kd)."""
        return self.memory.channels.used.copy()


def pack_cascade(
    config: CascadeConfig, channels: ChannelBank, tuner: TunerPacked | tuple[()]
) -> CascadePacked:
    """``config``, the channels' bank and their tuner as :func:`cascade_step` takes them."""
    return CascadePacked(
        vehicle=config.vehicle.packed(),
        limits=config.limits.packed(),
        outer_every=config.outer_every,
        outer_period=config.outer_period,
        inner_period=config.inner_period,
        swing_enabled=config.swing_enabled,
        channels=channels,
        tuner=tuner,
    )


def new_cascade_memory(cp: CascadePacked) -> CascadeMemory:
    """Fresh memory for the cascade ``cp`` (as after a reset)."""
    return CascadeMemory(
        new_memory(cp.channels), np.zeros(3), np.zeros(3), np.zeros(1, dtype=np.int64),
        *(np.zeros(len(CHANNELS)) for _ in range(4)),
    )  # fmt: skip


@njit(cache=True)
def reset_cascade_memory(params, memory):  # type: ignore[no-untyped-def]
    """Forget everything: channel memories, held outer results, the call counter."""
    mem = memory
    reset_memory(params.channels, mem.channels)
    for i in range(3):
        mem.held[i] = 0.0
        mem.force[i] = 0.0
    mem.calls[0] = 0


register_kernel(CascadePacked, cascade_step, reset_cascade_memory)
