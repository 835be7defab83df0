"""Linear ADRC against its analytic error dynamics and closed loop, on the nonlinear plant.

References: the ESO's disturbance-estimate error after a step ``d`` in ``f`` is
``d exp(-wo t) (1 + wo t + (wo t)^2 / 2)`` (the (3, 3) entry of the observer's
resolvent with all poles at ``-wo``), and with a perfect estimate a channel's step
response is ``1 - (1 + wc t) exp(-wc t)`` (both poles at ``-wc``). The vertical axis
of the plant at hover with the load hanging still is exactly ``zdd = U1 / Mt - g +
Fz / Mt``: a double integrator whose only unknown is a vertical force.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import slungload
from slungload.control.adrc import ADRC, ADRCConfig, ADRCController, eso_error_2pct_time
from slungload.errors import ConfigError
from tests.tolerances import (
    ADRC_ESO_CURVE_ATOL,
    ADRC_ESO_LAG_STEPS,
    ADRC_STEP_ATOL,
    ADRC_STEP_ORDER_RATIO,
)

HOVER = {
    "duration": 3.0,
    "trajectory": {"kind": "hover", "position": [0.0, 0.0, 3.0]},
    "initial": {"z": 3.0},
}


class _Recorder:
    """Flies an ADRC controller and keeps the z channel's estimate of f each outer period."""

    def __init__(self, inner):
        self.inner = inner
        self.inner_period = inner.inner_period
        self.f_hat = []

    def reset(self):
        self.inner.reset()
        self.f_hat = []

    def update(self, t, y, ref):
        u = self.inner.update(t, y, ref)
        if round(t / self.inner_period) % self.inner.outer_every == 0:
            self.f_hat.append((t, self.inner.channels["z"].z[2]))
        return u


def test_eso_recovers_a_constant_force_in_the_analytic_time():
    force = -3.0  # N, downwards on the UAV from t = 0
    scenario = slungload.load_scenario(
        "paper", overrides={**HOVER, "disturbance": {"wind_force_uav": [0.0, 0.0, force]}}
    )
    # the ESO at 1 kHz (wo h = 0.01), so that forward Euler is close to the continuous law
    ctrl = ADRCController.from_scenario(scenario, outer_period=0.001)
    rec = _Recorder(ctrl)
    result = slungload.simulate(scenario, controller=rec)
    assert result.status.value == "completed"
    p = scenario.plant.params()
    d = force / (p.M + p.m)  # the unknown acceleration, m/s^2
    t, f_hat = np.array(rec.f_hat).T
    wo = ctrl.channels["z"].config.wo
    # the estimate is read after the observer's update at t, which has seen y(t)
    rel_error = (d - f_hat) / d
    analytic = np.exp(-wo * t) * (1 + wo * t + (wo * t) ** 2 / 2)
    np.testing.assert_allclose(rel_error, analytic, atol=ADRC_ESO_CURVE_ATOL)
    t2 = eso_error_2pct_time(wo)
    assert wo * t2 == pytest.approx(7.5166, abs=1e-4)
    h = ctrl.outer_period
    late = t2 + ADRC_ESO_LAG_STEPS * h
    assert np.all(np.abs(rel_error[t >= late]) <= 0.02)
    assert np.abs(rel_error[t <= t2 - ADRC_ESO_LAG_STEPS * h]).max() > 0.02  # and not sooner


def _height_step_error(outer_period: float) -> float:
    """Largest distance (m) of the height after a 0.5 m step from the analytic closed loop."""
    step = 0.5
    trajectory = {"kind": "step", "start": [0, 0, 3], "end": [0, 0, 3 + step], "t_step": 0.5}
    scenario = slungload.load_scenario(
        "paper", overrides={**HOVER, "duration": 6.0, "trajectory": trajectory}
    )
    ctrl = ADRCController.from_scenario(scenario, outer_period=outer_period)
    result = slungload.simulate(scenario, controller=ctrl)
    wc = ctrl.channels["z"].config.wc
    t = result.t
    after = t >= 0.5
    tau = t[after] - 0.5
    expect = 3.0 + step * (1 - (1 + wc * tau) * np.exp(-wc * tau))
    np.testing.assert_allclose(result["z"][~after], 3.0, atol=1e-9)
    return float(np.abs(result["z"][after] - expect).max())


def test_height_step_follows_the_analytic_closed_loop():
    assert _height_step_error(0.01) <= ADRC_STEP_ATOL


@pytest.mark.slow
def test_height_step_error_is_the_discretisation_first_order():
    ratio = _height_step_error(0.01) / _height_step_error(0.005)
    assert ADRC_STEP_ORDER_RATIO[0] <= ratio <= ADRC_STEP_ORDER_RATIO[1]


def test_channel_on_a_double_integrator_rejects_a_constant_force():
    """The channel alone: yd d = u + d with exact ZOH; the error decays at -wc and -wo."""
    ch = ADRC(ADRCConfig(wc=2.0, wo=12.0))
    h, d = 1e-3, 0.7
    y = yd = 0.0
    u = 0.0
    for _ in range(15000):  # 15 s: the slowest error term (1 + wc t) exp(-wc t) ~ 3e-12
        u = ch.update(1.0, y, h, 0.0)
        y, yd = y + h * yd + 0.5 * h * h * (u + d), yd + h * (u + d)
    assert y == pytest.approx(1.0, abs=1e-6)
    assert u == pytest.approx(-d, abs=1e-6)


def test_bad_adrc_options():
    with pytest.raises(ConfigError, match="wo"):
        ADRCConfig(wc=1.0, wo=-1.0)
    with pytest.raises(ConfigError, match="allowed"):
        ADRCController(bandwidths={"positon": (1.0, 5.0)})
    assert math.isfinite(eso_error_2pct_time(10.0))
