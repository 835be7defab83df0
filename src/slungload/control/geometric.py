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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from slungload.control.baselines import AttitudeGains, AttitudeLoop, limits_for, scenario_data
from slungload.control.cascade import CHANNELS, Limits
from slungload.conventions import IALPHA, IALPHAD, IBETA, IBETAD, IPSI
from slungload.errors import ConfigError
from slungload.model.params import Params

__all__ = ["GeometricController", "GeometricGains", "load_state", "thrust_vector"]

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


@dataclass
class GeometricController:
    """Sreenath-Lee-Kumar load control with the cascade's attitude loop.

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

    Notes
    -----
    The reference is the UAV's: the load's desired position is the UAV reference
    shifted down by the cable length, with the same velocity and acceleration, so a
    hovering UAV with its load hanging still has zero error.
    """

    params: Params = field(default_factory=Params)
    limits: Limits | None = None
    law_gains: GeometricGains | dict[str, Any] = field(default_factory=GeometricGains)
    attitude: AttitudeGains = field(default_factory=AttitudeGains)
    outer_period: float = 0.01
    inner_period: float = 0.001
    feedforward: bool = True

    def __post_init__(self) -> None:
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
        if isinstance(options.get("law_gains"), dict) and "law_gains" in kwargs:
            options = {**options, "law_gains": {**kwargs["law_gains"], **options["law_gains"]}}
        return cls(**{**kwargs, **options})

    def reset(self) -> None:
        """Clear the attitude loop and the feed-forward history."""
        self.loop.reset()
        self._n_ff = 0
        self._k = 0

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
        return self.loop.command(measurement, reference, self.outputs)

    def gains(self) -> NDArray[np.float64]:
        """The attitude channels' PD gains, shape (8, 3), NaN elsewhere."""
        return self.loop.gains_table()
