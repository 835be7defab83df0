"""Linear MPC (OSQP) against the discrete LQR (DARE) and its constraints in closed loop.

References: with the constraints inactive and the DARE solution as terminal cost,
the QP's first move is exactly the discrete LQR move ``-K x0`` for any horizon
(python-control's ``dlqr`` gives ``K``); and on the nonlinear plant, a 2 m step
that swings the load past the bound without constraints stays within it with them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import slungload
from slungload.control.baselines import translation_model, zoh
from slungload.control.interface import ReferencePoint
from slungload.control.mpc import MPCController, disturbance_gains, disturbance_observer
from slungload.errors import ConfigError
from tests.tolerances import MPC_DARE_RTOL, MPC_QP_FEASIBILITY_ATOL, MPC_SWING_BOUND_RTOL

control = pytest.importorskip("control")
pytest.importorskip("osqp")

HOVER_REF = ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)


def _small_states(n, seed):
    rng = np.random.default_rng(seed)
    ys = np.zeros((n, 16))
    ys[:, 2] = 3.0
    idx = [0, 1, 2, 6, 7, 8, 9, 10, 14, 15]
    ys[:, idx] += rng.normal(
        0, [0.02, 0.02, 0.02, 0.005, 0.005, 0.02, 0.02, 0.02, 0.01, 0.01], (n, 10)
    )
    return ys


@pytest.mark.parametrize("lag", [0.0, None])
@pytest.mark.parametrize("horizon", [5, 40])
def test_first_move_is_the_dare_gains_when_constraints_are_inactive(lag, horizon):
    ctrl = MPCController(horizon=horizon, lag=lag)
    # the design model against an independent discretisation: python-control's c2d (ZOH)
    if lag == 0.0:
        A, B = translation_model(ctrl.params)
        sysd = control.c2d(control.ss(A, B, np.eye(10), np.zeros((10, 3))), ctrl.mpc_period)
        np.testing.assert_allclose(ctrl.Ad, sysd.A, atol=1e-12)
        np.testing.assert_allclose(ctrl.Bd, sysd.B, atol=1e-12)
    K, _, _ = control.dlqr(ctrl.Ad, ctrl.Bd, ctrl.Q, ctrl.R)
    ctrl.reset()
    ctrl.update(0.0, _small_states(1, 0)[0], HOVER_REF)  # starts the force estimate
    for y in _small_states(6, seed=1):
        du = ctrl.first_move(y, HOVER_REF)
        x0, _ = ctrl.error_state(y, HOVER_REF)
        expect = -(K @ x0)
        assert np.abs(du - expect).max() <= MPC_DARE_RTOL * np.abs(expect).max()
    assert set(ctrl.status_counts) == {"solved"}


STEP = {
    "duration": 8.0,
    "trajectory": {"kind": "step", "start": [0, 0, 3], "end": [2, 0, 3], "t_step": 0.5},
    "initial": {"z": 3.0},
}


class _Moves:
    """Records the QP's force moves of an MPC controller (N, deviation from feed-forward)."""

    def __init__(self, inner):
        self.inner, self.inner_period, self.moves = inner, inner.inner_period, []

    def reset(self):
        self.inner.reset()
        self.moves = []

    def update(self, t, y, ref):
        u = self.inner.update(t, y, ref)
        if round(t / self.inner_period) % self.inner._every == 0:
            self.moves.append(self.inner.last_move.copy())
        return u


def _run(constrained: bool, swing_max_deg: float, tilt_max_deg: float = 35.0):
    scenario = slungload.load_scenario(
        "paper", overrides={**STEP, "limits": {"tilt_max_deg": tilt_max_deg}}
    )
    ctrl = MPCController.from_scenario(
        scenario, constrained=constrained, swing_max_deg=swing_max_deg
    )
    rec = _Moves(ctrl)
    result = slungload.simulate(scenario, controller=rec)
    assert result.status.value == "completed"
    return result, np.array(rec.moves), ctrl


@pytest.mark.slow
def test_swing_and_tilt_bounds_hold_in_closed_loop():
    bound = 3.0  # deg
    free, free_moves, ctrl = _run(False, bound, tilt_max_deg=6.0)
    held, held_moves, _ = _run(True, bound, tilt_max_deg=6.0)
    peak_free = math.degrees(np.abs(free.columns(["alpha", "beta"])).max())
    peak_held = math.degrees(np.abs(held.columns(["alpha", "beta"])).max())
    assert peak_free > 2.0 * bound  # the manoeuvre violates the bound unconstrained
    assert peak_held <= bound * (1.0 + MPC_SWING_BOUND_RTOL)
    # tilt: the QP's moves keep the horizontal force inside the square of the cone
    p = ctrl.params
    c = math.tan(math.radians(6.0)) / math.sqrt(2.0)
    fz = (p.M + p.m) * p.g + held_moves[:, 2]
    excess = np.abs(held_moves[:, :2]) - c * fz[:, None]
    assert excess.max() <= MPC_QP_FEASIBILITY_ATOL
    fz_free = (p.M + p.m) * p.g + free_moves[:, 2]
    assert (np.abs(free_moves[:, :2]) - c * fz_free[:, None]).max() > 0.5  # N: violated


def _observer_step(errors, period, tau, force=0.7, impulse=0.3):
    """The observer's errors ``(p_hat - p, d_hat - d)`` one period on, of a true momentum
    gaining ``impulse + Ts force`` (N s)."""
    p = np.array([2.0, 0.0])
    p_hat, d_hat = p + errors[0], np.array([force + errors[1], 0.0])
    p_next = p + impulse + period * force
    disturbance_observer(
        d_hat, p_hat, p_next, np.array([impulse, 0.0]), period, disturbance_gains(period, tau)
    )
    return np.array([p_hat[0] - p_next[0], d_hat[0] - force])


@pytest.mark.parametrize(("period", "tau"), [(0.05, 0.5), (0.05, 0.05), (0.02, 1.0)])
def test_the_disturbance_observer_has_both_error_poles_at_exp_minus_ts_over_tau(period, tau):
    """The observer's error map, probed on its two basis errors: trace 2a, determinant a^2."""
    a = math.exp(-period / tau)
    step = np.column_stack([_observer_step(e, period, tau) for e in ((1.0, 0.0), (0.0, 1.0))])
    assert np.trace(step) == pytest.approx(2.0 * a, rel=1e-12)
    assert np.linalg.det(step) == pytest.approx(a * a, rel=1e-9)
    # affine only through the errors: with none, none appear (the force is met exactly)
    np.testing.assert_allclose(_observer_step((0.0, 0.0), period, tau), 0.0, atol=1e-15)


def test_bad_mpc_options():
    with pytest.raises(ConfigError, match="disturbance_time_constant"):
        MPCController(disturbance_time_constant=0.01)
    with pytest.raises(ConfigError, match="horizon"):
        MPCController(horizon=0)
    with pytest.raises(ConfigError, match="whole multiple"):
        MPCController(mpc_period=0.0015)
    with pytest.raises(ConfigError, match="allowed"):
        MPCController(weights={"swingg": 1.0})


def test_zoh_of_a_double_integrator():
    Ad, Bd = zoh(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), 0.1)
    np.testing.assert_allclose(Ad, [[1.0, 0.1], [0.0, 1.0]], atol=1e-15)
    np.testing.assert_allclose(Bd, [[0.005], [0.1]], atol=1e-15)
