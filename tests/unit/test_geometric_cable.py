"""The geometric controller's cable-loop gains follow the UAV mass and the cable length.

Linearised at hover the cable angle obeys ``M l betadd = -kq (beta - beta_c) - kw betad``
(``docs/controllers/geometric.md``), so its poles are the roots of
``M l s^2 + kw s + kq``; with ``wq = 5 rad/s``, ``zq = 0.8`` they are
``-zq wq +- j wq sqrt(1 - zq^2) = -4 +- 3j`` on every cable. Gains held at the 0.3 m
cable's values swing a 1 m cable up; the rule's hold its height.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import slungload
from slungload.control.geometric import GeometricController, GeometricGains, cable_gains
from slungload.errors import ConfigError
from slungload.model import Params
from slungload.sim.scenario import load_scenario
from slungload.studies import tuning
from slungload.studies.robustness import condition_scenario

POLES = np.array([-4.0 - 3.0j, -4.0 + 3.0j])  # -zq wq -+ j wq sqrt(1 - zq^2), by hand
LONG = {"load mass (kg)": 0.5, "cable (m)": 1.0, "wind x (N)": 2.0, "gust std (N)": 0.0}


@pytest.mark.parametrize(
    ("uav_mass", "cable_length"), [(1.8, 0.3), (1.8, 1.0), (1.0, 0.2), (3.0, 2.0)]
)
def test_the_rule_puts_the_linearised_cable_poles_at_wq_and_zq(uav_mass, cable_length):
    kq, kw = cable_gains(uav_mass, cable_length)
    poles = np.sort_complex(np.roots([uav_mass * cable_length, kw, kq]))
    np.testing.assert_allclose(poles, POLES, rtol=1e-12)


def test_table_1_keeps_its_gains_exactly():
    """On the 0.3 m cable and the 1.8 kg UAV: 1.8 * 0.3 * 25 and 2 * 0.8 * 1.8 * 0.3 * 5."""
    for ctrl in (GeometricController(), GeometricController.from_scenario(load_scenario("paper"))):
        assert (ctrl.law_gains.kq, ctrl.law_gains.kw) == (13.5, 4.32)


def test_the_defaults_follow_the_nominal_cable_and_mass():
    long = GeometricController(params=Params(M=1.8, l=1.0))
    assert long.law_gains.kq == pytest.approx(45.0, rel=1e-15)
    assert long.law_gains.kw == pytest.approx(14.4, rel=1e-15)
    sc = load_scenario("paper", overrides={"plant": {"cable_length": 1.0, "uav_mass": 3.0}})
    ctrl = GeometricController.from_scenario(sc)
    assert ctrl.law_gains.kq == pytest.approx(3.0 * 1.0 * 25.0, rel=1e-15)
    assert ctrl.law_gains.kw == pytest.approx(2.0 * 0.8 * 3.0 * 1.0 * 5.0, rel=1e-15)


def test_gains_given_are_flown_as_given():
    ctrl = GeometricController(params=Params(l=1.0), law_gains={"kq": 20.0})
    assert ctrl.law_gains.kq == 20.0  # and kw still the rule's on the 1 m cable
    assert ctrl.law_gains.kw == pytest.approx(14.4, rel=1e-15)
    gains = GeometricGains(kq=13.5, kw=4.32)
    assert GeometricController(params=Params(l=1.0), law_gains=gains).law_gains == gains
    sc = load_scenario(
        "paper",
        overrides={"plant": {"cable_length": 1.0}, "geometric": {"kq": 13.5, "kw": 4.32}},
    )
    ctrl = GeometricController.from_scenario(sc)
    assert (ctrl.law_gains.kq, ctrl.law_gains.kw) == (13.5, 4.32)


def test_tuning_searches_the_same_cable_loop_on_every_cable():
    """The multipliers of wq and zq: doubled wq and halved zq give -4 -+ j sqrt(84) anywhere."""
    space = tuning.parameter_space("geometric")
    u = np.zeros(len(space.names))
    u[space.names.index("geometric.cable_frequency")] = np.log10(2.0)
    u[space.names.index("geometric.cable_damping")] = np.log10(0.5)
    expected = np.array([-4.0 - 1j * math.sqrt(84.0), -4.0 + 1j * math.sqrt(84.0)])  # wq 10, zq 0.4
    for cable in (0.3, 1.0):
        sc = load_scenario("paper", overrides={"plant": {"cable_length": cable}})
        tuned = space.apply(sc, u)
        assert tuned.geometric.kq is None and tuned.geometric.kw is None  # the file follows a cable
        gains = GeometricController.from_scenario(tuned).law_gains
        poles = np.sort_complex(np.roots([1.8 * cable, gains.kw, gains.kq]))
        np.testing.assert_allclose(poles, expected, rtol=1e-12)


def test_tuning_refuses_cable_gains_it_could_not_move():
    sc = load_scenario("paper", overrides={"geometric": {"kq": 20.0}})
    with pytest.raises(ConfigError, match=r"geometric\.kq set; .* leave kq and kw out"):
        tuning.tuning_start(sc, "geometric", tuning.DEFAULT_SPAN, None)
    with pytest.raises(ConfigError, match="> 0"):
        GeometricGains(cable_damping=0.0)


def _flight(overrides: dict | None = None):
    sc = condition_scenario(load_scenario("paper"), "geometric", LONG, duration=30.0)
    if overrides:
        sc = sc.model_copy(update={"geometric": sc.geometric.model_copy(update=overrides)})
    return slungload.simulate(sc)


@pytest.mark.slow
def test_a_1_m_cable_holds_its_height_with_the_rules_gains():
    """0.5 kg the controller does not know, 1 m cable, 2 N of wind: the integral holds z.

    With the 0.3 m cable's gains (kq = 13.5, kw = 4.32) the same flight swings up.
    """
    result = _flight()
    assert result.status.value == "completed"
    assert result.metrics["position"]["z"]["steady_state_error"] < 0.01  # m
    short = _flight({"kq": 13.5, "kw": 4.32})
    assert short.metrics["position"]["z"]["steady_state_error"] > 0.1  # m
