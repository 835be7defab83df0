"""The closed loop of the paper scenario: hover, the helix, the fuzzy gains, damping.

Runs go through :func:`slungload.simulate` on the Python reference loop
(``simulation.engine = "python"``: build_run plus run_closed_loop), i.e. the real
:class:`~slungload.control.cascade.CascadeController` with the paper's gains. Each
assertion is against physics or a hand value, with its tolerance and the reason in
``tests/tolerances.py``:

* hover thrust (M + m) g, and the TRUE plant's weight when the controller's
  nominal mass is wrong (the integrator must take up the difference);
* the vertical channel converges at the slowest root of its characteristic
  polynomial;
* the steady cable tilt on the helix is atan(R w^2 / g), whatever the controller;
* fuzzy gains stay inside K0 + scale * (tuner output bounds), and the gains the
  tuner gives at rest, and at every corner of that box, keep every loop damped.
"""

from __future__ import annotations

import math
from functools import cache
from itertools import product

import numpy as np
import pytest

from slungload.control.cascade import CHANNELS
from slungload.experiment import Result, simulate
from slungload.fuzzy import paper_tuner
from slungload.metrics import cable_tilt
from slungload.sim.scenario import Scenario, load_scenario, scenario_from_dict
from slungload.sim.simulator import ExitStatus
from tests.tolerances import (
    FIXED_POINT_MIN_DAMPING,
    FUZZY_GAIN_BOUND_RTOL,
    GAIN_BOX_MIN_DAMPING,
    HELIX_CONSTANT_YAW_TILT_RTOL,
    HELIX_TILT_BAND_ATOL_DEG,
    HELIX_TILT_CONTROLLER_RTOL,
    HELIX_TILT_MEAN_RTOL,
    HELIX_TRACKING_ATOL,
    HOVER_EQUILIBRIUM_ATOL,
    HOVER_EQUILIBRIUM_RTOL,
    HOVER_HOLD_ATOL,
    HOVER_MISMATCH_RTOL,
    HOVER_SWING_SETTLED_FRACTION,
    VERTICAL_RATE_RTOL,
)

CONTROLLERS = ["pid", "fuzzy-pid"]
POSITION_CHANNELS = ("x", "y", "z")
ATTITUDE_CHANNELS = ("phi", "theta", "psi")
SWING_CHANNELS = ("alpha", "beta")


def _scenario(kind: str, controller: dict | None = None, **tables) -> Scenario:
    """The paper scenario, ``kind`` on every channel, top-level ``tables`` replaced.

    ``controller`` updates fields of the ``[controller]`` table (e.g. ``nominal``).
    The run goes through the Python reference loop (``simulation.engine =
    "python"``), i.e. the CascadeController under test, not its compiled twin.
    """
    data = load_scenario("paper", controller=kind).to_dict()
    data.update(tables)
    if controller:
        data["controller"] = {**data["controller"], **controller}
    data["simulation"] = {**data["simulation"], "engine": "python"}
    return scenario_from_dict(data, f"paper ({kind}) with {sorted(tables)} {controller or ''}")


def _run(scenario: Scenario) -> Result:
    assert scenario.simulation.engine == "python"
    return simulate(scenario)


def _assert_completed(rec: Result) -> None:
    assert rec.status is ExitStatus.COMPLETED, rec.reason
    assert rec.slack_intervals == []
    assert np.all(rec["tension"] > 0.0)
    assert np.all(rec["U1"] >= 0.0)


def _position_error(rec: Result) -> np.ndarray:
    d = rec.columns(("x", "y", "z")) - rec.columns(("x_ref", "y_ref", "z_ref"))
    return np.linalg.norm(d, axis=1)


def _tilt_deg(rec: Result) -> np.ndarray:
    return np.degrees(cable_tilt(rec["alpha"], rec["beta"]))


HOVER = {"kind": "hover", "position": [0.0, 0.0, 0.0]}
HOVER_SWING_DURATION = 12.0  # s
SWING_SETTLE_TIME = 6.0  # s, about six swing periods (2 pi / 6.03 rad/s = 1.04 s)


@cache
def _hover_swing(controller: str) -> Result:
    sc = _scenario(
        controller,
        trajectory=HOVER,
        initial={"alpha_deg": 10.0, "beta_deg": 10.0},
        duration=HOVER_SWING_DURATION,
    )
    return _run(sc)


@cache
def _helix(controller: str) -> Result:
    return _run(_scenario(controller))


