"""The optional plant terms in the closed loop: off is the paper's plant, compiled equals Python."""

from __future__ import annotations

import numpy as np
import pytest

from slungload.errors import ConfigError
from slungload.model.plant import EVENT_SLACK, EVENT_SNAP, TAUT, PlantOptions
from slungload.sim.build import build_run
from slungload.sim.loop import (
    COL_TENSION,
    N_SIGNALS,
    FullPlant,
    closed_loop,
    new_full_memory,
    new_loop_memory,
)
from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario
from tests.tolerances import PLANT_OFF_ATOL

SWING = {"alpha": 1.4, "alphad": 4.0}  # rad, rad/s: swings past the horizontal, goes slack
HOVER = {"kind": "hover", "position": [0.0, 0.0, 0.0]}
ALL_ON = {
    "plant": {"attitude": "rigid-body"},
    "rotors": {},
    "air": {"wind": [2.0, -1.0, 0.0]},
    "cable": {"model": "hybrid", "restitution": 0.2},
}


def _scenario(duration: float = 3.0, **overrides):
    return load_scenario("paper", overrides={"duration": duration, **overrides})


def test_options_off_is_the_papers_plant():
    """Explicitly off options fly the paper's plant; the full plant, forced on with every
    option off, gives the paper's plant's record too."""
    base = _scenario()
    explicit = _scenario(plant={"attitude": "paper"}, cable={"model": "taut"})
    assert explicit.plant_options() == PlantOptions()
    a, b = run_record(base), run_record(explicit)
    np.testing.assert_array_equal(a.data, b.data)
    assert a.events.shape == (0, 4)

    setup = build_run(base)
    run, form = setup.packed(), setup.controller.compiled()
    data = np.full((run.n_control + 1, N_SIGNALS), np.nan)
    plant = FullPlant(setup.full_packed(), new_full_memory())
    outputs, gains = form.signals()
    rows, _ = closed_loop(
        run, plant, setup.trajectory.packed(), form.params, form.memory, outputs, gains,
        new_loop_memory(), data, 0, run.n_control + 1,
    )  # fmt: skip
    np.testing.assert_allclose(data[:rows], a.data, rtol=0, atol=PLANT_OFF_ATOL)


def test_compiled_equals_python_loop_with_every_option():
    sc = _scenario(trajectory=HOVER, initial=SWING, **ALL_ON)
    py = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"engine": "python"})})
    a, b = run_record(sc), run_record(py)
    assert a.status.value == b.status.value == "completed"
    # the same kernels in both skeletons: bit for bit (as tests/integration/test_compiled.py)
    np.testing.assert_array_equal(a.data, b.data)
    np.testing.assert_array_equal(a.events, b.events)
    assert a.events.shape[0] >= 2


def test_hybrid_cable_goes_slack_and_is_caught():
    rec = run_record(_scenario(trajectory=HOVER, initial=SWING, cable={"model": "hybrid"}))
    assert rec.status.value == "completed"
    kinds = rec.events[:, 1]
    assert kinds[0] == EVENT_SLACK and np.all(kinds[1:] == EVENT_SNAP)
    t_slack, t_snap = rec.events[0, 0], rec.events[1, 0]
    assert 0.0 < t_slack < t_snap
    # while slack the recorded tension is 0; the intervals cover the flight
    slack = (rec.t > t_slack + 0.01) & (rec.t < t_snap - 0.01)
    assert slack.any() and np.all(rec.data[slack, COL_TENSION] == 0.0)
    (start, end), *_ = rec.slack_intervals
    assert start <= t_slack + 0.01 and end >= t_snap - 0.001
    # caught (plastic default): taut again and pulling after the snap
    assert np.all(rec.data[rec.t > t_snap + 0.1, COL_TENSION] > 0.0)


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"plant": {"attitude": "euler"}}, "plant.attitude"),
        ({"rotors": {"k_f": -1.0}}, "rotors.k_f"),
        ({"rotors": {}, "actuators": {"motor_time_constant": 0.02}}, "motor_time_constant"),
        ({"cable": {"model": "hybrid"}, "simulation": {"on_slack": "stop"}}, "on_slack"),
        ({"cable": {"restitution": 1.5}}, "cable.restitution"),
        ({"air": {"wind": [1.0, 2.0]}}, "air.wind"),
        ({"air": {}, "simulation": {"integrator": "solve_ivp", "engine": "python"}}, "integrator"),
    ],
)
def test_bad_plant_options_are_config_errors(overrides, match):
    with pytest.raises(ConfigError, match=match):
        _scenario(**overrides)


def test_rigid_body_starts_from_the_same_motion():
    """x0's Euler-angle rates become body rates; the recorded first row is x0 again."""
    initial = {"phi": 0.1, "theta": -0.2, "phid": 0.3, "thetad": -0.1, "psid": 0.2}
    rec = run_record(_scenario(duration=0.1, initial=initial, plant={"attitude": "rigid-body"}))
    ref = run_record(_scenario(duration=0.1, initial=initial))
    np.testing.assert_allclose(rec.data[0, :16], ref.data[0, :16], rtol=0, atol=1e-15)
    xs0, mode0 = build_run(
        _scenario(initial=initial, plant={"attitude": "rigid-body"})
    ).plant_state0()
    assert mode0 == TAUT and not np.allclose(xs0[11:14], ref.data[0, 11:14])


def test_shipped_scenarios():
    real = load_scenario("realistic", overrides={"duration": 2.0})
    opts = real.plant_options()
    assert opts.attitude == "rigid-body" and opts.hybrid
    assert opts.rotors is not None and opts.air is not None
    paper = load_scenario("paper")
    assert real.controller == paper.controller and real.trajectory == paper.trajectory
    assert run_record(real).status.value == "completed"
    rec = run_record(load_scenario("slack-catch"))
    assert rec.status.value == "completed"
    assert rec.events[0, 1] == EVENT_SLACK and np.any(rec.events[:, 1] == EVENT_SNAP)
