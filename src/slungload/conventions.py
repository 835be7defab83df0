"""Conventions defined once: state order and indices, inputs, the reference, channels, Table 1.

Everything else imports these names; ``docs/conventions.md`` explains them (frames,
Euler angles, the load kinematics, the sign of each swing angle).

State order (16), units m, rad, m/s, rad/s::

    x = [x, y, z, phi, theta, psi, alpha, beta,
         xd, yd, zd, phid, thetad, psid, alphad, betad]

Input order (4): ``[U1, U2, U3, U4]``, the total thrust along body z (N) and the
roll, pitch and yaw moments divided by the arm length ``L`` (N).
"""

from __future__ import annotations

from typing import Any

STATE_NAMES: tuple[str, ...] = (
    "x", "y", "z", "phi", "theta", "psi", "alpha", "beta",
    "xd", "yd", "zd", "phid", "thetad", "psid", "alphad", "betad",
)  # fmt: skip
"""Names of the 16 state components, in order."""

STATE_UNITS: tuple[str, ...] = ("m",) * 3 + ("rad",) * 5 + ("m/s",) * 3 + ("rad/s",) * 5
"""SI unit of each state component."""

N_STATES = 16
IX, IY, IZ, IPHI, ITHETA, IPSI, IALPHA, IBETA = range(8)
IVX, IVY, IVZ, IP, IQ, IR, IALPHAD, IBETAD = range(8, 16)

INPUT_NAMES: tuple[str, ...] = ("U1", "U2", "U3", "U4")
"""Names of the 4 inputs, in order."""
N_INPUTS = 4

REFERENCE_SIZE = 12
"""Length of a reference sample: position (3), velocity (3), acceleration (3), yaw, yaw rate,
yaw acceleration (m, m/s, m/s^2, rad, rad/s, rad/s^2); :class:`ReferencePoint`'s order."""
REF_POS, REF_VEL, REF_ACC = 0, 3, 6
"""First slot of the reference's position, velocity and acceleration (x, y, z each)."""
REF_YAW, REF_YAW_RATE, REF_YAW_ACC = 9, 10, 11
"""Slots of the reference's yaw, yaw rate and yaw acceleration."""


def pack_reference(reference: Any, out: Any) -> None:
    """Write a reference point into ``out``, a float array of :data:`REFERENCE_SIZE` slots.

    ``reference`` is ``(position, velocity, acceleration, yaw, yaw rate, yaw
    acceleration)`` (a :class:`~slungload.control.interface.ReferencePoint`: 3-vectors
    in m, m/s, m/s^2, then rad, rad/s, rad/s^2); the inverse of
    :func:`slungload.sim.trajectories.reference_point`.
    """
    pos, vel, acc, yaw, yaw_rate, yaw_acc = reference
    out[REF_POS : REF_POS + 3] = pos
    out[REF_VEL : REF_VEL + 3] = vel
    out[REF_ACC : REF_ACC + 3] = acc
    out[REF_YAW], out[REF_YAW_RATE], out[REF_YAW_ACC] = yaw, yaw_rate, yaw_acc


CHANNELS: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")
"""The eight control channels of the cascade, in the order outputs and gains are recorded."""
POSITION_CHANNELS: tuple[str, ...] = ("x", "y", "z")
"""The position channels: the outer loop's integrators that carry the steady correction."""
SWING_CHANNELS: tuple[str, ...] = ("alpha", "beta")
"""The swing channels: the load's two angles."""
OUTER_CHANNELS: tuple[str, ...] = (*POSITION_CHANNELS, *SWING_CHANNELS)
INNER_CHANNELS: tuple[str, ...] = ("phi", "theta", "psi")
CH_X, CH_Y, CH_Z, CH_PHI, CH_THETA, CH_PSI, CH_ALPHA, CH_BETA = range(8)

PLANT_KEYS: dict[str, str] = {
    "M": "uav_mass",
    "m": "load_mass",
    "l": "cable_length",
    "L": "arm_length",
    "Ix": "inertia_x",
    "Iy": "inertia_y",
    "Iz": "inertia_z",
    "g": "gravity",
}
"""Paper symbol (as in :class:`slungload.model.Params`) -> the scenario's descriptive key
(``[plant]``, ``[controller.nominal]``)."""

TABLE1: dict[str, float] = {
    "M": 1.8,
    "m": 0.2,
    "l": 0.3,
    "L": 0.2,
    "Ix": 0.03,
    "Iy": 0.03,
    "Iz": 0.04,
    "g": 9.81,
}
"""Table 1 of Che et al.: UAV mass M (kg), load mass m (kg), cable length l (m), arm
length L (m), moments of inertia Ix, Iy, Iz (kg m^2), gravitational acceleration g (m/s^2)."""
