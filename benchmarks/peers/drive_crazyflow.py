"""crazyflow driver: ``Sim`` with its onboard Mellinger state controller on the helix.

crazyflow simulates a Crazyflie 2.1 (``cf21B_500``, about 0.03 kg, its firmware's
Mellinger controller) as shipped, not the paper's 2 kg frame: its controller is tuned
for that drone only. Rigid body, no load, first-principles dynamics, explicit Euler at
its default 500 Hz, JAX (jitted, XLA on CPU, float32 unless ``JAX_ENABLE_X64`` is set).
One env step of 10 ms is ``state_control`` then ``step(5)``: five physics steps, the
state controller at 100 Hz and the attitude controller at 500 Hz inside them. Single:
one world stepped from Python, the position read back every 10 ms (as an env does).
Batched: ``n_worlds = n``, one drone each, the same calls. See ``_serve.py``.
"""

from __future__ import annotations

import time

import jax
import numpy as np
from _serve import ErrorScore, helix, serve
from crazyflow.sim import Sim

FREQ = 500  # Hz, crazyflow's default physics rate
ENV_STEP = 0.01  # s
PHYSICS_PER_ENV_STEP = round(FREQ * ENV_STEP)


def setpoint(t):
    pos, vel, acc, yaw, yaw_rate = helix(t)
    quat = (0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2))  # xyzw, only its yaw is used
    return np.array([*pos, *vel, *acc, *quat, 0.0, 0.0, yaw_rate], dtype=np.float32)


def make(n):
    sim = Sim(n_worlds=n, n_drones=1, control="state", freq=FREQ, state_freq=100)
    # at rest on the helix's first point: fed the 3.2 m step from the origin, the
    # Crazyflie's controller flips it (it is tuned for small steps of a 0.03 kg drone)
    pos, _, _, yaw, _ = helix(0.0)
    start = sim.default_data.states.replace(
        pos=jax.numpy.broadcast_to(jax.numpy.asarray(pos), (n, 1, 3)),
        quat=jax.numpy.broadcast_to(
            jax.numpy.asarray([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)]), (n, 1, 4)
        ),
    )
    sim.default_data = sim.default_data.replace(states=start)
    sim.reset()
    return sim


def single(duration):
    sim = make(1)
    cmds = [setpoint(k * ENV_STEP).reshape(1, 1, 16) for k in range(round(duration / ENV_STEP))]
    sim.state_control(cmds[0])  # compile the step before timing
    sim.step(PHYSICS_PER_ENV_STEP)
    sim.reset()
    score = ErrorScore()
    t0 = time.perf_counter()
    for k, cmd in enumerate(cmds):
        sim.state_control(cmd)
        sim.step(PHYSICS_PER_ENV_STEP)
        score.add((k + 1) * ENV_STEP, np.asarray(sim.data.states.pos[0, 0]))
    wall = time.perf_counter() - t0
    return {
        "wall": wall,
        "sim_time": len(cmds) * ENV_STEP,
        "rms_error": score.rms(),
        "notes": f"Crazyflie as shipped, no load, Euler {FREQ} Hz, "
        f"{'float64' if jax.config.jax_enable_x64 else 'float32'} JAX",
    }


def batched(n, steps):
    sim = make(n)
    cmds = [np.broadcast_to(setpoint(k * ENV_STEP), (n, 1, 16)).copy() for k in range(steps)]
    sim.state_control(cmds[0])  # compile
    sim.step(PHYSICS_PER_ENV_STEP)
    jax.block_until_ready(sim.data.states.pos)
    sim.reset()
    t0 = time.perf_counter()
    for cmd in cmds:
        sim.state_control(cmd)
        sim.step(PHYSICS_PER_ENV_STEP)
        obs = np.asarray(sim.data.states.pos)  # what an env hands back each step
    wall = time.perf_counter() - t0
    assert np.isfinite(obs).all()
    return {
        "wall": wall,
        "env_steps": n * steps,
        "physics_per_env_step": f"{PHYSICS_PER_ENV_STEP} Euler steps at {FREQ} Hz",
        "notes": f"n_worlds={n}, jax {jax.__version__} CPU",
    }


if __name__ == "__main__":
    serve({"single": single, "batched": batched})
