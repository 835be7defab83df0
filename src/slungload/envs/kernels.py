"""The environment's step as a compiled kernel built of the simulator's own kernels.

One env step (:func:`env_transition`) runs ``substeps`` controller periods of the
closed loop of :mod:`slungload.sim.loop`, each exactly as the simulator runs one:
the command ``u`` of the period (from the action, depending on the mode), then
:func:`~slungload.sim.loop.plant_finish` (record, advance the plant ``steps`` steps
of ``dt`` with ``u`` held, sample the next period, check the state), on the paper's
plant or the full one. The command of a period, per action mode (``a`` the action
clipped to [-1, 1], ``c = offset + scale * a``):

* ``THRUST_MOMENTS``: ``u = clip(c, u_low, u_high)``, held for the whole env step;
* ``ATTITUDE``: ``c`` = [U1 (N), phi_d (rad), theta_d (rad), yaw rate r_d (rad/s)];
  every period the attitude loop of the built-in cascade
  (:func:`~slungload.control.cascade.attitude_step`) flies U1 (clipped to
  [u_low[0], u_high[0]]), phi_d, theta_d and a yaw set-point that starts at the
  initial yaw and moves by ``r_d * period`` per period;
* ``RESIDUAL``: every period the scenario's own controller, any compiled kind
  (:func:`~slungload.control.kernels.controller_step`), runs and ``c`` is added to
  its ``u``, clipped to [u_low, u_high].

An episode starts in :func:`env_start`. The vector env steps all its plants in one
call of :func:`vector_step`, which shares them among numba's threads in blocks
(:func:`vector_step_serial`: the same in the calling thread alone); the single env
is :func:`vector_step_serial` with one plant, so both envs fly one compiled kernel.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import prange
from numba.extending import overload
from numpy.typing import NDArray

from slungload._jit import kernel, njit
from slungload.control.cascade import CascadePacked, attitude_step
from slungload.control.kernels import CACHED, controller_reset, controller_step
from slungload.conventions import IPSI, REF_YAW, REF_YAW_RATE
from slungload.sim.loop import (
    COMPLETED,
    RUNNING,
    SLACK_CABLE,
    plant_finish,
    plant_record,
    plant_start,
)
from slungload.sim.trajectories import reference_kernel

THRUST_MOMENTS, ATTITUDE, RESIDUAL = range(3)
ACTION_MODES: dict[str, int] = {
    "thrust-moments": THRUST_MOMENTS,
    "attitude": ATTITUDE,
    "residual": RESIDUAL,
}
"""Action mode names and their codes."""

N_BASE_OBS = 16
"""Observation entries before the reference points ahead (``docs/envs.md``)."""

# indices of the reward weights
W_TRACKING, W_SWING, W_SWING_RATE, W_EFFORT, W_FAILURE, W_ALIVE = range(6)
REWARD_TERMS: tuple[str, ...] = (
    "tracking", "swing", "swing_rate", "effort", "failure", "alive",
)  # fmt: skip
"""Names of the reward weights, in the order of ``EnvPacked.weights``."""


class EnvPacked(NamedTuple):
    """The env's settings as the kernels take them (read-only).

    ``mode`` a code of :data:`ACTION_MODES`; ``substeps`` controller periods per env
    step; ``offset``, ``scale`` (4) the map of the action to the command; ``u_low``,
    ``u_high`` (4) the bounds of U1..U4 (N); ``n_ahead`` reference points ahead,
    ``ahead_dt`` (s) apart; ``obs_low``, ``obs_high`` the observation bounds;
    ``weights`` (6) the reward weights in :data:`REWARD_TERMS` order.
    """

    mode: int
    substeps: int
    offset: NDArray[np.float64]
    scale: NDArray[np.float64]
    u_low: NDArray[np.float64]
    u_high: NDArray[np.float64]
    n_ahead: int
    ahead_dt: float
    obs_low: NDArray[np.float64]
    obs_high: NDArray[np.float64]
    weights: NDArray[np.float64]


class EnvMemory(NamedTuple):
    """The env's own working state.

    ``k`` (1) the controller period reached; ``cmd`` (4) the action's command;
    ``aref`` (12) the reference the attitude mode hands the attitude loop (yaw
    set-point in ``aref[REF_YAW]``, yaw rate in ``aref[REF_YAW_RATE]``); ``yaw_sp`` (1) the yaw
    set-point, rad; ``ahead`` (12) scratch for the reference ahead; ``no_outputs``
    (8) and ``no_gains`` (8, 3) NaN, recorded where no built-in channel runs.
    """

    k: NDArray[np.int64]
    cmd: NDArray[np.float64]
    aref: NDArray[np.float64]
    yaw_sp: NDArray[np.float64]
    ahead: NDArray[np.float64]
    no_outputs: NDArray[np.float64]
    no_gains: NDArray[np.float64]


def new_env_memory() -> EnvMemory:
    """Fresh env memory."""
    return EnvMemory(
        np.zeros(1, dtype=np.int64), np.zeros(4), np.zeros(12), np.zeros(1), np.zeros(12),
        np.full(8, np.nan), np.full((8, 3), np.nan),
    )  # fmt: skip


@njit(cache=True, inline="always")
def env_start(ep, run, plant, traj, cp, cm, mem, em, obs):  # type: ignore[no-untyped-def]
    """Start an episode: the controller's reset, the plant's initial state, period 0.

    Resets the controller memory ``cm``, starts ``plant`` (its initial state, period
    0 sampled), starts the env's memory (period 0, the yaw set-point at the initial
    yaw) and writes the first observation into ``obs``.
    """
    controller_reset(cp, cm)
    plant_start(plant, run, traj, mem)
    em.k[0] = 0
    em.yaw_sp[0] = run.x0[IPSI]
    aref = em.aref
    for i in range(aref.shape[0]):
        aref[i] = 0.0
    env_observe(ep, run, traj, mem, em, obs)


@njit(cache=True, inline="always")
def env_observe(ep, run, traj, mem, em, obs):  # type: ignore[no-untyped-def]
    """Write the observation of the current period into ``obs`` (float32).

    From the measurement ``mem.y`` and the reference ``mem.ref`` of period
    ``em.k[0]``; the layout is ``docs/envs.md``'s. A non-finite entry becomes 0 and
    every entry is clipped to [obs_low, obs_high]; nothing is allocated.
    """
    y, ref, ahead = mem.y, mem.ref, em.ahead
    lo, hi = ep.obs_low, ep.obs_high
    for i in range(3):
        _observe(obs, i, ref[i] - y[i], lo, hi)  # position error, m
        _observe(obs, 3 + i, ref[3 + i] - y[8 + i], lo, hi)  # velocity error, m/s
        _observe(obs, 9 + i, y[11 + i], lo, hi)  # body rates p, q, r, rad/s
    _observe(obs, 6, y[3], lo, hi)  # roll, rad
    _observe(obs, 7, y[4], lo, hi)  # pitch, rad
    e_psi = ref[REF_YAW] - y[IPSI]
    _observe(obs, 8, math.atan2(math.sin(e_psi), math.cos(e_psi)), lo, hi)  # yaw error, rad
    for i, slot in enumerate((6, 7, 14, 15)):
        _observe(obs, 12 + i, y[slot], lo, hi)  # swing, rad and rad/s
    t = em.k[0] * run.period
    for j in range(ep.n_ahead):
        reference_kernel(traj, t + (j + 1) * ep.ahead_dt, ahead)
        for i in range(3):
            _observe(obs, 16 + 3 * j + i, ahead[i] - y[i], lo, hi)


@njit(cache=True, inline="always")
def _observe(obs, i, value, lo, hi):  # type: ignore[no-untyped-def]
    """Entry ``i`` of the observation: ``value`` (0 where not finite) clipped to [lo, hi]."""
    v = value if math.isfinite(value) else 0.0
    obs[i] = min(max(v, lo[i]), hi[i])


@njit(cache=True, inline="always")
def env_reward(ep, mem, action, failed):  # type: ignore[no-untyped-def]
    """The reward of an env step from the true state at its end (``docs/envs.md``)."""
    w, x, ref = ep.weights, mem.x, mem.ref
    if failed:
        return -w[W_FAILURE]
    e2 = 0.0
    for i in range(3):
        e2 += (ref[i] - x[i]) ** 2
    effort = 0.0
    for i in range(4):
        a = min(max(action[i], -1.0), 1.0)
        effort += a * a
    r = (
        w[W_ALIVE]
        - w[W_TRACKING] * e2
        - w[W_SWING] * (x[6] * x[6] + x[7] * x[7])
        - w[W_SWING_RATE] * (x[14] * x[14] + x[15] * x[15])
        - w[W_EFFORT] * effort
    )
    return r if math.isfinite(r) else -w[W_FAILURE]


@njit(cache=True, inline="always")
def _clip(v, lo, hi):  # type: ignore[no-untyped-def]
    return min(max(v, lo), hi)


def attitude_command(params, memory, cmd, lo, hi, aref, y, u):  # type: ignore[no-untyped-def]
    """Attitude mode: the cascade's attitude loop flies ``cmd`` (compiled code only)."""
    raise NotImplementedError("attitude_command is called from compiled code only")


