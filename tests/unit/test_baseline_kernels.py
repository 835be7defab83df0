"""The compiled kernels of LQI, the input shaper and the MPC's QP vectors.

References: the Python class's ``update`` over a closed-loop record (the kernel on
its bundles must give the same bits: a difference would mean the two paths keep
different state); a freshly built memory (for the reset kernels); the staircase of
a ZV impulse train on a step, computed by hand; CPython's ``math.remainder`` (for
``wrap_angle``); the geometry of the cable cone; and the MPC model stepped forward
by hand (for the swing bounds of the QP).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import slungload
from slungload.control.interface import ReferencePoint
from slungload.control.lqr import LQIController, new_lqi_memory, wrap_angle
from slungload.control.shaping import (
    ShapedController,
    Shaper,
    make_shaper,
    new_shaper_memory,
    pack_shaper,
    scenario_shaper,
    shape_reference,
    shaper_reset,
)
from slungload.conventions import STATE_NAMES
from slungload.sim.build import build_run
from tests.tolerances import CASCADE_HAND_RTOL


def _flat(r: ReferencePoint) -> np.ndarray:
    """A reference point as the (12,) sample the kernels take."""
    return np.array([*r[0], *r[1], *r[2], r[3], r[4], r[5]], dtype=np.float64)


def _record(overrides: dict) -> tuple:
    """Scenario, measured states and references of a short closed-loop LQI run."""
    scenario = slungload.load_scenario("paper", overrides={"duration": 2.5, **overrides})
    scenario = scenario.with_controller("lqr")
    result = slungload.simulate(scenario)
    assert result.status.value == "completed"
    trajectory = build_run(scenario).trajectory
    ys = np.ascontiguousarray(result.columns(list(STATE_NAMES)))
    refs = [trajectory.reference(t) for t in result.t]
    return scenario, ys, refs


@pytest.fixture(scope="module")
def lqr_record():
    return _record({})


@pytest.fixture(scope="module")
def zvd_record():
    return _record({"shaper": {"kind": "zvd"}})


def _assert_same_memory(memory, fresh) -> None:
    assert type(memory) is type(fresh)
    for name, a, b in zip(fresh._fields, memory, fresh, strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape, name
        np.testing.assert_array_equal(a, b, err_msg=name)  # NaN equals NaN here


# --- LQI -----------------------------------------------------------------------------


def test_lqi_kernel_on_its_bundles_is_update(lqr_record):
    scenario, ys, refs = lqr_record
    python = LQIController.from_scenario(scenario)
    cc = LQIController.from_scenario(scenario).compiled()
    python.reset()
    cc.reset(cc.params, cc.memory)
    u = np.zeros(4)
    for k, (y, r) in enumerate(zip(ys, refs, strict=True)):
        expect = python.update(k * python.inner_period, y, r)
        cc.step(cc.params, cc.memory, y, _flat(r), u)
        np.testing.assert_array_equal(u, expect, err_msg=f"call {k}")
    np.testing.assert_array_equal(cc.memory.xi, python.compiled().memory.xi)
    assert np.abs(cc.memory.xi).max() > 0.0  # the integrators took part
    assert np.all(np.isnan(cc.memory.outputs)) and np.all(np.isnan(cc.memory.gains))


def test_lqi_reset_kernel_leaves_fresh_memory(lqr_record):
    scenario, ys, refs = lqr_record
    ctrl = LQIController.from_scenario(scenario)
    for k, (y, r) in enumerate(zip(ys, refs, strict=True)):
        ctrl.update(k * ctrl.inner_period, y, r)
    cc = ctrl.compiled()
    assert np.abs(cc.memory.xi).max() > 0.0
    cc.reset(cc.params, cc.memory)
    _assert_same_memory(cc.memory, new_lqi_memory())
    # and a run after the reset repeats a freshly built controller's
    fresh = LQIController.from_scenario(scenario)
    for k in range(50):
        np.testing.assert_array_equal(
            ctrl.update(k * 1e-3, ys[k], refs[k]), fresh.update(k * 1e-3, ys[k], refs[k])
        )


def test_wrap_angle_is_math_remainder():
    rng = np.random.default_rng(3)
    ties = [k * math.pi for k in range(-7, 8)]  # odd multiples of pi are half-way cases
    xs = [*rng.normal(0.0, 20.0, 2000), *ties, 0.0, -0.0, 1e-300, 2.0 * math.pi, 1e6 + 0.5]
    period = 2.0 * math.pi
    for x in xs:
        got, expect = wrap_angle(x, period), math.remainder(x, period)
        assert got == expect and math.copysign(1.0, got) == math.copysign(1.0, expect), x


# --- input shaping ---------------------------------------------------------------------


def _zv_by_hand(z: float, half_period: float) -> Shaper:
    """ZV for damping ``z``: ``[1, K] / (1 + K)`` at ``[0, T_d / 2]``.

    ``K = exp(-z pi / sqrt(1 - z^2))``.
    """
    k = math.exp(-z * math.pi / math.sqrt(1.0 - z * z))
    return Shaper((1.0 / (1.0 + k), k / (1.0 + k)), (0.0, half_period), "zv")


def _step_samples(n: int, k_step: int, heights: np.ndarray, yaw: tuple) -> list[np.ndarray]:
    refs = []
    for k in range(n):
        r = np.zeros(12)
        r[:9] = heights if k >= k_step else 0.0
        r[9:] = yaw
        refs.append(r)
    return refs


def test_shaper_kernel_on_a_step_is_the_staircase_of_its_impulses():
    z, half = 0.1, 0.5  # s: 50 periods of 0.01 s
    sh = _zv_by_hand(z, half)
    # the hand ZV is make_shaper's ZV of the mode whose damped half period is 0.5 s
    made = make_shaper("zv", math.pi / (half * math.sqrt(1.0 - z * z)), z)
    assert made.amplitudes == pytest.approx(sh.amplitudes, abs=1e-15)
    assert made.times == pytest.approx(sh.times, abs=1e-15)
    params = pack_shaper(sh, 0.01)
    memory = new_shaper_memory(params)
    heights = np.array([1.0, -2.0, 0.5, 0.25, -0.75, 3.0, 1.5, -1.25, 2.0])
    yaw = (0.3, -0.2, 0.1)
    a1, a2 = sh.amplitudes
    shaper_reset(params, memory)
    for k, r in enumerate(_step_samples(120, 20, heights, yaw)):
        shape_reference(params, memory, r)
        if k < 20:
            expect = np.zeros(9)
        elif k < 70:  # the first impulse only
            expect = a1 * heights
        else:
            expect = a1 * heights + a2 * heights
        np.testing.assert_array_equal(r[:9], expect, err_msg=f"sample {k}")
        assert tuple(r[9:]) == yaw


def test_shaper_kernel_interpolates_between_periods():
    # the second impulse half-way between two periods: the stair is climbed in two halves
    sh = _zv_by_hand(0.0, 0.505)
    params = pack_shaper(sh, 0.01)
    memory = new_shaper_memory(params)
    frac = 0.505 / 0.01 - 50
    heights = np.full(9, 2.0)
    for k, r in enumerate(_step_samples(100, 10, heights, (0.0, 0.0, 0.0))):
        shape_reference(params, memory, r)
        later = 0.0 if k < 60 else (1.0 - frac) * 2.0 if k == 60 else 2.0
        expect = 0.5 * (2.0 if k >= 10 else 0.0) + 0.5 * later
        np.testing.assert_allclose(r[:9], expect, rtol=CASCADE_HAND_RTOL, atol=0.0)


def test_shaper_kernel_on_its_bundles_is_shaped_and_update(zvd_record):
    scenario, ys, refs = zvd_record
    sh = scenario_shaper(scenario)
    python = ShapedController(LQIController.from_scenario(scenario), sh)
    compiled = ShapedController(LQIController.from_scenario(scenario), sh)
    params, memory = compiled.shaper_compiled()
    cc = compiled.inner.compiled()
    python.reset()
    shaper_reset(params, memory)
    cc.reset(cc.params, cc.memory)
    probe = ShapedController(LQIController.from_scenario(scenario), sh)  # .shaped alone
    probe.reset()
    u = np.zeros(4)
    for k, (y, r) in enumerate(zip(ys, refs, strict=True)):
        expect = python.update(k * python.inner_period, y, r)
        shaped = probe.shaped(r)
        ref = _flat(r)
        shape_reference(params, memory, ref)  # what the compiled loop does before the step
        np.testing.assert_array_equal(ref, _flat(shaped), err_msg=f"call {k}")
        cc.step(cc.params, cc.memory, y, ref, u)
        np.testing.assert_array_equal(u, expect, err_msg=f"call {k}")
    # the shaper delayed the reference: shaped and raw positions differ
    assert np.abs(ref[:3] - _flat(refs[-1])[:3]).max() > 1e-3


def test_shaper_reset_kernel_leaves_fresh_memory():
    sh = make_shaper("zvd", 6.0)
    ctrl = ShapedController(LQIController(), sh)
    params, memory = ctrl.shaper_compiled()
    for k in range(40):
        ctrl.shaped(ReferencePoint((0.01 * k, 0.0, 3.0), (1.0, 0, 0), (0, 0, 0), 0.0, 0, 0))
    assert memory.calls[0] == 40 and np.abs(memory.ring).max() > 0.0
    shaper_reset(params, memory)
    _assert_same_memory(memory, new_shaper_memory(params))
    assert params.size == math.ceil(sh.duration / ctrl.inner_period) + 2


# --- MPC -------------------------------------------------------------------------------


def test_mpc_qp_vectors_from_the_model_stepped_by_hand():
    pytest.importorskip("osqp")
    from slungload.control.mpc import MPCController

    ctrl = MPCController(swing_max=math.radians(4.0), horizon=8)
    rng = np.random.default_rng(5)
    y = np.zeros(16)
    y[2] = 3.0
    y[[0, 1, 2, 6, 7, 8, 9, 10, 14, 15]] += rng.normal(0.0, 0.05, 10)
    acc = (0.4, -0.3, 0.2)
    ref = ReferencePoint((0.1, -0.1, 3.0), (0.2, 0.1, 0.0), acc, 0.0, 0.0, 0.0)
    ctrl.reset()  # the applied-force estimate is 0
    ctrl.first_move(y, ref)  # writes the QP's vectors for (y, ref)
    x0, (alpha_ff, beta_ff) = ctrl.error_state(y, ref)
    p = ctrl.params
    mt, g = p.M + p.m, p.g
    # the cone: the cable along -(a + g e_z), n = (sin b, -sin a cos b, -cos a cos b)
    a_g = np.array([acc[0], acc[1], acc[2] + g])
    cone_n = [
        math.sin(beta_ff),
        -math.sin(alpha_ff) * math.cos(beta_ff),
        -math.cos(alpha_ff) * math.cos(beta_ff),
    ]
    np.testing.assert_allclose(cone_n, -a_g / np.linalg.norm(a_g), rtol=0, atol=1e-15)
    expect_x0 = np.array(
        [
            *(y[0:3] - ref.position),
            y[6] - alpha_ff,
            y[7] - beta_ff,
            *(y[8:11] - ref.velocity),
            y[14],
            y[15],
            *(-mt * a_g),  # applied force 0 minus the feed-forward Mt (a + g e_z)
        ]
    )
    np.testing.assert_array_equal(x0, expect_x0)
    N = ctrl.horizon
    # swing rows: the free response stepped by hand, x_k = Ad x_(k-1)
    x, free = expect_x0, []
    for _ in range(N):
        x = ctrl.Ad @ x
        free.extend(x[3:5])
    ff = np.tile([alpha_ff, beta_ff], N)
    sw = ctrl.swing_max
    np.testing.assert_allclose(ctrl._u[5 * N : 7 * N], sw - ff - np.array(free), atol=1e-13)
    np.testing.assert_allclose(ctrl._l[7 * N : 9 * N], -sw - ff - np.array(free), atol=1e-13)
    np.testing.assert_array_equal(ctrl._l[9 * N : 11 * N], 0.0)
    # thrust and tilt rows, in m/s^2 (the QP's input scale is Mt)
    assert ctrl.limits is not None
    fz0 = acc[2] + g
    np.testing.assert_allclose(ctrl._l[0 : 5 * N : 5], -fz0, rtol=1e-15)
    np.testing.assert_allclose(
        ctrl._u[0 : 5 * N : 5], ctrl.limits.thrust_max / mt - fz0, rtol=1e-15
    )
    c = math.tan(ctrl.limits.tilt_max) / math.sqrt(2.0)
    for row, expect in enumerate(
        (c * fz0 - acc[0], c * fz0 + acc[0], c * fz0 - acc[1], c * fz0 + acc[1])
    ):
        np.testing.assert_allclose(ctrl._u[row + 1 : 5 * N : 5], expect, rtol=1e-14)
    # the linear cost: the gradient 2 F x0 of the condensed cost at zero input
    np.testing.assert_allclose(ctrl._q[: 3 * N], 2.0 * ctrl._F @ x0, rtol=1e-14, atol=1e-14)
