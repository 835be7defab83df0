"""Pieces the anti-swing baselines share: nominal data, design-time linear models, helpers.

The baselines of ``docs/controllers/`` (LQI, ADRC, input shaping, the geometric
controller, MPC) all see the plant only as data: a :class:`~slungload.model.Params`
of nominal values and a :class:`~slungload.control.cascade.Limits`. The linear
models they are designed on come from the plant's equations, evaluated at design
time (:func:`hover_linearisation`, :func:`translation_model`), never inside
``update``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.control.cascade import (
    Limits,
    VehicleConstants,
    allocate_thrust,
    attitude_moments,
)
from slungload.control.channel import (
    ChannelBank,
    ChannelMemory,
    channel_law,
    channel_rates,
    new_memory,
    reset_memory,
    stack_banks,
)
from slungload.control.pid import PIDConfig, PIDGains, pid_bank
from slungload.conventions import (
    CH_PHI,
    CH_PSI,
    IP,
    IPHI,
    IPSI,
    IQ,
    IR,
    ITHETA,
    PLANT_KEYS,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
)
from slungload.model.dynamics import dynamics, translational_accelerations
from slungload.model.params import Params

__all__ = [
    "AttitudeGains",
    "AttitudeLoop",
    "AttitudeMemory",
    "AttitudePacked",
    "attitude_command",
    "attitude_loop_step",
    "attitude_setpoints",
    "cable_cone",
    "cable_cone_kernel",
    "force_kernel",
    "heading_rotation",
    "hover_linearisation",
    "limits_for",
    "new_attitude_memory",
    "nominal_params",
    "pack_attitude",
    "packed_vehicle",
    "reset_attitude_memory",
    "rotate_to_heading",
    "scenario_data",
    "translation_model",
    "vehicle_constants",
    "zoh",
]

# central-difference step of the design-time Jacobians (truncation ~ h^2 |f'''|,
# round-off ~ eps |f| / h: both ~ 1e-10 at hover)
_JACOBIAN_STEP = 1e-5

TRANSLATION_STATES: tuple[str, ...] = (
    "x", "y", "z", "alpha", "beta", "xd", "yd", "zd", "alphad", "betad",
)  # fmt: skip
"""State order of :func:`translation_model`."""


def vehicle_constants(params: Params) -> VehicleConstants:
    """The nominal vehicle constants of ``params`` (total mass kg, g m/s^2, L m, I kg m^2)."""
    return VehicleConstants(
        total_mass=params.M + params.m,
        g=params.g,
        L=params.L,
        Ix=params.Ix,
        Iy=params.Iy,
        Iz=params.Iz,
    )


def limits_for(
    params: Params,
    thrust_max_ratio: float = 2.0,
    tilt_max: float = math.radians(35.0),
    moment_max: float = 2.0,
) -> Limits:
    """Limits with the thrust bound a ratio of the hover thrust (ratio, rad, N m)."""
    return Limits(
        thrust_max=thrust_max_ratio * params.hover_thrust,
        tilt_max=tilt_max,
        moment_max=moment_max,
    )


# descriptive scenario keys of [controller.nominal] -> the paper's symbols (Params)
_NOMINAL_KEYS = {key: symbol for symbol, key in PLANT_KEYS.items()}


def nominal_params(scenario: Any) -> Params:
    """The plant the controller assumes: ``[plant]`` with ``[controller.nominal]`` applied.

    The one place the two are merged (the cascade's builder reads it too).
    """
    values = scenario.plant.params().to_dict()
    for key, value in scenario.controller.nominal.model_dump().items():
        if value is not None:  # the paper's symbol or its descriptive scenario key
            values[_NOMINAL_KEYS.get(key, key)] = value
    return Params(**values)


def scenario_data(scenario: Any) -> dict[str, Any]:
    """Nominal plant, limits, periods and attitude gains of a scenario, read as plain data.

    Parameters
    ----------
    scenario : slungload.sim.scenario.Scenario
        A validated scenario; only its fields are read (this module does not import ``sim``).

    Returns
    -------
    dict
        ``params`` (Params, the plant with ``[controller.nominal]`` applied),
        ``limits`` (Limits), ``outer_period`` and ``inner_period`` (s) and
        ``attitude`` (AttitudeGains from ``[controller.phi]``, ``theta``, ``psi``).
    """
    ctrl = scenario.controller
    params = nominal_params(scenario)
    lim = scenario.limits
    return {
        "params": params,
        "limits": limits_for(params, lim.thrust_max_ratio, lim.tilt_max, lim.moment_max),
        "outer_period": ctrl.outer_period,
        "inner_period": ctrl.inner_period,
        "attitude": AttitudeGains(
            roll=(ctrl.phi.kp, ctrl.phi.kd),
            pitch=(ctrl.theta.kp, ctrl.theta.kd),
            yaw=(ctrl.psi.kp, ctrl.psi.kd),
        ),
    }


def _jacobian(f: Any, x0: NDArray, n_out: int) -> NDArray[np.float64]:
    """Central-difference Jacobian of ``f`` at ``x0``."""
    jac = np.empty((n_out, x0.size))
    for j in range(x0.size):
        h = np.zeros_like(x0)
        h[j] = _JACOBIAN_STEP
        jac[:, j] = (np.asarray(f(x0 + h)) - np.asarray(f(x0 - h))) / (2.0 * _JACOBIAN_STEP)
    return jac


def hover_linearisation(params: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The plant linearised at hover (yaw 0, load hanging still), ``dx = A x + B u``.

    Parameters
    ----------
    params : Params
        Nominal plant.

    Returns
    -------
    A : ndarray, shape (16, 16)
    B : ndarray, shape (16, 4)
        State order of ``docs/conventions.md``; inputs ``[U1, U2, U3, U4]`` (N).

    Notes
    -----
    Central differences of :func:`slungload.model.dynamics` (exact to ~1e-10 at
    hover); the test holds them against python-control's ``linearize``.
    """
    x0 = np.zeros(16)
    u0 = np.array([params.hover_thrust, 0.0, 0.0, 0.0])
    a = _jacobian(lambda x: dynamics(0.0, x, u0, params), x0, 16)
    b = _jacobian(lambda u: dynamics(0.0, x0, u, params), u0, 16)
    return a, b


def translation_model(params: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Translation and swing linearised at hover, with the world-frame force as input.

    Parameters
    ----------
    params : Params
        Nominal plant.

    Returns
    -------
    A : ndarray, shape (10, 10)
    B : ndarray, shape (10, 3)
        State :data:`TRANSLATION_STATES` (m, rad, m/s, rad/s); input the deviation
        of the thrust vector from hover, world frame, N.

    Notes
    -----
    The outer model of a cascade whose attitude loop is fast: the thrust vector is
    treated as an input. Central differences of
    :func:`slungload.model.dynamics.translational_accelerations`; the result is
    ``Mt xdd + m l betadd = Fx``, ``M l betadd = -Fx - Mt g beta`` and the same in
    y with ``alpha`` and the opposite sign (``docs/conventions.md``).
    """
    f0 = params.hover_thrust

    def accel(z: NDArray) -> NDArray:
        a, b, ad, bd = z[0], z[1], z[2], z[3]
        xdd, ydd, zdd, add, bdd, _ = translational_accelerations(
            a, b, ad, bd, (z[4], z[5], f0 + z[6]), (0.0, 0.0, 0.0), params
        )
        return np.array([xdd, ydd, zdd, add, bdd])

    jac = _jacobian(accel, np.zeros(7), 5)
    A = np.zeros((10, 10))
    A[:5, 5:] = np.eye(5)
    A[5:, 3:5] = jac[:, 0:2]
    A[5:, 8:10] = jac[:, 2:4]
    B = np.zeros((10, 3))
    B[5:, :] = jac[:, 4:7]
    return A, B


def zoh(
    A: NDArray[np.float64], B: NDArray[np.float64], period: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Zero-order-hold discretisation over ``period`` (s): ``x+ = Ad x + Bd u``."""
    n, k = B.shape
    big = np.zeros((n + k, n + k))
    big[:n, :n] = A * period
    big[:n, n:] = B * period
    e = scipy.linalg.expm(big)
    return e[:n, :n], e[:n, n:]


@njit(cache=True, inline="always")
def rotate_to_heading(psi, vx, vy):  # type: ignore[no-untyped-def]
    """A horizontal world vector expressed in the heading frame of yaw ``psi`` (rad).

    A numba kernel (the compiled LQI inlines it); returns ``(v_forward, v_left)``.
    """
    return heading_rotation(math.cos(psi), math.sin(psi), vx, vy)


@njit(cache=True, inline="always")
def heading_rotation(c, s, vx, vy):  # type: ignore[no-untyped-def]
    """:func:`rotate_to_heading` with ``c, s = cos psi, sin psi`` given (one pair per period)."""
    return c * vx + s * vy, -s * vx + c * vy


@njit(cache=True, inline="always")
def cable_cone_kernel(ax, ay, az, g):  # type: ignore[no-untyped-def]
    """:func:`cable_cone` on the three components ``ax, ay, az`` (m/s^2); numba kernel."""
    az = az + g
    norm = math.sqrt(ax * ax + ay * ay + az * az)
    nx, ny, nz = -ax / norm, -ay / norm, -az / norm
    return math.atan2(-ny, -nz), math.asin(max(-1.0, min(1.0, nx)))


def cable_cone(acc: Sequence[float], g: float) -> tuple[float, float]:
    """Swing angles ``(alpha, beta)`` (rad) of a load riding steadily at acceleration ``acc``.

    In a steady acceleration ``a`` (m/s^2) the cable lines up with ``-(a + g e_z)``;
    with ``n = (sin beta, -sin alpha cos beta, -cos alpha cos beta)`` this gives
    ``beta = asin(n_x)`` and ``alpha = atan2(-n_y, -n_z)``. Runs
    :func:`cable_cone_kernel`, which the compiled controllers inline.
    """
    alpha, beta = cable_cone_kernel(float(acc[0]), float(acc[1]), float(acc[2]), float(g))
    return float(alpha), float(beta)


@dataclass(frozen=True)
class AttitudeGains:
    """PD gains ``(kp, kd)`` of the cascade's attitude channels (1/s^2, 1/s).

    The defaults are the paper scenario's (``data/paper.toml``).
    """

    roll: tuple[float, float] = (400.0, 40.0)
    pitch: tuple[float, float] = (400.0, 40.0)
    yaw: tuple[float, float] = (100.0, 20.0)


def packed_vehicle(params: Params, limits: Limits) -> tuple[NDArray, NDArray]:
    """The nominal vehicle and limits as the cascade's kernels take them (``CascadePacked``)."""
    return vehicle_constants(params).packed(), limits.packed()


class AttitudePacked(NamedTuple):
    """The attitude loop as its kernels take it (read-only by convention).

    ``vehicle`` = [total mass (kg), g (m/s^2), L (m), Ix, Iy, Iz (kg m^2)];
    ``limits`` = [thrust_max (N), tilt_max (rad), moment_max (N m)];
    ``inner_period`` the attitude period (s); ``channels`` the PD channels of
    roll, pitch and yaw (rows 0, 1, 2: a :class:`~slungload.control.channel.ChannelBank`).
    """

    vehicle: NDArray[np.float64]
    limits: NDArray[np.float64]
    inner_period: float
    channels: ChannelBank


class AttitudeMemory(NamedTuple):
    """What the attitude loop keeps between calls.

    ``channels`` the roll, pitch and yaw channels' memory; ``force`` (3, N) the
    limited thrust vector; ``held`` = [U1 (N), phi_d (rad), theta_d (rad)]; scratch
    (3 each, rows as ``channels``) for the channels' references ``r``,
    measurements ``m`` and their rates ``rd``, ``md``, and ``acc`` (3, m/s^2) for
    :func:`force_kernel`.
    """

    channels: ChannelMemory
    force: NDArray[np.float64]
    held: NDArray[np.float64]
    r: NDArray[np.float64]
    m: NDArray[np.float64]
    rd: NDArray[np.float64]
    md: NDArray[np.float64]
    acc: NDArray[np.float64]


def pack_attitude(params: Params, limits: Limits, inner_period: float,
                  gains: AttitudeGains) -> AttitudePacked:  # fmt: skip
    """The attitude loop of ``params``, ``limits`` and PD ``gains`` as its kernels take it."""
    veh, lim = packed_vehicle(params, limits)
    bank = stack_banks(
        [
            pid_bank(PIDConfig(gains=PIDGains(kp, 0.0, kd), derivative_on="error"))
            for kp, kd in (gains.roll, gains.pitch, gains.yaw)
        ]
    )
    return AttitudePacked(veh, lim, float(inner_period), bank)


def new_attitude_memory(ap: AttitudePacked) -> AttitudeMemory:
    """Fresh memory for the attitude loop ``ap`` (as after a reset)."""
    return AttitudeMemory(new_memory(ap.channels), *(np.zeros(3) for _ in range(7)))


@njit(cache=True)
def reset_attitude_memory(ap, mem):  # type: ignore[no-untyped-def]
    """Forget the channels' memory, the force and the held thrust and attitude references."""
    reset_memory(ap.channels, mem.channels)
    for i in range(3):
        mem.force[i] = 0.0
        mem.held[i] = 0.0


@njit(cache=True, inline="always")
def force_kernel(veh, lim, fx, fy, fz, psi, acc, force, held):  # type: ignore[no-untyped-def]
    """Command the thrust vector ``(fx, fy, fz)`` (world frame, N) at measured yaw ``psi`` (rad).

    Limited as the cascade limits its force (:func:`~slungload.control.cascade.allocate_thrust`
    of the acceleration ``f / Mt - g e3``, ``acc`` (3) its scratch); writes ``force`` (3, N)
    and ``held`` = [U1 (N), phi_d (rad), theta_d (rad)].
    """
    mt, g = veh[0], veh[1]
    acc[0], acc[1], acc[2] = fx / mt, fy / mt, fz / mt - g
    allocate_thrust(veh, lim, acc, 0.0, 0.0, 0.0, 0.0, 0.0, psi, force, held)


@njit(cache=True, inline="always")
def attitude_setpoints(held, y, ref, r, m, rd, md):  # type: ignore[no-untyped-def]
    """References, measurements and their rates of roll, pitch, yaw into ``r, m, rd, md`` (3).

    Roll and pitch track ``held[1:3]`` (rad) with zero reference rates, yaw the
    reference ``ref[REF_YAW]``, ``ref[REF_YAW_RATE]`` (rad, rad/s); the measured rates are
    ``p, q, r``.
    """
    r[0], m[0], rd[0], md[0] = held[1], y[IPHI], 0.0, y[IP]
    r[1], m[1], rd[1], md[1] = held[2], y[ITHETA], 0.0, y[IQ]
    r[2], m[2], rd[2], md[2] = ref[REF_YAW], y[IPSI], ref[REF_YAW_RATE], y[IR]


@njit(cache=True, inline="always")
def attitude_command(bank, cm, r, m, rd, md, period, veh, lim, y, ref, held, u, outputs):  # type: ignore[no-untyped-def]
    """One attitude period on the PD channels ``bank``: writes ``u`` (4) = [U1..U4] (N).

    The channels run through the cascade's kernels (``channel_rates``,
    ``channel_law``), their outputs (rad/s^2) land in ``outputs[3:6]``; the moments
    are :func:`~slungload.control.cascade.attitude_moments` with the yaw reference's
    acceleration ``ref[REF_YAW_ACC]`` fed forward. ``period`` is the attitude period (s).
    """
    attitude_setpoints(held, y, ref, r, m, rd, md)
    for c in range(3):
        channel_rates(bank, cm, c, rd[c] - md[c], -md[c], period)
        outputs[3 + c] = channel_law(bank, cm, c, r[c] - m[c], period)
    u[0] = held[0]
    yaw_acc = ref[REF_YAW_ACC]
    attitude_moments(veh, lim, outputs[3], outputs[4], outputs[5], y[IP], y[IQ], y[IR], yaw_acc, u)


@njit(cache=True)
def attitude_loop_step(ap, mem, y, ref, u, outputs):  # type: ignore[no-untyped-def]
    """:func:`attitude_command` on the bundles ``ap``, ``mem`` (what the Python loop calls)."""
    attitude_command(
        ap.channels, mem.channels, mem.r, mem.m, mem.rd, mem.md, ap.inner_period, ap.vehicle,
        ap.limits, y, ref, mem.held, u, outputs,
    )  # fmt: skip


@dataclass
class AttitudeLoop:
    """The cascade's attitude loop on its own: thrust vector and yaw in, ``[U1..U4]`` out.

    Parameters
    ----------
    params : Params
        Nominal plant (total mass, g, arm length, inertias).
    limits : Limits
        Thrust, tilt and moment limits.
    inner_period : float
        Period of the attitude loop, s.
    gains : AttitudeGains
        Roll, pitch and yaw PD gains.

    Notes
    -----
    The Python face of the kernels :func:`force_kernel` (thrust vector in),
    :func:`~slungload.control.cascade.allocate_thrust` (the cascade's composition of
    accelerations in) and :func:`attitude_command` (one attitude period), on
    :attr:`packed` and :attr:`memory`: the same code as the cascade, and as the
    compiled controllers that embed this loop (ADRC, geometric).
    """

    params: Params
    limits: Limits
    inner_period: float = 0.001
    gains: AttitudeGains = field(default_factory=AttitudeGains)

    def __post_init__(self) -> None:
        self.packed = pack_attitude(self.params, self.limits, self.inner_period, self.gains)
        self.memory = new_attitude_memory(self.packed)
        self.vehicle, self.limit_values = self.packed.vehicle, self.packed.limits
        self._ref = np.zeros(12)
        self._u = np.zeros(4)

    @property
    def force(self) -> NDArray[np.float64]:
        """The limited thrust vector of the last command, world frame, N, shape (3,)."""
        return self.memory.force

    @property
    def held(self) -> NDArray[np.float64]:
        """``[U1 (N), phi_d (rad), theta_d (rad)]`` of the last command, shape (3,)."""
        return self.memory.held

    @property
    def thrust(self) -> float:
        """Total thrust of the last command, N."""
        return float(self.memory.held[0])

    def reset(self) -> None:
        """Clear the channels' memory."""
        reset_attitude_memory(self.packed, self.memory)

    def set_force(self, force: Sequence[float] | NDArray[np.float64], psi: float) -> None:
        """Command a thrust vector (world frame, N) at measured yaw ``psi`` (rad).

        The force is limited as the cascade limits it (``self.force`` holds the result).
        """
        mem = self.memory
        force_kernel(
            self.vehicle, self.limit_values, float(force[0]), float(force[1]), float(force[2]),
            float(psi), mem.acc, mem.force, mem.held,
        )  # fmt: skip

    def set_accelerations(
        self, acc_ref: Sequence[float], ax: float, ay: float, az: float, ua: float, ub: float,
        psi: float,
    ) -> None:  # fmt: skip
        """Command the cascade's composition ``Mt (a_ref + a - swing terms)`` (m/s^2)."""
        mem = self.memory
        allocate_thrust(
            self.vehicle, self.limit_values, np.asarray(acc_ref, dtype=float), ax, ay, az,
            ua, ub, psi, mem.force, mem.held,
        )  # fmt: skip

    def gains_table(self) -> NDArray[np.float64]:
        """The attitude channels' gains in the rows of ``phi``, ``theta``, ``psi``, shape (8, 3).

        Columns ``(kp, ki, kd)``; NaN in the other rows.
        """
        g = np.full((8, 3), np.nan)
        g[CH_PHI : CH_PSI + 1] = self.packed.channels.gains
        return g

    def command(
        self, measurement: NDArray[np.float64], reference: tuple, outputs: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """One attitude period: ``[U1, U2, U3, U4]`` (N); writes ``outputs[3:6]`` (rad/s^2).

        The yaw reference is this period's (the cascade samples it at the attitude rate);
        ``outputs`` is a float64 array of shape (8,).
        """
        ref = self._ref
        ref[REF_YAW], ref[REF_YAW_RATE], ref[REF_YAW_ACC] = reference[3], reference[4], reference[5]
        y = np.ascontiguousarray(measurement, dtype=np.float64)
        attitude_loop_step(self.packed, self.memory, y, ref, self._u, outputs)
        return self._u.copy()
