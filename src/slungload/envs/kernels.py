"""The environment's step as a compiled kernel built of the simulator's own kernels.

One env step (:func:`group_step`) runs ``substeps`` controller periods of the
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
(:func:`vector_step_serial`: the same in the calling thread alone), each block in
groups of :data:`~slungload.model.lanes.LANES` plants that advance period by period
side by side: the paper's plants of a group in the lanes of one vector
(:mod:`slungload.model.lanes`). The single env is the vector env of one plant.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import prange
from numba.extending import overload
from numba.typed import List
from numpy.typing import NDArray

from slungload._jit import kernel, njit
from slungload.control.cascade import CascadePacked, attitude_step
from slungload.control.kernels import CACHED, controller_reset, controller_step
from slungload.conventions import IPSI, REF_YAW, REF_YAW_RATE
from slungload.model.lanes import (
    GROUP_SIZE,
    LANES,
    T,
    at,
    lanes_derivative,
    lanes_rk4_stages,
    put_input,
    put_lane,
    take_state,
)
from slungload.sim.loop import (
    COMPLETED,
    RUNNING,
    SLACK_CABLE,
    FullPlant,
    after_advance,
    lag_step,
    period_status,
    plant_finish,
    plant_record,
    plant_start,
    record_row,
)
from slungload.sim.stacked import row_of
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


def new_scratch(blocks: int) -> tuple[List, List]:
    """The groups' scratch of ``blocks`` blocks of :func:`vector_step`: ``(works, lanes)``."""
    works = List([np.zeros(GROUP_SIZE) for _ in range(blocks)])
    lanes = List([np.zeros(LANE_SCRATCH, dtype=np.int64) for _ in range(blocks)])
    return works, lanes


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


@kernel
def start_episode(ep, run, plant, traj, cp, cm, mem, em, obs):  # type: ignore[no-untyped-def]
    """:func:`env_start`, called (compiled once per controller kind, not in every group's step)."""
    env_start(ep, run, plant, traj, cp, cm, mem, em, obs)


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


@kernel  # called: compiled once for every controller kind
def env_begin(ep, mem, em, action):  # type: ignore[no-untyped-def]
    """The env step's command from ``action`` (module docstring): into ``em.cmd``."""
    cmd, u, lo, hi = em.cmd, mem.u, ep.u_low, ep.u_high
    for i in range(4):
        cmd[i] = ep.offset[i] + ep.scale[i] * _clip(action[i], -1.0, 1.0)
    if ep.mode == THRUST_MOMENTS:
        for i in range(4):
            u[i] = _clip(cmd[i], lo[i], hi[i])
    elif ep.mode == ATTITUDE:
        em.aref[REF_YAW_RATE] = cmd[3]


@njit(cache=True, inline="always")
def env_command(ep, run, cp, cm, mem, em):  # type: ignore[no-untyped-def]
    """The command ``mem.u`` of one controller period (held in thrust-moments mode)."""
    cmd, u, y, lo, hi = em.cmd, mem.u, mem.y, ep.u_low, ep.u_high
    if ep.mode == RESIDUAL:
        controller_step(cp, cm, y, mem.ref, u)
        for i in range(4):
            u[i] = _clip(u[i] + cmd[i], lo[i], hi[i])
    elif ep.mode == ATTITUDE:
        em.aref[REF_YAW] = em.yaw_sp[0]
        attitude_command(cp, cm, cmd, lo, hi, em.aref, y, u)
        em.yaw_sp[0] += cmd[3] * run.period


@njit(cache=True, inline="always")
def env_signals(ep, em, outputs, gains):  # type: ignore[no-untyped-def]
    """What the record takes as the channels' outputs and gains: NaN without a controller."""
    o, g = outputs, gains
    if ep.mode == THRUST_MOMENTS:
        o, g = em.no_outputs, em.no_gains
    return o, g