# --------------------------------------------------------------------------- #
# Hover
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_hover_holds_position_and_damps_initial_swing(controller):
    """Hover at the origin with alpha = beta = 10 deg (cable tilt 14.1 deg) at t = 0.

    * the swing falls below 2 % of its initial tilt after six swing periods (the
      undamped plant keeps all 14.1 deg: tests/unit/test_cascade.py);
    * the UAV, moving under the load to catch it, never strays a cable length l;
    * after the catch it returns to its set point (last second of 12 s within 1 cm).
    """
    rec = _hover_swing(controller)
    _assert_completed(rec)
    p = load_scenario("paper").plant.params()
    tilt = _tilt_deg(rec)
    initial_tilt = math.degrees(math.acos(math.cos(math.radians(10.0)) ** 2))
    assert tilt[0] == pytest.approx(initial_tilt, rel=HOVER_EQUILIBRIUM_RTOL)
    assert tilt[rec.t >= SWING_SETTLE_TIME].max() < HOVER_SWING_SETTLED_FRACTION * initial_tilt
    err = _position_error(rec)
    assert err.max() < p.l
    assert err[rec.t >= HOVER_SWING_DURATION - 1.0].max() < HOVER_HOLD_ATOL


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_hover_equilibrium_thrust_is_total_weight(controller):
    """From rest at the set point the loop stays put and commands exactly (M + m) g."""
    sc = _scenario(controller, trajectory=HOVER, initial={}, duration=1.0)
    rec = _run(sc)
    _assert_completed(rec)
    p = sc.plant.params()
    np.testing.assert_allclose(rec["U1"], (p.M + p.m) * p.g, rtol=HOVER_EQUILIBRIUM_RTOL)
    np.testing.assert_allclose(rec.columns(("U2", "U3", "U4")), 0.0, atol=HOVER_EQUILIBRIUM_ATOL)
    np.testing.assert_allclose(rec.data[:, :16], 0.0, atol=HOVER_EQUILIBRIUM_ATOL)


def test_vertical_channel_with_wrong_nominal_mass_settles_on_true_weight():
    """Controller believes m = 0.15 kg (true 0.2): thrust still ends at the TRUE (M + m) g.

    Start 0.5 m above the set point, no swing (vertical motion does not excite it).
    Linearised, ``(M + m) zdd = Mt_nom (g + a_z) - (M + m) g`` with
    ``a_z = kp e + ki int e + kd de/dt``, so with rho = Mt_nom / (M + m) the
    error obeys ``s^3 + rho (kd s^2 + kp s + ki) = 0``; its slowest root sets
    the late decay. At equilibrium the thrust is the true weight and the
    integral holds ``a_z = g (1 / rho - 1)`` (0.2515 m/s^2, inside the 0.5 clamp).
    """
    sc = _scenario(
        "pid",
        trajectory=HOVER,
        initial={"z": 0.5},
        duration=25.0,
        controller={"nominal": {"load_mass": 0.15}},
    )
    rec = _run(sc)
    _assert_completed(rec)
    p, zc = sc.plant.params(), sc.controller.z
    rho = (p.M + 0.15) / (p.M + p.m)
    sigma = -max(np.roots([1.0, rho * zc.kd, rho * zc.kp, rho * zc.ki]).real)
    t, z = rec.t, rec["z"]
    i15, i25 = np.searchsorted(t, 15.0), len(t) - 1
    measured = math.log(z[i15] / z[i25]) / (t[i25] - t[i15])
    assert measured == pytest.approx(sigma, rel=VERTICAL_RATE_RTOL)
    assert rec["U1"][-1] == pytest.approx((p.M + p.m) * p.g, rel=HOVER_MISMATCH_RTOL)
    assert rec["out_z"][-1] == pytest.approx(p.g * (1.0 / rho - 1.0), rel=HOVER_MISMATCH_RTOL)


# --------------------------------------------------------------------------- #
# The helix (60 s, the paper's experiment)
# --------------------------------------------------------------------------- #

HELIX_STEADY_FROM = 30.0  # s, after the transient from rest at the origin


def _steady_cone_tilt(radius: float, omega: float, g: float, cable: float) -> float:
    """Cable tilt (rad) of a load circling steadily below a UAV on a circle of ``radius``.

    The load circles at radius ``R = radius + l sin(theta)`` (outwards), and the
    cable must supply its centripetal acceleration: ``tan(theta) = R w^2 / g``
    (the constant climb adds nothing). Solved by fixed-point iteration.
    """
    theta = math.atan(radius * omega**2 / g)
    for _ in range(50):
        theta = math.atan((radius + cable * math.sin(theta)) * omega**2 / g)
    return theta


