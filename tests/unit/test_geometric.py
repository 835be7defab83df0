"""The geometric load controller against udaan's implementation of Sreenath, Lee, Kumar 2013.

udaan 1.3 (PyPI) implements the same law with the flatness feed-forward of the cable
direction set to zero (its ``dqd``, ``d2qd`` are TODOs). For the same states and
references (its S^2 cable vector ``q`` is our ``n(alpha, beta)``, from the UAV to the
load, with z up in both) the thrust vectors must agree exactly where that
feed-forward vanishes: references of constant acceleration (hover, steps, steady
climbs). On a curved reference they differ by the feed-forward term alone, whose
derivatives the test takes from the helix's analytic jerk and snap.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import slungload
from slungload.control.geometric import (
    GeometricController,
    GeometricGains,
    load_state,
    thrust_vector,
)
from slungload.control.interface import ReferencePoint
from slungload.errors import ConfigError
from slungload.model import Params, swing_energy
from slungload.sim.trajectories import Helix
from tests.tolerances import GEOMETRIC_FEEDFORWARD_RTOL, GEOMETRIC_UDAAN_ATOL

udaan_ctrl = pytest.importorskip("udaan.control.quadrotor_cspayload")

P = Params()
GAINS = GeometricGains()


def _udaan(params: Params, gains: GeometricGains, ref: ReferencePoint):
    gains = gains.at(params)  # the kq, kw our controller flies on this cable
    ctrl = udaan_ctrl.QuadCSPayloadController(
        setpoint=lambda t: (
            np.array(ref.position) - params.l * np.array([0.0, 0.0, 1.0]),
            np.array(ref.velocity),
            np.array(ref.acceleration),
        )
    )
    ctrl._quad_mass, ctrl._payload_mass, ctrl._cable_length = params.M, params.m, params.l
    ctrl._g, ctrl._ge3 = params.g, np.array([0.0, 0.0, params.g])
    ctrl._gain_pos.kp, ctrl._gain_pos.kd = np.array(gains.kx), np.array(gains.kv)
    ctrl._gain_cable.kp, ctrl._gain_cable.kd = np.full(3, gains.kq), np.full(3, gains.kw)
    return ctrl


def _udaan_state(y: np.ndarray, l: float):
    x_l, v_l, q, qd = load_state(y, l)
    omega = np.cross(q, qd)  # angular velocity of the cable; udaan's dq() is omega x q
    return SimpleNamespace(
        payload_position=x_l,
        payload_velocity=v_l,
        cable_attitude=q,
        dq=lambda: np.cross(omega, q),
    )


def _random_states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    ys = np.zeros((n, 16))
    ys[:, 0:3] = rng.uniform(-1, 1, (n, 3)) + np.array([0.0, 0.0, 3.0])
    ys[:, 5] = rng.uniform(-math.pi, math.pi, n)
    ys[:, 6:8] = rng.uniform(-0.6, 0.6, (n, 2))
    ys[:, 8:11] = rng.uniform(-1, 1, (n, 3))
    ys[:, 14:16] = rng.uniform(-2, 2, (n, 2))
    return ys


CONSTANT_ACCELERATION = [
    ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0),
    ReferencePoint((0.5, -1.0, 2.0), (0.3, 0.1, 0.4), (0.0, 0.0, 0.0), 1.0, 0.0, 0.0),
    ReferencePoint((1.0, 2.0, 4.0), (0.0, 0.5, 0.0), (0.8, -0.4, 1.5), -0.5, 0.0, 0.0),
]


@pytest.mark.parametrize("ref", CONSTANT_ACCELERATION)
@pytest.mark.parametrize("params", [P, Params(M=1.0, m=0.5, l=1.0)])
def test_thrust_vector_equals_udaan_where_the_feedforward_vanishes(ref, params):
    ours = GeometricController(params=params, law_gains=GAINS)
    theirs = _udaan(params, GAINS, ref)
    for y in _random_states(20, seed=1):
        ours.reset()
        for _ in range(3):  # three outer periods of a constant acceleration: qd_c = qdd_c = 0
            ours._outer(y, ref)
        f_ours = _raw_force(ours, y, ref)
        f_theirs = theirs.compute(0.0, _udaan_state(y, params.l))
        np.testing.assert_allclose(f_ours, f_theirs, rtol=0, atol=GEOMETRIC_UDAAN_ATOL)


def _raw_force(ctrl: GeometricController, y, ref):
    """The law's thrust vector before the airframe limits, N."""
    x_l, v_l, q, qd = load_state(y, ctrl.params.l)
    pos_d = np.array(ref.position) - ctrl.params.l * np.array([0.0, 0.0, 1.0])
    acc_d = np.array(ref.acceleration)
    qc_dot, qc_ddot = ctrl.feedforward_derivatives(acc_d)
    assert not qc_dot.any() and not qc_ddot.any()
    f, _ = thrust_vector(
        x_l - pos_d, v_l - np.array(ref.velocity), acc_d, q, qd, qc_dot, qc_ddot, GAINS, ctrl.params
    )
    return f


