"""Linear MPC of translation and swing with thrust, tilt and swing constraints (OSQP).

The model is the hover linearisation of translation and swing with the world-frame
thrust vector as input (:func:`~slungload.control.baselines.translation_model`),
discretised with a zero-order hold over the MPC period ``Ts``. Each period the QP

    min  sum_{k<N} u_k' R u_k + sum_{1<=k<N} x_k' Q x_k + x_N' P x_N
    s.t. x_{k+1} = Ad x_k + Bd u_k,  x_0 = error state now,
         thrust:  0 <= Mt g + Fz_ff + u_z <= thrust_max,
         tilt:    |Fx|, |Fy| <= tan(tilt_max) / sqrt(2) * (Mt g + Fz)   (inscribed square),
         swing:   |alpha|, |beta| <= swing_max + s,  s >= 0   for k = 1..N,

with ``s`` slacks charged ``w_s (s + s^2)`` (an exact penalty: the bound holds whenever
it can, and the QP stays feasible when a disturbance has already pushed the swing out),

is solved by OSQP, warm-started from the last solution; ``P`` solves the discrete
algebraic Riccati equation, so with the constraints inactive the first move is the
discrete LQR's ``-K x_0`` for any horizon. The state is the error from the reference
(position, velocity) and from the steady cable cone of the reference acceleration;
the force is the deviation from ``Mt (a_ref + g e3)``. The first move's force goes to
the cascade's attitude loop, less the clamped integral force ``ki xi`` of the position
error (:mod:`slungload.control.integral`) and the estimate ``d`` of a constant
horizontal force (:func:`disturbance_observer`), both of which the QP's model counts as
part of the feed-forward (the force the model lacks: an unknown load mass, a steady
wind), so that a constant force leaves no steady offset. ``docs/controllers/mpc.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.control.baselines import (
    AttitudeGains,
    AttitudeLoop,
    cable_cone_kernel,
    limits_for,
    scenario_data,
    translation_model,
    zoh,
)
from slungload.control.cascade import CHANNELS, Limits
from slungload.control.geometric import load_state
from slungload.control.integral import check_integral, integral_forces
from slungload.conventions import IALPHA, IALPHAD, IBETA, IBETAD, IVX
from slungload.errors import ConfigError
from slungload.model.params import Params

__all__ = [
    "MPCController", "MPCWeights", "disturbance_gains", "disturbance_observer", "mpc_bounds",
    "mpc_error_state", "mpc_model", "mpc_qp_vectors",
]  # fmt: skip

_NX, _NU = 10, 3


@dataclass(frozen=True)
class MPCWeights:
    """Diagonal weights of the MPC cost (Bryson's rule).

    Attributes
    ----------
    position : float
        On x, y, z errors, 1/m^2.
    swing : float
        On alpha, beta (from the steady cone), 1/rad^2.
    velocity : float
        On velocity errors, 1/(m/s)^2.
    swing_rate : float
        On swing rates, 1/(rad/s)^2.
    force : float
        On the thrust-vector deviation, 1/N^2.
    swing_slack : float
        Price of violating the swing bound, per rad and per rad^2.
    """

    position: float = 1.0
    swing: float = 20.0
    velocity: float = 1.0
    swing_rate: float = 1.0
    force: float = 0.1
    swing_slack: float = 1e3

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not ok or not math.isfinite(value) or value < 0:
                raise ConfigError(
                    f"mpc weights: {name} must be a finite number >= 0, got {value!r}"
                )
        if self.force <= 0:
            raise ConfigError("mpc weights: force must be > 0")

    def matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``Q`` (10, 10) and ``R`` (3, 3)."""
        q = [self.position] * 3 + [self.swing] * 2 + [self.velocity] * 3 + [self.swing_rate] * 2
        return np.diag(q), self.force * np.eye(_NU)


def mpc_model(
    params: Params, period: float, weights: MPCWeights, lag: float = 0.0
) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray, NDArray]:
    """``Ad``, ``Bd``, ``Q``, ``R``, the DARE solution ``P`` and the LQR gain ``K``.

    With ``lag > 0`` (s) the applied force follows the command through a first-order
    lag, ``F' = (F_cmd - F) / lag`` (the attitude loop), and the state gains the
    applied force deviation (3 more components, N). ``K = (R + Bd' P Bd)^-1 Bd' P Ad``
    (N per state unit); ``P`` from ``scipy.linalg.solve_discrete_are``.
    """
    A, B = translation_model(params)
    Q, R = weights.matrices()
    if lag > 0.0:
        A = np.block([[A, B], [np.zeros((_NU, _NX)), -np.eye(_NU) / lag]])
        B = np.vstack([np.zeros((_NX, _NU)), np.eye(_NU) / lag])
        Q = scipy.linalg.block_diag(Q, np.zeros((_NU, _NU)))
    Ad, Bd = zoh(A, B, period)
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    return Ad, Bd, Q, R, P, K


