"""Calibration against a table (slungload.studies.calibration): distance, definitions, search.

Fast tests: hand-computed distances, signals with known figures under every metric
definition, the search vector, bounds files and their errors, and the optimiser's
bookkeeping with a picklable fake runner. The recovery of known choices from our own
simulation is in tests/integration/test_calibration.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from slungload import metrics
from slungload.cli import main
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario
from slungload.studies import calibration as cal
from slungload.studies.work import Work
from tests import tolerances as tol

DT = 0.01  # s, the fake runs' sample spacing (the outer loop's period)
TAU = 2.0  # s, time constant of the fake tracking errors


@dataclass
class FakeResult:
    """Just what the calibration reads from a Result."""

    t: np.ndarray
    columns: dict[str, np.ndarray]
    scenario: Any
    ok: bool = True

    @property
    def status(self) -> Any:
        return SimpleNamespace(value="completed" if self.ok else "diverged")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]


def signals(t: np.ndarray, tau: float = TAU, amp: float = math.radians(2.0)) -> dict:
    """Errors e0 exp(-t/tau) (e0 = 1, 0.3, 3 m) on x, y, z; steady sinusoids of ``amp`` (rad)."""
    cols: dict[str, np.ndarray] = {}
    for ax, e0 in zip("xyz", (1.0, 0.3, 3.0), strict=True):
        cols[f"{ax}_ref"] = e0 * np.exp(-t / tau)
        cols[ax] = np.zeros_like(t)
    cols["alpha"] = amp * np.sin(2.0 * np.pi * t / 2.0)  # period 2 s: whole periods in 40 s
    cols["beta"] = amp * np.cos(2.0 * np.pi * t / 2.0)
    return cols


def fake_result(duration: float = 40.0, tau: float = TAU, ok: bool = True) -> FakeResult:
    t = np.round(np.arange(0.0, duration + DT / 2, DT), 10)
    return FakeResult(t, signals(t, tau), SimpleNamespace(duration=duration), ok)


def fake_runner(scenario: Any) -> FakeResult:
    """A picklable 'simulator': the x, y, z errors decay with time constant 5 / kp_x, s."""
    tau = 5.0 / scenario.controller.x.kp
    return fake_result(40.0, tau)


# --- the distance, by hand ---------------------------------------------------------


def test_distance_is_the_rms_of_log_ratios():
    paper = {"x settling time (s)": 5.0, "z settling time (s)": 35.0}
    assert cal.distance({"x settling time (s)": 10.0, "z settling time (s)": 17.5}, paper) == (
        pytest.approx(math.log(2.0), rel=tol.METRIC_ROUNDOFF_RTOL)
    )
    # ln 3 and 0: sqrt((ln 3)^2 / 2)
    d = cal.distance({"x settling time (s)": 15.0, "z settling time (s)": 35.0}, paper)
    assert d == pytest.approx(math.log(3.0) / math.sqrt(2.0), rel=tol.METRIC_ROUNDOFF_RTOL)


def test_log_ratio_clamps_never_and_zero():
    big = math.log(cal.RATIO_CLAMP)
    assert cal.log_ratio(math.inf, 5.0) == big
    assert cal.log_ratio(math.nan, 5.0) == big
    assert cal.log_ratio(0.0, 5.0) == -big
    assert cal.log_ratio(1e6, 5.0) == big
    with pytest.raises(ConfigError, match="paper figures must be > 0"):
        cal.log_ratio(1.0, 0.0)


# --- figures under every definition, against known answers ----------------------------


def test_figure_variants_of_known_signals():
    r = fake_result()
    v = cal.figure_variants(r)
    atol = tol.TIME_METRIC_ATOL_STEPS * DT
    pos = v["position_response"]
    # e0 exp(-t/tau) enters |e| <= b e0 at tau ln(1/b); with e0 = 1 m the 2 cm floor of
    # the band equals the 2 % band, so x settles at tau ln 50, tau ln 20, rises at tau ln 10
    x = "x settling time (s)"
    assert pos["settling 2 %"][x] == pytest.approx(TAU * math.log(50.0), abs=atol)
    assert pos["settling 5 %"][x] == pytest.approx(TAU * math.log(20.0), abs=atol)
    assert pos["rise 0-90 %"][x] == pytest.approx(TAU * math.log(10.0), abs=atol)
    # z starts 3 m off: the relative band is above the floor, same times
    assert pos["settling 5 %"]["z settling time (s)"] == pytest.approx(
        TAU * math.log(20.0), abs=atol
    )
    # y starts 0.3 m off: the 2 cm floor is wider than 2 % and 5 % (6 and 15 mm)
    for name in ("settling 2 %", "settling 5 %"):
        assert pos[name]["y settling time (s)"] == pytest.approx(TAU * math.log(15.0), abs=atol)
    # a steady sinusoid of amplitude 2 deg: peak 2 deg, RMS 2 / sqrt 2 deg
    sw = v["swing_error"]
    peak = sw["peak"]["alpha swing error (deg)"]
    assert peak == pytest.approx(2.0, rel=tol.METRIC_QUADRATURE_RTOL)
    assert sw["rms"]["beta swing error (deg)"] == pytest.approx(
        2.0 / math.sqrt(2.0), rel=tol.METRIC_QUADRATURE_RTOL
    )
    # a swing that never decays is inside its steady envelope from the start
    assert v["swing_response"]["settling 2 %"]["alpha response time (s)"] == 0.0


def test_rise_time_first_entry_does_not_wait_for_the_tail():
    # a damped oscillation enters the 10 % band on its first approach, long before it settles
    t = np.arange(0.0, 40.0, 0.001)
    e = np.exp(-0.1 * t) * np.cos(t)
    rise = metrics.settling_time(t, e, band_rel=0.1, band_abs=0.0, first_entry=True)
    settle = metrics.settling_time(t, e, band_rel=0.1, band_abs=0.0)
    # first |e| = 0.1 before the first zero of cos: the fixed point of t = acos(0.1 e^{0.1 t})
    # (a contraction: |d/dt| ~ 0.012), about 1.455 s
    crossing = math.acos(0.1)
    for _ in range(20):
        crossing = math.acos(0.1 * math.exp(0.1 * crossing))
    assert rise == pytest.approx(crossing, abs=tol.TIME_METRIC_ATOL_STEPS * 0.001)
    assert rise >= crossing
    assert settle > 10.0 * rise
    assert metrics.settling_time(t, np.zeros_like(t), 0.1, 0.0, first_entry=True) == 0.0
    assert metrics.settling_time(t, np.ones_like(t), 0.1, 0.0, first_entry=True) == math.inf


def test_match_picks_the_definition_that_fits_each_group():
    r = fake_result()
    paper = {
        "x settling time (s)": TAU * math.log(20.0),  # settling 5 %
        "z settling time (s)": TAU * math.log(20.0),
        "alpha swing error (deg)": 2.0 / math.sqrt(2.0),  # RMS
        "beta swing error (deg)": 2.0 / math.sqrt(2.0),
    }
    mt = cal.match(r, paper)
    assert mt.definition["position_response"] == "settling 5 %"
    assert mt.definition["swing_error"] == "rms"
    assert mt.distance < 0.01
    # restricted to peaks, the swing figures miss by sqrt 2: two of four log-ratios ln sqrt 2
    only_peak = cal.DefinitionChoices(swing_error=("peak",))
    mt2 = cal.match(r, paper, only_peak)
    assert mt2.definition["swing_error"] == "peak"
    assert mt2.distance == pytest.approx(math.log(math.sqrt(2.0)) / math.sqrt(2.0), abs=0.01)


def test_a_failed_run_is_farther_than_any_completed_one():
    failed = fake_result(duration=40.0, ok=False)
    failed = FakeResult(failed.t[:1001], failed.columns, SimpleNamespace(duration=40.0), False)
    mt = cal.match(failed, {"x settling time (s)": 5.0})
    # flew 10 s of 40: ln(100) * (2 - 1/4)
    assert mt.distance == pytest.approx(math.log(cal.RATIO_CLAMP) * 1.75, rel=1e-12)
    assert mt.distance > math.log(cal.RATIO_CLAMP)  # the largest completed distance
    assert mt.definition == {}


# --- the searched vector ----------------------------------------------------------


def test_space_applies_gains_and_initial_state():
    s = load_scenario("paper", controller="pid")
    space = cal.calibration_space("pid", span=10.0)
    assert space.names[-5:] == tuple(f"initial.{n}" for n in ("x", "y", "z", "alpha", "beta"))
    assert len(space.bounds) == 8 + 5
    u = space.start(s)
    assert list(u) == [0.0] * 13  # multipliers 1 and the paper scenario's rest at the origin
    u[0] = 1.0  # xy.kp x 10
    u[8 + 2] = 2.5  # z0 = 2.5 m
    out = space.apply(s, u)
    assert out.controller.x.kp == pytest.approx(10.0 * s.controller.x.kp)
    assert out.controller.y.kp == pytest.approx(10.0 * s.controller.y.kp)
    assert out.initial.z == 2.5 and out.initial.x == 0.0
    assert space.values(u)["initial.z"] == 2.5
    with pytest.raises(ConfigError, match="expected 13 parameters"):
        space.apply(s, u[:3])
    fuzzy = cal.calibration_space("fuzzy-pid")
    assert len(fuzzy.bounds) == 13 + 5


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"initial": {"speed": (0.0, 1.0)}}, ["initial.speed", "unknown state"]),
        ({"initial": {"x": (1.0, 0.0)}}, ["initial.x", "low <= high"]),
        ({"initial": {"x": (0.0, math.inf)}}, ["initial.x", "finite"]),
        ({"initial": {"alpha": (-2.0, 2.0)}}, ["initial.alpha", "(-90, 90) deg"]),
        ({"gains": ("xy.kq",)}, ["unknown gain parameter 'xy.kq'", "xy.kp"]),
        ({"span": 1.0}, ["span must be a finite number > 1"]),
    ],
)
def test_space_rejects_bad_bounds(kwargs, words):
    with pytest.raises(ConfigError) as exc:
        cal.calibration_space("pid", **kwargs)
    for w in words:
        assert w in str(exc.value)


def test_bounds_file(tmp_path):
    f = tmp_path / "b.toml"
    f.write_text(
        'span = 4\ngains = ["z.kp", "ke"]\n[initial]\nz = [1, 3]\nalpha_deg = [-2, 2]\n'
        '[definitions]\nswing_error = ["rms"]\n'
    )
    b = cal.load_bounds(f)
    assert b.span == 4.0
    assert b.initial == {"z": (1.0, 3.0), "alpha": (math.radians(-2.0), math.radians(2.0))}
    assert b.choices.swing_error == ("rms",)
    assert b.choices.position_response == tuple(cal.POSITION_RESPONSES)
    assert b.space("pid").names == ("z.kp", "initial.z", "initial.alpha")  # ke is fuzzy only
    assert b.space("fuzzy-pid").names == ("z.kp", "ke", "initial.z", "initial.alpha")


BOUNDS_CASES = [
    ("unknown key", "spam = 1\n", ["b.toml", "unknown field 'spam'", "span, gains"]),
    ("span too small", "span = 0.5\n", ["b.toml", "field 'span'", "> 1"]),
    ("span a string", 'span = "4"\n', ["b.toml", "field 'span'"]),
    ("gains not a list", 'gains = "kp"\n', ["b.toml", "field 'gains'", "list"]),
    ("unknown gain", 'gains = ["kq"]\n', ["b.toml", "unknown parameter 'kq'", "xy.kp"]),
    ("unknown state", "[initial]\nspeed = [0, 1]\n", ["b.toml", "initial.speed", "unknown state"]),
    ("reversed bounds", "[initial]\nx = [2, 1]\n", ["b.toml", "initial.x", "low <= high"]),
    ("one bound", "[initial]\nx = [2]\n", ["b.toml", "initial.x", "two numbers"]),
    ("deg on a length", "[initial]\nx_deg = [0, 1]\n", ["b.toml", "initial.x_deg", "angles"]),
    ("swing past 90", "[initial]\nbeta_deg = [0, 95]\n", ["b.toml", "initial.beta", "90"]),
    (
        "unknown definition",
        '[definitions]\nswing_error = ["max"]\n',
        ["b.toml", "definitions.swing_error", "'max'", "'peak', 'rms'"],
    ),
    (
        "unknown group",
        '[definitions]\nrise = ["x"]\n',
        ["b.toml", "definitions.rise", "position_response"],
    ),
    ("no definitions", "[definitions]\nswing_error = []\n", ["b.toml", "at least one"]),
    ("malformed", "span = = 3\n", ["b.toml", "malformed TOML"]),
]


@pytest.mark.parametrize(("case", "text", "words"), BOUNDS_CASES, ids=[c[0] for c in BOUNDS_CASES])
def test_bad_bounds_files(tmp_path, capsys, case, text, words):
    f = tmp_path / "b.toml"
    f.write_text(text)
    with pytest.raises(ConfigError) as exc:
        cal.load_bounds(f)
    for w in words:
        assert w in str(exc.value)
    out = tmp_path / "out"
    assert main(["calibrate", "--bounds", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and all(w in err for w in words)
    assert not out.exists()


def test_missing_bounds_file_and_bad_budget(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["calibrate", "--bounds", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    assert "nope.toml: no such bounds file" in capsys.readouterr().err
    assert main(["calibrate", "--budget", "7", "--out", str(out)]) == 2
    assert "budget must be a whole number >= 10" in capsys.readouterr().err
    assert main(["calibrate", "--budget", "13", "--out", str(out)]) == 2
    assert "budget 13 cannot be split" in capsys.readouterr().err
    assert not out.exists()


def test_bad_paper_table():
    s = load_scenario("paper")
    with pytest.raises(ConfigError, match="unknown"):
        cal.calibrate(
            s, "pid", 10, paper={"x rise (s)": 1.0}, work=Work(runner=fake_runner, workers=1)
        )
    with pytest.raises(ConfigError, match="finite number > 0"):
        cal.calibrate(
            s,
            "pid",
            10,
            paper={"x settling time (s)": 0.0},
            work=Work(runner=fake_runner, workers=1),
        )


# --- the search, with a fake simulator ----------------------------------------------


class Counting:
    """A runner that counts its calls (in this process: workers = 1)."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, scenario: Any) -> FakeResult:
        self.calls += 1
        return fake_runner(scenario)


