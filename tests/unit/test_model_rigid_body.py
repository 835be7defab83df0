"""Rigid-body attitude: conservation torque-free, the kinematics against scipy's rotation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from slungload.model import Params
from slungload.model.plant import PlantOptions, plant_state, plant_step
from slungload.model.rigid_body import body_rates, euler_rates
from tests.tolerances import MODEL_SYMBOLIC_ATOL, RIGID_BODY_CONSERVATION_RTOL

# an asymmetric body, so that every gyroscopic term acts (Table 1 has Ix = Iy)
ASYMMETRIC = Params(Ix=0.021, Iy=0.033, Iz=0.047, g=0.0)


def _attitude(s: np.ndarray) -> Rotation:
    """Body-to-world rotation Rz(psi) Ry(theta) Rx(phi) from slots 3..5."""
    return Rotation.from_euler("ZYX", [s[5], s[4], s[3]])


def _run_torque_free(p: Params, e0, w0, duration: float, dt: float = 1e-3) -> np.ndarray:
    x = np.zeros(16)
    x[3:6], x[11:14] = e0, w0
    s, mode = plant_state(x, p)
    pk = PlantOptions(attitude="rigid-body").packed(p)
    ev, u, ext = np.zeros((1, 4)), np.zeros(4), np.zeros(9)
    out = [s.copy()]
    for k in range(round(duration / dt)):
        mode, _ = plant_step(pk, mode, u, ext, s, k * dt, dt, ev)
        out.append(s.copy())
    return np.array(out)


@pytest.mark.parametrize(
    ("e0", "w0"),
    [
        ((1.5, -0.1, 0.3), (0.05, 1.1, 0.05)),  # tumbling about the intermediate axis
        ((-0.3, 0.4, 2.0), (0.9, -0.3, 0.6)),
        ((0.0, 0.0, 0.0), (0.05, 0.02, 1.5)),  # near the stable major axis
    ],
)
def test_torque_free_conserves_momentum_and_energy(e0, w0):
    p = ASYMMETRIC
    S = _run_torque_free(p, e0, w0, 10.0)
    J = np.array([p.Ix, p.Iy, p.Iz])
    w = S[:, 11:14]
    H_world = np.array([_attitude(s).apply(J * wi) for s, wi in zip(S, w, strict=True)])
    energy = 0.5 * np.sum(J * w * w, axis=1)
    assert np.max(np.abs(np.degrees(S[:, 4]))) < 80.0  # clear of gimbal lock
    np.testing.assert_allclose(
        H_world, np.broadcast_to(H_world[0], H_world.shape), rtol=0,
        atol=RIGID_BODY_CONSERVATION_RTOL * np.linalg.norm(H_world[0]),
    )  # fmt: skip
    np.testing.assert_allclose(energy, energy[0], rtol=RIGID_BODY_CONSERVATION_RTOL)
    # the run really exercises the gyroscopic coupling: the body rates change
    assert np.ptp(w, axis=0).max() > 0.1


def test_euler_rates_match_rotation_derivative():
    """R_dot = R [omega]_x, differentiated numerically with scipy's rotation."""
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(20):
        phi, theta, psi = rng.uniform(-1.2, 1.2, 3)
        w = rng.uniform(-2, 2, 3)
        rates = np.array(euler_rates(phi, theta, *w))
        e = np.array([psi, theta, phi])
        ed = rates[::-1]
        R_plus = Rotation.from_euler("ZYX", e + h * ed).as_matrix()
        R_minus = Rotation.from_euler("ZYX", e - h * ed).as_matrix()
        R = Rotation.from_euler("ZYX", e).as_matrix()
        Rdot = (R_plus - R_minus) / (2 * h)
        W = R.T @ Rdot  # skew matrix of the body rates
        np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], w, atol=MODEL_SYMBOLIC_ATOL)


def test_body_rates_invert_euler_rates():
    rng = np.random.default_rng(5)
    for _ in range(50):
        phi, theta = rng.uniform(-1.3, 1.3, 2)
        w = rng.uniform(-3, 3, 3)
        np.testing.assert_allclose(
            body_rates(phi, theta, *euler_rates(phi, theta, *w)), w, atol=MODEL_SYMBOLIC_ATOL
        )
