"""Any controller object flies through ``slungload.simulate`` like a built-in.

Independent expectations: the hover equilibrium of the plant ((M + m) g of thrust
holds a resting system exactly still), the compiled loop's record of the same
built-in controller, and the error contract of docs/errors.md.
"""

import math

import numpy as np
import pytest

import slungload
from slungload.control.trust import ENV_VAR
from slungload.errors import ConfigError
from slungload.sim.build import build_controller
from slungload.sim.scenario import scenario_from_dict
from slungload.sim.simulator import ExitStatus

SHORT = {
    "duration": 2.0,
    "trajectory": {"kind": "hover", "position": [0.0, 0.0, 3.0]},
    "initial": {"z": 3.0},
}


def short_scenario(**extra):
    over = {**SHORT, **extra}
    return slungload.load_scenario("paper", overrides=over)


class HoverThrust:
    """Holds the hover thrust of the nominal plant, nothing else."""

    def __init__(self, thrust=2.0 * 9.81, inner_period=0.01):
        self.thrust = thrust
        self.inner_period = inner_period
        self.resets = 0

    def reset(self):
        self.resets += 1

    def update(self, t, measurement, reference):
        return (self.thrust, 0.0, 0.0, 0.0)


class FromScenario(HoverThrust):
    """Reads the hover thrust from the scenario's plant."""

    @classmethod
    def from_scenario(cls, scenario, inner_period=0.01):
        p = scenario.plant.params()
        return cls((p.M + p.m) * p.g, inner_period)


class Raises(HoverThrust):
    def update(self, t, measurement, reference):
        if t >= 0.5:
            raise RuntimeError("boom")
        return super().update(t, measurement, reference)


class WrongShape(HoverThrust):
    def update(self, t, measurement, reference):
        return (self.thrust, 0.0, 0.0)


class NotFinite(HoverThrust):
    def update(self, t, measurement, reference):
        return (self.thrust, math.nan, 0.0, 0.0)


def test_hover_thrust_holds_the_equilibrium_exactly():
    sc = short_scenario()
    ctrl = HoverThrust()
    r = slungload.simulate(sc, controller=ctrl)
    assert r.ok and ctrl.resets == 1
    # at rest with (M + m) g of thrust every derivative is exactly zero
    np.testing.assert_array_equal(r.data[:, :16], np.tile(sc.initial.vector(), (r.t.size, 1)))
    assert r.t[-1] == pytest.approx(2.0) and np.diff(r.t)[0] == pytest.approx(0.01)
    # a user controller has no channel diagnostics: those columns are NaN, metrics still there
    assert np.all(np.isnan(r["kp_x"])) and np.all(np.isnan(r["out_z"]))
    assert r.metrics["position"]["z"]["rmse"] == 0.0
    assert "HoverThrust" in r.metadata["controller"]


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_builtin_cascade_as_an_object_equals_the_compiled_loop(kind):
    sc = short_scenario(initial={"z": 3.0, "alpha_deg": 8.0, "beta_deg": -5.0})
    sc = sc.with_controller(kind)
    compiled = slungload.simulate(sc)
    py = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"engine": "python"})})
    python = slungload.simulate(py, controller=build_controller(sc))
    assert compiled.ok and python.ok
    np.testing.assert_array_equal(python.t, compiled.t)
    np.testing.assert_array_equal(python.data, compiled.data)


@pytest.fixture
def allowed(monkeypatch):
    """Scenario files of these tests name classes of the tests: allow importing them."""
    monkeypatch.setenv(ENV_VAR, "*")


def test_python_kind_in_a_scenario_builds_the_class_with_its_options(tmp_path, allowed):
    d = short_scenario().to_dict()
    d["controller"] = {
        "kind": "python",
        "class": "tests.integration.test_any_controller:FromScenario",
        "options": {"inner_period": 0.005},
    }
    sc = scenario_from_dict(d)
    r = slungload.simulate(sc)
    assert r.ok and np.diff(r.t)[0] == pytest.approx(0.005)
    np.testing.assert_array_equal(r.data[:, :16], np.tile(sc.initial.vector(), (r.t.size, 1)))
    # the saved scenario names the class: it reproduces the run bit for bit
    r.save(tmp_path / "run")
    again = slungload.simulate(tmp_path / "run" / "scenario.toml")
    np.testing.assert_array_equal(again.data, r.data)


@pytest.mark.parametrize(
    ("controller", "needle"),
    [
        ({"kind": "python", "class": "no_such_module_xyz:C"}, "cannot import module"),
        ({"kind": "python", "class": "math:nope"}, "has no 'nope'"),
        ({"kind": "python", "class": "math:pi"}, "is not a class"),
        ({"kind": "python", "class": "no_colon"}, 'needs class = "package.module:Name"'),
        (
            {
                "kind": "python",
                "class": "tests.integration.test_any_controller:HoverThrust",
                "options": {"inner_period": 0.0015},
            },
            "whole multiple of simulation.dt",
        ),
        (
            {
                "kind": "python",
                "class": "tests.integration.test_any_controller:HoverThrust",
                "options": {"no_such_option": 1},
            },
            "controller.options",
        ),
        ({"kind": "pid", "class": "math:pi"}, 'class and options are for kind = "python"'),
    ],
)
def test_bad_python_controllers_get_clear_errors(controller, needle, allowed):
    d = short_scenario().to_dict()
    d["controller"] = controller
    with pytest.raises(ConfigError, match=None) as info:
        slungload.simulate(scenario_from_dict(d))
    assert needle in str(info.value)


@pytest.mark.parametrize(
    ("ctrl", "needle"),
    [
        (Raises(), "Raises.update raised RuntimeError: boom at t = 0.500 s"),
        (WrongShape(), "returned 3 value(s) at t = 0.000 s; it must return 4"),
        (NotFinite(), "non-finite command at t = 0.000 s: U2 = nan"),
    ],
)
def test_a_failing_update_ends_the_run_with_its_reason(ctrl, needle):
    r = slungload.simulate(short_scenario(), controller=ctrl)
    assert r.status is ExitStatus.CONTROLLER_ERROR
    assert needle in r.reason
