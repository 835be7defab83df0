"""Geometric control of a quadrotor with a cable-suspended load (Sreenath, Lee, Kumar 2013).

Load position -> desired cable direction -> thrust vector, then the cascade's
attitude loop tracks the thrust direction (``docs/controllers/geometric.md``).

With ``x_L`` the load position, ``q`` the unit cable vector from the UAV to the
load (our ``n(alpha, beta)``), ``mQ = M``, ``mL = m``, ``l`` the cable length::

    A   = -kx e_x - kv e_v + (mQ + mL)(a_L,d + g e3) + mQ l (qd . qd) q
    q_c = -A / |A|
    F_n = (A . q) q
    e_q = q x (q x q_c),  e_qd = qd - (q_c x qd_c) x q
    F_pd = -kq e_q - kw e_qd
    F_ff = mQ l (q . (q_c x qd_c)) (q x qd) + mQ l (q_c x qdd_c) x q
    f   = F_n - F_pd - F_ff

``qd_c`` and ``qdd_c`` are the differential-flatness feed-forward: the derivatives
of the cable direction of the reference alone, ``-(a_L,d + g e3) / |a_L,d + g e3|``,
taken by backward differences of its values at the outer period (the reference
interface gives position, velocity and acceleration, not jerk and snap).

The attitude law that tracks the direction of ``f``: on the paper's plant (Euler-angle
rates taken as body rates) the cascade's Euler-angle PD loop; on the rigid-body plant
Lee, Leok and McClamroch's tracking law on SO(3) (:func:`so3_angular_acceleration`)::

    e_R = 1/2 vee(Rd^T R - R^T Rd),   e_W = W - R^T Rd Wd
    M   = -kR e_R - kW e_W + W x J W - J (hat(W) R^T Rd Wd - R^T Rd Wd_dot)
    U1  = f . R e3

with ``Rd = [b1d, b2d, b3d]`` from ``b3d = f / |f|`` and the heading ``psi_d``
(:func:`desired_rotation`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from slungload._jit import kernel, njit
from slungload.control.baselines import (
    AttitudeGains,
    AttitudeLoop,
    AttitudeMemory,
    AttitudePacked,
    attitude_command,
    force_kernel,
    limits_for,
    scenario_data,
)
from slungload.control.cascade import CHANNELS, Limits, attitude_moments
from slungload.control.channel import reset_memory
from slungload.control.integral import check_integral, integral_force
from slungload.control.interface import CompiledController
from slungload.control.kernels import register_kernel
from slungload.conventions import (
    IALPHA,
    IALPHAD,
    IBETA,
    IBETAD,
    IP,
    IPHI,
    IPSI,
    IQ,
    IR,
    ITHETA,
    IVX,
    IX,
    REF_YAW,
    pack_reference,
)
from slungload.errors import ConfigError
from slungload.model.params import Params
from slungload.model.rigid_body import body_rates, rotation_into

__all__ = [
    "ATTITUDE_LAWS",
    "CABLE_DAMPING",
    "CABLE_FREQUENCY",
    "DESIRED_RATES",
    "GeometricController",
    "GeometricGains",
    "GeometricMemory",
    "GeometricPacked",
    "SO3Gains",
    "attitude_error",
    "cable_gains",
    "desired_rotation",
    "geometric_reset",
    "geometric_step",
    "load_state",
    "rate_error",
    "so3_angular_acceleration",
    "thrust_vector",
]

ATTITUDE_LAWS: tuple[str, ...] = ("auto", "euler", "so3")
"""``attitude_law`` options: follow the plant, the Euler-angle PD loop, the SO(3) law."""
PLANT_ATTITUDES: tuple[str, ...] = ("paper", "rigid-body")
"""``plant_attitude`` options (the scenario's ``[plant] attitude``)."""
DESIRED_RATES: tuple[str, ...] = ("heading", "zero")
"""``desired_rates`` options of the SO(3) law: ``Wd``, ``Wd_dot`` from the heading, or 0."""

# offsets of the 3-vectors in GeometricMemory.work, the kernels' 1-D scratch (3 floats each;
# one flat array: rows of a 2-D scratch would each be a new array in the loop)
_XL, _VL, _Q, _QD = 0, 3, 6, 9  # load position (m), velocity (m/s), cable q, its rate (1/s)
_EX, _EV, _ACC = 12, 15, 18  # load position and velocity errors, desired load acceleration
_QC_DOT, _QC_DDOT = 21, 24  # feed-forward derivatives of the reference cable (1/s, 1/s^2)
_F, _QC = 27, 30  # thrust vector of the law (N), desired cable direction q_c
_W, _WD, _WDD, _WB = 33, 36, 39, 42  # body rates, Wd, Wd_dot, the Wd before (rad/s, rad/s^2)
_ER, _EW, _AA = 45, 48, 51  # e_R, e_W, the SO(3) law's angular acceleration (rad/s^2)
_FI = 54  # the integral force ki xi of the load position error (N, control.integral)
WORK_SIZE = 57


CABLE_FREQUENCY: float = 5.0
"""``wq``, rad/s: natural frequency of the linearised cable loop of the default ``kq``, ``kw``."""
CABLE_DAMPING: float = 0.8
"""``zq``: damping ratio of the linearised cable loop of the default ``kq``, ``kw``."""


def cable_gains(
    uav_mass: float,
    cable_length: float,
    frequency: float = CABLE_FREQUENCY,
    damping: float = CABLE_DAMPING,
) -> tuple[float, float]:
    """``kq = M l wq^2`` (N) and ``kw = 2 zq M l wq`` (N s): the cable loop's gains.

    Linearised at hover the cable obeys ``M l betadd = -kq (beta - beta_c) - kw betad``
    (and the same in alpha), so its poles are the roots of ``M l s^2 + kw s + kq``:
    natural frequency ``wq`` and damping ratio ``zq`` whatever the mass and length.

    Parameters
    ----------
    uav_mass : float
        ``M``, kg (the controller's nominal UAV).
    cable_length : float
        ``l``, m.
    frequency : float
        ``wq``, rad/s.
    damping : float
        ``zq``, 1.
    """
    inertia = uav_mass * cable_length  # M l, kg m: what the cable angle's acceleration sees
    return inertia * frequency**2, 2.0 * damping * inertia * frequency


@dataclass(frozen=True)
class GeometricGains:
    """Gains of the load-position and cable-direction loops.

    Attributes
    ----------
    kx : tuple of 3 float
        Load position gains, N/m.
    kv : tuple of 3 float
        Load velocity gains, N s/m.
    kq : float or None
        Cable direction gain, N (per unit of ``e_q``). None: :func:`cable_gains` of the
        controller's nominal UAV mass and cable length, ``cable_frequency`` and
        ``cable_damping`` (:meth:`at`).
    kw : float or None
        Cable rate gain, N s. None: as ``kq``.
    cable_frequency : float
        ``wq``, rad/s: natural frequency of the linearised cable loop, giving a ``kq``,
        ``kw`` left None.
    cable_damping : float
        ``zq``: its damping ratio.
    ki : tuple of 3 float
        Gains of the integral of the load position error, N/(m s) (>= 0; 0 switches
        an axis off): ``A`` gains ``-ki xi``, ``xi`` the clamped integral
        (:mod:`slungload.control.integral`).
    integral_limit : float
        Clamp of each component of ``ki xi``, N (inf: none).

    Notes
    -----
    Defaults for Table 1: ``kx = Mt (2.5, 2.5, 3)``, ``kv = Mt (3, 3, 3)`` (the paper
    scenario's PID per unit mass), ``ki = Mt (1, 1, 1)`` (on z at hover the three poles of
    ``Mt s^3 + kv s^2 + kx s + ki`` at -1 rad/s), and ``kq = M l wq^2``,
    ``kw = 2 zq M l wq`` with ``wq = 5 rad/s``, ``zq = 0.8`` (:func:`cable_gains`; 13.5 N
    and 4.32 N s on the 0.3 m cable), so that the cable loop keeps its poles on any cable.
    ``integral_limit = 5 N``: above the 2.9 N a 0.3 kg load the controller does not know
    asks for (the robustness grid's 0.5 kg against the nominal 0.2 kg).
    """

    kx: tuple[float, float, float] = (5.0, 5.0, 6.0)
    kv: tuple[float, float, float] = (6.0, 6.0, 6.0)
    kq: float | None = None
    kw: float | None = None
    cable_frequency: float = CABLE_FREQUENCY
    cable_damping: float = CABLE_DAMPING
    ki: tuple[float, float, float] = (2.0, 2.0, 2.0)
    integral_limit: float = 5.0

    def __post_init__(self) -> None:
        cable = [v for v in (self.kq, self.kw) if v is not None]
        values = [*self.kx, *self.kv, *cable, self.cable_frequency, self.cable_damping]
        if len(self.kx) != 3 or len(self.kv) != 3:
            raise ConfigError("geometric gains: kx and kv need 3 components (x, y, z)")
        if not all(isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in values):
            raise ConfigError(f"geometric gains must be finite and > 0, got {self}")
        check_integral("geometric gains", self.ki, self.integral_limit)

    def at(self, params: Params) -> GeometricGains:
        """These gains with a ``kq``, ``kw`` left None set by :func:`cable_gains` of ``params``.

        ``params``: the controller's nominal plant (``M``, kg; ``l``, m); the loop's
        ``cable_frequency`` and ``cable_damping``.
        """
        kq, kw = cable_gains(params.M, params.l, self.cable_frequency, self.cable_damping)
        return replace(
            self,
            kq=kq if self.kq is None else self.kq,
            kw=kw if self.kw is None else self.kw,
        )


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):  # type: ignore[no-untyped-def]
    """``a x b`` of two 3-vectors given by components (numpy's ``cross``, term by term)."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always")
def load_kinematics(y, l, w):  # type: ignore[no-untyped-def]
    """Load position, velocity, cable vector ``q`` and its rate of ``y`` into ``w`` (scratch).

    ``q = n(alpha, beta)`` of ``docs/conventions.md``, from the UAV to the load; ``l``
    the cable length (m). Writes ``w[_XL]``, ``w[_VL]``, ``w[_Q]``, ``w[_QD]`` (3 each).
    """
    a, b, ad, bd = y[IALPHA], y[IBETA], y[IALPHAD], y[IBETAD]
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    w[_Q], w[_Q + 1], w[_Q + 2] = sb, -sa * cb, -ca * cb
    w[_QD] = cb * bd
    w[_QD + 1] = -ca * cb * ad + sa * sb * bd
    w[_QD + 2] = sa * cb * ad + ca * sb * bd
    for i in range(3):
        w[_XL + i] = y[IX + i] + l * w[_Q + i]
        w[_VL + i] = y[IVX + i] + l * w[_QD + i]


def load_state(
    measurement: NDArray[np.float64], cable_length: float
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Load position (m), load velocity (m/s), cable vector ``q`` and its rate (1/s).

    ``q = n(alpha, beta)`` of ``docs/conventions.md``, from the UAV to the load
    (:func:`load_kinematics`).
    """
    w = np.zeros(WORK_SIZE)
    load_kinematics(np.ascontiguousarray(measurement, dtype=np.float64), float(cable_length), w)
    return w[_XL : _XL + 3], w[_VL : _VL + 3], w[_Q : _Q + 3], w[_QD : _QD + 3]


