"""The geometric controller's SO(3) attitude law (Lee, Leok, McClamroch 2010).

Held against independent references: udaan 1.3's ``GeometricAttitudeController``
(PyPI; the same law, its own code) for the moments and udaan's
``SO3.from_two_vectors`` for ``Rd``; scipy's rotations for ``R`` and for the
hand-derived ``e_R = sin(theta) n`` of a rotation by ``theta`` about ``n``; the
discrete-time linearisation (``zoh``) for the closed loop's decay rate on the
rigid-body plant; the Euler-angle loop on the same plant for a full helix flight.

Frames: udaan's ``R`` maps body to world (columns: body axes in the world frame),
its world frame has z up (gravity ``-g e3``) and its ``Omega`` is the body
angular velocity: all as ours (``rotation_matrix`` of the Z-Y-X angles, body rates
``p, q, r``). Where the two differ: udaan's heading is fixed at ``b1d = e1`` (ours
``(cos psi_d, sin psi_d, 0)``, equal at ``psi_d = 0``); our plant takes the
moments divided by the arm length and limited to ``moment_max`` (the test lifts the
limit); udaan returns the identity for a thrust below 1e-3 N.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import slungload
from slungload.control.baselines import AttitudeGains, limits_for, packed_vehicle, zoh
from slungload.control.cascade import Limits, attitude_moments
from slungload.control.geometric import (
    GeometricController,
    SO3Gains,
    attitude_error,
    desired_rotation,
    rate_error,
    so3_angular_acceleration,
)
from slungload.control.interface import ReferencePoint
from slungload.errors import ConfigError
from slungload.model import Params
from slungload.model.dynamics import thrust_world_kernel
from slungload.model.rigid_body import body_rates, hat, rotation_matrix, vee
from slungload.sim.trajectories import Helix
from tests.tolerances import (
    GEOMETRIC_SO3_DECAY_RTOL,
    GEOMETRIC_SO3_HEADING_RATE_ATOL,
    GEOMETRIC_SO3_LINEARISATION_RTOL,
    GEOMETRIC_SO3_ROUNDOFF_ATOL,
    GEOMETRIC_UDAAN_ATOL,
)

P = Params()
J = np.array([P.Ix, P.Iy, P.Iz])
GAINS = SO3Gains.from_attitude(AttitudeGains(), P)
KR, KW = np.array(GAINS.kR), np.array(GAINS.kW)


def _moments(R, W, Rd, Wd, Wd_dot, kr=KR, kw=KW, moment_max=1e9):
    """Our moments (N m): the law through the cascade's attitude_moments, as the controller."""
    veh, lim = packed_vehicle(P, Limits(moment_max=moment_max))
    a = so3_angular_acceleration(R, W, Rd, Wd, Wd_dot, kr, kw, J)
    u = np.empty(4)
    attitude_moments(veh, lim, a[0], a[1], a[2], W[0], W[1], W[2], 0.0, u)
    return P.L * u[1:]


# ------------------------------------------------------------------ rotation helpers


def test_rotation_matrix_is_scipy_zyx_and_its_third_column_the_thrust_direction():
    rng = np.random.default_rng(0)
    for phi, theta, psi in rng.uniform(-1.5, 1.5, (20, 3)):
        R = rotation_matrix(phi, theta, psi)
        ref = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()
        np.testing.assert_allclose(R, ref, rtol=0, atol=GEOMETRIC_SO3_ROUNDOFF_ATOL)
        np.testing.assert_allclose(
            2.5 * R[:, 2], thrust_world_kernel(2.5, phi, theta, psi), rtol=0, atol=1e-15
        )


def test_hat_is_the_cross_product_and_vee_its_inverse():
    rng = np.random.default_rng(1)
    for v, w in rng.normal(size=(10, 2, 3)):
        np.testing.assert_allclose(hat(v) @ w, np.cross(v, w), rtol=0,
                                   atol=GEOMETRIC_SO3_ROUNDOFF_ATOL)  # fmt: skip
        np.testing.assert_array_equal(vee(hat(v)), v)
        np.testing.assert_array_equal(hat(v).T, -hat(v))


# ------------------------------------------------------------------ errors e_R, e_W


