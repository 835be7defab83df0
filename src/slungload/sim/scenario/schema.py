"""The scenario schema: every table and key of a scenario file, with its meaning and unit.

Each field carries its meaning (``description``) and unit (``unit`` in
``json_schema_extra``); the unknown-key message, the comments of written scenario
files and the field table of ``docs/scenario.md`` are all read from here.

Plant and nominal keys are descriptive (``cable_length``, ``arm_length`` ...); the
paper's symbols (``l``, ``L`` ...) name them in descriptions and in
:class:`slungload.model.Params`. A file that still uses a symbol as a key is refused
with a message that says what to rename it to (:data:`PLANT_RENAMES`).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

from slungload.control.adrc import ADRCBandwidths, ADRCController
from slungload.control.geometric import GeometricController, GeometricGains
from slungload.control.lqr import LQIController, LQIWeights
from slungload.control.mpc import MPCController, MPCWeights
from slungload.control.registry import KINDS, PYTHON_KIND
from slungload.control.shaping import SHAPERS, make_shaper
from slungload.conventions import (
    CHANNELS,
    INNER_CHANNELS,
    PLANT_KEYS,
    POSITION_CHANNELS,
    STATE_NAMES,
    TABLE1,
)
from slungload.errors import ConfigError, shown
from slungload.model.aero import AirParams
from slungload.model.cable import CableParams
from slungload.model.params import Params
from slungload.model.plant import PlantOptions
from slungload.model.rotors import RotorParams
from slungload.sim import trajectories as traj

RECORD_BYTES_PER_SAMPLE = 1040
"""Memory a run needs per recorded sample (one per ``controller.inner_period``), bytes.

Measured: the peak resident memory of ``slungload run`` grows by 1040 bytes a sample
(369.6 MB at 10^5 samples, 673.9 MB at 4 x 10^5): the record's ~60 float64 columns and
the copies made while the metrics are computed and the time series saved."""

MAX_RUN_MEMORY = 4_000_000_000
"""Largest memory a run's record may need before it starts, bytes (4 GB)."""

MAX_SAMPLES = MAX_RUN_MEMORY // RECORD_BYTES_PER_SAMPLE
"""Largest number of recorded samples (``duration / controller.inner_period``) of one run."""

MIN_DT = 1e-6
"""Smallest plant step, s: below it a run of seconds takes hours and RK4's round-off grows."""

MIN_GRAVITY = 1e-3
"""Smallest gravity of a scenario, m/s^2 (Phobos has 5.7e-3): the thrust limits and the
cascade's hover terms scale with g, and with g^2 they underflow to zero."""

MAX_STEPS = 100_000_000
"""Largest number of plant steps (``duration / simulation.dt``) of one run (2 to 20 us
a step: up to about half an hour)."""

SEED_MAX = 2**63 - 1  # TOML integers are 64-bit


def _number(value: Any) -> Any:
    """Refuse what pydantic's lax mode would turn into a number: booleans and strings."""
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"must be a number, got the boolean {value!r}")
    if isinstance(value, str | bytes):
        raise ValueError(
            f"must be a number, got the string {shown(value)} (write numbers unquoted)"
        )
    return value


