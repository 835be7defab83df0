"""The compiled loop and the Python loop give the same records, bit for bit.

Both skeletons (``sim/loop.py``) run the same kernels; the Python one calls the
cascade as an object, as it calls any user controller, so this holds the two paths
together: a difference would be a bug in one skeleton.
"""

import numpy as np
import pytest

from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario
from slungload.sim.simulator import ExitStatus

CASES = {
    "helix-pid": ("pid", {"duration": 6.0}),
    "helix-fuzzy": ("fuzzy-pid", {"duration": 6.0}),
    "no-swing-loop": ("fuzzy-pid", {"duration": 4.0, "controller": {"swing_enabled": False}}),
    "hover-swing": (
        "pid",
        {
            "duration": 4.0,
            "trajectory": {"kind": "hover"},
            "initial": {"alpha_deg": 10.0, "beta_deg": -8.0},
        },
    ),
    "waypoints-wind": (
        "fuzzy-pid",
        {
            "duration": 4.0,
            "trajectory": {
                "kind": "waypoints",
                "points": [[0, 0, 0], [1, 1, 1], [2, 0, 1]],
                "segment_time": 1.5,
            },
            "disturbance": {"wind_force_uav": [1.0, -0.5, 0.0], "wind_force_load": [0.2, 0, 0]},
        },
    ),
    "gusts-noise-lag": (
        "fuzzy-pid",
        {
            "duration": 4.0,
            "seed": 7,
            "disturbance": {"gust_std_uav": 0.5, "gust_std_load": 0.1, "gust_tau": 0.5},
            "sensors": {
                "noise_position": 0.01,
                "noise_attitude_deg": 0.2,
                "noise_rate": 0.01,
                "noise_swing_deg": 0.3,
            },
            "actuators": {"motor_time_constant": 0.02},
        },
    ),
    "figure8": ("pid", {"duration": 3.0, "trajectory": {"kind": "figure8", "omega": 1.0}}),
    "slack-flagged": (
        "pid",
        {
            "duration": 1.0,
            "trajectory": {"kind": "hover"},
            "disturbance": {"wind_force_uav": [0.0, 0.0, -60.0]},
        },
    ),
    "step": ("fuzzy-pid", {"duration": 3.0, "trajectory": {"kind": "step", "t_step": 0.5}}),
    "derivative-options": (
        "fuzzy-pid",
        {
            "duration": 3.0,
            "trajectory": {"kind": "step", "t_step": 0.5},
            "controller": {
                "x": {"derivative_on": "measurement", "derivative_filter_tau": 0.05},
                "phi": {"derivative_filter_tau": 0.005},
            },
        },
    ),
    "rates": (
        "fuzzy-pid",
        {
            "duration": 2.0,
            "simulation": {"dt": 0.0005},
            "controller": {"outer_period": 0.02, "inner_period": 0.002},
        },
    ),
}


def _both(kind, overrides):
    s = load_scenario("paper", controller=kind, overrides=overrides)
    compiled = run_record(s)
    py = s.model_copy(update={"simulation": s.simulation.model_copy(update={"engine": "python"})})
    return compiled, run_record(py)


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_equals_reference(case):
    kind, overrides = CASES[case]
    c, r = _both(kind, overrides)
    assert c.status == r.status == ExitStatus.COMPLETED
    assert c.data.shape == r.data.shape
    np.testing.assert_array_equal(c.t, r.t)
    np.testing.assert_array_equal(c.data, r.data)
    assert c.slack_intervals == r.slack_intervals


def test_compiled_stops_where_the_reference_stops():
    # a loop with far too little damping on attitude and a huge initial swing: diverges
    over = {
        "duration": 5.0,
        "trajectory": {"kind": "hover"},
        "initial": {"beta_deg": 60.0, "betad": 8.0},
        "controller": {"phi": {"kd": 0.0}, "theta": {"kd": 0.0}},
        "simulation": {"beta_max_deg": 70.0},
    }
    c, r = _both("pid", over)
    assert c.status == r.status == ExitStatus.SINGULAR_SWING
    assert c.reason == r.reason
    np.testing.assert_array_equal(c.t, r.t)
    np.testing.assert_array_equal(c.data, r.data)


def test_compiled_slack_stop_matches_reference():
    # a 60 N downward push on the UAV beats the 39 N maximum thrust: the UAV falls
    # faster than the load and, with T = m/(M+m) (M l |n_dot|^2 - F.n) and F.n = 21 N,
    # the cable goes slack at once
    over = {
        "duration": 1.0,
        "trajectory": {"kind": "hover"},
        "simulation": {"on_slack": "stop"},
        "disturbance": {"wind_force_uav": [0.0, 0.0, -60.0]},
    }
    c, r = _both("pid", over)
    assert c.status == r.status == ExitStatus.SLACK_CABLE
    assert c.reason == r.reason
    np.testing.assert_array_equal(c.data, r.data)


def test_table_mode_stays_close_to_exact_mode():
    from tests.tolerances import TABLE_CLOSED_LOOP_ANGLE_ATOL, TABLE_CLOSED_LOOP_POS_ATOL

    over = {"duration": 20.0}
    exact = run_record(load_scenario("paper", controller="fuzzy-pid", overrides=over))
    over["simulation"] = {"fuzzy_inference": "table"}
    table = run_record(load_scenario("paper", controller="fuzzy-pid", overrides=over))
    assert exact.status == table.status == ExitStatus.COMPLETED
    d = np.abs(exact.data - table.data)
    assert d[:, 0:3].max() < TABLE_CLOSED_LOOP_POS_ATOL
    assert d[:, 3:8].max() < TABLE_CLOSED_LOOP_ANGLE_ATOL
    # and the table really was used: the runs are not bit-identical
    assert d[:, 0:3].max() > 0.0


def test_table_mode_needs_the_compiled_engine():
    from slungload.errors import ConfigError

    with pytest.raises(ConfigError, match="needs engine"):
        load_scenario(
            "paper", overrides={"simulation": {"engine": "python", "fuzzy_inference": "table"}}
        )


def test_runaway_swing_rate_stops_the_run_in_both_loops():
    # a load whirling at 200 rad/s is outside any sane flight: rate_max (100 rad/s) stops it
    over = {"duration": 2.0, "trajectory": {"kind": "hover"}, "initial": {"alphad": 200.0}}
    c, r = _both("pid", over)
    assert c.status == r.status == ExitStatus.DIVERGED
    assert c.reason == r.reason
    assert "alphad" in c.reason and "rate_max" in c.reason
