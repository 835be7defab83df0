"""What the simulator needs of a controller, and what it hands one.

A controller is any object with an ``inner_period`` and the two methods of
:class:`Controller`. The simulator calls :meth:`Controller.update` every
``inner_period`` seconds (a whole multiple of the plant step) with the measured
16-state in plant order (``docs/conventions.md``; sensor noise applied where the
scenario has some) and the reference sampled at that instant, and holds the
returned ``[U1, U2, U3, U4]`` until the next call (zero-order hold). Time comes
from the simulator, never from the wall clock.

Two optional members feed the recorded columns ``out_*`` and ``kp_*``/``ki_*``/
``kd_*`` (NaN where a controller does not have them): ``outputs``, an array of
shape (8,) with one output per channel of :data:`slungload.conventions.CHANNELS`,
and ``gains()``, shape (8, 3). A class may define
``from_scenario(cls, scenario, **options)`` to read the nominal plant, limits and
periods from a scenario; otherwise a scenario's ``[controller.options]`` are
passed to its constructor (``docs/controllers.md``).
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["CompiledController", "Controller", "ReferencePoint"]


class ReferencePoint(NamedTuple):
    """The reference at one instant; vectors are ``(x, y, z)`` tuples, SI units.

    Attributes
    ----------
    position : tuple of 3 float
        Reference position of the UAV, m (inertial frame, z up).
    velocity : tuple of 3 float
        Its time derivative, m/s.
    acceleration : tuple of 3 float
        Its second time derivative, m/s^2.
    yaw : float
        Reference yaw angle, rad.
    yaw_rate : float
        Its time derivative, rad/s.
    yaw_acceleration : float
        Its second time derivative, rad/s^2.
    """

    position: tuple[float, float, float]
    velocity: tuple[float, float, float]
    acceleration: tuple[float, float, float]
    yaw: float
    yaw_rate: float
    yaw_acceleration: float


@runtime_checkable
class Controller(Protocol):
    """A controller the simulator can fly: built-in or a user's own.

    Attributes
    ----------
    inner_period : float
        Time between two calls of :meth:`update`, s; a whole multiple of the
        scenario's ``simulation.dt`` (an attribute or a property).
    """

    @property
    def inner_period(self) -> float:
        """Time between two calls of :meth:`update`, s."""
        ...

    def reset(self) -> None:
        """Forget all memory (integrators, filters, counters): called before each run."""
        ...

    def update(
        self, t: float, measurement: NDArray[np.float64], reference: ReferencePoint
    ) -> ArrayLike:
        """Return ``[U1, U2, U3, U4]`` for the next ``inner_period``.

        Parameters
        ----------
        t : float
            Time, s.
        measurement : ndarray, shape (16,)
            Measured state in plant order, SI units (read-only: do not keep it).
        reference : ReferencePoint
            The reference at ``t``.

        Returns
        -------
        array_like, shape (4,)
            Total thrust ``U1`` (N) and ``U2, U3, U4``, the roll, pitch and yaw
            moments divided by the arm length (N), as the plant takes them.
        """
        ...


class CompiledController(NamedTuple):
    """A controller as the compiled loop flies it (``docs/controllers.md``).

    A controller object that has a method ``compiled()`` returning one of these is
    flown in compiled code, with the same numbers as its ``update``: the kind's
    ``update`` calls ``step`` on the same bundles.

    Attributes
    ----------
    step : numba dispatcher
        ``step(params, memory, y, ref, u)``, registered with
        :func:`slungload.control.kernels.register_kernel` for ``type(params)``.
    reset : numba dispatcher
        ``reset(params, memory)``.
    params : NamedTuple
        The kind's constant bundle.
    memory : NamedTuple
        Its working arrays (the object's own: ``update`` and the loop share them), with
        ``memory.outputs`` (8) and ``memory.gains`` (8, 3), the arrays ``step`` writes each
        channel's output and gains into (recorded as ``out_*``, ``kp_*`` ...): fields, or
        properties naming arrays deeper in the memory.
    """

    step: Any
    reset: Any
    params: Any
    memory: Any

    def signals(self) -> tuple[Any, Any]:
        """``(outputs, gains)``: the arrays the loop records each period."""
        return self.memory.outputs, self.memory.gains
