"""The plant against MuJoCo: the same UAV and load as a multibody system, driven open loop.

MuJoCo model: a free rigid body (the UAV: Table 1 mass and inertia) and a child
body (the load) on a ball joint at the UAV's centre of mass, its mass ``m`` at
distance ``l`` from the joint. Contacts are off, gravity is ``-g e_z``, the
integrator is RK4. A world-frame force acts at the UAV's centre of mass through
``xfrc_applied``; ours gets the same force as ``force_uav`` with ``U1 = 0``, so
its attitude plays no part. MuJoCo's UAV may even be tilted and spinning: the
cable is attached at its centre of mass, so rotation does not move the masses.

Error budget (the test checks ``MUJOCO_POSITION_ATOL``):

* The load body needs a positive inertia; with ``I = 1e-9 kg m^2`` about its centre
  against the swing inertia ``m l^2 = 0.018 kg m^2`` the swing frequency is off by
  ``I / (2 m l^2) ~ 3e-8`` relative, which moves the load by about
  ``l |alpha| omega t * 3e-8 ~ 1e-7 m`` in 3 s (measured: linear in ``I``,
  1.3e-7 m at 1e-9).
* MuJoCo holds ``xfrc_applied`` over a step; sampling the force at the step's
  midpoint makes that error second order in ``dt``: about 1e-6 m for the sinusoids
  here at ``dt = 1 ms`` (measured 7e-7 m with Table 1, 1.4e-6 m with the lighter
  UAV of the other parameter set; 4x smaller at half the step).
* RK4 at 1 ms and DOP853 at 1e-11 contribute below 1e-8 m.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from slungload.model import (
    Params,
    cable_direction,
    dynamics_with_forces,
    load_position,
    load_velocity,
)
from tests.tolerances import (
    MUJOCO_INITIAL_STATE_ATOL,
    MUJOCO_POSITION_ATOL,
    MUJOCO_REFERENCE_TOL,
)

mujoco = pytest.importorskip("mujoco")

DURATION = 3.0  # s
TIMESTEP = 1e-3  # s, MuJoCo RK4 step
LOAD_INERTIA = 1e-9  # kg m^2, about the load's centre (see the error budget above)

Force = Callable[[float], np.ndarray]


def _mjcf(p: Params) -> str:
    return f"""
<mujoco model="slungload">
  <option timestep="{TIMESTEP!r}" integrator="RK4" gravity="0 0 {-p.g!r}">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="uav">
      <freejoint name="uav"/>
      <inertial pos="0 0 0" mass="{p.M!r}" diaginertia="{p.Ix!r} {p.Iy!r} {p.Iz!r}"/>
      <body name="load">
        <joint name="cable" type="ball" pos="0 0 0"/>
        <inertial pos="0 0 {-p.l!r}" mass="{p.m!r}"
                  diaginertia="{LOAD_INERTIA!r} {LOAD_INERTIA!r} {LOAD_INERTIA!r}"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _swing_rate(x: np.ndarray) -> np.ndarray:
    """d n / dt of the cable direction, from the model's convention n(alpha, beta)."""
    a, b, ad, bd = x[6], x[7], x[14], x[15]
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    return np.array([cb * bd, -ca * cb * ad + sa * sb * bd, sa * cb * ad + ca * sb * bd])


