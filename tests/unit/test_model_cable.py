"""The hybrid cable: free flight, located switches, the snap's momentum and energy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from slungload.model import Params, cable_direction, load_velocity
from slungload.model.cable import (
    CableParams,
    cable_kinematics,
    snap_impulse,
    swing_from_relative,
)
from slungload.model.plant import (
    EVENT_SLACK,
    EVENT_SNAP,
    ILOAD,
    ILOADV,
    SLACK,
    TAUT,
    PlantOptions,
    plant_momentum,
    plant_state,
    plant_step,
)
from tests.tolerances import (
    EVENT_TIME_ATOL,
    MODEL_SYMBOLIC_ATOL,
    SNAP_ENERGY_ATOL,
    SNAP_MOMENTUM_ATOL,
)

DT = 1e-3
P = Params()


def _kinetic(s: np.ndarray, p: Params) -> float:
    v, vl = s[8:11], s[ILOADV : ILOADV + 3]
    return 0.5 * p.M * v @ v + 0.5 * p.m * vl @ vl


def _run(p, opts, s, mode, duration, ext=(0,) * 9, u=(0, 0, 0, 0)):
    pk = opts.packed(p)
    ev = np.zeros((8, 4))
    u, ext = np.asarray(u, dtype=float), np.asarray(ext, dtype=float)
    states, modes, events = [s.copy()], [mode], []
    for k in range(round(duration / DT)):
        before = s.copy()
        mode, n = plant_step(pk, mode, u, ext, s, k * DT, DT, ev)
        events.extend((k, before, row.copy()) for row in ev[:n])
        states.append(s.copy())
        modes.append(mode)
    return np.array(states), np.array(modes), events


def test_swing_coordinates_round_trip():
    rng = np.random.default_rng(7)
    for _ in range(50):
        x = np.zeros(16)
        x[6:8] = rng.uniform(-1.4, 1.4, 2)
        x[14:16] = rng.uniform(-3, 3, 2)
        rho = 0.7 * cable_direction(x[6], x[7])
        rho_dot = load_velocity(x, {"l": 0.7}) + rng.uniform(-2, 2) * rho  # add a radial part
        nd = load_velocity(x, {"l": 1.0}) - x[8:11]  # l = 1: the rate of n itself
        np.testing.assert_allclose(
            cable_kinematics(x[6], x[7], x[14], x[15]),
            [*cable_direction(x[6], x[7]), *nd],
            atol=MODEL_SYMBOLIC_ATOL,
        )
        got = swing_from_relative(*rho, *rho_dot)
        np.testing.assert_allclose(got, [x[6], x[7], x[14], x[15]], atol=MODEL_SYMBOLIC_ATOL)


def test_free_flight_parabola_and_analytic_snap_time():
    """UAV and load both in free fall: parabolas, and a straight relative line meeting |rho| = l."""
    x = np.zeros(16)
    x[0:3] = (0.3, -0.2, 5.0)
    x[8:11] = (1.0, 0.5, 2.0)
    rho0 = np.array([0.05, 0.1, -0.1])
    vrel = np.array([0.8, -0.5, -1.2])
    load0, vload0 = x[0:3] + rho0, x[8:11] + vrel
    s, mode = plant_state(x, P, load=(load0, vload0))
    assert mode == SLACK
    # |rho0 + vrel t| = l
    a, b, c = vrel @ vrel, 2 * rho0 @ vrel, rho0 @ rho0 - P.l**2
    t_snap = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    S, modes, events = _run(P, PlantOptions(cable=CableParams()), s, mode, 0.4)
    t = np.arange(S.shape[0]) * DT
    before = t < t_snap
    g = np.array([0.0, 0.0, -P.g])
    parabola = load0 + vload0 * t[:, None] + 0.5 * g * t[:, None] ** 2
    np.testing.assert_allclose(S[before, ILOAD : ILOAD + 3], parabola[before], atol=1e-12)
    uav = x[0:3] + x[8:11] * t[:, None] + 0.5 * g * t[:, None] ** 2
    np.testing.assert_allclose(S[before, 0:3], uav[before], atol=1e-12)
    assert events and events[0][2][1] == EVENT_SNAP
    assert abs(events[0][2][0] - t_snap) < EVENT_TIME_ATOL
    assert modes[-1] == TAUT  # plastic by default: caught


@pytest.mark.parametrize("e", [0.0, 0.3, 1.0])
def test_snap_conserves_momentum_and_loses_energy_as_e_says(e):
    p = Params(g=0.0)
    x = np.zeros(16)
    x[8:11] = (0.2, -0.1, 0.05)
    rho0 = np.array([0.02, -0.03, -0.05])
    vrel = np.array([1.5, -2.0, -0.7])
    s, mode = plant_state(x, p, load=(x[0:3] + rho0, x[8:11] + vrel))
    a, b, c = vrel @ vrel, 2 * rho0 @ vrel, rho0 @ rho0 - p.l**2
    t_snap = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    n = (rho0 + vrel * t_snap) / p.l
    v_n = n @ vrel
    mu = p.M * p.m / (p.M + p.m)
    opts = PlantOptions(cable=CableParams(restitution=e))
    S, modes, events = _run(p, opts, s, mode, 0.25)
    k, before, row = events[0]
    after = S[k + 1]
    assert row[1] == EVENT_SNAP and abs(row[0] - t_snap) < EVENT_TIME_ATOL
    np.testing.assert_allclose(row[3], v_n, rtol=1e-9)  # located 1e-9 s in: same speed
    np.testing.assert_allclose(row[2], (1 + e) * mu * v_n, rtol=1e-9)
    np.testing.assert_allclose(
        plant_momentum(after, p), plant_momentum(before, p), rtol=0, atol=SNAP_MOMENTUM_ATOL
    )
    lost = _kinetic(before, p) - _kinetic(after, p)
    assert lost == pytest.approx(0.5 * (1 - e * e) * mu * row[3] ** 2, abs=SNAP_ENERGY_ATOL)
    # and through the whole run (no external force): momentum stays the initial one
    np.testing.assert_allclose(
        plant_momentum(S, p), np.broadcast_to(plant_momentum(S[0], p), (S.shape[0], 3)),
        rtol=0, atol=SNAP_MOMENTUM_ATOL,
    )  # fmt: skip
    assert modes[k + 1] == (TAUT if e == 0.0 else SLACK)


@given(st.floats(0.1, 10), st.floats(0.01, 5), st.floats(0.01, 5), st.floats(0, 1))
@settings(max_examples=100, deadline=None)
def test_snap_impulse_restitution_law(v_n, M, m, e):
    J = snap_impulse(v_n, M, m, e)
    # the separation speed after the impulses +J n on the UAV, -J n on the load
    assert v_n - J / m - J / M == pytest.approx(-e * v_n, abs=1e-12 * v_n)


def test_taut_to_slack_at_the_pendulum_angle():
    """Relative pendulum in g_eff = F/M: T = 0 where cos a = (2 g_eff - l w0^2) / (3 g_eff)."""
    F = P.hover_thrust
    g_eff = F / P.M
    w0 = math.sqrt(3.5 * g_eff / P.l)  # l w0^2 / g_eff = 3.5: slack at 120 deg
    x = np.zeros(16)
    x[14] = w0
    s, mode = plant_state(x, P)
    opts = PlantOptions(cable=CableParams())
    S, modes, events = _run(P, opts, s, mode, 0.5, ext=(0, 0, F, 0, 0, 0, 0, 0, 0))
    k, _, row = events[0]
    assert row[1] == EVENT_SLACK
    alpha_s = math.acos((2 - 3.5) / 3)
    # the time to reach alpha_s: quadrature of dt = da / alpha_d(a) along the energy curve
    t_s, _ = quad(lambda a: 1 / math.sqrt(w0**2 - 2 * g_eff / P.l * (1 - math.cos(a))), 0, alpha_s,
                  epsabs=1e-14, epsrel=1e-14)  # fmt: skip
    assert abs(row[0] - t_s) < EVENT_TIME_ATOL
    assert modes[k + 1] == SLACK
    # after the switch the load flies free: its distance shrinks below l
    d = np.linalg.norm(S[k + 5 :, ILOAD : ILOAD + 3] - S[k + 5 :, 0:3], axis=1)
    assert np.all(d[:50] < P.l)


def test_cable_params_validated():
    with pytest.raises(ValueError, match="restitution"):
        CableParams(restitution=1.5)
    with pytest.raises(ValueError, match="model"):
        CableParams(model="elastic")
    with pytest.raises(ValueError, match="event_tolerance"):
        CableParams(event_tolerance=0.0)


def test_bounces_form_a_geometric_series_and_end_caught():
    """A load dropped below a hovering UAV: relative free fall in g_rel = F / M, each
    bounce returns at e times the last speed, after 2 e v / g_rel, until the capture."""
    e = 0.5
    F = P.hover_thrust
    g_rel = F / P.M  # the load falls away from the UAV at this rate while slack
    drop = 0.1  # m below the cable length
    s, mode = plant_state(np.zeros(16), P, load=((0.0, 0.0, -(P.l - drop)), (0.0, 0.0, 0.0)))
    opts = PlantOptions(cable=CableParams(restitution=e))
    _, modes, events = _run(P, opts, s, mode, 1.0, ext=(0, 0, F, 0, 0, 0, 0, 0, 0))
    rows = np.array([row for _, _, row in events])
    assert np.all(rows[:, 1] == EVENT_SNAP)
    t1 = math.sqrt(2 * drop / g_rel)
    v1 = g_rel * t1
    mu = P.M * P.m / (P.M + P.m)
    k = np.arange(6)
    speeds = v1 * e**k
    times = t1 + np.concatenate([[0.0], np.cumsum(2 * e * speeds[:-1] / g_rel)])
    np.testing.assert_allclose(rows[:6, 3], speeds, rtol=1e-6)
    np.testing.assert_allclose(rows[:6, 2], (1 + e) * mu * speeds, rtol=1e-6)
    # each located snap may lie one bracket late; the next flight starts from there
    late = rows[:6, 0] - times
    assert np.all(np.abs(late) <= EVENT_TIME_ATOL * (k + 1)), late
    # the last snap is slower than capture_speed / e: plastic, and the cable stays taut
    assert e * rows[-1, 3] < CableParams().capture_speed
    np.testing.assert_allclose(rows[-1, 2], mu * rows[-1, 3], rtol=1e-12)
    assert modes[-1] == TAUT
    # before the Zeno limit t1 + 2 e v1 / (g_rel (1 - e)) of the infinite series
    assert rows[-1, 0] < t1 + 2 * e * v1 / (g_rel * (1 - e))
