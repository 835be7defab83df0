"""Turn a validated :class:`~slungload.sim.scenario.Scenario` into the objects one run needs."""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from slungload._extras import require_scenario_extras
from slungload.control.baselines import nominal_params
from slungload.control.cascade import (
    CHANNELS,
    CascadeConfig,
    CascadeController,
    Channel,
    Limits,
    VehicleConstants,
)
from slungload.control.fuzzy_pid import FuzzyPID, FuzzyPIDConfig
from slungload.control.interface import Controller
from slungload.control.pid import PID, PIDConfig, PIDGains
from slungload.control.registry import KINDS, PYTHON_KIND
from slungload.control.shaping import ShapedController, scenario_shaper
from slungload.control.trust import check_allowed
from slungload.errors import ConfigError, SlungloadError
from slungload.fuzzy import load_tuner
from slungload.model.params import Params, PlantPacked
from slungload.model.plant import PlantOptions, plant_state
from slungload.model.rigid_body import body_rates
from slungload.sim.loop import FullPlant, FullPlantPacked, RunPacked, new_full_memory
from slungload.sim.scenario import ChannelConfig, Scenario
from slungload.sim.simulator import SafetyLimits
from slungload.sim.trajectories import Trajectory


def pid_config(ch: ChannelConfig) -> PIDConfig:
    """The PID settings of one channel."""
    return PIDConfig(
        gains=PIDGains(ch.kp, ch.ki, ch.kd),
        output_limits=(-ch.output_limit, ch.output_limit),
        integral_limits=(-ch.integral_limit, ch.integral_limit),
        derivative_on=ch.derivative_on,
        derivative_filter_tau=ch.derivative_filter_tau,
    )


def build_channel(
    kind: str, ch: ChannelConfig, tuner_ref: str, inference: str = "exact"
) -> Channel:
    """A PID or a fuzzy PID for one channel (``inference``: the tuner's, exact or table)."""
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
            inference=inference,
        )
    )


