"""Whether a user's controller class may be imported: a scenario file is data, not a program.

A scenario names a class of the user's with ``[controller] kind = "python"`` and
``class = "package.module:Name"``; importing and building it runs that module's code.
Scenario files are exchanged like data, so slungload imports such a class only when the
user said so, in one of three ways:

* ``--allow-python-controller`` on the command line (any class), or the class named on
  the command line itself (``compare --controllers pid,my_pkg.mod:MyController``);
* :func:`allow_python_controllers` in Python (``slungload.allow_python_controllers()``);
* the environment variable ``SLUNGLOAD_ALLOW_PYTHON_CONTROLLERS``: ``*`` (any class) or
  a comma-separated list of ``package.module:Name``.

The permission lives in the environment so that worker processes of a sweep or a
tuning run inherit it. A controller object handed to ``slungload.simulate`` directly is
the caller's own code and needs no permission.
"""

from __future__ import annotations

import os
from collections.abc import Iterable

from slungload.errors import ConfigError

__all__ = ["ENV_VAR", "allow_python_controllers", "allowed", "check_allowed"]

ENV_VAR = "SLUNGLOAD_ALLOW_PYTHON_CONTROLLERS"
"""The environment variable holding the permission: ``*`` or class paths, comma-separated."""


def allow_python_controllers(classes: Iterable[str] | None = None) -> None:
    """Allow importing user controller classes named by scenarios: all, or ``classes``.

    Parameters
    ----------
    classes : iterable of str, optional
        ``"package.module:Name"`` of each class allowed; None allows any.
    """
    if classes is None:
        os.environ[ENV_VAR] = "*"
        return
    have = os.environ.get(ENV_VAR, "")
    if have.strip() == "*":
        return
    names = [n for n in have.split(",") if n.strip()] + [str(c) for c in classes]
    os.environ[ENV_VAR] = ",".join(dict.fromkeys(n.strip() for n in names))


def allowed(class_path: str) -> bool:
    """Whether ``class_path`` may be imported (module docstring)."""
    have = [n.strip() for n in os.environ.get(ENV_VAR, "").split(",") if n.strip()]
    return "*" in have or class_path in have


def check_allowed(class_path: str, where: str = "controller.class") -> None:
    """Raise ConfigError unless ``class_path`` may be imported, saying how to allow it."""
    if not allowed(class_path):
        raise ConfigError(
            f"{where}: {class_path!r} is Python code, and a scenario file runs no code unless "
            "you allow it: pass --allow-python-controller on the command line, call "
            "slungload.allow_python_controllers() in Python, or set "
            f"{ENV_VAR}={class_path} (docs/controllers.md, 'What a scenario file can do')"
        )
