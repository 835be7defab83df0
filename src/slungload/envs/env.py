"""``SlungLoadEnv``: a Gymnasium environment stepping the simulator's compiled loop.

The scenario gives the plant, trajectory, disturbances, limits, safety checks, rates
and the built-in cascade; the options below give the action mode, the observation's
look-ahead, the reward weights and the randomisation. ``docs/envs.md`` documents the
spaces, the reward and how one env step is made of controller periods.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numba.typed import List
from numpy.typing import ArrayLike, NDArray

from slungload.control.interface import CompiledController
from slungload.control.kernels import fresh_memory
from slungload.conventions import STATE_NAMES
from slungload.envs.kernels import (
    ACTION_MODES,
    ATTITUDE,
    N_BASE_OBS,
    REWARD_TERMS,
    THRUST_MOMENTS,
    EnvPacked,
    new_env_memory,
    new_scratch,
    vector_step_serial,
)
from slungload.errors import ConfigError
from slungload.sim.build import (
    RunSetup,
    build_controller,
    build_run,
    cascade_config,
    random_sequences,
    scenario_controller,
)
from slungload.sim.loop import (
    COMPLETED,
    N_SIGNALS,
    RUNNING,
    SIGNAL_NAMES,
    new_loop_memory,
)
from slungload.sim.scenario import Scenario, load_scenario
from slungload.sim.scenario.schema import SEED_MAX, PlantConfig
from slungload.sim.simulator import STATUS_BY_CODE
from slungload.sim.stacked import row, stack
from slungload.sim.trajectories import TrajectoryPacked, tabulated

__all__ = [
    "DEFAULT_REWARD_WEIGHTS", "ENV_OPTIONS", "EnvConfig", "SlungLoadEnv", "build_env_parts",
    "observation_names",
]  # fmt: skip

DEFAULT_REWARD_WEIGHTS: dict[str, float] = {
    "tracking": 1.0,
    "swing": 1.0,
    "swing_rate": 0.1,
    "effort": 0.01,
    "failure": 100.0,
    "alive": 1.0,
}
"""Reward weights: per m^2 of position error, per rad^2 of swing, per (rad/s)^2 of
swing rate, per unit of squared normalised action, per failure, per step alive."""

STEP_PERIODS = ("outer", "inner")
_ONE_BLOCK = np.array([0, 1], dtype=np.int64)  # the single env: one plant, one block
_STARTING, _NOT_STARTING = np.ones(1, dtype=bool), np.zeros(1, dtype=bool)

RANDOMIZABLE: tuple[str, ...] = tuple(
    k for k, f in PlantConfig.model_fields.items() if f.annotation is float
)
"""The ``[plant]`` keys ``randomize`` may draw: the numeric ones (not ``attitude``)."""


def observation_names(n_ahead: int = 0) -> tuple[str, ...]:
    """Labels of the observation's entries (``docs/envs.md``)."""
    base = (
        "e_x", "e_y", "e_z", "e_xd", "e_yd", "e_zd", "phi", "theta", "e_psi",
        "p", "q", "r", "alpha", "beta", "alphad", "betad",
    )  # fmt: skip
    ahead = tuple(f"ahead{j + 1}_{c}" for j in range(n_ahead) for c in "xyz")
    return base + ahead


def _pow2_at_least(v: float) -> float:
    """The smallest power of two >= ``v`` (> 0): a scale that multiplies exactly."""
    return float(2.0 ** math.ceil(math.log2(v)))


def _scenario(scenario: Scenario | str | Path, overrides: Mapping[str, Any] | None) -> Scenario:
    if isinstance(scenario, Scenario):
        if overrides:
            from slungload.sim.scenario.io import deep_merge, scenario_from_dict

            return scenario_from_dict(
                deep_merge(scenario.to_dict(), overrides), "<env scenario>", scenario.base_dir
            )
        return scenario
    if not isinstance(scenario, str | Path):
        raise ConfigError(
            f"env option 'scenario': a Scenario, a built-in name or a TOML path, "
            f"got {type(scenario).__name__}"
        )
    return load_scenario(scenario, overrides=overrides)