@njit(cache=True, inline="always")
def thrust_law(w, law, load):  # type: ignore[no-untyped-def]
    """The law of the module docstring on the scratch ``w``: thrust vector and ``q_c``.

    Reads ``e_x``, ``e_v`` (m, m/s; measured minus desired), the desired load
    acceleration (m/s^2), ``q``, ``qd`` and the feed-forward ``qd_c``, ``qdd_c`` from
    ``w[_EX]``, ``w[_EV]``, ``w[_ACC]``, ``w[_Q]``, ``w[_QD]``, ``w[_QC_DOT]``,
    ``w[_QC_DDOT]``; writes ``f`` (N) into ``w[_F]`` and ``q_c`` into ``w[_QC]``.
    ``law`` = [kx (3), kv (3), kq, kw, ...], ``load`` = [M (kg), m (kg), l (m), g (m/s^2)];
    the integral force ``ki xi`` (N) is read from ``w[_FI]`` (zero: no integral action).
    Sums run in numpy's order (the law's Python form, term by term).
    """
    mq, ml, l, g = load[0], load[1], load[2], load[3]
    kq, kw = law[6], law[7]
    q0, q1, q2 = w[_Q], w[_Q + 1], w[_Q + 2]
    d0, d1, d2 = w[_QD], w[_QD + 1], w[_QD + 2]
    k = mq * l * (d0 * d0 + d1 * d1 + d2 * d2)
    for i in range(3):
        e3 = 1.0 if i == 2 else 0.0
        w[_F + i] = (
            -law[i] * w[_EX + i]
            - law[3 + i] * w[_EV + i]
            - w[_FI + i]
            + (mq + ml) * (w[_ACC + i] + g * e3)
            + k * w[_Q + i]
        )  # A, held in w[_F] until f replaces it
    a0, a1, a2 = w[_F], w[_F + 1], w[_F + 2]
    norm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    c0, c1, c2 = -a0 / norm, -a1 / norm, -a2 / norm
    w[_QC], w[_QC + 1], w[_QC + 2] = c0, c1, c2
    aq = a0 * q0 + a1 * q1 + a2 * q2
    v0, v1, v2 = _cross(q0, q1, q2, c0, c1, c2)
    eq = _cross(q0, q1, q2, v0, v1, v2)  # e_q = q x (q x q_c)
    cd = _cross(c0, c1, c2, w[_QC_DOT], w[_QC_DOT + 1], w[_QC_DOT + 2])  # q_c x qd_c
    t = _cross(cd[0], cd[1], cd[2], q0, q1, q2)
    s = q0 * cd[0] + q1 * cd[1] + q2 * cd[2]
    qxqd = _cross(q0, q1, q2, d0, d1, d2)
    cdd = _cross(c0, c1, c2, w[_QC_DDOT], w[_QC_DDOT + 1], w[_QC_DDOT + 2])
    t2 = _cross(cdd[0], cdd[1], cdd[2], q0, q1, q2)
    qd = (d0, d1, d2)
    q = (q0, q1, q2)
    for i in range(3):
        e_qd = qd[i] - t[i]
        f_pd = -kq * eq[i] - kw * e_qd
        f_ff = mq * l * s * qxqd[i] + mq * l * t2[i]
        w[_F + i] = aq * q[i] - f_pd - f_ff