def test_search_recovers_a_gain_exactly_budgeted():
    # the fake's x, y, z errors decay with tau = 5 / kp_x; target: tau = 1 s, kp_x = 5
    # (x 2 of the paper's 2.5) and the 5 % settling time, read off the signals themselves.
    # The 2 cm floor on y's band (it starts 0.3 m off) makes the ratios of the three
    # figures differ between definitions (x / y: ln 50 / ln 15, ln 20 / ln 15, 1), so a
    # tau cannot make up for a wrong definition
    s = load_scenario("paper")
    target = cal.figure_variants(fake_result(40.0, 1.0))["position_response"]["settling 5 %"]
    space = cal.calibration_space("pid", span=4.0, initial={}, gains=("xy.kp",))
    runner = Counting()
    res = cal.calibrate(
        s, "pid", 100, seed=1, paper=target, space=space, work=Work(workers=1, runner=runner)
    )
    assert runner.calls == 100 + 2  # the budget, then the best and the start read again
    assert res.history.size == 100 and res.evaluated.shape == (100, 1)
    assert res.best.distance == res.history.min()
    assert res.start.distance == res.history[0]
    assert res.best.definition["position_response"] == "settling 5 %"
    # settling times are sample times (0.01 s): the tau that gives them spans ~0.3 %
    assert 10 ** res.x[0] == pytest.approx(2.0, rel=tol.CALIBRATION_FAKE_GAIN_RTOL)
    assert res.scenario.controller.x.kp == pytest.approx(5.0, rel=tol.CALIBRATION_FAKE_GAIN_RTOL)
    assert list(res.best_per_generation) == sorted(res.best_per_generation, reverse=True)