def _whole(value: Any) -> Any:
    """Accept whole numbers only (not 1.0, not true)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise ValueError(f"must be a whole number (an integer), got {shown(value)}")
    return int(value)


def _boolean(value: Any) -> Any:
    """Accept true or false only (not 1, not "yes")."""
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"must be true or false, got {shown(value)}")
    return bool(value)


def _text(value: Any) -> Any:
    """Accept valid Unicode strings only."""
    if not isinstance(value, str):
        raise ValueError(f"must be a string, got {shown(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError("must be valid Unicode text (it holds a lone surrogate)") from None
    return value


_Num = BeforeValidator(_number)
PosFloat = Annotated[float, Field(gt=0, allow_inf_nan=False), _Num]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False), _Num]
Finite = Annotated[float, Field(allow_inf_nan=False), _Num]
Gravity = Annotated[float, Field(ge=MIN_GRAVITY, allow_inf_nan=False), _Num]
Limit = Annotated[float, Field(gt=0, allow_inf_nan=True), _Num]  # inf = no limit; NaN fails gt
Vec3 = tuple[Finite, Finite, Finite]
Bool = Annotated[bool, BeforeValidator(_boolean)]
Text = Annotated[str, BeforeValidator(_text)]

CASCADE_KINDS = tuple(k.name for k in KINDS.values() if k.cascade)
"""Controller kinds of the eight-channel cascade (set per channel)."""
BASELINE_KINDS = tuple(k.name for k in KINDS.values() if not k.cascade)
"""The anti-swing baselines of ``docs/controllers/``, each configured by its own table."""
CONTROLLER_KINDS = tuple(KINDS)
"""What :meth:`Scenario.with_controller` puts on a scenario (``"python"`` needs a class)."""


def _one_of(allowed: tuple[str, ...]) -> Any:
    """A validator of a text field that must be one of ``allowed`` (the registry's kinds)."""

    def check(value: Any) -> Any:
        if value is not None and value not in allowed:
            raise ValueError(f"should be {_quoted(allowed, repr)}, got {value!r}")
        return value

    return check


def _quoted(names: tuple[str, ...], quote: Any = lambda n: f'"{n}"') -> str:
    """``"a", "b" or "c"``: names as a field's description lists them."""
    q = [quote(n) for n in names]
    return ", ".join(q[:-1]) + f" or {q[-1]}" if len(q) > 1 else q[0]


KindText = Annotated[str, BeforeValidator(_one_of((*CONTROLLER_KINDS, PYTHON_KIND))), Field()]
ChannelKindText = Annotated[str, BeforeValidator(_one_of(CASCADE_KINDS))]
SHAPER_KINDS = ("none", *SHAPERS)
ANGLE_STATES = ("phi", "theta", "psi", "alpha", "beta", "phid", "thetad", "psid", "alphad", "betad")


def field(
    default: Any, meaning: str, unit: str = "", default_text: str | None = None, **kw: Any
) -> Any:
    """A field with its ``meaning`` and ``unit`` (read by messages, docs and written files).

    ``default_text`` says in words what a ``None`` default stands for (``docs/scenario.md``).
    """
    extra: dict[str, Any] = {"unit": unit}
    if default_text is not None:
        extra["default_text"] = default_text
    return Field(default, description=meaning, json_schema_extra=extra, **kw)


def unit_of(info: Any) -> str:
    """The unit recorded by :func:`field` on a pydantic ``FieldInfo`` ('' if none)."""
    extra = info.json_schema_extra
    return str(extra.get("unit", "")) if isinstance(extra, dict) else ""


class _Strict(BaseModel):
    """Frozen, no unknown keys, no NaN; angle fields also as ``NAME_deg``; old names refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    # names of fields that are angles (rad) and may be written as <name>_deg in files
    angle_fields: ClassVar[tuple[str, ...]] = ()
    # keys of earlier versions -> the key that replaced them (refused with that advice)
    renamed: ClassVar[Mapping[str, str]] = {}

    @model_validator(mode="before")
    @classmethod
    def _degrees(cls, data: Any) -> Any:
        if not isinstance(data, Mapping):
            return data
        old = [k for k in data if k in cls.renamed]
        if old:
            raise ValueError(_rename_advice(cls, old))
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


def _rename_advice(model: type[_Strict], old: list[str]) -> str:
    """The message for keys the schema replaced: what to rename each to, with its meaning."""
    parts = []
    for k in old:
        new = model.renamed[k]
        info = model.model_fields[new]
        unit = unit_of(info)
        parts.append(f"{k} -> {new} ({info.description}{', ' + unit if unit else ''})")
    note = "; the cable length is cable_length" if "L" in old and "l" not in old else ""
    return (
        "the paper's symbols are no longer keys (l and L were easy to mix up); rename "
        + "; ".join(parts)
        + note
    )


# ------------------------------------------------------------------------------- plant
PLANT_RENAMES = PLANT_KEYS
"""Paper symbol (as in :class:`slungload.model.Params`) -> scenario key, ``[plant]`` and
``[controller.nominal]``."""


class PlantConfig(_Strict):
    """Plant parameters, Table 1 by default; :meth:`params` gives the model's symbols."""

    renamed: ClassVar[Mapping[str, str]] = PLANT_RENAMES
    uav_mass: PosFloat = field(TABLE1["M"], "UAV body mass M", "kg")
    load_mass: PosFloat = field(TABLE1["m"], "load mass m", "kg")
    cable_length: PosFloat = field(TABLE1["l"], "cable length l, suspension point to load", "m")
    arm_length: PosFloat = field(TABLE1["L"], "arm length L, body centre to rotor", "m")
    inertia_x: PosFloat = field(TABLE1["Ix"], "UAV moment of inertia Ix about body x", "kg m^2")
    inertia_y: PosFloat = field(TABLE1["Iy"], "UAV moment of inertia Iy about body y", "kg m^2")
    inertia_z: PosFloat = field(TABLE1["Iz"], "UAV moment of inertia Iz about body z", "kg m^2")
    gravity: Gravity = field(TABLE1["g"], "gravitational acceleration g", "m/s^2")
    attitude: Literal["paper", "rigid-body"] = field(
        "paper",
        'attitude model: "paper" (simplified Euler form) or "rigid-body" (body rates, '
        "Z-Y-X kinematics, gyroscopic term; docs/model.md)",
    )

    def params(self) -> Params:
        """The plant parameters as :class:`~slungload.model.Params` (the paper's symbols)."""
        return Params(**{sym: getattr(self, key) for sym, key in PLANT_RENAMES.items()})


class InitialState(_Strict):
    """Initial state; components left out are zero. Angles rad (or ``*_deg``)."""

    angle_fields: ClassVar[tuple[str, ...]] = ANGLE_STATES
    x: Finite = field(0.0, "UAV position x", "m")
    y: Finite = field(0.0, "UAV position y", "m")
    z: Finite = field(0.0, "UAV position z (up)", "m")
    phi: Finite = field(0.0, "roll angle", "rad")
    theta: Finite = field(0.0, "pitch angle", "rad")
    psi: Finite = field(0.0, "yaw angle", "rad")
    alpha: Finite = field(0.0, "swing angle alpha (docs/conventions.md)", "rad")
    beta: Finite = field(0.0, "swing angle beta (docs/conventions.md)", "rad")
    xd: Finite = field(0.0, "UAV velocity x", "m/s")
    yd: Finite = field(0.0, "UAV velocity y", "m/s")
    zd: Finite = field(0.0, "UAV velocity z", "m/s")
    phid: Finite = field(0.0, "roll rate", "rad/s")
    thetad: Finite = field(0.0, "pitch rate", "rad/s")
    psid: Finite = field(0.0, "yaw rate", "rad/s")
    alphad: Finite = field(0.0, "swing rate of alpha", "rad/s")
    betad: Finite = field(0.0, "swing rate of beta", "rad/s")

    def vector(self) -> np.ndarray:
        """The state vector, shape (16,), plant state order."""
        return np.array([getattr(self, n) for n in STATE_NAMES], dtype=float)


# -------------------------------------------------------------------------- trajectories
class HelixConfig(_Strict):
    """The paper's helix, eq. (20), by default."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw_amplitude",)
    kind: Literal["helix"] = field("helix", "trajectory kind")
    radius: PosFloat = field(1.0, "helix radius", "m")
    omega: Finite = field(0.3, "angular rate around the helix axis", "rad/s")
    climb_rate: Finite = field(0.4, "vertical speed", "m/s")
    z0: Finite = field(3.0, "height at t = 0", "m")
    yaw_amplitude: Finite = field(1.0, "yaw reference amplitude, psi = A cos(w t)", "rad")
    yaw_omega: Finite = field(1.0, "yaw reference angular frequency", "rad/s")


class HoverConfig(_Strict):
    """Hold a point."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["hover"] = field("hover", "trajectory kind")
    position: Vec3 = field((0.0, 0.0, 0.0), "point to hold [x, y, z]", "m")
    yaw: Finite = field(0.0, "yaw reference", "rad")


class StepConfig(_Strict):
    """A position step."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["step"] = field("step", "trajectory kind")
    start: Vec3 = field((0.0, 0.0, 0.0), "position before the step [x, y, z]", "m")
    end: Vec3 = field((1.0, 1.0, 1.0), "position after the step [x, y, z]", "m")
    t_step: NonNegFloat = field(1.0, "time of the step", "s")
    yaw: Finite = field(0.0, "yaw reference", "rad")


class FigureEightConfig(_Strict):
    """A figure-eight at constant height."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["figure8"] = field("figure8", "trajectory kind")
    amplitude: PosFloat = field(1.0, "half-width of the figure eight", "m")
    omega: Finite = field(0.5, "angular rate of the figure eight", "rad/s")
    height: Finite = field(1.0, "constant height z", "m")
    center: tuple[Finite, Finite] = field((0.0, 0.0), "centre [x, y]", "m")
    yaw: Finite = field(0.0, "yaw reference", "rad")


class WaypointsConfig(_Strict):
    """Minimum-jerk segments through waypoints."""

    angle_fields: ClassVar[tuple[str, ...]] = ("yaw",)
    kind: Literal["waypoints"] = field("waypoints", "trajectory kind")
    points: tuple[Vec3, ...] = field(
        ((0.0, 0.0, 1.0), (1.0, 0.0, 1.0)), "waypoints [[x, y, z], ...]", "m", min_length=1
    )
    segment_time: PosFloat = field(5.0, "time of each minimum-jerk segment", "s")
    yaw: Finite = field(0.0, "yaw reference", "rad")


TrajectoryConfig = Annotated[
    HelixConfig | HoverConfig | StepConfig | FigureEightConfig | WaypointsConfig,
    Field(discriminator="kind"),
]
TRAJECTORY_BY_KIND: dict[str, type[_Strict]] = {
    "helix": HelixConfig,
    "hover": HoverConfig,
    "step": StepConfig,
    "figure8": FigureEightConfig,
    "waypoints": WaypointsConfig,
}


# ------------------------------------------------------------------------ run settings
class SimulationConfig(_Strict):
    """Integration settings and the checks that stop a run."""

    angle_fields: ClassVar[tuple[str, ...]] = ("beta_max", "attitude_max", "rate_max")
    dt: PosFloat = field(0.001, "plant integration step", "s")
    integrator: Literal["rk4", "solve_ivp"] = field(
        "rk4", '"rk4", or "solve_ivp" (DOP853 over each step; needs engine = "python")'
    )
    engine: Literal["compiled", "python"] = field(
        "compiled", '"compiled" (numba closed loop) or "python" (the readable reference)'
    )
    fuzzy_inference: Literal["exact", "table"] = field(
        "exact",
        '"exact" (Mamdani centroid every step) or "table" (precomputed, bilinear; compiled)',
    )
    beta_max: PosFloat = field(
        math.radians(85.0), "stop when |beta| exceeds it (singular at 90 deg)", "rad"
    )
    attitude_max: PosFloat = field(
        math.radians(85.0), "stop when |roll| or |pitch| exceeds it", "rad"
    )
    position_error_max: PosFloat = field(
        100.0, "stop when the UAV is this far from its reference", "m"
    )
    rate_max: PosFloat = field(100.0, "stop when an attitude or swing rate exceeds it", "rad/s")
    on_slack: Literal["flag", "stop"] = field(
        "flag", 'slack cable: "flag" (record the intervals) or "stop" the run'
    )

    @field_validator("dt")
    @classmethod
    def _dt_bound(cls, dt: float) -> float:
        if dt < MIN_DT:
            raise ValueError(
                f"must be at least {MIN_DT:g} s (a run of seconds would take hours), got {dt!r}"
            )
        return dt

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
    thrust_max_ratio: Annotated[float, Field(gt=1, allow_inf_nan=False), _Num] = field(
        2.0, "largest thrust over the hover thrust (M + m) g", "1"
    )
    tilt_max: PosFloat = field(math.radians(35.0), "largest commanded tilt", "rad")
    moment_max: PosFloat = field(2.0, "largest roll, pitch or yaw moment", "N m")

    @field_validator("tilt_max")
    @classmethod
    def _tilt(cls, v: float) -> float:
        if v >= math.pi / 2:
            raise ValueError(f"must be below 90 deg, got {math.degrees(v):.6g} deg")
        return v


# ---------------------------------------------------------------------------- control
class ChannelConfig(_Strict):
    """One channel: PID gains, limits, and the fuzzy PID's quantisation and output scales.

    Position and swing channels output accelerations (m/s^2), attitude channels
    angular accelerations (rad/s^2). ``ke`` and ``kec`` map the physical error and
    its rate into the tuner's universe; ``scale_k*`` map the tuner's outputs to
    physical gain corrections: ``Kp = max(Kp0 + scale_kp * dKp, 0)``.
    """

    kind: ChannelKindText | None = field(
        None,
        f"this channel's controller, {_quoted(CASCADE_KINDS)} (default: controller.kind)",
    )
    kp: NonNegFloat = field(0.0, "proportional gain (fuzzy PID: base Kp0)", "out/err")
    ki: NonNegFloat = field(0.0, "integral gain (fuzzy PID: base Ki0)", "out/(err s)")
    kd: NonNegFloat = field(0.0, "derivative gain (fuzzy PID: base Kd0)", "out s/err")
    output_limit: Limit = field(math.inf, "symmetric limit of the output (inf: none)", "out")
    integral_limit: Limit = field(
        math.inf, "symmetric clamp of the stored integral term (inf: none)", "out"
    )
    ke: PosFloat = field(1.0, "fuzzy PID: error -> tuner input e", "1/err")
    kec: PosFloat = field(1.0, "fuzzy PID: error rate -> tuner input ec", "s/err")
    scale_kp: NonNegFloat = field(0.0, "fuzzy PID: Kp change per unit of tuner dKp", "out/err")
    scale_ki: NonNegFloat = field(0.0, "fuzzy PID: Ki change per unit of tuner dKi", "out/(err s)")
    scale_kd: NonNegFloat = field(0.0, "fuzzy PID: Kd change per unit of tuner dKd", "out s/err")
    derivative_on: Literal["error", "measurement"] = field(
        "error",
        "the derivative term acts on the error rate, or on minus the measured rate "
        '("measurement": no kick when the reference jumps)',
    )
    derivative_filter_tau: NonNegFloat = field(
        0.0, "time constant of a first-order low-pass on the rates (0: none)", "s"
    )


class VehicleNominal(_Strict):
    """The controller's nominal plant knowledge; each field defaults to the true plant's."""

    renamed: ClassVar[Mapping[str, str]] = {k: v for k, v in PLANT_RENAMES.items() if k != "l"}
    uav_mass: PosFloat | None = field(None, "UAV body mass M the controller assumes", "kg")
    load_mass: PosFloat | None = field(None, "load mass m the controller assumes", "kg")
    arm_length: PosFloat | None = field(None, "arm length L the controller assumes", "m")
    inertia_x: PosFloat | None = field(None, "inertia Ix the controller assumes", "kg m^2")
    inertia_y: PosFloat | None = field(None, "inertia Iy the controller assumes", "kg m^2")
    inertia_z: PosFloat | None = field(None, "inertia Iz the controller assumes", "kg m^2")
    gravity: Gravity | None = field(None, "gravity g the controller assumes", "m/s^2")


class ControllerConfig(_Strict):
    """The eight-channel cascade, or a controller of the user's (``kind = "python"``).

    With ``kind = "python"``, ``class`` names it as ``"package.module:Name"`` and the
    ``[controller.options]`` table is passed to ``Name.from_scenario(scenario, **options)``
    where the class has that method, else to ``Name(**options)``
    (``docs/controllers.md``); the channel tables are then unused.
    """

    model_config = ConfigDict(populate_by_name=True, serialize_by_alias=True)

    kind: KindText = field(
        "pid",
        f"{_quoted(CASCADE_KINDS)} on every channel (a channel may override it); a "
        f"baseline, {_quoted(BASELINE_KINDS)} (set by the table of that name; "
        f'docs/controllers/); or "{PYTHON_KIND}": a controller class of yours',
    )
    class_path: Text | None = field(
        None, 'with kind = "python": the class, as "package.module:Name"', alias="class"
    )
    options: dict[str, Any] | None = field(
        None, 'with kind = "python": a table passed to the class as keyword arguments'
    )
    tuner: Text = field(
        "paper", 'fuzzy tuner: "paper" or a .toml / .fis file (relative to the scenario file)'
    )
    swing_enabled: Bool = field(True, "false switches the swing compensation off")
    outer_period: PosFloat = field(
        0.01, "period of the position and swing loops (a multiple of inner_period)", "s"
    )
    inner_period: PosFloat = field(
        0.001, "period of the attitude loops (a multiple of simulation.dt)", "s"
    )
    nominal: VehicleNominal = field(VehicleNominal(), "the controller's model of the vehicle")
    x: ChannelConfig = field(ChannelConfig(), "x position channel (outputs m/s^2)")
    y: ChannelConfig = field(ChannelConfig(), "y position channel (outputs m/s^2)")
    z: ChannelConfig = field(ChannelConfig(), "z position channel (outputs m/s^2)")
    phi: ChannelConfig = field(ChannelConfig(), "roll channel (outputs rad/s^2)")
    theta: ChannelConfig = field(ChannelConfig(), "pitch channel (outputs rad/s^2)")
    psi: ChannelConfig = field(ChannelConfig(), "yaw channel (outputs rad/s^2)")
    alpha: ChannelConfig = field(ChannelConfig(), "swing channel alpha (outputs m/s^2)")
    beta: ChannelConfig = field(ChannelConfig(), "swing channel beta (outputs m/s^2)")

    @model_validator(mode="after")
    def _rates(self) -> ControllerConfig:
        ratio = self.outer_period / self.inner_period
        if not math.isfinite(ratio) or ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"@outer_period: must be a whole multiple of controller.inner_period "
                f"({self.inner_period!r} s), got {self.outer_period!r} s"
            )
        return self

    @model_validator(mode="after")
    def _python_class(self) -> ControllerConfig:
        if self.kind == PYTHON_KIND:
            if not self.class_path or ":" not in self.class_path:
                raise ValueError(
                    '@class: kind = "python" needs class = "package.module:Name", got '
                    f"{self.class_path!r}"
                )
        elif self.class_path is not None or self.options:
            raise ValueError(
                f'@kind: class and options are for kind = "python", but kind is {self.kind!r}'
            )
        if self.kind in BASELINE_KINDS:
            for c in CHANNELS:
                if getattr(self, c).kind is not None:
                    raise ValueError(
                        f"@{c}.kind: a channel's kind (pid or fuzzy-pid) applies to the "
                        f"cascade, but controller.kind is {self.kind!r}; remove it"
                    )
        return self

    def channel_kind(self, name: str) -> str:
        """The controller kind of channel ``name`` (its own, else the default)."""
        return getattr(self, name).kind or self.kind


