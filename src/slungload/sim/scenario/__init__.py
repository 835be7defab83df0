"""Scenarios: everything one run needs, read from TOML and validated.

A scenario holds plant parameters, initial state, reference trajectory, the
controller of each channel with its gains, the fuzzy tuner, rates, limits,
disturbances, sensors, actuators, duration and integrator. Files are validated on
load (unknown keys, wrong types, NaN or inf, non-positive physical quantities,
inconsistent rates, unknown names): a bad file raises
:class:`~slungload.errors.ConfigError` naming the file, the field and what is allowed.

Angles inside are radians; in a file any angle field may instead be given in
degrees with the suffix ``_deg`` (``tilt_max_deg = 35``, ``alpha_deg = 10``).

Modules: :mod:`~.schema` (the tables and keys, with meanings and units),
:mod:`~.messages` (validation errors worded for the user, shared with sweep specs),
:mod:`~.io` (load, merge, write commented TOML), :mod:`~.reference` (the field
table of ``docs/scenario.md``).
"""

from slungload.sim.scenario.io import (
    BUILTIN_SCENARIOS,
    NO_BASE,
    check_tuner,
    deep_merge,
    load_scenario,
    parse_setting,
    resolve_base,
    scenario_from_dict,
    scenario_to_toml,
    settings_overrides,
)
from slungload.sim.scenario.messages import format_validation_error
from slungload.sim.scenario.schema import (
    ANGLE_STATES,
    BASELINE_KINDS,
    CASCADE_KINDS,
    CHANNELS,
    CONTROLLER_KINDS,
    MAX_SAMPLES,
    PLANT_RENAMES,
    SEED_MAX,
    SHAPER_KINDS,
    ActuatorConfig,
    ADRCBandwidthsConfig,
    ChannelConfig,
    ControllerConfig,
    DisturbanceConfig,
    FigureEightConfig,
    GeometricConfig,
    HelixConfig,
    HoverConfig,
    InitialState,
    LimitsConfig,
    LQRConfig,
    MPCConfig,
    PlantConfig,
    Scenario,
    SensorConfig,
    ShaperConfig,
    SimulationConfig,
    StepConfig,
    TrajectoryConfig,
    VehicleNominal,
    WaypointsConfig,
)

__all__ = [
    "ANGLE_STATES",
    "BASELINE_KINDS",
    "BUILTIN_SCENARIOS",
    "CASCADE_KINDS",
    "CHANNELS",
    "CONTROLLER_KINDS",
    "MAX_SAMPLES",
    "NO_BASE",
    "PLANT_RENAMES",
    "SEED_MAX",
    "SHAPER_KINDS",
    "ADRCBandwidthsConfig",
    "ActuatorConfig",
    "ChannelConfig",
    "ControllerConfig",
    "DisturbanceConfig",
    "FigureEightConfig",
    "GeometricConfig",
    "HelixConfig",
    "HoverConfig",
    "InitialState",
    "LQRConfig",
    "LimitsConfig",
    "MPCConfig",
    "PlantConfig",
    "Scenario",
    "SensorConfig",
    "ShaperConfig",
    "SimulationConfig",
    "StepConfig",
    "TrajectoryConfig",
    "VehicleNominal",
    "WaypointsConfig",
    "check_tuner",
    "deep_merge",
    "format_validation_error",
    "load_scenario",
    "parse_setting",
    "resolve_base",
    "scenario_from_dict",
    "scenario_to_toml",
    "settings_overrides",
]
