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

import math
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from slungload.errors import ConfigError
from slungload.model.dynamics import STATE_NAMES
from slungload.model.params import Params
from slungload.sim import trajectories as traj

PosFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Limit = Annotated[float, Field(gt=0, allow_inf_nan=True)]  # inf = no limit; NaN fails gt
Vec3 = tuple[Finite, Finite, Finite]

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
                    raise ValueError(f"give either {stem} (rad) or {key} (deg), not both")
                value = out.pop(key)
                if isinstance(value, int | float) and not isinstance(value, bool):
                    value = math.radians(value)
                out[stem] = value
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

    def params(self) -> Params:
        """The plant parameters as :class:`~slungload.model.Params`."""
        return Params(**self.model_dump())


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

    angle_fields: ClassVar[tuple[str, ...]] = ("beta_max", "attitude_max")
    dt: PosFloat = 0.001
    integrator: Literal["rk4", "solve_ivp"] = "rk4"
    engine: Literal["compiled", "python"] = "compiled"
    fuzzy_inference: Literal["exact", "table"] = "exact"
    beta_max: PosFloat = math.radians(85.0)
    attitude_max: PosFloat = math.radians(85.0)
    position_error_max: PosFloat = 100.0
    on_slack: Literal["flag", "stop"] = "flag"

    @model_validator(mode="after")
    def _engine(self) -> SimulationConfig:
        if self.engine == "compiled" and self.integrator != "rk4":
            raise ValueError(
                'the compiled engine integrates with RK4 only; use engine = "python" '
                'for integrator = "solve_ivp"'
            )
        return self

    @field_validator("beta_max", "attitude_max")
    @classmethod
    def _below_90(cls, v: float) -> float:
        if v >= math.pi / 2:
            raise ValueError("must be below 90 deg (the parametrisation is singular there)")
        return v


class LimitsConfig(_Strict):
    """Airframe limits: thrust in [0, thrust_max_ratio * (M + m) g], tilt, moments."""

    angle_fields: ClassVar[tuple[str, ...]] = ("tilt_max",)
    thrust_max_ratio: Annotated[float, Field(gt=1, allow_inf_nan=False)] = 2.0
    tilt_max: PosFloat = math.radians(35.0)
    moment_max: PosFloat = 2.0

    @field_validator("tilt_max")
    @classmethod
    def _tilt(cls, v: float) -> float:
        if v >= math.pi / 2:
            raise ValueError("must be below 90 deg")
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
    """The eight-channel cascade."""

    kind: Literal["pid", "fuzzy-pid"] = "pid"
    tuner: str = "paper"
    swing_enabled: bool = True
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
                f"outer_period ({self.outer_period} s) must be a whole multiple of "
                f"inner_period ({self.inner_period} s)"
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


class Scenario(_Strict):
    """Everything one run needs."""

    name: str = "custom"
    description: str = ""
    duration: PosFloat = 60.0
    seed: Annotated[int, Field(ge=0)] = 0
    plant: PlantConfig = PlantConfig()
    initial: InitialState = InitialState()
    trajectory: TrajectoryConfig = HelixConfig()
    simulation: SimulationConfig = SimulationConfig()
    limits: LimitsConfig = LimitsConfig()
    controller: ControllerConfig = ControllerConfig()
    disturbance: DisturbanceConfig = DisturbanceConfig()
    sensors: SensorConfig = SensorConfig()
    actuators: ActuatorConfig = ActuatorConfig()
    # where relative paths (the tuner file) are resolved; not written back
    base_dir: str | None = Field(default=None, exclude=True)

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        ratio = self.controller.inner_period / self.simulation.dt
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"controller.inner_period ({self.controller.inner_period} s) must be a whole "
                f"multiple of simulation.dt ({self.simulation.dt} s)"
            )
        if self.duration < self.controller.outer_period:
            raise ValueError("duration must be at least one controller.outer_period")
        if abs(self.initial.beta) >= self.simulation.beta_max:
            raise ValueError(
                f"initial.beta ({math.degrees(self.initial.beta):.1f} deg) is beyond "
                f"simulation.beta_max ({math.degrees(self.simulation.beta_max):.1f} deg)"
            )
        return self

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


def _format_validation_error(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors()[:3]:
        loc = ".".join(str(p) for p in err["loc"] if not str(p).startswith("function-"))
        # discriminated unions put the tag in the path; drop it for readability
        loc = loc.replace("trajectory.helix", "trajectory").replace(
            "trajectory.hover", "trajectory"
        )
        for kind in ("step", "figure8", "waypoints"):
            loc = loc.replace(f"trajectory.{kind}", "trajectory")
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; see docs/scenario.md for the allowed keys)"
        elif err["type"] == "literal_error":
            msg = msg.replace("Input should be", "allowed:")
        where = f"field '{loc}'" if loc else "top level"
        got = err.get("input")
        got_txt = f" (got {got!r})" if got is not None and not isinstance(got, dict | list) else ""
        lines.append(f"{source}: {where}: {msg}{got_txt}")
    more = len(exc.errors()) - 3
    if more > 0:
        lines.append(f"... and {more} more problem(s)")
    return "\n".join(lines)


def scenario_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", base_dir: str | None = None
) -> Scenario:
    """Validate ``data`` into a :class:`Scenario`; raise ConfigError naming ``source`` and field."""
    try:
        return Scenario.model_validate({**data, "base_dir": base_dir})
    except ValidationError as exc:
        raise ConfigError(_format_validation_error(exc, source)) from None


BUILTIN_SCENARIOS = ("paper",)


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
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{path}: cannot read scenario file: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: malformed TOML: {exc}") from None
    if overrides:
        data = deep_merge(data, overrides)
    scenario = scenario_from_dict(data, source, base)
    if controller is not None:
        scenario = scenario.with_controller(controller)
    return scenario


def deep_merge(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """Recursively merge ``update`` into a copy of ``base``.

    A table whose ``kind`` changes (e.g. ``trajectory``) is replaced, not merged:
    the fields of one kind mean nothing to another.
    """
    out = dict(base)
    for k, v in update.items():
        old = out.get(k)
        if (
            isinstance(v, Mapping)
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
    return tomli_w.dumps(data)