ATTITUDE_CHANNELS = INNER_CHANNELS
ATTITUDE_PD_KINDS = ("geometric", "mpc")
"""Baselines whose attitude loop is the PD of ``[controller.phi]``, ``theta``, ``psi``."""


def flight_problem(ctrl: ControllerConfig) -> str | None:
    """Why the controller ``ctrl`` describes cannot fly, as a ``@field: ...`` message (or None).

    A cascade whose position channels all have zero gains commands nothing (the UAV
    falls); the geometric and MPC baselines need a proportional attitude gain (the
    MPC's attitude lag is ``kd / kp`` of roll, a division by zero otherwise).
    """
    if ctrl.kind in CASCADE_KINDS:
        gains = [
            getattr(getattr(ctrl, c), g) for c in POSITION_CHANNELS for g in ("kp", "ki", "kd")
        ]
        if not any(gains):
            return (
                "@controller.x: the position channels controller.x, y and z all have "
                "kp = ki = kd = 0, so the cascade commands nothing and the UAV falls; set "
                'kp > 0 (and kd) on each, or leave out base = "none" to build on the '
                "paper's tuned gains"
            )
    if ctrl.kind in ATTITUDE_PD_KINDS:
        zero = [c for c in ATTITUDE_CHANNELS if getattr(ctrl, c).kp <= 0]
        if zero:
            fields = ", ".join(f"controller.{c}.kp" for c in zero)
            return (
                f"@controller.{zero[0]}.kp: controller.kind = {ctrl.kind!r} flies the attitude "
                "PD of controller.phi, theta and psi, which needs kp > 0 (the MPC's attitude "
                f"lag is kd / kp); {fields} = 0: set them > 0"
            )
    return None


