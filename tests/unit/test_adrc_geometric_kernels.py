"""The compiled step kernels of ADRC and the geometric controller, on their own bundles.

The compiled loop calls ``reset(params, memory)`` once, then ``step(params, memory, y,
ref, u)`` every period, and records ``memory.outputs`` and ``memory.gains``
(``docs/controllers/adrc.md`` and ``geometric.md``, "Compiled kernels"). Held here
against the Python class flown in a real closed loop (``simulate`` with the object):
over the measurements and references that run saw, the kernel called directly on a
second controller's bundles gives exactly the commands, outputs and gains ``update``
gave; after a run the reset kernel leaves the memory equal to a freshly built
controller's; and a step allocates nothing (numba's allocation counters).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numba import njit

import slungload
from slungload.control.adrc import ADRCController
from slungload.control.geometric import GeometricController

CASES = {
    "adrc": (ADRCController, "paper", {}),
    "adrc, no swing": (ADRCController, "paper", {"swing_enabled": False}),
    "adrc, input lag": (ADRCController, "paper", {"input_lag": 0.03}),
    "geometric euler": (GeometricController, "paper", {}),
    "geometric euler, no feed-forward": (GeometricController, "paper", {"feedforward": False}),
    "geometric euler, no integral": (
        GeometricController, "paper", {"law_gains": {"ki": [0, 0, 0]}},
    ),
    "geometric euler, integral clamped": (
        GeometricController, "paper", {"law_gains": {"integral_limit": 0.05}},
    ),
    "geometric so3, heading rates": (GeometricController, "rigid-body", {}),
    "geometric so3, zero rates": (GeometricController, "rigid-body", {"desired_rates": "zero"}),
    "geometric so3, no feed-forward": (
        GeometricController, "rigid-body", {"feedforward": False},
    ),
}  # fmt: skip


class _Recorder:
    """Flies a controller through ``update`` and keeps what it saw and answered."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.inner_period = inner.inner_period
        self.rows: list[tuple] = []

    def reset(self) -> None:
        self.inner.reset()
        self.rows = []

    def update(self, t, y, ref):
        u = np.array(self.inner.update(t, y, ref), dtype=float)
        packed = np.array([*ref[0], *ref[1], *ref[2], ref[3], ref[4], ref[5]], dtype=float)
        self.rows.append((np.array(y, dtype=float), packed, u, self.inner.outputs.copy(),
                          self.inner.gains()))  # fmt: skip
        return u


def _scenario(plant: str):
    # the paper's helix from its start, 0.6 s: sixty outer periods, a turning yaw reference
    overrides: dict[str, Any] = {"duration": 0.6}
    if plant == "rigid-body":
        overrides["plant"] = {"attitude": "rigid-body"}
    return slungload.load_scenario("paper", overrides=overrides)


def _flown(name: str):
    cls, plant, options = CASES[name]
    scenario = _scenario(plant)
    rec = _Recorder(cls.from_scenario(scenario, **options))
    result = slungload.simulate(scenario, controller=rec)
    assert result.status.value == "completed"
    ys, refs, us, outs, gains = (np.array(col) for col in zip(*rec.rows, strict=True))
    return cls.from_scenario(scenario, **options), (ys, refs, us, outs, gains)


def _arrays(bundle: Any) -> list[np.ndarray]:
    """Every array of a (nested) memory bundle, in field order."""
    if isinstance(bundle, np.ndarray):
        return [bundle]
    return [a for part in bundle for a in _arrays(part)]


@pytest.mark.parametrize("name", list(CASES))
def test_step_kernel_on_its_bundles_gives_what_update_gave(name):
    ctrl, (ys, refs, us, outs, gains) = _flown(name)
    compiled = ctrl.compiled()
    step, params, memory = compiled.step, compiled.params, compiled.memory
    compiled.reset(params, memory)
    u = np.zeros(4)
    for k in range(len(ys)):
        step(params, memory, ys[k], refs[k], u)
        np.testing.assert_array_equal(u, us[k])
        np.testing.assert_array_equal(memory.outputs, outs[k])
        np.testing.assert_array_equal(memory.gains, gains[k])
    assert memory.outputs.shape == (8,) and memory.gains.shape == (8, 3)


@pytest.mark.parametrize("name", list(CASES))
def test_reset_kernel_gives_fresh_memory(name):
    ctrl, (ys, refs, _, _, _) = _flown(name)
    compiled = ctrl.compiled()
    u = np.zeros(4)
    for k in range(len(ys)):
        compiled.step(compiled.params, compiled.memory, ys[k], refs[k], u)
    cls, plant, options = CASES[name]
    fresh = cls.from_scenario(_scenario(plant), **options).compiled().memory
    compiled.reset(compiled.params, compiled.memory)
    after, expect = _arrays(compiled.memory), _arrays(fresh)
    assert len(after) == len(expect)
    for a, b in zip(after, expect, strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape
        np.testing.assert_array_equal(a, b)


@njit
def _drive(step, params, memory, ys, refs, u):  # type: ignore[no-untyped-def]
    for k in range(ys.shape[0]):
        step(params, memory, ys[k], refs[k], u)


@pytest.mark.parametrize("name", ["adrc", "geometric euler", "geometric so3, heading rates"])
def test_step_allocates_nothing(name):
    nrt = pytest.importorskip("numba.core.runtime._nrt_python")
    ctrl, (ys, refs, _, _, _) = _flown(name)
    compiled = ctrl.compiled()
    u = np.zeros(4)
    args = (compiled.step, compiled.params, compiled.memory)
    _drive(*args, ys[:2], refs[:2], u)  # compile
    was_enabled = nrt.memsys_stats_enabled()
    nrt.memsys_enable_stats()
    try:
        # calling from Python allocates a fixed count (the arguments' wrappers); a step
        # that allocated would add to it with every period
        counts = []
        for n in (1, len(ys)):
            before = nrt.memsys_get_stats_alloc()
            _drive(*args, ys[:n], refs[:n], u)
            counts.append(nrt.memsys_get_stats_alloc() - before)
    finally:
        if not was_enabled:
            nrt.memsys_disable_stats()
    assert counts[0] == counts[1], counts
