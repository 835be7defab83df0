"""The plant: a quadrotor UAV carrying a point load on a taut cable."""

from slungload.model.dynamics import (
    INPUT_NAMES,
    N_INPUTS,
    N_STATES,
    STATE_NAMES,
    STATE_UNITS,
    cable_direction,
    cable_tension,
    dynamics,
    dynamics_with_forces,
    linear_momentum,
    load_position,
    load_velocity,
    mechanical_energy,
    swing_energy,
    thrust_world,
    translational_accelerations,
)
from slungload.model.params import DEFAULT_PARAMS, PARAM_NAMES, Params, as_params

__all__ = [
    "DEFAULT_PARAMS",
    "INPUT_NAMES",
    "N_INPUTS",
    "N_STATES",
    "PARAM_NAMES",
    "STATE_NAMES",
    "STATE_UNITS",
    "Params",
    "as_params",
    "cable_direction",
    "cable_tension",
    "dynamics",
    "dynamics_with_forces",
    "linear_momentum",
    "load_position",
    "load_velocity",
    "mechanical_energy",
    "swing_energy",
    "thrust_world",
    "translational_accelerations",
]
