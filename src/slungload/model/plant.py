"""The full plant: the paper's model plus optional rigid-body attitude, rotors, air, slack cable.

Every option is off by default, and then the plant is the paper's model
(:func:`slungload.model.dynamics.dynamics_with_forces`): the taut-cable translation and
swing, the attitude, and the thrust map are *the same functions*, compiled here with
numba, not copies.

State (26 components, ``docs/conventions.md``)::

    0..15   the paper's plant state: x, y, z, phi, theta, psi, alpha, beta, xd, yd, zd,
            then slots 11..13 (Euler-angle rates for attitude "paper", body rates
            p, q, r for "rigid-body"), alphad, betad
    16..19  rotor speeds w1..w4, rad/s (held at 0 without rotors)
    20..22  load position, m
    23..25  load velocity, m/s

plus the cable mode (:data:`TAUT` or :data:`SLACK`), an integer kept beside the state.
While taut, 0..15 are integrated and the load slots 20..25 are refreshed from the
swing angles after each step; while slack, the UAV slots and the load slots are
integrated and the swing slots 6, 7, 14, 15 are refreshed from the load's direction
(its angles and their rates, for recording).

:func:`plant_step` advances the state by one step ``dt`` with RK4, the input held,
and locates a cable switch inside the step to ``event_tolerance`` by bisection on
the step length (taut -> slack when the taut model's tension turns negative,
slack -> taut when the distance reaches ``l``), applying the snap impulse of
:mod:`slungload.model.cable`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload._jit import njit
from slungload.errors import InputError
from slungload.model.aero import AirParams, PackedAir, drag_force
from slungload.model.cable import (
    CableParams,
    cable_kinematics,
    snap_impulse,
    swing_from_relative,
)
from slungload.model.dynamics import (
    STATE_NAMES,
    derivative_kernel,
    thrust_world_kernel,
    translational_kernel,
)
from slungload.model.params import Params, PlantPacked, as_params
from slungload.model.rigid_body import body_rate_derivative, euler_rates
from slungload.model.rotors import (
    PackedRotors,
    RotorParams,
    mix,
    motor_rate,
    rotor_wrench,
    speed_command,
)

ATTITUDES: tuple[str, ...] = ("paper", "rigid-body")
"""Attitude models: the paper's simplified Euler form, or the rigid body."""

N_PLANT_STATES = 26
IROTOR = 16  # first rotor speed
ILOAD = 20  # load position
ILOADV = 23  # load velocity
PLANT_STATE_NAMES: tuple[str, ...] = (
    *STATE_NAMES,
    "w1", "w2", "w3", "w4",
    "x_load", "y_load", "z_load", "xd_load", "yd_load", "zd_load",
)  # fmt: skip
"""Names of the 26 plant state components (slots 11..13 are p, q, r for "rigid-body")."""

TAUT = 0
"""Cable mode: taut (swing-angle model)."""
SLACK = 1
"""Cable mode: slack (load in free flight)."""
EVENT_SLACK = -1.0
"""Event kind: the cable went slack."""
EVENT_SNAP = 1.0
"""Event kind: the cable snapped taut (with an impulse)."""
EVENT_COLUMNS: tuple[str, ...] = ("time", "kind", "impulse", "separation_speed")
"""Columns of an event row: time (s), kind (-1 slack, +1 snap), impulse (N s),
separation speed just before the snap (m/s; 0 for a slack event)."""


class PackedPlant(NamedTuple):
    """Everything :func:`plant_step` needs, as numba-typed numbers and arrays."""

    p: PlantPacked
    rigid_body: bool
    rotors_on: bool
    rot: PackedRotors
    air_on: bool
    air: PackedAir
    hybrid: bool
    restitution: float
    capture_speed: float
    event_tolerance: float