def test_same_seed_same_search_for_any_workers():
    s = load_scenario("paper")
    target = {"x settling time (s)": 3.0, "z settling time (s)": 4.0}
    space = cal.calibration_space("pid", initial={}, gains=("xy.kp",))
    a = cal.calibrate(
        s, "pid", 20, seed=3, paper=target, space=space, work=Work(workers=1, runner=fake_runner)
    )
    b = cal.calibrate(
        s, "pid", 20, seed=3, paper=target, space=space, work=Work(workers=2, runner=fake_runner)
    )
    np.testing.assert_array_equal(a.history, b.history)
    np.testing.assert_array_equal(a.evaluated, b.evaluated)


# --- plausibility: a bound on the swing, the swing read as peaks ---------------------


def swinging_runner(scenario: Any) -> FakeResult:
    """The fake of :func:`fake_runner` whose swing amplitude grows with kp_x: 2 deg x kp_x / 5."""
    kp = scenario.controller.x.kp
    t = np.round(np.arange(0.0, 40.0 + DT / 2, DT), 10)
    return FakeResult(
        t, signals(t, 5.0 / kp, math.radians(2.0) * kp / 5.0), SimpleNamespace(duration=40.0)
    )


def test_the_swing_bound_penalises_a_run_past_it():
    r = fake_result()  # alpha = 2 deg sin, beta = 2 deg cos
    peak = max(np.max(np.abs(r["alpha"])), np.max(np.abs(r["beta"])))  # by hand
    assert math.degrees(peak) == pytest.approx(2.0, rel=1e-12)
    paper = {"x settling time (s)": 5.0, "alpha swing error (deg)": 1.0}
    free = cal.match(r, paper)
    assert free.feasible and free.swing_peak == peak
    # a bound above the peak changes nothing
    loose = cal.match(r, paper, swing_peak_max=math.radians(2.5))
    assert loose.feasible and loose.distance == free.distance
    # a bound of half the peak: ln(100) * (2 - 1/2), above any completed run's ln(100)
    tight = cal.match(r, paper, swing_peak_max=peak / 2.0)
    assert not tight.feasible
    assert tight.distance == pytest.approx(1.5 * math.log(cal.RATIO_CLAMP), rel=1e-12)
    assert tight.distance > math.log(cal.RATIO_CLAMP)
    assert tight.figures == free.figures  # still read, for the report