def test_errors_vanish_on_the_desired_motion():
    rng = np.random.default_rng(2)
    for i in range(10):
        R = Rotation.random(random_state=i).as_matrix()
        np.testing.assert_allclose(attitude_error(R, R), 0.0, atol=GEOMETRIC_SO3_ROUNDOFF_ATOL)
        Rd = Rotation.random(random_state=100 + i).as_matrix()
        Wd = rng.normal(size=3)
        W = R.T @ Rd @ Wd  # the desired angular velocity seen in the body frame
        np.testing.assert_allclose(rate_error(R, W, Rd, Wd), 0.0, atol=1e-14)


def test_attitude_error_of_a_small_roll_by_hand():
    """R = Rd Rx(0.1): e_R = 1/2 vee(Rx - Rx^T) = (sin 0.1, 0, 0) = (0.0998334166468, 0, 0)."""
    Rd = rotation_matrix(0.2, -0.3, 1.0)
    R = Rd @ rotation_matrix(0.1, 0.0, 0.0)
    np.testing.assert_allclose(
        attitude_error(R, Rd), [0.0998334166468282, 0.0, 0.0], rtol=0, atol=1e-15
    )


def test_attitude_error_is_sine_of_the_angle_about_the_body_axis():
    """R = Rd exp(theta hat(n)): Rd^T R - R^T Rd = 2 sin(theta) hat(n), so e_R = sin(theta) n."""
    rng = np.random.default_rng(3)
    for i in range(10):
        Rd = Rotation.random(random_state=i).as_matrix()
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        theta = rng.uniform(-3.0, 3.0)
        R = Rd @ Rotation.from_rotvec(theta * n).as_matrix()
        np.testing.assert_allclose(
            attitude_error(R, Rd), math.sin(theta) * n, rtol=0, atol=GEOMETRIC_SO3_ROUNDOFF_ATOL
        )


# ------------------------------------------------------------------ against udaan

udaan_att = pytest.importorskip("udaan.control.quadrotor")
udaan_manif = pytest.importorskip("udaan.manif")


def test_desired_rotation_equals_udaans_two_vector_frame():
    rng = np.random.default_rng(4)
    for _ in range(20):
        b3 = rng.normal(size=3) + np.array([0.0, 0.0, 2.0])
        b3 /= np.linalg.norm(b3)
        psi = rng.uniform(-math.pi, math.pi)
        theirs = np.asarray(
            udaan_manif.SO3.from_two_vectors(b3, np.array([math.cos(psi), math.sin(psi), 0.0]))
        )
        ours = desired_rotation(b3, psi)
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=GEOMETRIC_SO3_ROUNDOFF_ATOL)
        np.testing.assert_allclose(ours.T @ ours, np.eye(3), atol=GEOMETRIC_SO3_ROUNDOFF_ATOL)


@pytest.mark.parametrize("feedforward", [False, True])
@pytest.mark.parametrize("inertia", [(0.03, 0.03, 0.04), (0.01, 0.02, 0.05)])
def test_moments_equal_udaans_so3_controller(feedforward, inertia):
    """Random R, W, thrust vectors (and Wd, Wd_dot) with psi_d = 0: udaan's heading."""
    j = np.array(inertia)
    params = Params(Ix=j[0], Iy=j[1], Iz=j[2])
    kr, kw = np.array([12.0, 9.0, 4.0]), np.array([1.2, 1.0, 0.8])
    theirs = udaan_att.GeometricAttitudeController(inertia=np.diag(j))
    theirs._gains.kp, theirs._gains.kd = kr, kw
    veh, lim = packed_vehicle(params, Limits(moment_max=1e9))
    rng = np.random.default_rng(5)
    for i in range(20):
        R = Rotation.random(random_state=i).as_matrix()
        W = rng.normal(0.0, 2.0, 3)
        force = rng.normal(0.0, 5.0, 3) + np.array([0.0, 0.0, 20.0])
        Wd = rng.normal(0.0, 1.0, 3) if feedforward else np.zeros(3)
        Wd_dot = rng.normal(0.0, 5.0, 3) if feedforward else np.zeros(3)
        desired = (None, udaan_manif.TSO3(Wd), Wd_dot) if feedforward else None
        f_theirs, m_theirs = theirs.compute(
            0.0, (udaan_manif.SO3(R), udaan_manif.TSO3(W)), force, desired_att=desired
        )
        Rd = desired_rotation(force / np.linalg.norm(force), 0.0)
        a = so3_angular_acceleration(R, W, Rd, Wd, Wd_dot, kr, kw, j)
        u = np.empty(4)
        attitude_moments(veh, lim, a[0], a[1], a[2], W[0], W[1], W[2], 0.0, u)
        np.testing.assert_allclose(params.L * u[1:], m_theirs, rtol=0, atol=GEOMETRIC_UDAAN_ATOL)
        assert float(force @ R[:, 2]) == pytest.approx(f_theirs, abs=GEOMETRIC_UDAAN_ATOL)


