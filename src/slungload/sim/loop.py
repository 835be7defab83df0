"""The closed loop, built of compiled kernels: sample, control, record, advance, check.

One skeleton, :func:`closed_loop`, flies every compiled controller on either plant:
numba picks the controller's step (:func:`slungload.control.kernels.controller_step`)
and the plant's pieces (:func:`plant_start`, :func:`plant_finish`) from the types of the
bundles it is given. :func:`python_loop` calls a controller object from Python between
the same plant kernels. Per controller period ``k`` (time ``t = k * period``):

1. the reference at ``t``, the measurement (state plus that period's sensor noise)
   and the disturbance forces (steady wind plus that period's gust) are sampled;
2. the controller returns ``u = [U1, U2, U3, U4]``;
3. row ``k`` of the record is written (:data:`SIGNAL_GROUPS`; a record shorter than
   the run is a ring of rows); a slack cable stops the run here when the scenario
   says so;
4. the plant advances ``steps`` RK4 steps of ``dt`` with ``u`` held (or the motor
   lag's applied input, updated each step), and the next period is sampled;
5. the state is checked (:func:`check_state`); a failed check records the offending
   state in row ``k + 1`` and stops the run.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba.extending import overload
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from slungload._jit import kernel, njit
from slungload.control.interface import Controller
from slungload.control.kernels import CACHED, controller_reset, controller_step
from slungload.conventions import (
    CHANNELS,
    INPUT_NAMES,
    N_STATES,
    REF_POS,
    REF_VEL,
    REF_YAW,
    STATE_NAMES,
)
from slungload.model.dynamics import (
    RK4Work,
    cable_direction_kernel,
    derivative_kernel,
    dynamics_with_forces,
    rk4_kernel,
    rk4_stages,
    rk4_work,
)
from slungload.model.params import PlantPacked
from slungload.model.plant import (
    ILOAD,
    N_PLANT_STATES,
    SLACK,
    TAUT,
    PackedPlant,
    PlantWork,
    plant_step_work,
    plant_work,
    taut_tension,
)
from slungload.model.rigid_body import euler_rates
from slungload.sim.trajectories import (
    REFERENCE_SIZE,
    TrajectoryPacked,
    reference_point,
    sample_reference,
)

SIGNAL_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("state", STATE_NAMES),
    ("reference", ("x_ref", "y_ref", "z_ref", "xd_ref", "yd_ref", "zd_ref", "psi_ref")),
    ("input", INPUT_NAMES),
    ("output", tuple(f"out_{c}" for c in CHANNELS)),
    ("gains", tuple(f"{k}_{c}" for c in CHANNELS for k in ("kp", "ki", "kd"))),
    ("tension", ("tension",)),
    ("load", ("x_load", "y_load", "z_load")),
)
"""The recorded signals, group by group: the one declaration of the record's columns (their
units: :func:`slungload.experiment.signal_units`, which has one for every name here, a test
holds).

``state`` the 16 states; ``reference`` the reference position (m), velocity (m/s)
and yaw (rad); ``input`` U1..U4 (N); ``output`` each channel's output (m/s^2 or
rad/s^2; NaN for a controller without channels); ``gains`` the gains each channel
used; ``tension`` the cable tension (N); ``load`` the load's position (m)."""

SIGNAL_NAMES: tuple[str, ...] = tuple(n for _, names in SIGNAL_GROUPS for n in names)
"""Column labels of the recorded time series, in order."""


def _slices() -> dict[str, slice]:
    out, start = {}, 0
    for group, names in SIGNAL_GROUPS:
        out[group] = slice(start, start + len(names))
        start += len(names)
    return out


SIGNAL_SLICES: dict[str, slice] = _slices()
"""Columns of each group of :data:`SIGNAL_GROUPS`."""

COL_REF = SIGNAL_SLICES["reference"].start
COL_INPUT = SIGNAL_SLICES["input"].start
COL_OUTPUT = SIGNAL_SLICES["output"].start
COL_GAINS = SIGNAL_SLICES["gains"].start
COL_TENSION = SIGNAL_SLICES["tension"].start
COL_LOAD = SIGNAL_SLICES["load"].start
N_SIGNALS = len(SIGNAL_NAMES)