def disturbance_gains(period: float, time_constant: float) -> tuple[float, float]:
    """``L1``, ``L2`` (1/s) of :func:`disturbance_observer`: both poles at ``exp(-Ts / tau)``.

    With ``a = exp(-Ts / tau)`` the observer's error ``(p - p_hat, d - d_hat)`` obeys
    ``[[1 - L1, Ts], [-L2 (1 - L1), 1 - L2 Ts]]`` per period, whose characteristic
    polynomial ``z^2 - (2 - L1 - L2 Ts) z + (1 - L1)`` is ``(z - a)^2`` for
    ``L1 = 1 - a^2``, ``L2 = (1 - a)^2 / Ts``.
    """
    a = math.exp(-period / time_constant)
    return 1.0 - a * a, (1.0 - a) ** 2 / period


def disturbance_observer(
    estimate: NDArray[np.float64],
    momentum_estimate: NDArray[np.float64],
    momentum: NDArray[np.float64],
    impulse: NDArray[np.float64],
    period: float,
    gains: tuple[float, float],
) -> None:
    """One period of the observer of a constant horizontal force ``d``, in place (x and y).

    The horizontal momentum of UAV and load, ``p = M v + m v_L``, obeys ``p' = F_h + d``
    exactly (the cable's tension is internal): over one period ``Ts`` it gains the
    impulse of the applied thrust's horizontal part and ``Ts d``. The observer of the
    augmented model ``(p, d)``, ``d`` constant, predicts and corrects::

        p_hat <- p_hat + impulse + Ts d_hat          (prediction)
        r      = p - p_hat                           (innovation, N s)
        p_hat <- p_hat + L1 r,   d_hat <- d_hat + L2 r

    so a constant force is reached with both error poles at ``exp(-Ts / tau)``
    (:func:`disturbance_gains`), and measurement noise reaches ``d_hat`` through two
    low-pass poles rather than a difference of measurements.

    Parameters
    ----------
    estimate : ndarray, shape (2,)
        ``d_hat``, N; updated.
    momentum_estimate : ndarray, shape (2,)
        ``p_hat``, N s; updated.
    momentum : ndarray, shape (2,)
        ``p`` measured now, N s.
    impulse : ndarray, shape (2,)
        Integral of the applied horizontal force over the last period, N s.
    period : float
        ``Ts``, s.
    gains : tuple of 2 float
        ``L1`` (1) and ``L2`` (1/s), :func:`disturbance_gains`.
    """
    l1, l2 = gains
    momentum_estimate += impulse + period * estimate
    innovation = momentum - momentum_estimate
    momentum_estimate += l1 * innovation
    estimate += l2 * innovation


@njit(cache=True, nogil=True, inline="always")
def mpc_error_state(y, ref, mt, g, force_est, x0):  # type: ignore[no-untyped-def]
    """Write the QP's initial state into ``x0`` and return the steady cone ``(alpha, beta)``.

    ``y`` (16) the measurement, ``ref`` (12) the reference sample
    (:data:`~slungload.sim.trajectories.REFERENCE_SIZE` order), ``mt`` the total mass
    (kg), ``g`` (m/s^2), ``force_est`` (3) the estimated applied force (N). ``x0`` (10,
    or 13 with the lag): position errors (m), swing from the cone of the reference
    acceleration (rad), velocity errors (m/s), swing rates (rad/s) and, with the lag,
    the applied force minus the feed-forward ``mt (a_ref + g e_z)`` (N).
    """
    alpha_ff, beta_ff = cable_cone_kernel(ref[6], ref[7], ref[8], g)
    x0[0], x0[1], x0[2] = y[0] - ref[0], y[1] - ref[1], y[2] - ref[2]
    x0[3], x0[4] = y[IALPHA] - alpha_ff, y[IBETA] - beta_ff
    x0[5], x0[6], x0[7] = y[8] - ref[3], y[9] - ref[4], y[10] - ref[5]
    x0[8], x0[9] = y[IALPHAD], y[IBETAD]
    if x0.size > _NX:
        x0[10] = force_est[0] - mt * ref[6]
        x0[11] = force_est[1] - mt * ref[7]
        x0[12] = force_est[2] - mt * (ref[8] + g)
    return alpha_ff, beta_ff


