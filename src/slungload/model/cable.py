"""The cable as a one-sided constraint: taut (the swing-angle model) or slack.

While the cable is **taut** the load moves with the UAV on a sphere of radius ``l``:
the 16-state alpha/beta model of :mod:`slungload.model.dynamics`. The cable can only
pull: when the tension that model implies would turn negative, the cable goes
**slack** and the load flies free (its own 3-D motion under gravity and drag) while
the UAV flies alone. When their distance reaches ``l`` again the cable **snaps
taut**: an impulse ``J`` along the cable (pulling the bodies together) changes their
relative velocity along it from ``v_n > 0`` (separating) to ``-e v_n``, with ``e``
the restitution coefficient. Total momentum is unchanged (equal and opposite
impulses) and the kinetic energy drops by ``(1 - e^2) mu v_n^2 / 2``,
``mu = M m / (M + m)``. With ``e = 0`` (plastic, RotorTM's model) the cable stays taut
after the snap; with ``e > 0`` the load bounces back and the cable is slack again.

This module holds the kernels of the switch: the cable direction's rate, the change
of coordinates between swing angles and Cartesian load states, and the snap impulse.
The event location lives in :func:`slungload.model.plant.plant_step`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from slungload._jit import njit
from slungload.errors import InputError

CABLE_MODELS: tuple[str, ...] = ("taut", "hybrid")
"""``"taut"``: always taut (the paper's model); ``"hybrid"``: taut or slack."""


@dataclass(frozen=True)
class CableParams:
    """How the cable may go slack and snap taut.

    Attributes
    ----------
    model : {"taut", "hybrid"}
        ``"taut"`` keeps the paper's always-taut model (tension may go negative and is
        only reported); ``"hybrid"`` lets the cable go slack.
    restitution : float
        Restitution coefficient ``e`` in [0, 1] of a snap (0: plastic, the cable
        stays taut; 1: elastic, no energy lost).
    capture_speed : float
        A snap whose rebound speed ``e v_n`` would be below this is plastic instead,
        m/s (>= 0): ends the otherwise infinite series of ever smaller bounces of a
        load hanging at rest with ``e > 0``.
    event_tolerance : float
        Width of the time interval that locates a switch inside a step, s (> 0).
    max_events_per_step : int
        At most this many switches are located in one step (>= 1); a step with more
        finishes in its last mode.
    """

    model: str = "hybrid"
    restitution: float = 0.0
    capture_speed: float = 1e-3
    event_tolerance: float = 1e-9
    max_events_per_step: int = 8

    def __post_init__(self) -> None:
        if self.model not in CABLE_MODELS:
            raise InputError(
                f"CableParams.model must be one of {', '.join(CABLE_MODELS)}, got {self.model!r}"
            )
        for name in ("restitution", "capture_speed", "event_tolerance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(
                    f"CableParams.{name} must be a real number, got {type(value).__name__}"
                )
            if not math.isfinite(value):
                raise InputError(f"CableParams.{name} must be finite, got {value!r}")
        if not 0.0 <= self.restitution <= 1.0:
            raise InputError(f"CableParams.restitution must be in [0, 1], got {self.restitution!r}")
        if self.capture_speed < 0:
            raise InputError(f"CableParams.capture_speed must be >= 0, got {self.capture_speed!r}")
        if self.event_tolerance <= 0:
            raise InputError(
                f"CableParams.event_tolerance must be > 0, got {self.event_tolerance!r}"
            )
        n = self.max_events_per_step
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise InputError(f"CableParams.max_events_per_step must be an integer >= 1, got {n!r}")


@njit(cache=True)
def cable_kinematics(
    alpha: float, beta: float, alphad: float, betad: float
) -> tuple[float, float, float, float, float, float]:
    """The cable direction ``n`` and its rate ``dn/dt`` (1/s) from the swing angles and rates.

    ``n = (sin b, -sin a cos b, -cos a cos b)`` (``docs/conventions.md``), so
    ``dn/dt = n_a alpha_d + n_b beta_d`` with ``n_a = (0, -cos a cos b, sin a cos b)`` and
    ``n_b = (cos b, sin a sin b, cos a sin b)`` (``docs/model.md``). The kernel form of
    :func:`slungload.model.dynamics.cable_direction` and of the rate inside
    :func:`~slungload.model.dynamics.load_velocity` (checked against them in
    ``tests/unit/test_model_cable.py``).

    Returns
    -------
    tuple of 6 float
        ``(n_x, n_y, n_z, ndot_x, ndot_y, ndot_z)``.
    """
    sa, ca, sb, cb = math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)
    return (
        sb,
        -sa * cb,
        -ca * cb,
        cb * betad,
        -ca * cb * alphad + sa * sb * betad,
        sa * cb * alphad + ca * sb * betad,
    )


@njit(cache=True)
def swing_from_relative(
    rx: float, ry: float, rz: float, vx: float, vy: float, vz: float
) -> tuple[float, float, float, float]:
    """Swing angles and rates of a load at ``rho = r_load - r`` moving at ``rho_dot``.

    Parameters
    ----------
    rx, ry, rz : float
        Load position relative to the UAV, m (any length > 0).
    vx, vy, vz : float
        Load velocity relative to the UAV, m/s.

    Returns
    -------
    tuple of 4 float
        ``(alpha, beta, alpha_d, beta_d)``, rad and rad/s, of the direction
        ``n = rho / |rho|``; the rates are those of ``n`` (the radial part of
        ``rho_dot`` does not turn the cable and is dropped).
    """
    d = math.sqrt(rx * rx + ry * ry + rz * rz)
    nx, ny, nz = rx / d, ry / d, rz / d
    beta = math.asin(min(max(nx, -1.0), 1.0))
    alpha = math.atan2(-ny, -nz)
    sa, ca, sb, cb = math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)
    # n_dot = (rho_dot - (n . rho_dot) n) / d; its components along n_a and n_b
    # (n_a . n = n_b . n = 0, so the radial part drops out by itself)
    betad = (cb * vx + sa * sb * vy + ca * sb * vz) / d
    alphad = (-ca * cb * vy + sa * cb * vz) / (d * cb * cb)
    return alpha, beta, alphad, betad


@njit(cache=True)
def snap_impulse(v_n: float, M: float, m: float, restitution: float) -> float:
    """Magnitude of the snap impulse along the cable, N s.

    Parameters
    ----------
    v_n : float
        Separation speed ``n . (v_load - v_uav)`` just before the snap, m/s (> 0).
    M, m : float
        Masses of UAV and load, kg.
    restitution : float
        ``e`` in [0, 1].

    Returns
    -------
    float
        ``J = (1 + e) mu v_n``: the UAV receives ``+J n``, the load ``-J n`` (``n``
        the unit vector from the UAV to the load), after
        which ``n . (v_load - v_uav) = -e v_n``.

    Notes
    -----
    Newton's restitution law for two point masses joined by an inextensible string
    (e.g. Goldsmith, *Impact*, 1960, ch. 2; RotorTM's plastic case ``e = 0``): with
    ``v' = v + J n / M`` and ``v_load' = v_load - J n / m`` the separation speed
    becomes ``v_n - J (1/M + 1/m)``.
    """
    mu = M * m / (M + m)
    return (1.0 + restitution) * mu * v_n
