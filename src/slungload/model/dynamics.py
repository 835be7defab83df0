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

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload.model.params import Params, as_params

STATE_NAMES: tuple[str, ...] = (
    "x", "y", "z", "phi", "theta", "psi", "alpha", "beta",
    "xd", "yd", "zd", "phid", "thetad", "psid", "alphad", "betad",
)  # fmt: skip
"""Names of the 16 state components, in order."""

STATE_UNITS: tuple[str, ...] = ("m",) * 3 + ("rad",) * 5 + ("m/s",) * 3 + ("rad/s",) * 5
"""SI unit of each state component."""

INPUT_NAMES: tuple[str, ...] = ("U1", "U2", "U3", "U4")
"""Names of the 4 inputs, in order."""

N_STATES = 16
N_INPUTS = 4
IX, IY, IZ, IPHI, ITHETA, IPSI, IALPHA, IBETA = range(8)
IVX, IVY, IVZ, IP, IQ, IR, IALPHAD, IBETAD = range(8, 16)

ZERO3 = (0.0, 0.0, 0.0)


def thrust_world(U1: float, phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """Total thrust ``U1`` (N) along body z, expressed in the inertial frame (N).

    Z-Y-X Euler angles (yaw psi, pitch theta, roll phi), rad.
    """
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return (
        U1 * (cphi * sth * cpsi + sphi * spsi),
        U1 * (cphi * sth * spsi - sphi * cpsi),
        U1 * cphi * cth,
    )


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
    M, m, l, g = p.M, p.m, p.l, p.g
    sa, ca = math.sin(alpha), math.cos(alpha)
    sb, cb = math.sin(beta), math.cos(beta)
    Fx, Fy, Fz = force_uav
    fx, fy, fz = force_load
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
    xdd = (Fx + fx - m * l * nxdd) / Mt
    ydd = (Fy + fy - m * l * nydd) / Mt
    zdd = (Fz + fz - m * l * nzdd) / Mt - g
    # tension from the radial component: n . n_dd = -|n_d|^2
    G_n = sb * Gx - sa * cb * Gy - ca * cb * Gz
    tension = (M * m / Mt) * (l * (cb * cb * a2 + b2) - G_n)
    return xdd, ydd, zdd, alphadd, betadd, tension


def _rotational_accelerations(
    phid: float, thetad: float, psid: float, U2: float, U3: float, U4: float, p: Params
) -> tuple[float, float, float]:
    """The paper's simplified attitude equations, rad/s^2."""
    return (
        (p.L * U2 + thetad * psid * (p.Iy - p.Iz)) / p.Ix,
        (p.L * U3 + phid * psid * (p.Iz - p.Ix)) / p.Iy,
        (p.L * U4 + phid * thetad * (p.Ix - p.Iy)) / p.Iz,
    )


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
    s = np.asarray(x, dtype=float)
    U1, U2, U3, U4 = (float(v) for v in np.asarray(u, dtype=float)[:4])
    phi, theta, psi = float(s[IPHI]), float(s[ITHETA]), float(s[IPSI])
    Tx, Ty, Tz = thrust_world(U1, phi, theta, psi)
    F = (Tx + force_uav[0], Ty + force_uav[1], Tz + force_uav[2])
    xdd, ydd, zdd, add, bdd, _ = translational_accelerations(
        float(s[IALPHA]), float(s[IBETA]), float(s[IALPHAD]), float(s[IBETAD]), F, force_load, p
    )
    pdd, tdd, sdd = _rotational_accelerations(
        float(s[IP]), float(s[IQ]), float(s[IR]), U2, U3, U4, p
    )
    dx = np.empty(N_STATES)
    dx[:8] = s[8:]
    dx[8:] = (xdd, ydd, zdd, pdd, tdd, sdd, add, bdd)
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
    sa, ca, sb, cb = math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)
    return np.array([sb, -sa * cb, -ca * cb])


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
    a, b = s[..., IALPHA], s[..., IBETA]
    n = np.stack([np.sin(b), -np.sin(a) * np.cos(b), -np.cos(a) * np.cos(b)], axis=-1)
    return s[..., 0:3] + p.l * n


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
    s = np.asarray(x, dtype=float)
    Tx, Ty, Tz = thrust_world(float(u[0]), float(s[IPHI]), float(s[ITHETA]), float(s[IPSI]))
    F = (Tx + force_uav[0], Ty + force_uav[1], Tz + force_uav[2])
    return translational_accelerations(
        float(s[IALPHA]), float(s[IBETA]), float(s[IALPHAD]), float(s[IBETAD]), F, force_load, p
    )[5]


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
