"""udaan driver: ``QuadrotorCsPayloadBase`` with its own payload controller on the helix.

udaan's plant: rigid quadrotor on SO(3) and a point-mass load on a rigid cable (S^2),
float64 numpy, zero-order-hold Euler substeps (200 Hz control, 4 substeps = 800 Hz).
Its controller: Sreenath, Lee and Kumar's payload-position and cable-attitude law,
into Lee's geometric attitude controller. The plant gets the paper's Table 1 values;
the attitude gains are scaled by the inertia ratio (the defaults are for a 0.0023 kg m^2
frame) so that the attitude loop keeps the bandwidth udaan tunes it for. udaan tracks
no yaw here (its b1d is fixed). See ``_serve.py`` for the protocol.
"""

from __future__ import annotations

import time

import numpy as np
from _serve import (
    CABLE,
    GRAVITY,
    INERTIA,
    LOAD_MASS,
    UAV_MASS,
    ErrorScore,
    helix,
    serve,
)
from udaan.core import defaults
from udaan.models.quadrotor_cspayload import QuadrotorCsPayloadBase


def payload_setpoint(t):
    # the load hangs one cable length below the UAV, which is to fly the helix
    pos, vel, acc, _, _ = helix(t)
    return np.array([pos[0], pos[1], pos[2] - CABLE]), np.array(vel), np.array(acc)


def build():
    model = QuadrotorCsPayloadBase()
    J = np.diag(INERTIA)
    model.mass, model.inertia = UAV_MASS, J
    model.payload_mass, model.cable_length = LOAD_MASS, CABLE
    model._max_thrust = 2.0 * (UAV_MASS + LOAD_MASS) * GRAVITY  # the paper's limit
    ratio = np.diag(J) / np.diag(defaults.DEFAULT_QUAD_INERTIA)
    att = model.attitude_controller
    att.inertia = J
    att._gains.kp = defaults.DEFAULT_ATT_KP * ratio
    att._gains.kd = defaults.DEFAULT_ATT_KD * ratio
    pc = model.payload_controller
    pc._quad_mass, pc._payload_mass, pc._cable_length = UAV_MASS, LOAD_MASS, CABLE
    pc._quad_inertia = J
    pc.setpoint = payload_setpoint
    return model


def single(duration):
    model = build()
    score = ErrorScore()
    t0 = time.perf_counter()
    # udaan's own simulate() loop, with the error sampled at each control step
    model.reset(position=np.zeros(3))
    while model.t < duration:
        u = model.payload_controller.compute(model.t, model.state)
        model.step(u)
        score.add(model.t, model.state.position)
    wall = time.perf_counter() - t0
    return {
        "wall": wall,
        "sim_time": model.t,
        "rms_error": score.rms(),
        "notes": "point-mass load, ZOH Euler 800 Hz, control 200 Hz, float64 numpy",
    }


def batched(n, steps):
    raise NotImplementedError(
        "not timed: udaan's batched form is its MuJoCo fleet (one scene, a Python "
        "controller per agent), made for comparing a few agents side by side"
    )


if __name__ == "__main__":
    serve({"single": single, "batched": batched})