@njit(cache=True, inline="always")
def env_period_end(run, k, status):  # type: ignore[no-untyped-def]
    """After period ``k`` finished with ``status``: ``(status, k reached, goes on, last)``.

    A slack cable stops at the record (the plant did not advance); any other end
    counts the period. ``last``: period ``n_control`` (the scenario's duration) is
    reached, to be recorded with the command held (:func:`group_step`), and the
    episode ends. Arithmetic alone: numba's inliner miscompiles a call inlined into a
    conditional block of an inlined function.
    """
    going = False
    last = False
    if status != SLACK_CABLE:
        k += 1  # the plant advanced, whether or not its state then failed a check
        if status == RUNNING:
            last = k == run.n_control
            going = not last
    return status, k, going, last


@kernel  # called: compiled once for every controller kind
def env_reward_observe(ep, run, traj, mem, em, action, status, obs):  # type: ignore[no-untyped-def]
    """The reward of the env step that ended with ``status``; its observation into ``obs``."""
    failed = status != RUNNING and status != COMPLETED
    reward = env_reward(ep, mem, action, failed)
    env_observe(ep, run, traj, mem, em, obs)
    return reward


# the lanes' scratch of a group (int64, LANE_SCRATCH): each lane's status, period reached
# and whether it goes on; the list of the lanes that take the group's step, and of those
# whose plant advances
_STATUS, _K, _GOING, _STEPPING, _ADVANCING = (c * LANES for c in range(5))
LANE_SCRATCH = 5 * LANES
"""Length of a group's lane scratch (int64)."""

# numba's inliner miscompiles some calls it inlines into a conditional block (a state left unset, a
# load position of zeros, measured): here every inlined call runs in a loop over a list
# of lanes, and a conditional block holds only plain assignments or calls not inlined


@njit(cache=True, inline="always")
def _listed_lanes(lane, start, count, want_status):  # type: ignore[no-untyped-def]
    """List the going lanes at ``lane[start:]``; return how many.

    With ``want_status``, only those whose status is ``RUNNING`` (the plants that advance).
    """
    n = 0
    for lane_j in range(count):
        keep = lane[_GOING + lane_j] != 0
        if want_status:
            keep = keep and lane[_STATUS + lane_j] == RUNNING
        if keep:
            lane[start + n] = lane_j
            n += 1
    return n


def group_periods(ep, runs, plants, traj, outs, gains, mems, ems, datas, lane, i0, count, w):  # type: ignore[no-untyped-def]
    """One controller period of the going plants of a group, their commands in ``mem.u``.

    For each lane ``j < count`` with ``lane[_GOING + j]``, plant ``i0 + j``'s period
    ``lane[_K + j]`` as :func:`~slungload.sim.loop.plant_finish` runs it, its status
    into ``lane[_STATUS + j]``; the record takes :func:`env_signals`. The bundles are
    stacked (:mod:`slungload.sim.stacked`). The paper's plants advance together in the
    lanes of ``w`` (:mod:`slungload.model.lanes`); full plants one by one. Compiled code
    only.
    """
    raise NotImplementedError("group_periods is called from compiled code only")


