"""LQR with integral action (LQI) on the plant linearised at hover.

The law (``docs/controllers/lqr.md``)::

    u = u_ff - K [dx_h; xi_h]

``dx_h`` is the 16-state error from the reference (position, velocity, yaw, yaw
rate; roll, pitch and the swing angles of the steady cable cone that the
reference acceleration asks for) with every horizontal pair rotated into the
heading frame of the measured yaw; ``xi_h`` the integrals of the x, y, z and yaw
errors (the horizontal pair rotated likewise); ``u_ff`` the thrust and yaw moment
of the reference; ``K`` the continuous-time LQR gain of the hover linearisation
augmented with the four integrators (``solve_continuous_are``).

The hover linearisation is invariant under a rotation about z when positions,
velocities and the load's horizontal offset ``(beta, -alpha)`` rotate together
and roll and pitch stay body angles; so the yaw-0 gain applied in the heading
frame serves every yaw, and the paper's yaw reference ``psi = cos t`` does not
break it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.control.baselines import (
    cable_cone_kernel,
    heading_rotation,
    hover_linearisation,
    limits_for,
    packed_vehicle,
    scenario_data,
    vehicle_constants,
)
from slungload.control.cascade import Limits, allocate_thrust
from slungload.control.interface import CompiledController
from slungload.control.kernels import register_kernel
from slungload.conventions import (
    CHANNELS,
    REF_ACC,
    REF_POS,
    REF_VEL,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
    pack_reference,
)
from slungload.errors import ConfigError
from slungload.model.params import Params

__all__ = [
    "LQIController", "LQIDesign", "LQIMemory", "LQIPacked", "LQIWeights",
    "lqi_design", "lqi_kernel", "lqi_reset", "lqi_step", "new_lqi_memory", "wrap_angle",
]  # fmt: skip

# rows of C that the integrators integrate: x, y, z, psi
_INTEGRATED = (0, 1, 2, 5)


@dataclass(frozen=True)
class LQIWeights:
    """Diagonal LQR weights (Bryson's rule: 1 / largest acceptable value squared).

    Attributes
    ----------
    position : float
        On x, y, z errors, 1/m^2.
    velocity : float
        On the velocity errors, 1/(m/s)^2.
    tilt : float
        On roll and pitch errors, 1/rad^2.
    yaw : float
        On the yaw error, 1/rad^2.
    body_rate : float
        On the roll, pitch and yaw rate errors, 1/(rad/s)^2.
    swing : float
        On alpha and beta (from the steady cone), 1/rad^2.
    swing_rate : float
        On the swing rates, 1/(rad/s)^2.
    integral : float
        On the integrals of the x, y, z errors, 1/(m s)^2.
    yaw_integral : float
        On the integral of the yaw error, 1/(rad s)^2.
    thrust : float
        On the thrust deviation from hover, 1/N^2.
    moment : float
        On ``U2``, ``U3``, ``U4`` (moments over arm length), 1/N^2.
    """

    position: float = 2.0
    velocity: float = 1.0
    tilt: float = 10.0
    yaw: float = 25.0
    body_rate: float = 0.05
    swing: float = 100.0
    swing_rate: float = 1.0
    integral: float = 4.0
    yaw_integral: float = 4.0
    thrust: float = 1.0 / 20.0**2
    moment: float = 1.0 / 2.0**2

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not ok or not math.isfinite(value) or value < 0:
                raise ConfigError(
                    f"lqr weights: {name} must be a finite number >= 0, got {value!r}"
                )
        if self.thrust <= 0 or self.moment <= 0:
            raise ConfigError("lqr weights: thrust and moment must be > 0 (R must be invertible)")

    def matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``Q`` (20, 20) and ``R`` (4, 4) of the augmented design."""
        q = np.array(
            [self.position] * 3
            + [self.tilt] * 2
            + [self.yaw]
            + [self.swing] * 2
            + [self.velocity] * 3
            + [self.body_rate] * 3
            + [self.swing_rate] * 2
            + [self.integral] * 3
            + [self.yaw_integral]
        )
        r = np.array([self.thrust] + [self.moment] * 3)
        return np.diag(q), np.diag(r)


@dataclass(frozen=True)
class LQIDesign:
    """An LQI design: the augmented hover model, its weights and the gain.

    Attributes
    ----------
    A, B : ndarray, shapes (20, 20), (20, 4)
        Hover linearisation (``docs/conventions.md`` order) with the integrators of
        x, y, z, psi appended.
    Q, R : ndarray, shapes (20, 20), (4, 4)
        Weights.
    K : ndarray, shape (4, 20)
        Gain, ``u = -K z``, N per state unit.
    P : ndarray, shape (20, 20)
        Solution of the continuous algebraic Riccati equation.
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    Q: NDArray[np.float64]
    R: NDArray[np.float64]
    K: NDArray[np.float64]
    P: NDArray[np.float64]

    def closed_loop_poles(self) -> NDArray[np.complex128]:
        """Eigenvalues of ``A - B K``, 1/s."""
        return np.asarray(np.linalg.eigvals(self.A - self.B @ self.K), dtype=np.complex128)


def augmented_hover_model(params: Params) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The hover linearisation with integrators of the x, y, z and yaw errors, (20, 20), (20, 4)."""
    a, b = hover_linearisation(params)
    A = np.zeros((20, 20))
    A[:16, :16] = a
    for row, state in enumerate(_INTEGRATED):
        A[16 + row, state] = 1.0
    B = np.zeros((20, 4))
    B[:16] = b
    return A, B


def lqi_design(params: Params, weights: LQIWeights | None = None) -> LQIDesign:
    """The LQI gain for ``params`` (nominal plant) and ``weights``.

    Notes
    -----
    ``K = R^-1 B^T P`` with ``P`` from ``scipy.linalg.solve_continuous_are``.
    """
    w = weights or LQIWeights()
    A, B = augmented_hover_model(params)
    Q, R = w.matrices()
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ P)
    return LQIDesign(A, B, Q, R, K, P)