def test_controller_command_equals_udaan_on_a_measurement():
    """The whole SO(3) step of the controller: Euler rates in, udaan's f and M / L out."""
    ctrl = GeometricController(attitude_law="so3", desired_rates="zero", limits=limits_for(P, 10.0,
                               math.radians(80.0), 1e9))  # fmt: skip
    theirs = udaan_att.GeometricAttitudeController(inertia=np.diag(J))
    theirs._gains.kp, theirs._gains.kd = KR, KW
    ref = ReferencePoint((0.3, -0.2, 3.0), (0.0, 0.0, 0.0), (0.5, 0.2, 0.0), 0.0, 0.0, 0.0)
    rng = np.random.default_rng(6)
    for _ in range(10):
        y = np.zeros(16)
        y[0:3] = (0.0, 0.0, 3.0)
        y[3:5] = rng.uniform(-0.5, 0.5, 2)
        y[5] = rng.uniform(-math.pi, math.pi)
        y[11:14] = rng.normal(0.0, 1.0, 3)  # Euler-angle rates, as the measurement holds them
        ctrl.reset()
        u = ctrl.update(0.0, y, ref)
        R = rotation_matrix(y[3], y[4], y[5])
        W = np.array(body_rates(y[3], y[4], y[11], y[12], y[13]))
        f, m = theirs.compute(
            0.0, (udaan_manif.SO3(R), udaan_manif.TSO3(W)), ctrl.loop.force.copy()
        )
        np.testing.assert_allclose(u, [f, *(m / P.L)], rtol=0, atol=GEOMETRIC_UDAAN_ATOL)


# ------------------------------------------------------------------ controller


def test_attitude_law_follows_the_plant_unless_chosen():
    assert GeometricController().law == "euler"
    assert GeometricController(plant_attitude="rigid-body").law == "so3"
    assert GeometricController(plant_attitude="rigid-body", attitude_law="euler").law == "euler"
    assert GeometricController(attitude_law="so3").law == "so3"


def test_hover_equilibrium_of_the_so3_law():
    """At exact hover (load hanging still): the hover thrust (M + m) g and no moment."""
    ctrl = GeometricController(attitude_law="so3")
    y = np.zeros(16)
    y[2] = 3.0
    hover = ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
    for k in range(30):
        u = ctrl.update(k * ctrl.inner_period, y, hover)
    np.testing.assert_allclose(u, [P.hover_thrust, 0.0, 0.0, 0.0], atol=1e-12)


def test_so3_and_euler_laws_share_their_linearisation_at_hover():
    """Small attitude and rate errors (eps = 1e-4): the default SO(3) gains command the
    Euler PD loop's angular accelerations to first order (they differ by O(eps^2))."""
    eps = 1e-4
    rng = np.random.default_rng(8)
    ref = ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
    for _ in range(5):
        y = np.zeros(16)
        y[2] = 3.0
        y[3:6] = rng.uniform(-eps, eps, 3)
        y[11:14] = rng.uniform(-eps, eps, 3)
        out = {}
        for law in ("euler", "so3"):
            ctrl = GeometricController(attitude_law=law)
            ctrl.update(0.0, y, ref)
            out[law] = ctrl.outputs[3:6].copy()
        scale = np.abs(out["euler"]).max()
        np.testing.assert_allclose(out["so3"], out["euler"], rtol=0,
                                   atol=GEOMETRIC_SO3_LINEARISATION_RTOL * scale)  # fmt: skip


