"""The paper's plant for a group of plants at once, laid out so the compiler vectorises.

A group is :data:`LANES` plants, each a lane of one working array ``w`` (1-D, float64,
:data:`GROUP_SIZE` long): row ``r`` holds quantity ``r`` of the lanes side by side, at
``w[r * LANES + j]`` for lane ``j``. The rows (:data:`ROWS` in all) are

* ``X`` (16) the state, in :mod:`slungload.model.dynamics` order;
* ``U`` (4) the input held, N; ``F`` (6) the disturbance forces, N;
* ``P`` (8) the plant's parameters in :class:`~slungload.model.params.PlantPacked`
  order;
* ``K1`` .. ``K4`` (16 each) the RK4 stages; ``T`` (1) the tension of the last
  derivative, N.

Every lane runs :func:`~slungload.model.dynamics.derivative_values`, the one law of
the plant, with the stage states of :func:`~slungload.model.dynamics.rk4_stages`
in its order of operations: a lane's numbers are those of the plant stepped alone,
bit for bit. The indices are unsigned and the offsets constant, so numba emits no
negative-index wrap and LLVM sees the lanes as one vector (8 doubles is one AVX-512
register; narrower machines split it).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slungload._jit import njit
from slungload.model.dynamics import derivative_values
from slungload.model.params import PlantPacked

LANES = 8
"""Plants in a group."""

X, U, F, P, K1, K2, K3, K4, T = 0, 16, 20, 26, 34, 50, 66, 82, 98
ROWS = 99
"""Rows of a group's working array (module docstring)."""

GROUP_SIZE = ROWS * LANES
"""Length of a group's working array."""

_OPTIONS: Any = {"cache": True, "inline": "always", "error_model": "numpy"}
# the vectorised loops are called, not inlined: one copy of the law for the stage states,
# one for the state itself, whatever calls them
_LOOP: Any = {"cache": True, "error_model": "numpy"}


@njit(**_OPTIONS)
def at(row, j):  # type: ignore[no-untyped-def]
    """The index of lane ``j`` of ``row`` (unsigned: no negative-index wrap)."""
    return np.uint64(row * LANES + j)


@njit(**_OPTIONS)
def put_lane(w, j, p, x, u, f):  # type: ignore[no-untyped-def]
    """Lane ``j`` takes plant ``p`` (a :class:`PlantPacked`), ``x`` (16), ``u`` (4), ``f`` (6)."""
    for i in range(16):
        w[at(X + i, j)] = x[i]
    for i in range(4):
        w[at(U + i, j)] = u[i]
    for i in range(6):
        w[at(F + i, j)] = f[i]
    w[at(P, j)], w[at(P + 1, j)], w[at(P + 2, j)], w[at(P + 3, j)] = p.M, p.m, p.l, p.L
    w[at(P + 4, j)], w[at(P + 5, j)], w[at(P + 6, j)], w[at(P + 7, j)] = p.Ix, p.Iy, p.Iz, p.g


@njit(**_OPTIONS)
def put_input(w, j, u):  # type: ignore[no-untyped-def]
    """Lane ``j`` holds input ``u`` (4), N."""
    for i in range(4):
        w[at(U + i, j)] = u[i]


@njit(**_OPTIONS)
def take_state(w, j, x):  # type: ignore[no-untyped-def]
    """Lane ``j``'s state into ``x`` (16)."""
    for i in range(16):
        x[i] = w[at(X + i, j)]


@njit(**_OPTIONS)
def _lane_law(w, j, s):  # type: ignore[no-untyped-def]
    """The derivative of lane ``j`` at state ``s`` (16-tuple): the accelerations' tuple."""
    p = PlantPacked(
        w[at(P, j)], w[at(P + 1, j)], w[at(P + 2, j)], w[at(P + 3, j)],
        w[at(P + 4, j)], w[at(P + 5, j)], w[at(P + 6, j)], w[at(P + 7, j)],
    )  # fmt: skip
    u = (w[at(U, j)], w[at(U + 1, j)], w[at(U + 2, j)], w[at(U + 3, j)])
    f = (
        w[at(F, j)], w[at(F + 1, j)], w[at(F + 2, j)],
        w[at(F + 3, j)], w[at(F + 4, j)], w[at(F + 5, j)],
    )  # fmt: skip
    return derivative_values(p, u, f, s)