# -------------------------------------------------------------------------- baselines
# Defaults are the controllers' own (slungload.control), defined there once.
_LQI = LQIWeights()
_LQI_OPTIONS = LQIController.__dataclass_fields__
_ADRC = ADRCBandwidths()
_ADRC_OPTIONS = ADRCController.__dataclass_fields__
_GEO = GeometricGains()
_GEO_OPTIONS = GeometricController.__dataclass_fields__
_MPC = MPCWeights()
_MPC_OPTIONS = MPCController.__dataclass_fields__
_SHAPER_DEFAULTS = {k: p.default for k, p in inspect.signature(make_shaper).parameters.items()}
PosVec3 = tuple[PosFloat, PosFloat, PosFloat]
NonNegVec3 = tuple[NonNegFloat, NonNegFloat, NonNegFloat]


class LQRConfig(_Strict):
    """LQI weights (Bryson's rule, diagonal) and the integral clamp (``kind = "lqr"``).

    See ``docs/controllers/lqr.md``: ``Q`` has the state weights, ``R`` the input weights.
    """

    position: NonNegFloat = field(_LQI.position, "Q weight on the x, y, z errors", "1/m^2")
    velocity: NonNegFloat = field(_LQI.velocity, "Q weight on the velocity errors", "1/(m/s)^2")
    tilt: NonNegFloat = field(_LQI.tilt, "Q weight on the roll and pitch errors", "1/rad^2")
    yaw: NonNegFloat = field(_LQI.yaw, "Q weight on the yaw error", "1/rad^2")
    body_rate: NonNegFloat = field(
        _LQI.body_rate, "Q weight on the roll, pitch and yaw rates", "1/(rad/s)^2"
    )
    swing: NonNegFloat = field(
        _LQI.swing, "Q weight on alpha and beta (from the steady cable cone)", "1/rad^2"
    )
    swing_rate: NonNegFloat = field(_LQI.swing_rate, "Q weight on the swing rates", "1/(rad/s)^2")
    integral: NonNegFloat = field(
        _LQI.integral, "Q weight on the integrals of the x, y, z errors", "1/(m s)^2"
    )
    yaw_integral: NonNegFloat = field(
        _LQI.yaw_integral, "Q weight on the integral of the yaw error", "1/(rad s)^2"
    )
    thrust: PosFloat = field(_LQI.thrust, "R weight on the thrust deviation from hover", "1/N^2")
    moment: PosFloat = field(_LQI.moment, "R weight on U2, U3, U4 (moments / arm length)", "1/N^2")
    integral_limit: PosFloat = field(
        _LQI_OPTIONS["integral_limit"].default,
        "clamp of each error integral (yaw: rad s)",
        "m s",
    )

    def weights(self) -> dict[str, float]:
        """The weights as :class:`~slungload.control.lqr.LQIWeights` takes them."""
        return {k: getattr(self, k) for k in LQIWeights.__dataclass_fields__}


