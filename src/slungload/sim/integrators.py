"""Fixed-step RK4 with a zero-order-hold input, and a solve_ivp reference path."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

Derivative = Callable[[float, NDArray[np.float64]], NDArray[np.float64]]

INTEGRATORS: tuple[str, ...] = ("rk4", "solve_ivp")
"""Names accepted by scenarios and :func:`integrate`."""


def rk4_step(f: Derivative, t: float, x: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
    """One classical Runge-Kutta step of ``dx/dt = f(t, x)`` of size ``dt`` (s).

    The input is held constant over the step by the caller (zero-order hold).
    """
    k1 = f(t, x)
    k2 = f(t + 0.5 * dt, x + (0.5 * dt) * k1)
    k3 = f(t + 0.5 * dt, x + (0.5 * dt) * k2)
    k4 = f(t + dt, x + dt * k3)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def integrate(
    f: Derivative,
    x0: ArrayLike,
    duration: float,
    dt: float = 1e-3,
    method: str = "rk4",
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Integrate ``dx/dt = f(t, x)`` from ``t = 0`` to ``duration`` (s).

    Parameters
    ----------
    f : callable
        ``f(t, x) -> dx``; any input must already be a function of time.
    x0 : array_like, shape (n,)
        Initial state.
    duration : float
        Final time, s.
    dt : float
        RK4 step and output spacing, s.
    method : {"rk4", "solve_ivp"}
        Fixed-step RK4, or scipy's adaptive DOP853 evaluated on the same grid.
    rtol, atol : float
        Tolerances of the ``solve_ivp`` path.

    Returns
    -------
    t : ndarray, shape (N,)
    x : ndarray, shape (N, n)
    """
    if method not in INTEGRATORS:
        raise ValueError(f"unknown integrator {method!r}; allowed: {', '.join(INTEGRATORS)}")
    if not (dt > 0 and duration > 0):
        raise ValueError(f"dt and duration must be > 0, got dt={dt!r}, duration={duration!r}")
    n_steps = round(duration / dt)
    t = np.arange(n_steps + 1) * dt
    state = np.asarray(x0, dtype=float).copy()
    if method == "solve_ivp":
        sol = solve_ivp(f, (0.0, t[-1]), state, method="DOP853", t_eval=t, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        return t, sol.y.T.copy()
    out = np.empty((n_steps + 1, state.size))
    out[0] = state
    for k in range(n_steps):
        state = rk4_step(f, t[k], state, dt)
        out[k + 1] = state
    return t, out
