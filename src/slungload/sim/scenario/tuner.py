"""The fuzzy tuner a scenario names, read when the scenario is loaded (not at its first run)."""

from __future__ import annotations

from typing import Any

from slungload.conventions import CHANNELS
from slungload.errors import SlungloadError

__all__ = ["check_tuner"]


def check_tuner(scenario: Any, source: str = "<scenario>") -> None:
    """Read the fuzzy tuner of ``scenario`` now if a channel uses it, so a bad file fails on load.

    Raises
    ------
    SlungloadError
        The tuner file is missing or malformed; the message names ``source``,
        ``controller.tuner`` and the tuner file (with its line for ``.fis``).
    """
    from slungload.fuzzy import load_tuner

    ctrl = scenario.controller
    if not any(ctrl.channel_kind(c) == "fuzzy-pid" for c in CHANNELS):
        return
    from slungload.control.fuzzy_pid import FuzzyPIDConfig
    from slungload.control.pid import PIDConfig, PIDGains

    path = scenario.tuner_path()
    try:
        engine = load_tuner(path)
        # the cascade's own check of the tuner's shape (2 inputs, 3 outputs), here at load
        FuzzyPIDConfig(PIDConfig(PIDGains(0.0, 0.0, 0.0)), 1.0, 1.0, 0.0, 0.0, 0.0, tuner=engine)
    except SlungloadError as exc:
        msg = str(exc).replace("FuzzyPIDConfig.tuner", f"{path}: a tuner")
        raise type(exc)(f"{source}: field 'controller.tuner': {msg}") from None
