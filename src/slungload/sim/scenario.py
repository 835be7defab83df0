"""Scenarios: everything one run needs, read from TOML and validated.

A scenario holds plant parameters, initial state, reference trajectory, the
controller of each channel with its gains, the fuzzy tuner, rates, limits,
disturbances, duration and integrator. Files are validated on load (unknown
keys, wrong types, NaN or inf, non-positive physical quantities, inconsistent
rates, unknown names): a bad file raises :class:`~slungload.errors.ConfigError`
naming the file, the field and what is allowed.

Angles inside are radians; in a file any angle field may instead be given in
degrees with the suffix ``_deg`` (``tilt_max_deg = 35``, ``alpha_deg = 10``).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, get_args

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from slungload.errors import ConfigError, SlungloadError
from slungload.model.aero import AirParams
from slungload.model.cable import CableParams
from slungload.model.dynamics import STATE_NAMES
from slungload.model.params import Params
from slungload.model.plant import PlantOptions
from slungload.model.rotors import RotorParams
from slungload.sim import trajectories as traj

MAX_SAMPLES = 10_000_000
"""Largest number of recorded samples (``duration / controller.inner_period``) of one run.

Each sample is a row of ~60 float64 values, so this bounds a run's memory at ~5 GB."""

SEED_MAX = 2**63 - 1  # TOML integers are 64-bit


def _number(value: Any) -> Any:
    """Refuse what pydantic's lax mode would turn into a number: booleans and strings."""
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"must be a number, got the boolean {value!r}")
    if isinstance(value, str | bytes):
        raise ValueError(f"must be a number, got the string {value!r} (write numbers unquoted)")
    return value


def _whole(value: Any) -> Any:
    """Accept whole numbers only (not 1.0, not true)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise ValueError(f"must be a whole number (an integer), got {value!r}")
    return int(value)


def _boolean(value: Any) -> Any:
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"must be true or false, got {value!r}")
    return bool(value)


def _text(value: Any) -> Any:
    if not isinstance(value, str):
        raise ValueError(f"must be a string, got {value!r}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError("must be valid Unicode text (it holds a lone surrogate)") from None
    return value


_Num = BeforeValidator(_number)
PosFloat = Annotated[float, Field(gt=0, allow_inf_nan=False), _Num]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False), _Num]
Finite = Annotated[float, Field(allow_inf_nan=False), _Num]
Limit = Annotated[float, Field(gt=0, allow_inf_nan=True), _Num]  # inf = no limit; NaN fails gt
Vec3 = tuple[Finite, Finite, Finite]
Bool = Annotated[bool, BeforeValidator(_boolean)]
Text = Annotated[str, BeforeValidator(_text)]

CONTROLLER_KINDS = ("pid", "fuzzy-pid")
ANGLE_STATES = ("phi", "theta", "psi", "alpha", "beta", "phid", "thetad", "psid", "alphad", "betad")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    # names of fields that are angles (rad) and may be written as <name>_deg in files
    angle_fields: ClassVar[tuple[str, ...]] = ()

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data: Any) -> Any:
        if not isinstance(data, Mapping):
            return data
        out = dict(data)
        angles = cls.angle_fields
        for key in list(out):
            if key.endswith("_deg") and key[:-4] in angles:
                stem = key[:-4]
                if stem in out:
                    raise ValueError(f"@{stem}: give either {stem} (rad) or {key} (deg), not both")
                value = out.pop(key)
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise ValueError(f"@{key}: must be a number of degrees, got {value!r}")
                try:
                    out[stem] = math.radians(float(value))
                except OverflowError:
                    raise ValueError(f"@{key}: {value!r} is too large") from None
        return out


class PlantConfig(_Strict):
    """Plant parameters (see :class:`slungload.model.Params`); Table 1 by default."""

    M: PosFloat = 1.8
    m: PosFloat = 0.2
    l: PosFloat = 0.3
    L: PosFloat = 0.2
    Ix: PosFloat = 0.03
    Iy: PosFloat = 0.03
    Iz: PosFloat = 0.04
    g: NonNegFloat = 9.81
    attitude: Literal["paper", "rigid-body"] = "paper"

    def params(self) -> Params:
        """The plant parameters as :class:`~slungload.model.Params`."""
        return Params(**self.model_dump(exclude={"attitude"}))


class InitialState(_Strict):
    """Initial state; components left out are zero. Angles rad (or ``*_deg``)."""

    angle_fields: ClassVar[tuple[str, ...]] = ANGLE_STATES
    x: Finite = 0.0
    y: Finite = 0.0
    z: Finite = 0.0
    phi: Finite = 0.0
    theta: Finite = 0.0
    psi: Finite = 0.0
    alpha: Finite = 0.0
    beta: Finite = 0.0
    xd: Finite = 0.0
    yd: Finite = 0.0
    zd: Finite = 0.0
    phid: Finite = 0.0
    thetad: Finite = 0.0
    psid: Finite = 0.0
    alphad: Finite = 0.0
    betad: Finite = 0.0

    def vector(self) -> np.ndarray:
        """The state vector, shape (16,), plant state order."""
        return np.array([getattr(self, n) for n in STATE_NAMES], dtype=float)


class HelixConfig(_Strict):
    """The paper's helix, eq. (20), by default."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw_amplitude",)
    kind: Literal["helix"] = "helix"
    radius: PosFloat = 1.0
    omega: Finite = 0.3
    climb_rate: Finite = 0.4
    z0: Finite = 3.0
    yaw_amplitude: Finite = 1.0
    yaw_omega: Finite = 1.0