class ADRCBandwidthsConfig(_Strict):
    """ADRC bandwidths per channel group and the input gain (``kind = "adrc"``).

    ``wc``: controller bandwidth (both closed-loop poles at ``-wc``); ``wo``: observer
    bandwidth (the three ESO poles at ``-wo``); ``docs/controllers/adrc.md``. The
    swing PD and the position output clamp are the cascade's ``[controller.alpha]``
    and ``controller.x.output_limit``.
    """

    position_wc: PosFloat = field(_ADRC.position[0], "x, y controller bandwidth wc", "rad/s")
    position_wo: PosFloat = field(_ADRC.position[1], "x, y observer bandwidth wo", "rad/s")
    height_wc: PosFloat = field(_ADRC.height[0], "z controller bandwidth wc", "rad/s")
    height_wo: PosFloat = field(_ADRC.height[1], "z observer bandwidth wo", "rad/s")
    tilt_wc: PosFloat = field(_ADRC.tilt[0], "roll, pitch controller bandwidth wc", "rad/s")
    tilt_wo: PosFloat = field(_ADRC.tilt[1], "roll, pitch observer bandwidth wo", "rad/s")
    yaw_wc: PosFloat = field(_ADRC.yaw[0], "yaw controller bandwidth wc", "rad/s")
    yaw_wo: PosFloat = field(_ADRC.yaw[1], "yaw observer bandwidth wo", "rad/s")
    b0: PosFloat = field(
        _ADRC_OPTIONS["b0"].default,
        "input gain of every channel: acceleration per unit output (1: nominal)",
        "1",
    )
    input_lag: NonNegFloat | None = field(
        None,
        "first-order lag of the attitude commands the roll, pitch and yaw ESOs model (0: none)",
        "s",
        default_text="the plant's: [rotors] time_constant, else actuators.motor_time_constant",
    )

    def bandwidths(self) -> dict[str, tuple[float, float]]:
        """``{group: (wc, wo)}`` as :class:`~slungload.control.adrc.ADRCBandwidths` takes it."""
        return {
            g: (getattr(self, f"{g}_wc"), getattr(self, f"{g}_wo"))
            for g in ADRCBandwidths.__dataclass_fields__
        }


