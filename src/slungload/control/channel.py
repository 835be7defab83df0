"""The PID and fuzzy-PID step, written once as a compiled kernel.

:class:`~slungload.control.pid.PID`, :class:`~slungload.control.fuzzy_pid.FuzzyPID`,
the cascade and the compiled closed loop all call :func:`channel_update`; a bank of
``n`` channels is one :class:`ChannelBank` (settings, read-only) and one
:class:`ChannelMemory` (state, mutated in place). The law (``docs/controllers.md``)::

    de, dm = error rate and minus the measurement rate, each optionally low-pass
             filtered: y_k = y_{k-1} + dt / (tau + dt) (x_k - y_{k-1}), started at x_0
    fuzzy PID only:
        (dKp, dKi, dKd) = tuner(clip(ke e), clip(kec de))
        K = max(K0 + scale * dK, 0)          (PID: K = K0)
    u = clip(Kp e + I + Kd D, output limits),  D = de (or dm: derivative on measurement)
    I = clip(I + Ki e dt, integral limits), held instead where the unclamped command
        with it exceeds an output limit and the increment pushes further that way

The integral is stored in output units as the running sum of ``Ki e dt`` with each
step's gain, so a gain change never makes the output jump.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba.core import types
from numba.extending import overload
from numpy.typing import NDArray

from slungload._jit import KERNEL_OPTIONS, njit
from slungload.fuzzy import FuzzyEngine, PackedEngine, paper_tuner
from slungload.fuzzy.compiled import EngineScratch, engine_scratch, evaluate_packed_with
from slungload.fuzzy.table import cached_table, table_lookup

__all__ = [
    "INFERENCE_MODES",
    "NO_TUNER",
    "ChannelBank",
    "ChannelMemory",
    "ExactTuner",
    "TableTuner",
    "TunerPacked",
    "channel_law",
    "channel_rates",
    "channel_update",
    "clipped_inputs",
    "fuzzy_outputs",
    "new_memory",
    "pack_tuner",
    "reset_memory",
    "stack_banks",
    "tuned_gains",
    "tuner_step",
]

INFERENCE_MODES: tuple[str, ...] = ("exact", "table")
"""How a fuzzy PID evaluates its tuner: exact Mamdani inference, or the query table."""

KIND_PID, KIND_FUZZY = 0, 1


class TableTuner(NamedTuple):
    """A two-input, three-output gain tuner as its query table (:mod:`slungload.fuzzy.table`).

    ``universes`` = [e_lo, e_hi, ec_lo, ec_hi]; outputs from ``table`` (3, n, n) on the
    grid ``table_geo`` = [e_lo, ec_lo, e_step, ec_step].
    """

    universes: NDArray[np.float64]
    table: NDArray[np.float64]
    table_geo: NDArray[np.float64]


class ExactTuner(NamedTuple):
    """A two-input, three-output gain tuner evaluated by exact inference on ``engine``.

    ``universes`` = [e_lo, e_hi, ec_lo, ec_hi]; ``scratch`` the evaluation's working
    arrays, reused by every call (a cascade makes its own: its loop runs without the GIL).
    """

    universes: NDArray[np.float64]
    engine: PackedEngine
    scratch: EngineScratch


TunerPacked = TableTuner | ExactTuner
"""A tuner as the kernels take it: its query table, or its engine for exact inference.

