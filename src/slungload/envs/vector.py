"""``SlungLoadVectorEnv``: N plants of one scenario stepped in one compiled call."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numba
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numba.typed import List
from numpy.typing import ArrayLike, NDArray

from slungload.envs.env import (
    build_env_parts,
    episode_ends,
    episode_setup,
    shared_bundles,
    stacked_memories,
    tabulated_trajectory,
)
from slungload.envs.kernels import new_scratch, vector_step, vector_step_serial
from slungload.errors import ConfigError
from slungload.sim.loop import N_SIGNALS
from slungload.sim.scenario import Scenario
from slungload.sim.stacked import put_row, stack

__all__ = ["SlungLoadVectorEnv"]


class SlungLoadVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`~slungload.envs.SlungLoadEnv`, one compiled step.

    Every sub-environment is the single env with the same options: the same
    episode from the same seed (sub-env ``i`` of ``reset(seed=s)`` is
    ``SlungLoadEnv.reset(seed=s + i)``), its own plant parameters, gusts and noise
    under randomisation. A finished sub-env is reset on the next :meth:`step`
    (Gymnasium's ``AutoresetMode.NEXT_STEP``): that step ignores its action and
    returns its first observation with reward 0.

    The plants are stepped by ``threads`` threads at once, each plant's numbers the
    same however many (``docs/envs.md``, "Vector environment").

    Parameters
    ----------
    num_envs : int
        Number of plants.
    scenario : Scenario, str or Path
        As for :class:`~slungload.envs.SlungLoadEnv`.
    threads : int, optional
        Threads stepping the plants, at most numba's (``numba.get_num_threads()``,
        the default); 1 steps them in the calling thread alone.
    **options
        The options of :class:`~slungload.envs.SlungLoadEnv` (not ``keep_record``
        nor ``render_mode``).
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012

    def __init__(
        self,
        num_envs: int,
        scenario: Scenario | str | Path = "paper",
        *,
        threads: int | None = None,
        **options: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ConfigError(f"num_envs: must be a whole number >= 1, got {num_envs!r}")
        most = numba.get_num_threads()
        if threads is None:
            threads = most
        elif isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= most:
            raise ConfigError(
                f"threads: a whole number from 1 to numba's thread count {most}, got {threads!r}"
            )
        self.parts = build_env_parts(scenario, **options)
        self.num_envs = num_envs
        self.single_observation_space = self.parts.observation_space
        self.single_action_space = self.parts.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None
        form = self.parts.compiled
        self._traj = tabulated_trajectory(self.parts.setup)
        # the plants' bundles stacked (slungload.sim.stacked): a row of each a plant's
        self._cms, self._mems, self._ems, self._outs, self._gains = stacked_memories(form, num_envs)
        self._datas = np.zeros((num_envs, 1, N_SIGNALS))  # one row: no record (not written)
        self._runs: Any = None
        self._plants: Any = None
        self._lists: Any = None
        self._own_lists = (List([self._mems]), List([self._ems]))
        # the plants in one block per thread, each block with its own copy of what they
        # share (vector_step says why)
        blocks = min(threads, num_envs)
        self._kernel: Any = vector_step if blocks > 1 else vector_step_serial
        self._bounds = np.linspace(0, num_envs, blocks + 1).round().astype(np.int64)
        self._shared = shared_bundles(self.parts, self._traj, blocks)
        self._scratch = new_scratch(blocks)
        self._rngs = [seeding.np_random()[0] for _ in range(num_envs)]
        self._obs = np.zeros((num_envs, *self.single_observation_space.shape), dtype=np.float32)
        self._rewards = np.zeros(num_envs)
        self._status = np.zeros(num_envs, dtype=np.int64)
        self._terminated = np.zeros(num_envs, dtype=bool)
        self._truncated = np.zeros(num_envs, dtype=bool)
        self._actions = np.zeros((num_envs, 4))
        self._starting = np.zeros(num_envs, dtype=bool)
        self._needs_reset = np.zeros(num_envs, dtype=bool)

    def _new_episode(self, i: int) -> None:
        """Draw sub-env ``i``'s next episode (its plant, initial state, gusts, noise)."""
        setup = episode_setup(self.parts, self._rngs[i])
        run, plant = setup.packed(), setup.plant_bundle()
        if self._runs is None:
            self._runs = stack([run] * self.num_envs)
            self._plants = stack([plant] * self.num_envs)
        put_row(self._runs, i, run)
        put_row(self._plants, i, plant)
        self._starting[i] = True

    def _listed(self) -> tuple[Any, ...]:
        """The stacked bundles as the kernel takes them (``vector_step``)."""
        if self._lists is None:
            self._lists = tuple(List([b]) for b in (self._runs, self._plants, self._cms))
        runs, plants, cms = self._lists
        return runs, plants, cms, self._outs, self._gains, *self._own_lists

    def _step_all(self) -> None:
        """The compiled step of every plant (``vector_step``): starts, steps, outcomes."""
        eps, trajs, cps = self._shared
        self._kernel(
            self._bounds, eps, trajs, cps, *self._listed(), self._datas, self._actions,
            self._starting, self._obs, self._rewards, self._status, *self._scratch,
        )  # fmt: skip
        self._terminated[:], self._truncated[:] = episode_ends(self._status)
        self._starting[:] = False
        self._needs_reset[:] = self._terminated | self._truncated

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset every sub-env; ``seed`` an int (sub-env ``i`` gets ``seed + i``) or a list."""
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ConfigError(f"reset: {len(seeds)} seeds for {self.num_envs} envs")
        for i, s in enumerate(seeds):
            if s is not None or self._runs is None:
                self._rngs[i] = seeding.np_random(s)[0]
            self._new_episode(i)
        self._step_all()  # every plant starts: no action is read
        return self._obs.copy(), {}

    def step(
        self, actions: ArrayLike
    ) -> tuple[NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:  # fmt: skip  # noqa: E501
        """Step every plant one env step in one compiled call (see the class docstring)."""
        if self._runs is None:
            raise RuntimeError("SlungLoadVectorEnv.step called before reset()")
        self._actions[:] = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 4)
        for i in np.flatnonzero(self._needs_reset):
            # finished at the last step: its slot starts a new episode instead (NEXT_STEP)
            self._new_episode(int(i))
        self._step_all()
        return (
            self._obs.copy(), self._rewards.copy(), self._terminated.copy(),
            self._truncated.copy(), {},
        )  # fmt: skip

    @property
    def times(self) -> NDArray[np.float64]:
        """Simulated time of each sub-env, s."""
        period = self.parts.setup.control_period
        return self._ems.k[:, 0] * period
