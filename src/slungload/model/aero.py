"""Air: drag on the UAV and on the load, with wind as the velocity of the air.

Both bodies feel a drag against their velocity relative to the air,
``v_rel = v - w`` (``w`` the wind, m/s, inertial frame):

    F = -(c_lin + c_quad |v_rel|) v_rel

For the UAV ``c_lin`` (N s/m) and ``c_quad`` (N s^2/m^2) lump the rotor-induced
(linear, "H-force"/blade-flapping) and the airframe's form drag (quadratic); for the
load ``c_lin = 0`` and ``c_quad = rho C_d A / 2`` (the drag equation). One kernel,
:func:`drag_force`, is the law for both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from slungload._jit import njit
from slungload.errors import InputError


@njit(cache=True)
def drag_force(
    vx: float,
    vy: float,
    vz: float,
    wx: float,
    wy: float,
    wz: float,
    c_lin: float,
    c_quad: float,
) -> tuple[float, float, float]:
    """Drag ``-(c_lin + c_quad |v - w|) (v - w)`` on a body, N (inertial frame).

    Parameters
    ----------
    vx, vy, vz : float
        Velocity of the body, m/s.
    wx, wy, wz : float
        Velocity of the air (wind), m/s.
    c_lin : float
        Linear drag coefficient, N s/m.
    c_quad : float
        Quadratic drag coefficient, N s^2/m^2 (``rho C_d A / 2`` for a bluff body).
    """
    ux, uy, uz = vx - wx, vy - wy, vz - wz
    k = c_lin + c_quad * math.sqrt(ux * ux + uy * uy + uz * uz)
    return -k * ux, -k * uy, -k * uz


class PackedAir(NamedTuple):
    """The kernel bundle of :class:`AirParams` (SI units)."""

    uav_lin: float
    uav_quad: float
    load_quad: float
    wind_x: float
    wind_y: float
    wind_z: float


def _check(owner: str, name: str, value: object, allow_negative: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{owner}.{name} must be a real number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v) or (not allow_negative and v < 0):
        allowed = "finite" if allow_negative else "finite and >= 0"
        raise InputError(f"{owner}.{name} must be {allowed}, got {value!r}")
    return v


@dataclass(frozen=True)
class AirParams:
    """Air density, drag coefficients and wind.

    Defaults are sized for the Table 1 airframe (1.8 kg quadrotor, 0.2 kg load).

    Attributes
    ----------
    rho : float
        Air density, kg/m^3 (ISA sea level).
    uav_drag_linear : float
        Linear drag coefficient of the UAV, N s/m (rotor drag of a 2 kg quadrotor is
        of order 0.1 to 0.5 N s/m; RotorPy's Hummingbird, 0.5 kg, uses about 0.05
        per axis).
    uav_drag_quadratic : float
        Quadratic drag coefficient of the UAV, N s^2/m^2 (``rho C_d A / 2`` with
        ``C_d A ~ 0.04 m^2``).
    load_drag_coefficient : float
        Drag coefficient ``C_d`` of the load (1.05 for a cube, 0.47 for a sphere).
    load_area : float
        Reference (frontal) area of the load, m^2 (a 10 cm cube).
    wind : tuple of 3 float
        Velocity of the air, inertial frame, m/s.
    """

    rho: float = 1.225
    uav_drag_linear: float = 0.2
    uav_drag_quadratic: float = 0.025
    load_drag_coefficient: float = 1.05
    load_area: float = 0.01
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("rho", "uav_drag_linear", "uav_drag_quadratic", "load_drag_coefficient"):
            _check("AirParams", name, getattr(self, name))
        _check("AirParams", "load_area", self.load_area)
        if not isinstance(self.wind, tuple | list) or len(self.wind) != 3:
            raise InputError(f"AirParams.wind must be 3 numbers (m/s), got {self.wind!r}")
        wind = tuple(
            _check("AirParams", f"wind[{i}]", w, allow_negative=True)
            for i, w in enumerate(self.wind)
        )
        object.__setattr__(self, "wind", wind)

    @property
    def load_drag_quadratic(self) -> float:
        """Quadratic drag coefficient of the load, ``rho C_d A / 2``, N s^2/m^2."""
        return 0.5 * self.rho * self.load_drag_coefficient * self.load_area

    def packed(self) -> PackedAir:
        """The bundle the kernels take."""
        return PackedAir(
            float(self.uav_drag_linear),
            float(self.uav_drag_quadratic),
            self.load_drag_quadratic,
            *self.wind,
        )