class HoverConfig(_Strict):
    """Hold a point."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["hover"] = "hover"
    position: Vec3 = (0.0, 0.0, 0.0)
    yaw: Finite = 0.0


class StepConfig(_Strict):
    """A position step."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["step"] = "step"
    start: Vec3 = (0.0, 0.0, 0.0)
    end: Vec3 = (1.0, 1.0, 1.0)
    t_step: NonNegFloat = 1.0
    yaw: Finite = 0.0


class FigureEightConfig(_Strict):
    """A figure-eight at constant height."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["figure8"] = "figure8"
    amplitude: PosFloat = 1.0
    omega: Finite = 0.5
    height: Finite = 1.0
    center: tuple[Finite, Finite] = (0.0, 0.0)
    yaw: Finite = 0.0


class WaypointsConfig(_Strict):
    """Minimum-jerk segments through waypoints."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["waypoints"] = "waypoints"
    points: tuple[Vec3, ...] = Field(default=((0.0, 0.0, 1.0), (1.0, 0.0, 1.0)), min_length=1)
    segment_time: PosFloat = 5.0
    yaw: Finite = 0.0


TrajectoryConfig = Annotated[
    HelixConfig | HoverConfig | StepConfig | FigureEightConfig | WaypointsConfig,
    Field(discriminator="kind"),
]


class SimulationConfig(_Strict):
    """Integration settings and the checks that stop a run."""

    angle_fields: ClassVar[tuple[str, ...]] = ("beta_max", "attitude_max", "rate_max")
    dt: PosFloat = 0.001
    integrator: Literal["rk4", "solve_ivp"] = "rk4"
    engine: Literal["compiled", "python"] = "compiled"
    fuzzy_inference: Literal["exact", "table"] = "exact"
    beta_max: PosFloat = math.radians(85.0)
    attitude_max: PosFloat = math.radians(85.0)
    position_error_max: PosFloat = 100.0
    rate_max: PosFloat = 100.0
    on_slack: Literal["flag", "stop"] = "flag"

    @model_validator(mode="after")
    def _engine(self) -> SimulationConfig:
        if self.engine == "compiled" and self.integrator != "rk4":
            raise ValueError(
                'the compiled engine integrates with RK4 only; use engine = "python" '
                'for integrator = "solve_ivp"'
            )
        if self.engine == "python" and self.fuzzy_inference == "table":
            raise ValueError(
                'fuzzy_inference = "table" needs engine = "compiled" '
                "(the Python reference path evaluates the tuner exactly)"
            )
        return self

    @field_validator("beta_max", "attitude_max")
    @classmethod
    def _below_90(cls, v: float) -> float:
        if v >= math.pi / 2:
            raise ValueError(
                f"must be below 90 deg (the parametrisation is singular there), "
                f"got {math.degrees(v):.6g} deg"
            )
        return v