# status codes of the kernels; simulator.ExitStatus names them
RUNNING, COMPLETED, DIVERGED, SINGULAR_SWING, SLACK_CABLE = -1, 0, 1, 2, 3
# which check failed (check_state)
CHECK_OK, CHECK_NOT_FINITE, CHECK_BETA, CHECK_ATTITUDE, CHECK_RATE, CHECK_POSITION = range(6)


class SafetyPacked(NamedTuple):
    """The safety limits as the kernels take them (see ``simulator.SafetyLimits``)."""

    beta_max: float
    attitude_max: float
    position_error_max: float
    stop_on_slack: bool
    rate_max: float


class RunPacked(NamedTuple):
    """Everything about one run but the plant, the trajectory and the controller.

    ``n_control`` controller periods of ``period`` (s), each ``steps`` plant steps of
    ``dt`` (s); initial state ``x0`` (16); steady disturbance forces ``wind`` (6: UAV,
    load; N); per-period gusts ``gusts`` (n_control + 1, 6; N) and sensor noise
    ``noise`` (n_control + 1, 16), used where ``has_gust`` / ``has_noise``; the motor
    lag's per-step ``motor_decay`` = exp(-dt / tau) (0: no lag) starting from
    ``hover_thrust`` (N); ``safety``.
    """

    n_control: int
    steps: int
    dt: float
    period: float
    x0: NDArray[np.float64]
    wind: NDArray[np.float64]
    has_gust: bool
    gusts: NDArray[np.float64]
    has_noise: bool
    noise: NDArray[np.float64]
    motor_decay: float
    hover_thrust: float
    safety: SafetyPacked


class LoopMemory(NamedTuple):
    """The loop's working state.

    Plant state ``x``, measurement ``y``, command ``u``, applied input ``applied``,
    forces ``forces`` (6), reference sample ``ref`` (12) and the RK4 scratch ``work``.
    """

    x: NDArray[np.float64]
    y: NDArray[np.float64]
    u: NDArray[np.float64]
    applied: NDArray[np.float64]
    forces: NDArray[np.float64]
    ref: NDArray[np.float64]
    work: RK4Work


def new_loop_memory() -> LoopMemory:
    """Fresh working memory for one run."""
    z = lambda n: np.zeros(n)  # noqa: E731
    return LoopMemory(z(N_STATES), z(N_STATES), z(4), z(4), z(6), z(REFERENCE_SIZE),
                      rk4_work())  # fmt: skip


class FullPlantPacked(NamedTuple):
    """The full plant of a run with any optional term on (:mod:`slungload.model.plant`).

    Its bundle ``plant``, initial 26-state ``xs0`` and cable mode ``mode0``, and the
    safety limits ``safety_slack`` (no beta limit) that apply while the cable is slack.
    Kept apart from :class:`RunPacked` and :class:`LoopMemory` so that the loop on the
    paper's plant carries none of it (every array in a tuple costs reference counts
    where it passes).
    With ``has_air_gust``, row ``k`` of ``air_gusts`` (n_control + 1, 3; m/s) is the
    gust velocity of the air over period ``k`` (:mod:`slungload.sim.gusts`), added to
    the wind of the plant's drag.
    """

    plant: PackedPlant
    xs0: NDArray[np.float64]
    mode0: int
    safety_slack: SafetyPacked
    has_air_gust: bool = False
    air_gusts: NDArray[np.float64] = np.zeros((1, 3))


class FullMemory(NamedTuple):
    """Working memory of the full plant.

    State ``xs`` (26; the loop's ``x`` is its view, :func:`plant_view`), cable mode
    ``mode[0]``, inputs ``ext`` (9), scratch ``plant_work``, one step's ``events`` and
    the run's ``event_log[:n_events[0]]``.
    """

    xs: NDArray[np.float64]
    mode: NDArray[np.int64]
    ext: NDArray[np.float64]
    plant_work: PlantWork
    events: NDArray[np.float64]
    event_log: NDArray[np.float64]
    n_events: NDArray[np.int64]


EVENT_LOG_ROWS = 65536
"""Cable events kept per run (time, kind, impulse, separation speed); more are counted."""


