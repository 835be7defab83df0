"""Turn a validated :class:`~slungload.sim.scenario.Scenario` into the objects one run needs."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from slungload.control.cascade import (
    CHANNELS,
    CascadeConfig,
    CascadeController,
    Channel,
    Limits,
    VehicleConstants,
)
from slungload.control.fuzzy_pid import FuzzyPID, FuzzyPIDConfig
from slungload.control.pid import PID, PIDConfig, PIDGains
from slungload.errors import ConfigError
from slungload.fuzzy import FuzzyEngine
from slungload.model.params import Params
from slungload.sim.scenario import ChannelConfig, Scenario
from slungload.sim.simulator import ConstantWind, Disturbance, SafetyLimits
from slungload.sim.trajectories import Trajectory


@lru_cache(maxsize=8)
def load_tuner(ref: str) -> FuzzyEngine:
    """The fuzzy tuner named by a scenario: ``"paper"`` or a .toml / .fis path (cached)."""
    from slungload import fuzzy

    if ref == "paper":
        return fuzzy.paper_tuner()
    path = Path(ref)
    if not path.exists():
        raise ConfigError(f'controller.tuner: no such file {ref!r} (or use "paper")')
    if path.suffix.lower() == ".fis":
        return fuzzy.read_fis(path)
    if path.suffix.lower() == ".toml":
        return fuzzy.paper_tuner(path)
    raise ConfigError(f'controller.tuner: {ref!r} must be "paper", a .toml or a .fis file')


def pid_config(ch: ChannelConfig) -> PIDConfig:
    """The PID settings of one channel."""
    return PIDConfig(
        gains=PIDGains(ch.kp, ch.ki, ch.kd),
        output_limits=(-ch.output_limit, ch.output_limit),
        integral_limits=(-ch.integral_limit, ch.integral_limit),
        derivative_on="error",
    )


def build_channel(kind: str, ch: ChannelConfig, tuner_ref: str) -> Channel:
    """A PID or a fuzzy PID for one channel."""
    if kind == "pid":
        return PID(pid_config(ch))
    return FuzzyPID(
        FuzzyPIDConfig(
            pid=pid_config(ch),
            ke=ch.ke,
            kec=ch.kec,
            scale_kp=ch.scale_kp,
            scale_ki=ch.scale_ki,
            scale_kd=ch.scale_kd,
            tuner=load_tuner(tuner_ref),
        )
    )


def cascade_config(scenario: Scenario) -> CascadeConfig:
    """Rates, limits and nominal vehicle constants of the scenario's cascade."""
    plant, ctrl, lim = scenario.plant, scenario.controller, scenario.limits
    nom = {k: v for k, v in ctrl.nominal.model_dump().items() if v is not None}
    merged = {**plant.model_dump(), **nom}
    total_mass = merged["M"] + merged["m"]
    vehicle = VehicleConstants(
        total_mass=total_mass,
        g=merged["g"],
        L=merged["L"],
        Ix=merged["Ix"],
        Iy=merged["Iy"],
        Iz=merged["Iz"],
    )
    limits = Limits(
        thrust_max=lim.thrust_max_ratio * total_mass * merged["g"],
        tilt_max=lim.tilt_max,
        moment_max=lim.moment_max,
    )
    return CascadeConfig(
        vehicle=vehicle,
        limits=limits,
        outer_period=ctrl.outer_period,
        inner_period=ctrl.inner_period,
        swing_enabled=ctrl.swing_enabled,
    )


def build_controller(scenario: Scenario) -> CascadeController:
    """The eight-channel cascade of the scenario, each channel a PID or a fuzzy PID."""
    ctrl = scenario.controller
    tuner_ref = scenario.tuner_path()
    channels = {
        c: build_channel(ctrl.channel_kind(c), getattr(ctrl, c), tuner_ref) for c in CHANNELS
    }
    return CascadeController(cascade_config(scenario), channels)


@dataclass(frozen=True)
class RunSetup:
    """Everything :func:`~slungload.sim.simulator.run_closed_loop` takes."""

    params: Params
    controller: CascadeController
    trajectory: Trajectory
    x0: np.ndarray
    duration: float
    dt: float
    control_period: float
    disturbance: Disturbance | None
    safety: SafetyLimits
    integrator: str


def build_run(scenario: Scenario) -> RunSetup:
    """All the objects of one run of ``scenario``."""
    sim, dist = scenario.simulation, scenario.disturbance
    wind = None
    if any(dist.wind_force_uav) or any(dist.wind_force_load):
        wind = ConstantWind(tuple(dist.wind_force_uav), tuple(dist.wind_force_load))
    return RunSetup(
        params=scenario.plant.params(),
        controller=build_controller(scenario),
        trajectory=scenario.trajectory_object(),
        x0=scenario.initial.vector(),
        duration=scenario.duration,
        dt=sim.dt,
        control_period=scenario.controller.inner_period,
        disturbance=wind,
        safety=SafetyLimits(
            beta_max=sim.beta_max,
            position_error_max=sim.position_error_max,
            attitude_max=sim.attitude_max,
            stop_on_slack=sim.on_slack == "stop",
        ),
        integrator=sim.integrator,
    )
