"""What is defined once is imported, not repeated: channels, Table 1, the reference's slots,
the JSON convention and the table cell format, each checked against hand-written values."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slungload import conventions
from slungload.control import registry
from slungload.experiment import json_ready, json_text
from slungload.sim.scenario import schema
from slungload.sim.trajectories import Helix, reference_kernel
from slungload.studies import common, compare, robustness, sensitivity


def test_channel_tuples_are_the_conventions_own():
    assert schema.CHANNELS is conventions.CHANNELS
    assert registry.OUTER_CHANNELS is conventions.OUTER_CHANNELS
    assert sensitivity.OUTER_CHANNELS is conventions.OUTER_CHANNELS
    assert robustness.POSITION_CHANNELS is conventions.POSITION_CHANNELS
    assert conventions.OUTER_CHANNELS == ("x", "y", "z", "alpha", "beta")


def test_plant_defaults_are_table_1():
    # Table 1 of the paper, typed here: M, m, l, L, Ix, Iy, Iz, g
    table1 = (1.8, 0.2, 0.3, 0.2, 0.03, 0.03, 0.04, 9.81)
    p = schema.PlantConfig().params()
    assert (p.M, p.m, p.l, p.L, p.Ix, p.Iy, p.Iz, p.g) == table1


def test_named_reference_slots_hold_the_helix_yaw():
    # eq. (20)'s yaw psi = A cos(w t) with A = 1 rad, w = 1 rad/s, at t = 0.7 s, by hand
    helix = Helix(radius=1.0, omega=0.3, climb_rate=0.4, z0=3.0, yaw_amplitude=1.0, yaw_omega=1.0)
    out = np.empty(conventions.REFERENCE_SIZE)
    t = 0.7
    reference_kernel(helix.packed(), t, out)
    assert out[conventions.REF_YAW] == pytest.approx(math.cos(t), abs=1e-15)
    assert out[conventions.REF_YAW_RATE] == pytest.approx(-math.sin(t), abs=1e-15)
    assert out[conventions.REF_YAW_ACC] == pytest.approx(-math.cos(t), abs=1e-15)
    z = conventions.REF_POS + 2
    assert out[z] == pytest.approx(3.0 + 0.4 * t, abs=1e-15)
    assert out[conventions.REF_VEL + 2] == pytest.approx(0.4, abs=1e-15)


def test_json_convention():
    data = {"a": math.inf, "b": -math.inf, "c": math.nan, "d": np.float64(1.5), "e": (1, 2)}
    assert json_ready(data) == {"a": "inf", "b": "-inf", "c": None, "d": 1.5, "e": [1, 2]}
    text = json_text(data)
    assert text.endswith("\n") and json.loads(text)["a"] == "inf"


@pytest.mark.parametrize(
    ("value", "cell"),
    [
        (10.83, "10.8"),
        (0.012134, "0.0121"),
        (379.4, "379"),
        (1868.2, "1868"),
        (999.7, "1000"),  # a whole number from 100 up, never "1e+03"
        (-2.355e-19, "0"),  # round-off noise
        (math.inf, "never"),
        (-math.inf, "-inf"),
        (math.nan, "-"),
        (None, "-"),
        (27, "27"),
        ("ok", "ok"),
    ],
)
def test_one_cell_format(value, cell):
    assert common.fmt(value) == cell
    assert compare.fmt is common.fmt


def test_every_recorded_signal_has_its_unit():
    """A signal added to the record's declaration without a unit fails here, not silently."""
    from slungload.experiment import signal_units
    from slungload.sim.loop import SIGNAL_NAMES

    units = signal_units(SIGNAL_NAMES)
    assert not [n for n in SIGNAL_NAMES if not units[n]]
    assert units["beta"] == "rad" and units["tension"] == "N" and units["kp_x"] == "(m/s^2)/(m)"
    with pytest.raises(ValueError, match="recorded signal 'out_q' has no unit"):
        signal_units((*SIGNAL_NAMES, "out_q"))


def test_a_reference_point_packed_into_its_named_slots_and_read_back():
    from slungload.control.interface import ReferencePoint
    from slungload.sim.trajectories import reference_point

    point = ReferencePoint((1.0, 2.0, 3.0), (4.0, 5.0, 6.0), (7.0, 8.0, 9.0), 10.0, 11.0, 12.0)
    out = np.full(conventions.REFERENCE_SIZE, np.nan)
    conventions.pack_reference(point, out)
    # the 12 slots in ReferencePoint's order, written out by hand
    np.testing.assert_array_equal(out, np.arange(1.0, 13.0))
    assert reference_point(out) == point


def test_the_flight_figures_take_their_channels_from_the_conventions():
    from slungload.plots import flight

    assert flight.POSITION_CHANNELS is conventions.POSITION_CHANNELS
    assert flight.SWING_CHANNELS is conventions.SWING_CHANNELS
    assert set(flight.POSITION_LABELS) == set(conventions.POSITION_CHANNELS)
    assert set(flight.SWING_LABELS) == set(conventions.SWING_CHANNELS)


def test_saved_runs_are_named_from_the_one_label_table():
    from slungload.plots.style import controller_label
    from slungload.results_folder import UNNAMED_RUN, SavedRun

    def saved(tag, scenario=None):
        return SavedRun(tag, np.zeros(1), np.zeros((1, 0)), (), scenario)

    # what the registry calls each kind, typed here
    assert saved("pid").label == "PID" == controller_label("pid")
    assert saved("fuzzy_pid_no_swing").label == "fuzzy PID, no swing loop"
    assert saved("zvd_pid").label == "ZVD + PID"
    from slungload.sim.scenario import load_scenario

    paper = load_scenario("paper")
    assert saved("", paper.with_controller("pid")).label == "PID"
    assert saved("", paper.with_controller("fuzzy-pid")).label == "fuzzy PID"
    assert saved("").label == UNNAMED_RUN == "run"  # no scenario: no kind to name it by