@njit(**_OPTIONS)
def _store(w, j, s, v, dst):  # type: ignore[no-untyped-def]
    """Stage row ``dst`` of lane ``j``: ``dx/dt`` from state ``s`` and accelerations ``v``."""
    for i in range(8):
        w[at(dst + i, j)] = s[8 + i]
    for i in range(6):
        w[at(dst + 8 + i, j)] = v[i]
    w[at(dst + 14, j)] = v[6]
    w[at(dst + 15, j)] = v[7]
    w[at(T, j)] = v[8]


@njit(**_OPTIONS)
def _state(w, j):  # type: ignore[no-untyped-def]
    return (
        w[at(X, j)], w[at(X + 1, j)], w[at(X + 2, j)], w[at(X + 3, j)],
        w[at(X + 4, j)], w[at(X + 5, j)], w[at(X + 6, j)], w[at(X + 7, j)],
        w[at(X + 8, j)], w[at(X + 9, j)], w[at(X + 10, j)], w[at(X + 11, j)],
        w[at(X + 12, j)], w[at(X + 13, j)], w[at(X + 14, j)], w[at(X + 15, j)],
    )  # fmt: skip


@njit(**_OPTIONS)
def _stage(w, j, h, k):  # type: ignore[no-untyped-def]
    """The stage state ``x + h * K`` of lane ``j``, ``k`` the stage's first row."""
    return (
        w[at(X, j)] + h * w[at(k, j)], w[at(X + 1, j)] + h * w[at(k + 1, j)],
        w[at(X + 2, j)] + h * w[at(k + 2, j)], w[at(X + 3, j)] + h * w[at(k + 3, j)],
        w[at(X + 4, j)] + h * w[at(k + 4, j)], w[at(X + 5, j)] + h * w[at(k + 5, j)],
        w[at(X + 6, j)] + h * w[at(k + 6, j)], w[at(X + 7, j)] + h * w[at(k + 7, j)],
        w[at(X + 8, j)] + h * w[at(k + 8, j)], w[at(X + 9, j)] + h * w[at(k + 9, j)],
        w[at(X + 10, j)] + h * w[at(k + 10, j)], w[at(X + 11, j)] + h * w[at(k + 11, j)],
        w[at(X + 12, j)] + h * w[at(k + 12, j)], w[at(X + 13, j)] + h * w[at(k + 13, j)],
        w[at(X + 14, j)] + h * w[at(k + 14, j)], w[at(X + 15, j)] + h * w[at(k + 15, j)],
    )  # fmt: skip


@njit(**_LOOP)
def lanes_derivative(w):  # type: ignore[no-untyped-def]
    """``K1`` and ``T`` of every lane: f(x, u) at the state itself."""
    for j in range(LANES):
        s = _state(w, j)
        _store(w, j, s, _lane_law(w, j, s), K1)


@njit(**_LOOP)
def _lanes_stage(w, h, src, dst):  # type: ignore[no-untyped-def]
    for j in range(LANES):
        s = _stage(w, j, h, src)
        _store(w, j, s, _lane_law(w, j, s), dst)


@njit(**_LOOP)
def lanes_rk4_stages(w, dt):  # type: ignore[no-untyped-def]
    """One RK4 step of ``dt`` (s) of every lane from its ``K1``, ``X`` advanced in place.

    :func:`~slungload.model.dynamics.rk4_stages` lane by lane, the same operations.
    """
    _lanes_stage(w, 0.5 * dt, K1, K2)
    _lanes_stage(w, 0.5 * dt, K2, K3)
    _lanes_stage(w, dt, K3, K4)
    for i in range(16):
        for j in range(LANES):
            x = at(X + i, j)
            w[x] = w[x] + (dt / 6.0) * (
                w[at(K1 + i, j)] + 2.0 * w[at(K2 + i, j)] + 2.0 * w[at(K3 + i, j)]
                + w[at(K4 + i, j)]
            )  # fmt: skip
