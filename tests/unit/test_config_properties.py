"""Properties of scenario validation (hypothesis).

- Any valid scenario survives ``scenario_to_toml`` -> file -> ``load_scenario``
  exactly (every float bit for bit), and so does its second round trip.
- Any single field turned into a value outside its domain (NaN, inf, zero or a
  negative where positive is required, a string, a boolean, a list, a table)
  raises :class:`~slungload.errors.ConfigError` naming that field; never another
  exception.
- Any value at all in any field gives a scenario or a ConfigError.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from slungload.errors import ConfigError
from slungload.sim.scenario import Scenario, load_scenario, scenario_from_dict, scenario_to_toml
from slungload.sim.scenario.schema import MIN_GRAVITY

PLANT_KEYS = (
    "uav_mass", "load_mass", "cable_length", "arm_length", "inertia_x", "inertia_y", "inertia_z",
)  # fmt: skip
PROPS = settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

finite = st.floats(allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-6, max_value=1e6, allow_nan=False)
nonneg = st.one_of(st.just(0.0), positive)
gravity = st.floats(min_value=MIN_GRAVITY, max_value=1e6, allow_nan=False)
small_angle = st.floats(min_value=-1.2, max_value=1.2, allow_nan=False)  # |.| < 85 deg
text = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=20)
vec3 = st.tuples(finite, finite, finite).map(list)
limit = st.one_of(positive, st.just(math.inf))


@st.composite
def trajectories(draw) -> dict:
    kind = draw(st.sampled_from(["helix", "hover", "step", "figure8", "waypoints"]))
    if kind == "helix":
        return {"kind": kind, "radius": draw(positive), "omega": draw(finite),
                "climb_rate": draw(finite), "z0": draw(finite),
                "yaw_amplitude": draw(finite), "yaw_omega": draw(finite)}  # fmt: skip
    if kind == "hover":
        return {"kind": kind, "position": draw(vec3), "yaw": draw(finite)}
    if kind == "step":
        return {"kind": kind, "start": draw(vec3), "end": draw(vec3),
                "t_step": draw(nonneg), "yaw": draw(finite)}  # fmt: skip
    if kind == "figure8":
        return {"kind": kind, "amplitude": draw(positive), "omega": draw(finite),
                "height": draw(finite), "center": [draw(finite), draw(finite)],
                "yaw": draw(finite)}  # fmt: skip
    return {"kind": kind, "points": draw(st.lists(vec3, min_size=1, max_size=4)),
            "segment_time": draw(positive), "yaw": draw(finite)}  # fmt: skip


@st.composite
def channels(draw) -> dict:
    out = {}
    domains = {"kp": nonneg, "ki": nonneg, "kd": nonneg, "output_limit": limit,
               "integral_limit": limit, "ke": positive, "kec": positive,
               "scale_kp": nonneg, "scale_ki": nonneg, "scale_kd": nonneg}  # fmt: skip
    for key, strat in domains.items():
        if draw(st.booleans()):
            out[key] = draw(strat)
    if draw(st.booleans()):
        out["kind"] = draw(st.sampled_from(["pid", "fuzzy-pid"]))
    return out


@st.composite
def scenarios(draw) -> dict:
    """A valid scenario as plain data: consistent rates and durations, angles in range."""
    dt = draw(st.sampled_from([1e-3, 5e-4, 2e-3, 2.5e-4]))
    inner = dt * draw(st.integers(1, 5))
    outer = inner * draw(st.integers(1, 10))
    duration = inner * draw(st.integers(round(outer / inner), 20_000))
    data: dict = {
        "name": draw(text),
        "description": draw(text),
        "duration": duration,
        "seed": draw(st.integers(0, 2**63 - 1)),
        "plant": {k: draw(positive) for k in PLANT_KEYS} | {"gravity": draw(gravity)},
        "initial": {k: draw(small_angle) for k in ("phi", "theta", "alpha", "beta")}
        | {k: draw(finite) for k in ("x", "y", "z", "psi", "xd", "betad")},
        "trajectory": draw(trajectories()),
        "simulation": {
            "dt": dt,
            "engine": draw(st.sampled_from(["compiled", "python"])),
            "fuzzy_inference": draw(st.sampled_from(["exact", "table"])),
            "position_error_max": draw(positive),
            "on_slack": draw(st.sampled_from(["flag", "stop"])),
        },
        "limits": {
            "thrust_max_ratio": draw(st.floats(1.0001, 100.0)),
            "tilt_max": draw(st.floats(0.01, 1.5)),
            "moment_max": draw(positive),
        },
        "controller": {
            "kind": draw(st.sampled_from(["pid", "fuzzy-pid"])),
            "swing_enabled": draw(st.booleans()),
            "inner_period": inner,
            "outer_period": outer,
            "nominal": {
                k: draw(positive)
                for k in draw(st.sets(st.sampled_from(["uav_mass", "load_mass", "inertia_x"])))
            },
            **{c: draw(channels()) for c in draw(st.sets(st.sampled_from(["x", "z", "beta"])))},
        },
        "disturbance": {
            "wind_force_uav": draw(vec3),
            "gust_std_uav": draw(nonneg),
            "gust_tau": draw(positive),
        },
        "sensors": {"noise_position": draw(nonneg), "noise_swing": draw(nonneg)},
        "actuators": {"motor_time_constant": draw(nonneg)},
    }
    if data["simulation"]["engine"] == "python":
        data["simulation"]["fuzzy_inference"] = "exact"  # table mode is compiled-only
        if draw(st.booleans()):
            data["simulation"]["integrator"] = "solve_ivp"
    return data


def _bits(s: Scenario) -> Scenario:
    return s.model_copy(update={"base_dir": None})


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("props")


@PROPS
@given(data=scenarios())
def test_valid_scenarios_round_trip_through_toml_exactly(folder, data):
    s = scenario_from_dict(data, "gen.toml")
    text = scenario_to_toml(s)
    p = folder / "round.toml"
    p.write_text(text, encoding="utf-8")
    again = load_scenario(p)
    assert _bits(again) == _bits(s)
    # float fields bit for bit (== would let -0.0 == 0.0 through)
    assert scenario_to_toml(again) == text
    assert repr(again.to_dict()) == repr(s.to_dict())


# (dotted path, kind of domain) of fields to break
FIELDS = [
    *(f"plant.{k}" for k in PLANT_KEYS),
    "duration", "simulation.dt", "simulation.position_error_max", "limits.moment_max",
    "controller.inner_period", "disturbance.gust_tau", "controller.x.ke", "controller.beta.kec",
]  # fmt: skip
NONNEG_FIELDS = [
    "plant.gravity", "controller.x.kp", "controller.z.ki", "controller.psi.kd",
    "sensors.noise_position",
    "disturbance.gust_std_uav", "actuators.motor_time_constant", "controller.alpha.scale_kp",
    "trajectory.t_step",
]  # fmt: skip
FINITE_FIELDS = ["initial.x", "initial.betad", "trajectory.yaw", "controller.x.kp"]
BAD_ANY = st.sampled_from([math.nan, math.inf, -math.inf, "1.0", True, False, [1.0], {"a": 1.0}])
BAD_POSITIVE = st.one_of(BAD_ANY, st.sampled_from([0.0, -0.0, 0, -1.0, -1e-300, -math.inf]))
BAD_NONNEG = st.one_of(BAD_ANY, st.sampled_from([-1e-12, -1, -1e300]))


def _set(data: dict, path: str, value) -> dict:
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    keys = path.split(".")
    node = out
    for k in keys[:-1]:
        node[k] = dict(node.get(k, {}))
        node = node[k]
    node[keys[-1]] = value
    return out


@PROPS
@given(
    data=scenarios(),
    case=st.one_of(
        st.tuples(st.sampled_from(FIELDS), BAD_POSITIVE),
        st.tuples(st.sampled_from(NONNEG_FIELDS), BAD_NONNEG),
        st.tuples(st.sampled_from(FINITE_FIELDS), BAD_ANY),
    ),
)
def test_an_invalid_value_is_a_config_error_naming_the_field(data, case):
    path, value = case
    if path == "trajectory.t_step":
        data = {**data, "trajectory": {"kind": "step"}}
    if path.startswith("trajectory.yaw"):
        data = {**data, "trajectory": {"kind": "hover"}}
    bad = _set(data, path, value)
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(bad, "bad.toml")
    msg = str(info.value)
    assert msg.startswith("bad.toml: ")
    assert path in msg.splitlines()[0], msg


ANY_VALUE = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=5)),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=6,
)
ALL_PATHS = [
    *FIELDS, *NONNEG_FIELDS, *FINITE_FIELDS, "name", "seed", "trajectory", "trajectory.kind",
    "trajectory.points", "trajectory.position", "controller.kind", "controller.tuner",
    "controller.swing_enabled", "controller.nominal", "simulation.integrator",
    "simulation.beta_max", "limits.tilt_max_deg", "initial.alpha_deg", "plant", "controller.x",
    "disturbance.wind_force_load", "unknown_key", "plant.unknown", "controller.y.kind",
]  # fmt: skip


@PROPS
@given(data=scenarios(), path=st.sampled_from(ALL_PATHS), value=ANY_VALUE)
def test_any_value_gives_a_scenario_or_a_config_error(data, path, value):
    try:
        s = scenario_from_dict(_set(data, path, value), "any.toml")
    except ConfigError as exc:
        assert str(exc).startswith("any.toml: ")
        return
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(s))) == _bits(s)


@PROPS
@given(data=scenarios(), deg=st.floats(allow_nan=True, allow_infinity=True))
def test_degrees_are_radians_or_an_error(data, deg):
    data = {**data, "limits": {k: v for k, v in data["limits"].items() if k != "tilt_max"}}
    try:
        s = scenario_from_dict(_set(data, "limits.tilt_max_deg", deg), "d.toml")
    except ConfigError as exc:
        assert "limits.tilt_max" in str(exc)
        assert not (0 < deg < 90)
        return
    assert s.limits.tilt_max == math.radians(deg)


def test_numpy_numbers_are_numbers_but_text_and_booleans_are_not():
    import numpy as np

    s = scenario_from_dict(
        {
            "seed": np.int64(3),
            "plant": {"load_mass": np.float32(0.25), "cable_length": np.float64(1)},
        }
    )
    assert (s.seed, s.plant.load_mass, s.plant.cable_length) == (3, 0.25, 1.0)
    for bad in (
        {"seed": np.bool_(True)},
        {"plant": {"load_mass": np.bool_(True)}},
        {"plant": {"load_mass": b"1"}},
    ):
        with pytest.raises(ConfigError):
            scenario_from_dict(bad)


def test_a_trajectory_table_without_kind_is_the_helix():
    s = scenario_from_dict({"trajectory": {"radius": 2.0}})
    assert (s.trajectory.kind, s.trajectory.radius) == ("helix", 2.0)
