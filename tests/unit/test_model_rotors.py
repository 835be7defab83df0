"""Rotors and mixer: hover speeds by hand, the allocation by geometry, saturation priority."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slungload.model import Params
from slungload.model.plant import PlantOptions, plant_state, plant_step
from slungload.model.rotors import RotorParams, mix, rotor_wrench, speed_command
from tests.tolerances import MIXER_ATOL, MOTOR_LAG_GAP_RTOL

P = Params()
ROT = RotorParams()
MIXER = np.linalg.inv(ROT.allocation(P.L))


def _mix(u, rot: RotorParams = ROT) -> tuple[np.ndarray, np.ndarray]:
    """Rotor thrusts (N) for command u, and the wrench (U1..U4) they produce."""
    pk = rot.packed(P.L)
    f = np.empty(4)
    mix(pk, np.asarray(u, dtype=float), f)
    return f, rot.allocation(P.L) @ f


def test_hover_rotor_speeds_by_hand():
    f, _wrench = _mix([P.hover_thrust, 0, 0, 0])
    np.testing.assert_allclose(f, 2.0 * 9.81 / 4, rtol=0, atol=MIXER_ATOL)
    speed = np.empty(4)
    speed_command(ROT.packed(P.L), f, speed)
    # sqrt((M + m) g / (4 k_f)) = sqrt(19.62 / 4e-5) = 700.357 rad/s
    np.testing.assert_allclose(speed, math.sqrt(19.62 / 4e-5), rtol=1e-15)
    np.testing.assert_array_equal(ROT.speeds_for([P.hover_thrust, 0, 0, 0], P.L), speed)
    assert abs(speed[0] - 700.357) < 1e-3
    U = np.empty(4)
    rotor_wrench(ROT.packed(P.L), speed, U)
    np.testing.assert_allclose(U, [P.hover_thrust, 0, 0, 0], atol=MIXER_ATOL)


@pytest.mark.parametrize("layout", ["x", "+"])
def test_allocation_from_geometry(layout):
    """Each column is a rotor: thrust 1 N at L (cos a, sin a, 0), torque r x f."""
    rot = RotorParams(layout=layout)
    A = rot.allocation(P.L)
    angles = {"x": np.radians([45, 135, 225, 315]), "+": np.radians([0, 90, 180, 270])}[layout]
    for i, a in enumerate(angles):
        r = P.L * np.array([math.cos(a), math.sin(a), 0.0])
        torque = np.cross(r, [0.0, 0.0, 1.0])
        # drag torque -s_i k_m w^2 about z, per unit thrust: -s_i k_m / k_f
        torque[2] = -(1.0 if i % 2 == 0 else -1.0) * rot.k_m / rot.k_f
        np.testing.assert_allclose(A[:, i], [1.0, *(torque / P.L)], atol=1e-15)


@given(st.floats(0, 39), st.floats(-3, 3), st.floats(-3, 3), st.floats(-0.5, 0.5))
@settings(max_examples=200, deadline=None)
def test_mixer_properties(U1, U2, U3, U4):
    """Every thrust in [0, T_max]; a command that fits passes through exactly."""
    f, wrench = _mix([U1, U2, U3, U4])
    assert np.all(f >= 0.0) and np.all(f <= ROT.thrust_max)
    raw = MIXER @ np.array([U1, U2, U3, U4])
    if np.all(raw >= 0) and np.all(raw <= ROT.thrust_max):
        np.testing.assert_allclose(wrench, [U1, U2, U3, U4], atol=MIXER_ATOL)
    else:
        # roll and pitch first: kept whole whenever their spread alone fits
        drp = MIXER[:, 1:3] @ np.array([U2, U3])
        if np.ptp(drp) <= ROT.thrust_max:
            np.testing.assert_allclose(wrench[1:3], [U2, U3], atol=MIXER_ATOL)


def test_saturated_thrust_yields_before_roll_pitch():
    """Near full thrust a roll command is kept whole and the total thrust gives way."""
    u = [38.0, 2.0, 0.0, 0.0]  # 4 T_max = 39.24 N
    f, wrench = _mix(u)
    np.testing.assert_allclose(wrench[1:], u[1:], atol=MIXER_ATOL)
    assert wrench[0] < u[0]
    # by hand: the largest collective that keeps the top rotor at T_max
    drp = MIXER[:, 1:3] @ np.array(u[1:3])
    np.testing.assert_allclose(wrench[0], 4 * (ROT.thrust_max - drp.max()), atol=MIXER_ATOL)
    assert np.isclose(f.max(), ROT.thrust_max, rtol=0, atol=MIXER_ATOL)


def test_yaw_yields_before_thrust_and_roll_pitch():
    """With yaw added to the same saturated command, yaw is what is cut."""
    _f0, w0 = _mix([38.0, 2.0, 0.0, 0.0])
    f, wrench = _mix([38.0, 2.0, 0.0, 0.1])
    np.testing.assert_allclose(wrench[:3], w0[:3], atol=MIXER_ATOL)  # thrust, roll, pitch
    assert 0.0 <= wrench[3] < 0.1
    u = [P.hover_thrust, 1.5, 1.0, 50.0]  # at hover: thrust and tilt fit, yaw does not
    f, wrench = _mix(u)
    np.testing.assert_allclose(wrench[:3], u[:3], atol=MIXER_ATOL)
    assert 0 < wrench[3] < u[3]
    # yaw used all the room it had: some rotor sits at a bound
    assert np.isclose(f.min(), 0.0, atol=MIXER_ATOL) or np.isclose(
        f.max(), ROT.thrust_max, atol=MIXER_ATOL
    )


def test_zero_thrust_keeps_attitude_by_raising_collective():
    f, wrench = _mix([0.0, 1.0, -0.5, 0.0])
    np.testing.assert_allclose(wrench[1:], [1.0, -0.5, 0.0], atol=MIXER_ATOL)
    assert np.isclose(f.min(), 0.0, atol=MIXER_ATOL) and wrench[0] > 0


def test_roll_pitch_too_large_scaled_keeping_direction():
    u = [P.hover_thrust, 40.0, -30.0, 1.0]
    f, wrench = _mix(u)
    assert wrench[3] == pytest.approx(0.0, abs=MIXER_ATOL)  # no room left for yaw
    np.testing.assert_allclose(wrench[1] / wrench[2], 40.0 / -30.0, rtol=1e-12)
    assert np.isclose(np.ptp(f), ROT.thrust_max, atol=MIXER_ATOL)


def test_first_order_motor_step_response():
    """w(t) = w_c + (w_0 - w_c) exp(-t / tau) from rest to the hover command."""
    opts = PlantOptions(rotors=ROT)
    pk = opts.packed(P)
    s, mode = plant_state(np.zeros(16), P, rotor_speed=(300.0, 300.0, 300.0, 300.0))
    u = np.array([P.hover_thrust, 0.0, 0.0, 0.0])
    w_c = math.sqrt(P.hover_thrust / 4 / ROT.k_f)
    ev, ext = np.zeros((1, 4)), np.zeros(9)
    dt = 1e-3
    for k in range(200):
        mode, _ = plant_step(pk, mode, u, ext, s, k * dt, dt, ev)
        expected = w_c + (300.0 - w_c) * math.exp(-(k + 1) * dt / ROT.time_constant)
        np.testing.assert_allclose(
            s[16:20], expected, rtol=0, atol=MOTOR_LAG_GAP_RTOL * abs(300.0 - w_c)
        )