Two types, not one with a switch: a kernel is compiled for the one it is given and
carries only its arrays (every array a call passes costs)."""


def pack_tuner(tuner: FuzzyEngine | None = None, inference: str = "exact") -> TunerPacked:
    """Pack ``tuner`` (default: the paper's) for :func:`channel_update`."""
    engine = tuner if tuner is not None else paper_tuner()
    (e_lo, e_hi), (ec_lo, ec_hi) = engine.input_universes
    universes = np.array([e_lo, e_hi, ec_lo, ec_hi])
    if inference == "table":
        t = cached_table(engine)
        return TableTuner(universes, t.values, np.array([t.lo[0], t.lo[1], t.step[0], t.step[1]]))
    packed = engine.compiled()
    return ExactTuner(universes, packed, engine_scratch(packed))


class ChannelBank(NamedTuple):
    """Settings of ``n`` channels, one row each (read-only by convention).

    Attributes
    ----------
    kind : ndarray of int64, shape (n,)
        0 PID, 1 fuzzy PID.
    gains : ndarray, shape (n, 3)
        Kp, Ki, Kd (for a fuzzy PID the initial gains K0), output units per error
        unit, per (error unit s), per (error unit / s).
    limits : ndarray, shape (n, 4)
        Integral low, high and output low, high, output units (infinite allowed).
    on_measurement : ndarray of int64, shape (n,)
        1: the derivative term uses minus the measurement rate, not the error rate.
    tau : ndarray, shape (n,)
        Time constant of the derivative low-pass filter, s (0: none).
    ke, kec : ndarray, shape (n,)
        Quantisation factors of the error and its rate into the tuner's universes.
    scale : ndarray, shape (n, 3)
        Gain change per unit of the tuner's dKp, dKi, dKd.

    The tuner of the fuzzy channels travels beside the bank (a
    :class:`TunerPacked`), never inside it: the per-channel kernels then take only
    small arrays, which keeps a call cheap.
    """

    kind: NDArray[np.int64]
    gains: NDArray[np.float64]
    limits: NDArray[np.float64]
    on_measurement: NDArray[np.int64]
    tau: NDArray[np.float64]
    ke: NDArray[np.float64]
    kec: NDArray[np.float64]
    scale: NDArray[np.float64]


class ChannelMemory(NamedTuple):
    """State and diagnostics of ``n`` channels, mutated by :func:`channel_update`.

    ``integral`` (n,) the stored integral term; ``rates`` (n, 2) the last filtered
    error rate and minus-measurement rate, ``started`` (n,) 1 once they exist;
    ``used`` (n, 3) the gains of the last step; ``terms`` (n, 3) its P, I, D terms;
    ``quantised`` (n, 2) the tuner's inputs; ``output`` (n,) the last command;
    ``dk`` (3,) scratch for the tuner's outputs.
    """

    integral: NDArray[np.float64]
    rates: NDArray[np.float64]
    started: NDArray[np.int64]
    used: NDArray[np.float64]
    terms: NDArray[np.float64]
    quantised: NDArray[np.float64]
    output: NDArray[np.float64]
    dk: NDArray[np.float64]


def new_memory(bank: ChannelBank) -> ChannelMemory:
    """Fresh memory for ``bank`` (as after a reset)."""
    n = bank.kind.shape[0]
    mem = ChannelMemory(
        np.zeros(n), np.zeros((n, 2)), np.zeros(n, dtype=np.int64), np.zeros((n, 3)),
        np.zeros((n, 3)), np.zeros((n, 2)), np.zeros(n), np.zeros(3),
    )  # fmt: skip
    reset_memory(bank, mem)
    return mem


@njit(cache=True)
def reset_memory(bank, mem):  # type: ignore[no-untyped-def]
    """Forget integrals, rate history and diagnostics; the gains in use return to K0."""
    for c in range(bank.kind.shape[0]):
        mem.integral[c] = 0.0
        mem.rates[c, 0] = 0.0
        mem.rates[c, 1] = 0.0
        mem.started[c] = 0
        for j in range(3):
            mem.used[c, j] = bank.gains[c, j]
            mem.terms[c, j] = 0.0
        mem.quantised[c, 0] = 0.0
        mem.quantised[c, 1] = 0.0
        mem.output[c] = 0.0


@njit(cache=True, inline="always")
def channel_rates(bank, mem, c, raw_de, raw_dm, dt):  # type: ignore[no-untyped-def]
    """Filter channel ``c``'s raw rates (units per s) into ``mem.rates``; return de/dt."""
    # arrays are taken out of the tuples once: each access costs a reference count
    rates, started = mem.rates, mem.started
    tau = bank.tau[c]
    if tau > 0.0 and started[c] == 1:
        de = rates[c, 0] + dt / (tau + dt) * (raw_de - rates[c, 0])
        dm = rates[c, 1] + dt / (tau + dt) * (raw_dm - rates[c, 1])
    else:
        de = raw_de
        dm = raw_dm
    rates[c, 0] = de
    rates[c, 1] = dm
    started[c] = 1
    return de


@njit(cache=True, inline="always")
def clipped_inputs(tuner, e, ec, quantised, c):  # type: ignore[no-untyped-def]
    """``(e, ec)`` clipped to the tuner's universes, also written into ``quantised[c]``."""
    uni = tuner.universes
    eq = min(max(e, uni[0]), uni[1])
    ecq = min(max(ec, uni[2]), uni[3])
    quantised[c, 0] = eq
    quantised[c, 1] = ecq
    return eq, ecq


@njit(cache=True)
def tuner_step(tuner, e, ec, quantised, c, dk):  # type: ignore[no-untyped-def]
    """The tuner at ``(e, ec)`` clipped to its universes (:func:`fuzzy_outputs`).

    The clipped inputs go into ``quantised[c]`` (2), the outputs into ``dk`` (3).
    """
    fuzzy_outputs(tuner, e, ec, quantised, c, dk)


@njit(cache=True, inline="always")
def tuned_gains(bank, tuner, mem, c, e, de):  # type: ignore[no-untyped-def]
    """Write the fuzzy PID's gains ``max(K0 + scale dK, 0)`` of channel ``c`` into ``mem.used``."""
    dk, used, gains, scale = mem.dk, mem.used, bank.gains, bank.scale
    fuzzy_outputs(tuner, bank.ke[c] * e, bank.kec[c] * de, mem.quantised, c, dk)
    for j in range(3):
        used[c, j] = max(gains[c, j] + scale[c, j] * dk[j], 0.0)


@njit(cache=True, inline="always")
def channel_law(bank, mem, c, e, dt):  # type: ignore[no-untyped-def]
    """The PID step of channel ``c`` with the gains in ``mem.used``; return the command."""
    used, rates, limits, integral, terms = mem.used, mem.rates, bank.limits, mem.integral, mem.terms
    kp, ki, kd = used[c, 0], used[c, 1], used[c, 2]
    p = kp * e
    d = kd * (rates[c, 1] if bank.on_measurement[c] == 1 else rates[c, 0])
    increment = ki * e * dt
    i_lo, i_hi = limits[c, 0], limits[c, 1]
    u_lo, u_hi = limits[c, 2], limits[c, 3]
    candidate = min(max(integral[c] + increment, i_lo), i_hi)
    u_free = p + candidate + d
    if (u_free > u_hi and increment > 0.0) or (u_free < u_lo and increment < 0.0):
        candidate = min(max(integral[c], i_lo), i_hi)  # no integration into saturation
    u = min(max(p + candidate + d, u_lo), u_hi)
    integral[c] = candidate
    terms[c, 0] = p
    terms[c, 1] = candidate
    terms[c, 2] = d
    mem.output[c] = u
    return u


NO_TUNER: tuple[()] = ()
"""The tuner a bank without fuzzy channels carries: nothing (see :func:`fuzzy_outputs`)."""


def fuzzy_outputs(tuner: Any, e: float, ec: float, quantised: NDArray[np.float64], c: int,
                  dk: NDArray[np.float64]) -> None:  # fmt: skip
    """The tuner's outputs at ``(e, ec)`` into ``dk`` (3); nothing for ``NO_TUNER``.

    ``(e, ec)`` are clipped to its universes and written into ``quantised[c]``. From
    Python it runs the compiled :func:`tuner_step`; compiled kernels get the body for
    the tuner's type.
    """
    if tuner != NO_TUNER:
        tuner_step(tuner, e, ec, quantised, c, dk)


@overload(fuzzy_outputs, jit_options=KERNEL_OPTIONS)
def _fuzzy_outputs_compiled(tuner, e, ec, quantised, c, dk):  # type: ignore[no-untyped-def]
    # Chosen by the tuner's type where a kernel is compiled. For NO_TUNER there is no
    # fuzzy code in the loop at all: where a kernel is compiled with reference counts (the
    # Python faces), a tuner in it keeps numba from removing the counts of the arrays a
    # PID step reads. A call, not inlined: numba's inlining of an overload here changed
    # the numbers; compiled without counts (KERNEL_OPTIONS), like the loop.
    if isinstance(tuner, types.BaseTuple) and len(tuner) == 0:
        return lambda tuner, e, ec, quantised, c, dk: None
    if getattr(tuner, "instance_class", None) is TableTuner:

        def table(tuner, e, ec, quantised, c, dk):  # type: ignore[no-untyped-def]
            eq, ecq = clipped_inputs(tuner, e, ec, quantised, c)
            g = tuner.table_geo
            table_lookup(tuner.table, g[0], g[1], g[2], g[3], eq, ecq, dk)

        return table

    def exact(tuner, e, ec, quantised, c, dk):  # type: ignore[no-untyped-def]
        eq, ecq = clipped_inputs(tuner, e, ec, quantised, c)
        evaluate_packed_with(tuner.engine, tuner.scratch, eq, ecq, dk)

    return exact


@njit(cache=True)
def channel_update(bank, tuner, mem, c, e, raw_de, raw_dm, dt):  # type: ignore[no-untyped-def]
    """One step of channel ``c``; returns the command and updates ``mem``.

    ``e`` is the error, ``raw_de`` its raw rate and ``raw_dm`` minus the measurement's
    raw rate (units per s), ``dt`` the period (s); the law is in the module docstring.
    """
    de = channel_rates(bank, mem, c, raw_de, raw_dm, dt)
    if bank.kind[c] == KIND_FUZZY:
        tuned_gains(bank, tuner, mem, c, e, de)
    return channel_law(bank, mem, c, e, dt)


def stack_banks(banks: list[ChannelBank]) -> ChannelBank:
    """One bank of the channels of ``banks``, in order."""
    cat = lambda name: np.concatenate([getattr(b, name) for b in banks])  # noqa: E731
    return ChannelBank(*(cat(name) for name in ChannelBank._fields))