@overload(attitude_command, jit_options=CACHED)
def _attitude_command(params, memory, cmd, lo, hi, aref, y, u):  # type: ignore[no-untyped-def]
    if getattr(params, "instance_class", None) is CascadePacked:

        def cascade(params, memory, cmd, lo, hi, aref, y, u):  # type: ignore[no-untyped-def]
            held = memory.held
            held[0] = _clip(cmd[0], lo[0], hi[0])
            held[1], held[2] = cmd[1], cmd[2]
            attitude_step(params, memory, y, aref, u)

        return cascade

    # the env builds the cascade for the attitude mode (env.build_env_parts): never flown
    def other(params, memory, cmd, lo, hi, aref, y, u):  # type: ignore[no-untyped-def]
        for i in range(4):
            u[i] = math.nan

    return other


@njit(cache=True, inline="always")
def env_advance(ep, run, plant, traj, cp, cm, outputs, gains, mem, em, action, data):  # type: ignore[no-untyped-def]
    """Run the controller periods of one env step; return the loop's status code.

    ``cp``, ``cm`` the controller's bundles (any compiled kind in residual mode, the
    cascade in attitude mode), whose step writes ``outputs`` (8) and ``gains`` (8, 3);
    ``plant`` the paper's or a :class:`~slungload.sim.loop.FullPlant`. ``RUNNING``
    while the episode goes on; ``COMPLETED`` when period ``n_control`` (the scenario's
    duration) is reached, recorded in ``data``; else the failed check's or the slack
    cable's code. See the module docstring for the command.
    """
    cmd, u, y, lo, hi = em.cmd, mem.u, mem.y, ep.u_low, ep.u_high
    mode = ep.mode
    for i in range(4):
        cmd[i] = ep.offset[i] + ep.scale[i] * _clip(action[i], -1.0, 1.0)
    if mode == THRUST_MOMENTS:
        for i in range(4):
            u[i] = _clip(cmd[i], lo[i], hi[i])
        outputs, gains = em.no_outputs, em.no_gains
    elif mode == ATTITUDE:
        em.aref[REF_YAW_RATE] = cmd[3]
    k = em.k[0]
    status = RUNNING
    for _ in range(ep.substeps):
        if mode == RESIDUAL:
            controller_step(cp, cm, y, mem.ref, u)
            for i in range(4):
                u[i] = _clip(u[i] + cmd[i], lo[i], hi[i])
        elif mode == ATTITUDE:
            em.aref[REF_YAW] = em.yaw_sp[0]
            attitude_command(cp, cm, cmd, lo, hi, em.aref, y, u)
            em.yaw_sp[0] += cmd[3] * run.period
        status, _ = plant_finish(plant, run, traj, mem, k, outputs, gains, data)
        if status == SLACK_CABLE:  # stopped at the record: the plant did not advance
            break
        k += 1  # the plant advanced, whether or not its state then failed a check
        if status != RUNNING:
            break
        if k == run.n_control:
            # the last period: recorded (with the command held) and the episode ends
            status = plant_record(plant, run, mem, k, outputs, gains, data)
            break
    em.k[0] = k
    return status