def test_reset_repeats_a_noisy_run_bit_for_bit():
    """The controller contract (control/interface.py) with the SO(3) law: finite, 4 values,
    and ``reset`` forgets the yaw history and the feed-forward."""
    ctrl = GeometricController(attitude_law="so3")
    ref = ReferencePoint((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)

    def run():
        rng = np.random.default_rng(7)
        ctrl.reset()
        out = []
        for k in range(300):
            y = rng.normal(0.0, 0.01, 16)
            y[2] += 3.0
            r = ref._replace(
                position=(0.1 * math.sin(0.01 * k), 0.0, 3.0), yaw=0.3 * math.sin(k * 1e-3)
            )
            out.append(np.asarray(ctrl.update(k * ctrl.inner_period, y, r), dtype=float))
        return np.array(out)

    first = run()
    assert first.shape == (300, 4) and np.isfinite(first).all()
    np.testing.assert_array_equal(run(), first)


def test_gains_table_reports_the_equivalent_pd_gains():
    g = GeometricController(attitude_law="so3").gains()
    np.testing.assert_allclose(g[3:6], [[400.0, 0.0, 40.0], [400.0, 0.0, 40.0], [100.0, 0.0, 20.0]])
    assert np.isnan(g[:3]).all() and np.isnan(g[6:]).all()


def test_heading_rates_at_hover_are_the_yaw_references_derivatives():
    """b3d = e3: Rd = Rz(psi_d), so Wd = (0, 0, psi_d') and Wd_dot = (0, 0, psi_d'').

    On the helix's psi_d = cos t: the backward differences against -sin and -cos at
    their centre times t - h/2 and t - h.
    """
    ctrl = GeometricController(attitude_law="so3")
    helix, h, e3 = Helix(), ctrl.inner_period, np.array([0.0, 0.0, 1.0])
    for k in range(1500):
        t = k * h
        wd, wd_dot = ctrl.desired_rates_of(e3, helix.reference(t).yaw)
    np.testing.assert_allclose(wd, [0.0, 0.0, -math.sin(t - h / 2)], rtol=0,
                               atol=GEOMETRIC_SO3_HEADING_RATE_ATOL)  # fmt: skip
    np.testing.assert_allclose(wd_dot, [0.0, 0.0, -math.cos(t - h)], rtol=0,
                               atol=GEOMETRIC_SO3_HEADING_RATE_ATOL)  # fmt: skip
    ctrl.reset()
    zero = GeometricController(attitude_law="so3", desired_rates="zero")
    for k in range(3):
        assert not any(a.any() for a in zero.desired_rates_of(e3, math.cos(k * h)))


def test_bad_options():
    with pytest.raises(ConfigError, match="attitude_law must be one of auto, euler, so3"):
        GeometricController(attitude_law="quaternion")
    with pytest.raises(ConfigError, match="plant_attitude must be one of paper, rigid-body"):
        GeometricController(plant_attitude="euler")
    with pytest.raises(ConfigError, match="desired_rates must be one of heading, zero"):
        GeometricController(desired_rates="flat")
    with pytest.raises(ConfigError, match="allowed: kR, kW"):
        GeometricController(so3_gains={"kr": [1, 1, 1]})
    with pytest.raises(ConfigError, match="finite and > 0"):
        GeometricController(so3_gains={"kR": [1, 1, -1], "kW": [1, 1, 1]})
    with pytest.raises(ConfigError, match=r"needs attitude gains kp, kd > 0"):
        GeometricController(attitude=AttitudeGains(roll=(0.0, 0.0)), attitude_law="so3")
    with pytest.raises(ConfigError, match="3 components"):
        SO3Gains(kR=(1.0, 1.0), kW=(1.0, 1.0, 1.0))  # type: ignore[arg-type]


def test_bad_option_through_a_scenario_file_names_it(monkeypatch):
    monkeypatch.setenv("SLUNGLOAD_ALLOW_PYTHON_CONTROLLERS", "*")  # the file names a class
    scenario = slungload.load_scenario(
        "paper",
        overrides={
            "duration": 0.01,
            "controller": {
                "kind": "python",
                "class": "slungload.control.geometric:GeometricController",
                "options": {"attitude_law": "quaternion"},
            },
        },
    )
    with pytest.raises(ConfigError, match="attitude_law must be one of auto, euler, so3, got"):
        slungload.simulate(scenario)


# ------------------------------------------------------------------ closed loop


class _HoldUpright:
    """The SO(3) law holding Rd = I with the hover thrust: the attitude loop alone.

    The cable is fixed at the centre of mass, so the attitude is decoupled from the
    translation and the load: on the rigid-body plant a roll step is Euler's
    equation about x alone, ``Ix phi'' = -kR sin(phi) - kW phi'``.
    """

    inner_period = 0.001

    def __init__(self, kr: np.ndarray, kw: np.ndarray) -> None:
        self.kr, self.kw = kr, kw
        self.veh, self.lim = packed_vehicle(P, limits_for(P, moment_max=100.0))

    def reset(self) -> None:
        pass

    def update(self, t, y, reference):
        R = rotation_matrix(y[3], y[4], y[5])
        W = np.array(body_rates(y[3], y[4], y[11], y[12], y[13]))
        zero = np.zeros(3)
        a = so3_angular_acceleration(R, W, np.eye(3), zero, zero, self.kr, self.kw, J)
        u = np.empty(4)
        u[0] = P.hover_thrust
        attitude_moments(self.veh, self.lim, a[0], a[1], a[2], W[0], W[1], W[2], 0.0, u)
        return u


def test_roll_step_decays_at_the_linearised_rate_on_the_rigid_body_plant():
    """60 deg roll step, wn = 20 rad/s, zeta = 0.5: successive |phi| peaks decay as exp(-s t).

    ``s`` and the half period from the eigenvalues ``z`` of the sampled linear loop
    (ZOH of ``Ix phi'' = M`` at 1 ms, ``M = -kR phi - kW phi'``): ``s = -ln|z| / h``,
    ``wd = arg z / h``. The moment limit is lifted (kR sin 60 deg = 10 N m).
    """
    wn, zeta = 20.0, 0.5
    kr, kw = J * wn**2, J * 2.0 * zeta * wn
    scenario = slungload.load_scenario(
        "paper",
        overrides={
            "duration": 1.0,
            "plant": {"attitude": "rigid-body"},
            "trajectory": {"kind": "hover", "position": [0.0, 0.0, 3.0]},
            "initial": {"z": 3.0, "phi_deg": 60.0},
        },
    )
    result = slungload.simulate(scenario, controller=_HoldUpright(kr, kw))
    assert result.status.value == "completed"
    labels = list(result.labels)
    t, phi = result.t, result.data[:, labels.index("phi")]
    assert np.abs(result.data[:, labels.index("theta")]).max() < 1e-12  # one axis only
    h = 0.001
    a_d, b_d = zoh(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0 / P.Ix]]), h)
    z = np.linalg.eigvals(a_d - b_d @ np.array([[kr[0], kw[0]]]))
    rate, half_period = -math.log(abs(z[0])) / h, math.pi / abs(np.angle(z[0]) / h)
    mag = np.abs(phi)
    peaks = [k for k in range(1, len(mag) - 1) if mag[k - 1] <= mag[k] > mag[k + 1]]
    # from the second peak on (|phi| < 1.5 deg: sin phi = phi to 1e-4)
    first, last = peaks[1], peaks[4]
    assert math.degrees(mag[first]) < 1.5
    measured = -math.log(mag[last] / mag[first]) / (t[last] - t[first])
    assert measured == pytest.approx(rate, rel=GEOMETRIC_SO3_DECAY_RTOL)
    assert t[last] - t[first] == pytest.approx(3 * half_period, abs=h)
    assert np.sign(phi[peaks[1]]) == -np.sign(phi[peaks[2]])  # underdamped: it alternates


