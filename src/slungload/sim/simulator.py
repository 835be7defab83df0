"""The closed-loop simulation: plant, controller, reference, disturbances, checks.

The plant is integrated at ``dt`` with RK4 (or solve_ivp step by step) and the
controller runs every ``control_period`` (a whole multiple of ``dt``), its
command held in between (zero-order hold). Everything is recorded at every
control period.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from slungload.control.cascade import CHANNELS
from slungload.control.interface import Controller
from slungload.model.dynamics import (
    IBETA,
    INPUT_NAMES,
    N_STATES,
    STATE_NAMES,
    thrust_world,
    translational_accelerations,
)
from slungload.model.params import Params
from slungload.sim.integrators import INTEGRATORS, rk4_step
from slungload.sim.trajectories import ReferencePoint, Trajectory

ZERO3 = (0.0, 0.0, 0.0)


class ExitStatus(enum.Enum):
    """Why a run ended."""

    COMPLETED = "completed"
    DIVERGED = "diverged"
    SINGULAR_SWING = "singular_swing"
    SLACK_CABLE = "slack_cable"
    CONTROLLER_ERROR = "controller_error"


class Disturbance(Protocol):
    """External world-frame forces on UAV and load."""

    def forces(
        self, t: float, x: NDArray[np.float64]
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Return ``(force_uav, force_load)`` at time ``t`` (s), N."""
        ...


@dataclass(frozen=True)
class ConstantWind:
    """Constant force on the UAV and on the load (a steady wind), inertial frame, N."""

    force_uav: tuple[float, float, float] = ZERO3
    force_load: tuple[float, float, float] = ZERO3

    def forces(self, t: float, x: NDArray[np.float64]) -> tuple:
        """Return ``(force_uav, force_load)``, N."""
        return self.force_uav, self.force_load


@dataclass(frozen=True)
class ForceSequence:
    """Constant wind plus a precomputed sequence of gust forces, one row per control period.

    Attributes
    ----------
    constant : tuple of 6 float
        Steady force on the UAV (3) and on the load (3), N.
    gusts : ndarray, shape (N, 6)
        Gust force on UAV and load at control period ``k`` (row ``k``), N.
    period : float
        Control period, s: time ``t`` uses row ``round(t / period)``.
    """

    constant: tuple[float, ...]
    gusts: NDArray[np.float64]
    period: float

    def forces(self, t: float, x: NDArray[np.float64]) -> tuple:
        """Return ``(force_uav, force_load)`` at time ``t`` (s), N."""
        g = self.gusts[min(round(t / self.period), self.gusts.shape[0] - 1)]
        c = self.constant
        return (
            (c[0] + g[0], c[1] + g[1], c[2] + g[2]),
            (c[3] + g[3], c[4] + g[4], c[5] + g[5]),
        )


@dataclass(frozen=True)
class SafetyLimits:
    """When a run is stopped rather than integrated into nonsense.

    Attributes
    ----------
    beta_max : float
        Largest |beta|, rad; the swing parametrisation is singular at 90 deg.
    position_error_max : float
        Largest distance of the UAV from its reference, m.
    attitude_max : float
        Largest |roll| or |pitch|, rad (the Euler form is singular at 90 deg pitch).
    stop_on_slack : bool
        Stop when the cable tension drops to zero or below; otherwise only flag it.
    rate_max : float
        Largest |angular rate| of the attitude and swing angles, rad/s.
    """

    beta_max: float = math.radians(85.0)
    position_error_max: float = 100.0
    attitude_max: float = math.radians(85.0)
    stop_on_slack: bool = False
    rate_max: float = 100.0


SIGNAL_NAMES: tuple[str, ...] = (
    *STATE_NAMES,
    "x_ref", "y_ref", "z_ref", "xd_ref", "yd_ref", "zd_ref", "psi_ref",
    "U1", "U2", "U3", "U4",
    *(f"out_{c}" for c in CHANNELS),
    *(f"{k}_{c}" for c in CHANNELS for k in ("kp", "ki", "kd")),
    "tension",
    "x_load", "y_load", "z_load",
)  # fmt: skip
"""Column labels of the recorded time series, in order."""