class GeometricConfig(_Strict):
    """Load-position and cable-direction gains (``kind = "geometric"``).

    ``docs/controllers/geometric.md``; the attitude loop is the cascade's
    ``[controller.phi]``, ``theta``, ``psi`` PD.
    """

    kx: PosVec3 = field(_GEO.kx, "load position gains [x, y, z]", "N/m")
    kv: PosVec3 = field(_GEO.kv, "load velocity gains [x, y, z]", "N s/m")
    kq: PosFloat | None = field(
        _GEO.kq,
        "cable direction gain",
        "N",
        default_text="M l wq^2 of the nominal UAV mass M and cable length l, wq = cable_frequency",
    )
    kw: PosFloat | None = field(
        _GEO.kw,
        "cable rate gain",
        "N s",
        default_text="2 zq M l wq of the nominal M and l, zq = cable_damping",
    )
    cable_frequency: PosFloat = field(
        _GEO.cable_frequency,
        "natural frequency wq of the linearised cable loop (gives kq, kw when they are left out)",
        "rad/s",
    )
    cable_damping: PosFloat = field(
        _GEO.cable_damping,
        "damping ratio zq of the linearised cable loop (gives kq, kw when they are left out)",
        "1",
    )
    ki: NonNegVec3 = field(
        _GEO.ki,
        "gains of the integral of the load position error [x, y, z] (0: no integral action)",
        "N/(m s)",
    )
    integral_limit: Limit = field(
        _GEO.integral_limit, "clamp of each component of the integral force ki xi (inf: none)", "N"
    )
    feedforward: Bool = field(
        _GEO_OPTIONS["feedforward"].default,
        "use the flatness feed-forward of the cable's rates (false: zero, as udaan)",
    )
    attitude_law: Literal["auto", "euler", "so3"] = field(
        _GEO_OPTIONS["attitude_law"].default,
        "attitude law: so3 (Lee et al.), euler (the cascade's PD), auto (so3 on the "
        "rigid-body plant, euler on the paper's)",
    )
    desired_rates: Literal["heading", "zero"] = field(
        _GEO_OPTIONS["desired_rates"].default,
        "SO(3) law's desired body rates: from the heading reference's turn, or zero (as udaan)",
    )


class MPCConfig(_Strict):
    """Linear MPC of translation and swing (``kind = "mpc"``, needs osqp).

    ``docs/controllers/mpc.md``; weights by Bryson's rule, diagonal. The attitude loop
    is the cascade's ``[controller.phi]``, ``theta``, ``psi`` PD.
    """

    angle_fields: ClassVar[tuple[str, ...]] = ("swing_max",)
    horizon: Annotated[int, Field(ge=1, le=1000), BeforeValidator(_whole)] = field(
        _MPC_OPTIONS["horizon"].default, "prediction horizon N, in MPC periods"
    )
    period: PosFloat = field(
        _MPC_OPTIONS["mpc_period"].default,
        "MPC period Ts (a multiple of controller.inner_period)",
        "s",
    )
    swing_max: Limit = field(
        _MPC_OPTIONS["swing_max"].default, "bound on |alpha| and |beta| (inf: none)", "rad"
    )
    constrained: Bool = field(
        _MPC_OPTIONS["constrained"].default,
        "false drops every inequality (the unconstrained MPC)",
    )
    lag: NonNegFloat | None = field(
        None,
        "time constant of the attitude loop's response to a force command (0: none)",
        "s",
        default_text="kd / kp of controller.phi",
    )
    ki: NonNegVec3 = field(
        _MPC_OPTIONS["ki"].default,
        "gains of the integral of the UAV position error [x, y, z] (0: no integral action)",
        "N/(m s)",
    )
    integral_limit: Limit = field(
        _MPC_OPTIONS["integral_limit"].default,
        "clamp of each component of the integral force ki xi (inf: none)",
        "N",
    )
    disturbance_time_constant: NonNegFloat = field(
        _MPC_OPTIONS["disturbance_time_constant"].default,
        "time constant of the estimate of a constant horizontal force on UAV and load, "
        "0 (off) or at least period",
        "s",
    )
    position: NonNegFloat = field(_MPC.position, "weight on the x, y, z errors", "1/m^2")
    swing: NonNegFloat = field(
        _MPC.swing, "weight on alpha and beta (from the steady cable cone)", "1/rad^2"
    )
    velocity: NonNegFloat = field(_MPC.velocity, "weight on the velocity errors", "1/(m/s)^2")
    swing_rate: NonNegFloat = field(_MPC.swing_rate, "weight on the swing rates", "1/(rad/s)^2")
    force: PosFloat = field(_MPC.force, "weight on the thrust-vector deviation", "1/N^2")
    swing_slack: NonNegFloat = field(
        _MPC.swing_slack, "price of exceeding swing_max (linear and quadratic)", "1/rad, 1/rad^2"
    )

    def weights(self) -> dict[str, float]:
        """The weights as :class:`~slungload.control.mpc.MPCWeights` takes them."""
        return {k: getattr(self, k) for k in MPCWeights.__dataclass_fields__}


class ShaperConfig(_Strict):
    """An input shaper in front of whatever controller the scenario flies (off by default).

    ``docs/controllers/shaping.md``: the reference's position, velocity and
    acceleration are convolved with ZV, ZVD or EI impulses designed for one swing mode.
    """

    kind: Literal["none", "zv", "zvd", "ei"] = field(
        "none", '"none", or the shaper: "zv", "zvd" or "ei"'
    )
    frequency: PosFloat | None = field(
        None,
        "frequency of the swing mode to cancel",
        "rad/s",
        default_text="hover swing frequency sqrt((M + m) g / (M l)) of the nominal plant",
    )
    damping: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False), _Num] = field(
        _SHAPER_DEFAULTS["damping"], "damping ratio of that mode, in [0, 1)", "1"
    )
    tolerance: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False), _Num] = field(
        _SHAPER_DEFAULTS["tolerance"], 'kind = "ei": the residual vibration V_tol allowed', "1"
    )