class LimitsConfig(_Strict):
    """Airframe limits: thrust in [0, thrust_max_ratio * (M + m) g], tilt, moments."""

    angle_fields: ClassVar[tuple[str, ...]] = ("tilt_max",)
    thrust_max_ratio: Annotated[float, Field(gt=1, allow_inf_nan=False), _Num] = 2.0
    tilt_max: PosFloat = math.radians(35.0)
    moment_max: PosFloat = 2.0

    @field_validator("tilt_max")
    @classmethod
    def _tilt(cls, v: float) -> float:
        if v >= math.pi / 2:
            raise ValueError(f"must be below 90 deg, got {math.degrees(v):.6g} deg")
        return v


class ChannelConfig(_Strict):
    """One channel: PID gains, limits, and the fuzzy PID's quantisation and output scales.

    Position and swing channels output accelerations (m/s^2), attitude channels
    angular accelerations (rad/s^2). ``ke`` and ``kec`` map the physical error and
    its rate into the tuner's universe; ``scale_k*`` map the tuner's outputs to
    physical gain corrections: ``Kp = max(Kp0 + scale_kp * dKp, 0)``.
    """

    kind: Literal["pid", "fuzzy-pid"] | None = None
    kp: NonNegFloat = 0.0
    ki: NonNegFloat = 0.0
    kd: NonNegFloat = 0.0
    output_limit: Limit = math.inf
    integral_limit: Limit = math.inf
    ke: PosFloat = 1.0
    kec: PosFloat = 1.0
    scale_kp: NonNegFloat = 0.0
    scale_ki: NonNegFloat = 0.0
    scale_kd: NonNegFloat = 0.0


class VehicleNominal(_Strict):
    """The controller's nominal plant knowledge; each field defaults to the true plant's."""

    M: PosFloat | None = None
    m: PosFloat | None = None
    L: PosFloat | None = None
    Ix: PosFloat | None = None
    Iy: PosFloat | None = None
    Iz: PosFloat | None = None
    g: NonNegFloat | None = None


class ControllerConfig(_Strict):
    """The eight-channel cascade, or a controller of the user's (``kind = "python"``).

    With ``kind = "python"``, ``class`` names it as ``"package.module:Name"`` and the
    ``[controller.options]`` table is passed to ``Name.from_scenario(scenario, **options)``
    where the class has that method, else to ``Name(**options)``
    (``docs/controllers.md``); the channel tables are then unused.
    """

    model_config = ConfigDict(populate_by_name=True, serialize_by_alias=True)

    kind: Literal["pid", "fuzzy-pid", "python"] = "pid"
    class_path: Text | None = Field(default=None, alias="class")
    options: dict[str, Any] | None = None
    tuner: Text = "paper"
    swing_enabled: Bool = True
    outer_period: PosFloat = 0.01
    inner_period: PosFloat = 0.001
    nominal: VehicleNominal = VehicleNominal()
    x: ChannelConfig = ChannelConfig()
    y: ChannelConfig = ChannelConfig()
    z: ChannelConfig = ChannelConfig()
    phi: ChannelConfig = ChannelConfig()
    theta: ChannelConfig = ChannelConfig()
    psi: ChannelConfig = ChannelConfig()
    alpha: ChannelConfig = ChannelConfig()
    beta: ChannelConfig = ChannelConfig()

    @model_validator(mode="after")
    def _rates(self) -> ControllerConfig:
        ratio = self.outer_period / self.inner_period
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"@outer_period: must be a whole multiple of controller.inner_period "
                f"({self.inner_period!r} s), got {self.outer_period!r} s"
            )
        return self

    @model_validator(mode="after")
    def _python_class(self) -> ControllerConfig:
        if self.kind == "python":
            if not self.class_path or ":" not in self.class_path:
                raise ValueError(
                    '@class: kind = "python" needs class = "package.module:Name", got '
                    f"{self.class_path!r}"
                )
        elif self.class_path is not None or self.options:
            raise ValueError(
                f'@kind: class and options are for kind = "python", but kind is {self.kind!r}'
            )
        return self

    def channel_kind(self, name: str) -> str:
        """The controller kind of channel ``name`` (its own, else the default)."""
        return getattr(self, name).kind or self.kind