def _check_choice(name: str, value: object, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ConfigError(
            f"env option {name!r}: got {value!r}; allowed: {', '.join(map(repr, allowed))}"
        )


def _number(name: str, value: Any, low: float = 0.0, strict: bool = False) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if ok and math.isfinite(float(value)) and (value > low if strict else value >= low):
        return float(value)
    raise ConfigError(
        f"env option {name!r}: must be a finite number {'>' if strict else '>='} {low}, "
        f"got {value!r}"
    )


@dataclasses.dataclass(frozen=True)
class EnvParts:
    """What :func:`build_env_parts` builds: the scenario, its run and the env's settings.

    ``controller`` is what the env steps (the scenario's own in residual mode, the
    cascade of its channel tables in the attitude and thrust-moments modes) and
    ``compiled`` its compiled form; each plant of a vector env gets a copy of its memory.
    """

    scenario: Scenario
    config: EnvConfig
    setup: RunSetup
    controller: Any
    compiled: CompiledController
    packed: EnvPacked
    randomize: dict[str, tuple[float, float]]
    initial_spread: dict[int, float]
    observation_space: gym.spaces.Box
    action_space: gym.spaces.Box


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """The options of the env, beside its scenario: checked once, when made.

    :class:`SlungLoadEnv` and :class:`~slungload.envs.SlungLoadVectorEnv` take them
    as keywords (``gymnasium.make(ENV_ID, action_mode="attitude")``) and make one
    of these; :func:`build_env_parts` takes either.

    Attributes
    ----------
    action_mode : {"residual", "thrust-moments", "attitude"}
        What the 4 normalised actions in [-1, 1] command (``docs/envs.md``).
    step_period : {"outer", "inner"}
        One env step is one outer control period (``controller.outer_period``,
        the default) or one inner period (``controller.inner_period``).
    n_ahead : int
        Reference points ahead in the observation, ``ahead_dt`` (s) apart.
    ahead_dt : float
        Time between the reference points ahead, s.
    reward_weights : mapping, optional
        Any of :data:`DEFAULT_REWARD_WEIGHTS`'s keys, each >= 0; kept as the full
        table (the defaults for the keys not given).
    residual_fraction : float
        Residual mode: a correction of +-1 moves U1..U4 by this fraction of half
        their range.
    yaw_rate_max : float
        Attitude mode: the yaw rate set-point of action +-1, rad/s.
    velocity_max : float
        Bound of the observed velocity errors, m/s (clipped there); the reference
        point ``j`` ahead (1-based) is bounded by ``position_error_max + velocity_max
        * j * ahead_dt``, m.
    randomize : mapping of str to (low, high), optional
        Plant parameters (numeric ``[plant]`` keys of the scenario,
        :data:`RANDOMIZABLE`, e.g. ``load_mass``, ``cable_length``) drawn uniformly per
        episode; the built-in controller keeps the scenario's nominal values. A
        non-numeric key (``attitude``) is refused.
    initial_spread : mapping of str to float, optional
        State components (:data:`~slungload.conventions.STATE_NAMES`) drawn
        uniformly in +-width around the scenario's initial state per episode (SI).
    terminate_on_slack : bool, optional
        End the episode (terminated) when the cable goes slack; None: the scenario's
        ``simulation.on_slack`` (``"stop"`` terminates).

    Raises
    ------
    ConfigError
        A bad option, naming it and what is allowed (``docs/errors.md``).
    """

    action_mode: str = "residual"
    step_period: str = "outer"
    n_ahead: int = 0
    ahead_dt: float = 0.5
    reward_weights: Mapping[str, float] | None = None
    residual_fraction: float = 0.1
    yaw_rate_max: float = math.pi / 2
    velocity_max: float = 20.0
    randomize: Mapping[str, tuple[float, float]] | None = None
    initial_spread: Mapping[str, float] | None = None
    terminate_on_slack: bool | None = None

    def __post_init__(self) -> None:
        _check_choice("action_mode", self.action_mode, tuple(ACTION_MODES))
        _check_choice("step_period", self.step_period, STEP_PERIODS)
        n_ahead = self.n_ahead
        if isinstance(n_ahead, bool) or not isinstance(n_ahead, int) or n_ahead < 0:
            raise ConfigError(f"env option 'n_ahead': must be a whole number >= 0, got {n_ahead!r}")
        for name in ("ahead_dt", "residual_fraction", "yaw_rate_max", "velocity_max"):
            object.__setattr__(self, name, _number(name, getattr(self, name), strict=True))
        weights = dict(DEFAULT_REWARD_WEIGHTS)
        for key, value in (self.reward_weights or {}).items():
            _check_choice("reward_weights", key, REWARD_TERMS)
            weights[key] = _number(f"reward_weights.{key}", value)
        object.__setattr__(self, "reward_weights", weights)
        rand: dict[str, tuple[float, float]] = {}
        for key, rng in (self.randomize or {}).items():
            if key in PlantConfig.model_fields and key not in RANDOMIZABLE:
                field = PlantConfig.model_fields[key]
                values = ", ".join(map(repr, typing.get_args(field.annotation)))
                raise ConfigError(
                    f"env option 'randomize': {key!r} is not a number (one of {values}), so it "
                    f"cannot be drawn; allowed: {', '.join(map(repr, RANDOMIZABLE))}"
                )
            _check_choice("randomize", key, RANDOMIZABLE)
            lo, hi = rng if isinstance(rng, tuple | list) and len(rng) == 2 else (None, None)
            lo = _number(f"randomize.{key}[0]", lo, strict=True)
            hi = _number(f"randomize.{key}[1]", hi, strict=True)
            if hi < lo:
                raise ConfigError(f"env option 'randomize.{key}': low {lo!r} above high {hi!r}")
            rand[key] = (lo, hi)
        object.__setattr__(self, "randomize", rand)
        spread: dict[str, float] = {}
        for key, width in (self.initial_spread or {}).items():
            _check_choice("initial_spread", key, STATE_NAMES)
            spread[key] = _number(f"initial_spread.{key}", width)
        object.__setattr__(self, "initial_spread", spread)
        slack = self.terminate_on_slack
        if slack is not None and not isinstance(slack, bool):
            raise ConfigError(
                f"env option 'terminate_on_slack': True, False or None, got {slack!r}"
            )

    @classmethod
    def from_options(cls, options: Mapping[str, Any]) -> EnvConfig:
        """An EnvConfig of keyword ``options``; an unknown name is a ConfigError."""
        for name in options:
            if name not in ENV_OPTIONS:
                raise ConfigError(
                    f"env option {name!r}: unknown; allowed: {', '.join(map(repr, ENV_OPTIONS))}"
                )
        return cls(**options)


ENV_OPTIONS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(EnvConfig))
"""The names of the env options: the fields of :class:`EnvConfig`."""