@njit(cache=True, inline="always")
def env_transition(ep, run, plant, traj, cp, cm, outputs, gains, mem, em, action, data, obs):  # type: ignore[no-untyped-def]
    """One env step: advance, reward, observe; return ``(status, reward)``."""
    status = env_advance(ep, run, plant, traj, cp, cm, outputs, gains, mem, em, action, data)
    failed = status != RUNNING and status != COMPLETED
    reward = env_reward(ep, mem, action, failed)
    env_observe(ep, run, traj, mem, em, obs)
    return status, reward


# Not inlined into vector_step: numba's parallel passes, given the inlined kernels in
# the parallel loop's body, compiled a start that left the plant's state as it was.
@kernel
def _vector_slot(  # type: ignore[no-untyped-def]
    ep, run, plant, traj, cp, cm, outputs, gains, mem, em, action, data, start, obs, rewards,
    status, i,
):  # fmt: skip
    """Plant ``i`` of :func:`vector_step`: its start or its env step, and its outcome."""
    if start:
        env_start(ep, run, plant, traj, cp, cm, mem, em, obs)
        st, r = RUNNING, 0.0
    else:
        st, r = env_transition(
            ep, run, plant, traj, cp, cm, outputs, gains, mem, em, action, data, obs
        )
    rewards[i] = r
    status[i] = st


