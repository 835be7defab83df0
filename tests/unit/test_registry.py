"""The registry of controller kinds is the one list everything reads, and it holds."""

from __future__ import annotations

from pathlib import Path

import pytest

from slungload.control import registry
from slungload.control.registry import KINDS, is_class_path, label
from slungload.errors import ConfigError
from slungload.sim.build import controller_class
from slungload.sim.scenario import CONTROLLER_KINDS, Scenario, load_scenario
from slungload.studies.arena import ARENA_CONTROLLERS, arena_name, arena_names, arena_scenario
from slungload.studies.tuning import SPACES, parameter_space

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", list(KINDS))
def test_each_kind_is_whole(name):
    kind = KINDS[name]
    cls = controller_class(kind.class_path, trusted=True)
    assert callable(getattr(cls, "from_scenario", None)) or kind.cascade
    if kind.table is not None:
        assert kind.table in Scenario.model_fields
    assert (ROOT / kind.page).is_file()
    assert kind.tuning, "every kind has a tuning space"
    for p in kind.tuning:
        for where, field, _ in p.targets():
            holder = Scenario.model_fields if p.table else None
            assert holder is None or where in holder, (name, p.name)
            assert field


def test_every_consumer_reads_the_registry():
    assert CONTROLLER_KINDS == tuple(KINDS) == ARENA_CONTROLLERS
    assert set(SPACES) == set(KINDS)
    assert len({k.label for k in KINDS.values()}) == len(KINDS)


def test_labels_are_the_display_names():
    assert label("lqr") == "LQI" and label("fuzzy-pid") == "fuzzy PID"
    assert label("zvd+pid") == "ZVD + PID"
    assert label("my_pkg.mod:MyController") == "MyController"


def test_a_users_class_is_a_kind_of_the_arena():
    assert is_class_path("my_pkg.mod:MyController") and not is_class_path("lqr")
    assert not is_class_path("subprocess:Popen; rm") and not is_class_path("a:")
    names = arena_names("pid,tests.integration.test_any_controller:HoverThrust")
    assert names[1] == "tests.integration.test_any_controller:HoverThrust"
    sc = arena_scenario(load_scenario("paper"), names[1])
    assert sc.controller.kind == registry.PYTHON_KIND
    assert sc.controller.class_path == names[1]
    assert arena_name(sc) == names[1]


def test_unknown_names_say_what_is_allowed():
    with pytest.raises(ConfigError, match="allowed: pid, fuzzy-pid, lqr"):
        arena_names("pid,lqx")
    with pytest.raises(ConfigError, match="tuning_options"):
        parameter_space("tests.integration.test_any_controller:HoverThrust")
