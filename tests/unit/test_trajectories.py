import math

import numpy as np
import pytest

from slungload._jit import njit
from slungload.conventions import REFERENCE_SIZE
from slungload.sim.trajectories import (
    FigureEight,
    Helix,
    Hover,
    Step,
    Waypoints,
    reference_kernel,
    sample_reference,
    tabulated,
)
from tests.tolerances import TRAJ_DERIVATIVE_ATOL


@njit
def sample_kernel(tr, k, period, out):
    sample_reference(tr, k, period, out)


H = 1e-5
SMOOTH = [
    Helix(),
    FigureEight(amplitude=1.5, omega=0.7, height=2.0),
    Waypoints(points=((0, 0, 1), (1, 2, 1), (1, 2, 3)), segment_time=4.0),
]


def _num_derivative(f, t):
    return (np.asarray(f(t + H)) - np.asarray(f(t - H))) / (2 * H)


@pytest.mark.parametrize("trajectory", SMOOTH, ids=lambda tr: type(tr).__name__)
@pytest.mark.parametrize("t", [0.3, 1.7, 5.5, 9.1, 13.0])
def test_velocity_and_acceleration_are_the_derivatives(trajectory, t):
    ref = trajectory.reference(t)
    v_num = _num_derivative(lambda s: trajectory.reference(s).position, t)
    a_num = _num_derivative(lambda s: trajectory.reference(s).velocity, t)
    np.testing.assert_allclose(ref.velocity, v_num, atol=TRAJ_DERIVATIVE_ATOL)
    np.testing.assert_allclose(ref.acceleration, a_num, atol=TRAJ_DERIVATIVE_ATOL)
    yr = _num_derivative(lambda s: trajectory.reference(s).yaw, t)
    ya = _num_derivative(lambda s: trajectory.reference(s).yaw_rate, t)
    assert ref.yaw_rate == pytest.approx(float(yr), abs=TRAJ_DERIVATIVE_ATOL)
    assert ref.yaw_acceleration == pytest.approx(float(ya), abs=TRAJ_DERIVATIVE_ATOL)


def test_helix_is_the_papers_eq_20():
    for t in (0.0, 1.0, 7.3, 60.0):
        ref = Helix().reference(t)
        expected = (math.cos(0.3 * t), math.sin(0.3 * t), 0.4 * t + 3)
        np.testing.assert_allclose(ref.position, expected, rtol=0, atol=1e-15)
        assert ref.yaw == pytest.approx(math.cos(t), abs=1e-15)


def test_waypoints_pass_through_points_at_rest():
    wp = Waypoints(points=((0, 0, 1), (1, 2, 1), (1, 2, 3)), segment_time=4.0)
    for k, p in enumerate(wp.points):
        ref = wp.reference(4.0 * k)
        np.testing.assert_allclose(ref.position, p, atol=1e-12)
        np.testing.assert_allclose(ref.velocity, 0.0, atol=1e-12)
        np.testing.assert_allclose(ref.acceleration, 0.0, atol=1e-12)
    # after the last point the reference holds still
    np.testing.assert_allclose(wp.reference(100.0).position, (1, 2, 3))


def test_hover_and_step():
    assert Hover(position=(1, 2, 3), yaw=0.5).reference(7.0).position == (1.0, 2.0, 3.0)
    s = Step(start=(0, 0, 0), end=(1, 2, 3), t_step=2.0)
    assert s.reference(1.999).position == (0.0, 0.0, 0.0)
    assert s.reference(2.0).position == (1.0, 2.0, 3.0)
    assert s.reference(2.5).velocity == (0.0, 0.0, 0.0)


def test_waypoints_reject_bad_shapes():
    with pytest.raises(ValueError, match="waypoints"):
        Waypoints(points=((0, 0),))
    with pytest.raises(ValueError, match="segment_time"):
        Waypoints(segment_time=0.0)


@pytest.mark.parametrize(
    "trajectory",
    [
        Helix(),
        Hover(),
        Step(t_step=0.05),
        FigureEight(),
        Waypoints(points=((0, 0, 1), (1, 0, 1), (1, 1, 2)), segment_time=0.04),
    ],
    ids=lambda tr: type(tr).__name__,
)
def test_a_tabulated_trajectory_samples_what_the_kernel_evaluates(trajectory):
    # row k is the kernel's value at k * period, bit for bit; past the table and at
    # another period the kernel itself answers
    period, rows = 0.001, 120
    packed = trajectory.packed()
    table = tabulated(packed, period, rows)
    got, want = np.empty(REFERENCE_SIZE), np.empty(REFERENCE_SIZE)
    for k in (*range(rows), rows, rows + 7):
        sample_kernel(table, k, period, got)
        reference_kernel(packed, k * period, want)
        np.testing.assert_array_equal(got, want)
    sample_kernel(table, 3, 0.002, got)
    reference_kernel(packed, 3 * 0.002, want)
    np.testing.assert_array_equal(got, want)
    assert table.table.shape == (rows, REFERENCE_SIZE)
