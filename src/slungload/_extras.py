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
    "fronts": "pymoo",
}
"""Extra of ``pyproject.toml`` -> the module a feature needs from it."""


def install_hint(extra: str) -> str:
    """``pip install 'slungload[EXTRA]'``."""
    return f"pip install 'slungload[{extra}]'"


def require_extra(extra: str, feature: str, modules: tuple[str, ...] | None = None) -> ModuleType:
    """Import the modules of ``extra`` for ``feature``, or say how to get them.

    Parameters
    ----------
    extra : str
        The extra of ``pyproject.toml`` (``"arena"``, ``"rl"`` ...).
    feature : str
        What needs it, for the message (``'controller.kind = "mpc"'``).
    modules : tuple of str, optional
        The modules to import (default: ``EXTRA_MODULES[extra]``); the first is returned.

    Raises
    ------
    MissingExtra
        The module cannot be imported; the message names ``feature``, the module and
        the ``pip install`` line.
    """
    names = modules or (EXTRA_MODULES[extra],)
    for module in names:
        try:
            __import__(module)  # the import statement's hook, so a test can hide the module
        except ImportError:
            raise MissingExtra(
                f"{feature} needs {module}, which is not installed: {install_hint(extra)}"
            ) from None
    return sys.modules[names[0]]


def require_scenario_extras(scenario: Any) -> None:
    """Raise :class:`MissingExtra` now if flying ``scenario`` needs a missing extra.

    What a controller kind needs is the registry's (``ControllerKind.extra`` and
    ``requires``, :mod:`slungload.control.registry`).
    """
    from slungload.control.registry import KINDS

    kind = KINDS.get(scenario.controller.kind)
    if kind is not None and kind.extra:
        require_extra(kind.extra, f'controller.kind = "{kind.name}"', kind.requires or None)