class DisturbanceConfig(_Strict):
    """External forces on UAV and load, inertial frame; none by default.

    A constant wind force plus gusts: per axis a first-order Gauss-Markov process
    (Dryden-like low-pass filtered white noise) of standard deviation ``gust_std_*``
    (N) and correlation time ``gust_tau`` (s), sampled every controller period from
    the scenario's seed.
    """

    wind_force_uav: Vec3 = (0.0, 0.0, 0.0)
    wind_force_load: Vec3 = (0.0, 0.0, 0.0)
    gust_std_uav: NonNegFloat = 0.0
    gust_std_load: NonNegFloat = 0.0
    gust_tau: PosFloat = 1.0


class SensorConfig(_Strict):
    """White Gaussian noise on the measured state (standard deviations); none by default.

    Drawn every controller period from the scenario's seed; the controller sees
    ``x + noise``, the plant is unaffected.
    """

    angle_fields: ClassVar[tuple[str, ...]] = (
        "noise_attitude", "noise_swing", "noise_rate", "noise_swing_rate",
    )  # fmt: skip
    noise_position: NonNegFloat = 0.0
    noise_velocity: NonNegFloat = 0.0
    noise_attitude: NonNegFloat = 0.0
    noise_rate: NonNegFloat = 0.0
    noise_swing: NonNegFloat = 0.0
    noise_swing_rate: NonNegFloat = 0.0

    def std_vector(self) -> np.ndarray:
        """Standard deviation per state component, shape (16,), plant state order."""
        return np.array(
            [self.noise_position] * 3 + [self.noise_attitude] * 3 + [self.noise_swing] * 2
            + [self.noise_velocity] * 3 + [self.noise_rate] * 3 + [self.noise_swing_rate] * 2
        )  # fmt: skip


class ActuatorConfig(_Strict):
    """First-order lag of the rotors on every input U1..U4; off (0 s) by default."""

    motor_time_constant: NonNegFloat = 0.0


class RotorsConfig(_Strict):
    """Four rotors behind a mixer (``slungload.model.rotors``); present = on."""

    layout: Literal["x", "+"] = "x"
    k_f: PosFloat = 1.0e-5
    k_m: PosFloat = 1.6e-7
    thrust_max: PosFloat = 9.81
    time_constant: PosFloat = 0.03

    def params(self) -> RotorParams:
        """The rotors as :class:`~slungload.model.rotors.RotorParams`."""
        return RotorParams(**self.model_dump())


class AirConfig(_Strict):
    """Drag on UAV and load, wind as the air's velocity (``slungload.model.aero``); present = on."""

    rho: NonNegFloat = 1.225
    uav_drag_linear: NonNegFloat = 0.2
    uav_drag_quadratic: NonNegFloat = 0.025
    load_drag_coefficient: NonNegFloat = 1.05
    load_area: NonNegFloat = 0.01
    wind: Vec3 = (0.0, 0.0, 0.0)

    def params(self) -> AirParams:
        """The air as :class:`~slungload.model.aero.AirParams`."""
        return AirParams(**self.model_dump())