# called, not inlined: the plant's part of a period, compiled once for every controller kind
@overload(group_periods, jit_options=CACHED)
def _group_periods(ep, runs, plants, traj, outs, gains, mems, ems, datas, lane, i0, count, w):  # type: ignore[no-untyped-def]
    if getattr(plants, "instance_class", None) is FullPlant:

        def full(ep, runs, plants, traj, outs, gains, mems, ems, datas, lane, i0, count, w):  # type: ignore[no-untyped-def]
            n_going = _listed_lanes(lane, _STEPPING, count, False)
            for q in range(n_going):
                lane_j = lane[_STEPPING + q]
                plant_i = i0 + lane_j
                rec_out, rec_gains = env_signals(
                    ep, row_of(ems, plant_i), outs[plant_i], gains[plant_i]
                )
                plant_status, _ = plant_finish(
                    row_of(plants, plant_i), row_of(runs, plant_i), traj, row_of(mems, plant_i),
                    lane[_K + lane_j], rec_out, rec_gains, datas[plant_i],
                )  # fmt: skip
                lane[_STATUS + lane_j] = plant_status

        return full

    def paper(ep, runs, plants, traj, outs, gains, mems, ems, datas, lane, i0, count, w):  # type: ignore[no-untyped-def]
        # every plant of the env has the scenario's rates and motor lag (not randomised)
        lag_decay, step_dt, n_steps = runs.motor_decay[i0], runs.dt[i0], runs.steps[i0]
        has_lag = lag_decay > 0.0
        n_going = _listed_lanes(lane, _STEPPING, count, False)
        for q in range(n_going):
            lane_j = lane[_STEPPING + q]
            plant_mem = row_of(mems, i0 + lane_j)
            held_input = plant_mem.u
            if has_lag:
                held_input = plant_mem.applied
            put_lane(
                w, lane_j, row_of(plants, i0 + lane_j), plant_mem.x, held_input, plant_mem.forces
            )
        lanes_derivative(w)  # f(x, u): the record's tension and the first RK4 stage
        for q in range(n_going):
            lane_j = lane[_STEPPING + q]
            lane[_STATUS + lane_j] = period_status(
                row_of(runs, i0 + lane_j), lane[_K + lane_j], w[at(T, lane_j)]
            )
        if datas.shape[1] > 1:  # a record of one row keeps none: its rows not worth writing
            _record_rows(ep, runs, plants, outs, gains, mems, ems, datas, lane, i0, n_going, w)
        n_advancing = _listed_lanes(lane, _ADVANCING, count, True)
        for plant_step in range(n_steps):
            if has_lag:
                _lagged_inputs(mems, lane, i0, n_advancing, lag_decay, w)
                lanes_derivative(w)
            elif plant_step > 0:
                lanes_derivative(w)
            lanes_rk4_stages(w, step_dt)
        for q in range(n_advancing):
            lane_j = lane[_ADVANCING + q]
            plant_i = i0 + lane_j
            plant_mem, plant_run = row_of(mems, plant_i), row_of(runs, plant_i)
            take_state(w, lane_j, plant_mem.x)
            plant_status, _ = after_advance(
                plant_run, traj, plant_mem, lane[_K + lane_j], datas[plant_i], plant_run.safety
            )
            lane[_STATUS + lane_j] = plant_status

    return paper


@kernel  # called: numba's inliner miscompiles calls inlined into a conditional block
def _record_rows(ep, runs, plants, outs, gains, mems, ems, datas, lane, i0, n_going, w):  # type: ignore[no-untyped-def]
    """Row ``k`` of each going lane's record (:func:`~slungload.sim.loop.record_row`)."""
    for q in range(n_going):
        lane_j = lane[_STEPPING + q]
        plant_i = i0 + lane_j
        rec_out, rec_gains = env_signals(ep, row_of(ems, plant_i), outs[plant_i], gains[plant_i])
        record_row(
            row_of(runs, plant_i), row_of(plants, plant_i), row_of(mems, plant_i),
            lane[_K + lane_j], rec_out, rec_gains, datas[plant_i], w[at(T, lane_j)],
        )  # fmt: skip


@kernel
def _lagged_inputs(mems, lane, i0, n_advancing, decay, w):  # type: ignore[no-untyped-def]
    """The motor lag's step of the advancing lanes' applied inputs, into their lanes."""
    for q in range(n_advancing):
        lane_j = lane[_ADVANCING + q]
        plant_mem = row_of(mems, i0 + lane_j)
        lag_step(plant_mem.u, plant_mem.applied, decay)
        put_input(w, lane_j, plant_mem.applied)


