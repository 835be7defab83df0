"""Many plants' bundles as one: every leaf stacked along a new first axis.

A kernel bundle (a NamedTuple of arrays, numbers and nested bundles) of ``n``
plants is :func:`stack`'s one bundle of the same class whose every leaf has the
plants along its first axis (a number becomes an array of ``n``). Compiled code
takes plant ``i``'s own bundle with :func:`row_of`: the same class and types, each
array a view of row ``i``, so every kernel written for one plant takes it as it is.
Taking a row costs neither an allocation nor a reference count, where an item of a
typed list costs one count per array it holds (about 200 ns for the loop's memory).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import types
from numba.extending import overload

__all__ = ["put_row", "row", "row_of", "stack"]


def _is_bundle(value: Any) -> bool:
    return isinstance(value, tuple) and hasattr(value, "_fields")


def stack(items: list[Any]) -> Any:
    """One bundle holding ``items`` (bundles of one class and shapes) along a first axis."""
    first = items[0]
    if _is_bundle(first):
        return type(first)(*(stack([getattr(b, f) for b in items]) for f in first._fields))
    return np.ascontiguousarray(np.stack([np.asarray(v) for v in items]))


def put_row(stacked: Any, i: int, item: Any, where: str = "bundle") -> None:
    """Row ``i`` of ``stacked`` becomes ``item`` (a bundle of the stacked one's class)."""
    if _is_bundle(stacked):
        for f in stacked._fields:
            put_row(getattr(stacked, f), i, getattr(item, f), f"{where}.{f}")
        return
    value = np.asarray(item)
    if value.shape != stacked.shape[1:]:
        raise ValueError(f"{where}: shape {value.shape}, the stacked rows are {stacked.shape[1:]}")
    stacked[i] = value


def row(stacked: Any, i: int) -> Any:
    """Row ``i`` of ``stacked`` as a bundle: arrays are views, numbers Python's."""
    if _is_bundle(stacked):
        return type(stacked)(*(row(v, i) for v in stacked))
    value = stacked[i]
    return value.item() if stacked.ndim == 1 else value


def row_of(stacked, i):  # type: ignore[no-untyped-def]
    """Row ``i`` of ``stacked`` as the bundle of one plant (compiled code only)."""
    raise NotImplementedError("row_of is called from compiled code only")


_ROWS: dict[Any, Any] = {}
_VIEWS: Any = {"_nrt": True}


# with the runtime while numba types it (no kernel may return a view without it); inlined,
# the view is the caller's, counted only where the caller counts
@overload(row_of, inline="always", jit_options=_VIEWS)
def _row_of(stacked, i):  # type: ignore[no-untyped-def]
    if isinstance(stacked, types.Array):
        return lambda stacked, i: stacked[i]
    cls = getattr(stacked, "instance_class", None)
    if cls is None or not hasattr(cls, "_fields"):
        return None
    if cls not in _ROWS:
        # the bundle's class, built of the rows of its fields: one function a class
        args = ", ".join(f"row_of(stacked.{f}, i)" for f in cls._fields)
        scope: dict[str, Any] = {"cls": cls, "row_of": row_of}
        exec(f"def impl(stacked, i):\n    return cls({args})\n", scope)
        _ROWS[cls] = scope["impl"]
    return _ROWS[cls]