@pytest.mark.slow
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_paper_helix_completes_and_is_tracked(controller):
    """60 s of the paper's helix: completed, no slack, error after 30 s within 1 cm."""
    rec = _helix(controller)
    _assert_completed(rec)
    assert len(rec.t) == 60_001  # 60 s at the 1 ms control period, both ends included
    err = _position_error(rec)
    assert err[rec.t >= HELIX_STEADY_FROM].max() < HELIX_TRACKING_ATOL


@pytest.mark.slow
def test_paper_helix_steady_cable_tilt_is_the_physics_cone_for_both_controllers():
    """Steady cable tilt on the helix: atan(R w^2 / g) = 0.527 deg, controller-independent.

    r = 1 m, w = 0.3 rad/s gives atan(0.09 / 9.81) = 0.5256 deg with R = r; the
    load's circle is 0.3 * sin(0.53 deg) = 2.8 mm wider, 0.5272 deg. The mean is
    taken over the last four whole yaw periods (psi = cos t) so that the ripple
    the yaw oscillation causes averages out; every sample stays in a band.
    """
    sc = load_scenario("paper")
    traj, p = sc.trajectory, sc.plant.params()
    cone = math.degrees(_steady_cone_tilt(traj.radius, traj.omega, p.g, p.l))
    assert math.degrees(math.atan(0.09 / 9.81)) < cone < 0.528
    means = []
    for controller in CONTROLLERS:
        rec = _helix(controller)
        tilt = _tilt_deg(rec)
        window = rec.t >= rec.t[-1] - 4 * 2.0 * math.pi / traj.yaw_omega
        means.append(tilt[window].mean())
        assert means[-1] == pytest.approx(cone, rel=HELIX_TILT_MEAN_RTOL)
        steady = tilt[rec.t >= HELIX_STEADY_FROM]
        np.testing.assert_allclose(steady, cone, rtol=0, atol=HELIX_TILT_BAND_ATOL_DEG)
    assert means[0] == pytest.approx(means[1], rel=HELIX_TILT_CONTROLLER_RTOL)


@pytest.mark.slow
def test_helix_with_constant_yaw_has_exactly_the_physics_cone():
    """Without the yaw oscillation the steady cone is the physics value to 1e-3.

    With psi constant nothing periodic disturbs the loop except the circle itself,
    so the tilt is steady; the load radius R is taken from the run (it differs from
    the reference radius by the UAV's tracking error and the cable's offset).
    """
    sc = _scenario(
        "pid",
        trajectory={**load_scenario("paper").trajectory.model_dump(), "yaw_amplitude": 0.0},
        duration=35.0,
    )
    rec = _run(sc)
    _assert_completed(rec)
    steady = rec.t >= 25.0
    radius_load = np.hypot(rec["x_load"], rec["y_load"])[steady]
    omega, g = sc.trajectory.omega, sc.plant.gravity
    expected = np.degrees(np.arctan(radius_load * omega**2 / g))
    np.testing.assert_allclose(_tilt_deg(rec)[steady], expected, rtol=HELIX_CONSTANT_YAW_TILT_RTOL)


# --------------------------------------------------------------------------- #
# Fuzzy gains: clamps and damping
# --------------------------------------------------------------------------- #


@cache
def _tuner_bounds() -> dict[str, float]:
    """Largest |dK| of the paper tuner over a 121 x 121 grid of its input square."""
    tuner = paper_tuner()
    (e_lo, e_hi), (ec_lo, ec_hi) = tuner.input_universes
    e, ec = np.meshgrid(np.linspace(e_lo, e_hi, 121), np.linspace(ec_lo, ec_hi, 121))
    out = tuner.evaluate({"e": e.ravel(), "ec": ec.ravel()})
    return {k: float(np.abs(v).max()) for k, v in out.items()}


def test_tuner_bounds_are_the_documented_ones():
    """The bounds the clamp test uses: 2.521 (dKp), 0.4202 (dKi), 4.202 (dKd)."""
    b = _tuner_bounds()
    assert round(b["dKp"], 3) == 2.521
    assert round(b["dKi"], 4) == 0.4202
    assert round(b["dKd"], 3) == 4.202


def _gain_box(channel) -> dict[str, tuple[float, float]]:
    """[low, high] of each gain of a fuzzy channel: max(K0 - s B, 0) .. K0 + s B."""
    b = _tuner_bounds()
    out = {}
    for k, dk in (("kp", "dKp"), ("ki", "dKi"), ("kd", "dKd")):
        k0, s = getattr(channel, k), getattr(channel, f"scale_{k}")
        out[k] = (max(k0 - s * b[dk], 0.0), k0 + s * b[dk])
    return out


