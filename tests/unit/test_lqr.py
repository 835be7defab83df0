"""LQI at hover against python-control: linearisation, gain, closed-loop poles; yaw symmetry.

References: python-control's ``linearize`` of our ``nlsys``, its ``lqr`` on the same
matrices and its ``feedback`` of the plant with the gain; and the rotational symmetry
of the physics about z (a yawed copy of a state must get the same thrust and the
same body moments).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.control.lqr import LQIController, LQIWeights, augmented_hover_model, lqi_design
from slungload.errors import ConfigError
from slungload.model import Params, dynamics
from slungload.sim.trajectories import ReferencePoint
from tests.tolerances import (
    BASELINE_JACOBIAN_ATOL,
    BASELINE_POLES_ATOL,
    BASELINE_RICCATI_RTOL,
    PYTHON_CONTROL_LINEARIZE_EPS,
)

control = pytest.importorskip("control")

PARAMS = [
    pytest.param(Params(), id="table-1"),
    pytest.param(Params(M=1.0, m=0.5, l=1.0), id="heavy-load-long-cable"),
]


def _linearised_by_python_control(p: Params):
    plant = control.nlsys(
        lambda t, x, u, params: dynamics(t, x, u, params),
        None,
        states=16,
        inputs=4,
        outputs=16,
        params=p.to_dict(),
    )
    u0 = [p.hover_thrust, 0.0, 0.0, 0.0]
    lin = plant.linearize(np.zeros(16), u0, eps=PYTHON_CONTROL_LINEARIZE_EPS)
    A = np.zeros((20, 20))
    A[:16, :16] = lin.A
    A[16, 0] = A[17, 1] = A[18, 2] = A[19, 5] = 1.0  # integrators of x, y, z, psi
    B = np.zeros((20, 4))
    B[:16] = lin.B
    return A, B


@pytest.mark.parametrize("p", PARAMS)
def test_design_model_is_python_controls_linearisation(p):
    A, B = augmented_hover_model(p)
    A_ref, B_ref = _linearised_by_python_control(p)
    np.testing.assert_allclose(A, A_ref, rtol=0, atol=BASELINE_JACOBIAN_ATOL)
    np.testing.assert_allclose(B, B_ref, rtol=0, atol=BASELINE_JACOBIAN_ATOL)


@pytest.mark.parametrize("p", PARAMS)
def test_gain_is_python_controls_lqr(p):
    design = lqi_design(p)
    K_ref, _, _ = control.lqr(design.A, design.B, design.Q, design.R)
    scale = np.abs(K_ref).max()
    np.testing.assert_allclose(design.K, K_ref, rtol=0, atol=BASELINE_RICCATI_RTOL * scale)


@pytest.mark.parametrize("p", PARAMS)
def test_closed_loop_poles_are_python_controls_feedback(p):
    design = lqi_design(p)
    plant = control.ss(design.A, design.B, np.eye(20), np.zeros((20, 4)))
    loop = control.feedback(plant, control.ss([], [], [], design.K))
    ours = np.sort_complex(design.closed_loop_poles())
    ref = np.sort_complex(loop.poles())
    np.testing.assert_allclose(ours, ref, atol=BASELINE_POLES_ATOL)
    assert ours.real.max() < 0.0


def _state(psi: float, dx: float, dy: float, beta: float, alpha: float) -> np.ndarray:
    """A state at yaw psi whose horizontal offsets are the heading-frame ones rotated by psi."""
    c, s = math.cos(psi), math.sin(psi)
    x = np.zeros(16)
    x[0], x[1] = c * dx - s * dy, s * dx + c * dy
    x[2] = 3.1
    x[3], x[4], x[5] = 0.02, -0.03, psi
    # load offset (beta, -alpha) rotates like a vector
    x[7], x[6] = c * beta - s * (-alpha), -(s * beta + c * (-alpha))
    x[8], x[9] = c * 0.1 - s * 0.2, s * 0.1 + c * 0.2
    return x


@pytest.mark.parametrize("psi", [0.7, -2.0, math.pi])
def test_yawed_copy_of_a_state_gets_the_same_command(psi):
    ctrl = LQIController()
    ref0 = ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
    refp = ref0._replace(yaw=psi)
    ctrl.reset()
    u0 = ctrl.update(0.0, _state(0.0, 0.3, -0.2, 0.05, -0.04), ref0)
    ctrl.reset()
    up = ctrl.update(0.0, _state(psi, 0.3, -0.2, 0.05, -0.04), refp)
    np.testing.assert_allclose(up, u0, rtol=1e-12, atol=1e-12)


def test_bad_weights_name_the_field():
    with pytest.raises(ConfigError, match="swing"):
        LQIWeights(swing=-1.0)
    with pytest.raises(ConfigError, match="allowed"):
        LQIController(weights={"swng": 1.0})