@dataclass(frozen=True)
class PlantOptions:
    """Which higher-fidelity terms the plant includes; all off by default.

    Attributes
    ----------
    attitude : {"paper", "rigid-body"}
        The paper's simplified Euler form, or body rates with Z-Y-X kinematics
        and the gyroscopic term (:mod:`slungload.model.rigid_body`).
    rotors : RotorParams or None
        Four rotors with a mixer and motor lag (:mod:`slungload.model.rotors`);
        ``None``: the input ``U1..U4`` acts directly.
    air : AirParams or None
        Drag on UAV and load and the wind (:mod:`slungload.model.aero`); ``None``:
        no air.
    cable : CableParams or None
        ``None`` or ``model = "taut"``: always taut; ``"hybrid"``: may go slack
        (:mod:`slungload.model.cable`).
    """

    attitude: str = "paper"
    rotors: RotorParams | None = None
    air: AirParams | None = None
    cable: CableParams | None = None

    def __post_init__(self) -> None:
        if self.attitude not in ATTITUDES:
            raise InputError(
                f"PlantOptions.attitude must be one of {', '.join(ATTITUDES)}, "
                f"got {self.attitude!r}"
            )
        for name, kind in (("rotors", RotorParams), ("air", AirParams), ("cable", CableParams)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                raise InputError(
                    f"PlantOptions.{name} must be None or {kind.__name__}, "
                    f"got {type(value).__name__}"
                )

    @property
    def hybrid(self) -> bool:
        """Whether the cable may go slack."""
        return self.cable is not None and self.cable.model == "hybrid"

    def packed(self, params: Params | Mapping[str, Any] | None = None) -> PackedPlant:
        """The kernel bundle for plant parameters ``params`` (``None``: Table 1)."""
        p = as_params(params).packed()
        rotors = self.rotors if self.rotors is not None else RotorParams()
        air = self.air if self.air is not None else AirParams()
        cable = self.cable if self.cable is not None else CableParams(model="taut")
        return PackedPlant(
            p,
            self.attitude == "rigid-body",
            self.rotors is not None,
            rotors.packed(p.L),
            self.air is not None,
            air.packed(),
            self.hybrid,
            float(cable.restitution),
            float(cable.capture_speed),
            float(cable.event_tolerance),
        )


# ---------------------------------------------------------------- kernels


@njit(cache=True, inline="always")
def _forces(pk, mode, u, ext, s, U, F):
    """Effective wrench ``U`` (4,) and the non-thrust forces ``F`` (6,) on UAV and load, N.

    ``F`` is what :func:`~slungload.model.dynamics.derivative_kernel` takes as its
    disturbance forces: ``ext[0:6]`` plus the drag. ``ext`` (9,): external forces on
    the UAV and the load (N), then a gust velocity of the air added to the constant
    wind (m/s; used only with air).
    """
    p = pk.p
    if pk.rotors_on:
        rotor_wrench(pk.rot, s[IROTOR : IROTOR + 4], U)
    else:
        for i in range(4):
            U[i] = u[i]
    for i in range(6):
        F[i] = ext[i]
    if pk.air_on:
        a = pk.air
        wx, wy, wz = a.wind_x + ext[6], a.wind_y + ext[7], a.wind_z + ext[8]
        if mode == TAUT:
            _, _, _, ndx, ndy, ndz = cable_kinematics(s[6], s[7], s[14], s[15])
            vlx, vly, vlz = s[8] + p.l * ndx, s[9] + p.l * ndy, s[10] + p.l * ndz
        else:
            vlx, vly, vlz = s[ILOADV], s[ILOADV + 1], s[ILOADV + 2]
        dx, dy, dz = drag_force(s[8], s[9], s[10], wx, wy, wz, a.uav_lin, a.uav_quad)
        F[0] += dx
        F[1] += dy
        F[2] += dz
        dx, dy, dz = drag_force(vlx, vly, vlz, wx, wy, wz, 0.0, a.load_quad)
        F[3] += dx
        F[4] += dy
        F[5] += dz


@njit(cache=True, inline="always")
def plant_derivative(
    pk: PackedPlant,
    mode: int,
    u: NDArray[np.float64],
    speed_cmd: NDArray[np.float64],
    ext: NDArray[np.float64],
    s: NDArray[np.float64],
    dx: NDArray[np.float64],
    U: NDArray[np.float64],
    F: NDArray[np.float64],
    acc: NDArray[np.float64],
) -> None:
    """Time derivative ``dx`` (26,) of the plant state ``s`` in cable mode ``mode``.

    Parameters
    ----------
    pk : PackedPlant
        Plant bundle (:meth:`PlantOptions.packed`).
    mode : int
        :data:`TAUT` or :data:`SLACK`.
    u : ndarray, shape (4,)
        Commanded ``U1..U4``, N (used directly without rotors).
    speed_cmd : ndarray, shape (4,)
        Rotor speed commands, rad/s (from the mixer; unused without rotors).
    ext : ndarray, shape (9,)
        External world-frame forces (disturbances) on the UAV and on the load (N),
        then a gust velocity of the air added to the constant wind (m/s; with air).
    s : ndarray, shape (26,)
        State.
    dx : ndarray, shape (26,)
        Output.
    U, F, acc : ndarray, shapes (4,), (6,), (6,)
        Scratch: the effective wrench, the non-thrust forces and the translational
        accelerations with the taut tension (``acc[5]``, N).

    Notes
    -----
    Slots 0..15 are :func:`slungload.model.dynamics.derivative_kernel` (the paper's plant)
    with ``U`` the rotors' wrench (or ``u``) and ``F`` the disturbance plus drag; the
    options then replace what they change: the attitude (rigid body), the translation
    and load (slack cable).
    """
    p = pk.p
    _forces(pk, mode, u, ext, s, U, F)
    for i in range(16, N_PLANT_STATES):
        dx[i] = 0.0
    # the paper's plant (translation, swing, paper attitude) for the wrench U and forces F
    derivative_kernel(p, U, F, s[:16], dx[:16], acc)
    if mode == SLACK:
        # UAV alone, load free; the taut-model values in the swing slots are dropped
        tx, ty, tz = thrust_world_kernel(U[0], s[3], s[4], s[5])
        dx[6], dx[7], dx[14], dx[15] = 0.0, 0.0, 0.0, 0.0
        dx[8], dx[9] = (tx + F[0]) / p.M, (ty + F[1]) / p.M
        dx[10] = (tz + F[2]) / p.M - p.g
        dx[ILOAD], dx[ILOAD + 1], dx[ILOAD + 2] = s[ILOADV], s[ILOADV + 1], s[ILOADV + 2]
        dx[ILOADV], dx[ILOADV + 1] = F[3] / p.m, F[4] / p.m
        dx[ILOADV + 2] = F[5] / p.m - p.g
    if pk.rigid_body:
        dx[3], dx[4], dx[5] = euler_rates(s[3], s[4], s[11], s[12], s[13])
        dx[11], dx[12], dx[13] = body_rate_derivative(
            s[11], s[12], s[13], p.L * U[1], p.L * U[2], p.L * U[3], p.Ix, p.Iy, p.Iz
        )
    if pk.rotors_on:
        for i in range(4):
            dx[IROTOR + i] = motor_rate(pk.rot.time_constant, speed_cmd[i], s[IROTOR + i])


@njit(cache=True)
def taut_tension(
    pk: PackedPlant,
    u: NDArray[np.float64],
    ext: NDArray[np.float64],
    s: NDArray[np.float64],
    U: NDArray[np.float64],
    F: NDArray[np.float64],
    acc: NDArray[np.float64],
) -> float:
    """Cable tension the taut model implies in state ``s``, N (``< 0``: would go slack).

    ``U``, ``F``, ``acc``: scratch as in :func:`plant_derivative`.
    """
    _forces(pk, TAUT, u, ext, s, U, F)
    tx, ty, tz = thrust_world_kernel(U[0], s[3], s[4], s[5])
    translational_kernel(
        pk.p, s[6], s[7], s[14], s[15], tx + F[0], ty + F[1], tz + F[2], F[3], F[4], F[5], acc
    )
    return acc[5]


@njit(cache=True)
def _separation(pk, s):
    """``|r_load - r| - l``, m (slack mode: >= 0 means the cable is taut again)."""
    rx, ry, rz = s[ILOAD] - s[0], s[ILOAD + 1] - s[1], s[ILOAD + 2] - s[2]
    return math.sqrt(rx * rx + ry * ry + rz * rz) - pk.p.l


@njit(cache=True)
def _rk4(pk, mode, u, speed_cmd, ext, x, h, out, w, U, F, acc):
    """One RK4 step of length ``h`` from ``x`` into ``out``; ``w`` is (5, 26) scratch."""
    n = N_PLANT_STATES
    k1, k2, k3, k4, tmp = w[0], w[1], w[2], w[3], w[4]
    plant_derivative(pk, mode, u, speed_cmd, ext, x, k1, U, F, acc)
    for i in range(n):
        tmp[i] = x[i] + (0.5 * h) * k1[i]
    plant_derivative(pk, mode, u, speed_cmd, ext, tmp, k2, U, F, acc)
    for i in range(n):
        tmp[i] = x[i] + (0.5 * h) * k2[i]
    plant_derivative(pk, mode, u, speed_cmd, ext, tmp, k3, U, F, acc)
    for i in range(n):
        tmp[i] = x[i] + h * k3[i]
    plant_derivative(pk, mode, u, speed_cmd, ext, tmp, k4, U, F, acc)
    for i in range(n):
        out[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def _crossed(pk, mode, u, ext, s, U, F, acc):
    """Whether state ``s`` lies past the switch of cable mode ``mode``."""
    if mode == TAUT:
        return taut_tension(pk, u, ext, s, U, F, acc) < 0.0
    return _separation(pk, s) >= 0.0


@njit(cache=True)
def sync_load(pk: PackedPlant, mode: int, s: NDArray[np.float64]) -> None:
    """Refresh the slots the mode does not integrate (module docstring)."""
    l = pk.p.l
    if mode == TAUT:
        nx, ny, nz, ndx, ndy, ndz = cable_kinematics(s[6], s[7], s[14], s[15])
        s[ILOAD], s[ILOAD + 1], s[ILOAD + 2] = s[0] + l * nx, s[1] + l * ny, s[2] + l * nz
        s[ILOADV], s[ILOADV + 1], s[ILOADV + 2] = s[8] + l * ndx, s[9] + l * ndy, s[10] + l * ndz
    else:
        a, b, ad, bd = swing_from_relative(
            s[ILOAD] - s[0],
            s[ILOAD + 1] - s[1],
            s[ILOAD + 2] - s[2],
            s[ILOADV] - s[8],
            s[ILOADV + 1] - s[9],
            s[ILOADV + 2] - s[10],
        )
        s[6], s[7], s[14], s[15] = a, b, ad, bd


@njit(cache=True)
def _to_sphere(pk, s):
    """Put the bodies at distance exactly ``l``, keeping their centre of mass.

    A located snap lies up to ``event_tolerance * v_n`` past ``|rho| = l``; moving
    the UAV by ``+delta m / (M + m)`` and the load by ``-delta M / (M + m)`` along
    ``n`` closes that gap without touching the velocities.
    """
    p = pk.p
    rx, ry, rz = s[ILOAD] - s[0], s[ILOAD + 1] - s[1], s[ILOAD + 2] - s[2]
    d = math.sqrt(rx * rx + ry * ry + rz * rz)
    delta = d - p.l
    a, b = delta * p.m / (p.M + p.m) / d, delta * p.M / (p.M + p.m) / d
    s[0] += a * rx
    s[1] += a * ry
    s[2] += a * rz
    s[ILOAD] -= b * rx
    s[ILOAD + 1] -= b * ry
    s[ILOAD + 2] -= b * rz


@njit(cache=True)
def apply_snap(pk: PackedPlant, s: NDArray[np.float64]) -> tuple[float, float, bool]:
    """Apply the snap impulse at a slack state ``s`` at distance ``l``.

    Returns ``(J, v_n, plastic)``: impulse (N s), separation speed (m/s) and whether
    the cable stays taut (plastic snap).
    """
    p = pk.p
    rx, ry, rz = s[ILOAD] - s[0], s[ILOAD + 1] - s[1], s[ILOAD + 2] - s[2]
    d = math.sqrt(rx * rx + ry * ry + rz * rz)
    nx, ny, nz = rx / d, ry / d, rz / d
    v_n = nx * (s[ILOADV] - s[8]) + ny * (s[ILOADV + 1] - s[9]) + nz * (s[ILOADV + 2] - s[10])
    e = pk.restitution
    plastic = e * v_n < pk.capture_speed
    J = snap_impulse(max(v_n, 0.0), p.M, p.m, 0.0 if plastic else e)
    s[8] += J * nx / p.M
    s[9] += J * ny / p.M
    s[10] += J * nz / p.M
    s[ILOADV] -= J * nx / p.m
    s[ILOADV + 1] -= J * ny / p.m
    s[ILOADV + 2] -= J * nz / p.m
    return J, v_n, plastic


class PlantWork(NamedTuple):
    """Scratch arrays of :func:`plant_step_work` (allocated once by a loop)."""

    stages: NDArray[np.float64]  # (5, 26): RK4 stages and the stage state
    trial: NDArray[np.float64]  # (26,)
    U: NDArray[np.float64]  # (4,)
    F: NDArray[np.float64]  # (6,)
    acc: NDArray[np.float64]  # (6,)
    speed_cmd: NDArray[np.float64]  # (4,)
    thrust: NDArray[np.float64]  # (4,)


@njit(cache=True)
def plant_work() -> PlantWork:
    """Fresh scratch for :func:`plant_step_work`."""
    return PlantWork(
        np.empty((5, N_PLANT_STATES)),
        np.empty(N_PLANT_STATES),
        np.empty(4),
        np.empty(6),
        np.empty(6),
        np.zeros(4),
        np.empty(4),
    )


@njit(cache=True)
def plant_step(
    pk: PackedPlant,
    mode: int,
    u: NDArray[np.float64],
    ext: NDArray[np.float64],
    x: NDArray[np.float64],
    t: float,
    dt: float,
    events: NDArray[np.float64],
) -> tuple[int, int]:
    """Advance the plant state ``x`` (26,) in place by ``dt``; return ``(mode, n_events)``.

    Parameters
    ----------
    pk : PackedPlant
        Plant bundle.
    mode : int
        Cable mode at the start of the step.
    u : ndarray, shape (4,)
        ``U1..U4`` held over the step, N.
    ext : ndarray, shape (9,)
        External forces on UAV and load (N) and the gust air velocity (m/s), held
        over the step.
    x : ndarray, shape (26,)
        State; overwritten with the state at ``t + dt``.
    t, dt : float
        Start time and step, s.
    events : ndarray, shape (k, 4)
        Receives up to ``k`` events located in the step, rows as
        :data:`EVENT_COLUMNS`.

    Returns
    -------
    mode : int
        Cable mode at ``t + dt``.
    n_events : int
        Rows of ``events`` written.

    Notes
    -----
    A switch is sought at the end of each (sub)step: taut -> slack when the taut
    tension there is negative, slack -> taut when the distance there is ``>= l``.
    It is then located by bisection on the length of an RK4 step from the
    (sub)step's start until the bracket is ``event_tolerance`` wide; the state is
    taken at the bracket's far end (just past the switch), the switch applied, and
    the rest of the step integrated in the new mode. A switch that happens and
    undoes itself within one step is not seen.
    """
    return plant_step_work(pk, mode, u, ext, x, t, dt, events, plant_work())


@njit(cache=True)
def plant_step_work(
    pk: PackedPlant,
    mode: int,
    u: NDArray[np.float64],
    ext: NDArray[np.float64],
    x: NDArray[np.float64],
    t: float,
    dt: float,
    events: NDArray[np.float64],
    work: PlantWork,
) -> tuple[int, int]:
    """:func:`plant_step` with caller-owned scratch ``work`` (:func:`plant_work`)."""
    if ext.shape[0] != 9 or u.shape[0] != 4 or x.shape[0] != N_PLANT_STATES:
        raise ValueError("plant_step: u must have 4, ext 9 and x 26 components")
    U, F, acc, speed_cmd = work.U, work.F, work.acc, work.speed_cmd
    w, trial = work.stages, work.trial
    if pk.rotors_on:
        mix(pk.rot, u, work.thrust)
        speed_command(pk.rot, work.thrust, speed_cmd)
    n_events = 0
    h = dt
    t_now = t
    while True:
        _rk4(pk, mode, u, speed_cmd, ext, x, h, trial, w, U, F, acc)
        if (
            not pk.hybrid
            or n_events >= events.shape[0]
            or not _crossed(pk, mode, u, ext, trial, U, F, acc)
        ):
            for i in range(N_PLANT_STATES):
                x[i] = trial[i]
            break
        if mode == TAUT and taut_tension(pk, u, ext, x, U, F, acc) < 0.0:
            hi = 0.0  # already past the switch at the start of the (sub)step
        else:
            lo, hi = 0.0, h
            while hi - lo > pk.event_tolerance:
                mid = 0.5 * (lo + hi)
                _rk4(pk, mode, u, speed_cmd, ext, x, mid, trial, w, U, F, acc)
                if _crossed(pk, mode, u, ext, trial, U, F, acc):
                    hi = mid
                else:
                    lo = mid
            _rk4(pk, mode, u, speed_cmd, ext, x, hi, trial, w, U, F, acc)
            for i in range(N_PLANT_STATES):
                x[i] = trial[i]
        t_now += hi
        h -= hi
        row = events[n_events]
        row[0] = t_now
        if mode == TAUT:
            sync_load(pk, TAUT, x)
            mode = SLACK
            row[1], row[2], row[3] = EVENT_SLACK, 0.0, 0.0
        else:
            J, v_n, plastic = apply_snap(pk, x)
            row[1], row[2], row[3] = EVENT_SNAP, J, v_n
            if plastic:
                _to_sphere(pk, x)
                sync_load(pk, SLACK, x)  # angles and rates of the (now taut) direction
                mode = TAUT
        n_events += 1
        if h <= 0.0:
            break
    sync_load(pk, mode, x)
    return mode, n_events


# ---------------------------------------------------------------- Python helpers


def plant_state(
    x: ArrayLike,
    params: Params | Mapping[str, Any] | None = None,
    *,
    rotor_speed: ArrayLike = (0.0, 0.0, 0.0, 0.0),
    load: tuple[ArrayLike, ArrayLike] | None = None,
) -> tuple[NDArray[np.float64], int]:
    """A 26-component plant state and its cable mode from the paper plant's 16-component state.

    Parameters
    ----------
    x : array_like, shape (16,)
        The paper plant's state (slots 11..13 body rates if the plant is run "rigid-body").
    params : Params, dict or None
        Plant parameters.
    rotor_speed : array_like, shape (4,)
        Initial rotor speeds, rad/s.
    load : (position, velocity) or None
        ``None``: the cable is taut and the load follows from the swing angles;
        otherwise the load's position (m) and velocity (m/s), inertial frame, and
        the cable starts slack (its distance must be ``<= l``).

    Returns
    -------
    state : ndarray, shape (26,)
    mode : int
    """
    pk = PlantOptions().packed(params)
    s = np.zeros(N_PLANT_STATES)
    s[:16] = np.asarray(x, dtype=float)
    s[IROTOR : IROTOR + 4] = np.asarray(rotor_speed, dtype=float)
    if load is None:
        sync_load(pk, TAUT, s)
        return s, TAUT
    s[ILOAD : ILOAD + 3] = np.asarray(load[0], dtype=float)
    s[ILOADV : ILOADV + 3] = np.asarray(load[1], dtype=float)
    if _separation(pk, s) > 0.0:
        raise InputError(f"the load is further than the cable length {pk.p.l} m from the UAV")
    sync_load(pk, SLACK, s)
    return s, SLACK


def plant_momentum(
    s: ArrayLike, params: Params | Mapping[str, Any] | None = None
) -> NDArray[np.float64]:
    """Total linear momentum ``M v + m v_load`` of a plant state (26,) or states (N, 26), kg m/s.

    Uses the load velocity slots, valid in either mode after a step.
    """
    p = as_params(params)
    a = np.asarray(s, dtype=float)
    return p.M * a[..., 8:11] + p.m * a[..., ILOADV : ILOADV + 3]