def thrust_vector(
    e_x: NDArray,
    e_v: NDArray,
    acc_d: NDArray,
    q: NDArray,
    qd: NDArray,
    qc_dot: NDArray,
    qc_ddot: NDArray,
    gains: GeometricGains,
    params: Params,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The law of the module docstring (:func:`thrust_law`): thrust vector ``f`` (N) and ``q_c``.

    Parameters
    ----------
    e_x, e_v : ndarray, shape (3,)
        Load position (m) and velocity (m/s) errors, measured minus desired.
    acc_d : ndarray, shape (3,)
        Desired load acceleration, m/s^2.
    q, qd : ndarray, shape (3,)
        Cable unit vector (UAV to load) and its time derivative (1/s).
    qc_dot, qc_ddot : ndarray, shape (3,)
        Feed-forward derivatives of the desired cable direction, 1/s and 1/s^2.
    gains : GeometricGains
        A ``kq``, ``kw`` left None: :func:`cable_gains` of ``params``.
    params : Params
        Nominal ``M`` (kg), ``m`` (kg), ``l`` (m), ``g`` (m/s^2).
    """
    w = np.zeros(WORK_SIZE)
    for at, v in ((_EX, e_x), (_EV, e_v), (_ACC, acc_d), (_Q, q), (_QD, qd),
                  (_QC_DOT, qc_dot), (_QC_DDOT, qc_ddot)):  # fmt: skip
        w[at : at + 3] = v
    thrust_law(w, _law_array(gains.at(params)), _load_array(params))
    return w[_F : _F + 3], w[_QC : _QC + 3]


def _law_array(gains: GeometricGains) -> NDArray[np.float64]:
    """``[kx (3), kv (3), kq, kw, ki (3), integral_limit]``, as the kernels take the gains.

    ``gains``: with ``kq``, ``kw`` set (:meth:`GeometricGains.at`).
    """
    values = [*gains.kx, *gains.kv, gains.kq, gains.kw, *gains.ki, gains.integral_limit]
    return np.array(values, dtype=float)


def _load_array(params: Params) -> NDArray[np.float64]:
    """``[M, m, l, g]`` (kg, kg, m, m/s^2), as :func:`thrust_law` takes the nominal plant."""
    return np.array([params.M, params.m, params.l, params.g], dtype=float)


@njit(cache=True, inline="always")
def feedforward_kernel(qff, counts, a0, a1, a2, g, h, on, w):  # type: ignore[no-untyped-def]
    """Backward-difference ``qd_c`` (1/s) and ``qdd_c`` (1/s^2) of the reference cable.

    One call per outer period (``h``, s) with the desired load acceleration
    ``(a0, a1, a2)`` (m/s^2): its cable direction ``-(a + g e3) / |a + g e3|`` enters
    the history ``qff`` (3, 3; row 0 the newest), ``counts[1]`` counts it (to 3);
    writes ``w[_QC_DOT]``, ``w[_QC_DDOT]`` (zero until there is history, or if not ``on``).
    """
    p0, p1, p2 = a0 + g * 0.0, a1 + g * 0.0, a2 + g * 1.0
    norm = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    q_ff = (-p0 / norm, -p1 / norm, -p2 / norm)
    for i in range(3):
        qff[2, i] = qff[1, i]
        qff[1, i] = qff[0, i]
        qff[0, i] = q_ff[i]
    counts[1] = min(counts[1] + 1, 3)
    n = counts[1]
    for i in range(3):
        w[_QC_DOT + i] = 0.0
        w[_QC_DDOT + i] = 0.0
        if on and n >= 2:
            w[_QC_DOT + i] = (qff[0, i] - qff[1, i]) / h
            if n >= 3:
                w[_QC_DDOT + i] = (qff[0, i] - 2.0 * qff[1, i] + qff[2, i]) / (h * h)


@njit(cache=True, inline="always")
def geometric_outer(law, load, period, feedforward, veh, lim, y, ref, w, qff, counts, xi, acc,
                    force, held):  # type: ignore[no-untyped-def]  # fmt: skip
    """The load and cable law of :func:`geometric_step`: thrust vector, limited, into ``force``.

    The load's desired position is the UAV reference ``ref[0:3]`` shifted down by the
    cable length, with its velocity and acceleration; ``xi`` (3, m s) the clamped
    integral of the load position error (advanced here, gains ``law[8:11]``, clamp
    ``law[11]``, :func:`~slungload.control.integral.integral_force`); ``force`` (N) and ``held`` =
    [U1 (N), phi_d (rad), theta_d (rad)] as :func:`~slungload.control.baselines.force_kernel`
    writes them; ``period`` is the outer period (s).
    """
    l = load[2]
    load_kinematics(y, l, w)
    for i in range(3):
        e3 = 1.0 if i == 2 else 0.0
        w[_EX + i] = w[_XL + i] - (ref[i] - l * e3)
        w[_EV + i] = w[_VL + i] - ref[3 + i]
        w[_ACC + i] = ref[6 + i]
        w[_FI + i] = integral_force(xi, i, w[_EX + i], period, law[8 + i], law[11])
    feedforward_kernel(qff, counts, ref[6], ref[7], ref[8], load[3], period, feedforward, w)
    thrust_law(w, law, load)
    force_kernel(veh, lim, w[_F], w[_F + 1], w[_F + 2], y[IPSI], acc, force, held)


@dataclass(frozen=True)
class SO3Gains:
    """Gains of the SO(3) attitude law, per body axis (x, y, z).

    Attributes
    ----------
    kR : tuple of 3 float
        Attitude gains, N m/rad (per unit of ``e_R``).
    kW : tuple of 3 float
        Angular-rate gains, N m s/rad.

    Notes
    -----
    Linearised at ``R = Rd`` each axis obeys ``J_i e_i'' + kW_i e_i' + kR_i e_i = 0``:
    natural frequency ``sqrt(kR_i / J_i)`` and damping ``kW_i / (2 sqrt(kR_i J_i))``.
    :meth:`from_attitude` makes that the Euler-angle PD loop's linearisation.
    """

    kR: tuple[float, float, float]
    kW: tuple[float, float, float]

    def __post_init__(self) -> None:
        if not all(isinstance(v, tuple | list) and len(v) == 3 for v in (self.kR, self.kW)):
            raise ConfigError(
                "geometric so3_gains: kR and kW need 3 components (x, y, z), "
                f"got kR = {self.kR!r}, kW = {self.kW!r}"
            )
        values = [*self.kR, *self.kW]
        if not all(isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in values):
            raise ConfigError(f"geometric so3_gains must be finite and > 0, got {self}")

    @classmethod
    def from_attitude(cls, attitude: AttitudeGains, params: Params) -> SO3Gains:
        """``kR = J kp``, ``kW = J kd`` of the PD gains (1/s^2, 1/s) and inertias (kg m^2)."""
        inertia = (params.Ix, params.Iy, params.Iz)
        pd = (attitude.roll, attitude.pitch, attitude.yaw)
        if not all(v > 0 for pair in pd for v in pair):
            raise ConfigError(
                "geometric so3_gains: the default kR = J kp, kW = J kd needs attitude "
                f"gains kp, kd > 0 (controller.phi, theta, psi), got {attitude}; "
                "or give so3_gains = {kR = [...], kW = [...]}"
            )
        return cls(
            kR=(inertia[0] * pd[0][0], inertia[1] * pd[1][0], inertia[2] * pd[2][0]),
            kW=(inertia[0] * pd[0][1], inertia[1] * pd[1][1], inertia[2] * pd[2][1]),
        )


@njit(cache=True, inline="always")
def _tdot(A, i, B, j):  # type: ignore[no-untyped-def]
    """``(A^T B)[i, j]`` of two (3, 3) arrays, summed in order."""
    return A[0, i] * B[0, j] + A[1, i] * B[1, j] + A[2, i] * B[2, j]


@njit(cache=True, inline="always")
def attitude_error_into(R, Rd, out, at):  # type: ignore[no-untyped-def]
    """``e_R = 1/2 vee(Rd^T R - R^T Rd)`` into ``out[at:at + 3]``: Lee et al. 2010, eq. (9)."""
    out[at] = 0.5 * (_tdot(Rd, 2, R, 1) - _tdot(R, 2, Rd, 1))
    out[at + 1] = 0.5 * (_tdot(Rd, 0, R, 2) - _tdot(R, 0, Rd, 2))
    out[at + 2] = 0.5 * (_tdot(Rd, 1, R, 0) - _tdot(R, 1, Rd, 0))


@njit(cache=True, inline="always")
def rate_error_into(R, Rd, w):  # type: ignore[no-untyped-def]
    """``e_W = W - R^T Rd Wd`` (rad/s) of ``w[_W]``, ``w[_WD]`` into ``w[_EW]``: eq. (10)."""
    v0 = Rd[0, 0] * w[_WD] + Rd[0, 1] * w[_WD + 1] + Rd[0, 2] * w[_WD + 2]
    v1 = Rd[1, 0] * w[_WD] + Rd[1, 1] * w[_WD + 1] + Rd[1, 2] * w[_WD + 2]
    v2 = Rd[2, 0] * w[_WD] + Rd[2, 1] * w[_WD + 1] + Rd[2, 2] * w[_WD + 2]
    for i in range(3):
        w[_EW + i] = w[_W + i] - (R[0, i] * v0 + R[1, i] * v1 + R[2, i] * v2)


@njit(cache=True, inline="always")
def _rotated_rates(R, Rd, i, w):  # type: ignore[no-untyped-def]
    """Row ``i`` of ``R^T Rd`` times ``Wd`` and ``Wd_dot`` (``w[_WD]``, ``w[_WDD]``)."""
    m0, m1, m2 = _tdot(R, i, Rd, 0), _tdot(R, i, Rd, 1), _tdot(R, i, Rd, 2)
    return (
        m0 * w[_WD] + m1 * w[_WD + 1] + m2 * w[_WD + 2],
        m0 * w[_WDD] + m1 * w[_WDD + 1] + m2 * w[_WDD + 2],
    )


@njit(cache=True, inline="always")
def so3_law(R, Rd, w, so3):  # type: ignore[no-untyped-def]
    """:func:`so3_angular_acceleration` on the scratch ``w``: into ``w[_AA]`` (rad/s^2).

    Reads ``W``, ``Wd``, ``Wd_dot`` from ``w[_W]``, ``w[_WD]``, ``w[_WDD]``;
    ``so3`` = [kR (3), kW (3), Ix, Iy, Iz]. Hand loops for the 3x3 products.
    """
    attitude_error_into(R, Rd, w, _ER)
    rate_error_into(R, Rd, w)
    a0, c0 = _rotated_rates(R, Rd, 0, w)  # (R^T Rd Wd)_i, (R^T Rd Wd_dot)_i
    a1, c1 = _rotated_rates(R, Rd, 1, w)
    a2, c2 = _rotated_rates(R, Rd, 2, w)
    c = (c0, c1, c2)
    b = _cross(w[_W], w[_W + 1], w[_W + 2], a0, a1, a2)  # hat(W) R^T Rd Wd
    for i in range(3):
        pd = -(so3[i] * w[_ER + i] + so3[3 + i] * w[_EW + i]) / so3[6 + i]
        w[_AA + i] = pd - (b[i] - c[i])


@njit(cache=True)
def attitude_error(R: NDArray[np.float64], Rd: NDArray[np.float64]) -> NDArray[np.float64]:
    """``e_R = 1/2 vee(Rd^T R - R^T Rd)`` (shape (3,)): Lee et al. 2010, eq. (9).

    For ``R = Rd exp(theta hat(n))``, ``e_R = sin(theta) n`` (body frame of ``R``).
    """
    out = np.empty(3)
    attitude_error_into(R, Rd, out, 0)
    return out


@njit(cache=True)
def rate_error(
    R: NDArray[np.float64],
    W: NDArray[np.float64],
    Rd: NDArray[np.float64],
    Wd: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``e_W = W - R^T Rd Wd`` (rad/s, body frame): Lee et al. 2010, eq. (10)."""
    w = np.zeros(WORK_SIZE)
    w[_W : _W + 3] = W
    w[_WD : _WD + 3] = Wd
    rate_error_into(R, Rd, w)
    return w[_EW : _EW + 3].copy()


@njit(cache=True)
def so3_angular_acceleration(
    R: NDArray[np.float64],
    W: NDArray[np.float64],
    Rd: NDArray[np.float64],
    Wd: NDArray[np.float64],
    Wd_dot: NDArray[np.float64],
    kR: NDArray[np.float64],
    kW: NDArray[np.float64],
    inertia: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The SO(3) law as a body angular acceleration ``a`` (rad/s^2): ``M = J a + W x J W``.

    Parameters
    ----------
    R, Rd : ndarray, shape (3, 3)
        Measured and desired body-to-inertial rotations.
    W, Wd : ndarray, shape (3,)
        Measured and desired body rates, each in its own body frame, rad/s.
    Wd_dot : ndarray, shape (3,)
        Time derivative of ``Wd``, rad/s^2.
    kR, kW : ndarray, shape (3,)
        Gains per body axis, N m/rad and N m s/rad (:class:`SO3Gains`).
    inertia : ndarray, shape (3,)
        Principal inertias ``(Ix, Iy, Iz)``, kg m^2.

    Notes
    -----
    Lee, Leok and McClamroch (CDC 2010), eq. (16):
    ``M = -kR e_R - kW e_W + W x J W - J (hat(W) R^T Rd Wd - R^T Rd Wd_dot)``, split as
    ``M = J a + W x J W``: the gyroscopic term and the moment limit are added by the
    cascade's :func:`~slungload.control.cascade.attitude_moments` (the same code as
    every other attitude loop of the package). The kernel is :func:`so3_law`.
    """
    w = np.zeros(WORK_SIZE)
    w[_W : _W + 3] = W
    w[_WD : _WD + 3] = Wd
    w[_WDD : _WDD + 3] = Wd_dot
    so3 = np.empty(9)
    so3[0:3], so3[3:6], so3[6:9] = kR, kW, inertia
    so3_law(R, Rd, w, so3)
    return w[_AA : _AA + 3].copy()


@njit(cache=True, inline="always")
def desired_rotation_into(b0, b1, b2, psi_d, Rd):  # type: ignore[no-untyped-def]
    """:func:`desired_rotation` of ``b3d = (b0, b1, b2)`` written into ``Rd`` (3, 3)."""
    c, s = math.cos(psi_d), math.sin(psi_d)
    e0, e1, e2 = _cross(b0, b1, b2, c, s, 0.0)  # b3d x b1c
    norm = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    e0, e1, e2 = e0 / norm, e1 / norm, e2 / norm
    Rd[0, 0], Rd[1, 0], Rd[2, 0] = _cross(e0, e1, e2, b0, b1, b2)  # b2d x b3d
    Rd[0, 1], Rd[1, 1], Rd[2, 1] = e0, e1, e2
    Rd[0, 2], Rd[1, 2], Rd[2, 2] = b0, b1, b2


@njit(cache=True)
def desired_rotation(b3d: NDArray[np.float64], psi_d: float) -> NDArray[np.float64]:
    """``Rd = [b1d, b2d, b3d]`` of a thrust direction and a heading (Lee et al. 2010).

    Parameters
    ----------
    b3d : ndarray, shape (3,)
        Desired body z axis (unit vector, inertial frame, z up).
    psi_d : float
        Desired heading, rad: ``b1c = (cos psi_d, sin psi_d, 0)``.

    Returns
    -------
    ndarray, shape (3, 3)
        ``b2d = b3d x b1c / |b3d x b1c|``, ``b1d = b2d x b3d``: ``b1d`` is ``b1c``
        projected on the plane normal to ``b3d``. Defined while ``b3d`` is not
        horizontal; the thrust's tilt limit (< 90 deg) keeps it so.
    """
    Rd = np.empty((3, 3))
    desired_rotation_into(b3d[0], b3d[1], b3d[2], psi_d, Rd)
    return Rd


@njit(cache=True, inline="always")
def desired_rates_kernel(b0, b1, b2, psi_d, heading, h, psi, counts, Rd, Rd1, Rd2, w):  # type: ignore[no-untyped-def]
    """``Rd`` of ``b3d = (b0, b1, b2)`` and ``psi_d`` (rad), and the desired rates into ``w``.

    ``psi`` (3) holds this call's yaw reference and the two before, ``counts[2]`` how
    many (to 3); with ``heading``, ``Wd = e_R(Rd_k, Rd_k-1) / h`` into ``w[_WD]``
    and ``Wd_dot`` the backward difference of two such rates into ``w[_WDD]``
    (``Rd1``, ``Rd2`` the rotations of the earlier yaw references at this ``b3d``;
    ``h`` the attitude period, s); zero until there is history, or without ``heading``.
    """
    psi[2], psi[1], psi[0] = psi[1], psi[0], psi_d
    counts[2] = min(counts[2] + 1, 3)
    n = counts[2]
    for i in range(3):
        w[_WD + i] = 0.0
        w[_WDD + i] = 0.0
    desired_rotation_into(b0, b1, b2, psi[0], Rd)
    if heading and n >= 2:
        desired_rotation_into(b0, b1, b2, psi[1], Rd1)
        attitude_error_into(Rd, Rd1, w, _WD)
        for i in range(3):
            w[_WD + i] = w[_WD + i] / h
        if n >= 3:
            desired_rotation_into(b0, b1, b2, psi[2], Rd2)
            attitude_error_into(Rd1, Rd2, w, _WB)
            for i in range(3):
                w[_WDD + i] = (w[_WD + i] - w[_WB + i] / h) / h


@njit(cache=True, inline="always")
def so3_command(so3, heading, h, veh, lim, y, ref, force, w, psi, counts, R, Rd, Rd1, Rd2, u,
                outputs):  # type: ignore[no-untyped-def]  # fmt: skip
    """One period of the SO(3) law (:class:`GeometricController` Notes); writes ``u`` (4), N.

    ``force`` (N) is the held thrust vector; the angular accelerations (rad/s^2) land
    in ``outputs[3:6]``; ``R``, ``Rd``, ``Rd1``, ``Rd2`` (3, 3) are scratch.
    """
    phi, theta = y[IPHI], y[ITHETA]
    rotation_into(phi, theta, y[IPSI], R)
    p, q, r = body_rates(phi, theta, y[IP], y[IQ], y[IR])  # the slots hold Euler rates
    w[_W], w[_W + 1], w[_W + 2] = p, q, r
    f0, f1, f2 = force[0], force[1], force[2]
    norm = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    desired_rates_kernel(f0 / norm, f1 / norm, f2 / norm, ref[REF_YAW], heading, h, psi, counts, Rd,
                         Rd1, Rd2, w)  # fmt: skip
    so3_law(R, Rd, w, so3)
    for i in range(3):
        outputs[3 + i] = w[_AA + i]
    u[0] = min(max(f0 * R[0, 2] + f1 * R[1, 2] + f2 * R[2, 2], 0.0), lim[0])
    attitude_moments(veh, lim, w[_AA], w[_AA + 1], w[_AA + 2], p, q, r, 0.0, u)


class GeometricPacked(NamedTuple):
    """A :class:`GeometricController` as :func:`geometric_step` takes it (read-only).

    ``attitude`` the Euler-angle loop's bundle (vehicle, limits, attitude period,
    PD channels); the load and cable law runs every ``outer_every`` calls with
    period ``outer_period`` (s), with the flatness feed-forward if ``feedforward``;
    ``so3_law`` chooses the SO(3) attitude law (else the Euler loop), with desired
    rates from the heading if ``heading_rates``; ``law`` = [kx (3, N/m), kv (3,
    N s/m), kq (N), kw (N s), ki (3, N/(m s)), integral_limit (N)]; ``load`` = [M (kg),
    m (kg), l (m), g (m/s^2)];
    ``so3`` = [kR (3, N m/rad), kW (3, N m s/rad), Ix, Iy, Iz (kg m^2)]; ``gains``
    (8, 3) the table :meth:`GeometricController.gains` reports.
    """

    attitude: AttitudePacked
    outer_every: int
    outer_period: float
    feedforward: bool
    so3_law: bool
    heading_rates: bool
    law: NDArray[np.float64]
    load: NDArray[np.float64]
    so3: NDArray[np.float64]
    gains: NDArray[np.float64]


class GeometricMemory(NamedTuple):
    """What :func:`geometric_step` keeps between calls.

    ``attitude`` the Euler-angle loop's memory (its ``force`` and ``held`` are the law's
    limited thrust vector, N, and [U1, phi_d, theta_d]); ``counts`` = [calls, entries
    of ``qff``, entries of ``psi``]; ``integral`` (3) the clamped integral of the load
    position error (m s); ``qff`` (3, 3) the reference cable directions of
    the last three outer periods (row 0 the newest); ``psi`` (3) the last three yaw
    references (rad); ``work`` the 3-vector scratch (``_XL`` ... offsets); ``R``,
    ``Rd``, ``Rd1``, ``Rd2`` (3, 3) scratch rotations; the recorded ``outputs`` (8)
    and ``gains`` (8, 3).
    """

    attitude: AttitudeMemory
    counts: NDArray[np.int64]
    integral: NDArray[np.float64]
    qff: NDArray[np.float64]
    psi: NDArray[np.float64]
    work: NDArray[np.float64]
    R: NDArray[np.float64]
    Rd: NDArray[np.float64]
    Rd1: NDArray[np.float64]
    Rd2: NDArray[np.float64]
    outputs: NDArray[np.float64]
    gains: NDArray[np.float64]


@kernel
def geometric_step(p, mem, y, ref, u):  # type: ignore[no-untyped-def]
    """One call of the geometric controller; writes ``u`` (4) = [U1, U2, U3, U4], N.

    ``y`` (16) is the measurement, ``ref`` (12) the reference sample in
    :data:`~slungload.sim.trajectories.REFERENCE_SIZE` order. The load and cable law
    runs on every ``outer_every``-th call, starting with the first, and its thrust
    vector is held in between; the attitude law runs every call.
    """
    if mem.counts[0] % p.outer_every == 0:
        geometric_outer(
            p.law, p.load, p.outer_period, p.feedforward, p.attitude.vehicle, p.attitude.limits,
            y, ref, mem.work, mem.qff, mem.counts, mem.integral, mem.attitude.acc,
            mem.attitude.force, mem.attitude.held,
        )  # fmt: skip
    mem.counts[0] += 1
    if p.so3_law:
        so3_command(
            p.so3, p.heading_rates, p.attitude.inner_period, p.attitude.vehicle, p.attitude.limits,
            y, ref, mem.attitude.force, mem.work, mem.psi, mem.counts, mem.R, mem.Rd, mem.Rd1,
            mem.Rd2, u, mem.outputs,
        )  # fmt: skip
    else:
        attitude_command(
            p.attitude.channels, mem.attitude.channels, mem.attitude.r, mem.attitude.m,
            mem.attitude.rd, mem.attitude.md, p.attitude.inner_period, p.attitude.vehicle,
            p.attitude.limits, y, ref, mem.attitude.held, u, mem.outputs,
        )  # fmt: skip


@njit(cache=True)
def geometric_reset(p, mem):  # type: ignore[no-untyped-def]
    """``mem`` as fresh: every array zero, ``outputs`` NaN, ``gains`` the packed table."""
    am = mem.attitude
    reset_memory(p.attitude.channels, am.channels)
    for i in range(3):
        am.force[i] = am.held[i] = am.r[i] = am.m[i] = am.rd[i] = am.md[i] = am.acc[i] = 0.0
        mem.counts[i] = 0
        mem.integral[i] = 0.0
        mem.psi[i] = 0.0
        for j in range(3):
            mem.qff[i, j] = mem.R[i, j] = mem.Rd[i, j] = mem.Rd1[i, j] = mem.Rd2[i, j] = 0.0
    for i in range(mem.work.shape[0]):
        mem.work[i] = 0.0
    for i in range(mem.outputs.shape[0]):
        mem.outputs[i] = np.nan
        for j in range(3):
            mem.gains[i, j] = p.gains[i, j]


@dataclass
class GeometricController:
    """Sreenath-Lee-Kumar load control with an Euler-angle or SO(3) attitude law.

    Parameters
    ----------
    params : Params
        Nominal plant (data).
    limits : Limits, optional
        Thrust, tilt and moment limits (default 2 (M + m) g, 35 deg, 2 N m).
    law_gains : GeometricGains or dict
        Load and cable gains; a ``kq``, ``kw`` left None (the default) follows the nominal
        UAV mass and cable length (:func:`cable_gains`); the attribute then holds the
        gains in use, ``kq`` and ``kw`` set.
    attitude : AttitudeGains
        The attitude loop's PD gains (the paper scenario's by default).
    outer_period, inner_period : float
        Periods of the load/cable law and of the attitude loop, s.
    feedforward : bool
        Use the flatness feed-forward ``qd_c``, ``qdd_c`` (False: zero, as udaan 1.3).
    attitude_law : {"auto", "euler", "so3"}
        The attitude law: ``"euler"`` the cascade's Euler-angle PD loop, ``"so3"`` Lee
        et al.'s law on SO(3), ``"auto"`` (default) ``"so3"`` on the rigid-body plant
        and ``"euler"`` on the paper's (per ``plant_attitude``).
    plant_attitude : {"paper", "rigid-body"}
        The plant's attitude model (the scenario's ``[plant] attitude``), read by
        ``attitude_law = "auto"``.
    so3_gains : SO3Gains or dict, optional
        Gains of the SO(3) law (default, when that law is used:
        :meth:`SO3Gains.from_attitude` of ``attitude`` and the nominal inertias, the
        same linearised response as the PD loop).
    desired_rates : {"heading", "zero"}
        ``Wd``, ``Wd_dot`` of the SO(3) law: ``"heading"`` (default) backward
        differences of ``Rd`` across calls at the held thrust direction (the turn of
        the heading reference); ``"zero"``: both zero, as udaan 1.3.

    Notes
    -----
    The reference is the UAV's: the load's desired position is the UAV reference
    shifted down by the cable length, with the same velocity and acceleration, so a
    hovering UAV with its load hanging still has zero error.

    SO(3) law (``docs/controllers/geometric.md``): the thrust vector ``f`` of the
    last outer period, limited as the cascade limits it, gives ``b3d = f / |f|``;
    ``Rd = desired_rotation(b3d, psi_d)`` with this period's yaw reference; the
    measured Euler rates are turned into body rates (:func:`body_rates`); the
    thrust is ``U1 = f . R e3`` (cut to ``[0, thrust_max]``) and the moments are
    those of :func:`so3_angular_acceleration` through the cascade's
    ``attitude_moments`` (gyroscopic term, ``moment_max``). ``b3d`` is held over
    the outer period, so ``Rd`` turns within it by the heading alone: differencing
    ``Rd`` at the held ``b3d`` gives that turn; the rate of ``b3d`` itself is left
    out (0, as the Euler loop's roll and pitch rate references are), since ``b3d`` is
    a staircase at the outer rate holding the measured feedback, whose differences
    would be impulses.
    """

    params: Params = field(default_factory=Params)
    limits: Limits | None = None
    law_gains: GeometricGains | dict[str, Any] = field(default_factory=GeometricGains)
    attitude: AttitudeGains = field(default_factory=AttitudeGains)
    outer_period: float = 0.01
    inner_period: float = 0.001
    feedforward: bool = True
    attitude_law: str = "auto"
    plant_attitude: str = "paper"
    so3_gains: SO3Gains | dict[str, Any] | None = None
    desired_rates: str = "heading"

    def __post_init__(self) -> None:
        for name, allowed in (
            ("attitude_law", ATTITUDE_LAWS),
            ("plant_attitude", PLANT_ATTITUDES),
            ("desired_rates", DESIRED_RATES),
        ):
            if getattr(self, name) not in allowed:
                raise ConfigError(
                    f"geometric: {name} must be one of {', '.join(allowed)}, "
                    f"got {getattr(self, name)!r}"
                )
        if isinstance(self.law_gains, dict):
            items = self.law_gains.items()
            try:
                values: dict[str, Any] = {
                    k: tuple(v) if isinstance(v, list) else v for k, v in items
                }
                self.law_gains = GeometricGains(**values)
            except TypeError as exc:
                names = ", ".join(GeometricGains.__dataclass_fields__)
                raise ConfigError(f"geometric gains: {exc}; allowed: {names}") from None
        ratio = self.outer_period / self.inner_period
        if not (self.inner_period > 0 and ratio >= 1 and abs(ratio - round(ratio)) < 1e-9):
            raise ConfigError("geometric: outer_period must be a whole multiple of inner_period")
        self._every = round(ratio)
        self.limits = self.limits or limits_for(self.params)
        self.loop = AttitudeLoop(self.params, self.limits, self.inner_period, self.attitude)
        rigid = self.plant_attitude == "rigid-body"
        use_so3 = self.attitude_law == "so3" or (self.attitude_law == "auto" and rigid)
        self.law = "so3" if use_so3 else "euler"  # the attitude law in use
        if isinstance(self.so3_gains, dict):
            try:
                given = self.so3_gains.items()
                self.so3_gains = SO3Gains(
                    **{k: tuple(v) if isinstance(v, list) else v for k, v in given}
                )
            except TypeError as exc:
                raise ConfigError(f"geometric so3_gains: {exc}; allowed: kR, kW") from None
        elif self.so3_gains is None and self.law == "so3":
            self.so3_gains = SO3Gains.from_attitude(self.attitude, self.params)
        inertia = np.array([self.params.Ix, self.params.Iy, self.params.Iz])
        gains = self.so3_gains
        kr = np.array(gains.kR if gains is not None else np.zeros(3), dtype=float)
        kw = np.array(gains.kW if gains is not None else np.zeros(3), dtype=float)
        if self.law == "euler":
            table = self.loop.gains_table()
        else:  # the PD gains of the same linearised response
            table = np.full((len(CHANNELS), 3), np.nan)
            table[3:6, 0] = kr / inertia
            table[3:6, 1] = 0.0
            table[3:6, 2] = kw / inertia
        assert isinstance(self.law_gains, GeometricGains)
        self.law_gains = self.law_gains.at(self.params)  # kq, kw of the nominal cable
        self._params = GeometricPacked(
            attitude=self.loop.packed,
            outer_every=self._every,
            outer_period=float(self.outer_period),
            feedforward=bool(self.feedforward),
            so3_law=self.law == "so3",
            heading_rates=self.desired_rates == "heading",
            law=_law_array(self.law_gains),
            load=_load_array(self.params),
            so3=np.concatenate([kr, kw, inertia]),
            gains=table,
        )
        self._memory = GeometricMemory(
            attitude=self.loop.memory,
            counts=np.zeros(3, dtype=np.int64),
            integral=np.zeros(3),
            qff=np.zeros((3, 3)),
            psi=np.zeros(3),
            work=np.zeros(WORK_SIZE),
            R=np.zeros((3, 3)),
            Rd=np.zeros((3, 3)),
            Rd1=np.zeros((3, 3)),
            Rd2=np.zeros((3, 3)),
            outputs=np.full(len(CHANNELS), np.nan),
            gains=table.copy(),
        )
        self._ref = np.zeros(12)
        self._u = np.zeros(4)

    @classmethod
    def from_scenario(cls, scenario: Any, **options: Any) -> GeometricController:
        """Nominal plant, limits, periods, attitude gains and ``[geometric]`` from ``scenario``.

        ``options`` as the class override them (a ``law_gains`` dict only the gains it names).
        """
        data = scenario_data(scenario)
        kwargs: dict[str, Any] = {
            k: data[k] for k in ("params", "limits", "outer_period", "inner_period")
        }
        kwargs["attitude"] = data["attitude"]
        table = getattr(scenario, "geometric", None)
        if table is not None:
            names = ("kx", "kv", "kq", "kw", "cable_frequency", "cable_damping", "ki",
                     "integral_limit")  # fmt: skip
            kwargs["law_gains"] = {k: getattr(table, k) for k in names}
            kwargs["feedforward"] = table.feedforward
            kwargs["attitude_law"] = table.attitude_law
            kwargs["desired_rates"] = table.desired_rates
        # "auto" flies the SO(3) law on the rigid-body plant
        kwargs["plant_attitude"] = scenario.plant.attitude
        if isinstance(options.get("law_gains"), dict) and "law_gains" in kwargs:
            options = {**options, "law_gains": {**kwargs["law_gains"], **options["law_gains"]}}
        return cls(**{**kwargs, **options})

    @property
    def outputs(self) -> NDArray[np.float64]:
        """The attitude law's angular accelerations in ``[3:6]`` (rad/s^2), NaN elsewhere, (8,)."""
        return self._memory.outputs

    @property
    def cable_ref(self) -> NDArray[np.float64]:
        """The desired cable direction ``q_c`` of the last outer period, shape (3,)."""
        return self._memory.work[_QC : _QC + 3]

    def compiled(self) -> CompiledController:
        """:func:`geometric_step`, :func:`geometric_reset` and the bundles (shared)."""
        return CompiledController(geometric_step, geometric_reset, self._params, self._memory)

    def reset(self) -> None:
        """Clear the attitude loop, the feed-forward and the yaw-reference history."""
        geometric_reset(self._params, self._memory)

    def feedforward_derivatives(self, acc_d: NDArray) -> tuple[NDArray, NDArray]:
        """Backward-difference ``qd_c`` (1/s) and ``qdd_c`` (1/s^2) of the reference cable.

        Call once per outer period with the desired load acceleration (m/s^2)
        (:func:`feedforward_kernel`, on this controller's memory).
        """
        mem, w = self._memory, self._memory.work
        feedforward_kernel(
            mem.qff, mem.counts, float(acc_d[0]), float(acc_d[1]), float(acc_d[2]),
            self.params.g, float(self.outer_period), bool(self.feedforward), w,
        )  # fmt: skip
        return w[_QC_DOT : _QC_DOT + 3].copy(), w[_QC_DDOT : _QC_DDOT + 3].copy()

    def _pack(self, reference: tuple) -> NDArray[np.float64]:
        pack_reference(reference, self._ref)
        return self._ref

    def _outer(self, y: NDArray[np.float64], ref: tuple) -> None:
        """One period of the load and cable law (:func:`geometric_outer`)."""
        p, mem = self._params, self._memory
        geometric_outer(
            p.law, p.load, p.outer_period, p.feedforward, p.attitude.vehicle, p.attitude.limits,
            np.ascontiguousarray(y, dtype=np.float64), self._pack(ref), mem.work, mem.qff,
            mem.counts, mem.integral, mem.attitude.acc, mem.attitude.force, mem.attitude.held,
        )  # fmt: skip

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
        """Return ``[U1, U2, U3, U4]`` (N) for this inner period (:func:`geometric_step`)."""
        y = np.ascontiguousarray(measurement, dtype=np.float64)
        geometric_step(self._params, self._memory, y, self._pack(reference), self._u)
        return self._u.copy()

    def desired_rates_of(
        self, b3d: NDArray[np.float64], psi_d: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``Wd`` (rad/s) and ``Wd_dot`` (rad/s^2) of the SO(3) law, body frame of ``Rd``.

        Call once per inner period with the held thrust direction ``b3d`` and this
        period's yaw reference ``psi_d`` (rad). ``Rd`` of the last three yaw
        references at this ``b3d``: ``Wd = e_R(Rd_k, Rd_k-1) / h`` (``Rd_k-1^T Rd_k =
        exp(h hat(Wd))`` to second order) and ``Wd_dot`` the backward difference of
        two such rates; zero until there is history, and with ``desired_rates = "zero"``
        (:func:`desired_rates_kernel`, on this controller's memory).
        """
        p, mem, w = self._params, self._memory, self._memory.work
        desired_rates_kernel(
            float(b3d[0]), float(b3d[1]), float(b3d[2]), float(psi_d), p.heading_rates,
            p.attitude.inner_period, mem.psi, mem.counts, mem.Rd, mem.Rd1, mem.Rd2, w,
        )  # fmt: skip
        return w[_WD : _WD + 3].copy(), w[_WDD : _WDD + 3].copy()

    def gains(self) -> NDArray[np.float64]:
        """The attitude channels' gains, shape (8, 3), NaN elsewhere.

        Euler loop: its PD gains. SO(3) law: ``(kR / J, 0, kW / J)`` per body axis in
        the rows of ``phi``, ``theta``, ``psi`` (1/s^2, 1/s: the PD gains of the same
        linearised response).
        """
        return self._memory.gains.copy()


register_kernel(GeometricPacked, geometric_step, geometric_reset)