@njit(cache=True)
def _vector_block(
    c, bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, actions, datas,
    starting, obs, rewards, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """The plants of block ``c`` of :func:`vector_step`, one after another."""
    ep, traj, cp = eps[c], trajs[c], cps[c]
    for i in range(bounds[c], bounds[c + 1]):
        _vector_slot(
            ep, runs[i], plants[i], traj, cp, cms[i], outs[i], gains[i], mems[i], ems[i],
            actions[i], datas[i], starting[i], obs[i], rewards, status, i,
        )  # fmt: skip


@njit(cache=True, parallel=True)
def vector_step(
    bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, actions, datas,
    starting, obs, rewards, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """One env step of every plant, the plants shared among the threads; no allocation.

    Plant ``i`` with ``starting[i]`` starts its episode (:func:`env_start`: its
    action is ignored, reward 0, status ``RUNNING``); every other plant takes
    :func:`env_transition`. ``obs`` (n, n_obs), ``rewards`` (n,) and ``status`` (n,
    int64: the loop's status codes) are written row by row.

    Every argument but the arrays is a typed list (passing one costs about 2 us, where
    a bundle of arrays costs 2 to 12 us): ``runs``, ``plants``, ``cms`` (controller
    memories), ``outs``, ``gains`` (the arrays their steps write), ``mems``, ``ems``,
    ``datas`` (records; no rows, no record) one item per plant; ``actions`` (n, 4).
    The plants are cut into ``len(bounds) - 1`` blocks, block ``c`` the plants
    ``bounds[c]`` to ``bounds[c + 1] - 1``, stepped one after another by one thread;
    ``eps[c]``, ``trajs[c]``, ``cps[c]`` are that block's own copy of the env's
    settings, the trajectory and the controller's constants (a reference count of an
    array two threads share is a cache line the cores pass to and fro). Each plant's
    numbers depend on its own arrays only: the same however many threads run the
    blocks, and the same as the plant stepped alone.
    """
    for block in prange(len(bounds) - 1):
        _vector_block(
            np.int64(block),  # the parallel loop counts unsigned; the lists take int64
            bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, actions, datas,
            starting, obs, rewards, status,
        )  # fmt: skip


@njit(cache=True)
def vector_step_serial(
    bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, actions, datas,
    starting, obs, rewards, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """:func:`vector_step` in the calling thread alone: no parallel region to wait for."""
    for c in range(len(bounds) - 1):
        _vector_block(
            c, bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, actions,
            datas, starting, obs, rewards, status,
        )  # fmt: skip
