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
the cascade's attitude loop. ``docs/controllers/mpc.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from numpy.typing import NDArray

from slungload.control.baselines import (
    AttitudeGains,
    AttitudeLoop,
    cable_cone,
    limits_for,
    scenario_data,
    translation_model,
    zoh,
)
from slungload.control.cascade import CHANNELS, Limits
from slungload.conventions import IALPHA, IALPHAD, IBETA, IBETAD
from slungload.errors import ConfigError
from slungload.model.params import Params

__all__ = ["MPCController", "MPCWeights", "mpc_model"]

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
        self.Ad, self.Bd, self.Q, self.R, self.P, self.K = mpc_model(
            self.params, self.mpc_period, self.weights, self.lag
        )
        self._nx = self.Ad.shape[0]
        self._force_est = np.zeros(3)  # applied force through the lag, world frame, N
        self._force_cmd = np.zeros(3)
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

    def _bounds(self, x0: NDArray, f_ff: NDArray, cone: tuple[float, float]) -> None:
        """The QP's linear cost and bounds for the error state ``x0`` and the feed-forward."""
        N, nu = self.horizon, _NU
        self._q[: N * nu] = 2.0 * (self._F @ x0)
        if not self.constrained:
            return
        l, u = self._l, self._u
        assert self.limits is not None
        fz0 = f_ff[2] / self._scale  # reference vertical acceleration plus g, m/s^2
        fx0, fy0 = f_ff[0] / self._scale, f_ff[1] / self._scale
        c = self._tilt_c
        thrust_max = self.limits.thrust_max / self._scale
        tilt_l, tilt_u = l[: 5 * N], u[: 5 * N]
        tilt_l[0::5], tilt_u[0::5] = -fz0, thrust_max - fz0
        # +-u_x - c u_z <= c fz0 -+ fx0: the total horizontal force inside the square
        tilt_u[1::5], tilt_u[2::5] = c * fz0 - fx0, c * fz0 + fx0
        tilt_u[3::5], tilt_u[4::5] = c * fz0 - fy0, c * fz0 + fy0
        free = self._sel @ (self._Sx @ x0)  # swing angles with zero inputs
        alpha_ff, beta_ff = cone
        sw = self.swing_max
        ff = np.empty(2 * N)
        ff[0::2], ff[1::2] = alpha_ff, beta_ff
        s1 = 5 * N
        u[s1 : s1 + 2 * N] = sw - ff - free
        s2 = s1 + 2 * N
        l[s2 : s2 + 2 * N] = -sw - ff - free
        s3 = s2 + 2 * N
        l[s3 : s3 + 2 * N] = 0.0

    def error_state(self, y: NDArray[np.float64], ref: tuple) -> tuple[NDArray, tuple]:
        """The QP's initial state: errors from the reference and the steady cone (SI).

        With a lag, also the estimated applied force minus the feed-forward force (N).
        """
        pos, vel, acc = ref[0], ref[1], ref[2]
        p = self.params
        cone = cable_cone(acc, p.g)
        x0 = np.array(
            [
                y[0] - pos[0],
                y[1] - pos[1],
                y[2] - pos[2],
                y[IALPHA] - cone[0],
                y[IBETA] - cone[1],
                y[8] - vel[0],
                y[9] - vel[1],
                y[10] - vel[2],
                y[IALPHAD],
                y[IBETAD],
            ]
        )
        if self._nx > _NX:
            mt = p.M + p.m
            f_ff = mt * np.array([acc[0], acc[1], acc[2] + p.g])
            x0 = np.concatenate([x0, self._force_est - f_ff])
        return x0, cone

    def first_move(self, y: NDArray[np.float64], ref: tuple) -> NDArray[np.float64]:
        """Solve the QP for measurement ``y`` and reference ``ref``: the force deviation (N)."""
        p = self.params
        mt = p.M + p.m
        acc = ref[2]
        f_ff = mt * np.array([acc[0], acc[1], acc[2] + p.g])
        x0, cone = self.error_state(y, ref)
        self._bounds(x0, f_ff, cone)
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
            mt = p.M + p.m
            acc = reference[2]
            du = self.first_move(y, reference)
            force = (mt * acc[0] + du[0], mt * acc[1] + du[1], mt * (acc[2] + p.g) + du[2])
            self.loop.set_force(force, y[5])
            self._force_cmd[:] = self.loop.force  # after the airframe limits
        if self.lag:
            decay = math.exp(-self.inner_period / self.lag)
            self._force_est[:] = self._force_cmd + (self._force_est - self._force_cmd) * decay
        self._k += 1
        return self.loop.command(y, reference, self.outputs)

    def gains(self) -> NDArray[np.float64]:
        """The attitude channels' PD gains, shape (8, 3), NaN elsewhere."""
        return self.loop.gains_table()