class CableConfig(_Strict):
    """The cable: always taut (the paper) or hybrid taut/slack (``slungload.model.cable``)."""

    model: Literal["taut", "hybrid"] = "taut"
    restitution: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False), _Num] = 0.0
    capture_speed: NonNegFloat = 1e-3
    event_tolerance: PosFloat = 1e-9
    max_events_per_step: Annotated[int, Field(ge=1, le=1000), BeforeValidator(_whole)] = 8

    def params(self) -> CableParams:
        """The cable as :class:`~slungload.model.cable.CableParams`."""
        return CableParams(**self.model_dump())


class Scenario(_Strict):
    """Everything one run needs."""

    name: Text = "custom"
    description: Text = ""
    duration: PosFloat = 60.0
    seed: Annotated[int, Field(ge=0, le=SEED_MAX), BeforeValidator(_whole)] = 0
    plant: PlantConfig = PlantConfig()
    initial: InitialState = InitialState()
    trajectory: TrajectoryConfig = HelixConfig()
    simulation: SimulationConfig = SimulationConfig()
    limits: LimitsConfig = LimitsConfig()
    controller: ControllerConfig = ControllerConfig()
    disturbance: DisturbanceConfig = DisturbanceConfig()
    sensors: SensorConfig = SensorConfig()
    actuators: ActuatorConfig = ActuatorConfig()
    rotors: RotorsConfig | None = None
    air: AirConfig | None = None
    cable: CableConfig = CableConfig()
    # where relative paths (the tuner file) are resolved; not written back
    base_dir: str | None = Field(default=None, exclude=True)

    @model_validator(mode="before")
    @classmethod
    def _trajectory_kind(cls, data: Any) -> Any:
        # [trajectory] without kind is the default helix (docs/scenario.md)
        if isinstance(data, Mapping):
            tr = data.get("trajectory")
            if isinstance(tr, Mapping) and "kind" not in tr:
                return {**data, "trajectory": {"kind": "helix", **tr}}
        return data

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        ctrl, sim = self.controller, self.simulation
        ratio = ctrl.inner_period / sim.dt
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"@controller.inner_period: must be a whole multiple of simulation.dt "
                f"({sim.dt!r} s), got {ctrl.inner_period!r} s"
            )
        if self.duration < ctrl.outer_period:
            raise ValueError(
                f"@duration: must be at least one controller.outer_period "
                f"({ctrl.outer_period!r} s), got {self.duration!r} s"
            )
        samples = self.duration / ctrl.inner_period
        if abs(samples - round(samples)) > 1e-9 * max(1.0, samples):
            raise ValueError(
                f"@duration: must be a whole multiple of controller.inner_period "
                f"({ctrl.inner_period!r} s), got {self.duration!r} s"
            )
        if samples > MAX_SAMPLES:
            raise ValueError(
                f"@duration: {self.duration!r} s at controller.inner_period "
                f"{ctrl.inner_period!r} s is {samples:.3g} samples; at most {MAX_SAMPLES:,} "
                "fit in memory (shorten the run or lengthen the period)"
            )
        if abs(self.initial.beta) >= sim.beta_max:
            raise ValueError(
                f"@initial.beta: must be within simulation.beta_max "
                f"({math.degrees(sim.beta_max):.1f} deg), got "
                f"{math.degrees(self.initial.beta):.1f} deg"
            )
        for name in ("phi", "theta"):
            v = getattr(self.initial, name)
            if abs(v) >= sim.attitude_max:
                raise ValueError(
                    f"@initial.{name}: must be within simulation.attitude_max "
                    f"({math.degrees(sim.attitude_max):.1f} deg), got {math.degrees(v):.1f} deg"
                )
        tau = self.actuators.motor_time_constant
        if self.rotors is not None and tau > 0:
            raise ValueError(
                "@actuators.motor_time_constant: must be 0 with [rotors] (the rotors have "
                f"their own motor lag, rotors.time_constant), got {tau!r} s"
            )
        if self.plant_options() != PlantOptions() and sim.integrator != "rk4":
            raise ValueError(
                "@simulation.integrator: the optional plant terms ([plant] attitude, [rotors], "
                '[air], [cable] model = "hybrid") integrate with RK4 only, '
                f"got {sim.integrator!r}"
            )
        if self.cable.model == "hybrid" and sim.on_slack == "stop":
            raise ValueError(
                '@simulation.on_slack: "stop" contradicts [cable] model = "hybrid" (the cable '
                'may go slack and the run goes on); use "flag"'
            )
        return self

    def plant_options(self) -> PlantOptions:
        """The optional plant terms this scenario switches on (all off by default)."""
        return PlantOptions(
            attitude=self.plant.attitude,
            rotors=self.rotors.params() if self.rotors is not None else None,
            air=self.air.params() if self.air is not None else None,
            cable=self.cable.params() if self.cable.model == "hybrid" else None,
        )

    def with_controller(self, kind: str) -> Scenario:
        """A copy with every channel's controller kind set to ``kind`` (pid or fuzzy-pid)."""
        if kind not in CONTROLLER_KINDS:
            raise ConfigError(
                f"unknown controller {kind!r}; allowed: {', '.join(CONTROLLER_KINDS)}"
            )
        channels = {c: getattr(self.controller, c).model_copy(update={"kind": None}) for c in _CH}
        ctrl = self.controller.model_copy(update={"kind": kind, **channels})
        return self.model_copy(update={"controller": ctrl})

    def to_dict(self) -> dict[str, Any]:
        """The scenario as plain data (TOML-ready: no None values)."""
        return _drop_none(self.model_dump(mode="python"))

    def tuner_path(self) -> str:
        """The tuner reference: ``"paper"`` or an absolute path to a .toml/.fis file."""
        t = self.controller.tuner
        if t == "paper":
            return t
        p = Path(t)
        if not p.is_absolute() and self.base_dir is not None:
            p = Path(self.base_dir) / p
        return str(p)

    def trajectory_object(self) -> traj.Trajectory:
        """The reference trajectory this scenario flies."""
        cfg = self.trajectory.model_dump()
        kind = cfg.pop("kind")
        return traj.TRAJECTORIES[kind](**cfg)


