"""Short real runs for the figure, report and animation tests (python engine: no numba compile)."""

from __future__ import annotations

import functools

DURATION = 3.0
"""Simulated seconds: long enough for the start-up transient the figures zoom on."""


@functools.cache
def short_runs() -> dict:
    """``{"pid": Result, "fuzzy-pid": Result}`` of the paper scenario cut to DURATION s."""
    from slungload.experiment import simulate
    from slungload.sim.scenario import load_scenario

    out = {}
    for kind in ("pid", "fuzzy-pid"):
        s = load_scenario(
            "paper",
            controller=kind,
            overrides={"duration": DURATION, "simulation": {"engine": "python"}},
        )
        out[kind] = simulate(s)
    return out


def base_gains(result) -> dict:
    """``{channel: (kp0, ki0, kd0)}`` of a run's scenario."""
    from slungload.conventions import CHANNELS

    sc = result.scenario.controller
    return {c: (getattr(sc, c).kp, getattr(sc, c).ki, getattr(sc, c).kd) for c in CHANNELS}