def _cable_of_reference(helix: Helix, t: float, g: float) -> np.ndarray:
    a = np.array(helix.reference(t).acceleration) + np.array([0.0, 0.0, g])
    return -a / np.linalg.norm(a)


def test_on_the_helix_the_difference_is_the_flatness_feedforward():
    """Our backward-difference derivatives of the reference cable against the analytic ones."""
    helix = Helix()
    ctrl = GeometricController()
    h = ctrl.outer_period
    ctrl.reset()
    for k in range(400):
        t = k * h
        qc_dot, qc_ddot = ctrl.feedforward_derivatives(np.array(helix.reference(t).acceleration))
    # analytic derivatives of the same unit vector from the helix (central differences of
    # the closed form at a tiny step, evaluated at the backward differences' centre times)
    eps = 1e-4

    def q_at(s):
        return _cable_of_reference(helix, s, P.g)

    d1 = (q_at(t - h / 2 + eps) - q_at(t - h / 2 - eps)) / (2 * eps)
    d2 = (q_at(t - h + eps) - 2 * q_at(t - h) + q_at(t - h - eps)) / eps**2
    np.testing.assert_allclose(qc_dot, d1, rtol=GEOMETRIC_FEEDFORWARD_RTOL)
    np.testing.assert_allclose(qc_ddot, d2, rtol=GEOMETRIC_FEEDFORWARD_RTOL, atol=1e-9)
    # and udaan's thrust differs from ours by exactly the feed-forward term F_ff
    y = _random_states(1, seed=3)[0]
    ref = helix.reference(t)
    theirs = _udaan(P, GAINS, ref).compute(0.0, _udaan_state(y, P.l))
    x_l, v_l, q, qd = load_state(y, P.l)
    e_x = x_l - (np.array(ref.position) - (0, 0, P.l))
    args = (e_x, v_l - np.array(ref.velocity), np.array(ref.acceleration), q, qd)
    with_ff, _ = thrust_vector(*args, qc_dot, qc_ddot, GAINS, P)
    without_ff, _ = thrust_vector(*args, np.zeros(3), np.zeros(3), GAINS, P)
    np.testing.assert_allclose(without_ff, theirs, atol=GEOMETRIC_UDAAN_ATOL)
    assert np.linalg.norm(with_ff - without_ff) > 1e-4  # the feed-forward is really there


def test_swing_energy_decays_at_hover():
    """Closed loop: an initial 15 deg swing is damped (the load-attitude loop removes energy)."""
    scenario = slungload.load_scenario(
        "paper",
        overrides={
            "duration": 5.0,
            "trajectory": {"kind": "hover", "position": [0.0, 0.0, 3.0]},
            "initial": {"z": 3.0, "alpha_deg": 15.0, "beta_deg": -10.0},
        },
    )
    result = slungload.simulate(scenario, controller=GeometricController.from_scenario(scenario))
    assert result.status.value == "completed"
    states = result.data[:, :16]
    energy = swing_energy(states, scenario.plant.params())
    assert energy[-1] < 0.01 * energy[0]


def test_bad_gains():
    with pytest.raises(ConfigError, match="allowed"):
        GeometricController(law_gains={"kz": 1.0})
    with pytest.raises(ConfigError, match="> 0"):
        GeometricGains(kq=-1.0)