_CH = ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")


def _drop_none(d: Any) -> Any:
    if isinstance(d, dict):
        return {k: _drop_none(v) for k, v in d.items() if v is not None}
    if isinstance(d, list | tuple):
        return [_drop_none(v) for v in d]
    return d


_TRAJECTORY_BY_KIND: dict[str, type[BaseModel]] = {
    "helix": HelixConfig,
    "hover": HoverConfig,
    "step": StepConfig,
    "figure8": FigureEightConfig,
    "waypoints": WaypointsConfig,
}


def _model_at(path: list[Any]) -> type[BaseModel] | None:
    """The model class of the table at ``path`` (a pydantic error location), if any."""
    model: type[BaseModel] | None = Scenario
    i = 0
    while i < len(path):
        if model is None:
            return None
        key = path[i]
        if model is Scenario and key == "trajectory":
            model = _TRAJECTORY_BY_KIND.get(path[i + 1]) if i + 1 < len(path) else None
            i += 2
            continue
        field = model.model_fields.get(str(key))
        ann = field.annotation if field is not None else None
        if not isinstance(ann, type):  # X | None: the model class inside
            ann = next((a for a in get_args(ann) if isinstance(a, type)), None)
        model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        i += 1
    return model


def _unknown_key_message(loc: list[Any]) -> str:
    model = _model_at(loc[:-1])
    if model is None:
        return "unknown key (see docs/scenario.md for the allowed keys)"
    keys = [k for k in model.model_fields if k != "base_dir"]
    degs = [f"{k}_deg" for k in getattr(model, "angle_fields", ())]
    close = difflib.get_close_matches(str(loc[-1]), keys + degs, n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    allowed = ", ".join(keys)
    if degs:
        allowed += " (angles also as NAME_deg, in degrees)"
    return f"unknown key; {hint}allowed: {allowed}"


def _describe(err: Mapping[str, Any]) -> tuple[str, str]:
    """``(field, message)`` of one pydantic error, worded for the user."""
    raw = [p for p in err["loc"] if not str(p).startswith("function-")]
    typ, msg = err["type"], err["msg"]
    got = err.get("input")
    show_got = True
    if typ == "extra_forbidden":
        msg = _unknown_key_message(raw)
        show_got = False
    elif typ == "literal_error":
        msg = msg.replace("Input should be", "allowed:")
    elif typ == "union_tag_invalid":
        kinds = ", ".join(_TRAJECTORY_BY_KIND)
        msg, raw, show_got = (
            f"unknown kind {err.get('ctx', {}).get('tag')!r}; allowed: {kinds}",
            [*raw, "kind"],
            False,
        )
    elif typ in ("model_type", "model_attributes_type", "dict_type"):
        msg = "must be a table (e.g. [section] or {key = value, ...})"
    elif typ == "missing" and raw and isinstance(raw[-1], int):
        raw, msg = raw[:-1], "too few values (a fixed-length list; see docs/scenario.md)"
        show_got = False
    elif typ in ("too_long", "too_short"):
        ctx = err.get("ctx", {})
        bound = ctx.get("max_length") if typ == "too_long" else ctx.get("min_length")
        word = "at most" if typ == "too_long" else "at least"
        msg = f"must have {word} {bound} value(s), got {ctx.get('actual_length')}"
        show_got = False
    elif typ in ("value_error", "assertion_error"):
        msg = msg.removeprefix("Value error, ").removeprefix("Assertion failed, ")
        show_got = False
        if msg.startswith("@"):  # "@field.path: text": the validator names the field
            sub, _, msg = msg[1:].partition(": ")
            raw = [*raw, *sub.split(".")]
    msg = msg.replace("Input should be", "must be")
    # discriminated unions put the tag in the path; drop it for readability
    if len(raw) >= 2 and raw[0] == "trajectory" and raw[1] in _TRAJECTORY_BY_KIND:
        raw = [raw[0], *raw[2:]]
    loc = ".".join(str(p) for p in raw)
    if show_got and isinstance(got, Mapping):
        msg += " (got a table)"
    elif show_got and isinstance(got, list | tuple):
        msg += " (got a list)"
    elif show_got and got is not None:
        msg += f" (got {got!r})"
    return loc, msg


def _format_validation_error(exc: ValidationError, source: str) -> str:
    """One line per problem, at most two lines: ``source: field 'a.b': what is allowed``."""
    described = [_describe(e) for e in exc.errors()]
    lines = []
    for loc, msg in described[:1]:
        where = f"field '{loc}'" if loc else "top level"
        lines.append(f"{source}: {where}: {msg}")
    rest = described[1:]
    if len(rest) == 1:
        loc, msg = rest[0]
        lines.append(f"{source}: {f'field {loc!r}' if loc else 'top level'}: {msg}")
    elif rest:
        fields = ", ".join(repr(loc) for loc, _ in rest[:5]) + (", ..." if len(rest) > 5 else "")
        lines.append(f"... and {len(rest)} more problems, in {fields}")
    return "\n".join(lines)


def scenario_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base_dir: str | None = None
) -> Scenario:
    """Validate ``data`` into a :class:`Scenario`; raise ConfigError naming ``source`` and field."""
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{source}: a scenario must be a table of keys, got {type(data).__name__}"
        )
    if "base_dir" in data:
        raise ConfigError(
            f"{source}: field 'base_dir': unknown key (set by the loader, not a file)"
        )
    try:
        return Scenario.model_validate({**data, "base_dir": base_dir})
    except ValidationError as exc:
        raise ConfigError(_format_validation_error(exc, source)) from None


