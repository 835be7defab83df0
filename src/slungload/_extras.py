"""The optional dependencies (``pip install 'slungload[EXTRA]'``), checked before work starts.

:func:`require_extra` is the one way a feature asks for an extra: it imports the
module or raises :class:`~slungload.errors.MissingExtra` naming the feature, the
module and the ``pip install`` line. Commands call it (directly or through
:func:`require_scenario_extras`) before their first simulation, not after it.
"""

from __future__ import annotations

import sys
from types import ModuleType
from typing import Any

from slungload.errors import MissingExtra

__all__ = [
    "EXTRA_MODULES",
    "MissingExtra",
    "install_hint",
    "require_extra",
    "require_scenario_extras",
]

EXTRA_MODULES = {
    "arena": "osqp",
    "rl": "gymnasium",
    "report": "plotly",
    "animation": "imageio_ffmpeg",
    "cluster": "distributed",
}
"""Extra of ``pyproject.toml`` -> the module a feature needs from it."""


def install_hint(extra: str) -> str:
    """``pip install 'slungload[EXTRA]'``."""
    return f"pip install 'slungload[{extra}]'"


def require_extra(extra: str, feature: str) -> ModuleType:
    """Import the module of ``extra`` (:data:`EXTRA_MODULES`) for ``feature``, or say how to get it.

    Parameters
    ----------
    extra : str
        A key of :data:`EXTRA_MODULES` (``"arena"``, ``"rl"`` ...).
    feature : str
        What needs it, for the message (``'controller.kind = "mpc"'``).

    Raises
    ------
    MissingExtra
        The module cannot be imported; the message names ``feature``, the module and
        the ``pip install`` line.
    """
    module = EXTRA_MODULES[extra]
    try:
        __import__(module)  # the import statement's hook, so a test can hide the module
    except ImportError:
        raise MissingExtra(
            f"{feature} needs {module}, which is not installed: {install_hint(extra)}"
        ) from None
    return sys.modules[module]


_KIND_EXTRAS = {"mpc": ("arena", 'controller.kind = "mpc" (its QP solver)')}
"""Controller kind -> (extra, feature) of what building it imports."""


def require_scenario_extras(scenario: Any) -> None:
    """Raise :class:`MissingExtra` now if flying ``scenario`` would need a missing extra."""
    need = _KIND_EXTRAS.get(scenario.controller.kind)
    if need is not None:
        require_extra(*need)