def build_env_parts(
    scenario: Scenario | str | Path = "paper",
    *,
    overrides: Mapping[str, Any] | None = None,
    config: EnvConfig | None = None,
    **options: Any,
) -> EnvParts:
    """Build everything that does not change per episode.

    Parameters
    ----------
    scenario : Scenario, str or Path
        As for :class:`SlungLoadEnv`.
    overrides : mapping, optional
        Nested dict merged into the scenario before validation.
    config : EnvConfig, optional
        The env options; or give them as keywords (``**options``), not both.

    Raises
    ------
    ConfigError
        A bad scenario or option, naming it and what is allowed.
    """
    if config is not None and options:
        raise ConfigError(f"env options: give config or keywords ({', '.join(options)}), not both")
    opts = config if config is not None else EnvConfig.from_options(options)
    sc = _scenario(scenario, overrides)
    action_mode, step_period, n_ahead = opts.action_mode, opts.step_period, opts.n_ahead
    ahead_dt, vm = opts.ahead_dt, opts.velocity_max
    weights = opts.reward_weights or {}
    spread = {STATE_NAMES.index(k): w for k, w in (opts.initial_spread or {}).items()}
    terminate_on_slack = opts.terminate_on_slack

    controller, compiled = _env_controller(sc, action_mode)
    setup = build_run(sc, controller)
    if terminate_on_slack is not None:
        safety = dataclasses.replace(setup.safety, stop_on_slack=terminate_on_slack)
        setup = dataclasses.replace(setup, safety=safety)
    ctrl = sc.controller
    substeps = round(ctrl.outer_period / ctrl.inner_period) if step_period == "outer" else 1
    cfg = cascade_config(sc)  # the nominal vehicle and limits: the actions' scales
    veh, lim = cfg.vehicle, cfg.limits
    hover = veh.total_mass * veh.g
    u_max = lim.moment_max / veh.L
    u_low = np.array([0.0, -u_max, -u_max, -u_max])
    u_high = np.array([lim.thrust_max, u_max, u_max, u_max])
    thrust_scale = _pow2_at_least(max(lim.thrust_max - hover, hover))
    moment_scale = _pow2_at_least(u_max)
    mode = ACTION_MODES[action_mode]
    if mode == THRUST_MOMENTS:
        offset = np.array([hover, 0.0, 0.0, 0.0])
        scale = np.array([thrust_scale, moment_scale, moment_scale, moment_scale])
    elif mode == ATTITUDE:
        offset = np.array([hover, 0.0, 0.0, 0.0])
        scale = np.array([thrust_scale, lim.tilt_max, lim.tilt_max, opts.yaw_rate_max])
    else:
        offset = np.zeros(4)
        scale = opts.residual_fraction * (u_high - u_low) / 2.0
    simc = sc.simulation
    pe, att, rate = simc.position_error_max, simc.attitude_max, simc.rate_max
    ahead = [pe + vm * ahead_dt * (j + 1) for j in range(n_ahead) for _ in range(3)]
    obs_high = np.array(
        [pe] * 3 + [vm] * 3 + [att, att, math.pi] + [rate] * 3
        + [math.pi, simc.beta_max, rate, rate] + ahead
    )  # fmt: skip
    packed = EnvPacked(
        mode=mode,
        substeps=substeps,
        offset=offset,
        scale=scale,
        u_low=u_low,
        u_high=u_high,
        n_ahead=n_ahead,
        ahead_dt=ahead_dt,
        obs_low=-obs_high,
        obs_high=obs_high,
        weights=np.array([weights[k] for k in REWARD_TERMS]),
    )
    assert packed.obs_high.shape[0] == N_BASE_OBS + 3 * n_ahead
    obs_space = gym.spaces.Box(
        low=packed.obs_low.astype(np.float32), high=obs_high.astype(np.float32), dtype=np.float32
    )
    act_space = gym.spaces.Box(low=-1.0, high=1.0, shape=(4,), dtype=np.float32)
    rand = dict(opts.randomize or {})
    return EnvParts(
        sc, opts, setup, controller, compiled, packed, rand, spread, obs_space, act_space
    )