class LQIPacked(NamedTuple):
    """An LQI design as :func:`lqi_step` takes it (read-only by convention).

    ``vehicle`` = [total mass (kg), g (m/s^2), L (m), Ix, Iy, Iz (kg m^2)] and
    ``limits`` = [thrust_max (N), tilt_max (rad), moment_max (N m)] (the cascade's
    ``VehicleConstants.packed()``, ``Limits.packed()``); ``K`` (4, 20) the gain (N per
    state unit); ``inner_period`` the period (s) the integrators step by;
    ``integral_limit`` the clamp of each integral (m s, rad s).
    """

    vehicle: NDArray[np.float64]
    limits: NDArray[np.float64]
    K: NDArray[np.float64]
    inner_period: float
    integral_limit: float


class LQIMemory(NamedTuple):
    """What :func:`lqi_step` keeps between calls.

    ``xi`` (4) the integrals of the x, y, z (world frame, m s) and yaw (rad s)
    errors; scratch ``z`` (20, the augmented heading-frame error), ``force`` (3, N)
    and ``held`` (3, [U1 (N), phi (rad), theta (rad)] of the reference's thrust
    vector); ``outputs`` (8) and ``gains`` (8, 3), all NaN (LQI has no channels).
    """

    xi: NDArray[np.float64]
    z: NDArray[np.float64]
    force: NDArray[np.float64]
    held: NDArray[np.float64]
    outputs: NDArray[np.float64]
    gains: NDArray[np.float64]


@njit(cache=True, inline="always")
def wrap_angle(x, period):  # type: ignore[no-untyped-def]
    """``math.remainder(x, period)``: ``x`` wrapped to ``[-period/2, period/2]``, exactly.

    numba has no ``math.remainder``; this is CPython's algorithm (an exact ``fmod``,
    ties to the even multiple), so it returns the same bits.
    """
    absx, absy = abs(x), abs(period)
    m = np.fmod(absx, absy)
    c = absy - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:  # half-way: round to the even multiple
        r = m - 2.0 * np.fmod(0.5 * (absx - m), absy)
    return math.copysign(1.0, x) * r


@njit(cache=True, inline="always")
def _clip(u, i, lo, hi):  # type: ignore[no-untyped-def]
    """Clip ``u[i]`` to ``[lo, hi]``; False if it was outside (or NaN, which stays NaN)."""
    v = u[i]
    if v < lo:
        u[i] = lo
    elif v > hi:
        u[i] = hi
    return lo <= v <= hi


