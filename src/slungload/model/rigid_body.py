"""Rigid-body attitude: body rates with Z-Y-X Euler-angle kinematics and Euler's equations.

The paper's attitude equations treat the Euler-angle rates as body rates. This module
is the exact alternative: the state holds the Euler angles ``(phi, theta, psi)``
(Z-Y-X, as in ``docs/conventions.md``) and the body rates ``(p, q, r)``; the angles
follow from the rates through the Z-Y-X kinematics and the rates from Euler's
equations with the gyroscopic term ``omega x J omega``.

Each law is one ``@njit`` kernel, callable from Python and from compiled loops.
:func:`rotation_matrix`, :func:`hat` and :func:`vee` give the attitude as a rotation
matrix and the maps between ``R^3`` and ``so(3)``, for laws written on ``SO(3)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.model.dynamics import thrust_world_kernel


@njit(cache=True)
def euler_rates(
    phi: float, theta: float, p: float, q: float, r: float
) -> tuple[float, float, float]:
    """Z-Y-X Euler-angle rates from body rates, rad/s.

    Parameters
    ----------
    phi, theta : float
        Roll and pitch, rad (yaw does not enter).
    p, q, r : float
        Body angular velocity about the body x, y, z axes, rad/s.

    Returns
    -------
    tuple of 3 float
        ``(phi_dot, theta_dot, psi_dot)``, rad/s.

    Notes
    -----
    With ``R = Rz(psi) Ry(theta) Rx(phi)`` the body rates are
    ``omega = e_x phi_dot + Rx(phi)^T e_y theta_dot + (Ry(theta) Rx(phi))^T e_z psi_dot``;
    inverting that triangular map gives

        phi_dot   = p + (q sin phi + r cos phi) tan theta
        theta_dot = q cos phi - r sin phi
        psi_dot   = (q sin phi + r cos phi) / cos theta

    (e.g. Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, eq. 1.4-4).
    Singular at ``theta = +-90 deg`` (gimbal lock).
    """
    sphi, cphi = math.sin(phi), math.cos(phi)
    cth = math.cos(theta)
    s = q * sphi + r * cphi
    return p + s * math.sin(theta) / cth, q * cphi - r * sphi, s / cth


@njit(cache=True)
def body_rates(
    phi: float, theta: float, phid: float, thetad: float, psid: float
) -> tuple[float, float, float]:
    """Body rates ``(p, q, r)`` (rad/s) from Z-Y-X Euler-angle rates: :func:`euler_rates` inverted.

    ``omega = e_x phi_dot + Rx(phi)^T e_y theta_dot + (Ry(theta) Rx(phi))^T e_z psi_dot``:
    ``p = phi_dot - psi_dot sin theta``, ``q = theta_dot cos phi + psi_dot sin phi cos theta``,
    ``r = -theta_dot sin phi + psi_dot cos phi cos theta``.
    """
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    return (
        phid - psid * sth,
        thetad * cphi + psid * sphi * cth,
        -thetad * sphi + psid * cphi * cth,
    )


@njit(cache=True)
def body_rate_derivative(
    p: float,
    q: float,
    r: float,
    tau_x: float,
    tau_y: float,
    tau_z: float,
    Ix: float,
    Iy: float,
    Iz: float,
) -> tuple[float, float, float]:
    """Euler's equations for principal inertias: ``J omega_dot = tau - omega x J omega``.

    Parameters
    ----------
    p, q, r : float
        Body rates, rad/s.
    tau_x, tau_y, tau_z : float
        Torque about the centre of mass, body frame, N m.
    Ix, Iy, Iz : float
        Principal moments of inertia, kg m^2.

    Returns
    -------
    tuple of 3 float
        ``(p_dot, q_dot, r_dot)``, rad/s^2.

    Notes
    -----
    ``(omega x J omega) = ((Iz - Iy) q r, (Ix - Iz) p r, (Iy - Ix) p q)``.
    """
    return (
        (tau_x + (Iy - Iz) * q * r) / Ix,
        (tau_y + (Iz - Ix) * p * r) / Iy,
        (tau_z + (Ix - Iy) * p * q) / Iz,
    )


@njit(cache=True)
def rotation_matrix(phi: float, theta: float, psi: float) -> NDArray[np.float64]:
    """Body-to-inertial rotation ``R = Rz(psi) Ry(theta) Rx(phi)`` of Z-Y-X Euler angles.

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch and yaw, rad (``docs/conventions.md``).

    Returns
    -------
    ndarray, shape (3, 3)
        Columns: the body x, y, z axes in the inertial frame (z up); a body-frame
        vector ``v`` is ``R @ v`` in the inertial frame.

    Notes
    -----
    The third column (body z, the thrust direction) is
    :func:`slungload.model.dynamics.thrust_world_kernel` of a unit thrust; the first
    two are the other columns of the same product (e.g. Stevens, Lewis & Johnson,
    *Aircraft Control and Simulation*, eq. 1.3-20, transposed).
    """
    R = np.empty((3, 3))
    rotation_into(phi, theta, psi, R)
    return R


@njit(cache=True, inline="always")
def rotation_into(phi, theta, psi, R):  # type: ignore[no-untyped-def]
    """:func:`rotation_matrix` written into ``R`` (3, 3): no allocation, for compiled loops."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    bz = thrust_world_kernel(1.0, phi, theta, psi)
    R[0, 0], R[1, 0], R[2, 0] = cth * cpsi, cth * spsi, -sth
    R[0, 1] = sphi * sth * cpsi - cphi * spsi
    R[1, 1] = sphi * sth * spsi + cphi * cpsi
    R[2, 1] = sphi * cth
    R[0, 2], R[1, 2], R[2, 2] = bz[0], bz[1], bz[2]


@njit(cache=True)
def hat(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """The skew matrix of ``v`` (shape (3,)): ``hat(v) @ w = v x w``, shape (3, 3)."""
    S = np.zeros((3, 3))
    S[0, 1], S[0, 2] = -v[2], v[1]
    S[1, 0], S[1, 2] = v[2], -v[0]
    S[2, 0], S[2, 1] = -v[1], v[0]
    return S


@njit(cache=True)
def vee(S: NDArray[np.float64]) -> NDArray[np.float64]:
    """The inverse of :func:`hat`: ``(S[2, 1], S[0, 2], S[1, 0])`` of a skew ``S`` (3, 3)."""
    return np.array([S[2, 1], S[0, 2], S[1, 0]])
