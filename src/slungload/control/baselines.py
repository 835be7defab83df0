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
from typing import Any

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
from slungload.control.pid import PID, PIDConfig, PIDGains
from slungload.conventions import IP, IPHI, IPSI, IQ, IR, ITHETA
from slungload.model.dynamics import dynamics, translational_accelerations
from slungload.model.params import Params

__all__ = [
    "AttitudeGains",
    "AttitudeLoop",
    "cable_cone",
    "cable_cone_kernel",
    "heading_rotation",
    "hover_linearisation",
    "limits_for",
    "packed_vehicle",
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
_NOMINAL_KEYS = {
    "uav_mass": "M",
    "load_mass": "m",
    "arm_length": "L",
    "inertia_x": "Ix",
    "inertia_y": "Iy",
    "inertia_z": "Iz",
    "gravity": "g",
}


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
    values = scenario.plant.params().to_dict()
    for key, value in ctrl.nominal.model_dump().items():
        if value is not None:  # the paper's symbol or its descriptive scenario key
            values[_NOMINAL_KEYS.get(key, key)] = value
    params = Params(**values)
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
        Roll, pitch and yaw PD gains (used when ``channels`` is not given).
    channels : dict, optional
        ``"phi"``, ``"theta"``, ``"psi"`` channels with the cascade's ``Channel``
        interface (default: PD channels with ``gains``).

    Notes
    -----
    Calls the cascade's kernels :func:`~slungload.control.cascade.allocate_thrust`
    (thrust and tilt limits, roll and pitch of the thrust vector at the measured yaw)
    and :func:`~slungload.control.cascade.attitude_moments` (gyroscopic
    cancellation, yaw feed-forward, moment limits): the same code as the cascade.
    """

    params: Params
    limits: Limits
    inner_period: float = 0.001
    gains: AttitudeGains = field(default_factory=AttitudeGains)
    channels: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        self.vehicle, self.limit_values = packed_vehicle(self.params, self.limits)
        if self.channels is None:
            self.channels = {
                name: PID(PIDConfig(gains=PIDGains(kp, 0.0, kd), derivative_on="error"))
                for name, (kp, kd) in (
                    ("phi", self.gains.roll),
                    ("theta", self.gains.pitch),
                    ("psi", self.gains.yaw),
                )
            }
        self.bank: dict[str, Any] = self.channels
        self.force = np.zeros(3)
        self.held = np.zeros(3)  # [U1 (N), phi_d (rad), theta_d (rad)]
        self._zero3 = np.zeros(3)

    @property
    def thrust(self) -> float:
        """Total thrust of the last command, N."""
        return float(self.held[0])

    def reset(self) -> None:
        """Clear the channels' memory."""
        for ch in self.bank.values():
            ch.reset()
        self.force[:] = 0.0
        self.held[:] = 0.0

    def set_force(self, force: Sequence[float] | NDArray[np.float64], psi: float) -> None:
        """Command a thrust vector (world frame, N) at measured yaw ``psi`` (rad).

        The force is limited as the cascade limits it (``self.force`` holds the result).
        """
        mt, g = self.vehicle[0], self.vehicle[1]
        acc = np.array([force[0] / mt, force[1] / mt, force[2] / mt - g])
        allocate_thrust(
            self.vehicle, self.limit_values, acc, 0.0, 0.0, 0.0, 0.0, 0.0, psi,
            self.force, self.held,
        )  # fmt: skip

    def set_accelerations(
        self, acc_ref: Sequence[float], ax: float, ay: float, az: float, ua: float, ub: float,
        psi: float,
    ) -> None:  # fmt: skip
        """Command the cascade's composition ``Mt (a_ref + a - swing terms)`` (m/s^2)."""
        allocate_thrust(
            self.vehicle, self.limit_values, np.asarray(acc_ref, dtype=float), ax, ay, az,
            ua, ub, psi, self.force, self.held,
        )  # fmt: skip

    def gains_table(self) -> NDArray[np.float64]:
        """The attitude channels' gains in the rows of ``phi``, ``theta``, ``psi``, shape (8, 3).

        Columns ``(kp, ki, kd)``; NaN in the other rows and for channels without gains.
        """
        g = np.full((8, 3), np.nan)
        for i, name in ((3, "phi"), (4, "theta"), (5, "psi")):
            used = getattr(self.bank[name], "gains", None)
            if used is not None:
                g[i] = (used.kp, used.ki, used.kd)
        return g

    def command(
        self, measurement: NDArray[np.float64], reference: tuple, outputs: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """One attitude period: ``[U1, U2, U3, U4]`` (N); writes ``outputs[3:6]`` (rad/s^2).

        The yaw reference is this period's (the cascade samples it at the attitude rate).
        """
        y, ch, dt = measurement, self.bank, self.inner_period
        a_phi = ch["phi"].update(self.held[1], y[IPHI], dt, 0.0, y[IP])
        a_theta = ch["theta"].update(self.held[2], y[ITHETA], dt, 0.0, y[IQ])
        a_psi = ch["psi"].update(reference[3], y[IPSI], dt, reference[4], y[IR])
        outputs[3], outputs[4], outputs[5] = a_phi, a_theta, a_psi
        u = np.empty(4)
        u[0] = self.held[0]
        attitude_moments(
            self.vehicle, self.limit_values, a_phi, a_theta, a_psi, y[IP], y[IQ], y[IR],
            reference[5], u,
        )  # fmt: skip
        return u