# With numba's reference counts: np.dot into a given array is numba's only product
# here, and numba compiles it only where the runtime is on. Called from Python, once
# per MPC period, so the counts cost nothing that matters.
@njit(cache=True, nogil=True)
def mpc_qp_vectors(y, ref, force_est, F, Sx, consts, constrained, x0, q, l, u, work_q, work_x):  # type: ignore[no-untyped-def]
    """:func:`mpc_error_state` into ``x0``, then :func:`mpc_bounds`: one call per MPC period.

    Returns the steady cone ``(alpha, beta)`` (rad); arguments as the two kernels'.
    """
    alpha_ff, beta_ff = mpc_error_state(y, ref, consts[0], consts[1], force_est, x0)
    mpc_bounds(F, Sx, x0, ref, alpha_ff, beta_ff, consts, constrained, q, l, u, work_q, work_x)
    return alpha_ff, beta_ff


@njit(cache=True, nogil=True, inline="always")
def mpc_bounds(F, Sx, x0, ref, alpha_ff, beta_ff, consts, constrained, q, l, u, work_q, work_x):  # type: ignore[no-untyped-def]
    """Write the QP's linear cost ``q`` and bounds ``l``, ``u`` for the error state ``x0``.

    ``F`` (N nu, nx) and ``Sx`` (N nx, nx) the condensed cost and free response;
    ``ref`` (12) the reference sample; ``alpha_ff, beta_ff`` its steady cone (rad);
    ``consts`` = [total mass (kg), g (m/s^2), input scale (kg), tilt square
    ``tan(tilt_max)/sqrt(2)``, thrust_max / scale (m/s^2), swing_max (rad)];
    ``work_q`` (N nu) and ``work_x`` (N nx) scratch. The rows of ``l``, ``u``: per
    step thrust and the four tilt rows, then the swing rows (upper, lower, slack >= 0).
    The products are numpy's ``dot`` (the BLAS the Python path used).
    """
    n_u = work_q.size
    np.dot(F, x0, work_q)
    for i in range(n_u):
        q[i] = 2.0 * work_q[i]
    if not constrained:
        return
    mt, g, scale, c = consts[0], consts[1], consts[2], consts[3]
    thrust_max, sw = consts[4], consts[5]
    n = n_u // _NU
    nx = x0.size
    # feed-forward force over the scale: the reference's acceleration (plus g), m/s^2
    fz0 = mt * (ref[8] + g) / scale
    fx0, fy0 = mt * ref[6] / scale, mt * ref[7] / scale
    for k in range(n):
        r = 5 * k
        l[r], u[r] = -fz0, thrust_max - fz0
        # +-u_x - c u_z <= c fz0 -+ fx0: the total horizontal force inside the square
        u[r + 1], u[r + 2] = c * fz0 - fx0, c * fz0 + fx0
        u[r + 3], u[r + 4] = c * fz0 - fy0, c * fz0 + fy0
    np.dot(Sx, x0, work_x)  # the free response; its swing angles are rows 3, 4 of each step
    s1 = 5 * n
    s2 = s1 + 2 * n
    s3 = s2 + 2 * n
    for k in range(n):
        fa, fb = work_x[k * nx + 3], work_x[k * nx + 4]
        u[s1 + 2 * k], u[s1 + 2 * k + 1] = sw - alpha_ff - fa, sw - beta_ff - fb
        l[s2 + 2 * k], l[s2 + 2 * k + 1] = -sw - alpha_ff - fa, -sw - beta_ff - fb
        l[s3 + 2 * k], l[s3 + 2 * k + 1] = 0.0, 0.0