def test_the_peak_reading_is_metrics_peak():
    r = fake_result()
    paper = {"alpha swing error (deg)": 1.0, "beta swing error (deg)": 1.0}
    for reading, fn in (("peak", metrics.peak_abs), ("rms", metrics.rms)):
        choices = cal.CalibrationBounds().but(swing_reading=reading).choices
        mt = cal.match(r, paper, choices)
        assert mt.definition["swing_error"] == reading
        for a in ("alpha", "beta"):
            assert mt.figures[f"{a} swing error (deg)"] == math.degrees(fn(r.t, r[a]))
    both = cal.CalibrationBounds().but(swing_reading="either").choices
    assert both.swing_error == cal.SWING_ERRORS


def test_a_bounded_search_keeps_to_feasible_swings():
    # target: the fake's figures at kp_x = 5 (tau = 1 s, swing 2 deg); a 1.5 deg bound
    # allows kp_x <= 3.75 only, so the best found is feasible and at most 1.5 deg
    s = load_scenario("paper")
    target = cal.figure_variants(fake_result(40.0, 1.0))["position_response"]["settling 5 %"]
    space = cal.calibration_space("pid", span=4.0, initial={}, gains=("xy.kp",))
    bound = math.radians(1.5)
    free = cal.calibrate(s, "pid", 40, seed=2, paper=target, space=space,
                         work=Work(workers=1, runner=swinging_runner))  # fmt: skip
    res = cal.calibrate(s, "pid", 40, seed=2, paper=target, space=space, swing_peak_max=bound,
                        work=Work(workers=1, runner=swinging_runner))  # fmt: skip
    assert free.best.swing_peak > bound  # unbounded, the search swings past it
    assert res.best.feasible and res.best.swing_peak <= bound
    kp = 2.5 * 10.0 ** res.evaluated[:, 0]  # the scenario's kp_x is 2.5
    swung = math.radians(2.0) * kp / 5.0 > bound * (1 + 1e-9)
    assert swung.any() and (res.history[swung] > math.log(cal.RATIO_CLAMP)).all()
    assert (res.history[~swung] <= math.log(cal.RATIO_CLAMP)).all()
    data = res.to_dict()
    assert data["swing_peak_max_deg"] == pytest.approx(1.5, rel=1e-12)
    assert data["best_feasible"] is True


def test_bad_swing_options(tmp_path, capsys):
    for bad in (-0.1, 0.0, math.nan, math.inf):
        with pytest.raises(ConfigError, match="swing_peak_max must be a finite angle > 0"):
            cal.CalibrationBounds(swing_peak_max=bad)
    with pytest.raises(ConfigError, match="unknown swing reading 'max'; allowed: rms, peak"):
        cal.CalibrationBounds().but(swing_reading="max")
    with pytest.raises(ConfigError, match="swing_peak_max must be a finite angle > 0"):
        cal.calibrate(load_scenario("paper"), "pid", 10, swing_peak_max=-1.0,
                      work=Work(runner=fake_runner, workers=1))  # fmt: skip
    out = tmp_path / "out"
    for argv, words in (
        (["--swing-peak-max", "-15"], ["--swing-peak-max", "must be finite and > 0"]),
        (["--swing-peak-max", "x"], ["--swing-peak-max", "must be a number"]),
        (["--swing-reading", "max"], ["--swing-reading", "invalid choice: 'max'"]),
    ):
        assert main(["calibrate", *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and all(w in err for w in words)
    assert not out.exists()
