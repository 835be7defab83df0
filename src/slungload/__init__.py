"""slungload: quadrotor with a cable-suspended load: model, fuzzy PID, anti-swing control.

The top-level API mirrors the command line::

    import slungload
    result = slungload.simulate(slungload.load_scenario("paper", controller="fuzzy-pid"))
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "load_scenario": ("slungload.sim.scenario", "load_scenario"),
    "Scenario": ("slungload.sim.scenario", "Scenario"),
    "simulate": ("slungload.experiment", "simulate"),
    "Result": ("slungload.experiment", "Result"),
    "SlungloadError": ("slungload.errors", "SlungloadError"),
    "ConfigError": ("slungload.errors", "ConfigError"),
    "allow_python_controllers": ("slungload.control.trust", "allow_python_controllers"),
    "register_kernel": ("slungload.control.kernels", "register_kernel"),
    "CompiledController": ("slungload.control.interface", "CompiledController"),
}

__all__ = ["CompiledController", "ConfigError", "Result", "Scenario", "SlungloadError",
           "__version__", "allow_python_controllers", "load_scenario", "register_kernel",
           "simulate"]  # fmt: skip


def __getattr__(name: str) -> Any:
    # imported on first use so that `import slungload` stays light
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'slungload' has no attribute {name!r}") from None
    import importlib

    return getattr(importlib.import_module(module), attr)