@dataclass
class MPCController:
    """Constrained linear MPC of translation and swing, with the cascade's attitude loop.

    Parameters
    ----------
    params : Params
        Nominal plant (data).
    limits : Limits, optional
        Thrust and tilt limits of the QP and the attitude loop.
    weights : MPCWeights or dict
        Cost weights.
    horizon : int
        Prediction horizon ``N``, MPC periods.
    mpc_period : float
        ``Ts``, s; a whole multiple of ``inner_period``.
    swing_max : float
        Bound on ``|alpha|`` and ``|beta|``, rad (``inf``: none).
    constrained : bool
        False drops every inequality (the unconstrained MPC, for comparison).
    attitude : AttitudeGains
        Attitude loop PD gains.
    inner_period : float
        Attitude loop period, s.
    eps : float
        OSQP's absolute and relative tolerance.
    lag : float, optional
        Time constant of the attitude loop's response to a force command, s; default
        ``kd / kp`` of the roll channel (0.1 s for the paper's 400, 40). 0: none.
    ki : tuple of 3 float
        Gains of the integral ``xi`` of the UAV position error, N/(m s) (>= 0; 0
        switches an axis off); default ``(0, 0, 0.6 Mt)``: on z the paper scenario's PID
        per unit mass, off on x and y (``docs/controllers/mpc.md``). The commanded force
        is ``Mt (a_ref + g e3) + u_0 - ki xi``.
    integral_limit : float
        Clamp of each component of ``ki xi``, N (inf: none); default 5 N, above the
        2.9 N of a 0.3 kg load the controller does not know.
    disturbance_time_constant : float
        Time constant of the estimate ``d`` of a constant horizontal force on UAV and load
        (:func:`disturbance_observer`, both error poles at ``exp(-mpc_period / tau)``), s:
        0 (off) or at least ``mpc_period``; default 0.5 s. The commanded force's x, y
        parts are less ``d``, and the QP's model counts ``d`` as feed-forward: a constant
        wind leaves no steady x, y offset.

    Attributes
    ----------
    status_counts : dict
        How often each OSQP status occurred.
    """

    params: Params = field(default_factory=Params)
    limits: Limits | None = None
    weights: MPCWeights | dict[str, float] = field(default_factory=MPCWeights)
    horizon: int = 20
    mpc_period: float = 0.05
    swing_max: float = math.radians(10.0)
    constrained: bool = True
    attitude: AttitudeGains = field(default_factory=AttitudeGains)
    inner_period: float = 0.001
    eps: float = 1e-6
    lag: float | None = None
    ki: tuple[float, float, float] = (0.0, 0.0, 1.2)
    integral_limit: float = 5.0
    disturbance_time_constant: float = 0.5

    def __post_init__(self) -> None:
        import osqp  # optional dependency (extra "arena"); imported when an MPC is built

        if isinstance(self.weights, dict):
            try:
                self.weights = MPCWeights(**self.weights)
            except TypeError as exc:
                names = ", ".join(MPCWeights.__dataclass_fields__)
                raise ConfigError(f"mpc weights: {exc}; allowed: {names}") from None
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, int) or self.horizon < 1:
            raise ConfigError(f"mpc: horizon must be an integer >= 1, got {self.horizon!r}")
        ratio = self.mpc_period / self.inner_period
        if not (self.inner_period > 0 and ratio >= 1 and abs(ratio - round(ratio)) < 1e-9):
            raise ConfigError(
                f"mpc: mpc_period ({self.mpc_period!r} s) must be a whole multiple of "
                f"inner_period ({self.inner_period!r} s)"
            )
        if not self.swing_max > 0:
            raise ConfigError(f"mpc: swing_max must be > 0 rad, got {self.swing_max!r}")
        self._every = round(ratio)
        self.limits = self.limits or limits_for(self.params)
        if self.lag is None:
            kp, kd = self.attitude.roll[0], self.attitude.roll[1]
            if not kp > 0:
                raise ConfigError(
                    f"mpc: lag defaults to kd / kp of the roll channel (controller.phi), "
                    f"which needs kp > 0, got kp = {kp!r}; set controller.phi.kp > 0 or "
                    "mpc.lag (s, >= 0)"
                )
            self.lag = kd / kp
        if not self.lag >= 0:
            raise ConfigError(f"mpc: lag must be >= 0 s, got {self.lag!r}")
        tau = self.disturbance_time_constant
        ok = isinstance(tau, int | float) and not isinstance(tau, bool) and math.isfinite(tau)
        if not (ok and (tau == 0 or tau >= self.mpc_period)):
            raise ConfigError(
                f"mpc: disturbance_time_constant must be 0 (off) or a finite number of "
                f"seconds >= mpc_period ({self.mpc_period!r} s), got {tau!r}"
            )
        self.Ad, self.Bd, self.Q, self.R, self.P, self.K = mpc_model(
            self.params, self.mpc_period, self.weights, self.lag
        )
        self._nx = self.Ad.shape[0]
        self._x0 = np.zeros(self._nx)
        self._ref = np.zeros(12)
        self._force_est = np.zeros(3)  # applied force through the lag, world frame, N
        self._force_cmd = np.zeros(3)
        self._ki = check_integral("mpc", self.ki, self.integral_limit)
        self._xi = np.zeros(3)  # the clamped integral of the position error, m s
        self._fi = np.zeros(3)  # ki xi, N
        self._error = np.zeros(3)  # the position error of this MPC period, m
        self._force_rel = np.zeros(3)  # the applied force plus ki xi and d (the lag state's), N
        self._disturbance = np.zeros(3)  # d, the estimated constant force (x, y; z 0), N
        self._momentum = np.zeros(2)  # horizontal momentum of UAV and load, N s
        self._momentum_estimate = np.zeros(2)  # the observer's p_hat, N s
        self._impulse = np.zeros(2)  # sum of the applied horizontal force over calls, N
        self._observer = disturbance_gains(self.mpc_period, tau) if tau else (0.0, 0.0)
        self.loop = AttitudeLoop(self.params, self.limits, self.inner_period, self.attitude)
        self.outputs = np.full(len(CHANNELS), np.nan)
        self.status_counts: dict[str, int] = {}
        self.last_move = np.zeros(_NU)
        self._build_qp(osqp)
        self._k = 0

    @classmethod
    def from_scenario(cls, scenario: Any, **options: Any) -> MPCController:
        """Nominal plant, limits, attitude gains, inner period and ``[mpc]`` from ``scenario``.

        ``options`` as the class override them (a ``weights`` dict only the weights it
        names; ``swing_max_deg`` in degrees).
        """
        data = scenario_data(scenario)
        kwargs: dict[str, Any] = {k: data[k] for k in ("params", "limits", "inner_period")}
        kwargs["attitude"] = data["attitude"]
        table = getattr(scenario, "mpc", None)
        if table is not None:
            kwargs["weights"] = table.weights()
            kwargs["horizon"] = table.horizon
            kwargs["mpc_period"] = table.period
            kwargs["swing_max"] = table.swing_max
            kwargs["constrained"] = table.constrained
            kwargs["lag"] = table.lag
            kwargs["ki"] = table.ki
            kwargs["integral_limit"] = table.integral_limit
            kwargs["disturbance_time_constant"] = table.disturbance_time_constant
        if isinstance(options.get("weights"), dict) and "weights" in kwargs:
            options = {**options, "weights": {**kwargs["weights"], **options["weights"]}}
        if "swing_max_deg" in options:
            options["swing_max"] = math.radians(options.pop("swing_max_deg"))
        return cls(**{**kwargs, **options})

    # --- the QP (condensed: the inputs and the swing slacks are the variables) ---------
    def _build_qp(self, osqp: Any) -> None:
        N, nx, nu = self.horizon, self._nx, _NU
        p = self.params
        self._scale = p.M + p.m  # QP inputs in m/s^2 (force / Mt): better conditioned
        Ad, Bd = self.Ad, self.Bd * self._scale
        # x_k = Ad^k x0 + sum_j Ad^(k-1-j) Bd u_j, k = 1..N
        powers = [np.eye(nx)]
        for _ in range(N):
            powers.append(Ad @ powers[-1])
        self._Sx = np.vstack(powers[1:])
        Su = np.zeros((N * nx, N * nu))
        for k in range(1, N + 1):
            for j in range(k):
                Su[(k - 1) * nx : k * nx, j * nu : (j + 1) * nu] = powers[k - 1 - j] @ Bd
        Qbar = scipy.linalg.block_diag(*([self.Q] * (N - 1) + [self.P]))
        Rbar = np.kron(np.eye(N), self.R * self._scale**2)
        H = Su.T @ Qbar @ Su + Rbar
        self._F = Su.T @ Qbar @ self._Sx  # linear cost 2 x0' F' U
        n_slack = 2 * N if self.constrained else 0
        assert isinstance(self.weights, MPCWeights) and self.limits is not None
        w_s = self.weights.swing_slack
        cost = scipy.linalg.block_diag(2.0 * H, 2.0 * w_s * np.eye(n_slack))
        self._q = np.zeros(N * nu + n_slack)
        self._q[N * nu :] = w_s
        rows = []
        if self.constrained:
            c = math.tan(self.limits.tilt_max) / math.sqrt(2.0)
            # per step: u_z, u_x - c u_z, -u_x - c u_z, u_y - c u_z, -u_y - c u_z
            g = np.array([[0, 0, 1], [1, 0, -c], [-1, 0, -c], [0, 1, -c], [0, -1, -c]], dtype=float)
            rows.append(np.hstack([np.kron(np.eye(N), g), np.zeros((5 * N, n_slack))]))
            pick = np.zeros((2, nx))
            pick[0, 3] = pick[1, 4] = 1.0
            self._sel = np.kron(np.eye(N), pick)
            swing = self._sel @ Su
            eye_s = np.eye(n_slack)
            rows.append(np.hstack([swing, -eye_s]))
            rows.append(np.hstack([swing, eye_s]))
            rows.append(np.hstack([np.zeros((n_slack, N * nu)), eye_s]))
            self._tilt_c = c
        else:
            rows.append(np.zeros((1, N * nu)))  # OSQP wants at least one row
        self._A = sp.csc_matrix(np.vstack(rows))
        m = self._A.shape[0]
        self._l = np.full(m, -np.inf)
        self._u = np.full(m, np.inf)
        self._n_var = N * nu + n_slack
        mt = p.M + p.m
        tilt_c = self._tilt_c if self.constrained else 0.0
        self._consts = np.array(
            [mt, p.g, self._scale, tilt_c, self.limits.thrust_max / self._scale, self.swing_max]
        )
        self._work_q = np.zeros(N * nu)
        self._work_x = np.zeros(N * nx)
        self._solver = osqp.OSQP()
        self._solver.setup(
            sp.csc_matrix(np.triu(cost)),
            self._q,
            self._A,
            self._l,
            self._u,
            eps_abs=self.eps,
            eps_rel=self.eps,
            polishing=True,
            warm_starting=True,
            verbose=False,
        )

    def _pack(self, ref: tuple) -> NDArray[np.float64]:
        """The reference point as a (12,) sample (a reused array)."""
        r = self._ref
        r[0:3], r[3:6], r[6:9] = ref[0], ref[1], ref[2]
        r[9], r[10], r[11] = ref[3], ref[4], ref[5]
        return r

    def error_state(self, y: NDArray[np.float64], ref: tuple) -> tuple[NDArray, tuple]:
        """The QP's initial state: errors from the reference and the steady cone (SI).

        With a lag, also the estimated applied force minus the feed-forward force (N).
        Runs :func:`mpc_error_state`.
        """
        p = self.params
        yc = np.ascontiguousarray(y, dtype=np.float64)
        cone = mpc_error_state(yc, self._pack(ref), p.M + p.m, p.g, self._lag_force(), self._x0)
        return self._x0.copy(), cone

    def _lag_force(self) -> NDArray[np.float64]:
        """The applied force the QP's lag state sees: the estimate plus ``ki xi`` and ``d`` (N).

        The shares ``-ki xi`` and ``-d`` of the command are feed-forward to the model.
        """
        np.add(self._force_est, self._fi, out=self._force_rel)
        return np.add(self._force_rel, self._disturbance, out=self._force_rel)

    @property
    def disturbance(self) -> NDArray[np.float64]:
        """``d``: the estimated constant force on UAV and load, N (x, y; z 0)."""
        return self._disturbance.copy()

    def _estimate_disturbance(self, y: NDArray[np.float64]) -> None:
        """Advance ``d`` from the momentum of this MPC period (:func:`disturbance_observer`)."""
        p = self.params
        _, v_load, _, _ = load_state(y, p.l)
        for i in range(2):
            self._momentum[i] = p.M * y[IVX + i] + p.m * v_load[i]
        if self._k == 0:  # the first measurement starts the observer: p_hat = p, d_hat = 0
            self._momentum_estimate[:] = self._momentum
        else:
            disturbance_observer(
                self._disturbance[:2], self._momentum_estimate, self._momentum,
                self._impulse * self.inner_period, float(self.mpc_period), self._observer,
            )  # fmt: skip
        self._impulse[:] = 0.0

    def first_move(self, y: NDArray[np.float64], ref: tuple) -> NDArray[np.float64]:
        """Solve the QP for measurement ``y`` and reference ``ref``: the force deviation (N).

        The error state and the QP's vectors come from :func:`mpc_qp_vectors`; OSQP solves.
        """
        x0 = self._x0
        mpc_qp_vectors(
            np.ascontiguousarray(y, dtype=np.float64), self._pack(ref), self._lag_force(),
            self._F, self._Sx, self._consts, self.constrained, x0, self._q, self._l, self._u,
            self._work_q, self._work_x,
        )  # fmt: skip
        self._solver.update(q=self._q, l=self._l, u=self._u)
        res = self._solver.solve(raise_error=False)
        status = res.info.status
        self.status_counts[status] = self.status_counts.get(status, 0) + 1
        if res.x is None or not np.all(np.isfinite(res.x)) or "solved" not in status:
            # failed: the LQR move (the attitude loop's limits still apply)
            self.last_move = -(self.K @ x0)
        else:
            self.last_move = self._scale * np.array(res.x[:_NU])
        return self.last_move

    def reset(self) -> None:
        """Clear the attitude loop, the warm start and the counters."""
        self.loop.reset()
        self._force_est[:] = 0.0
        self._force_cmd[:] = 0.0
        self._xi[:] = 0.0
        self._fi[:] = 0.0
        self._disturbance[:] = 0.0
        self._impulse[:] = 0.0
        self._solver.warm_start(x=np.zeros(self._n_var), y=np.zeros(self._A.shape[0]))
        self.status_counts = {}
        self._k = 0

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
        """Return ``[U1, U2, U3, U4]`` (N) for this inner period."""
        y = measurement
        p = self.params
        if self._k == 0:  # start at hover: the thrust that holds the system still
            self._force_est[:] = (0.0, 0.0, (p.M + p.m) * p.g)
        if self._k % self._every == 0:
            if self.disturbance_time_constant:
                self._estimate_disturbance(y)
            mt = p.M + p.m
            acc, pos = reference[2], reference[0]
            for i in range(3):
                self._error[i] = y[i] - pos[i]
            integral_forces(
                self._xi, self._error, float(self.mpc_period), self._ki,
                float(self.integral_limit), self._fi,
            )  # fmt: skip
            du, fi, d = self.first_move(y, reference), self._fi, self._disturbance
            force = (
                mt * acc[0] + du[0] - fi[0] - d[0],
                mt * acc[1] + du[1] - fi[1] - d[1],
                mt * (acc[2] + p.g) + du[2] - fi[2],
            )
            self.loop.set_force(force, y[5])
            self._force_cmd[:] = self.loop.force  # after the airframe limits
        if self.lag:
            decay = math.exp(-self.inner_period / self.lag)
            self._force_est[:] = self._force_cmd + (self._force_est - self._force_cmd) * decay
        if self.disturbance_time_constant:  # the applied force of this inner period
            applied = self._force_est if self.lag else self._force_cmd
            self._impulse += applied[:2]
        self._k += 1
        return self.loop.command(y, reference, self.outputs)

    def gains(self) -> NDArray[np.float64]:
        """The attitude channels' PD gains, shape (8, 3), NaN elsewhere."""
        return self.loop.gains_table()
