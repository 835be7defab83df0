"""Conservation laws of the plant, integrated tightly over 10 s.

UAV and load are two point masses joined by a rigid massless cable, whose force
does no net work and is internal. So:

* no external force (g = 0, u = 0): energy, linear momentum and angular momentum
  are constant;
* free fall (g > 0, u = 0): energy is constant, momentum changes by
  -(M + m) g t, and the motion relative to the UAV is free (gravity accelerates
  both bodies alike): its kinetic energy and angular momentum are constant;
* constant world-frame forces F on the UAV (the hover thrust, or a tilted push)
  and f on the load: ``E - F . r - f . r_load`` is constant (a constant force has
  a potential), momentum changes by ``(F + f - (M + m) g e_z) t``, and relative to
  the UAV the load is a spherical pendulum of reduced mass ``mu = M m / (M + m)``
  in the uniform field ``-G = -(F/M - f/m)``: its energy
  ``mu |d_dot|^2 / 2 + mu G . d`` and its angular momentum about the field axis,
  ``mu (d x d_dot) . G``, are constant (``d = r_load - r``). At hover,
  ``G = (M + m) g / M e_z``: the pendulum feels the gravity ``(M + m) g / M``,
  which gives the swing frequency ``sqrt((M + m) g / (M l))``.

Attitude is held level (zero angles and rates, zero moments), so the thrust is
vertical and constant.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from slungload.model import (
    Params,
    dynamics,
    dynamics_with_forces,
    linear_momentum,
    load_position,
    load_velocity,
    mechanical_energy,
)
from tests.tolerances import (
    CONSERVATION_BETA_LIMIT_DEG,
    CONSERVATION_INTEGRATOR_TOL,
    CONSERVATION_RTOL,
)

DURATION = 10.0  # s
N_SAMPLES = 2001  # points of the dense output checked

# (alpha, beta, alphad, betad, UAV velocity): large swings, fast rates, moving UAV
INITIAL_SWINGS = [
    pytest.param((0.5, 0.2, 3.0, 0.5, (0.3, -0.2, 0.1)), id="alpha-mostly"),
    pytest.param((-0.8, -0.3, -2.0, 1.0, (-1.0, 0.5, 0.7)), id="both-fast"),
    pytest.param((1.2, 0.4, 1.0, -1.5, (0.0, 0.0, 0.0)), id="large-angles"),
]


def _initial_state(swing) -> np.ndarray:
    alpha, beta, alphad, betad, velocity = swing
    x = np.zeros(16)
    x[0:3] = (1.0, -2.0, 5.0)
    x[6:8] = alpha, beta
    x[8:11] = velocity
    x[14:16] = alphad, betad
    return x


def _integrate(rhs, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sol = solve_ivp(
        rhs,
        (0.0, DURATION),
        x0,
        method="DOP853",
        rtol=CONSERVATION_INTEGRATOR_TOL,
        atol=CONSERVATION_INTEGRATOR_TOL,
        dense_output=True,
    )
    assert sol.success, sol.message
    t = np.linspace(0.0, DURATION, N_SAMPLES)
    X = sol.sol(t).T
    # The run must stay clear of the beta = +-90 deg singularity of the coordinates.
    assert np.degrees(np.abs(X[:, 7]).max()) < CONSERVATION_BETA_LIMIT_DEG
    return t, X


def _assert_constant(name: str, values: np.ndarray, scale: float) -> None:
    """``values`` (N,) or (N, 3) stays at its initial value within CONSERVATION_RTOL * scale."""
    drift = float(np.abs(values - values[0]).max())
    assert drift <= CONSERVATION_RTOL * scale, f"{name}: drift {drift:.3e}, scale {scale:.3e}"


def _relative(X: np.ndarray, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """Cable vector ``d = r_load - r`` and its rate, (N, 3) each."""
    return load_position(X, p) - X[:, 0:3], load_velocity(X, p) - X[:, 8:11]


def _kinetic(X: np.ndarray, p: Params) -> np.ndarray:
    vl = load_velocity(X, p)
    return 0.5 * p.M * np.sum(X[:, 8:11] ** 2, axis=1) + 0.5 * p.m * np.sum(vl**2, axis=1)


def _momentum_scale(X: np.ndarray, p: Params) -> float:
    return float(np.abs(p.M * X[:, 8:11]).max() + np.abs(p.m * load_velocity(X, p)).max() + 1e-3)


@pytest.mark.parametrize("swing", INITIAL_SWINGS)
def test_no_external_force_conserves_energy_momentum_and_angular_momentum(swing):
    p = Params(g=0.0)
    _, X = _integrate(lambda t, x: dynamics(t, x, np.zeros(4), p), _initial_state(swing))
    energy = mechanical_energy(X, p)
    _assert_constant("energy", energy, float(energy.max()))
    _assert_constant("momentum", linear_momentum(X, p), _momentum_scale(X, p))
    r, v = X[:, 0:3], X[:, 8:11]
    rl, vl = load_position(X, p), load_velocity(X, p)
    angular = p.M * np.cross(r, v) + p.m * np.cross(rl, vl)
    scale = float(
        (p.M * np.linalg.norm(r, axis=1) * np.linalg.norm(v, axis=1)).max()
        + (p.m * np.linalg.norm(rl, axis=1) * np.linalg.norm(vl, axis=1)).max()
    )
    _assert_constant("angular momentum", angular, scale)


@pytest.mark.parametrize("swing", INITIAL_SWINGS)
def test_free_fall_conserves_energy_and_relative_motion(swing):
    p = Params()
    t, X = _integrate(lambda t, x: dynamics(t, x, np.zeros(4), p), _initial_state(swing))
    energy = mechanical_energy(X, p)
    kinetic = _kinetic(X, p)
    potential = energy - kinetic
    _assert_constant("energy", energy, float(np.abs(kinetic).max() + np.abs(potential).max()))
    weight = np.array([0.0, 0.0, -p.total_mass * p.g])
    momentum = linear_momentum(X, p) - np.outer(t, weight)
    _assert_constant("momentum - impulse of gravity", momentum, _momentum_scale(X, p))
    mu = p.M * p.m / p.total_mass
    d, d_rate = _relative(X, p)
    relative_kinetic = 0.5 * mu * np.sum(d_rate**2, axis=1)
    _assert_constant("relative kinetic energy", relative_kinetic, float(relative_kinetic.max()))
    relative_angular = mu * np.cross(d, d_rate)
    _assert_constant(
        "relative angular momentum", relative_angular, float(mu * p.l * np.abs(d_rate).max())
    )


# constant world-frame forces (N) on the UAV and on the load, with u = 0
FORCES = [
    pytest.param("hover", (0.0, 0.0, 0.0), id="hover-thrust"),
    pytest.param((1.5, -2.0, 20.0), (0.0, 0.0, 0.0), id="tilted-push"),
    pytest.param((-0.5, 1.0, 19.0), (0.2, -0.3, 0.1), id="push-and-load-wind"),
]


@pytest.mark.parametrize(("force_uav", "force_load"), FORCES)
@pytest.mark.parametrize("swing", INITIAL_SWINGS)
def test_constant_forces_conserve_energy_with_work_momentum_and_pendulum(
    swing, force_uav, force_load
):
    p = Params()
    x0 = _initial_state(swing)
    if force_uav == "hover":
        # the thrust itself: U1 = (M + m) g along body z, attitude level
        F = np.array([0.0, 0.0, p.hover_thrust])
        u = np.array([p.hover_thrust, 0.0, 0.0, 0.0])

        def rhs(t, x):
            return dynamics(t, x, u, p)
    else:
        F = np.asarray(force_uav, dtype=float)

        def rhs(t, x):
            return dynamics_with_forces(t, x, np.zeros(4), force_uav, force_load, p)

    f = np.asarray(force_load, dtype=float)
    t, X = _integrate(rhs, x0)
    rl = load_position(X, p)

    work = X[:, 0:3] @ F + rl @ f
    energy = mechanical_energy(X, p)
    kinetic = _kinetic(X, p)
    scale = float(np.abs(kinetic).max() + np.abs(energy - kinetic).max() + np.abs(work).max())
    _assert_constant("energy - work of the constant forces", energy - work, scale)

    net = F + f - np.array([0.0, 0.0, p.total_mass * p.g])
    momentum = linear_momentum(X, p) - np.outer(t, net)
    _assert_constant("momentum - impulse", momentum, _momentum_scale(X, p))

    mu = p.M * p.m / p.total_mass
    G = F / p.M - f / p.m
    d, d_rate = _relative(X, p)
    kinetic_rel = 0.5 * mu * np.sum(d_rate**2, axis=1)
    pendulum = kinetic_rel + mu * (d @ G)
    scale = float(kinetic_rel.max() + mu * p.l * np.linalg.norm(G))
    _assert_constant("pendulum energy", pendulum, scale)
    axial = mu * np.cross(d, d_rate) @ (G / np.linalg.norm(G))
    _assert_constant("pendulum angular momentum", axial, float(mu * p.l * np.abs(d_rate).max()))
