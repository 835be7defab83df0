"""The higher-fidelity plant against MuJoCo: rigid-body attitude, and a throw-and-catch.

Rigid body: MuJoCo's free body with principal inertias, driven by body-frame torques
through three site actuators (a site transmission applies its gear wrench in the
site's frame, recomputed at every RK4 stage), and our plant with
``attitude = "rigid-body"`` and ``U2..U4`` = torque / L; both RK4 at 1 ms, torques
held over each step. Gravity off: translation plays no part.

Throw-and-catch: two free bodies (UAV, point load) joined by a spatial tendon
``limited`` to ``[0, l]``: slack and taut emerge from MuJoCo's one-sided limit
constraint, nothing switches. Our plant runs the hybrid cable. MuJoCo's limit is
soft (stated in ``tests/tolerances.py``); its restitution is measured here by a
head-on snap and given to our model, the one free parameter of the comparison.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from slungload.model import Params
from slungload.model.cable import CableParams
from slungload.model.plant import EVENT_SNAP, ILOAD, TAUT, PlantOptions, plant_state, plant_step
from tests.tolerances import (
    CATCH_MUJOCO_EVENT_ATOL,
    CATCH_MUJOCO_POSITION_ATOL,
    RIGID_BODY_MUJOCO_ATOL,
)

mujoco = pytest.importorskip("mujoco")

DT = 1e-3  # s, our plant step

# ------------------------------------------------------------------ rigid body


def _rigid_mjcf(p: Params) -> str:
    return f"""
<mujoco>
  <option timestep="{DT!r}" integrator="RK4" gravity="0 0 0"><flag contact="disable"/></option>
  <worldbody>
    <body name="uav">
      <freejoint/>
      <inertial pos="0 0 0" mass="{p.M!r}" diaginertia="{p.Ix!r} {p.Iy!r} {p.Iz!r}"/>
      <site name="com"/>
    </body>
  </worldbody>
  <actuator>
    <general site="com" gear="0 0 0 1 0 0"/>
    <general site="com" gear="0 0 0 0 1 0"/>
    <general site="com" gear="0 0 0 0 0 1"/>
  </actuator>
</mujoco>
"""


def _torque(t: float) -> np.ndarray:
    """Body-frame torque, N m."""
    return np.array(
        [
            0.01 * math.sin(1.3 * t),
            0.012 * math.cos(0.9 * t) - 0.004,
            0.008 * math.sin(2.1 * t + 0.5),
        ]
    )


@pytest.mark.parametrize(
    "p", [Params(), Params(Ix=0.021, Iy=0.033, Iz=0.047)], ids=["table1", "asymmetric"]
)
def test_rigid_body_attitude_matches_mujoco_free_body(p):
    model = mujoco.MjModel.from_xml_string(_rigid_mjcf(p))
    data = mujoco.MjData(model)
    euler0 = np.array([0.2, -0.3, 0.4])  # phi, theta, psi
    rate0 = np.array([0.5, -0.4, 0.8])  # p, q, r
    data.qpos[3:7] = Rotation.from_euler("ZYX", euler0[::-1]).as_quat(scalar_first=True)
    data.qvel[3:6] = rate0  # free joint: angular velocity in the body frame
    x = np.zeros(16)
    x[3:6], x[11:14] = euler0, rate0
    s, mode = plant_state(x, p)
    pk = PlantOptions(attitude="rigid-body").packed(p)
    ev, ext = np.zeros((1, 4)), np.zeros(9)
    worst_angle = worst_rate = 0.0
    for k in range(5000):  # 5 s
        torque = _torque(k * DT)
        data.ctrl[:] = torque
        mujoco.mj_step(model, data)
        mode, _ = plant_step(pk, mode, np.r_[0.0, torque / p.L], ext, s, k * DT, DT, ev)
        ours = Rotation.from_euler("ZYX", [s[5], s[4], s[3]])
        theirs = Rotation.from_quat(data.qpos[3:7], scalar_first=True)
        worst_angle = max(worst_angle, (ours.inv() * theirs).magnitude())
        worst_rate = max(worst_rate, np.max(np.abs(data.qvel[3:6] - s[11:14])))
    assert worst_angle < RIGID_BODY_MUJOCO_ATOL  # rad
    assert worst_rate < RIGID_BODY_MUJOCO_ATOL  # rad/s
    assert abs(s[5] - euler0[2]) > 1.0  # the body really turned


# ------------------------------------------------------------------ throw and catch

MJ_STEP = 5e-5  # s
SOFTNESS = {"solreflimit": "1e-4 3", "solimplimit": "0.99 0.99 0.001"}
DURATION = 2.0  # s
MERGE = 0.01  # s: taut spells split by bounces shorter than this count as one


def _catch_mjcf(p: Params, gravity: float) -> str:
    soft = " ".join(f'{k}="{v}"' for k, v in SOFTNESS.items())
    return f"""
