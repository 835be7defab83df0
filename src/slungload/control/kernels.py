"""One entry point for every compiled controller: ``controller_step`` and ``controller_reset``.

A controller kind with a compiled step registers it here against the class of its
constant bundle (:func:`register_kernel`); the compiled loop calls
:func:`controller_step` with whatever bundle it is given, and numba picks the kind's
kernel from the bundle's type when it compiles the loop. So the loop is written once,
compiled (and cached on disk) once per kind, and knows no kind by name.

The protocol (``docs/controllers.md``, section "A compiled controller"):

* ``step(params, memory, y, ref, u)``: one inner period. ``params`` the kind's constant
  bundle (a NamedTuple), ``memory`` its working arrays, ``y`` (16) the measured state in
  plant order, ``ref`` (12) the reference sample (:data:`slungload.conventions.REFERENCE_NAMES`
  order); writes the command ``u`` (4) = [U1, U2, U3, U4], N;
* ``reset(params, memory)``: ``memory`` as before the first call.

Both are numba kernels (``njit``); a step allocates nothing and touches no Python object.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numba.extending import overload

from slungload._jit import KERNEL_OPTIONS

__all__ = [
    "controller_reset",
    "controller_step",
    "fresh_memory",
    "has_kernel",
    "register_kernel",
]

CACHED: Any = {"cache": True}
"""numba options of the overloads below: compiled once, cached on disk."""

_KERNELS: dict[type, tuple[Callable[..., Any], Callable[..., Any]]] = {}


def register_kernel(
    packed_class: type, step: Callable[..., Any], reset: Callable[..., Any]
) -> None:
    """Let the compiled loop fly bundles of ``packed_class`` with ``step`` and ``reset``.

    Parameters
    ----------
    packed_class : type
        The NamedTuple class of the kind's constant bundle (``LQIPacked`` ...); one
        kernel pair per class.
    step, reset : numba dispatcher
        ``step(params, memory, y, ref, u)`` and ``reset(params, memory)`` (module
        docstring).
    """
    _KERNELS[packed_class] = (step, reset)


def has_kernel(params: object) -> bool:
    """Whether bundles of ``params``'s class have a registered kernel pair."""
    return type(params) in _KERNELS


def fresh_memory(memory: Any) -> Any:
    """A copy of a kernel's ``memory`` bundle with arrays of its own (nested bundles too)."""
    if isinstance(memory, tuple) and hasattr(memory, "_fields"):
        return type(memory)(*(fresh_memory(v) for v in memory))
    if isinstance(memory, tuple):
        return tuple(fresh_memory(v) for v in memory)
    if isinstance(memory, np.ndarray):
        return memory.copy()
    return memory


def _kernels_for(params_type: Any) -> tuple[Callable[..., Any], Callable[..., Any]]:
    cls = getattr(params_type, "instance_class", None)
    if cls not in _KERNELS:
        raise TypeError(f"no compiled controller kernel registered for {params_type}")
    return _KERNELS[cls]


def controller_step(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
    """One inner period of the controller of ``params`` (compiled code only)."""
    raise NotImplementedError("controller_step is called from compiled code only")


def controller_reset(params, memory):  # type: ignore[no-untyped-def]
    """Reset the memory of the controller of ``params`` (compiled code only)."""
    raise NotImplementedError("controller_reset is called from compiled code only")


# Not inlined: numba's inlining of this overload, whose kernel inlines further kernels,
# gave wrong numbers on the cascade (and compiling the kernel's own function as the
# overload crashed). Compiled without reference counts (KERNEL_OPTIONS), the call
# costs a few nanoseconds.
@overload(controller_step, jit_options=KERNEL_OPTIONS)
def _controller_step(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
    step = _kernels_for(params)[0]

    def impl(params, memory, y, ref, u):  # type: ignore[no-untyped-def]
        step(params, memory, y, ref, u)

    return impl


@overload(controller_reset, jit_options=KERNEL_OPTIONS)
def _controller_reset(params, memory):  # type: ignore[no-untyped-def]
    reset = _kernels_for(params)[1]

    def impl(params, memory):  # type: ignore[no-untyped-def]
        reset(params, memory)

    return impl