# ------------------------------------------------------------------ disturbances, sensors
class DisturbanceConfig(_Strict):
    """External forces on UAV and load, inertial frame; none by default.

    A constant wind force plus gusts: per axis a first-order Gauss-Markov process
    (Dryden-like low-pass filtered white noise) of standard deviation ``gust_std_*``
    (N) and correlation time ``gust_tau`` (s), sampled every controller period from
    the scenario's seed. With ``[air]`` the gusts may be air velocity instead, their
    force then the drag of the relative velocity (``[air] gust_std``, m/s).
    """

    wind_force_uav: Vec3 = field((0.0, 0.0, 0.0), "constant force on the UAV [x, y, z]", "N")
    wind_force_load: Vec3 = field((0.0, 0.0, 0.0), "constant force on the load [x, y, z]", "N")
    gust_std_uav: NonNegFloat = field(0.0, "gust force std on the UAV, per axis", "N")
    gust_std_load: NonNegFloat = field(0.0, "gust force std on the load, per axis", "N")
    gust_tau: PosFloat = field(1.0, "gust correlation time (first-order Gauss-Markov)", "s")


class SensorConfig(_Strict):
    """White Gaussian noise on the measured state (standard deviations); none by default.

    Drawn every controller period from the scenario's seed; the controller sees
    ``x + noise``, the plant is unaffected.
    """

    angle_fields: ClassVar[tuple[str, ...]] = (
        "noise_attitude", "noise_swing", "noise_rate", "noise_swing_rate",
    )  # fmt: skip
    noise_position: NonNegFloat = field(0.0, "noise std of x, y, z", "m")
    noise_velocity: NonNegFloat = field(0.0, "noise std of the velocities", "m/s")
    noise_attitude: NonNegFloat = field(0.0, "noise std of roll, pitch, yaw", "rad")
    noise_rate: NonNegFloat = field(0.0, "noise std of the attitude rates", "rad/s")
    noise_swing: NonNegFloat = field(0.0, "noise std of the swing angles", "rad")
    noise_swing_rate: NonNegFloat = field(0.0, "noise std of the swing rates", "rad/s")

    def std_vector(self) -> np.ndarray:
        """Standard deviation per state component, shape (16,), plant state order."""
        return np.array(
            [self.noise_position] * 3 + [self.noise_attitude] * 3 + [self.noise_swing] * 2
            + [self.noise_velocity] * 3 + [self.noise_rate] * 3 + [self.noise_swing_rate] * 2
        )  # fmt: skip


class ActuatorConfig(_Strict):
    """First-order lag of the rotors on every input U1..U4; off (0 s) by default."""

    motor_time_constant: NonNegFloat = field(0.0, "first-order lag of U1..U4 (0: none)", "s")


# --------------------------------------------------------------------------- scenario
class RotorsConfig(_Strict):
    """Four rotors behind a mixer (``slungload.model.rotors``); the table's presence = on."""

    layout: Literal["x", "+"] = field("x", 'rotor layout, "x" or "+"')
    k_f: PosFloat = field(1.0e-5, "thrust coefficient, thrust k_f w^2", "N s^2")
    k_m: PosFloat = field(1.6e-7, "drag-torque coefficient, torque k_m w^2", "N m s^2")
    thrust_max: PosFloat = field(9.81, "largest thrust of one rotor", "N")
    time_constant: PosFloat = field(0.03, "first-order motor time constant", "s")

    def params(self) -> RotorParams:
        """The rotors as :class:`~slungload.model.rotors.RotorParams`."""
        return RotorParams(**self.model_dump())


class AirConfig(_Strict):
    """Drag on UAV and load, wind as the air's velocity (``slungload.model.aero``); present = on.

    Gusts of the air: per axis the Gauss-Markov process of ``[disturbance]`` (std
    ``gust_std``, m/s; correlation time ``gust_tau``, s), added to ``wind``; UAV and
    load feel the drag of their velocity relative to that air. Gusts are either
    forces (``[disturbance] gust_std_uav``, ``gust_std_load``) or air (this table),
    not both.
    """

    rho: NonNegFloat = field(1.225, "air density", "kg/m^3")
    uav_drag_linear: NonNegFloat = field(0.2, "UAV linear drag coefficient", "N s/m")
    uav_drag_quadratic: NonNegFloat = field(0.025, "UAV quadratic drag coefficient", "N s^2/m^2")
    load_drag_coefficient: NonNegFloat = field(1.05, "drag coefficient C_d of the load", "1")
    load_area: NonNegFloat = field(0.01, "reference area A of the load", "m^2")
    wind: Vec3 = field((0.0, 0.0, 0.0), "velocity of the air [x, y, z]", "m/s")
    gust_std: NonNegFloat = field(
        0.0, "gust velocity std of the air, per axis, added to wind (0: none)", "m/s"
    )
    gust_tau: PosFloat = field(1.0, "correlation time of the air's gusts", "s")

    def params(self) -> AirParams:
        """The air as :class:`~slungload.model.aero.AirParams` (the gusts are the run's input)."""
        return AirParams(**self.model_dump(exclude={"gust_std", "gust_tau"}))


class CableConfig(_Strict):
    """The cable: always taut (the paper) or hybrid taut/slack (``slungload.model.cable``)."""

    model: Literal["taut", "hybrid"] = field(
        "taut", '"taut" (slack only flagged) or "hybrid" (may go slack and snap taut)'
    )
    restitution: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False), _Num] = field(
        0.0, "restitution coefficient of a snap, in [0, 1]", "1"
    )
    capture_speed: NonNegFloat = field(1e-3, "a rebound slower than this is plastic", "m/s")
    event_tolerance: PosFloat = field(1e-9, "a switch is located within this", "s")
    max_events_per_step: Annotated[int, Field(ge=1, le=1000), BeforeValidator(_whole)] = field(
        8, "switches located per plant step"
    )

    def params(self) -> CableParams:
        """The cable as :class:`~slungload.model.cable.CableParams`."""
        return CableParams(**self.model_dump())


