"""Rigid-body attitude: body rates with Z-Y-X Euler-angle kinematics and Euler's equations.

The paper's attitude equations treat the Euler-angle rates as body rates. This module
is the exact alternative: the state holds the Euler angles ``(phi, theta, psi)``
(Z-Y-X, as in ``docs/conventions.md``) and the body rates ``(p, q, r)``; the angles
follow from the rates through the Z-Y-X kinematics and the rates from Euler's
equations with the gyroscopic term ``omega x J omega``.

Each law is one ``@njit`` kernel, callable from Python and from compiled loops.
"""

from __future__ import annotations

import math

from slungload._jit import njit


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
