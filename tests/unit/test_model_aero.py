"""Air drag and wind against analytic solutions: tanh fall, terminal velocity, decay."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.model import Params
from slungload.model.aero import AirParams, drag_force
from slungload.model.cable import CableParams
from slungload.model.plant import ILOAD, ILOADV, SLACK, PlantOptions, plant_state, plant_step
from tests.tolerances import ANALYTIC_ODE_RTOL

DT = 1e-3
LONG = 1.0e4  # m: a cable so long the load stays in free flight


def _fly(
    p: Params, air: AirParams, uav_vel, load_pos, load_vel, duration: float, gust=(0, 0, 0)
) -> np.ndarray:
    """UAV (no thrust) and a load in free flight with drag; states every step, (N, 26)."""
    opts = PlantOptions(air=air, cable=CableParams())
    pk = opts.packed(p)
    x = np.zeros(16)
    x[8:11] = uav_vel
    s, mode = plant_state(x, p, load=(load_pos, load_vel))
    ev, u, ext = np.zeros((2, 4)), np.zeros(4), np.r_[np.zeros(6), gust]
    out = [s.copy()]
    for k in range(round(duration / DT)):
        mode, n = plant_step(pk, mode, u, ext, s, k * DT, DT, ev)
        assert mode == SLACK and n == 0
        out.append(s.copy())
    return np.array(out)


def test_drag_law_by_hand():
    # v_rel = (3, 4, 0) - (-1, 1, 0) = (4, 3, 0), |v_rel| = 5
    f = drag_force(3.0, 4.0, 0.0, -1.0, 1.0, 0.0, 0.2, 0.03)
    np.testing.assert_allclose(f, [-(0.2 + 0.15) * 4, -(0.2 + 0.15) * 3, 0.0], rtol=1e-15)
    assert AirParams().load_drag_quadratic == pytest.approx(0.5 * 1.225 * 1.05 * 0.01)


def test_load_falls_as_tanh_to_terminal_velocity():
    """m v' = -m g + k v^2: v = -v_t tanh(g t / v_t), z = z0 - v_t^2 / g ln cosh(g t / v_t)."""
    p = Params(l=LONG)
    air = AirParams()
    k, m, g = air.load_drag_quadratic, p.m, p.g
    v_t = math.sqrt(m * g / k)
    S = _fly(p, air, (0, 0, 0), (0.0, 0.0, -1.0), (0.0, 0.0, 0.0), 30.0)
    t = np.arange(S.shape[0]) * DT
    tau = g * t / v_t
    np.testing.assert_allclose(
        S[:, ILOADV + 2], -v_t * np.tanh(tau), rtol=0, atol=ANALYTIC_ODE_RTOL * v_t
    )
    z = -1.0 - v_t**2 / g * np.log(np.cosh(tau))
    np.testing.assert_allclose(S[:, ILOAD + 2], z, rtol=0, atol=ANALYTIC_ODE_RTOL * abs(z[-1]))
    # terminal velocity sqrt(m g / k) = 17.47 m/s reached (tanh(16.8) = 1 - 5e-15)
    assert S[-1, ILOADV + 2] == pytest.approx(-v_t, rel=ANALYTIC_ODE_RTOL)
    assert v_t == pytest.approx(17.47, abs=0.01)


def test_uav_linear_plus_quadratic_decay():
    """M v' = -(c1 + c2 v) v, g = 0: v = a v0 / ((a + b v0) e^(a t) - b v0), a = c1/M, b = c2/M."""
    p = Params(l=LONG, g=0.0)
    air = AirParams()
    v0 = 6.0
    S = _fly(p, air, (v0 * 0.6, -v0 * 0.8, 0.0), (0, 0, -1.0), (0, 0, 0), 5.0)
    t = np.arange(S.shape[0]) * DT
    a, b = air.uav_drag_linear / p.M, air.uav_drag_quadratic / p.M
    v = a * v0 / ((a + b * v0) * np.exp(a * t) - b * v0)
    np.testing.assert_allclose(S[:, 8], 0.6 * v, rtol=ANALYTIC_ODE_RTOL)
    np.testing.assert_allclose(S[:, 9], -0.8 * v, rtol=ANALYTIC_ODE_RTOL)
    assert v[-1] < 0.6 * v0  # the run shows the decay, not just its start


def test_load_in_wind_picks_up_the_wind_speed():
    """Relative velocity u = v - w decays as u0 / (1 + k |u0| t / m) (g = 0)."""
    p = Params(l=LONG, g=0.0)
    wind = (4.0, -3.0, 0.0)
    air = AirParams(wind=wind)
    k = air.load_drag_quadratic
    S = _fly(p, air, (0, 0, 0), (0, 0, -1.0), (0, 0, 0), 20.0)
    t = np.arange(S.shape[0]) * DT
    u0 = -np.array(wind)
    u = u0[None, :] / (1.0 + k * np.linalg.norm(u0) * t[:, None] / p.m)
    np.testing.assert_allclose(
        S[:, ILOADV : ILOADV + 3], np.array(wind) + u, rtol=0, atol=ANALYTIC_ODE_RTOL * 5.0
    )


def test_gust_velocity_adds_to_the_wind():
    """The gust slot of ``ext`` is air velocity: a 'gust' equal to the wind flies the same."""
    p = Params(l=LONG)
    wind = (3.0, 1.0, -0.5)
    a = _fly(p, AirParams(wind=wind), (1, 0, 0), (0, 0, -1.0), (0, 2, 0), 2.0)
    b = _fly(p, AirParams(), (1, 0, 0), (0, 0, -1.0), (0, 2, 0), 2.0, gust=wind)
    np.testing.assert_array_equal(a, b)