def _assert_gains_in_box(rec: Result) -> None:
    ctrl = load_scenario("paper").controller
    for c in CHANNELS:
        box = _gain_box(getattr(ctrl, c))
        for k, (lo, hi) in box.items():
            g = rec[f"{k}_{c}"]
            assert np.all(np.isfinite(g)), (c, k)
            assert np.all(g >= 0.0), (c, k)
            tol = FUZZY_GAIN_BOUND_RTOL * max(hi, 1.0)
            assert g.min() >= lo - tol, (c, k, g.min(), lo)
            assert g.max() <= hi + tol, (c, k, g.max(), hi)


def test_fuzzy_gains_stay_within_clamps_at_hover():
    rec = _hover_swing("fuzzy-pid")
    _assert_gains_in_box(rec)
    # the tuner does move them (otherwise the box check is empty)
    assert np.ptp(rec["kd_x"]) > 0.0 and np.ptp(rec["kp_alpha"]) > 0.0


@pytest.mark.slow
def test_fuzzy_gains_stay_within_clamps_on_helix():
    _assert_gains_in_box(_helix("fuzzy-pid"))


def _characteristic(channel: str, kp: float, ki: float, kd: float) -> list[float]:
    """Characteristic polynomial of a linearised channel with gains (kp, ki, kd).

    Position (inner loops ideal, so the cascade's force gives xdd = a):
    ``s^3 + kd s^2 + kp s + ki``. Attitude (inertia and gyroscopic terms cancelled
    by the cascade): ``s^2 + kd s + kp`` (ki = 0 in the paper scenario). Swing
    (linearised at hover, ``M l betadd = -Fx - (M + m) g beta`` with the swing
    loop's ``Fx = (M + m)(kp beta + kd betad)``; alpha alike):
    ``s^2 + c kd s + c (g + kp)``, ``c = (M + m) / (M l)``.
    """
    if channel in POSITION_CHANNELS:
        return [1.0, kd, kp, ki]
    if channel in ATTITUDE_CHANNELS:
        assert ki == 0.0
        return [1.0, kd, kp]
    p = load_scenario("paper").plant.params()
    c = (p.M + p.m) / (p.M * p.l)
    assert ki == 0.0
    return [1.0, c * kd, c * (p.g + kp)]


def _min_damping(poly: list[float]) -> float:
    """Smallest damping ratio -Re(s) / |s| over the roots (1 for real stable roots)."""
    roots = np.roots(poly)
    return float(min(-r.real / abs(r) for r in roots))


def test_fuzzy_scales_keep_every_loop_damped():
    """At rest (e = ec = 0) the tuner lowers Kd by 1.67 units; every loop stays damped.

    For each channel of the paper scenario: the gains at the tuner's fixed point
    give a Hurwitz polynomial with damping ratio >= 0.5, and every corner of the
    gain box K0 +- scale * bounds (clamped at 0) stays Hurwitz with damping >= 0.4.
    """
    tuner = paper_tuner()
    rest = {k: float(v) for k, v in tuner.evaluate({"e": 0.0, "ec": 0.0}).items()}
    assert round(rest["dKd"], 2) == -1.67
    b = _tuner_bounds()
    ctrl = load_scenario("paper").controller
    for c in CHANNELS:
        ch = getattr(ctrl, c)
        gains = [
            max(ch.kp + ch.scale_kp * rest["dKp"], 0.0),
            max(ch.ki + ch.scale_ki * rest["dKi"], 0.0),
            max(ch.kd + ch.scale_kd * rest["dKd"], 0.0),
        ]
        poly = _characteristic(c, *gains)
        assert np.all(np.roots(poly).real < 0.0), c
        assert _min_damping(poly) >= FIXED_POINT_MIN_DAMPING, (c, gains, _min_damping(poly))
        for signs in product((-1.0, 1.0), repeat=3):
            corner = [
                max(ch.kp + signs[0] * ch.scale_kp * b["dKp"], 0.0),
                max(ch.ki + signs[1] * ch.scale_ki * b["dKi"], 0.0),
                max(ch.kd + signs[2] * ch.scale_kd * b["dKd"], 0.0),
            ]
            poly = _characteristic(c, *corner)
            assert np.all(np.roots(poly).real < 0.0), (c, corner)
            assert _min_damping(poly) >= GAIN_BOX_MIN_DAMPING, (c, corner, _min_damping(poly))