class LabelledColumns:
    """Column access by label for time-first records with ``data`` and ``labels``."""

    data: NDArray[np.float64]
    labels: tuple[str, ...]

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        """Column ``name`` of :attr:`data`."""
        try:
            return self.data[:, self.labels.index(name)]
        except ValueError:
            raise KeyError(f"no signal {name!r}; available: {', '.join(self.labels)}") from None

    def columns(self, names: tuple[str, ...] | list[str]) -> NDArray[np.float64]:
        """Columns ``names`` of :attr:`data`, shape (N, len(names))."""
        return self.data[:, [self.labels.index(n) for n in names]]


@dataclass(frozen=True)
class RunRecord(LabelledColumns):
    """Time-first arrays of one run.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    data : ndarray, shape (N, len(SIGNAL_NAMES))
        Recorded signals, SI units (see :data:`SIGNAL_NAMES`).
    status : ExitStatus
        Why the run ended.
    reason : str
        Human-readable reason (empty when completed).
    slack_intervals : list of (float, float)
        Time intervals (s) where the cable tension was <= 0.
    """

    t: NDArray[np.float64]
    data: NDArray[np.float64]
    status: ExitStatus
    reason: str = ""
    slack_intervals: list[tuple[float, float]] = field(default_factory=list)
    labels: tuple[str, ...] = SIGNAL_NAMES


def _rhs_factory(
    p: Params, u: NDArray, f_uav: tuple, f_load: tuple
) -> Callable[[float, NDArray], NDArray]:
    """The plant's derivative with input and disturbances frozen (zero-order hold)."""
    U1, U2, U3, U4 = float(u[0]), float(u[1]), float(u[2]), float(u[3])
    L, Ix, Iy, Iz = p.L, p.Ix, p.Iy, p.Iz
    dx = np.empty(N_STATES)

    def rhs(t: float, s: NDArray) -> NDArray:
        Tx, Ty, Tz = thrust_world(U1, s[3], s[4], s[5])
        F = (Tx + f_uav[0], Ty + f_uav[1], Tz + f_uav[2])
        xdd, ydd, zdd, add, bdd, _ = translational_accelerations(
            s[6], s[7], s[14], s[15], F, f_load, p
        )
        pd, qd, rd = s[11], s[12], s[13]
        dx[:8] = s[8:]
        dx[8] = xdd
        dx[9] = ydd
        dx[10] = zdd
        dx[11] = (L * U2 + qd * rd * (Iy - Iz)) / Ix
        dx[12] = (L * U3 + pd * rd * (Iz - Ix)) / Iy
        dx[13] = (L * U4 + pd * qd * (Ix - Iy)) / Iz
        dx[14] = add
        dx[15] = bdd
        return dx.copy()

    return rhs


