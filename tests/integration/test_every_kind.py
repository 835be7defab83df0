"""Every kind flies in the one compiled loop as its Python object flies; the env flies it too."""

from __future__ import annotations

import numpy as np
import pytest

import slungload
from slungload.control.registry import KINDS
from slungload.envs import SlungLoadEnv
from slungload.errors import ConfigError
from slungload.sim import run as sim_run
from slungload.sim.run import RunInterrupted, compiled_form, run_record
from slungload.sim.scenario import load_scenario
from slungload.sim.simulator import ExitStatus
from slungload.studies.arena import arena_scenario

COMPILED = [k for k, v in KINDS.items() if v.compiled]


def _python_engine(sc):
    return sc.model_copy(
        update={"simulation": sc.simulation.model_copy(update={"engine": "python"})}
    )


def _paper(name, duration=1.0, **overrides):
    return arena_scenario(
        load_scenario("paper", overrides={"duration": duration, **overrides}), name
    )


@pytest.mark.parametrize("name", [*COMPILED, "zvd+lqr"])
def test_compiled_loop_equals_the_objects_update(name):
    """The compiled loop calls the kind's kernel; the Python loop calls its ``update``, which
    calls the same kernel on the same bundles: bit for bit, and the record is the kind's."""
    sc = _paper(name, initial={"alpha_deg": 8.0, "beta_deg": -5.0})
    ctrl = slungload.sim.build.scenario_controller(sc)
    assert compiled_form(ctrl) is not None, f"{name} declares a compiled step"
    a, b = run_record(sc), run_record(_python_engine(sc))
    assert a.status is b.status is ExitStatus.COMPLETED
    np.testing.assert_array_equal(a.data, b.data)


def test_the_so3_law_on_the_full_plant_is_compiled_as_it_flies_in_python():
    """The geometric controller's SO(3) law, on the rigid-body plant of ``realistic``."""
    sc = arena_scenario(load_scenario("realistic", overrides={"duration": 1.0}), "geometric")
    assert slungload.sim.build.scenario_controller(sc).law == "so3"
    a, b = run_record(sc), run_record(_python_engine(sc))
    assert a.status is b.status
    np.testing.assert_array_equal(a.data, b.data)


@pytest.mark.parametrize(
    ("name", "table"),
    [
        ("adrc", {}),  # its ESOs model the rotors' lag
        ("geometric", {"integral_limit": 0.2}),  # the integral's clamp binds
    ],
)
def test_the_full_plant_is_compiled_as_it_flies_in_python(name, table):
    """ADRC's lag model and the geometric law's clamped integral, on ``realistic``."""
    overrides = {
        "duration": 1.0,
        "plant": {"load_mass": 0.5},
        "controller": {"nominal": {"load_mass": 0.2}},  # a load it does not know
        name: table,
    }
    sc = arena_scenario(load_scenario("realistic", overrides=overrides), name)
    assert sc.controller.nominal.load_mass == 0.2
    a, b = run_record(sc), run_record(_python_engine(sc))
    assert a.status is b.status is ExitStatus.COMPLETED
    np.testing.assert_array_equal(a.data, b.data)


def test_kinds_without_a_compiled_step_say_so():
    assert [k for k, v in KINDS.items() if not v.compiled] == ["mpc"]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("scenario", "name"),
    [
        ("paper", "fuzzy-pid"),
        ("paper", "lqr"),
        ("paper", "adrc"),
        ("paper", "geometric"),
        ("paper", "zvd+pid"),
        ("realistic", "pid"),
    ],
)
def test_a_zero_residual_in_the_env_is_simulate(scenario, name):
    """Residual mode flies the scenario's own kind (any compiled one, on the full plant too):
    with a zero action it is the simulator's run, state for state."""
    sc = arena_scenario(load_scenario(scenario, overrides={"duration": 3.0}), name)
    env = SlungLoadEnv(sc, action_mode="residual", keep_record=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(4))
        done = terminated or truncated
    assert info["status"] == "completed"
    _, data, _ = env.record()
    ref = run_record(sc)
    n = ref.data.shape[0] - 1  # the env's last row holds the command of the period before
    np.testing.assert_array_equal(data[:n, :16], ref.data[:n, :16])


def test_the_env_refuses_a_kind_it_cannot_step():
    pytest.importorskip("osqp")
    with pytest.raises(ConfigError, match=r"'mpc' \(MPCController\) has no compiled step"):
        SlungLoadEnv(_paper("mpc"), action_mode="residual")


def test_ctrl_c_between_chunks_keeps_the_record_so_far(monkeypatch):
    """An interrupt seen between two chunks of the loop ends the run with the periods flown."""
    real, calls = sim_run.closed_loop, []

    def interrupted_on_the_third(*args):
        calls.append(args[-2])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(sim_run, "closed_loop", interrupted_on_the_third)
    sc = _paper("pid", duration=5.0)
    with pytest.raises(RunInterrupted) as info:
        run_record(sc)
    rec = info.value.record
    assert rec.status is ExitStatus.INTERRUPTED
    assert calls == [0, sim_run.CHUNK_PERIODS, 2 * sim_run.CHUNK_PERIODS]
    whole = run_record(sc)
    n = 2 * sim_run.CHUNK_PERIODS
    assert rec.data.shape[0] == n
    np.testing.assert_array_equal(rec.data, whole.data[:n])