def _env_controller(sc: Scenario, action_mode: str) -> tuple[Any, CompiledController]:
    """What the env steps for ``action_mode`` and its compiled form, or ConfigError.

    Residual mode flies the scenario's own controller (``[controller] kind``, behind its
    ``[shaper]``); it must have a compiled step. The other modes fly the cascade of the
    scenario's channel tables (the attitude mode its attitude loop).
    """
    if action_mode == "residual":
        controller = scenario_controller(sc)
        method = getattr(controller, "compiled", None)
        form = method() if callable(method) else None
        if form is None:
            raise ConfigError(
                f"env option 'action_mode': residual mode steps the scenario's own controller "
                f"in compiled code, and {sc.name!r}'s controller.kind = "
                f"{sc.controller.kind!r} ({type(controller).__name__}) has no compiled step "
                "(docs/controllers.md, 'A compiled controller'); use action_mode = "
                "'thrust-moments' or 'attitude', or a kind with a compiled step"
            )
        return controller, form
    cascade = build_controller(sc)
    return cascade, cascade.compiled()


def tabulated_trajectory(setup: RunSetup) -> TrajectoryPacked:
    """The trajectory of ``setup`` with its reference at every controller period.

    Every episode flies the scenario's trajectory for its duration; the table spares
    each period's evaluation (:func:`~slungload.sim.trajectories.sample_reference`).
    """
    period = setup.control_period
    rows = setup.n_control + 1
    return tabulated(setup.trajectory.packed(), period, rows)  # type: ignore[attr-defined]


def shared_bundles(parts: EnvParts, traj: TrajectoryPacked, blocks: int) -> tuple[List, List, List]:
    """What an env's plants share, a copy of its own for each of ``blocks`` blocks of plants.

    ``(settings, trajectory, controller constants)`` as the env kernels take them (typed
    lists; ``envs.kernels.vector_step`` says why each block has its own copy). The
    copies' arrays are writable, wherever the originals came from, so the single env and
    the vector env pass the same types and fly one compiled kernel.
    """
    return tuple(  # type: ignore[return-value]
        List([fresh_memory(bundle) for _ in range(blocks)])
        for bundle in (parts.packed, traj, parts.compiled.params)
    )