class Scenario(_Strict):
    """Everything one run needs."""

    name: Text = field("custom", "label of the scenario")
    description: Text = field("", "free text")
    duration: PosFloat = field(60.0, "simulated time", "s")
    seed: Annotated[int, Field(ge=0, le=SEED_MAX), BeforeValidator(_whole)] = field(
        0, "random seed of sensor noise and gusts (where enabled)"
    )
    plant: PlantConfig = field(PlantConfig(), "plant parameters (Table 1)")
    initial: InitialState = field(InitialState(), "initial state")
    trajectory: TrajectoryConfig = field(HelixConfig(), "reference trajectory")
    simulation: SimulationConfig = field(SimulationConfig(), "integration and stop checks")
    limits: LimitsConfig = field(LimitsConfig(), "airframe limits")
    controller: ControllerConfig = field(ControllerConfig(), "the cascade controller")
    disturbance: DisturbanceConfig = field(DisturbanceConfig(), "wind and gusts")
    sensors: SensorConfig = field(SensorConfig(), "measurement noise")
    actuators: ActuatorConfig = field(ActuatorConfig(), "rotor dynamics")
    rotors: RotorsConfig | None = field(None, "four rotors and a mixer (absent: off)")
    air: AirConfig | None = field(None, "drag and wind as air velocity (absent: off)")
    cable: CableConfig = field(CableConfig(), "taut or hybrid taut/slack cable")
    lqr: LQRConfig = field(LQRConfig(), 'LQI weights (controller.kind = "lqr")')
    adrc: ADRCBandwidthsConfig = field(
        ADRCBandwidthsConfig(), 'ADRC bandwidths (controller.kind = "adrc")'
    )
    geometric: GeometricConfig = field(
        GeometricConfig(), 'geometric load controller gains (controller.kind = "geometric")'
    )
    mpc: MPCConfig = field(MPCConfig(), 'MPC horizon and weights (controller.kind = "mpc")')
    shaper: ShaperConfig = field(ShaperConfig(), "input shaper in front of the controller")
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
        problem = flight_problem(ctrl)
        if problem:
            raise ValueError(problem)
        ratio = ctrl.inner_period / sim.dt
        if not math.isfinite(ratio) or ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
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
        if samples > MAX_SAMPLES or not math.isfinite(samples):  # before round(): inf
            raise ValueError(
                f"@duration: {self.duration!r} s at controller.inner_period "
                f"{ctrl.inner_period!r} s is {samples:.3g} samples, "
                f"{samples * RECORD_BYTES_PER_SAMPLE / 1e9:.3g} GB of memory "
                f"({RECORD_BYTES_PER_SAMPLE} bytes a sample); the limit is "
                f"{MAX_RUN_MEMORY / 1e9:g} GB ({MAX_SAMPLES:,} samples): shorten duration "
                "or lengthen controller.inner_period"
            )
        if abs(samples - round(samples)) > 1e-9 * max(1.0, samples):
            raise ValueError(
                f"@duration: must be a whole multiple of controller.inner_period "
                f"({ctrl.inner_period!r} s), got {self.duration!r} s"
            )
        steps = self.duration / sim.dt
        if steps > MAX_STEPS:
            raise ValueError(
                f"@simulation.dt: {self.duration!r} s at simulation.dt {sim.dt!r} s is "
                f"{steps:.3g} plant steps; the limit is {MAX_STEPS:.0e} (at 2 to 20 us a "
                "step, half an hour): lengthen dt or shorten duration"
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
        if ctrl.kind == "mpc":
            ratio = self.mpc.period / ctrl.inner_period
            if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
                raise ValueError(
                    f"@mpc.period: must be a whole multiple of controller.inner_period "
                    f"({ctrl.inner_period!r} s), got {self.mpc.period!r} s"
                )
            tau = self.mpc.disturbance_time_constant
            if 0 < tau < self.mpc.period:
                raise ValueError(
                    f"@mpc.disturbance_time_constant: must be 0 (off) or at least mpc.period "
                    f"({self.mpc.period!r} s), got {tau!r} s"
                )
        if self.cable.model == "hybrid" and sim.on_slack == "stop":
            raise ValueError(
                '@simulation.on_slack: "stop" contradicts [cable] model = "hybrid" (the cable '
                'may go slack and the run goes on); use "flag"'
            )
        dist = self.disturbance
        if (
            self.air is not None
            and self.air.gust_std > 0
            and (dist.gust_std_uav > 0 or dist.gust_std_load > 0)
        ):
            raise ValueError(
                "@air.gust_std: gusts are either forces ([disturbance] gust_std_uav, "
                "gust_std_load, N) or air velocity ([air] gust_std, m/s), not both; set "
                "the other to 0"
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

    def with_controller(self, kind: str, source: str | None = None) -> Scenario:
        """A copy flown by ``kind``, one of :data:`CONTROLLER_KINDS`.

        ``"pid"`` or ``"fuzzy-pid"`` goes on every channel; a baseline (``"lqr"`` ...)
        is configured by its own table. The channel tables keep their gains either way
        (the baselines read the attitude and swing channels). With ``"fuzzy-pid"`` the
        tuner is read now, so that a bad one is refused naming ``source`` (default the
        scenario's name), ``controller.tuner`` and its file, before anything runs.
        """
        if kind not in CONTROLLER_KINDS:
            raise ConfigError(
                f"unknown controller {kind!r}; allowed: {', '.join(CONTROLLER_KINDS)}"
            )
        channels = {
            c: getattr(self.controller, c).model_copy(update={"kind": None}) for c in CHANNELS
        }
        ctrl = self.controller.model_copy(
            update={"kind": kind, "class_path": None, "options": None, **channels}
        )
        problem = flight_problem(ctrl)
        if problem:
            where, _, why = problem[1:].partition(": ")
            name = source if source is not None else f"scenario {self.name!r}"
            raise ConfigError(f"{name} flown by {kind!r}: field '{where}': {why}")
        out = self.model_copy(update={"controller": ctrl})
        if kind == "fuzzy-pid":
            from slungload.sim.scenario.tuner import check_tuner

            check_tuner(out, source if source is not None else f"scenario {self.name!r}")
        return out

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


def _drop_none(d: Any) -> Any:
    """``d`` without the None values of its dicts (TOML has no null)."""
    if isinstance(d, dict):
        return {k: _drop_none(v) for k, v in d.items() if v is not None}
    if isinstance(d, list | tuple):
        return [_drop_none(v) for v in d]
    return d
