"""The plant's sine and cosine against the C library's, and the lanes against one plant."""

import math

import numpy as np
import pytest

from slungload._jit import njit
from slungload.model import lanes
from slungload.model.dynamics import rk4_kernel, rk4_work
from slungload.model.params import Params
from slungload.model.trig import sincos


@njit
def _sincos_all(x, s, c):
    for i in range(x.shape[0]):
        s[i], c[i] = sincos(x[i])


def _evaluate(x):
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos_all(x, s, c)
    return s, c


def test_within_one_unit_in_the_last_place_of_the_c_library_near_zero():
    # no reduction for |x| <= pi / 4: the polynomials alone, to the library's last bit or one off
    x = np.random.default_rng(0).uniform(-math.pi / 4, math.pi / 4, 200_000)
    s, c = _evaluate(x)
    assert np.all(np.abs(s - np.sin(x)) <= np.spacing(np.abs(np.sin(x))))
    assert np.all(np.abs(c - np.cos(x)) <= np.spacing(np.abs(np.cos(x))))


@pytest.mark.parametrize("width", [7.0, 1e3, 1e5])
def test_within_one_unit_in_the_last_place_of_one_after_the_reduction(width):
    x = np.random.default_rng(1).uniform(-width, width, 200_000)
    s, c = _evaluate(x)
    ulp_of_one = np.spacing(1.0)  # 2.2e-16
    assert np.max(np.abs(s - np.sin(x))) <= ulp_of_one
    assert np.max(np.abs(c - np.cos(x))) <= ulp_of_one


def test_the_quadrants_and_what_is_not_finite():
    # the multiples of pi / 2 and their neighbours land in the quadrant the library says
    k = np.arange(-8, 9)
    x = np.concatenate([k * (math.pi / 2), k * (math.pi / 2) + 1e-9, k * (math.pi / 2) - 1e-9])
    s, c = _evaluate(x)
    np.testing.assert_allclose(s, np.sin(x), rtol=0, atol=np.spacing(1.0))
    np.testing.assert_allclose(c, np.cos(x), rtol=0, atol=np.spacing(1.0))
    s, c = _evaluate(np.array([np.nan, np.inf, -np.inf]))
    assert not np.isfinite(s).any() and not np.isfinite(c).any()


@njit
def _lanes_steps(w, steps, dt):
    for _ in range(steps):
        lanes.lanes_derivative(w)
        lanes.lanes_rk4_stages(w, dt)


@njit
def _fill(w, p, x, u, f):
    for j in range(x.shape[0]):
        lanes.put_lane(w, j, p, x[j], u[j], f[j])


@njit
def _read(w, x):
    for j in range(x.shape[0]):
        lanes.take_state(w, j, x[j])


def test_eight_plants_in_lanes_are_eight_plants_stepped_alone_bit_for_bit():
    p = Params().packed()
    rng = np.random.default_rng(2)
    n = lanes.LANES
    x = rng.uniform(-0.3, 0.3, (n, 16))
    hover = (p.M + p.m) * p.g
    u = np.column_stack([hover + rng.uniform(-1, 1, n), rng.uniform(-0.1, 0.1, (n, 3))])
    f = rng.uniform(-0.5, 0.5, (n, 6))
    w = np.zeros(lanes.GROUP_SIZE)
    _fill(w, p, x, u, f)
    _lanes_steps(w, 50, 1e-3)
    got = np.empty_like(x)
    _read(w, got)
    work = rk4_work()
    for j in range(n):
        alone = x[j].copy()
        for _ in range(50):
            rk4_kernel(p, u[j], f[j], alone, 1e-3, work)
        np.testing.assert_array_equal(got[j], alone)
    assert not np.array_equal(got, x)  # the plants moved