BUILTIN_SCENARIOS = ("paper", "realistic", "slack-catch")
_BUILTIN_BASE = {"realistic": "paper", "slack-catch": "paper"}
"""Built-in scenarios written as differences from another built-in."""


def load_scenario(
    path_or_name: str | Path = "paper",
    controller: str | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> Scenario:
    """Load a scenario from a TOML file, or a built-in one by name.

    Parameters
    ----------
    path_or_name : str or Path
        ``"paper"`` (the paper's experiment, built in) or a path to a TOML file.
    controller : {"pid", "fuzzy-pid"}, optional
        Put this controller kind on every channel.
    overrides : mapping, optional
        Nested dict merged into the file's data before validation, e.g.
        ``{"plant": {"m": 0.5}}``.

    Raises
    ------
    ConfigError
        Missing or unreadable file, malformed TOML, or a field that fails validation.
    """
    name = str(path_or_name)
    if name in BUILTIN_SCENARIOS and not Path(name).exists():
        text = resources.files("slungload.data").joinpath(f"{name}.toml").read_text()
        source, base = f"built-in scenario '{name}'", None
    else:
        path = Path(name)
        source, base = str(path), str(path.resolve().parent)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ConfigError(
                f"{path}: no such scenario file (built-in names: {', '.join(BUILTIN_SCENARIOS)})"
            ) from None
        except OSError as exc:
            why = exc.strerror or str(exc)
            raise ConfigError(f"{path}: cannot read scenario file: {why}") from None
        except UnicodeDecodeError as exc:
            raise ConfigError(
                f"{path}: cannot read scenario file: not UTF-8 text "
                f"(byte 0x{exc.object[exc.start]:02x} at offset {exc.start})"
            ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: malformed TOML: {exc}") from None
    if base is None and name in _BUILTIN_BASE:
        parent = resources.files("slungload.data").joinpath(f"{_BUILTIN_BASE[name]}.toml")
        data = deep_merge(tomllib.loads(parent.read_text()), data)
    if overrides:
        data = deep_merge(data, overrides)
    scenario = scenario_from_dict(data, source, base)
    if controller is not None:
        scenario = scenario.with_controller(controller)
    check_tuner(scenario, source)
    return scenario


def check_tuner(scenario: Scenario, source: str = "<scenario>") -> None:
    """Read the fuzzy tuner of ``scenario`` now if a channel uses it, so a bad file fails on load.

    Raises
    ------
    SlungloadError
        The tuner file is missing or malformed; the message names ``source``,
        ``controller.tuner`` and the tuner file (with its line for ``.fis``).
    """
    ctrl = scenario.controller
    if not any(ctrl.channel_kind(c) == "fuzzy-pid" for c in _CH):
        return
    from slungload.sim.build import load_tuner  # sim.build imports this module

    try:
        load_tuner(scenario.tuner_path())
    except SlungloadError as exc:
        text = str(exc).removeprefix("controller.tuner: ")
        raise type(exc)(f"{source}: field 'controller.tuner': {text}") from None
    except UnicodeDecodeError:  # the tuner readers let this through (see docs/errors.md)
        raise ConfigError(
            f"{source}: field 'controller.tuner': {scenario.tuner_path()}: not a UTF-8 text file"
        ) from None


_VARIANT_TABLES = ("trajectory",)


def deep_merge(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """Recursively merge ``update`` into a copy of ``base``.

    A ``trajectory`` table whose ``kind`` changes is replaced, not merged: the fields
    of one kind of trajectory mean nothing to another. (Other tables with a ``kind``,
    such as ``controller``, are merged: there ``kind`` is one setting among many.)
    """
    out = dict(base)
    for k, v in update.items():
        old = out.get(k)
        if (
            k in _VARIANT_TABLES
            and isinstance(v, Mapping)
            and isinstance(old, Mapping)
            and "kind" in v
            and v["kind"] != old.get("kind")
        ):
            out[k] = dict(v)
        elif isinstance(v, Mapping) and isinstance(old, Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = v
    return out


def scenario_to_toml(scenario: Scenario) -> str:
    """The scenario as TOML text that :func:`load_scenario` reads back to an equal scenario."""
    import tomli_w

    data = scenario.to_dict()
    if scenario.controller.tuner != "paper":
        # relative paths are relative to the scenario's folder: write the resolved
        # path, so the copy in a results folder finds the same tuner file
        data["controller"]["tuner"] = str(Path(scenario.tuner_path()).absolute())
    return tomli_w.dumps(data)
