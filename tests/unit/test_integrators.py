import numpy as np
import pytest

from slungload.model import Params, dynamics
from slungload.sim.integrators import integrate, rk4_step
from tests.tolerances import RK4_ORDER_RATIO_RANGE, RK4_VS_REFERENCE_ATOL

P = Params()


def _open_loop(t, x):
    # hover thrust plus slow sinusoidal moments: the UAV tilts and the load swings
    u = (
        P.hover_thrust * (1 + 0.05 * np.sin(0.7 * t)),
        0.02 * np.sin(1.3 * t),
        -0.015 * np.cos(0.9 * t),
        0.01,
    )
    return dynamics(t, x, u, P)


X0 = np.zeros(16)
X0[6], X0[7], X0[14], X0[15] = 0.2, -0.15, 0.3, 0.1


def test_rk4_matches_solve_ivp_on_10s_open_loop():
    t1, x_rk4 = integrate(_open_loop, X0, 10.0, dt=1e-3, method="rk4")
    t2, x_ref = integrate(_open_loop, X0, 10.0, dt=1e-3, method="solve_ivp", rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(t1, t2)
    err = np.abs(x_rk4 - x_ref).max()
    assert err < RK4_VS_REFERENCE_ATOL, err


def test_rk4_is_fourth_order():
    # steps large enough that truncation dominates round-off, small enough (w dt <= 0.08
    # for the 8 rad/s swing) to be in the asymptotic regime
    _, ref = integrate(_open_loop, X0, 4.0, dt=1e-3, method="solve_ivp", rtol=1e-13, atol=1e-13)
    errs = []
    for dt in (0.01, 0.005):
        _, x = integrate(_open_loop, X0, 4.0, dt=dt, method="rk4")
        errs.append(np.abs(x[-1] - ref[-1]).max())
    ratio = errs[0] / errs[1]
    lo, hi = RK4_ORDER_RATIO_RANGE
    assert lo < ratio < hi, ratio


def test_rk4_step_is_exact_for_cubic():
    # RK4 integrates dx/dt = 3 t^2 exactly (the quadrature is Simpson's rule)
    f = lambda t, x: np.array([3 * t * t])  # noqa: E731
    x = rk4_step(f, 1.0, np.array([1.0]), 0.5)
    assert x[0] == pytest.approx(1.0 + 1.5**3 - 1.0, rel=1e-15)


def test_integrate_rejects_bad_arguments():
    with pytest.raises(ValueError, match="unknown integrator"):
        integrate(_open_loop, X0, 1.0, method="euler")
    with pytest.raises(ValueError, match="must be > 0"):
        integrate(_open_loop, X0, 1.0, dt=0.0)
