"""Four rotors: thrust ``k_f w^2``, drag torque ``k_m w^2``, motor lag, and the mixer.

Geometry (body frame, z up along the thrust): rotor ``i`` (0..3) sits at
``L (cos a_i, sin a_i, 0)`` with ``a_i = pi/4 + i pi/2`` in the X layout and
``a_i = i pi/2`` in the + layout; rotors 0 and 2 spin counter-clockwise seen from
above (``s_i = +1``), rotors 1 and 3 clockwise (``s_i = -1``), so the reaction
torque of rotor ``i`` on the body is ``-s_i k_m w_i^2`` about body z. With rotor
thrusts ``f_i = k_f w_i^2`` the wrench in the plant's input units is

    U1 = sum f_i,   U2 = sum sin(a_i) f_i,   U3 = -sum cos(a_i) f_i,
    U4 = -sum s_i (k_m / k_f) f_i / L

(moments ``L U2``, ``L U3``, ``L U4``: ``r_i x f_i e_z = L (sin a_i, -cos a_i, 0) f_i``).
That 4 x 4 map ``A`` (:func:`RotorParams.allocation`) is invertible for both layouts;
the mixer applies ``A^-1`` to the commanded ``U`` and then the saturation priority of
:func:`mix`. Each rotor's thrust is kept in ``[0, T_max]``; the rotor speed follows
its command with a first-order lag ``tau w_dot = w_cmd - w``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload._jit import COUNTED_OPTIONS, njit
from slungload.errors import InputError

LAYOUTS: tuple[str, ...] = ("x", "+")
"""Rotor layouts: ``"x"`` (arms at 45 deg to the body axes) or ``"+"`` (arms on them)."""

SPIN = (1.0, -1.0, 1.0, -1.0)
"""Spin direction ``s_i`` of each rotor about body z (+1 counter-clockwise from above)."""


class PackedRotors(NamedTuple):
    """The kernel bundle of :class:`RotorParams`: SI numbers and the mixer matrices."""

    k_f: float
    k_m: float
    thrust_max: float
    time_constant: float
    # the 4 x 4 matrices flattened row by row into tuples (no reference counting in
    # the kernels): A[r, i] = allocation[4 r + i]
    allocation: tuple[float, ...]  # rotor thrusts -> (U1, U2, U3, U4)
    mixer: tuple[float, ...]  # its inverse


@dataclass(frozen=True)
class RotorParams:
    """Rotor, motor and layout parameters.

    Defaults are sized for the Table 1 airframe (2 kg with the load, arm 0.2 m): a
    10-inch propeller (``k_f = 1e-5 N s^2``, hover at about 700 rad/s, 6700 rpm),
    a drag-to-thrust ratio ``k_m / k_f = 0.016 m``, a thrust-to-weight ratio of 2
    (``T_max = 9.81 N`` per rotor) and a 30 ms motor time constant.

    Attributes
    ----------
    layout : {"x", "+"}
        Arm layout.
    k_f : float
        Thrust coefficient, N s^2 (thrust ``k_f w^2``, w in rad/s).
    k_m : float
        Drag-torque coefficient, N m s^2 (torque ``k_m w^2``).
    thrust_max : float
        Largest thrust of one rotor, N.
    time_constant : float
        First-order motor time constant, s (> 0).
    """

    layout: str = "x"
    k_f: float = 1.0e-5
    k_m: float = 1.6e-7
    thrust_max: float = 9.81
    time_constant: float = 0.03

    def __post_init__(self) -> None:
        if self.layout not in LAYOUTS:
            raise InputError(
                f"RotorParams.layout must be one of {', '.join(LAYOUTS)}, got {self.layout!r}"
            )
        for name in ("k_f", "k_m", "thrust_max", "time_constant"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(
                    f"RotorParams.{name} must be a real number, got {type(value).__name__}"
                )
            if not math.isfinite(value) or value <= 0:
                raise InputError(f"RotorParams.{name} must be finite and > 0, got {value!r}")

    @property
    def speed_max(self) -> float:
        """Rotor speed at ``T_max``, rad/s."""
        return math.sqrt(self.thrust_max / self.k_f)

    def angles(self) -> NDArray[np.float64]:
        """Arm angle ``a_i`` of each rotor from body x, rad, shape (4,)."""
        offset = math.pi / 4 if self.layout == "x" else 0.0
        return offset + np.arange(4, dtype=np.float64) * (math.pi / 2)

    def allocation(self, arm_length: float) -> NDArray[np.float64]:
        """Matrix ``A`` (4, 4) with ``(U1, U2, U3, U4) = A f`` (f: rotor thrusts, N).

        Parameters
        ----------
        arm_length : float
            ``L``: centre of mass to rotor axis, m (``Params.L``).
        """
        a = self.angles()
        spin = np.array(SPIN)
        return np.array(
            [
                np.ones(4),
                np.sin(a),
                -np.cos(a),
                -spin * (self.k_m / self.k_f) / arm_length,
            ]
        )

    def packed(self, arm_length: float) -> PackedRotors:
        """The bundle the kernels take, for arm length ``arm_length`` (m)."""
        A = self.allocation(arm_length)
        return PackedRotors(
            float(self.k_f),
            float(self.k_m),
            float(self.thrust_max),
            float(self.time_constant),
            tuple(float(v) for v in A.ravel()),
            tuple(float(v) for v in np.linalg.inv(A).ravel()),
        )

    def speeds_for(self, u: ArrayLike, arm_length: float) -> NDArray[np.float64]:
        """Steady rotor speeds (rad/s, shape (4,)) for the command ``u = U1..U4`` (N).

        The mixer's output turned into speeds: what the motors settle at, and a
        natural initial state (e.g. ``speeds_for([M_t g, 0, 0, 0], L)`` at hover).
        """
        pk = self.packed(arm_length)
        thrust, speed = np.empty(4), np.empty(4)
        mix(pk, np.asarray(u, dtype=np.float64), thrust)
        speed_command(pk, thrust, speed)
        return speed


# mix allocates its scratch, and the loop calls it (slungload._jit.COUNTED_OPTIONS)
@njit(**COUNTED_OPTIONS)
def mix(rot: PackedRotors, u: NDArray[np.float64], thrust: NDArray[np.float64]) -> None:
    """Rotor thrust commands (N) for ``u = (U1, U2, U3, U4)``, with saturation priority.

    Writes the four thrusts into ``thrust``; each is in ``[0, T_max]``.

    Notes
    -----
    ``f = A^-1 u`` splits into a collective part ``c = U1 / 4`` (the same on every
    rotor), a roll-pitch part ``d_rp`` (from ``U2``, ``U3``) and a yaw part ``d_y``
    (from ``U4``); the spread ``max f - min f`` of the moment parts is what must fit
    in ``[0, T_max]``. Priority, highest first:

    1. **Roll and pitch** are kept whole if their spread fits (``<= T_max``),
       otherwise scaled down together (the direction of the tilt moment is kept).
    2. **Total thrust**: the collective is moved to the nearest value for which
       every rotor can be kept in ``[0, T_max]`` with the roll-pitch part and some
       fraction ``k in [0, 1]`` of the yaw part (the feasible ``(c, k)`` set is a
       convex polygon; its extreme ``c`` are found exactly at its vertices).
    3. **Yaw** last: the largest ``k in [0, 1]`` that keeps every rotor in
       ``[0, T_max]`` with that collective (one linear bound per rotor).

    Roll and pitch (the authority that keeps the vehicle upright and steers it) are
    kept before total thrust, and yaw yields first, as in PX4's multicopter mixer
    (airmode off, without its 15 % thrust reduction for yaw) and ArduPilot's.
    A command that fits is passed through exactly.
    """
    B = rot.mixer
    tmax = rot.thrust_max
    drp = np.empty(4)
    dy = np.empty(4)
    for i in range(4):
        drp[i] = B[4 * i + 1] * u[1] + B[4 * i + 2] * u[2]
        dy[i] = B[4 * i + 3] * u[3]
    spread = drp.max() - drp.min()
    if spread > tmax:
        scale = tmax / spread
        for i in range(4):
            drp[i] *= scale
    # the collectives c for which some yaw fraction k in [0, 1] fits: the feasible
    # (c, k) set is a convex polygon; its extreme c lie at k = 0, 1 or where two of
    # the bounds -drp_i - k dy_i <= c <= tmax - drp_j - k dy_j meet
    ks = np.empty(2 + 2 * 12)
    ks[0], ks[1] = 0.0, 1.0
    n = 2
    for i in range(4):
        for j in range(4):
            den = dy[j] - dy[i]
            if i != j and den != 0.0:
                ks[n] = (drp[i] - drp[j]) / den  # lower bounds of i and j meet
                ks[n + 1] = (drp[i] - drp[j] + tmax) / den  # lower of i meets upper of j
                n += 2
    c_lo, c_hi = math.inf, -math.inf
    for q in range(n):
        kq = ks[q]
        if kq < 0.0 or kq > 1.0:
            continue
        lo, hi = -math.inf, math.inf
        for r in range(4):
            lo = max(lo, -drp[r] - kq * dy[r])
            hi = min(hi, tmax - drp[r] - kq * dy[r])
        if lo <= hi + 1e-12:
            c_lo = min(c_lo, lo)
            c_hi = max(c_hi, hi)
    c = min(max(B[0] * u[0], c_lo), c_hi)  # U1 / 4 (A^-1's first column is 1/4)
    # the largest yaw fraction that fits with this collective
    k = 1.0
    for r in range(4):
        base = c + drp[r]
        if dy[r] > 0.0:
            k = min(k, (tmax - base) / dy[r])
        elif dy[r] < 0.0:
            k = min(k, base / -dy[r])
    k = max(k, 0.0)
    for i in range(4):
        thrust[i] = min(max(c + drp[i] + k * dy[i], 0.0), tmax)


@njit(cache=True)
def rotor_wrench(rot: PackedRotors, speed: NDArray[np.float64], U: NDArray[np.float64]) -> None:
    """The wrench ``(U1, U2, U3, U4)`` (N) of rotors turning at ``speed`` (rad/s).

    Thrust ``min(k_f w^2, T_max)`` per rotor, mapped by the allocation matrix (whose
    last row is the drag torque ``-s_i k_m w^2 / L`` written per unit thrust).
    """
    A = rot.allocation
    for r in range(4):
        U[r] = 0.0
    for i in range(4):
        f = min(rot.k_f * speed[i] * speed[i], rot.thrust_max)
        for r in range(4):
            U[r] += A[4 * r + i] * f


@njit(cache=True)
def speed_command(
    rot: PackedRotors, thrust: NDArray[np.float64], speed: NDArray[np.float64]
) -> None:
    """Rotor speed (rad/s) that gives each thrust (N): ``sqrt(f / k_f)``."""
    for i in range(4):
        speed[i] = math.sqrt(max(thrust[i], 0.0) / rot.k_f)


@njit(cache=True)
def motor_rate(time_constant: float, speed_cmd: float, speed: float) -> float:
    """First-order motor: ``w_dot = (w_cmd - w) / tau``, rad/s^2."""
    return (speed_cmd - speed) / time_constant
