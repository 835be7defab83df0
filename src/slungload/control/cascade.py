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
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

CHANNELS: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")
"""The eight control channels, in the order outputs and gains are recorded."""

OUTER_CHANNELS: tuple[str, ...] = ("x", "y", "z", "alpha", "beta")
INNER_CHANNELS: tuple[str, ...] = ("phi", "theta", "psi")

# indices into the 16-state measurement (same order as the plant state)
_X, _Y, _Z, _PHI, _THETA, _PSI, _ALPHA, _BETA = range(8)
_VX, _VY, _VZ, _P, _Q, _R, _ALPHAD, _BETAD = range(8, 16)


class Channel(Protocol):
    """A single-input single-output controller: :class:`~slungload.control.pid.PID` or fuzzy PID."""

    p_term: float
    i_term: float
    d_term: float

    def reset(self) -> None:
        """Clear integrator and derivative memory."""
        ...

    def update(
        self,
        reference: float,
        measurement: float,
        dt: float,
        reference_rate: float | None = None,
        measurement_rate: float | None = None,
    ) -> float:
        """Return the control output for one period ``dt`` (s)."""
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

    total_mass: float = 2.0
    g: float = 9.81
    L: float = 0.2
    Ix: float = 0.03
    Iy: float = 0.03
    Iz: float = 0.04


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

    thrust_max: float = 2.0 * 2.0 * 9.81
    tilt_max: float = math.radians(35.0)
    moment_max: float = 2.0

    def __post_init__(self) -> None:
        if not (self.thrust_max > 0 and 0 < self.tilt_max < math.pi / 2 and self.moment_max > 0):
            raise ValueError(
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
            raise ValueError(
                "outer_period must be a whole multiple (>= 1) of inner_period, got "
                f"{self.outer_period!r} and {self.inner_period!r}"
            )


class CascadeController:
    """Eight channels, position and swing outside, attitude inside.

    Parameters
    ----------
    config : CascadeConfig
        Structure, rates, limits.
    channels : mapping of str to Channel
        One controller per name in :data:`CHANNELS`. Position and swing channels
        output accelerations (m/s^2), attitude channels angular accelerations
        (rad/s^2); the cascade multiplies by mass or inertia.

    Notes
    -----
    Call :meth:`update` once per ``inner_period``; the outer loop runs on every
    ``outer_every``-th call, starting with the first, and its outputs are held
    in between. The attitude loops cancel the gyroscopic terms of the simplified
    attitude equations with the nominal inertias and feed the yaw reference's
    acceleration forward.
    """

    def __init__(self, config: CascadeConfig, channels: Mapping[str, Channel]) -> None:
        missing = [c for c in CHANNELS if c not in channels]
        if missing:
            raise ValueError(f"cascade needs a controller for every channel; missing {missing}")
        self.config = config
        self.channels = {c: channels[c] for c in CHANNELS}
        self._k = 0
        self.outputs = np.zeros(len(CHANNELS))
        self.force = np.zeros(3)
        self.attitude_ref = np.zeros(3)
        self.thrust = 0.0

    @property
    def inner_period(self) -> float:
        """Time between two calls of :meth:`update`, s."""
        return self.config.inner_period

    def reset(self) -> None:
        """Reset every channel and the rate counter."""
        for ch in self.channels.values():
            ch.reset()
        self._k = 0
        self.outputs[:] = 0.0
        self.force[:] = 0.0
        self.attitude_ref[:] = 0.0
        self.thrust = 0.0

    def _outer(self, y: NDArray[np.float64], ref: tuple, dt: float) -> None:
        cfg = self.config
        veh, lim = cfg.vehicle, cfg.limits
        pos, vel, acc, yaw_ref = ref[0], ref[1], ref[2], ref[3]
        ch, out = self.channels, self.outputs
        ax = ch["x"].update(pos[0], y[_X], dt, vel[0], y[_VX])
        ay = ch["y"].update(pos[1], y[_Y], dt, vel[1], y[_VY])
        az = ch["z"].update(pos[2], y[_Z], dt, vel[2], y[_VZ])
        if cfg.swing_enabled:
            ua = ch["alpha"].update(0.0, y[_ALPHA], dt, 0.0, y[_ALPHAD])
            ub = ch["beta"].update(0.0, y[_BETA], dt, 0.0, y[_BETAD])
        else:
            ua = ub = 0.0
        out[0], out[1], out[2], out[6], out[7] = ax, ay, az, ua, ub
        mt = veh.total_mass
        fx = mt * (acc[0] + ax - ub)
        fy = mt * (acc[1] + ay + ua)
        fz = mt * (acc[2] + veh.g + az)
        u1, phi_d, theta_d = force_to_attitude(self.force, fx, fy, fz, y[_PSI], veh, lim)
        self.attitude_ref[:] = (phi_d, theta_d, yaw_ref)
        self.thrust = u1

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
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
        cfg = self.config
        y = measurement
        if self._k % cfg.outer_every == 0:
            self._outer(y, reference, cfg.outer_period)
        self._k += 1
        u = np.empty(4)
        u[0] = self.thrust
        attitude_loop(u, self.outputs, self.channels, cfg, y, self.attitude_ref, reference)
        return u

    def gains(self) -> NDArray[np.float64]:
        """Gains each channel used last, shape (8, 3): rows :data:`CHANNELS`, cols (kp, ki, kd)."""
        g = np.full((len(CHANNELS), 3), np.nan)
        for i, c in enumerate(CHANNELS):
            used = getattr(self.channels[c], "gains", None)
            if used is not None:
                g[i] = (used.kp, used.ki, used.kd)
        return g


def force_to_attitude(
    force: NDArray[np.float64],
    fx: float,
    fy: float,
    fz: float,
    psi: float,
    vehicle: VehicleConstants,
    limits: Limits,
) -> tuple[float, float, float]:
    """Limit a commanded world-frame force and turn it into thrust, roll and pitch.

    Parameters
    ----------
    force : ndarray, shape (3,)
        Written in place: the force after the limits, world frame, N.
    fx, fy, fz : float
        Commanded force on the vehicle (thrust vector), world frame, N.
    psi : float
        Measured yaw, rad.
    vehicle : VehicleConstants
        Nominal total mass (kg) and g (m/s^2), for the thrust floor.
    limits : Limits
        Thrust and tilt limits.

    Returns
    -------
    tuple of 3 float
        Total thrust ``U1`` (N) and desired roll and pitch (rad).

    Notes
    -----
    Thrust >= 0 and <= max; the vertical force has priority over the horizontal
    one, which is cut to the tilt limit. Roll and pitch invert the Z-Y-X thrust
    direction of ``docs/conventions.md`` for the measured yaw.
    """
    mt = vehicle.total_mass
    fz = min(max(fz, 1e-6 * mt * vehicle.g), limits.thrust_max)
    h = math.hypot(fx, fy)
    h_max = min(fz * math.tan(limits.tilt_max), math.sqrt(max(limits.thrust_max**2 - fz * fz, 0.0)))
    if h > h_max:
        fx, fy = fx * h_max / h, fy * h_max / h
    force[:] = (fx, fy, fz)
    u1 = math.sqrt(fx * fx + fy * fy + fz * fz)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    phi_d = math.asin(max(-1.0, min(1.0, (fx * spsi - fy * cpsi) / u1)))
    theta_d = math.atan2(fx * cpsi + fy * spsi, fz)
    return u1, phi_d, theta_d


def attitude_loop(
    u: NDArray[np.float64],
    outputs: NDArray[np.float64],
    channels: Mapping[str, Channel],
    config: CascadeConfig,
    y: NDArray[np.float64],
    attitude_ref: NDArray[np.float64],
    reference: tuple,
) -> None:
    """One inner period of the cascade's attitude loop: writes ``u[1:4]`` and ``outputs[3:6]``.

    Parameters
    ----------
    u : ndarray, shape (4,)
        Written in place: the moments divided by the arm length ``U2, U3, U4`` (N),
        clipped to the moment limit.
    outputs : ndarray, shape (8,)
        Written in place: the attitude channels' angular accelerations (rad/s^2).
    channels : mapping of str to Channel
        At least ``"phi"``, ``"theta"``, ``"psi"``.
    config : CascadeConfig
        Nominal inertias, arm length, moment limit and the inner period (s).
    y : ndarray, shape (16,)
        Measurement, plant state order.
    attitude_ref : ndarray, shape (3,)
        Desired roll, pitch, yaw, rad.
    reference : ReferencePoint
        Gives the yaw rate (rad/s, index 4) and yaw acceleration (rad/s^2, index 5).

    Notes
    -----
    Cancels the gyroscopic terms of the simplified attitude equations with the
    nominal inertias and feeds the yaw reference's acceleration forward.
    """
    dt = config.inner_period
    veh, lim = config.vehicle, config.limits
    phi_d, theta_d, psi_d = attitude_ref
    p, q, r = y[_P], y[_Q], y[_R]
    a_phi = channels["phi"].update(phi_d, y[_PHI], dt, 0.0, p)
    a_theta = channels["theta"].update(theta_d, y[_THETA], dt, 0.0, q)
    a_psi = channels["psi"].update(psi_d, y[_PSI], dt, reference[4], r)
    outputs[3], outputs[4], outputs[5] = a_phi, a_theta, a_psi
    L = veh.L
    u_max = lim.moment_max / L
    u2 = (veh.Ix * a_phi - q * r * (veh.Iy - veh.Iz)) / L
    u3 = (veh.Iy * a_theta - p * r * (veh.Iz - veh.Ix)) / L
    u4 = (veh.Iz * (reference[5] + a_psi) - p * q * (veh.Ix - veh.Iy)) / L
    u[1] = min(max(u2, -u_max), u_max)
    u[2] = min(max(u3, -u_max), u_max)
    u[3] = min(max(u4, -u_max), u_max)