def cascade_config(scenario: Scenario) -> CascadeConfig:
    """Rates, limits and nominal vehicle constants of the scenario's cascade."""
    ctrl, lim = scenario.controller, scenario.limits
    nominal = nominal_params(scenario)
    total_mass = nominal.M + nominal.m
    vehicle = VehicleConstants(
        total_mass=total_mass, g=nominal.g, L=nominal.L, Ix=nominal.Ix, Iy=nominal.Iy,
        Iz=nominal.Iz,
    )  # fmt: skip
    limits = Limits(
        thrust_max=lim.thrust_max_ratio * total_mass * nominal.g,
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


def controller_class(ref: str, trusted: bool = False) -> type:
    """The class named ``"package.module:Name"`` (``controller.class`` of a scenario).

    ``trusted``: a class of slungload's own registry; any other is imported only where
    the user allowed it (:mod:`slungload.control.trust`).
    """
    if not trusted:
        check_allowed(ref)
    module_name, _, attr = ref.partition(":")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # any failure to import is the user's file, not ours
        raise ConfigError(
            f"controller.class: cannot import module {module_name!r} of {ref!r} "
            f"({type(exc).__name__}: {exc}); is it installed or on PYTHONPATH?"
        ) from None
    obj: object = module
    for part in attr.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            raise ConfigError(f"controller.class: module {module_name!r} has no {attr!r}")
    if not isinstance(obj, type):
        raise ConfigError(f"controller.class: {ref!r} is not a class")
    return obj


def build_python_controller(scenario: Scenario) -> Controller:
    """The user's controller named by ``[controller] kind = "python"``, built with its options."""
    ctrl = scenario.controller
    assert ctrl.class_path is not None  # the schema requires it for kind = "python"
    cls = controller_class(ctrl.class_path)
    options = dict(ctrl.options or {})
    factory = getattr(cls, "from_scenario", None)
    try:
        obj = factory(scenario, **options) if callable(factory) else cls(**options)
    except SlungloadError:
        raise
    except Exception as exc:
        raise ConfigError(
            f"controller.options: building {ctrl.class_path} with {options!r} failed "
            f"({type(exc).__name__}: {exc})"
        ) from None
    check_controller(obj, scenario.simulation.dt, ctrl.class_path)
    return obj


def build_baseline(scenario: Scenario) -> Controller:
    """The registry's kind that ``[controller] kind`` names, from its table and the scenario.

    Raises
    ------
    ConfigError
        A kind whose extra is missing (the message says how to install it), or a
        design that fails for the table's values (naming the table).
    """
    entry = KINDS[scenario.controller.kind]
    require_scenario_extras(scenario)
    ref = entry.class_path
    cls: Any = controller_class(ref, trusted=True)  # a baseline class: it has from_scenario
    where = f"[{entry.table}]" if entry.table else "[controller]"
    try:
        obj = cls.from_scenario(scenario)
    except SlungloadError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    except Exception as exc:  # a design the table's values make impossible (no ARE solution)
        raise ConfigError(
            f"{where}: building the {entry.label} controller from the scenario failed "
            f"({type(exc).__name__}: {exc}); see {entry.page} for what each field allows"
        ) from None
    check_controller(obj, scenario.simulation.dt, ref)
    return obj


def check_controller(obj: object, dt: float, name: str) -> None:
    """Refuse an object the simulator cannot call, with a message naming what is missing."""
    missing = [m for m in ("reset", "update") if not callable(getattr(obj, m, None))]
    if missing:
        raise ConfigError(f"controller {name}: has no method(s) {', '.join(missing)}")
    period = getattr(obj, "inner_period", None)
    if isinstance(period, bool) or not isinstance(period, int | float) or not period > 0:
        raise ConfigError(
            f"controller {name}: inner_period must be a positive number of seconds, got {period!r}"
        )
    ratio = period / dt
    if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
        raise ConfigError(
            f"controller {name}: inner_period ({period!r} s) must be a whole multiple of "
            f"simulation.dt ({dt!r} s)"
        )


def build_controller(scenario: Scenario) -> CascadeController:
    """The eight-channel cascade of the scenario, each channel a PID or a fuzzy PID."""
    ctrl = scenario.controller
    tuner_ref = scenario.tuner_path()
    inference = scenario.simulation.fuzzy_inference
    channels = {
        c: build_channel(ctrl.channel_kind(c), getattr(ctrl, c), tuner_ref, inference)
        for c in CHANNELS
    }
    return CascadeController(cascade_config(scenario), channels)


def control_periods(duration: float, period: float) -> int:
    """Controller periods in a run of ``duration`` (s) at ``period`` (s): its last index."""
    return round(duration / period)


def random_sequences(
    scenario: Scenario, period: float | None = None
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Gust forces (N+1, 6) and sensor noise (N+1, 16) per control period, from the seed.

    ``None`` where the scenario switches them off. Gusts: per axis a first-order
    Gauss-Markov process ``g_{k+1} = a g_k + s sqrt(1 - a^2) w_k``, ``a = exp(-T/tau)``,
    started in its stationary distribution, so ``std(g) = s`` at every step. The two
    sequences come from independent child streams of ``numpy.random.SeedSequence(seed)``:
    switching one on does not change the other. ``period`` is the controller's
    (default: the scenario's ``controller.inner_period``), s.
    """
    period = scenario.controller.inner_period if period is None else period
    n = control_periods(scenario.duration, period) + 1
    gust_seed, noise_seed = np.random.SeedSequence(scenario.seed).spawn(2)
    dist, sens = scenario.disturbance, scenario.sensors
    gusts = None
    if dist.gust_std_uav > 0 or dist.gust_std_load > 0:
        from scipy.signal import lfilter  # imported here: scipy.signal costs ~1 s to import

        rng = np.random.default_rng(gust_seed)
        sigma = np.array([dist.gust_std_uav] * 3 + [dist.gust_std_load] * 3)
        a = np.exp(-period / dist.gust_tau)
        w = rng.standard_normal((n, 6))
        gusts = np.empty((n, 6))
        gusts[0] = sigma * w[0]
        b = sigma * np.sqrt(1.0 - a * a)
        # g_k = a g_{k-1} + b w_k as a linear filter, started from g_0
        gusts[1:] = lfilter([1.0], [1.0, -a], b * w[1:], axis=0, zi=(a * gusts[0])[None, :])[0]
    noise = None
    std = sens.std_vector()
    if np.any(std > 0):
        rng = np.random.default_rng(noise_seed)
        noise = rng.standard_normal((n, 16)) * std
    return gusts, noise


@dataclass(frozen=True)
class RunSetup:
    """Everything one run needs: the built objects and the run's settings.

    Attributes
    ----------
    params : Params
        The true plant (the controller has its own nominal knowledge).
    controller : CascadeController or Controller
        What flies it.
    trajectory : Trajectory
        The reference.
    x0 : ndarray, shape (16,)
        Initial state, plant order, SI units.
    duration, dt, control_period : float
        Simulated time, plant step and controller period, s.
    wind : ndarray, shape (6,)
        Steady force on the UAV (0:3) and the load (3:6), inertial frame, N.
    safety : SafetyLimits
        When a run is stopped.
    integrator : {"rk4", "solve_ivp"}
        Plant integrator (solve_ivp: the Python loop only, a reference).
    gusts, sensor_noise : ndarray or None
        Per-period gust forces (N + 1, 6; N) and sensor noise (N + 1, 16).
    motor_time_constant : float
        First-order lag of the applied input behind the command, s (0: none).
    plant_options : PlantOptions
        The optional plant terms (all off: the paper's plant, stepped by ``rk4_kernel``).
        ``x0`` keeps the paper plant's convention (slots 11..13 Euler-angle rates) whatever
        they are; the rigid body starts from the body rates they imply.
    """

    params: Params
    controller: CascadeController | Controller
    trajectory: Trajectory
    x0: np.ndarray
    duration: float
    dt: float
    control_period: float
    wind: np.ndarray
    safety: SafetyLimits
    integrator: str
    gusts: np.ndarray | None = None
    sensor_noise: np.ndarray | None = None
    motor_time_constant: float = 0.0
    plant_options: PlantOptions = field(default_factory=PlantOptions)

    @property
    def full_plant(self) -> bool:
        """Whether any optional plant term is on (then the loop steps the full plant)."""
        return self.plant_options != PlantOptions()

    def plant_state0(self) -> tuple[np.ndarray, int]:
        """The full plant's initial state (26) and cable mode: taut, rotors at hover."""
        opts = self.plant_options
        speeds = np.zeros(4)
        if opts.rotors is not None:
            speeds = opts.rotors.speeds_for([self.params.hover_thrust, 0, 0, 0], self.params.L)
        x0 = np.array(self.x0, dtype=float)
        if opts.attitude == "rigid-body":
            x0[11:14] = body_rates(x0[3], x0[4], x0[11], x0[12], x0[13])
        return plant_state(x0, self.params, rotor_speed=speeds)

    @property
    def n_control(self) -> int:
        """Controller periods of the run: its duration over the controller period."""
        return control_periods(self.duration, self.control_period)

    def packed(self) -> RunPacked:
        """The run's settings as the loop's kernels take them."""
        steps = round(self.control_period / self.dt)
        n_control = self.n_control
        tau = self.motor_time_constant
        return RunPacked(
            n_control=n_control,
            steps=steps,
            dt=float(self.dt),
            period=float(self.control_period),
            x0=np.ascontiguousarray(self.x0, dtype=float),
            wind=np.ascontiguousarray(self.wind, dtype=float),
            has_gust=self.gusts is not None,
            gusts=self.gusts if self.gusts is not None else np.zeros((1, 6)),
            has_noise=self.sensor_noise is not None,
            noise=self.sensor_noise if self.sensor_noise is not None else np.zeros((1, 16)),
            motor_decay=math.exp(-self.dt / tau) if tau > 0 else 0.0,
            hover_thrust=self.params.hover_thrust,
            safety=self.safety.packed(),
        )

    def full_packed(self) -> FullPlantPacked:
        """The full plant's constants, as :class:`~slungload.sim.loop.FullPlant` holds them."""
        xs0, mode0 = self.plant_state0()
        return FullPlantPacked(
            plant=self.plant_options.packed(self.params),
            xs0=xs0,
            mode0=int(mode0),
            safety_slack=replace(self.safety, beta_max=math.inf).packed(),
        )

    def plant_bundle(self, full: FullPlantPacked | None = None) -> PlantPacked | FullPlant:
        """The plant as :func:`~slungload.sim.loop.closed_loop` takes it.

        The paper's plant, or the full plant (``full``, default :meth:`full_packed`)
        with fresh working memory (room for the cable's ``max_events_per_step``).
        """
        if not self.full_plant:
            return self.params.packed()
        cable = self.plant_options.cable
        memory = new_full_memory(cable.max_events_per_step if cable is not None else 8)
        return FullPlant(self.full_packed() if full is None else full, memory)


def scenario_controller(scenario: Scenario) -> CascadeController | Controller:
    """The controller ``scenario`` flies: what ``[controller] kind`` names, behind ``[shaper]``.

    The cascade for a cascade kind of the registry (:mod:`slungload.control.registry`),
    any other kind from its table, the user's class for ``"python"`` (where the user
    allowed it, :mod:`slungload.control.trust`); wrapped in a
    :class:`~slungload.control.shaping.ShapedController` when ``[shaper] kind`` is not
    ``"none"``.
    """
    kind = scenario.controller.kind
    ctrl: CascadeController | Controller
    if kind == PYTHON_KIND:
        ctrl = build_python_controller(scenario)
    elif KINDS[kind].cascade:
        ctrl = build_controller(scenario)
    else:
        ctrl = build_baseline(scenario)
    shaper = scenario_shaper(scenario)
    if shaper is not None:
        ctrl = ShapedController(ctrl, shaper)
    return ctrl


def build_run(scenario: Scenario, controller: Controller | None = None) -> RunSetup:
    """All the objects of one run of ``scenario``.

    ``controller`` replaces the scenario's own (which is built otherwise, by
    :func:`scenario_controller`: the cascade, a baseline, or the user's class for
    ``kind = "python"``, behind the scenario's shaper if it has one).
    """
    sim, dist = scenario.simulation, scenario.disturbance
    ctrl: CascadeController | Controller
    if controller is not None:
        check_controller(controller, sim.dt, type(controller).__name__)
        ctrl = controller
    else:
        ctrl = scenario_controller(scenario)
    period = float(ctrl.inner_period)
    gusts, noise = random_sequences(scenario, period)
    return RunSetup(
        params=scenario.plant.params(),
        controller=ctrl,
        trajectory=scenario.trajectory_object(),
        x0=scenario.initial.vector(),
        duration=scenario.duration,
        dt=sim.dt,
        control_period=period,
        wind=np.array([*dist.wind_force_uav, *dist.wind_force_load], dtype=float),
        safety=SafetyLimits(
            beta_max=sim.beta_max,
            position_error_max=sim.position_error_max,
            attitude_max=sim.attitude_max,
            stop_on_slack=sim.on_slack == "stop",
            rate_max=sim.rate_max,
        ),
        integrator=sim.integrator,
        gusts=gusts,
        sensor_noise=noise,
        motor_time_constant=scenario.actuators.motor_time_constant,
        plant_options=scenario.plant_options(),
    )
