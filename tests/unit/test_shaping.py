"""Input shapers against Singer and Seering's residual-vibration formula and a simulated mode.

References: scipy's ``lsim`` of a damped oscillator driven by the shaped step (the
residual vibration is measured, not computed from the formula); the exact undamped
EI shaper; the convolution of a reference with the impulse train done by hand; and
in closed loop, the analytic sensitivity curve V(w) of the shaper against the swing
measured on the nonlinear plant.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal
from scipy.optimize import curve_fit

import slungload
from slungload.control.interface import ReferencePoint
from slungload.control.shaping import ShapedController, Shaper, make_shaper
from slungload.errors import ConfigError
from slungload.sim.build import build_run
from tests.tolerances import (
    SHAPER_CLOSED_LOOP_V_ATOL,
    SHAPER_LSIM_ATOL,
    SHAPER_ZV_RESIDUAL_FRACTION,
)

W, Z = 6.0, 0.05  # a test mode: rad/s, damping


def _measured_residual(sh: Shaper, w: float, z: float) -> float:
    """Residual vibration of the mode (w, z) under the shaped unit step, by lsim."""
    osc = signal.lti([w * w], [1.0, 2.0 * z * w, w * w])
    t = np.linspace(0.0, sh.duration + 3.0, 40001)

    def step(amps, times):
        return sum(a * (t >= ti) for a, ti in zip(amps, times, strict=True))

    amplitude = []
    for amps, times in ((sh.amplitudes, sh.times), ((1.0,), (0.0,))):
        _, x, _ = signal.lsim(osc, step(amps, times), t)
        k = -1  # at the end, long after the last impulse
        e = x[k] - 1.0
        de = (x[k] - x[k - 1]) / (t[1] - t[0])
        wd = w * math.sqrt(1 - z * z)
        amplitude.append(math.hypot(e, (de + z * w * e) / wd))
    return amplitude[0] / amplitude[1]


@pytest.mark.parametrize("name", ["zv", "zvd", "ei"])
@pytest.mark.parametrize("error", [-0.2, 0.0, 0.15])
def test_formula_is_the_simulated_residual_of_a_damped_mode(name, error):
    sh = make_shaper(name, W * (1.0 + error), Z)
    assert sum(sh.amplitudes) == pytest.approx(1.0, abs=1e-12)
    measured = _measured_residual(sh, W, Z)
    assert float(sh.ratio_to_unshaped(W, Z)) == pytest.approx(measured, abs=SHAPER_LSIM_ATOL)


def test_design_properties():
    zv, zvd = make_shaper("zv", W, Z), make_shaper("zvd", W, Z)
    assert float(zv.residual(W, Z)) < 1e-12 and float(zvd.residual(W, Z)) < 1e-12
    h = 1e-4  # ZVD: zero slope at the design frequency (central difference)
    slope = (zvd.residual(W * (1 + h), Z) - zvd.residual(W * (1 - h), Z)) / (2 * h)
    assert abs(float(slope)) < 1e-6
    ei = make_shaper("ei", W, 0.0, tolerance=0.05)  # exact undamped EI
    assert float(ei.residual(W, 0.0)) == pytest.approx(0.05, abs=1e-12)
    assert ei.amplitudes == pytest.approx((0.2625, 0.475, 0.2625), abs=1e-15)
    # the damped EI curve fits hold V at the tolerance to their fit accuracy
    assert float(make_shaper("ei", W, Z).residual(W, Z)) == pytest.approx(0.05, abs=2e-3)


class _Echo:
    inner_period = 0.01

    def reset(self):
        pass

    def update(self, t, y, ref):
        self.ref = ref
        return (0.0, 0.0, 0.0, 0.0)


def test_shaped_reference_is_the_convolution():
    sh = Shaper((0.3, 0.5, 0.2), (0.0, 0.125, 0.3))
    ctrl = ShapedController(_Echo(), sh)
    ctrl.reset()

    def pos(t):
        return 0.0 if t < 0.2 else t - 0.2  # a ramp starting at 0.2 s

    for k in range(80):
        t = k * 0.01
        ref = ReferencePoint((pos(t), 2.0, 0.0), (1.0, 0, 0), (0, 0, 0), 0.5, 0, 0)
        ctrl.update(t, np.zeros(16), ref)
        impulses = zip(sh.amplitudes, sh.times, strict=True)
        expect = sum(a * pos(max(t - ti, 0.0)) for a, ti in impulses)
        assert ctrl.inner.ref.position[0] == pytest.approx(expect, abs=1e-12)
        assert ctrl.inner.ref.position[1] == pytest.approx(2.0, abs=1e-12)
        assert ctrl.inner.ref.yaw == 0.5


def test_bad_shaper_input():
    with pytest.raises(ConfigError, match="allowed: zv, zvd, ei"):
        make_shaper("zz", 6.0)
    with pytest.raises(ConfigError, match="frequency"):
        make_shaper("zv", -1.0)
    with pytest.raises(ConfigError, match="damping"):
        make_shaper("zv", 6.0, damping=1.0)


# --- closed loop on the nonlinear plant: the paper's PID cascade, swing loop off ------

STEP = {
    "duration": 10.0,
    "trajectory": {"kind": "step", "start": [0, 0, 3], "end": [0.5, 0, 3], "t_step": 0.5},
    "initial": {"z": 3.0},
    "controller": {"swing_enabled": False},
}
WINDOW = 5.0  # s: residual swing is measured from here (after the ZVD's 1 s delay and the step)


def _damped(t, a, b, w, z, c0, c1):
    wd = w * math.sqrt(max(1 - z * z, 1e-9))
    return np.exp(-z * w * t) * (a * np.cos(wd * t) + b * np.sin(wd * t)) + c0 + c1 * t


def _swing_mode(t, beta, w=None, z=None):
    """Amplitude (rad, at t = WINDOW) and (w, z) of the swing mode in beta after WINDOW."""
    sel = t >= WINDOW
    tt, bb = t[sel] - WINDOW, beta[sel]
    if w is None:
        p, _ = curve_fit(_damped, tt, bb, p0=(bb[0], 0.0, 6.0, 0.03, 0.0, 0.0))
        return math.hypot(p[0], p[1]), p[2], p[3]
    p, _ = curve_fit(lambda t, a, b, c0, c1: _damped(t, a, b, w, z, c0, c1), tt, bb)
    return math.hypot(p[0], p[1]), w, z


@pytest.fixture(scope="module")
def unshaped():
    scenario = slungload.load_scenario("paper", overrides=STEP)
    result = slungload.simulate(scenario, controller=build_run(scenario).controller)
    return scenario, result.t, result["beta"]


def _shaped_amplitude(scenario, name, w_shaper, w, z):
    ctrl = ShapedController(build_run(scenario).controller, make_shaper(name, w_shaper, z))
    result = slungload.simulate(scenario, controller=ctrl)
    return _swing_mode(result.t, result["beta"], w, z)[0]


def test_zv_removes_the_residual_swing_of_a_step(unshaped):
    scenario, t, beta = unshaped
    amp0, w, z = _swing_mode(t, beta)
    # the closed-loop swing mode sits near the hover pendulum frequency
    assert w == pytest.approx(scenario.plant.params().swing_frequency, rel=0.05)
    amp = _shaped_amplitude(scenario, "zv", w, w, z)
    assert amp <= SHAPER_ZV_RESIDUAL_FRACTION * amp0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["zv", "zvd"])
def test_residual_against_frequency_error_follows_the_sensitivity_curve(unshaped, name):
    scenario, t, beta = unshaped
    amp0, w, z = _swing_mode(t, beta)
    for error in (-0.15, 0.1, 0.2):
        ratio = _shaped_amplitude(scenario, name, w * (1 + error), w, z) / amp0
        expect = float(make_shaper(name, w * (1 + error), z).ratio_to_unshaped(w, z))
        assert ratio == pytest.approx(expect, abs=SHAPER_CLOSED_LOOP_V_ATOL), error