def new_full_memory(events_per_step: int = 8) -> FullMemory:
    """Fresh full-plant memory (``events_per_step``: the cable's ``max_events_per_step``)."""
    return FullMemory(
        np.zeros(N_PLANT_STATES), np.zeros(1, dtype=np.int64), np.zeros(9), plant_work(),
        np.zeros((events_per_step, 4)), np.zeros((EVENT_LOG_ROWS, 4)),
        np.zeros(1, dtype=np.int64),
    )  # fmt: skip


@njit(cache=True, inline="always")
def check_state(x, ref, safety):  # type: ignore[no-untyped-def]
    """Which check ``x`` fails (``CHECK_*``; ``CHECK_OK`` none), ``ref`` the reference.

    In order: a component not finite, |beta| > beta_max (the swing angles are singular
    at 90 deg), |phi| or |theta| > attitude_max, an angular rate (attitude or swing)
    beyond rate_max, the UAV farther than position_error_max from its reference.
    """
    for i in range(N_STATES):
        if not math.isfinite(x[i]):
            return CHECK_NOT_FINITE
    if abs(x[7]) > safety.beta_max:
        return CHECK_BETA
    if abs(x[3]) > safety.attitude_max or abs(x[4]) > safety.attitude_max:
        return CHECK_ATTITUDE
    for i in range(11, 16):
        if abs(x[i]) > safety.rate_max:
            return CHECK_RATE
    dx, dy, dz = ref[REF_POS] - x[0], ref[REF_POS + 1] - x[1], ref[REF_POS + 2] - x[2]
    if math.sqrt(dx * dx + dy * dy + dz * dz) > safety.position_error_max:
        return CHECK_POSITION
    return CHECK_OK


@njit(cache=True, inline="always")
def sample_period(run, traj, mem, k):  # type: ignore[no-untyped-def]
    """Sample period ``k``: reference, measurement, disturbance forces."""
    # arrays are taken out of the tuples once: each access to a tuple's array costs a
    # reference count, which in a loop costs more than the arithmetic
    x, y, forces, wind = mem.x, mem.y, mem.forces, run.wind
    sample_reference(traj, k, run.period, mem.ref)
    if run.has_noise:
        noise = run.noise
        for i in range(N_STATES):
            y[i] = x[i] + noise[k, i]
    else:
        for i in range(N_STATES):
            y[i] = x[i]
    if run.has_gust:
        gusts = run.gusts
        for i in range(6):
            forces[i] = wind[i] + gusts[k, i]
    else:
        for i in range(6):
            forces[i] = wind[i]


@njit(cache=True, inline="always")
def plant_view(pk, xs, x):  # type: ignore[no-untyped-def]
    """The 16-state ``x`` of the full plant's ``xs`` (26): what is measured and recorded.

    Slots 11..13 are the Euler-angle rates in every case (``docs/conventions.md``): with
    the rigid body they follow from its body rates by the Z-Y-X kinematics.
    """
    for i in range(N_STATES):
        x[i] = xs[i]
    if pk.rigid_body:
        x[11], x[12], x[13] = euler_rates(xs[3], xs[4], xs[11], xs[12], xs[13])


@njit(cache=True, inline="always")
def start_run(run, traj, mem):  # type: ignore[no-untyped-def]
    """Set the initial state (and the motors at hover) and sample period 0."""
    for i in range(N_STATES):
        mem.x[i] = run.x0[i]
    mem.applied[0] = run.hover_thrust
    for i in range(1, 4):
        mem.applied[i] = 0.0
    sample_period(run, traj, mem, 0)


@njit(cache=True, inline="always")
def period_status(run, k, tension):  # type: ignore[no-untyped-def]
    """The status of period ``k`` at its record (``tension`` in N).

    ``SLACK_CABLE`` where the tension is <= 0 and the run stops on slack,
    ``COMPLETED`` after the last period, else ``RUNNING``.
    """
    status = RUNNING
    if tension <= 0.0 and run.safety.stop_on_slack:
        status = SLACK_CABLE
    elif k == run.n_control:
        status = COMPLETED
    return status


