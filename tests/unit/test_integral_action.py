"""Integral action of the geometric controller and the MPC against hand-derived steady states.

Hover on the paper's plant (no noise, rigid cable), where the steady state is exact:

* a load heavier than the controller's model (0.5 kg flown, 0.2 kg nominal) asks for
  ``dF = dm g`` more thrust. Without integral action the geometric law's ``A_z = -kx_z e_z
  + Mt g`` gives ``e_z = -dm g / kx_z``; the MPC's first move is the LQR's ``-K x0``
  (constraints inactive), whose z row at rest reads ``dF = -K_zz e_z - K_zf dF`` (``K_zf``
  the gain on its lag state, the applied force deviation ``dF``), so
  ``e_z = -(1 + K_zf) dm g / K_zz``. With the integral on, both go to zero; with its clamp
  below ``dF`` the geometric law's integral gives ``limit`` and ``e_z = -(dF - limit) / kx_z``.
* a constant force ``d`` on the UAV along x (the load, with no wind of its own, hangs
  vertical): the thrust's horizontal part comes from the cable law, ``f_h = kq A_h / |A|``,
  so ``A_h = -d |A| / kq`` with ``|A| = Mt g / sqrt(1 - (d / kq)^2)``, and without the
  integral ``e_x = d Mt g / (kq kx_x sqrt(1 - (d / kq)^2))``.

With the integral on, the error left after 60 s is below 1e-4 m: the slowest closed-loop
pole (about -0.27 1/s for both on these plants) has had 16 time constants.

The MPC meets the force along x with its estimate ``d`` of a constant horizontal force
(``disturbance_time_constant``) rather than an integral: at rest the estimate is the force
(the momentum of UAV and load is constant, so the applied thrust's horizontal part is
``-d``), and the offset is zero. Without the estimate the LQR move at rest reads
``-d = -K_xx e_x + K_xf d`` (``K_xf`` the gain on the lag state's x, the applied force
``-d``), so ``e_x = (1 + K_xf) d / K_xx``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import slungload
from slungload.control.geometric import GeometricController, GeometricGains
from slungload.control.integral import check_integral, integral_forces
from slungload.errors import ConfigError

HOVER = {"kind": "hover", "position": [0.0, 0.0, 3.0]}
FLOWN, NOMINAL = 0.5, 0.2  # kg
ZERO_ERROR = 1e-4  # m: what is left of a 0.3-1.2 m error after 16 time constants


def _hover(kind: str, duration: float, table: dict | None = None, **extra):
    overrides = {
        "duration": duration,
        "trajectory": HOVER,
        "initial": {"z": 3.0},
        "controller": {"kind": kind, "nominal": {"load_mass": NOMINAL}},
        **extra,
    }
    if table is not None:
        overrides[kind] = table
    scenario = slungload.load_scenario("paper", overrides=overrides)
    result = slungload.simulate(scenario)
    assert result.status.value == "completed"
    return result


def _unknown_load(kind: str, duration: float, table: dict | None = None):
    result = _hover(kind, duration, table, plant={"load_mass": FLOWN})
    return float(result["z"][-1] - 3.0)


DM_G = (FLOWN - NOMINAL) * 9.81  # N


def test_geometric_without_integral_leaves_dm_g_over_kx():
    kx_z = GeometricGains().kx[2]
    e_z = _unknown_load("geometric", 30.0, {"ki": [0.0, 0.0, 0.0]})
    assert e_z == pytest.approx(-DM_G / kx_z, rel=1e-9)


def test_geometric_integral_removes_the_unknown_load_error():
    assert abs(_unknown_load("geometric", 60.0)) < ZERO_ERROR


def test_geometric_integral_clamp_leaves_what_it_cannot_give():
    """Anti-windup: the clamped integral force is ``limit``; the rest is the P law's."""
    limit, kx_z = 1.0, GeometricGains().kx[2]
    e_z = _unknown_load("geometric", 60.0, {"integral_limit": limit})
    assert e_z == pytest.approx(-(DM_G - limit) / kx_z, rel=1e-9)


@pytest.mark.parametrize("ki", [[0.0, 0.0, 0.0], None])
def test_geometric_under_a_constant_force(ki):
    d, kx_x = 1.0, GeometricGains().kx[0]
    kq = 1.8 * 0.3 * 5.0**2  # M l wq^2 of Table 1 (docs/controllers/geometric.md)
    wind = {"disturbance": {"wind_force_uav": [d, 0.0, 0.0]}}
    table = None if ki is None else {"ki": ki}
    result = _hover("geometric", 60.0, table, **wind)
    e_x = float(result["x"][-1])
    if ki is None:
        assert abs(e_x) < ZERO_ERROR
    else:
        mt_g = (1.8 + NOMINAL) * 9.81
        expect = d * mt_g / (kq * kx_x * math.sqrt(1.0 - (d / kq) ** 2))
        assert e_x == pytest.approx(expect, rel=1e-6)