@pytest.mark.slow
def test_helix_on_the_rigid_body_plant_no_worse_than_the_euler_loop():
    """The paper's 60 s helix on attitude = "rigid-body": SO(3) law against the Euler loop.

    Both complete; the SO(3) law's 3-D position RMSE, peak cable tilt and steady
    swing are no worse (docs/controllers/geometric.md has every figure, including
    the two where it is worse: the peak of alpha and the y RMSE).
    """
    scenario = slungload.load_scenario("paper", overrides={"plant": {"attitude": "rigid-body"}})
    figures = {}
    for law in ("euler", "so3"):
        ctrl = GeometricController.from_scenario(scenario, plant_attitude="rigid-body",
                                                 attitude_law=law)  # fmt: skip
        assert ctrl.law == law
        result = slungload.simulate(scenario, controller=ctrl)
        assert result.status.value == "completed"
        labels, d = list(result.labels), result.data

        def col(name, labels=labels, d=d):
            return d[:, labels.index(name)]

        err = np.column_stack([col(f"{a}_ref") - col(a) for a in "xyz"])
        tilt = np.arccos(np.cos(col("alpha")) * np.cos(col("beta")))
        sm = result.metrics["swing"]
        figures[law] = {
            "rmse": float(np.sqrt(np.mean(np.sum(err**2, axis=1)))),
            "tilt_peak": float(tilt.max()),
            "steady": max(sm["alpha"]["steady"], sm["beta"]["steady"]),
        }
    for key in ("rmse", "tilt_peak", "steady"):
        assert figures["so3"][key] <= figures["euler"][key], (key, figures)