<mujoco>
  <option timestep="{MJ_STEP!r}" integrator="RK4" gravity="0 0 {-gravity!r}">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="uav">
      <freejoint/>
      <inertial pos="0 0 0" mass="{p.M!r}" diaginertia="{p.Ix!r} {p.Iy!r} {p.Iz!r}"/>
      <site name="uav"/>
    </body>
    <body name="load">
      <freejoint/>
      <inertial pos="0 0 0" mass="{p.m!r}" diaginertia="1e-6 1e-6 1e-6"/>
      <site name="load"/>
    </body>
  </worldbody>
  <tendon>
    <spatial limited="true" range="0 {p.l!r}" {soft}>
      <site site="uav"/><site site="load"/>
    </spatial>
  </tendon>
</mujoco>
"""


def _mujoco_run(p, gravity, r0, v0, rl0, vl0, force_z, duration):
    """Load positions every DT, and whether the tendon is at its limit, from MuJoCo."""
    model = mujoco.MjModel.from_xml_string(_catch_mjcf(p, gravity))
    data = mujoco.MjData(model)
    data.qpos[0:3], data.qpos[3] = r0, 1.0
    data.qpos[7:10], data.qpos[10] = rl0, 1.0
    data.qvel[0:3], data.qvel[6:9] = v0, vl0
    mujoco.mj_forward(model, data)
    uav, load = model.body("uav").id, model.body("load").id
    sub = round(DT / MJ_STEP)
    pos, taut = [], []
    for k in range(round(duration / MJ_STEP)):
        data.xfrc_applied[uav, 2] = force_z
        mujoco.mj_step(model, data)
        if (k + 1) % sub == 0:
            pos.append(data.xipos[load].copy())
            taut.append(data.ten_length[0] >= p.l)
    return np.array(pos), np.array(taut), data


def _mujoco_restitution(p: Params) -> float:
    """Restitution of MuJoCo's soft limit: a head-on snap at 1 m/s without gravity."""
    _, _, data = _mujoco_run(p, 0.0, (0, 0, 0), (0, 0, 0), (0, 0, -0.2), (0, 0, -1.0), 0.0, 0.3)
    return float(data.qvel[8] - data.qvel[2])  # separation speed after / before (1 m/s)


def _edges(taut: np.ndarray) -> np.ndarray:
    """Times (s) where the cable becomes taut (+) or slack (-), bounces merged."""
    t = (np.arange(taut.size) + 1) * DT
    on = taut.copy()
    change = np.flatnonzero(np.diff(on.astype(int))) + 1
    # fill slack gaps shorter than MERGE between two taut spells
    for a, b in itertools.pairwise(change):
        if not on[a] and b - a < MERGE / DT:
            on[a:b] = True
    change = np.flatnonzero(np.diff(on.astype(int))) + 1
    return np.where(on[change], 1, -1) * t[change]


def test_throw_and_catch_matches_mujoco_tendon():
    p = Params()
    e = _mujoco_restitution(p)
    assert 0.0 < e < 0.05
    force_z = p.M * p.g + 1.0  # the UAV's thrust, N: it climbs slowly alone
    r0, v0 = np.array([0.0, 0.0, 2.0]), np.array([0.2, 0.0, 0.0])
    rl0 = r0 + np.array([0.0, 0.05, -0.1])  # load thrown from 11 cm away, cable slack
    vl0 = v0 + np.array([1.2, 0.6, 2.0])
    mj_pos, mj_taut, _ = _mujoco_run(p, p.g, r0, v0, rl0, vl0, force_z, DURATION)

    x = np.zeros(16)
    x[0:3], x[8:11] = r0, v0
    s, mode = plant_state(x, p, load=(rl0, vl0))
    pk = PlantOptions(cable=CableParams(restitution=e)).packed(p)
    ev, u, ext = np.zeros((8, 4)), np.zeros(4), np.array([0.0, 0.0, force_z, 0, 0, 0, 0, 0, 0])
    pos, taut = [], []
    for k in range(round(DURATION / DT)):
        mode, n = plant_step(pk, mode, u, ext, s, k * DT, DT, ev)
        pos.append(s[ILOAD : ILOAD + 3].copy())
        # a snap that bounces (e > 0) is taut for an instant: MuJoCo's soft one for ~2 ms
        taut.append(mode == TAUT or bool(np.any(ev[:n, 1] == EVENT_SNAP)))
    pos = np.array(pos)

    error = np.linalg.norm(pos - mj_pos, axis=1)
    assert error.max() < CATCH_MUJOCO_POSITION_ATOL
    ours, theirs = _edges(np.array(taut)), _edges(mj_taut)
    assert ours.size == theirs.size >= 5  # catch, release, catch, release, catch
    np.testing.assert_array_equal(np.sign(ours), np.sign(theirs))
    np.testing.assert_allclose(np.abs(ours), np.abs(theirs), rtol=0, atol=CATCH_MUJOCO_EVENT_ATOL)
