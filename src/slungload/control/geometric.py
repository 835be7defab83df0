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
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.control.baselines import AttitudeGains, AttitudeLoop, limits_for, scenario_data
from slungload.control.cascade import CHANNELS, Limits, attitude_moments
from slungload.conventions import IALPHA, IALPHAD, IBETA, IBETAD, IP, IPHI, IPSI, IQ, IR, ITHETA
from slungload.errors import ConfigError
from slungload.model.params import Params
from slungload.model.rigid_body import body_rates, hat, rotation_matrix, vee

__all__ = [
    "ATTITUDE_LAWS",
    "DESIRED_RATES",
    "GeometricController",
    "GeometricGains",
    "SO3Gains",
    "attitude_error",
    "desired_rotation",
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

_E3 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class GeometricGains:
    """Gains of the load-position and cable-direction loops.

    Attributes
    ----------
    kx : tuple of 3 float
        Load position gains, N/m.
    kv : tuple of 3 float
        Load velocity gains, N s/m.
    kq : float
        Cable direction gain, N (per unit of ``e_q``).
    kw : float
        Cable rate gain, N s.

    Notes
    -----
    Defaults for Table 1: ``kx = Mt (2.5, 2.5, 3)``, ``kv = Mt (3, 3, 3)`` (the paper
    scenario's PID per unit mass), and ``kq = M l wq^2``, ``kw = 2 zq M l wq`` with
    ``wq = 5 rad/s``, ``zq = 0.8``: linearised at hover the cable obeys
    ``M l betadd = -kq (beta - beta_c) - kw betad``.
    """

    kx: tuple[float, float, float] = (5.0, 5.0, 6.0)
    kv: tuple[float, float, float] = (6.0, 6.0, 6.0)
    kq: float = 13.5
    kw: float = 4.32

    def __post_init__(self) -> None:
        values = [*self.kx, *self.kv, self.kq, self.kw]
        if len(self.kx) != 3 or len(self.kv) != 3:
            raise ConfigError("geometric gains: kx and kv need 3 components (x, y, z)")
        if not all(isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in values):
            raise ConfigError(f"geometric gains must be finite and > 0, got {self}")


def load_state(
    measurement: NDArray[np.float64], cable_length: float
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Load position (m), load velocity (m/s), cable vector ``q`` and its rate (1/s).

    ``q = n(alpha, beta)`` of ``docs/conventions.md``, from the UAV to the load.
    """
    y = measurement
    a, b, ad, bd = y[IALPHA], y[IBETA], y[IALPHAD], y[IBETAD]
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    q = np.array([sb, -sa * cb, -ca * cb])
    qd = np.array([cb * bd, -ca * cb * ad + sa * sb * bd, sa * cb * ad + ca * sb * bd])
    return y[0:3] + cable_length * q, y[8:11] + cable_length * qd, q, qd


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
    """The law of the module docstring: thrust vector ``f`` (N) and ``q_c``.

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
    params : Params
        Nominal ``M`` (kg), ``m`` (kg), ``l`` (m), ``g`` (m/s^2).
    """
    mq, ml, l, g = params.M, params.m, params.l, params.g
    A = (
        -np.asarray(gains.kx) * e_x
        - np.asarray(gains.kv) * e_v
        + (mq + ml) * (acc_d + g * _E3)
        + mq * l * float(qd @ qd) * q
    )
    qc = -A / np.linalg.norm(A)
    f_n = float(A @ q) * q
    e_q = np.cross(q, np.cross(q, qc))
    e_qd = qd - np.cross(np.cross(qc, qc_dot), q)
    f_pd = -gains.kq * e_q - gains.kw * e_qd
    f_ff = mq * l * float(q @ np.cross(qc, qc_dot)) * np.cross(q, qd) + mq * l * np.cross(
        np.cross(qc, qc_ddot), q
    )
    return f_n - f_pd - f_ff, qc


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


@njit(cache=True)
def attitude_error(R: NDArray[np.float64], Rd: NDArray[np.float64]) -> NDArray[np.float64]:
    """``e_R = 1/2 vee(Rd^T R - R^T Rd)`` (shape (3,)): Lee et al. 2010, eq. (9).

    For ``R = Rd exp(theta hat(n))``, ``e_R = sin(theta) n`` (body frame of ``R``).
    """
    return 0.5 * vee(Rd.T @ R - R.T @ Rd)


@njit(cache=True)
def rate_error(
    R: NDArray[np.float64],
    W: NDArray[np.float64],
    Rd: NDArray[np.float64],
    Wd: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``e_W = W - R^T Rd Wd`` (rad/s, body frame): Lee et al. 2010, eq. (10)."""
    return W - R.T @ (Rd @ Wd)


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
    every other attitude loop of the package).
    """
    e_r = attitude_error(R, Rd)
    e_w = rate_error(R, W, Rd, Wd)
    rt_rd = R.T @ Rd
    return -(kR * e_r + kW * e_w) / inertia - (hat(W) @ (rt_rd @ Wd) - rt_rd @ Wd_dot)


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
    b1c = np.array([math.cos(psi_d), math.sin(psi_d), 0.0])
    b2 = hat(b3d) @ b1c
    b2 = b2 / math.sqrt(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2])
    Rd = np.empty((3, 3))
    Rd[:, 0] = hat(b2) @ b3d
    Rd[:, 1] = b2
    Rd[:, 2] = b3d
    return Rd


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
        Load and cable gains.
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
        self.outputs = np.full(len(CHANNELS), np.nan)
        self.cable_ref = np.zeros(3)
        self._qff = np.zeros((3, 3))
        self._n_ff = 0
        self._k = 0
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
        self._inertia = np.array([self.params.Ix, self.params.Iy, self.params.Iz])
        gains = self.so3_gains
        self._kr = np.array(gains.kR if gains is not None else np.zeros(3), dtype=float)
        self._kw = np.array(gains.kW if gains is not None else np.zeros(3), dtype=float)
        self._psi = np.zeros(3)  # yaw references of this call and the two before, rad
        self._n_psi = 0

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
            kwargs["law_gains"] = {k: getattr(table, k) for k in ("kx", "kv", "kq", "kw")}
            kwargs["feedforward"] = table.feedforward
            kwargs["attitude_law"] = table.attitude_law
            kwargs["desired_rates"] = table.desired_rates
        # "auto" flies the SO(3) law on the rigid-body plant
        kwargs["plant_attitude"] = scenario.plant.attitude
        if isinstance(options.get("law_gains"), dict) and "law_gains" in kwargs:
            options = {**options, "law_gains": {**kwargs["law_gains"], **options["law_gains"]}}
        return cls(**{**kwargs, **options})

    def reset(self) -> None:
        """Clear the attitude loop, the feed-forward and the yaw-reference history."""
        self.loop.reset()
        self._n_ff = 0
        self._k = 0
        self._n_psi = 0

    def feedforward_derivatives(self, acc_d: NDArray) -> tuple[NDArray, NDArray]:
        """Backward-difference ``qd_c`` (1/s) and ``qdd_c`` (1/s^2) of the reference cable.

        Call once per outer period with the desired load acceleration (m/s^2).
        """
        p = acc_d + self.params.g * _E3
        q_ff = -p / np.linalg.norm(p)
        self._qff[2], self._qff[1] = self._qff[1], self._qff[0]
        self._qff[0] = q_ff
        self._n_ff = min(self._n_ff + 1, 3)
        h = self.outer_period
        zero = np.zeros(3)
        if not self.feedforward or self._n_ff < 2:
            return zero, zero
        d1 = (self._qff[0] - self._qff[1]) / h
        if self._n_ff < 3:
            return d1, zero
        return d1, (self._qff[0] - 2.0 * self._qff[1] + self._qff[2]) / (h * h)

    def _outer(self, y: NDArray[np.float64], ref: tuple) -> None:
        l = self.params.l
        x_l, v_l, q, qd = load_state(y, l)
        pos_d = np.array(ref[0]) - l * _E3
        vel_d, acc_d = np.array(ref[1]), np.array(ref[2])
        qc_dot, qc_ddot = self.feedforward_derivatives(acc_d)
        assert isinstance(self.law_gains, GeometricGains)
        f, qc = thrust_vector(
            x_l - pos_d, v_l - vel_d, acc_d, q, qd, qc_dot, qc_ddot, self.law_gains, self.params
        )
        self.cable_ref[:] = qc
        self.loop.set_force(f, y[IPSI])

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
        """Return ``[U1, U2, U3, U4]`` (N) for this inner period."""
        if self._k % self._every == 0:
            self._outer(measurement, reference)
        self._k += 1
        if self.law == "so3":
            return self._so3_command(measurement, reference)
        return self.loop.command(measurement, reference, self.outputs)

    def desired_rates_of(
        self, b3d: NDArray[np.float64], psi_d: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``Wd`` (rad/s) and ``Wd_dot`` (rad/s^2) of the SO(3) law, body frame of ``Rd``.

        Call once per inner period with the held thrust direction ``b3d`` and this
        period's yaw reference ``psi_d`` (rad). ``Rd`` of the last three yaw
        references at this ``b3d``: ``Wd = e_R(Rd_k, Rd_k-1) / h`` (``Rd_k-1^T Rd_k =
        exp(h hat(Wd))`` to second order) and ``Wd_dot`` the backward difference of
        two such rates; zero until there is history, and with ``desired_rates = "zero"``.
        """
        self._psi[2], self._psi[1] = self._psi[1], self._psi[0]
        self._psi[0] = psi_d
        self._n_psi = min(self._n_psi + 1, 3)
        zero = np.zeros(3)
        if self.desired_rates == "zero" or self._n_psi < 2:
            return zero, zero
        h = self.inner_period
        rd0, rd1 = desired_rotation(b3d, self._psi[0]), desired_rotation(b3d, self._psi[1])
        wd = attitude_error(rd0, rd1) / h
        if self._n_psi < 3:
            return wd, zero
        wd_before = attitude_error(rd1, desired_rotation(b3d, self._psi[2])) / h
        return wd, (wd - wd_before) / h

    def _so3_command(self, y: NDArray[np.float64], reference: tuple) -> NDArray[np.float64]:
        """One period of the SO(3) law (class Notes): ``[U1, U2, U3, U4]`` (N)."""
        phi, theta, psi = y[IPHI], y[ITHETA], y[IPSI]
        R = rotation_matrix(phi, theta, psi)
        w = np.array(body_rates(phi, theta, y[IP], y[IQ], y[IR]))  # slots hold Euler rates
        force = self.loop.force
        b3d = force / np.linalg.norm(force)
        psi_d = reference[3]
        wd, wd_dot = self.desired_rates_of(b3d, psi_d)
        Rd = desired_rotation(b3d, psi_d)
        acc = so3_angular_acceleration(R, w, Rd, wd, wd_dot, self._kr, self._kw, self._inertia)
        self.outputs[3:6] = acc
        u = np.empty(4)
        assert self.limits is not None
        u[0] = min(max(float(force @ R[:, 2]), 0.0), self.limits.thrust_max)
        attitude_moments(
            self.loop.vehicle, self.loop.limit_values, acc[0], acc[1], acc[2], w[0], w[1],
            w[2], 0.0, u,
        )  # fmt: skip
        return u

    def gains(self) -> NDArray[np.float64]:
        """The attitude channels' gains, shape (8, 3), NaN elsewhere.

        Euler loop: its PD gains. SO(3) law: ``(kR / J, 0, kW / J)`` per body axis in
        the rows of ``phi``, ``theta``, ``psi`` (1/s^2, 1/s: the PD gains of the same
        linearised response).
        """
        if self.law == "euler":
            return self.loop.gains_table()
        g = np.full((len(CHANNELS), 3), np.nan)
        g[3:6, 0] = self._kr / self._inertia
        g[3:6, 1] = 0.0
        g[3:6, 2] = self._kw / self._inertia
        return g
