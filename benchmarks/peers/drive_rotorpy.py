"""rotorpy driver: ``Multirotor`` with its ``SE3Control`` on the helix; its batched plant.

rotorpy's plant is a rigid quadrotor with first-order motor lag, rotor drag and
parasitic drag, and no load: the load's mass is lumped into the body (2.0 kg), with
the paper's inertia and arm. Single: float64 numpy, scipy ``solve_ivp`` RK45
(adaptive) over each 10 ms control step. Batched: ``BatchedMultirotor`` with
``BatchedSE3Control`` on torch (float64), needs the ``batched`` extra (torch,
torchdiffeq, roma); its integrator is torchdiffeq's ``rk4`` over each 10 ms step.
The Hummingbird's rotor constants are rescaled so that full rotor speed gives the
paper's 2 (M + m) g of thrust. See ``_serve.py`` for the protocol.
"""

from __future__ import annotations

import copy
import time

import numpy as np
from _serve import ARM, GRAVITY, INERTIA, LOAD_MASS, UAV_MASS, ErrorScore, helix, serve
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
from rotorpy.vehicles.multirotor import Multirotor

STEP = 0.01  # s, control period and integration interval (slungload's outer period)


def paper_params():
    p = copy.deepcopy(hummingbird)
    mass = UAV_MASS + LOAD_MASS
    p["mass"] = mass
    p["Ixx"], p["Iyy"], p["Izz"] = INERTIA
    s = ARM / 0.17
    p["rotor_pos"] = {k: v * s for k, v in p["rotor_pos"].items()}
    # full rotor speed gives 2 (M + m) g, as the paper's thrust limit
    scale = 2.0 * mass * GRAVITY / (4 * p["k_eta"] * p["rotor_speed_max"] ** 2)
    p["k_eta"] *= scale
    p["k_m"] *= scale
    return p


def flat(t):
    pos, vel, acc, yaw, yaw_rate = helix(t)
    zero = np.zeros(3)
    return {
        "x": np.array(pos), "x_dot": np.array(vel), "x_ddot": np.array(acc),
        "x_dddot": zero, "x_ddddot": zero, "yaw": yaw, "yaw_dot": yaw_rate, "yaw_ddot": 0.0,
    }  # fmt: skip


def hover_speed(p):
    return float(np.sqrt(p["mass"] * GRAVITY / (4 * p["k_eta"])))


def single(duration):
    p = paper_params()
    w0 = hover_speed(p)
    state0 = {
        "x": np.zeros(3), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, w0),
    }  # fmt: skip
    vehicle = Multirotor(p, initial_state=state0)
    controller = SE3Control(p)
    score = ErrorScore()
    steps = round(duration / STEP)
    t0 = time.perf_counter()
    # the body of rotorpy.simulate.simulate without sensors, estimator and world checks
    state = copy.deepcopy(state0)
    for k in range(steps):
        t = k * STEP
        state = vehicle.step(state, controller.update(t, state, flat(t)), STEP)
        score.add(t + STEP, state["x"])
    wall = time.perf_counter() - t0
    return {
        "wall": wall,
        "sim_time": steps * STEP,
        "rms_error": score.rms(),
        "notes": "no load (mass lumped), RK45 adaptive per 10 ms step, control 100 Hz, float64",
    }


def batched(n, steps):
    import torch
    from rotorpy.controllers.quadrotor_control import BatchedSE3Control
    from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams

    device = torch.device("cpu")
    p = paper_params()
    params = BatchedMultirotorParams([p] * n, n, device)
    w0 = hover_speed(p)
    state = {
        "x": torch.zeros(n, 3, dtype=torch.double),
        "v": torch.zeros(n, 3, dtype=torch.double),
        "q": torch.tensor([[0.0, 0.0, 0.0, 1.0]] * n, dtype=torch.double),
        "w": torch.zeros(n, 3, dtype=torch.double),
        "wind": torch.zeros(n, 3, dtype=torch.double),
        "rotor_speeds": torch.full((n, 4), w0, dtype=torch.double),
    }
    vehicle = BatchedMultirotor(params, n, state, device, integrator="rk4")
    controller = BatchedSE3Control(params, n, device)
    idx = torch.arange(n)

    def flat_batch(t):
        f = flat(t)
        return {
            k: (torch.tensor(np.tile(v, (n, 1)), dtype=torch.double) if np.ndim(v)
                else torch.full((n,), float(v), dtype=torch.double))
            for k, v in f.items()
        }  # fmt: skip

    refs = [flat_batch(k * STEP) for k in range(steps)]  # outside the timing
    # one warm-up step (torch's first-call setup), not timed
    state = vehicle.step(state, controller.update(0.0, state, refs[0], idx), STEP, idx)
    t0 = time.perf_counter()
    for k in range(steps):
        state = vehicle.step(state, controller.update(k * STEP, state, refs[k], idx), STEP, idx)
    wall = time.perf_counter() - t0
    return {
        "wall": wall,
        "env_steps": n * steps,
        "physics_per_env_step": "1 rk4 step (torchdiffeq) per 10 ms",
        "notes": f"BatchedMultirotor + BatchedSE3Control, torch {torch.__version__} float64 CPU, "
        f"{torch.get_num_threads()} threads",
    }


if __name__ == "__main__":
    serve({"single": single, "batched": batched})