@njit(cache=True, inline="always")
def lqi_kernel(veh, lim, K, dt, cap, xi, z, force, held, y, ref, u):  # type: ignore[no-untyped-def]
    """The LQI law of :func:`lqi_step` on its bundles' fields (arguments as theirs)."""
    psi = y[5]
    # [U1, phi, theta] of the reference's thrust vector (N, rad) into held
    acc = ref[REF_ACC : REF_ACC + 3]
    allocate_thrust(veh, lim, acc, 0.0, 0.0, 0.0, 0.0, 0.0, psi, force, held)
    u1_ff, phi_ff, theta_ff = held[0], held[1], held[2]
    alpha_ff, beta_ff = cable_cone_kernel(acc[0], acc[1], acc[2], veh[1])
    e0, e1, e2 = y[0] - ref[REF_POS], y[1] - ref[REF_POS + 1], y[2] - ref[REF_POS + 2]
    e_psi = wrap_angle(psi - ref[REF_YAW], 2.0 * math.pi)
    c, s = math.cos(psi), math.sin(psi)  # every horizontal pair into the heading frame
    z[0], z[1] = heading_rotation(c, s, e0, e1)
    z[2] = e2
    z[3], z[4], z[5] = y[3] - phi_ff, y[4] - theta_ff, e_psi
    # the load's horizontal offset (beta, -alpha) rotates like a vector
    beta_h, minus_alpha_h = heading_rotation(c, s, y[7] - beta_ff, alpha_ff - y[6])
    z[6], z[7] = -minus_alpha_h, beta_h
    z[8], z[9] = heading_rotation(c, s, y[8] - ref[REF_VEL], y[9] - ref[REF_VEL + 1])
    z[10] = y[10] - ref[REF_VEL + 2]
    z[11], z[12], z[13] = y[11], y[12], y[13] - ref[REF_YAW_RATE]
    betad_h, minus_alphad_h = heading_rotation(c, s, y[15], -y[14])
    z[14], z[15] = -minus_alphad_h, betad_h
    z[16], z[17] = heading_rotation(c, s, xi[0], xi[1])
    z[18], z[19] = xi[2], xi[3]
    for i in range(4):  # u = -K z: a hand loop (numpy's BLAS sums in another order)
        acc = 0.0
        for j in range(20):
            acc += K[i, j] * z[j]
        u[i] = -acc
    u[0] += u1_ff
    u[3] += veh[5] * ref[REF_YAW_ACC] / veh[2]
    u_max = lim[2] / veh[2]
    inside = _clip(u, 0, 0.0, lim[0])
    inside &= _clip(u, 1, -u_max, u_max)
    inside &= _clip(u, 2, -u_max, u_max)
    inside &= _clip(u, 3, -u_max, u_max)
    if inside:  # conditional integration: hold while any input is clipped
        xi[0] = min(max(xi[0] + e0 * dt, -cap), cap)
        xi[1] = min(max(xi[1] + e1 * dt, -cap), cap)
        xi[2] = min(max(xi[2] + e2 * dt, -cap), cap)
        xi[3] = min(max(xi[3] + e_psi * dt, -cap), cap)


