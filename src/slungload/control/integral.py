"""Clamped integral action on a position error, as a force (the geometric controller, the MPC).

Per axis ``i``, once per period ``h`` of the law that uses it::

    xi_i <- clip(xi_i + h e_i, -limit / ki_i, limit / ki_i),   F_I,i = ki_i xi_i

``e`` the position error (measured minus desired, m), ``xi`` its integral (m s),
``ki`` the gain (N/(m s)) and ``limit`` the clamp of ``|F_I,i|`` (N): the law
subtracts ``F_I`` from its force. The clamp is the anti-windup: the stored integral
never asks for more than ``limit``, so a long saturation (a tilt or thrust limit, a
disturbance beyond the clamp) leaves no wound-up integral to unwind. ``ki_i = 0``
switches the axis off (``xi_i`` held at 0). ``docs/controllers/geometric.md``,
``docs/controllers/mpc.md``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from slungload._jit import njit
from slungload.errors import ConfigError

__all__ = ["check_integral", "integral_force", "integral_forces"]


@njit(cache=True, inline="always")
def integral_force(xi, i, error, h, ki, limit):  # type: ignore[no-untyped-def]
    """Advance ``xi[i]`` (m s) by ``h error`` (s, m), clamped; return ``ki xi[i]`` (N).

    The module docstring's law for one axis; ``ki`` (N/(m s)) of 0 holds ``xi[i]`` at 0.
    """
    if ki <= 0.0:
        xi[i] = 0.0
        return 0.0
    bound = limit / ki
    xi[i] = min(max(xi[i] + h * error, -bound), bound)
    return ki * xi[i]


@njit(cache=True, nogil=True)
def integral_forces(xi, errors, h, ki, limit, out):  # type: ignore[no-untyped-def]
    """:func:`integral_force` of the three axes: ``errors`` (3, m), ``ki`` (3), into ``out`` (N)."""
    for i in range(3):
        out[i] = integral_force(xi, i, errors[i], h, ki[i], limit)


def check_integral(owner: str, ki: tuple[float, ...], limit: float) -> NDArray[np.float64]:
    """``ki`` (3 gains >= 0, N/(m s)) as an array, after checking it and ``limit`` (> 0, N).

    Raises
    ------
    ConfigError
        Naming ``owner`` (e.g. ``"geometric gains"``), the field and what is allowed.
    """
    values = list(ki) if isinstance(ki, tuple | list) else [ki]
    if len(values) != 3 or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
        for v in values
    ):
        raise ConfigError(f"{owner}: ki needs 3 finite gains >= 0 (x, y, z), got {ki!r}")
    if isinstance(limit, bool) or not isinstance(limit, int | float) or not limit > 0:
        raise ConfigError(f"{owner}: integral_limit must be > 0 N (inf: none), got {limit!r}")
    return np.array(values, dtype=float)
