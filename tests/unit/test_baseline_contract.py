"""The controller contract (control/interface.py), held by every baseline of docs/controllers/.

Each: an ``inner_period``; ``update`` returns 4 finite numbers; ``outputs`` has shape (8,)
and ``gains()`` (8, 3); ``reset`` forgets everything (a second run after ``reset``
repeats the first bit for bit); the command at exact hover with the load hanging still
is the hover thrust ``(M + m) g`` and no moment (an independent equilibrium).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.control.adrc import ADRCController
from slungload.control.geometric import GeometricController
from slungload.control.interface import Controller, ReferencePoint
from slungload.control.lqr import LQIController
from slungload.control.shaping import ShapedController, make_shaper
from slungload.model import Params

pytest.importorskip("osqp")

P = Params()


def _mpc():
    from slungload.control.mpc import MPCController

    return MPCController()


FACTORIES = {
    "lqr": LQIController,
    "adrc": ADRCController,
    "geometric": GeometricController,
    "mpc": _mpc,
    "zvd+lqr": lambda: ShapedController(LQIController(), make_shaper("zvd", P.swing_frequency)),
}
HOVER = ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)


def _run(ctrl, steps=300):
    rng = np.random.default_rng(7)
    y = np.zeros(16)
    y[2] = 3.0
    out = []
    ctrl.reset()
    for k in range(steps):
        y_k = y + rng.normal(0.0, 0.01, 16)
        ref = HOVER._replace(position=(0.1 * math.sin(0.01 * k), 0.0, 3.0))
        out.append(np.asarray(ctrl.update(k * ctrl.inner_period, y_k, ref), dtype=float))
    return np.array(out)


@pytest.mark.parametrize("name", list(FACTORIES))
def test_contract(name):
    ctrl = FACTORIES[name]()
    assert isinstance(ctrl, Controller)
    assert ctrl.inner_period > 0
    first = _run(ctrl)
    assert first.shape == (300, 4) and np.all(np.isfinite(first))
    assert np.shape(ctrl.outputs) == (8,)
    assert np.shape(ctrl.gains()) == (8, 3)
    np.testing.assert_array_equal(_run(ctrl), first)  # reset forgets everything


@pytest.mark.parametrize("name", list(FACTORIES))
def test_hover_equilibrium(name):
    ctrl = FACTORIES[name]()
    ctrl.reset()
    y = np.zeros(16)
    y[2] = 3.0
    for k in range(50):
        u = np.asarray(ctrl.update(k * ctrl.inner_period, y, HOVER), dtype=float)
    np.testing.assert_allclose(u, [P.hover_thrust, 0.0, 0.0, 0.0], atol=1e-9)
