"""The full plant with every option off is the paper's model; options are validated."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.model import Params, dynamics_with_forces, load_position, load_velocity
from slungload.model.aero import AirParams
from slungload.model.cable import CableParams
from slungload.model.dynamics import rk4_kernel, rk4_work
from slungload.model.plant import (
    ILOAD,
    ILOADV,
    TAUT,
    PlantOptions,
    plant_derivative,
    plant_state,
    plant_step,
)
from slungload.model.rotors import RotorParams
from tests.tolerances import PLANT_OFF_ATOL

OFF = [PlantOptions(), PlantOptions(attitude="paper", cable=CableParams(model="taut"))]
PARAMS = [Params(), Params(M=1.2, m=0.5, l=0.8, Ix=0.02, Iy=0.025, Iz=0.05)]


def _random_state(rng: np.random.Generator) -> np.ndarray:
    x = rng.uniform(-1, 1, 16)
    x[6:8] = rng.uniform(-1.2, 1.2, 2)
    x[14:16] = rng.uniform(-3, 3, 2)
    return x


@pytest.mark.parametrize("opts", OFF)
@pytest.mark.parametrize("p", PARAMS)
def test_derivative_is_todays_model(opts, p):
    rng = np.random.default_rng(11)
    pk = opts.packed(p)
    dx, U, F, acc = np.empty(26), np.empty(4), np.empty(6), np.empty(6)
    for _ in range(200):
        x = _random_state(rng)
        u = rng.uniform(-5, 25, 4)
        ext = np.r_[rng.uniform(-3, 3, 6), 0.0, 0.0, 0.0]
        s, mode = plant_state(x, p)
        plant_derivative(pk, mode, u, np.zeros(4), ext, s, dx, U, F, acc)
        ref = dynamics_with_forces(0.0, x, u, tuple(ext[:3]), tuple(ext[3:6]), p)
        np.testing.assert_allclose(dx[:16], ref, rtol=0, atol=PLANT_OFF_ATOL)
        np.testing.assert_array_equal(dx[16:], 0.0)


@pytest.mark.parametrize("opts", OFF)
def test_trajectory_is_todays_model(opts):
    """2 s of RK4 at 1 ms with time-varying input and forces, against the paper plant's RK4 step."""
    p = Params()
    x = np.zeros(16)
    x[6:8], x[14:16] = (0.4, -0.3), (1.0, -0.5)
    s, mode = plant_state(x, p)
    pk = opts.packed(p)
    ev = np.zeros((4, 4))
    work = rk4_work()
    dt = 1e-3
    for k in range(2000):
        t = k * dt
        u = np.array([p.hover_thrust + math.sin(3 * t), 0.1 * math.cos(t), -0.05, 0.02])
        ext = np.array([0.5 * math.sin(t), -0.3, 0.2, 0.1, 0.0, -0.05 * math.cos(2 * t), 0, 0, 0])
        mode, n = plant_step(pk, mode, u, ext, s, t, dt, ev)
        assert mode == TAUT and n == 0
        rk4_kernel(p.packed(), u, ext[:6].copy(), x, dt, work)
    np.testing.assert_allclose(s[:16], x, rtol=0, atol=PLANT_OFF_ATOL)
    # the load slots follow the swing angles (the paper's kinematics)
    np.testing.assert_allclose(s[ILOAD : ILOAD + 3], load_position(x, p), atol=PLANT_OFF_ATOL)
    np.testing.assert_allclose(s[ILOADV : ILOADV + 3], load_velocity(x, p), atol=PLANT_OFF_ATOL)


def test_all_options_on_hover_is_an_equilibrium():
    """Rigid body, rotors at their hover speed, still air: the hover state stays put."""
    p = Params()
    rot = RotorParams()
    opts = PlantOptions("rigid-body", rot, AirParams(), CableParams())
    w = math.sqrt(p.hover_thrust / 4 / rot.k_f)
    s, mode = plant_state(np.zeros(16), p, rotor_speed=(w, w, w, w))
    s0 = s.copy()
    pk = opts.packed(p)
    ev = np.zeros((4, 4))
    u = np.array([p.hover_thrust, 0.0, 0.0, 0.0])
    for k in range(1000):
        mode, n = plant_step(pk, mode, u, np.zeros(9), s, k * 1e-3, 1e-3, ev)
        assert n == 0
    np.testing.assert_allclose(s, s0, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"attitude": "euler"}, "attitude"),
        ({"rotors": {"k_f": 1e-5}}, "rotors"),
        ({"air": 1.0}, "air"),
    ],
)
def test_options_validated(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PlantOptions(**kwargs)


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (RotorParams, {"layout": "h"}, "layout"),
        (RotorParams, {"k_f": -1.0}, "k_f"),
        (RotorParams, {"time_constant": 0.0}, "time_constant"),
        (AirParams, {"rho": -1.0}, "rho"),
        (AirParams, {"wind": (1.0, 2.0)}, "wind"),
        (AirParams, {"load_area": math.nan}, "load_area"),
    ],
)
def test_parameter_bundles_validated(cls, kwargs, match):
    with pytest.raises(ValueError, match=match):
        cls(**kwargs)


def test_bad_shapes_and_states_rejected():
    p = Params()
    s, mode = plant_state(np.zeros(16), p)
    pk = PlantOptions().packed(p)
    with pytest.raises(ValueError, match="ext 9"):
        plant_step(pk, mode, np.zeros(4), np.zeros(6), s, 0.0, 1e-3, np.zeros((1, 4)))
    with pytest.raises(ValueError, match="cable length"):
        plant_state(np.zeros(16), p, load=((0.0, 0.0, -0.31), (0.0, 0.0, 0.0)))
    with pytest.raises(ValueError, match="max_events_per_step"):
        CableParams(max_events_per_step=0)