def stacked_memories(form: CompiledController, n: int) -> tuple[Any, Any, Any, Any, Any]:
    """Fresh working memories of ``n`` plants, stacked (:mod:`slungload.sim.stacked`).

    ``(controller memories, loop memories, env memories, outputs, gains)``: the last two
    the arrays the controller's steps write (n, 8) and (n, 8, 3), of the stacked memory.
    """
    cms = stack([form.memory] * n)
    outputs, gains = form._replace(memory=cms).signals()
    return cms, stack([new_loop_memory()] * n), stack([new_env_memory()] * n), outputs, gains


def episode_ends(status: NDArray[np.int64]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(terminated, truncated)`` of the loop's status codes: failed, or the duration reached."""
    truncated = status == COMPLETED
    return (status != RUNNING) & ~truncated, truncated


def episode_setup(parts: EnvParts, rng: np.random.Generator) -> RunSetup:
    """The run of one episode: plant parameters, initial state, gusts and noise from ``rng``.

    Draws, in order: each ``randomize`` parameter uniformly in its range, each
    ``initial_spread`` state component uniformly in +-width around the scenario's,
    and one seed for the gust and noise sequences (:func:`random_sequences`).
    """
    sc, setup = parts.scenario, parts.setup
    params = setup.params
    if parts.randomize:
        drawn = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in parts.randomize.items()}
        params = sc.plant.model_copy(update=drawn).params()
    x0 = setup.x0.copy()
    for i, width in parts.initial_spread.items():
        x0[i] += rng.uniform(-width, width)
    seed = int(rng.integers(0, SEED_MAX, endpoint=True))
    gusts, noise = random_sequences(sc.model_copy(update={"seed": seed}), setup.control_period)
    return dataclasses.replace(setup, params=params, x0=x0, gusts=gusts, sensor_noise=noise)