@kernel
def _record_last(plant, run, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """:func:`~slungload.sim.loop.plant_record`, called (the episode's last row)."""
    return plant_record(plant, run, mem, k, outputs, gains, data)


@kernel
def group_step(  # type: ignore[no-untyped-def]
    ep, traj, cp, runs, plants, cms, outs, gains, mems, ems, datas, actions, starting, obs,
    rewards, status, i0, count, w, lane,
):  # fmt: skip
    """One env step of plants ``i0`` to ``i0 + count - 1`` (at most :data:`LANES`).

    ``runs``, ``plants``, ``cms`` (the controllers' memories), ``mems``, ``ems`` are the
    env's bundles stacked (:mod:`slungload.sim.stacked`), ``outs`` and ``gains`` the
    memories' recorded arrays, ``datas`` its records (n, rows, signals); ``actions``,
    ``starting``, ``obs``, ``rewards`` and ``status`` its rows. A starting plant starts
    its episode (:func:`start_episode`; reward 0, status ``RUNNING``); every other takes
    its env step, period by period beside the others: its command, the period
    (:func:`group_periods`), then :func:`env_period_end`; at the end its reward,
    observation and status code. ``w`` (:data:`~slungload.model.lanes.GROUP_SIZE`) and
    ``lane`` (:data:`LANE_SCRATCH`, int64) are scratch.
    """
    for lane_j in range(count):
        plant_i = i0 + lane_j
        lane[_GOING + lane_j] = 0
        lane[_STATUS + lane_j] = RUNNING
        if starting[plant_i]:
            start_episode(
                ep, row_of(runs, plant_i), row_of(plants, plant_i), traj, cp,
                row_of(cms, plant_i), row_of(mems, plant_i), row_of(ems, plant_i), obs[plant_i],
            )  # fmt: skip
            rewards[plant_i] = 0.0
            status[plant_i] = RUNNING
        else:
            lane[_GOING + lane_j] = 1
    # the lanes that take a step, in this list until the step's end
    n_stepping = _listed_lanes(lane, _ADVANCING, count, False)
    for q in range(n_stepping):
        lane_j = lane[_ADVANCING + q]
        plant_em = row_of(ems, i0 + lane_j)
        env_begin(ep, row_of(mems, i0 + lane_j), plant_em, actions[i0 + lane_j])
        lane[_K + lane_j] = plant_em.k[0]
    stepping = np.int64(0)
    for q in range(n_stepping):  # kept apart: group_periods writes over _ADVANCING
        stepping |= np.int64(1) << lane[_ADVANCING + q]
    for _ in range(ep.substeps):
        n_going = _listed_lanes(lane, _STEPPING, count, False)
        if n_going == 0:
            break
        for q in range(n_going):
            lane_j = lane[_STEPPING + q]
            plant_i = i0 + lane_j
            env_command(
                ep, row_of(runs, plant_i), cp, row_of(cms, plant_i), row_of(mems, plant_i),
                row_of(ems, plant_i),
            )  # fmt: skip
        group_periods(ep, runs, plants, traj, outs, gains, mems, ems, datas, lane, i0, count, w)
        n_going = _listed_lanes(lane, _STEPPING, count, False)
        for q in range(n_going):
            lane_j = lane[_STEPPING + q]
            plant_i = i0 + lane_j
            plant_run = row_of(runs, plant_i)
            plant_status, period_k, goes_on, at_end = env_period_end(
                plant_run, lane[_K + lane_j], lane[_STATUS + lane_j]
            )
            if at_end:
                rec_out, rec_gains = env_signals(
                    ep, row_of(ems, plant_i), outs[plant_i], gains[plant_i]
                )
                plant_status = _record_last(
                    row_of(plants, plant_i), plant_run, row_of(mems, plant_i), period_k,
                    rec_out, rec_gains, datas[plant_i],
                )  # fmt: skip
            lane[_STATUS + lane_j] = plant_status
            lane[_K + lane_j] = period_k
            lane[_GOING + lane_j] = goes_on
    for lane_j in range(count):
        lane[_GOING + lane_j] = (stepping >> lane_j) & 1  # the list of those that stepped
    n_stepped = _listed_lanes(lane, _STEPPING, count, False)
    for q in range(n_stepped):
        lane_j = lane[_STEPPING + q]
        plant_i = i0 + lane_j
        plant_em = row_of(ems, plant_i)
        plant_em.k[0] = lane[_K + lane_j]
        plant_status = lane[_STATUS + lane_j]
        rewards[plant_i] = env_reward_observe(
            ep, row_of(runs, plant_i), traj, row_of(mems, plant_i), plant_em,
            actions[plant_i], plant_status, obs[plant_i],
        )  # fmt: skip
        status[plant_i] = plant_status


@njit(cache=True)
def _vector_block(
    c, bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, datas, actions,
    starting, obs, rewards, status, works, lanes,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """The plants of block ``c`` of :func:`vector_step`, a group of LANES at a time."""
    ep, traj, cp, w, lane = eps[c], trajs[c], cps[c], works[c], lanes[c]
    runs, plants, cms, mems, ems = runs[0], plants[0], cms[0], mems[0], ems[0]
    hi = bounds[c + 1]
    for i0 in range(bounds[c], hi, LANES):
        group_step(
            ep, traj, cp, runs, plants, cms, outs, gains, mems, ems, datas, actions, starting,
            obs, rewards, status, i0, min(LANES, hi - i0), w, lane,
        )  # fmt: skip


@njit(cache=True, parallel=True)
def vector_step(
    bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, datas, actions,
    starting, obs, rewards, status, works, lanes,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """One env step of every plant, the plants shared among the threads; no allocation.

    Plant ``i`` with ``starting[i]`` starts its episode (:func:`env_start`: its action is
    ignored, reward 0, status ``RUNNING``); every other plant takes its env step
    (:func:`group_step`). ``obs`` (n, n_obs), ``rewards`` and ``status`` (n; the loop's
    status codes) are written row by row.

    ``runs``, ``plants``, ``cms`` (the controllers' memories), ``mems`` and ``ems`` are
    the plants' bundles stacked (:mod:`slungload.sim.stacked`), each the one item of a
    typed list (numba's parallel loop takes no tuple of arrays); ``outs`` (n, 8) and
    ``gains`` (n, 8, 3) the stacked memories' arrays their steps write; ``datas`` (n,
    rows, signals) their records, ``actions`` (n, 4). The plants are cut into ``len(bounds) -
    1`` blocks, block ``c`` the plants ``bounds[c]`` to ``bounds[c + 1] - 1``, stepped by
    one thread in groups of :data:`LANES`; ``eps[c]``, ``trajs[c]``, ``cps[c]`` (typed
    lists) are that block's own copy of the env's settings, the trajectory and the
    controller's constants (a reference count of an array two threads share is a cache
    line the cores pass to and fro), ``works[c]`` and ``lanes[c]`` its scratch. Each
    plant's numbers depend on its own rows only: the same however many threads run the
    blocks, and the same as the plant stepped alone.
    """
    for block in prange(len(bounds) - 1):
        _vector_block(
            np.int64(block),  # the parallel loop counts unsigned; the lists take int64
            bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, datas, actions,
            starting, obs, rewards, status, works, lanes,
        )  # fmt: skip


@njit(cache=True)
def vector_step_serial(
    bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, datas, actions,
    starting, obs, rewards, status, works, lanes,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """:func:`vector_step` in the calling thread alone: no parallel region to wait for."""
    for c in range(len(bounds) - 1):
        _vector_block(
            c, bounds, eps, trajs, cps, runs, plants, cms, outs, gains, mems, ems, datas,
            actions, starting, obs, rewards, status, works, lanes,
        )  # fmt: skip