def _run_mujoco(
    p: Params,
    x0: np.ndarray,
    force: Force,
    uav_attitude: Rotation,
    uav_rate_body: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simulate; return times (N,), UAV and load centre positions (N, 3) each."""
    model = mujoco.MjModel.from_xml_string(_mjcf(p))
    data = mujoco.MjData(model)
    uav = model.body("uav").id
    load = model.body("load").id

    # Load orientation: any rotation taking the body's -z (towards the mass) to n;
    # Rx(-alpha) Ry(-beta) does, and leaves no spin about the cable.
    n = cable_direction(x0[6], x0[7])
    load_attitude = Rotation.from_euler("XY", [-x0[6], -x0[7]])
    np.testing.assert_allclose(load_attitude.apply([0.0, 0.0, -1.0]), n, atol=1e-15)
    # Load angular velocity perpendicular to the cable with omega x n = n_dot.
    load_rate = np.cross(n, _swing_rate(x0))
    uav_rate = uav_attitude.apply(uav_rate_body)

    data.qpos[0:3] = x0[0:3]
    data.qpos[3:7] = uav_attitude.as_quat(scalar_first=True)
    data.qpos[7:11] = (uav_attitude.inv() * load_attitude).as_quat(scalar_first=True)
    data.qvel[0:3] = x0[8:11]  # free joint: linear velocity, world frame
    data.qvel[3:6] = uav_rate_body  # free joint: angular velocity, body frame
    data.qvel[6:9] = load_attitude.inv().apply(load_rate - uav_rate)  # ball: child frame
    mujoco.mj_forward(model, data)

    # The MuJoCo state is the model's state: positions and velocities of both masses.
    jac = np.zeros((3, model.nv))
    mujoco.mj_jacBodyCom(model, data, jac, None, load)
    tol = {"rtol": 0.0, "atol": MUJOCO_INITIAL_STATE_ATOL}
    np.testing.assert_allclose(data.xipos[uav], x0[0:3], **tol)
    np.testing.assert_allclose(data.xipos[load], load_position(x0, p), **tol)
    np.testing.assert_allclose(jac @ data.qvel, load_velocity(x0, p), **tol)

    n_steps = round(DURATION / TIMESTEP)
    uav_pos = np.empty((n_steps + 1, 3))
    load_pos = np.empty((n_steps + 1, 3))
    uav_pos[0], load_pos[0] = data.xipos[uav], data.xipos[load]
    for k in range(n_steps):
        # held over the step: sample at its midpoint (second-order accurate)
        data.xfrc_applied[uav, 0:3] = force((k + 0.5) * TIMESTEP)
        mujoco.mj_step(model, data)
        uav_pos[k + 1], load_pos[k + 1] = data.xipos[uav], data.xipos[load]
    return np.arange(n_steps + 1) * TIMESTEP, uav_pos, load_pos


def _run_model(
    p: Params, x0: np.ndarray, force: Force, t: np.ndarray, breaks: tuple[float, ...]
) -> np.ndarray:
    """Our plant with U1 = 0 and the force as ``force_uav``; states at ``t``, (N, 16)."""

    def rhs(time: float, x: np.ndarray) -> np.ndarray:
        return dynamics_with_forces(time, x, np.zeros(4), tuple(force(time)), params=p)

    X = np.empty((t.size, 16))
    x = np.asarray(x0, dtype=float)
    edges = (0.0, *breaks, DURATION)
    for lo, hi in itertools.pairwise(edges):  # restart at discontinuities
        sol = solve_ivp(
            rhs,
            (lo, hi),
            x,
            method="DOP853",
            rtol=MUJOCO_REFERENCE_TOL,
            atol=MUJOCO_REFERENCE_TOL,
            dense_output=True,
        )
        assert sol.success, sol.message
        inside = (t >= lo - 0.5 * TIMESTEP) & (t <= hi + 0.5 * TIMESTEP)
        X[inside] = sol.sol(t[inside]).T
        x = sol.y[:, -1]
    return X


def _profiles(p: Params) -> dict[str, tuple[Force, tuple[float, ...]]]:
    """World-frame force on the UAV (N) as a function of time, and its discontinuities."""
    hover = p.hover_thrust
    step_time = 1.0  # a multiple of TIMESTEP, so MuJoCo switches exactly there too

    def step(t: float) -> np.ndarray:
        return np.array([2.0, 1.0, hover - 2.0]) if t >= step_time else np.array([0, 0, hover])

    return {
        "free-fall": (lambda t: np.zeros(3), ()),
        "constant": (lambda t: np.array([1.0, -0.8, hover + 1.5]), ()),
        "sinusoidal-3-axes": (
            lambda t: np.array(
                [
                    2.0 * math.sin(2 * math.pi * 0.7 * t),
                    1.5 * math.cos(2 * math.pi * 1.1 * t),
                    hover + 3.0 * math.sin(2 * math.pi * 0.5 * t),
                ]
            ),
            (),
        ),
        "step": (step, (step_time,)),
    }


# (alpha, beta, alphad, betad), rad and rad/s
SWINGS = {
    "at-rest": (0.0, 0.0, 0.0, 0.0),
    "small-swing": (0.3, -0.2, 1.0, 0.5),
    "large-swing": (-0.6, 0.4, -1.5, 2.0),
}


def _initial_state(swing: tuple[float, float, float, float]) -> np.ndarray:
    x0 = np.zeros(16)
    x0[0:3] = (0.5, -1.0, 2.0)
    x0[8:11] = (0.2, 0.1, -0.3)
    x0[6], x0[7], x0[14], x0[15] = swing
    return x0


def _check(p: Params, profile: str, swing: str, attitude: Rotation, rate_body) -> None:
    force, breaks = _profiles(p)[profile]
    x0 = _initial_state(SWINGS[swing])
    t, uav_mj, load_mj = _run_mujoco(p, x0, force, attitude, np.asarray(rate_body, float))
    X = _run_model(p, x0, force, t, breaks)
    tol = {"rtol": 0.0, "atol": MUJOCO_POSITION_ATOL}
    np.testing.assert_allclose(uav_mj, X[:, 0:3], err_msg="UAV position", **tol)
    np.testing.assert_allclose(load_mj, load_position(X, p), err_msg="load position", **tol)


@pytest.mark.parametrize("swing", list(SWINGS))
@pytest.mark.parametrize("profile", ["free-fall", "constant", "sinusoidal-3-axes", "step"])
def test_positions_match_mujoco(profile, swing):
    _check(Params(), profile, swing, Rotation.identity(), np.zeros(3))


def test_positions_match_mujoco_with_other_parameters():
    p = Params(M=0.8, m=0.6, l=0.7, Ix=0.01, Iy=0.02, Iz=0.025, g=9.81)
    _check(p, "sinusoidal-3-axes", "large-swing", Rotation.identity(), np.zeros(3))


def test_uav_rotation_does_not_move_the_masses():
    """A tilted, tumbling UAV in MuJoCo: positions still match (cable at the centre of mass)."""
    attitude = Rotation.from_euler("ZYX", [0.7, -0.4, 0.3])
    _check(Params(), "sinusoidal-3-axes", "small-swing", attitude, (1.5, -2.0, 3.0))