class SlungLoadEnv(gym.Env[NDArray[Any], NDArray[Any]]):
    """A quadrotor carrying a cable-suspended load, tracking a scenario's trajectory.

    Parameters
    ----------
    scenario : Scenario, str or Path
        A scenario object, a built-in name (``"paper"``) or a TOML path.
    overrides : mapping, optional
        Nested dict merged into the scenario before validation (e.g. ``{"duration": 10}``).
    keep_record : bool
        Keep the episode's full record (:meth:`record`); without it the env keeps none.
    render_mode : {None, "rgb_array", "human"}
        Gymnasium's render mode.
    config : EnvConfig, optional
        The env options (action mode, step period, observation, reward,
        randomisation, slack); or give them as keywords, each a field of
        :class:`EnvConfig` (``SlungLoadEnv("paper", action_mode="attitude")``, as
        ``gymnasium.make(ENV_ID, ...)`` passes them), not both.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 25}  # noqa: RUF012

    def __init__(
        self,
        scenario: Scenario | str | Path = "paper",
        *,
        overrides: Mapping[str, Any] | None = None,
        keep_record: bool = False,
        render_mode: str | None = None,
        config: EnvConfig | None = None,
        **options: Any,
    ) -> None:
        if render_mode is not None:
            _check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]))
        self.parts = build_env_parts(scenario, overrides=overrides, config=config, **options)
        self.config = self.parts.config
        self.render_mode = render_mode
        self.observation_space = self.parts.observation_space
        self.action_space = self.parts.action_space
        self.keep_record = bool(keep_record)
        form = self.parts.compiled
        # the kernel is the vector env's with one plant: its bundles stacked, one row each
        cms, mems, ems, outputs, gains = stacked_memories(form, 1)
        self._signals = (outputs, gains)
        self._cm, self._mem, self._em = (row(b, 0) for b in (cms, mems, ems))
        self._listed = tuple(List([b]) for b in (cms, mems, ems))  # as the kernel takes them
        self._traj = tabulated_trajectory(self.parts.setup)
        self._obs_rows = np.zeros((1, *self.observation_space.shape), dtype=np.float32)
        self._obs = self._obs_rows[0]
        self._actions = np.zeros((1, 4))
        self._reward = np.zeros(1)
        self._status = np.zeros(1, dtype=np.int64)
        self._scratch = new_scratch(1)
        self._shared = shared_bundles(self.parts, self._traj, 1)
        self._episode_stacks: Any = None
        self._data = np.zeros((0, N_SIGNALS))
        self._done = True
        self._renderer: Any = None
        self.episode: RunSetup | None = None

    # -- Gymnasium API ---------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode; ``seed`` reseeds :attr:`np_random` (Gymnasium's rule)."""
        super().reset(seed=seed)
        self.episode = episode_setup(self.parts, self.np_random)
        runs, plants = stack([self.episode.packed()]), stack([self.episode.plant_bundle()])
        rows = self.episode.n_control + 1 if self.keep_record else 1  # one row: no record
        datas = np.full((1, rows, N_SIGNALS), np.nan)
        self._episode_stacks = (List([runs]), List([plants]), datas)
        self._data = datas[0]
        self._step_kernel(_STARTING)  # the kernel starts the episode: no action is read
        self._done = False
        if self.render_mode is not None and self._renderer is None:
            from slungload.envs.render import Renderer

            self._renderer = Renderer(self.render_mode, self.parts.setup.trajectory)
        if self._renderer is not None:
            self._renderer.clear()
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), {"time": 0.0}

    def step(
        self, action: ArrayLike
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Advance one env step (``docs/envs.md``); the action is read as float64."""
        if self._done:
            raise RuntimeError("SlungLoadEnv.step called before reset() or after the episode ended")
        self._actions[0] = np.asarray(action, dtype=np.float64).reshape(4)
        self._step_kernel(_NOT_STARTING)
        status, reward = int(self._status[0]), self._reward[0]
        ended, completed = episode_ends(self._status)
        terminated, truncated = bool(ended[0]), bool(completed[0])
        self._done = terminated or truncated
        info: dict[str, Any] = {"time": self.time}
        if self._done:
            info["status"] = STATUS_BY_CODE[int(status)].value
        if self._renderer is not None:
            self._renderer.record(self.time, self._mem.x)  # the path between two frames
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), float(reward), bool(terminated), bool(truncated), info

    def _step_kernel(self, starting: NDArray[np.bool_]) -> None:
        """The vector env's compiled step of the one plant: its start or its env step."""
        (eps, trajs, cps), (cms, mems, ems), (runs, plants, datas) = (
            self._shared, self._listed, self._episode_stacks
        )  # fmt: skip
        vector_step_serial(
            _ONE_BLOCK, eps, trajs, cps, runs, plants, cms, *self._signals, mems, ems, datas,
            self._actions, starting, self._obs_rows, self._reward, self._status, *self._scratch,
        )  # fmt: skip

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame (``"rgb_array"``) or a drawn window (``"human"``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        if self._renderer is None:
            from slungload.envs.render import Renderer

            self._renderer = Renderer(self.render_mode, self.parts.setup.trajectory)
        return self._renderer.draw(self.time, self._mem.x, self.episode.params.l)  # type: ignore[union-attr]

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- beyond Gymnasium ------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulated time of the current period, s."""
        return float(self._em.k[0] * self.parts.setup.control_period)

    @property
    def state(self) -> NDArray[np.float64]:
        """The true plant state (16, plant order, SI), a copy."""
        return self._mem.x.copy()

    @property
    def measurement(self) -> NDArray[np.float64]:
        """What the controller sees this period: the state plus sensor noise (16), a copy."""
        return self._mem.y.copy()

    @property
    def reference(self) -> NDArray[np.float64]:
        """The reference sample of this period (12, ``REFERENCE_SIZE`` order), a copy."""
        return self._mem.ref.copy()

    def command_to_action(self, u: ArrayLike) -> NDArray[np.float64]:
        """The float64 action whose command is ``u`` (thrust-moments: U1..U4, N).

        The inverse of the env's ``offset + scale * a``; the scales are powers of two,
        so the round trip is exact for U2..U4 and for U1 within [hover / 2, 2 hover].
        """
        p = self.parts.packed
        return (np.asarray(u, dtype=float) - p.offset) / p.scale

    def record(self) -> tuple[NDArray[np.float64], NDArray[np.float64], tuple[str, ...]]:
        """``(t, data, names)`` of the episode so far (``keep_record=True`` only).

        The columns are the simulator's record (:data:`~slungload.sim.loop.SIGNAL_NAMES`).
        """
        if not self.keep_record:
            raise RuntimeError("record() needs SlungLoadEnv(keep_record=True)")
        rows = int(self._em.k[0]) + 1
        t = np.arange(rows, dtype=np.float64) * self.parts.setup.control_period
        return t, self._data[:rows].copy(), SIGNAL_NAMES