def run_closed_loop(
    params: Params,
    controller: Controller,
    trajectory: Trajectory,
    x0: ArrayLike,
    duration: float,
    dt: float = 1e-3,
    control_period: float = 1e-3,
    disturbance: Disturbance | None = None,
    safety: SafetyLimits | None = None,
    integrator: str = "rk4",
    measure: Callable[[float, NDArray], NDArray] | None = None,
    motor_time_constant: float = 0.0,
) -> RunRecord:
    """Simulate plant and controller from ``x0`` for ``duration`` seconds.

    Parameters
    ----------
    params : Params
        Plant parameters (the true plant; the controller has its own nominal ones).
    controller : Controller
        Called every ``control_period`` with the measurement and the reference.
    trajectory : Trajectory
        Reference.
    x0 : array_like, shape (16,)
        Initial state, plant state order, SI units.
    duration : float
        Simulated time, s.
    dt : float
        Plant integration step, s.
    control_period : float
        Controller period, s; a whole multiple of ``dt``.
    disturbance : Disturbance, optional
        External forces; none by default.
    safety : SafetyLimits, optional
        When to stop a run; defaults of :class:`SafetyLimits`.
    integrator : {"rk4", "solve_ivp"}
        Plant integrator over each step (solve_ivp: DOP853, rtol 1e-10).
    measure : callable, optional
        ``measure(t, x) -> y``: sensor model; exact state by default.
    motor_time_constant : float
        First-order lag of the applied input behind the command, s (0: none). The
        applied input starts at hover, ``[(M + m) g, 0, 0, 0]``, and follows the
        command exactly over each plant step, held constant within it.

    Returns
    -------
    RunRecord
        Recorded signals at every control period, status and reason.
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"unknown integrator {integrator!r}; allowed: {', '.join(INTEGRATORS)}")
    ratio = control_period / dt
    if not (dt > 0 and ratio >= 1 and abs(ratio - round(ratio)) < 1e-9):
        raise ValueError(
            f"control_period ({control_period!r} s) must be a whole multiple of dt ({dt!r} s)"
        )
    steps_per_control = round(ratio)
    n_control = round(duration / control_period)
    safety = safety or SafetyLimits()
    x = np.asarray(x0, dtype=float).copy()
    if x.shape != (N_STATES,):
        raise ValueError(f"x0 must have {N_STATES} components, got shape {x.shape}")
    controller.reset()
    n_sig = len(SIGNAL_NAMES)
    data = np.full((n_control + 1, n_sig), np.nan)
    times = np.arange(n_control + 1) * control_period
    status, reason = ExitStatus.COMPLETED, ""
    slack: list[tuple[float, float]] = []
    slack_start: float | None = None
    n_rec = 0
    p = params
    lag = motor_time_constant > 0.0
    decay = math.exp(-dt / motor_time_constant) if lag else 0.0
    u_act = np.array([p.hover_thrust, 0.0, 0.0, 0.0])
    outputs = getattr(controller, "outputs", None)
    gains = getattr(controller, "gains", None)
    for k in range(n_control + 1):
        t = times[k]
        ref = trajectory.reference(t)
        y = measure(t, x) if measure is not None else x.copy()
        u, failure = _command(controller, t, y, ref)
        if failure:
            status, reason = ExitStatus.CONTROLLER_ERROR, failure
            break
        f_uav, f_load = disturbance.forces(t, x) if disturbance is not None else (ZERO3, ZERO3)
        applied = u_act if lag else u
        Fw = thrust_world(float(applied[0]), x[3], x[4], x[5])
        F = (Fw[0] + f_uav[0], Fw[1] + f_uav[1], Fw[2] + f_uav[2])
        tension = translational_accelerations(x[6], x[7], x[14], x[15], F, f_load, p)[5]
        row = data[k]
        row[:16] = x
        row[16:19] = ref[0]
        row[19:22] = ref[1]
        row[22] = ref[3]
        row[23:27] = u
        if outputs is not None:
            row[27:35] = outputs
        if gains is not None:
            row[35:59] = gains().ravel()
        row[59] = tension
        sa, ca, sb, cb = math.sin(x[6]), math.cos(x[6]), math.sin(x[7]), math.cos(x[7])
        row[60:63] = (x[0] + p.l * sb, x[1] - p.l * sa * cb, x[2] - p.l * ca * cb)
        n_rec = k + 1
        if tension <= 0.0:
            if slack_start is None:
                slack_start = t
            if safety.stop_on_slack:
                status = ExitStatus.SLACK_CABLE
                reason = f"cable went slack (tension {tension:.3g} N) at t = {t:.3f} s"
                break
        elif slack_start is not None:
            slack.append((slack_start, t))
            slack_start = None
        if k == n_control:
            break
        rhs = _rhs_factory(p, u, f_uav, f_load)
        for j in range(steps_per_control):
            tj = t + j * dt
            if lag:
                u_act = u + (u_act - u) * decay
                rhs = _rhs_factory(p, u_act, f_uav, f_load)
            if integrator == "rk4":
                # a diverging state may overflow; the check after the step reports it
                with np.errstate(over="ignore", invalid="ignore"):
                    x = rk4_step(rhs, tj, x, dt)
            else:
                sol = solve_ivp(rhs, (tj, tj + dt), x, method="DOP853", rtol=1e-10, atol=1e-12)
                x = sol.y[:, -1].copy()
        bad = _check_state(t + control_period, x, trajectory, safety)
        if bad is not None:
            status, reason = bad
            # record the offending state so the failure can be inspected
            data[k + 1, :16] = x
            n_rec = k + 2
            break
    if slack_start is not None:
        slack.append((slack_start, float(times[n_rec - 1])))
    return RunRecord(times[:n_rec].copy(), data[:n_rec].copy(), status, reason, slack)


def _command(
    controller: Controller, t: float, y: NDArray, ref: ReferencePoint
) -> tuple[NDArray, str]:
    """The controller's command at ``t`` and ``""``, or ``(zeros, why it is unusable)``."""
    name = type(controller).__name__
    try:
        raw = controller.update(t, y, ref)
        u = np.asarray(raw, dtype=float).reshape(-1)
    except Exception as exc:  # a user's controller may raise anything; the run reports it
        return np.zeros(4), f"{name}.update raised {type(exc).__name__}: {exc} at t = {t:.3f} s"
    if u.shape != (4,):
        return np.zeros(4), (
            f"{name}.update returned {u.size} value(s) at t = {t:.3f} s; "
            "it must return 4: [U1, U2, U3, U4]"
        )
    if not np.all(np.isfinite(u)):
        bad = ", ".join(f"{INPUT_NAMES[i]} = {u[i]}" for i in np.flatnonzero(~np.isfinite(u)))
        return np.zeros(4), f"{name}.update returned a non-finite command at t = {t:.3f} s: {bad}"
    return u, ""


