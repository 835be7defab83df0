"""Gusts as air velocity: the ``[air] gust_std`` process of a run, per control period.

With ``[air]`` on, a gust is a velocity of the air (m/s) added to the steady
``wind``; UAV and load then feel the drag of their velocity relative to that air
(:func:`slungload.model.aero.drag_force`, the one drag law), so the gust's force is
not given but follows from the motion. The process is the Gauss-Markov generator of
the force gusts (:func:`slungload.sim.build.random_sequences`, called here with the
air's ``gust_std`` and ``gust_tau``, not a copy of it): per axis
``g_{k+1} = a g_k + s sqrt(1 - a^2) w_k``, ``a = exp(-T / tau)``, started stationary,
from the gust stream of the scenario's seed. It is the same stream the force gusts
would draw; the scenario refuses both at once (``@air.gust_std``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from slungload.sim.build import random_sequences
from slungload.sim.scenario import Scenario
from slungload.sim.scenario.schema import DisturbanceConfig, SensorConfig

__all__ = ["air_gust_velocities"]


def air_gust_velocities(
    scenario: Scenario, period: float | None = None
) -> NDArray[np.float64] | None:
    """The air's gust velocity per control period, shape (N + 1, 3), m/s; None when off.

    Parameters
    ----------
    scenario : Scenario
        A scenario with ``[air] gust_std > 0`` (else None is returned).
    period : float, optional
        Control period, s (default: ``controller.inner_period``); row ``k`` holds over
        ``[k T, (k + 1) T)``, inertial frame ``[x, y, z]``.
    """
    air = scenario.air
    if air is None or air.gust_std <= 0:
        return None
    as_forces = scenario.model_copy(
        update={
            "disturbance": DisturbanceConfig(gust_std_uav=air.gust_std, gust_tau=air.gust_tau),
            "sensors": SensorConfig(),
        }
    )
    gusts, _ = random_sequences(as_forces, period)
    assert gusts is not None
    return np.ascontiguousarray(gusts[:, :3])
