"""The eight-channel cascade: decoupling, limits, rates, moments and the swing-loop sign.

Every check compares the cascade against something it does not compute itself:
the plant's thrust map and attitude equations (``slungload.model``), hand-computed
limit cases, and the plant's own swing energy. Channels are replaced by PIDs pinned
to outputs the test sets, so each check isolates one piece of the cascade; the
closed-loop energy test at the end uses the real channels of the paper scenario.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.control.cascade import (
    CHANNELS,
    CascadeConfig,
    CascadeController,
    Limits,
    VehicleConstants,
)
from slungload.control.pid import PID, PIDConfig, PIDGains
from slungload.model import Params, dynamics, swing_energy, thrust_world
from slungload.sim.build import build_channel, build_controller
from slungload.sim.run import run_record
from slungload.sim.scenario import Scenario, load_scenario, scenario_from_dict
from slungload.sim.simulator import ExitStatus, RunRecord
from tests.tolerances import (
    CASCADE_DECOUPLING_ATOL_REL,
    CASCADE_HAND_ATOL,
    CASCADE_HAND_RTOL,
    OPEN_LOOP_SWING_ENVELOPE_RTOL,
    SWING_POWER_RTOL,
)

VEH = VehicleConstants()  # Mt = 2 kg, g = 9.81, L = 0.2, Ix = Iy = 0.03, Iz = 0.04
LIM = Limits()  # thrust <= 2 Mt g = 39.24 N, tilt <= 35 deg, moments <= 2 N m
MT, G = VEH.total_mass, VEH.g
HOVER_REF = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)


def pinned(value: float = 0.0) -> PID:
    """A channel whose output is exactly ``value`` whatever it sees.

    A PID with zero gains outputs 0, clipped into its output limits: limits that
    start (or end) at ``value`` make that clip ``value`` exactly. This isolates one
    piece of the cascade as a stub would, with the channel kernel the cascade runs.
    """
    if value == 0.0:
        return PID(PIDConfig(PIDGains(0.0, 0.0, 0.0)))
    delta = abs(value)
    limits = (value, value + delta) if value > 0 else (value - delta, value)
    return PID(PIDConfig(PIDGains(0.0, 0.0, 0.0), output_limits=limits))


def _cascade(values=None, config=None, **channels):
    """A cascade whose channels output ``values[name]`` (default 0), or the ones given."""
    values = values or {}
    chans = {c: pinned(values.get(c, 0.0)) for c in CHANNELS}
    chans.update(channels)
    return CascadeController(config or CascadeConfig(vehicle=VEH, limits=LIM), chans), chans


def _state(**kw) -> np.ndarray:
    names = ("x", "y", "z", "phi", "theta", "psi", "alpha", "beta")
    names += ("xd", "yd", "zd", "phid", "thetad", "psid", "alphad", "betad")
    x = np.zeros(16)
    for k, v in kw.items():
        x[names.index(k)] = v
    return x


def _tilt(phi: float, theta: float) -> float:
    """Angle between body z and the vertical for roll phi, pitch theta (Z-Y-X)."""
    return math.acos(math.cos(phi) * math.cos(theta))


# --------------------------------------------------------------------------- #
# Decoupling: (Ux, Uy, Uz, psi) -> (U1, phi_d, theta_d)
# --------------------------------------------------------------------------- #


def test_decoupling_reproduces_commanded_force_through_plant_thrust_map():
    """U1 and (phi_d, theta_d) put through model.thrust_world give back the force.

    500 random forces inside both limits (tilt below 0.95 * 35 deg, magnitude below
    0.95 thrust_max) and random measured yaw; the position stubs output exactly the
    accelerations that make the cascade's force equal the drawn one.
    """
    rng = np.random.default_rng(20261212)
    for _ in range(500):
        tilt = rng.uniform(0.0, 0.95 * LIM.tilt_max)
        azimuth = rng.uniform(-math.pi, math.pi)
        mag = rng.uniform(0.05, 0.95) * LIM.thrust_max
        f = mag * np.array(
            [math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth), math.cos(tilt)]
        )
        psi, yaw_ref = rng.uniform(-math.pi, math.pi, size=2)
        ctrl, _ = _cascade({"x": f[0] / MT, "y": f[1] / MT, "z": f[2] / MT - G})
        ref = (*HOVER_REF[:3], yaw_ref, 0.0, 0.0)
        ctrl.update(0.0, _state(psi=psi), ref)
        scale = CASCADE_DECOUPLING_ATOL_REL * mag
        # no limit active: the force is passed through untouched
        np.testing.assert_allclose(ctrl.force, f, rtol=0, atol=scale)
        phi_d, theta_d = ctrl.attitude_ref
        # the plant's thrust map, at the MEASURED yaw the decoupling used
        np.testing.assert_allclose(
            thrust_world(ctrl.thrust, phi_d, theta_d, psi), ctrl.force, rtol=0, atol=scale
        )
        np.testing.assert_allclose(ctrl.thrust, mag, rtol=0, atol=scale)
        assert _tilt(phi_d, theta_d) == pytest.approx(tilt, abs=CASCADE_DECOUPLING_ATOL_REL)


# --------------------------------------------------------------------------- #
# Tilt and thrust limits (hand-computed)
# --------------------------------------------------------------------------- #


def test_tilt_limit_cuts_horizontal_force_at_35_deg():
    """Uz = Mt g and Ux = 200 N: Ux is cut to Mt g tan 35 deg, Uz kept, pitch = 35 deg."""
    ctrl, _ = _cascade({"x": 100.0})
    u = ctrl.update(0.0, _state(), HOVER_REF)
    hx = MT * G * math.tan(math.radians(35.0))  # 13.738 N, below sqrt(Tmax^2 - (Mt g)^2)
    np.testing.assert_allclose(
        ctrl.force, [hx, 0.0, MT * G], rtol=CASCADE_HAND_RTOL, atol=CASCADE_HAND_ATOL
    )
    np.testing.assert_allclose(
        ctrl.attitude_ref,
        [0.0, math.radians(35.0)],
        rtol=CASCADE_HAND_RTOL,
        atol=CASCADE_HAND_ATOL,
    )
    assert u[0] == pytest.approx(MT * G / math.cos(math.radians(35.0)), rel=CASCADE_HAND_RTOL)


def test_tilt_limit_keeps_direction_of_horizontal_force():
    """A diagonal over-limit force at yaw 30 deg: direction kept, tilt exactly 35 deg."""
    ctrl, _ = _cascade({"x": 50.0, "y": -50.0})
    ctrl.update(0.0, _state(psi=math.radians(30.0)), HOVER_REF)
    fx, fy, fz = ctrl.force
    assert fz == pytest.approx(MT * G, rel=CASCADE_HAND_RTOL)
    assert fy / fx == pytest.approx(-1.0, rel=CASCADE_HAND_RTOL)
    assert math.hypot(fx, fy) == pytest.approx(
        MT * G * math.tan(math.radians(35.0)), rel=CASCADE_HAND_RTOL
    )
    phi_d, theta_d = ctrl.attitude_ref
    assert _tilt(phi_d, theta_d) == pytest.approx(math.radians(35.0), rel=CASCADE_HAND_RTOL)


def test_thrust_limit_binds_before_tilt_limit_and_vertical_force_has_priority():
    """Uz = 1.9 Mt g: the horizontal force is cut to sqrt(Tmax^2 - Uz^2), Uz untouched.

    Tmax = 2 Mt g, so the horizontal room is Mt g sqrt(4 - 3.61) = 0.6245 Mt g,
    below the tilt room 1.9 Mt g tan 35 deg = 1.330 Mt g; U1 equals Tmax.
    """
    ctrl, _ = _cascade({"x": 30.0, "z": 0.9 * G})
    u = ctrl.update(0.0, _state(), HOVER_REF)
    np.testing.assert_allclose(
        ctrl.force,
        [MT * G * math.sqrt(4.0 - 1.9**2), 0.0, 1.9 * MT * G],
        rtol=CASCADE_HAND_RTOL,
        atol=CASCADE_HAND_ATOL,
    )
    assert u[0] == pytest.approx(LIM.thrust_max, rel=CASCADE_HAND_RTOL)


def test_vertical_force_above_thrust_max_is_clipped_and_leaves_no_horizontal_force():
    """Uz = 6 Mt g > Tmax: thrust Tmax straight up, level attitude, Ux dropped."""
    ctrl, _ = _cascade({"x": 3.0, "y": 1.0, "z": 5.0 * G})
    u = ctrl.update(0.0, _state(), HOVER_REF)
    np.testing.assert_allclose(ctrl.force, [0.0, 0.0, LIM.thrust_max], atol=CASCADE_HAND_ATOL)
    assert u[0] == pytest.approx(LIM.thrust_max, rel=CASCADE_HAND_RTOL)
    np.testing.assert_allclose(ctrl.attitude_ref, 0.0, atol=CASCADE_HAND_ATOL)


def test_thrust_is_never_negative():
    """A downward command (Uz = -2 Mt g) gives (essentially) zero thrust, never negative.

    The cascade keeps a floor of 1e-6 Mt g so that the attitude stays defined; the
    horizontal force is then cut to the tilt cone of that floor.
    """
    ctrl, _ = _cascade({"x": 2.0, "z": -3.0 * G})
    u = ctrl.update(0.0, _state(), HOVER_REF)
    assert u[0] >= 0.0
    assert u[0] <= 1e-5 * MT * G
    phi_d, theta_d = ctrl.attitude_ref
    assert _tilt(phi_d, theta_d) <= LIM.tilt_max * (1.0 + CASCADE_HAND_RTOL)


# --------------------------------------------------------------------------- #
# Rates and wiring
# --------------------------------------------------------------------------- #


def p_only(kp: float = 1.0, ki: float = 0.0, kd: float = 0.0) -> PID:
    return PID(PIDConfig(PIDGains(kp, ki, kd)))


def test_outer_loop_runs_every_outer_every_call_and_holds_output():
    """outer 10 ms / inner 1 ms: the outer channels run on calls 0, 10, 20 and hold.

    x is a P channel (kp = 1) whose reference moves at every call: the force it asks
    for changes only at the outer updates. phi is a P channel whose measurement moves
    at every call: its output changes at every call.
    """
    ctrl, _ = _cascade(x=p_only(), phi=p_only())
    assert ctrl.config.outer_every == 10
    thrusts, forces, phis = [], [], []
    for k in range(25):
        ref = ((0.01 * k, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
        ctrl.update(k * 1e-3, _state(phi=-0.001 * k), ref)
        thrusts.append(ctrl.thrust)
        forces.append(float(ctrl.force[0]))
        phis.append(float(ctrl.outputs[CHANNELS.index("phi")]))
    # held between outer updates: Ux = Mt * (reference at the last outer update)
    expected = [MT * 0.1 * (k // 10) for k in range(25)]
    np.testing.assert_allclose(forces, expected, rtol=CASCADE_HAND_RTOL)
    for k in range(25):
        assert thrusts[k] == thrusts[10 * (k // 10)]
    # the inner loop every call: e_phi = phi_d - phi, phi_d = 0 (no lateral force)
    np.testing.assert_allclose(phis, [0.001 * k for k in range(25)], rtol=CASCADE_HAND_RTOL)
    # reset restarts the count: the next call runs the outer loop again
    ctrl.reset()
    ref = ((0.07, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
    ctrl.update(0.0, _state(), ref)
    assert ctrl.force[0] == pytest.approx(MT * 0.07, rel=CASCADE_HAND_RTOL)


@pytest.mark.parametrize("gains", [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)])
def test_channels_see_the_right_measurements_rates_and_periods(gains):
    """P channels output r - y, D channels rdot - ydot, I channels (r - y) dt.

    Every channel is the same PID with gains ``gains``; outputs small enough that no
    limit acts. The swing references are 0; the attitude references come from the
    outer loop (read back from the cascade).
    """
    ctrl, _ = _cascade(**{c: p_only(*gains) for c in CHANNELS})
    y = np.arange(1.0, 17.0) / 1000.0  # every state component distinct
    ref = ((0.005, -0.005, 0.02), (0.001, 0.002, 0.003), (0.0, 0.0, 0.0), 0.007, 0.0005, 0.0)
    ctrl.update(0.0, y, ref)
    outer, inner = ctrl.config.outer_period, ctrl.config.inner_period
    phi_d, theta_d = ctrl.attitude_ref
    wiring = {  # channel: (reference, measurement, period, reference rate, measured rate)
        "x": (0.005, y[0], outer, 0.001, y[8]),
        "y": (-0.005, y[1], outer, 0.002, y[9]),
        "z": (0.02, y[2], outer, 0.003, y[10]),
        "alpha": (0.0, y[6], outer, 0.0, y[14]),
        "beta": (0.0, y[7], outer, 0.0, y[15]),
        "phi": (phi_d, y[3], inner, 0.0, y[11]),
        "theta": (theta_d, y[4], inner, 0.0, y[12]),
        "psi": (0.007, y[5], inner, 0.0005, y[13]),
    }
    kp, ki, kd = gains
    for c, (r, meas, dt, rdot, ydot) in wiring.items():
        expected = kp * (r - meas) + ki * (r - meas) * dt + kd * (rdot - ydot)
        got = ctrl.outputs[CHANNELS.index(c)]
        assert got == pytest.approx(expected, rel=1e-12, abs=1e-15), c


# --------------------------------------------------------------------------- #
# Attitude: gyroscopic cancellation and moment limits
# --------------------------------------------------------------------------- #


def test_gyroscopic_terms_cancelled_hand_values_and_plant_check():
    """With unequal inertias the plant's angular accelerations equal the channels' outputs.

    Ix, Iy, Iz = 0.03, 0.05, 0.07, L = 0.2, rates (p, q, r) = (1.2, -0.7, 2.5),
    channel outputs (3, -2, 1.5) rad/s^2, yaw acceleration reference 0.4 rad/s^2:
    U2 = (0.03*3 - (-0.7)(2.5)(0.05-0.07)) / 0.2 = 0.275,
    U3 = (0.05*(-2) - (1.2)(2.5)(0.07-0.03)) / 0.2 = -1.1,
    U4 = (0.07*1.9 - (1.2)(-0.7)(0.03-0.05)) / 0.2 = 0.581 (N).
    """
    veh = VehicleConstants(Ix=0.03, Iy=0.05, Iz=0.07)
    cfg = CascadeConfig(vehicle=veh, limits=LIM)
    ctrl, _ = _cascade({"phi": 3.0, "theta": -2.0, "psi": 1.5}, config=cfg)
    x = _state(phid=1.2, thetad=-0.7, psid=2.5)
    ref = (*HOVER_REF[:5], 0.4)
    u = ctrl.update(0.0, x, ref)
    np.testing.assert_allclose(u[1:], [0.275, -1.1, 0.581], rtol=CASCADE_HAND_RTOL)
    plant = Params(Ix=0.03, Iy=0.05, Iz=0.07)
    xdot = dynamics(0.0, x, u, plant)
    np.testing.assert_allclose(xdot[11:14], [3.0, -2.0, 1.9], rtol=CASCADE_HAND_RTOL)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_moments_clipped_to_moment_max(sign):
    """Huge angular-acceleration demands give U = +-moment_max / L = +-10 N exactly."""
    big = sign * 1e4
    ctrl, _ = _cascade({"phi": big, "theta": big, "psi": big})
    u = ctrl.update(0.0, _state(), HOVER_REF)
    np.testing.assert_allclose(u[1:], sign * LIM.moment_max / VEH.L, rtol=CASCADE_HAND_RTOL)
    assert LIM.moment_max / VEH.L == pytest.approx(10.0, rel=CASCADE_HAND_RTOL)


# --------------------------------------------------------------------------- #
# Swing compensation: sign and energy
# --------------------------------------------------------------------------- #


def _paper_swing_channels(kind: str):
    sc = load_scenario("paper")
    ctrl = sc.controller
    return {c: build_channel(kind, getattr(ctrl, c), "paper") for c in ("alpha", "beta")}


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_swing_compensation_sign_with_stub_position_channels(kind):
    """betad > 0 gives +Ux, alphad > 0 gives -Uy; beta > 0 gives +Ux, alpha > 0 gives -Uy.

    beta > 0 puts the load at +x (docs/conventions.md), so the UAV must move +x to
    get back above it; alpha > 0 puts it at -y. Hand value for the paper's PID
    (kp = 0.5, kd = 2): Ux = Mt (kp beta + kd betad).
    """
    for state, axis, sign in (
        (_state(betad=0.5), 0, +1.0),
        (_state(alphad=0.5), 1, -1.0),
        (_state(beta=0.1), 0, +1.0),
        (_state(alpha=0.1), 1, -1.0),
    ):
        ctrl, _ = _cascade(**_paper_swing_channels(kind))
        ctrl.update(0.0, state, HOVER_REF)
        assert np.sign(ctrl.force[axis]) == sign
        assert ctrl.force[1 - axis] == 0.0
        if kind == "pid":
            kp, kd = 0.5, 2.0
            angle = state[6] + state[7]
            rate = state[14] + state[15]
            assert ctrl.force[axis] == pytest.approx(
                sign * MT * (kp * angle + kd * rate), rel=CASCADE_HAND_RTOL
            )


def test_swing_off_leaves_horizontal_force_alone():
    cfg = CascadeConfig(vehicle=VEH, limits=LIM, swing_enabled=False)
    ctrl, _ = _cascade(config=cfg, **_paper_swing_channels("pid"))
    ctrl.update(0.0, _state(alpha=0.1, beta=0.2, alphad=0.5, betad=-0.5), HOVER_REF)
    np.testing.assert_allclose(ctrl.force, [0.0, 0.0, MT * G], atol=CASCADE_HAND_ATOL)
    swing = [CHANNELS.index("alpha"), CHANNELS.index("beta")]
    assert np.all(ctrl.outputs[swing] == 0.0)
    assert np.all(ctrl.memory.channels.started[swing] == 0)  # never stepped


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
@pytest.mark.parametrize("rates", [(0.0, 0.5), (0.5, 0.0), (-0.3, 0.4)])
def test_swing_force_removes_swing_energy_in_the_plant(kind, rates):
    """The plant's swing-energy rate under the cascade's force: -(m l Mt / M) sum kd w^2.

    State: load hanging straight (alpha = beta = 0) but swinging with rates
    (alphad, betad), attitude already at the cascade's (phi_d, theta_d). There the
    plant gives betadd = -Fx / (M l), alphadd = Fy / (M l), and the swing energy
    ``m l^2 |n_dot|^2 / 2 + m g l (1 - cos a cos b)`` changes at
    ``m l (alphad Fy - betad Fx) / M``. The swing channels give
    Ux = Mt kd_beta betad, Uy = -Mt kd_alpha alphad, hence the rate
    ``-(m l Mt / M) (kd_alpha alphad^2 + kd_beta betad^2) < 0``; without the swing
    loop it is 0.
    dE/dt is taken by a central difference of model.swing_energy along
    model.dynamics: the plant is the oracle, not the cascade.
    """
    p = Params()
    alphad, betad = rates
    ctrl, _ = _cascade(**_paper_swing_channels(kind))
    x = _state(alphad=alphad, betad=betad)
    u = ctrl.update(0.0, x, HOVER_REF)
    # the derivative gains the swing channels used (the fuzzy tuner moves them)
    kd_alpha, kd_beta = ctrl.gains()[[CHANNELS.index("alpha"), CHANNELS.index("beta")], 2]
    if kind == "pid":
        assert kd_alpha == kd_beta == 2.0
    assert kd_alpha > 0.0 and kd_beta > 0.0
    x[3], x[4] = ctrl.attitude_ref  # attitude tracked (yaw reference 0)
    xdot = dynamics(0.0, x, u, p)
    h = 1e-6
    rate = (swing_energy(x + h * xdot, p) - swing_energy(x - h * xdot, p)) / (2 * h)
    expected = -(p.m * p.l * p.total_mass / p.M) * (kd_alpha * alphad**2 + kd_beta * betad**2)
    assert rate == pytest.approx(expected, rel=SWING_POWER_RTOL)
    assert rate < 0.0


# --------------------------------------------------------------------------- #
# Closed loop: the swing loop removes swing energy
# --------------------------------------------------------------------------- #

SWING_DURATION = 4.0  # s, about four swing periods


def _hover_swing_scenario(swing_enabled: bool = True) -> Scenario:
    data = load_scenario("paper", controller="pid").to_dict()
    data["trajectory"] = {"kind": "hover", "position": [0.0, 0.0, 0.0]}
    data["initial"] = {"alpha_deg": 10.0, "beta_deg": 10.0}
    data["duration"] = SWING_DURATION
    data["controller"]["swing_enabled"] = swing_enabled
    return scenario_from_dict(data, "hover with a 10 deg swing")


class OpenLoop:
    """Constant hover thrust (M + m) g and zero moments: the UAV and load left to themselves."""

    inner_period = 0.001

    def __init__(self, thrust: float) -> None:
        self.thrust = thrust

    def reset(self) -> None:
        pass

    def update(self, t, measurement, reference):
        return np.array([self.thrust, 0.0, 0.0, 0.0])


class FlippedSwing:
    """The cascade with the swing measurements negated: its swing term changes sign.

    The swing channels' reference is 0 and their law is odd in (angle, rate) (PID with
    symmetric limits, no clamp active), so negating alpha, beta and their rates
    negates exactly their outputs; nothing else reads the swing angles.
    """

    def __init__(self, cascade: CascadeController) -> None:
        self.cascade = cascade
        self.inner_period = cascade.inner_period

    def reset(self) -> None:
        self.cascade.reset()

    def update(self, t, measurement, reference):
        y = np.array(measurement, dtype=float)
        y[[6, 7, 14, 15]] *= -1.0
        return self.cascade.update(t, y, reference)


def _run(variant: str) -> tuple[RunRecord, Scenario]:
    sc = _hover_swing_scenario(swing_enabled=variant != "off")
    ctrl = build_controller(sc)
    assert ctrl.config.swing_enabled is (variant != "off")
    if variant == "flipped":
        ctrl = FlippedSwing(ctrl)
    elif variant == "open":
        ctrl = OpenLoop(sc.plant.params().hover_thrust)
    return run_record(sc, ctrl), sc


def _envelope(rec: RunRecord, p: Params) -> np.ndarray:
    """Largest swing energy in each whole swing period 2 pi / omega_s (J)."""
    energy = swing_energy(rec.data[:, :16], p)
    period = 2.0 * math.pi / p.swing_frequency
    n = int(rec.t[-1] // period)
    return np.array(
        [energy[(rec.t >= k * period) & (rec.t < (k + 1) * period)].max() for k in range(n)]
    )


def test_swing_loop_removes_swing_energy_in_closed_loop():
    """From hover with alpha = beta = 10 deg, four runs that differ only in the swing term.

    Why this is airtight:

    * open loop (thrust (M + m) g, no moments): the plant alone conserves the
      swing: the relative motion is a pendulum of reduced mass M m / (M + m), so
      each period's peak of model.swing_energy (at the bottom, all kinetic) is
      (M + m) / M times the initial (all potential) energy, period after period.
      Any decay in the other runs is therefore the controller's doing.
    * swing loop off (``controller.swing_enabled = false``): the position loop
      alone, reacting to the UAV's motion, removes some energy (it decays, slowly).
    * swing loop on: strictly less energy than "off" in every period after the first.
    * swing loop with its sign flipped (the real channels wrapped to negate their
      output; the gains themselves must stay >= 0): the same loop pumps energy in,
      beyond the undamped level.
    The on and flipped runs differ only in the sign of the swing term, so a sign
    error anywhere in the chain (cascade, decoupling, plant kinematics) would swap
    their outcomes.
    """
    p = _hover_swing_scenario().plant.params()
    runs = {v: _run(v)[0] for v in ("open", "off", "on", "flipped")}
    e0 = float(swing_energy(runs["open"].data[0, :16], p))
    env = {v: _envelope(r, p) for v, r in runs.items() if r.status is ExitStatus.COMPLETED}

    assert runs["open"].status is ExitStatus.COMPLETED
    np.testing.assert_allclose(
        env["open"], p.total_mass / p.M * e0, rtol=OPEN_LOOP_SWING_ENVELOPE_RTOL
    )

    assert runs["off"].status is ExitStatus.COMPLETED
    assert np.all(np.diff(env["off"]) < 0.0)
    assert env["off"][-1] < env["open"][-1]

    assert runs["on"].status is ExitStatus.COMPLETED
    assert np.all(np.diff(env["on"]) < 0.0)
    assert np.all(env["on"][1:] < env["off"][1:])

    e_flipped = swing_energy(runs["flipped"].data[:, :16], p)
    assert np.nanmax(e_flipped) > env["open"][0]