@njit(cache=True, nogil=True)
def lqi_step(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
    """One LQI period; writes ``u`` (4) = [U1, U2, U3, U4], N.

    ``y`` (16) is the measurement in plant order, ``ref`` (12) the reference sample
    in :data:`~slungload.sim.trajectories.REFERENCE_SIZE` order. ``memory.outputs``
    and ``memory.gains`` stay NaN.
    """
    lqi_kernel(
        params.vehicle, params.limits, params.K, params.inner_period, params.integral_limit,
        memory.xi, memory.z, memory.force, memory.held, y, ref, u,
    )  # fmt: skip


@njit(cache=True)
def lqi_reset(params, memory):  # type: ignore[no-untyped-def]
    """Memory as after a reset: integrals and scratch zero, outputs and gains NaN."""
    memory.xi[:] = 0.0
    memory.z[:] = 0.0
    memory.force[:] = 0.0
    memory.held[:] = 0.0
    memory.outputs[:] = np.nan
    memory.gains[:] = np.nan


def new_lqi_memory() -> LQIMemory:
    """Fresh :class:`LQIMemory` (as after :func:`lqi_reset`)."""
    return LQIMemory(
        xi=np.zeros(4),
        z=np.zeros(20),
        force=np.zeros(3),
        held=np.zeros(3),
        outputs=np.full(len(CHANNELS), np.nan),
        gains=np.full((len(CHANNELS), 3), np.nan),
    )


@dataclass
class LQIController:
    """LQI at hover with heading-frame errors; the Python controller interface.

    Parameters
    ----------
    params : Params
        Nominal plant (data only), Table 1 by default.
    limits : Limits, optional
        Thrust and moment limits (default: 2 (M + m) g, 35 deg, 2 N m).
    weights : LQIWeights or dict, optional
        LQR weights.
    inner_period : float
        Update period, s.
    integral_limit : float
        Clamp of each position integral, m s (yaw integral: rad s).

    Notes
    -----
    Saturation: ``U1`` is clipped to ``[0, thrust_max]`` and ``U2..U4`` to
    ``moment_max / L``; while any input is clipped the integrators hold
    (conditional integration). The tilt limit is not enforced by the law.
    :meth:`update` runs the kernel :func:`lqi_step` on the bundles that
    :meth:`compiled` hands to the compiled loop.
    """

    params: Params = field(default_factory=Params)
    limits: Limits | None = None
    weights: LQIWeights | dict[str, float] | None = None
    inner_period: float = 0.001
    integral_limit: float = 2.0

    def __post_init__(self) -> None:
        if isinstance(self.weights, dict):
            try:
                self.weights = LQIWeights(**self.weights)
            except TypeError as exc:
                names = ", ".join(LQIWeights.__dataclass_fields__)
                raise ConfigError(f"lqr weights: {exc}; allowed: {names}") from None
        if self.limits is None:
            self.limits = limits_for(self.params)
        if not (self.inner_period > 0 and self.integral_limit > 0):
            raise ConfigError("lqr: inner_period and integral_limit must be > 0")
        self.design = lqi_design(self.params, self.weights)
        self.vehicle = vehicle_constants(self.params)
        vehicle, limits = packed_vehicle(self.params, self.limits)
        self._params = LQIPacked(
            vehicle=vehicle,
            limits=limits,
            K=np.ascontiguousarray(self.design.K, dtype=np.float64),
            inner_period=float(self.inner_period),
            integral_limit=float(self.integral_limit),
        )
        self._memory = new_lqi_memory()
        self._ref = np.zeros(12)
        self._u = np.zeros(4)

    @classmethod
    def from_scenario(cls, scenario: Any, **options: Any) -> LQIController:
        """Nominal plant, limits, inner period and the ``[lqr]`` table from ``scenario``.

        ``options`` as ``__init__`` override them; a ``weights`` dict overrides only the
        weights it names.
        """
        data = scenario_data(scenario)
        kwargs: dict[str, Any] = {
            "params": data["params"],
            "limits": data["limits"],
            "inner_period": data["inner_period"],
        }
        table = getattr(scenario, "lqr", None)
        if table is not None:
            kwargs["weights"] = table.weights()
            kwargs["integral_limit"] = table.integral_limit
        if isinstance(options.get("weights"), dict) and "weights" in kwargs:
            options = {**options, "weights": {**kwargs["weights"], **options["weights"]}}
        return cls(**{**kwargs, **options})

    @property
    def outputs(self) -> NDArray[np.float64]:
        """No channel outputs: all NaN, shape (8,) (``memory.outputs``)."""
        return self._memory.outputs

    def compiled(self) -> CompiledController:
        """The kernels and bundles the compiled loop runs (the same :meth:`update` runs)."""
        return CompiledController(lqi_step, lqi_reset, self._params, self._memory)

    def reset(self) -> None:
        """Clear the integrators (:func:`lqi_reset`)."""
        lqi_reset(self._params, self._memory)

    def update(self, t: float, measurement: NDArray[np.float64], reference: tuple) -> NDArray:
        """Return ``[U1, U2, U3, U4]`` (N) for this period (:func:`lqi_step`).

        Parameters
        ----------
        t : float
            Time, s.
        measurement : ndarray, shape (16,)
            Measured state, plant order, SI units.
        reference : ReferencePoint
            Position, velocity, acceleration, yaw, yaw rate, yaw acceleration.
        """
        ref = self._ref
        pack_reference(reference, ref)
        y = np.ascontiguousarray(measurement, dtype=np.float64)
        lqi_step(self._params, self._memory, y, ref, self._u)
        return self._u.copy()

    def gains(self) -> NDArray[np.float64]:
        """No channel gains: all NaN, shape (8, 3)."""
        return self._memory.gains.copy()


register_kernel(LQIPacked, lqi_step, lqi_reset)