def _check_state(
    t: float, x: NDArray, trajectory: Trajectory, safety: SafetyLimits
) -> tuple[ExitStatus, str] | None:
    """Return ``(status, reason)`` if ``x`` left the model's domain, else None."""
    if not np.all(np.isfinite(x)):
        bad = ", ".join(f"{STATE_NAMES[i]} = {x[i]}" for i in np.flatnonzero(~np.isfinite(x)))
        return ExitStatus.DIVERGED, f"state not finite at t = {t:.3f} s: {bad}"
    if abs(x[IBETA]) > safety.beta_max:
        return ExitStatus.SINGULAR_SWING, (
            f"|beta| = {math.degrees(abs(x[IBETA])):.4g} deg exceeds simulation.beta_max = "
            f"{math.degrees(safety.beta_max):.4g} deg at t = {t:.3f} s "
            "(the swing parametrisation is singular at 90 deg)"
        )
    for i, name in ((3, "phi"), (4, "theta")):
        if abs(x[i]) > safety.attitude_max:
            return ExitStatus.DIVERGED, (
                f"|{name}| = {math.degrees(abs(x[i])):.4g} deg exceeds simulation.attitude_max = "
                f"{math.degrees(safety.attitude_max):.4g} deg at t = {t:.3f} s"
            )
    for i in range(11, 16):
        if abs(x[i]) > safety.rate_max:
            return ExitStatus.DIVERGED, (
                f"|{STATE_NAMES[i]}| = {abs(x[i]):.4g} rad/s exceeds simulation.rate_max = "
                f"{safety.rate_max:.4g} rad/s at t = {t:.3f} s"
            )
    ref = trajectory.reference(t)[0]
    err = math.dist(ref, (x[0], x[1], x[2]))
    if err > safety.position_error_max:
        return ExitStatus.DIVERGED, (
            f"UAV at ({x[0]:.4g}, {x[1]:.4g}, {x[2]:.4g}) m is {err:.4g} m from its reference "
            f"({ref[0]:.4g}, {ref[1]:.4g}, {ref[2]:.4g}) m at t = {t:.3f} s "
            f"(simulation.position_error_max = {safety.position_error_max:.4g} m)"
        )
    return None
