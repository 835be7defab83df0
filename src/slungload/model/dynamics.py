"""Equations of motion of a quadrotor carrying a point load on a taut cable.

State order (16), units m, rad, m/s, rad/s::

    x = [x, y, z, phi, theta, psi, alpha, beta,
         xd, yd, zd, phid, thetad, psid, alphad, betad]

Input order (4)::

    u = [U1, U2, U3, U4]

``U1`` is the total thrust along body z (N); ``L*U2``, ``L*U3``, ``L*U4`` are the
roll, pitch and yaw moments (N m), so ``U2..U4`` are in N as in the paper.

The load hangs at ``r_load = r_uav + l * n`` with the cable direction

    n = (sin(beta), -sin(alpha) cos(beta), -cos(alpha) cos(beta)),

i.e. alpha swings the load in the y-z plane and beta out of it, towards +x.
The translation/swing equations come from the Lagrangian of UAV plus load
(``tools/derive_model.py``; ``docs/model.md`` gives the derivation and where it
differs from the printed equations of the paper). The attitude equations are
the paper's simplified Euler-angle form, which treats Euler-angle rates as body
rates; the load does not act on the attitude because the cable is fixed at the
centre of mass.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload._jit import njit
from slungload.conventions import (
    IALPHA,
    IALPHAD,
    IBETA,
    IBETAD,
    INPUT_NAMES,
    N_INPUTS,
    N_STATES,
    STATE_NAMES,
    STATE_UNITS,
)
from slungload.model.params import Params, as_params
from slungload.model.trig import sincos

__all__ = [
    "INPUT_NAMES",
    "N_INPUTS",
    "N_STATES",
    "STATE_NAMES",
    "STATE_UNITS",
    "RK4Work",
    "cable_direction",
    "cable_direction_kernel",
    "cable_tension",
    "derivative_kernel",
    "dynamics",
    "dynamics_with_forces",
    "linear_momentum",
    "load_position",
    "load_positions_kernel",
    "load_velocity",
    "mechanical_energy",
    "rk4_kernel",
    "rk4_stages",
    "rk4_work",
    "swing_energy",
    "thrust_world",
    "thrust_world_kernel",
    "translational_accelerations",
    "translational_kernel",
]  # fmt: skip

ZERO3 = (0.0, 0.0, 0.0)

# ----------------------------------------------------------------------------- kernels
# Each law of the plant once, compiled; the Python functions below and the simulation
# loop both call these.


@njit(cache=True, inline="always", error_model="numpy")
def thrust_world_kernel(U1, phi, theta, psi):  # type: ignore[no-untyped-def]
    """The thrust ``U1`` (N) along body z in the inertial frame, ``(Tx, Ty, Tz)`` (N).

    Z-Y-X Euler angles (yaw psi, pitch theta, roll phi), rad.
    """
    sphi, cphi = sincos(phi)
    sth, cth = sincos(theta)
    spsi, cpsi = sincos(psi)
    return (
        U1 * (cphi * sth * cpsi + sphi * spsi),
        U1 * (cphi * sth * spsi - sphi * cpsi),
        U1 * cphi * cth,
    )


@njit(cache=True, inline="always", error_model="numpy")
def translational_values(p, alpha, beta, alphad, betad, Fx, Fy, Fz, fx, fy, fz):  # type: ignore[no-untyped-def]
    """``(xdd, ydd, zdd, alphadd, betadd, tension)`` (m/s^2, rad/s^2, N).

    ``p`` is a :class:`~slungload.model.params.PlantPacked`; ``(Fx, Fy, Fz)`` the
    non-gravity, non-cable force on the UAV and ``(fx, fy, fz)`` on the load, inertial
    frame, N. The derivation is in :func:`translational_accelerations`.
    """
    M, m, l, g = p.M, p.m, p.l, p.g
    sa, ca = sincos(alpha)
    sb, cb = sincos(beta)
    Gx, Gy, Gz = Fx / M - fx / m, Fy / M - fy / m, Fz / M - fz / m
    # G . n_alpha / cos(beta) and G . n_beta
    G_a = -ca * Gy + sa * Gz
    G_b = cb * Gx + sa * sb * Gy + ca * sb * Gz
    alphadd = 2.0 * (sb / cb) * alphad * betad - G_a / (l * cb)
    betadd = -sb * cb * alphad * alphad - G_b / l
    # second derivative of n, term by term of the kinematics
    a2 = alphad * alphad
    b2 = betad * betad
    ab = alphad * betad
    nxdd = cb * betadd - sb * b2
    nydd = -ca * cb * alphadd + sa * sb * betadd + sa * cb * (a2 + b2) + 2.0 * ca * sb * ab
    nzdd = sa * cb * alphadd + ca * sb * betadd + ca * cb * (a2 + b2) - 2.0 * sa * sb * ab
    Mt = M + m
    # tension from the radial component: n . n_dd = -|n_d|^2
    G_n = sb * Gx - sa * cb * Gy - ca * cb * Gz
    return (
        (Fx + fx - m * l * nxdd) / Mt,
        (Fy + fy - m * l * nydd) / Mt,
        (Fz + fz - m * l * nzdd) / Mt - g,
        alphadd,
        betadd,
        (M * m / Mt) * (l * (cb * cb * a2 + b2) - G_n),
    )


@njit(cache=True)
def translational_kernel(p, alpha, beta, alphad, betad, Fx, Fy, Fz, fx, fy, fz, out):  # type: ignore[no-untyped-def]
    """:func:`translational_values` into ``out[0:6]``."""
    v = translational_values(p, alpha, beta, alphad, betad, Fx, Fy, Fz, fx, fy, fz)
    for i in range(6):
        out[i] = v[i]


@njit(cache=True, inline="always", error_model="numpy")
def derivative_values(p, u, f, s):  # type: ignore[no-untyped-def]
    """The accelerations of state ``s`` and the cable tension, as a tuple.

    ``(xdd, ydd, zdd, pdd, qdd, rdd, alphadd, betadd, tension)``: m/s^2, rad/s^2, N.
    ``u`` (4), ``f`` (6) and ``s`` (16) are anything indexed like the arrays of
    :func:`derivative_kernel` (its arrays, or a plant's lane of
    :mod:`slungload.model.lanes`); the rest of ``dx/dt`` is ``s[8:16]``.
    """
    tx, ty, tz = thrust_world_kernel(u[0], s[3], s[4], s[5])
    xdd, ydd, zdd, alphadd, betadd, tension = translational_values(
        p, s[6], s[7], s[14], s[15], tx + f[0], ty + f[1], tz + f[2], f[3], f[4], f[5]
    )
    pd, qd, rd = s[11], s[12], s[13]
    return (
        xdd, ydd, zdd,
        (p.L * u[1] + qd * rd * (p.Iy - p.Iz)) / p.Ix,
        (p.L * u[2] + pd * rd * (p.Iz - p.Ix)) / p.Iy,
        (p.L * u[3] + pd * qd * (p.Ix - p.Iy)) / p.Iz,
        alphadd, betadd, tension,
    )  # fmt: skip


@njit(cache=True)
def derivative_kernel(p, u, forces, s, dx, acc):  # type: ignore[no-untyped-def]
    """Write ``dx/dt`` of state ``s`` (16) into ``dx`` (16).

    ``u`` (4): ``[U1, U2, U3, U4]``, N. ``forces`` (6): disturbance forces on the UAV
    (0:3) and on the load (3:6), inertial frame, N. ``acc`` (6) receives
    ``(xdd, ydd, zdd, alphadd, betadd, tension)`` (the cable tension, N, in
    ``acc[5]``). The attitude equations are the paper's simplified Euler-angle form,
    which treats Euler-angle rates as body rates.
    """
    v = derivative_values(p, u, forces, s)
    for i in range(8):
        dx[i] = s[8 + i]
    for i in range(6):
        dx[8 + i] = v[i]
    dx[14] = v[6]
    dx[15] = v[7]
    acc[0], acc[1], acc[2] = v[0], v[1], v[2]
    acc[3], acc[4], acc[5] = v[6], v[7], v[8]


class RK4Work(NamedTuple):
    """Scratch memory of :func:`rk4_kernel`: the four stages, the stage state, ``acc``."""

    k1: NDArray[np.float64]
    k2: NDArray[np.float64]
    k3: NDArray[np.float64]
    k4: NDArray[np.float64]
    tmp: NDArray[np.float64]
    acc: NDArray[np.float64]


def rk4_work() -> RK4Work:
    """Fresh scratch memory for :func:`rk4_kernel`."""
    z = np.zeros
    return RK4Work(z(N_STATES), z(N_STATES), z(N_STATES), z(N_STATES), z(N_STATES), z(6))


@njit(cache=True)
def rk4_kernel(p, u, forces, x, dt, work):  # type: ignore[no-untyped-def]
    """Advance ``x`` (16) in place by one classical Runge-Kutta step of ``dt`` (s).

    Input ``u`` and ``forces`` are held over the step (zero-order hold); arguments as
    :func:`derivative_kernel`; ``work`` is a :class:`RK4Work`.
    """
    derivative_kernel(p, u, forces, x, work.k1, work.acc)
    rk4_stages(p, u, forces, x, dt, work)


@njit(cache=True)
def rk4_stages(p, u, forces, x, dt, work):  # type: ignore[no-untyped-def]
    """:func:`rk4_kernel` after its first stage: ``work.k1`` already holds f(x, u).

    The loop computes f(x, u) anyway to record the tension, so it need not twice.
    """
    k1, k2, k3, k4, tmp, acc = work.k1, work.k2, work.k3, work.k4, work.tmp, work.acc
    for i in range(16):
        tmp[i] = x[i] + (0.5 * dt) * k1[i]
    derivative_kernel(p, u, forces, tmp, k2, acc)
    for i in range(16):
        tmp[i] = x[i] + (0.5 * dt) * k2[i]
    derivative_kernel(p, u, forces, tmp, k3, acc)
    for i in range(16):
        tmp[i] = x[i] + dt * k3[i]
    derivative_kernel(p, u, forces, tmp, k4, acc)
    for i in range(16):
        x[i] = x[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def cable_direction_kernel(alpha, beta):  # type: ignore[no-untyped-def]
    """The unit vector from the UAV to the load, ``(nx, ny, nz)``; angles in rad."""
    sb, cb = sincos(beta)
    sa, ca = sincos(alpha)
    return sb, -sa * cb, -ca * cb


@njit(cache=True)
def load_positions_kernel(states, l, out):  # type: ignore[no-untyped-def]
    """Write the load position (m) of each row of ``states`` (N, 16) into ``out`` (N, 3)."""
    for k in range(states.shape[0]):
        nx, ny, nz = cable_direction_kernel(states[k, 6], states[k, 7])
        out[k, 0] = states[k, 0] + l * nx
        out[k, 1] = states[k, 1] + l * ny
        out[k, 2] = states[k, 2] + l * nz


# ----------------------------------------------------------------------------- Python faces


def thrust_world(U1: float, phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """Total thrust ``U1`` (N) along body z, expressed in the inertial frame (N).

    Z-Y-X Euler angles (yaw psi, pitch theta, roll phi), rad.
    """
    tx, ty, tz = thrust_world_kernel(float(U1), float(phi), float(theta), float(psi))
    return float(tx), float(ty), float(tz)


def translational_accelerations(
    alpha: float,
    beta: float,
    alphad: float,
    betad: float,
    force_uav: tuple[float, float, float],
    force_load: tuple[float, float, float],
    p: Params,
) -> tuple[float, float, float, float, float, float]:
    """Accelerations of the UAV and the swing angles under world-frame forces.

    Parameters
    ----------
    alpha, beta : float
        Swing angles, rad.
    alphad, betad : float
        Swing rates, rad/s.
    force_uav : tuple of 3 float
        All non-gravity, non-cable force on the UAV (thrust plus disturbances),
        inertial frame, N.
    force_load : tuple of 3 float
        Non-gravity external force on the load (e.g. wind), inertial frame, N.
    p : Params
        Plant parameters.

    Returns
    -------
    tuple of 6 float
        ``(xdd, ydd, zdd, alphadd, betadd, tension)``: UAV acceleration (m/s^2),
        swing accelerations (rad/s^2) and the cable tension (N).

    Notes
    -----
    With ``n`` the cable direction, ``n_a = dn/dalpha``, ``n_b = dn/dbeta`` (which are
    orthogonal, with ``|n_a| = cos beta`` and ``|n_b| = 1``) and the differential
    specific force ``G = F/M - f_load/m``, eliminating the tension from Newton's law
    for each body gives ``l n_dd = -T (1/m + 1/M) n - G``. Its projections on
    ``n_a`` and ``n_b`` are the two swing equations (gravity cancels: both bodies
    fall alike), its projection on ``n`` the tension, and the total momentum
    balance ``(M + m) r_dd + m l n_dd = F + f_load - (M + m) g e_z`` the
    translation. This equals the Lagrangian derivation in ``tools/derive_model.py``.
    """
    out = np.empty(6)
    (Fx, Fy, Fz), (fx, fy, fz) = (float(v) for v in force_uav), (float(v) for v in force_load)
    translational_kernel(
        p.packed(), float(alpha), float(beta), float(alphad), float(betad),
        Fx, Fy, Fz, fx, fy, fz, out,
    )  # fmt: skip
    xdd, ydd, zdd, alphadd, betadd, tension = (float(v) for v in out)
    return xdd, ydd, zdd, alphadd, betadd, tension


def dynamics_with_forces(
    t: float,
    x: ArrayLike,
    u: ArrayLike,
    force_uav: tuple[float, float, float] = ZERO3,
    force_load: tuple[float, float, float] = ZERO3,
    params: Params | Mapping[str, Any] | None = None,
) -> NDArray[np.float64]:
    """State derivative with external world-frame forces on the UAV and the load.

    Parameters
    ----------
    t : float
        Time, s (unused: the plant is time-invariant).
    x : array_like, shape (16,)
        State, see module docstring.
    u : array_like, shape (4,)
        Input ``[U1, U2, U3, U4]``, N.
    force_uav, force_load : tuple of 3 float
        Disturbance forces (wind, gusts) on UAV and load, inertial frame, N.
    params : Params, dict or None
        Plant parameters (``None``: Table 1; dict: overrides of Table 1).

    Returns
    -------
    ndarray, shape (16,)
        ``dx/dt``.
    """
    p = as_params(params)
    s = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(N_STATES))
    dx = np.empty(N_STATES)
    forces = np.array([*force_uav, *force_load], dtype=float)
    u4 = np.asarray(u, dtype=float).reshape(-1)[:N_INPUTS].copy()
    derivative_kernel(p.packed(), u4, forces, s, dx, np.empty(6))
    return dx


def dynamics(
    t: float,
    x: ArrayLike,
    u: ArrayLike,
    params: Params | Mapping[str, Any] | None = None,
) -> NDArray[np.float64]:
    """State derivative ``dx/dt = f(t, x, u, params)`` (python-control's ``nlsys`` form).

    Parameters
    ----------
    t : float
        Time, s (unused).
    x : array_like, shape (16,)
        State ``[x, y, z, phi, theta, psi, alpha, beta, xd, ..., betad]``, SI units.
    u : array_like, shape (4,)
        ``[U1, U2, U3, U4]``: total thrust (N) and moments divided by the arm length (N).
    params : Params, dict or None
        Plant parameters; ``None`` gives Table 1, a dict overrides Table 1 field by field.

    Returns
    -------
    ndarray, shape (16,)
        Time derivative of the state.

    Examples
    --------
    >>> import numpy as np
    >>> from slungload.model import dynamics, Params
    >>> p = Params()
    >>> dx = dynamics(0.0, np.zeros(16), [p.hover_thrust, 0, 0, 0], p)
    >>> bool(np.allclose(dx, 0.0))
    True
    """
    return dynamics_with_forces(t, x, u, ZERO3, ZERO3, params)


def cable_direction(alpha: float, beta: float) -> NDArray[np.float64]:
    """Unit vector from the UAV to the load for swing angles ``alpha``, ``beta`` (rad)."""
    return np.array(cable_direction_kernel(float(alpha), float(beta)))


def load_position(x: ArrayLike, params: Params | Mapping[str, Any] | None = None) -> NDArray:
    """Position of the load in the inertial frame, m.

    Parameters
    ----------
    x : array_like, shape (16,) or (N, 16)
        State or time-first array of states.
    params : Params, dict or None
        Plant parameters (only ``l`` is used).

    Returns
    -------
    ndarray, shape (3,) or (N, 3)
    """
    p = as_params(params)
    s = np.asarray(x, dtype=float)
    rows = np.ascontiguousarray(s.reshape(-1, N_STATES))
    out = np.empty((rows.shape[0], 3))
    load_positions_kernel(rows, p.l, out)
    return out.reshape((*s.shape[:-1], 3))


def load_velocity(x: ArrayLike, params: Params | Mapping[str, Any] | None = None) -> NDArray:
    """Velocity of the load in the inertial frame, m/s; shapes as :func:`load_position`."""
    p = as_params(params)
    s = np.asarray(x, dtype=float)
    a, b = s[..., IALPHA], s[..., IBETA]
    ad, bd = s[..., IALPHAD], s[..., IBETAD]
    sa, ca, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    nd = np.stack([cb * bd, -ca * cb * ad + sa * sb * bd, sa * cb * ad + ca * sb * bd], axis=-1)
    return s[..., 8:11] + p.l * nd


def cable_tension(
    x: ArrayLike,
    u: ArrayLike,
    params: Params | Mapping[str, Any] | None = None,
    force_uav: tuple[float, float, float] = ZERO3,
    force_load: tuple[float, float, float] = ZERO3,
) -> float:
    """Cable tension implied by the taut-cable model, N.

    A value ``<= 0`` means the cable would go slack: the model's assumption fails.

    Parameters
    ----------
    x : array_like, shape (16,)
        State.
    u : array_like, shape (4,)
        Input ``[U1, U2, U3, U4]``, N.
    params : Params, dict or None
        Plant parameters.
    force_uav, force_load : tuple of 3 float
        Disturbance forces on UAV and load, inertial frame, N.
    """
    p = as_params(params)
    s = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(N_STATES))
    forces = np.array([*force_uav, *force_load], dtype=float)
    u4 = np.asarray(u, dtype=float).reshape(-1)[:N_INPUTS].copy()
    acc = np.empty(6)
    derivative_kernel(p.packed(), u4, forces, s, np.empty(N_STATES), acc)
    return float(acc[5])


def mechanical_energy(x: ArrayLike, params: Params | Mapping[str, Any] | None = None) -> NDArray:
    """Translational kinetic plus potential energy of UAV and load, J.

    Rotational energy of the UAV is excluded: it is decoupled from translation.
    Accepts a state (16,) or time-first states (N, 16).
    """
    p = as_params(params)
    s = np.asarray(x, dtype=float)
    v = s[..., 8:11]
    vl = load_velocity(s, p)
    zl = load_position(s, p)[..., 2]
    kinetic = 0.5 * p.M * np.sum(v * v, axis=-1) + 0.5 * p.m * np.sum(vl * vl, axis=-1)
    return kinetic + p.g * (p.M * s[..., 2] + p.m * zl)


def linear_momentum(x: ArrayLike, params: Params | Mapping[str, Any] | None = None) -> NDArray:
    """Total linear momentum of UAV plus load, kg m/s; shape (3,) or (N, 3)."""
    p = as_params(params)
    s = np.asarray(x, dtype=float)
    return p.M * s[..., 8:11] + p.m * load_velocity(s, p)


def swing_energy(x: ArrayLike, params: Params | Mapping[str, Any] | None = None) -> NDArray:
    """Energy of the swing relative to the UAV, J: ``m l^2 |n_dot|^2 / 2 + m g l (1 + n_z)``.

    Zero when the load hangs still straight below the UAV. Shape () or (N,).
    """
    p = as_params(params)
    s = np.asarray(x, dtype=float)
    a, b = s[..., IALPHA], s[..., IBETA]
    ad, bd = s[..., IALPHAD], s[..., IBETAD]
    kinetic = 0.5 * p.m * p.l**2 * (np.cos(b) ** 2 * ad**2 + bd**2)
    return kinetic + p.m * p.g * p.l * (1.0 - np.cos(a) * np.cos(b))
