"""The plant's RK4 kernel against scipy's DOP853 and against its own order of accuracy.

The input is held constant (the loop's zero-order hold), so DOP853 at tight
tolerances on ``model.dynamics`` is the exact reference of the same problem.
"""

import numpy as np
from scipy.integrate import solve_ivp

from slungload.model import Params, dynamics
from slungload.model.dynamics import rk4_kernel, rk4_work
from tests.tolerances import RK4_ORDER_RATIO_RANGE, RK4_VS_REFERENCE_ATOL

P = Params()
# hover thrust plus constant moments: the UAV tilts and the load swings
U = np.array([P.hover_thrust * 1.05, 0.02, -0.015, 0.01])
X0 = np.zeros(16)
X0[6], X0[7], X0[14], X0[15] = 0.2, -0.15, 0.3, 0.1


def _rk4(duration, dt):
    x, work, forces, plant = X0.copy(), rk4_work(), np.zeros(6), P.packed()
    for _ in range(round(duration / dt)):
        rk4_kernel(plant, U, forces, x, dt, work)
    return x


def _reference(duration, tol):
    sol = solve_ivp(lambda t, x: dynamics(t, x, U, P), (0.0, duration), X0, method="DOP853",
                    rtol=tol, atol=tol)  # fmt: skip
    return sol.y[:, -1]


def test_rk4_matches_solve_ivp_over_10_s():
    err = np.abs(_rk4(10.0, 1e-3) - _reference(10.0, 1e-12)).max()
    assert err < RK4_VS_REFERENCE_ATOL, err


def test_rk4_is_fourth_order():
    # steps large enough that truncation dominates round-off, small enough (w dt <= 0.08
    # for the 8 rad/s swing) to be in the asymptotic regime
    ref = _reference(4.0, 1e-13)
    errs = [np.abs(_rk4(4.0, dt) - ref).max() for dt in (0.01, 0.005)]
    ratio = errs[0] / errs[1]
    lo, hi = RK4_ORDER_RATIO_RANGE
    assert lo < ratio < hi, ratio