@pytest.mark.slow
def test_mpc_without_integral_leaves_the_lqr_steady_error():
    pytest.importorskip("osqp")
    from slungload.control.mpc import MPCController

    K = MPCController().K  # the nominal design: the MPC's first move with no bound active
    e_z = _unknown_load("mpc", 30.0, {"ki": [0.0, 0.0, 0.0]})
    assert e_z == pytest.approx(-(1.0 + K[2, 12]) * DM_G / K[2, 2], rel=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("tau", [0.0, None])
def test_mpc_under_a_constant_force(tau):
    pytest.importorskip("osqp")
    from slungload.control.mpc import MPCController

    d = 1.0  # N along x
    wind = {"disturbance": {"wind_force_uav": [d, 0.0, 0.0]}}
    table = None if tau is None else {"disturbance_time_constant": tau}
    e_x = float(_hover("mpc", 30.0, table, **wind)["x"][-1])
    if tau is None:
        assert abs(e_x) < ZERO_ERROR
    else:
        K = MPCController().K
        assert e_x == pytest.approx((1.0 + K[0, 10]) * d / K[0, 0], rel=1e-6)


@pytest.mark.slow
def test_mpc_integral_removes_the_unknown_load_error():
    pytest.importorskip("osqp")
    assert abs(_unknown_load("mpc", 60.0)) < ZERO_ERROR


def test_the_integral_law_by_hand():
    """``xi += h e`` per axis, held within ``limit / ki``; ``ki = 0`` holds it at 0."""
    xi, out = np.zeros(3), np.zeros(3)
    ki = np.array([2.0, 0.5, 0.0])
    for _ in range(3):
        integral_forces(xi, np.array([0.1, -4.0, 7.0]), 0.01, ki, 0.006, out)
    # axis 0: 3 * 0.001 m s, inside 0.003; axis 1: -0.12 clamped at -0.012; axis 2: off
    np.testing.assert_allclose(xi, [0.003, -0.012, 0.0], rtol=1e-15)
    np.testing.assert_allclose(out, [0.006, -0.006, 0.0], rtol=1e-15)


@pytest.mark.parametrize(
    ("ki", "limit", "match"),
    [
        ((1.0, -1.0, 1.0), 5.0, "ki needs 3 finite gains >= 0"),
        ((1.0, 1.0), 5.0, "ki needs 3 finite gains >= 0"),
        ((1.0, 1.0, math.nan), 5.0, "ki needs 3 finite gains >= 0"),
        ((1.0, 1.0, 1.0), 0.0, "integral_limit must be > 0"),
    ],
)
def test_bad_integral_options(ki, limit, match):
    with pytest.raises(ConfigError, match=match):
        check_integral("geometric gains", ki, limit)
    with pytest.raises(ConfigError, match=match):
        GeometricController(law_gains={"ki": list(ki), "integral_limit": limit})


def test_bad_integral_options_in_a_scenario_name_the_field():
    with pytest.raises(ConfigError, match=r"geometric\.ki"):
        slungload.load_scenario("paper", overrides={"geometric": {"ki": [1.0, -1.0, 1.0]}})
    with pytest.raises(ConfigError, match=r"mpc\.integral_limit"):
        slungload.load_scenario("paper", overrides={"mpc": {"integral_limit": 0.0}})


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["geometric", "mpc"])
def test_steady_height_error_below_a_centimetre_across_the_grid_masses(kind):
    """The robustness grid's load masses on the paper helix (30 s, the scenario's cable, no
    wind), each unknown to the controller (its model keeps 0.2 kg): the steady height error
    (mean ``|z - z_ref|`` over the final 10 s) is below 1 cm; without the integral the
    heaviest load leaves decimetres."""
    if kind == "mpc":
        pytest.importorskip("osqp")
    from slungload.studies.robustness import RobustnessGrid, condition_scenario

    base = slungload.load_scenario("paper")
    for mass in RobustnessGrid().masses:
        condition = {"load mass (kg)": mass, "cable (m)": 0.3, "wind x (N)": 0.0,
                     "gust std (N)": 0.0}  # fmt: skip
        result = slungload.simulate(condition_scenario(base, kind, condition, 30.0))
        assert result.status.value == "completed"
        assert result.metrics["position"]["z"]["steady_state_error"] < 0.01, mass
    off = base.model_copy(update={kind: getattr(base, kind).model_copy(update={"ki": (0.0,) * 3})})
    heavy = {"load mass (kg)": 0.5, "cable (m)": 0.3, "wind x (N)": 0.0, "gust std (N)": 0.0}
    result = slungload.simulate(condition_scenario(off, kind, heavy, 30.0))
    assert result.metrics["position"]["z"]["steady_state_error"] > 0.1