@njit(cache=True, inline="always")
def write_row(mem, k, outputs, gains, data, tension, lx, ly, lz):  # type: ignore[no-untyped-def]
    """Write row ``k`` of ``data`` (``tension`` in N, the load at ``(lx, ly, lz)``, m)."""
    x, u, ref = mem.x, mem.u, mem.ref
    row = data[k % data.shape[0]]  # a ring of rows where data is shorter than the run
    for i in range(N_STATES):
        row[i] = x[i]
    for i in range(3):  # the reference group: position, velocity, yaw
        row[COL_REF + i] = ref[REF_POS + i]
        row[COL_REF + 3 + i] = ref[REF_VEL + i]
    row[COL_REF + 6] = ref[REF_YAW]
    for i in range(4):
        row[COL_INPUT + i] = u[i]
    for c in range(8):
        row[COL_OUTPUT + c] = outputs[c]
        for j in range(3):
            row[COL_GAINS + 3 * c + j] = gains[c, j]
    row[COL_TENSION] = tension
    row[COL_LOAD] = lx
    row[COL_LOAD + 1] = ly
    row[COL_LOAD + 2] = lz


@njit(cache=True, inline="always")
def record_period(run, plant, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """Write row ``k`` of ``data`` for the command in ``mem.u``; return a status code.

    ``SLACK_CABLE`` where the tension is <= 0 and the run stops on slack,
    ``COMPLETED`` after the last period, else ``RUNNING``.
    """
    x, work = mem.x, mem.work
    acc = work.acc
    held = mem.applied if run.motor_decay > 0.0 else mem.u  # the input the plant holds
    # f(x, u) into the first RK4 stage: advance_period starts from it where u is held
    derivative_kernel(plant, held, mem.forces, x, work.k1, acc)
    return record_row(run, plant, mem, k, outputs, gains, data, acc[5])


@njit(cache=True, inline="always")
def record_row(run, plant, mem, k, outputs, gains, data, tension):  # type: ignore[no-untyped-def]
    """:func:`record_period` once the tension (N) of f(x, u) is known; its status code."""
    # no condition around the row: numba's inliner miscompiles a call inlined into a
    # conditional block of a function itself inlined (the load came out as zeros)
    x = mem.x
    nx, ny, nz = cable_direction_kernel(x[6], x[7])
    l = plant.l
    write_row(mem, k, outputs, gains, data, tension, x[0] + l * nx, x[1] + l * ny, x[2] + l * nz)
    return period_status(run, k, tension)


@njit(cache=True)
def lag_step(u, applied, decay):  # type: ignore[no-untyped-def]
    """One plant step of the motor lag: ``applied`` (4, N) moves toward the command ``u``.

    ``decay`` = exp(-dt / tau) of :class:`RunPacked`. Called, not inlined (numba's inliner
    miscompiles calls inlined into a conditional block); the compiler inlines it.
    """
    for i in range(4):
        applied[i] = u[i] + (applied[i] - u[i]) * decay


@njit(cache=True, inline="always")
def advance_period(run, plant, mem):  # type: ignore[no-untyped-def]
    """Integrate the plant over one controller period with the command held.

    Called right after :func:`record_period`, whose f(x, u) is the first step's first
    RK4 stage when there is no motor lag (with one, the applied input moves first).
    """
    x, u, applied, forces, work = mem.x, mem.u, mem.applied, mem.forces, mem.work
    decay, dt = run.motor_decay, run.dt
    for step in range(run.steps):
        if decay > 0.0:
            lag_step(u, applied, decay)
            rk4_kernel(plant, applied, forces, x, dt, work)
        elif step == 0:
            rk4_stages(plant, u, forces, x, dt, work)
        else:
            rk4_kernel(plant, u, forces, x, dt, work)


@njit(cache=True, inline="always")
def after_advance(run, traj, mem, k, data, safety):  # type: ignore[no-untyped-def]
    """Sample period ``k + 1`` and check the state against ``safety``.

    Return ``(status, rows recorded)``.
    """
    sample_period(run, traj, mem, k + 1)
    x = mem.x
    check = check_state(x, mem.ref, safety)
    if check == CHECK_OK:
        return RUNNING, k + 1
    row = data[(k + 1) % data.shape[0]]
    for i in range(N_STATES):
        row[i] = x[i]
    return (SINGULAR_SWING if check == CHECK_BETA else DIVERGED), k + 2


@njit(cache=True, inline="always")
def finish_period(run, plant, traj, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """Steps 3 to 5 of the module docstring; return ``(status, rows recorded)``."""
    status = record_period(run, plant, mem, k, outputs, gains, data)
    if status != RUNNING:
        return status, k + 1
    advance_period(run, plant, mem)
    return after_advance(run, traj, mem, k, data, run.safety)


# ----------------------------------------------------------------------------- full plant
# The pieces of a period on the full plant of slungload.model.plant (any optional term
# on); the loop compiled for the paper's plant contains none of them. The record and the
# period are called, not inlined: compiled once for every controller kind (a kind's loop
# on the full plant compiles in some 5 s, not 12 s, cold), where a call's cost (the
# bundles' arrays passed, some 100 ns) is lost in the full plant's period; the paper
# plant's part is inlined, the call would cost a sixth of its period.


@njit(cache=True, inline="always")
def start_full(full, mem, fmem):  # type: ignore[no-untyped-def]
    """Set the full plant's state and cable mode; ``mem.x`` becomes its 16-state view."""
    xs = fmem.xs
    for i in range(N_PLANT_STATES):
        xs[i] = full.xs0[i]
    fmem.mode[0] = full.mode0
    fmem.n_events[0] = 0
    plant_view(full.plant, xs, mem.x)


@njit(cache=True, inline="always")
def full_inputs(full, forces, ext, k):  # type: ignore[no-untyped-def]
    """The plant's ``ext`` (9) over period ``k``: the forces (6, N), the air's gust (3, m/s)."""
    for i in range(6):
        ext[i] = forces[i]
    if full.has_air_gust:
        gust = full.air_gusts
        for i in range(3):
            ext[6 + i] = gust[k, i]


@kernel
def record_full(run, full, mem, fmem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """:func:`record_period` for the full plant: its taut tension (0 while slack), its load."""
    pw, ext, xs = fmem.plant_work, fmem.ext, fmem.xs
    full_inputs(full, mem.forces, ext, k)
    tension = 0.0
    if fmem.mode[0] == TAUT:
        u = mem.applied if run.motor_decay > 0.0 else mem.u
        tension = taut_tension(full.plant, u, ext, xs, pw.U, pw.F, pw.acc)
    write_row(mem, k, outputs, gains, data, tension, xs[ILOAD], xs[ILOAD + 1], xs[ILOAD + 2])
    return period_status(run, k, tension)


@njit(cache=True, inline="always")
def advance_full(run, full, mem, fmem, k):  # type: ignore[no-untyped-def]
    """The full plant over controller period ``k``, command held; its events logged."""
    u, applied, forces = mem.u, mem.applied, mem.forces
    xs, ext, pw, events = fmem.xs, fmem.ext, fmem.plant_work, fmem.events
    log, n_events = fmem.event_log, fmem.n_events
    pk = full.plant
    decay, dt = run.motor_decay, run.dt
    full_inputs(full, forces, ext, k)
    mode = fmem.mode[0]
    for j in range(run.steps):
        t = k * run.period + j * dt
        if decay > 0.0:
            lag_step(u, applied, decay)
            mode, n = plant_step_work(pk, mode, applied, ext, xs, t, dt, events, pw)
        else:
            mode, n = plant_step_work(pk, mode, u, ext, xs, t, dt, events, pw)
        for e in range(n):
            row = n_events[0]
            if row < log.shape[0]:
                for c in range(4):
                    log[row, c] = events[e, c]
            n_events[0] = row + 1
    fmem.mode[0] = mode
    plant_view(pk, xs, mem.x)


@kernel
def finish_full(run, full, traj, mem, fmem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """:func:`finish_period` for the full plant (no beta check while the cable is slack)."""
    status = record_full(run, full, mem, fmem, k, outputs, gains, data)
    if status != RUNNING:
        return status, k + 1
    advance_full(run, full, mem, fmem, k)
    safety = full.safety_slack if fmem.mode[0] == SLACK else run.safety
    return after_advance(run, traj, mem, k, data, safety)


# ----------------------------------------------------------------------------- the loop
# One skeleton for every plant and every controller: the plant's two pieces and the
# controller's step are chosen by numba from the types of the bundles it is given
# (plant_start, plant_finish below; control.kernels.controller_step), when it compiles
# the loop for them. A kind or a plant is never named here.


class FullPlant(NamedTuple):
    """The full plant of a run and its working memory, as :func:`closed_loop` takes them."""

    full: FullPlantPacked
    memory: FullMemory


def plant_start(plant, run, traj, mem):  # type: ignore[no-untyped-def]
    """Set the initial state of ``plant`` and sample period 0 (compiled code only)."""
    raise NotImplementedError("plant_start is called from compiled code only")


def plant_finish(plant, run, traj, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """Steps 3 to 5 of the module docstring for ``plant``; ``(status, rows)`` (compiled)."""
    raise NotImplementedError("plant_finish is called from compiled code only")


def _is_full(plant) -> bool:  # type: ignore[no-untyped-def]
    return getattr(plant, "instance_class", None) is FullPlant


@overload(plant_start, jit_options=CACHED, inline="always")
def _plant_start(plant, run, traj, mem):  # type: ignore[no-untyped-def]
    if _is_full(plant):

        def full(plant, run, traj, mem):  # type: ignore[no-untyped-def]
            start_run(run, traj, mem)
            start_full(plant.full, mem, plant.memory)
            sample_period(run, traj, mem, 0)  # measure the full plant's view

        return full

    def paper(plant, run, traj, mem):  # type: ignore[no-untyped-def]
        start_run(run, traj, mem)

    return paper


@overload(plant_finish, jit_options=CACHED, inline="always")
def _plant_finish(plant, run, traj, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    if _is_full(plant):

        def full(plant, run, traj, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
            return finish_full(run, plant.full, traj, mem, plant.memory, k, outputs, gains, data)

        return full

    def paper(plant, run, traj, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
        return finish_period(run, plant, traj, mem, k, outputs, gains, data)

    return paper


def plant_record(plant, run, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """Write row ``k`` for the command in ``mem.u``; a status code (compiled code only)."""
    raise NotImplementedError("plant_record is called from compiled code only")


@overload(plant_record, jit_options=CACHED, inline="always")
def _plant_record(plant, run, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    if _is_full(plant):

        def full(plant, run, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
            return record_full(run, plant.full, mem, plant.memory, k, outputs, gains, data)

        return full

    def paper(plant, run, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
        return record_period(run, plant, mem, k, outputs, gains, data)

    return paper


@njit(cache=True)
def start_plant(plant, run, traj, mem):  # type: ignore[no-untyped-def]
    """:func:`plant_start`, callable from Python (:func:`python_loop`)."""
    plant_start(plant, run, traj, mem)


@njit(cache=True)
def finish_plant(plant, run, traj, mem, k, outputs, gains, data):  # type: ignore[no-untyped-def]
    """:func:`plant_finish`, callable from Python (:func:`python_loop`)."""
    return plant_finish(plant, run, traj, mem, k, outputs, gains, data)


@kernel
def closed_loop(run, plant, traj, params, memory, outputs, gains, mem, data, k0, k1):  # type: ignore[no-untyped-def]
    """Controller periods ``k0`` to ``k1 - 1`` of a run, compiled; return ``(rows, status)``.

    ``plant`` is the paper's plant (``PlantPacked``) or a :class:`FullPlant`;
    ``params``, ``memory`` a compiled controller's bundles (any kind registered with
    :func:`~slungload.control.kernels.register_kernel`), whose step writes
    ``outputs`` (8) and ``gains`` (8, 3). Period 0 starts the run (the plant's initial
    state, the controller's reset). The status is ``RUNNING`` where period ``k1 - 1``
    ended without a stop: the next call goes on with ``k0 = k1``. A run in pieces
    gives the same numbers as a run in one call.
    """
    if k0 == 0:
        plant_start(plant, run, traj, mem)
        controller_reset(params, memory)
    loop_y, loop_ref, loop_u = mem.y, mem.ref, mem.u
    for k in range(k0, min(k1, run.n_control + 1)):
        controller_step(params, memory, loop_y, loop_ref, loop_u)
        status, rows = plant_finish(plant, run, traj, mem, k, outputs, gains, data)
        if status != RUNNING:
            return rows, status
    return k1, RUNNING


def python_loop(
    run: RunPacked,
    plant: PlantPacked | FullPlant,
    traj: TrajectoryPacked,
    controller: Controller,
    data: NDArray[np.float64],
    integrator: str = "rk4",
    mem: LoopMemory | None = None,
) -> tuple[int, int, str]:
    """The whole run with any controller, called from Python; the plant steps compiled.

    The same periods as :func:`closed_loop` (the same plant kernels), with the command
    from ``controller.update``. ``integrator = "solve_ivp"`` integrates each plant step
    of the paper's plant with scipy's DOP853 (rtol 1e-10) instead of RK4, as a
    reference. Returns ``(rows, status, reason)``; status :data:`CONTROLLER_ERROR` is
    a controller error, with the reason.
    """
    mem = new_loop_memory() if mem is None else mem
    start_plant(plant, run, traj, mem)
    outputs = getattr(controller, "outputs", None)
    gains = getattr(controller, "gains", None)
    no_outputs, no_gains = np.full(8, np.nan), np.full((8, 3), np.nan)
    controller.reset()
    reference_ivp = integrator != "rk4" and not isinstance(plant, FullPlant)
    for k in range(run.n_control + 1):
        t = k * run.period
        u, failure = command(controller, t, mem.y.copy(), reference_point(mem.ref))
        if failure:
            return k, CONTROLLER_ERROR, failure
        mem.u[:] = u
        out = np.asarray(outputs, dtype=float) if outputs is not None else no_outputs
        g = np.asarray(gains(), dtype=float) if gains is not None else no_gains
        if reference_ivp:
            assert not isinstance(plant, FullPlant)
            status = record_period(run, plant, mem, k, out, g, data)
            if status != RUNNING:
                return k + 1, status, ""
            _advance_solve_ivp(run, plant, mem, t)
            status, rows = after_advance(run, traj, mem, k, data, run.safety)
        else:
            status, rows = finish_plant(plant, run, traj, mem, k, out, g, data)
        if status != RUNNING:
            return rows, status, ""
    return run.n_control + 1, COMPLETED, ""


CONTROLLER_ERROR = -2


def _advance_solve_ivp(run: RunPacked, plant: PlantPacked, mem: LoopMemory, t: float) -> None:
    from slungload.model.params import Params

    params = Params(*plant)
    f_uav, f_load = tuple(mem.forces[:3]), tuple(mem.forces[3:])
    for j in range(run.steps):
        if run.motor_decay > 0.0:
            lag_step(mem.u, mem.applied, run.motor_decay)
        u = mem.applied.copy() if run.motor_decay > 0.0 else mem.u.copy()
        tj = t + j * run.dt
        sol = solve_ivp(
            lambda _t, s, u=u: dynamics_with_forces(_t, s, u, f_uav, f_load, params),  # type: ignore[misc]
            (tj, tj + run.dt), mem.x, method="DOP853", rtol=1e-10, atol=1e-12,
        )  # fmt: skip
        mem.x[:] = sol.y[:, -1]


def command(controller: Controller, t: float, y: NDArray, ref: object) -> tuple[NDArray, str]:
    """The controller's command at ``t`` and ``""``, or ``(zeros, why it is unusable)``."""
    name = type(controller).__name__
    try:
        raw = controller.update(t, y, ref)  # type: ignore[arg-type]
        u = np.asarray(raw, dtype=float).reshape(-1)
    except Exception as exc:  # a user's controller may raise anything; the run reports it
        return np.zeros(4), f"{name}.update raised {type(exc).__name__}: {exc} at t = {t:.3f} s"
    if u.shape != (4,):
        return np.zeros(4), (
            f"{name}.update returned {u.size} value(s) at t = {t:.3f} s; "
            "it must return 4: [U1, U2, U3, U4]"
        )
    if not np.all(np.isfinite(u)):
        bad = ", ".join(f"{INPUT_NAMES[i]} = {u[i]}" for i in np.flatnonzero(~np.isfinite(u)))
        return np.zeros(4), f"{name}.update returned a non-finite command at t = {t:.3f} s: {bad}"
    return u, ""
