"""PyFlyt driver: an ``Aviary`` of QuadX drones in flight mode 7 (its position cascade).

PyFlyt flies a Crazyflie 2.x (``cf2x``, about 0.03 kg) in PyBullet as shipped, not the
paper's frame: its PID cascade is tuned for that drone. Rigid body, no load, PyBullet's
semi-implicit Euler at its fixed 240 Hz, float64, the controller at its default 120 Hz;
one ``Aviary.step`` advances one control period (1/120 s, two physics steps), so its
env step is 8.3 ms, not 10 ms. Mode 7 takes (x, y, yaw, z) and no feed-forward, so
it lags a moving reference. Batched: ``n`` drones in the one PyBullet world (PyFlyt's
multi-agent form; collisions between them checked), each on its own copy of the helix
3 m from its neighbours. See ``_serve.py``.
"""

from __future__ import annotations

import time

import numpy as np
from _serve import ErrorScore, helix, serve
from PyFlyt.core import Aviary

CONTROL_HZ = 120  # PyFlyt's default QuadX control rate
SPACING = 3.0  # m between the helices of the batched drones


def setpoint(t, offset=(0.0, 0.0)):
    pos, _, _, yaw, _ = helix(t)
    return np.array([pos[0] + offset[0], pos[1] + offset[1], yaw, pos[2]])


def make(n):
    side = int(np.ceil(np.sqrt(n)))
    offsets = np.array([(SPACING * (i % side), SPACING * (i // side)) for i in range(n)])
    start = np.zeros((n, 3))
    start[:, :2] = offsets
    env = Aviary(start_pos=start, start_orn=np.zeros((n, 3)), drone_type="quadx")
    env.set_mode(7)
    return env, offsets


def single(duration):
    env, _ = make(1)
    steps = round(duration * CONTROL_HZ)
    score = ErrorScore()
    t0 = time.perf_counter()
    for k in range(steps):
        env.set_setpoint(0, setpoint(k / CONTROL_HZ))
        env.step()
        score.add((k + 1) / CONTROL_HZ, env.state(0)[3])
    wall = time.perf_counter() - t0
    env.disconnect()
    return {
        "wall": wall,
        "sim_time": steps / CONTROL_HZ,
        "rms_error": score.rms(),
        "notes": "Crazyflie as shipped, no load, PyBullet 240 Hz, control 120 Hz, float64",
    }


def batched(n, steps):
    env, offsets = make(n)
    sps = [np.array([setpoint(k / CONTROL_HZ, offsets[i]) for i in range(n)]) for k in range(steps)]
    t0 = time.perf_counter()
    for sp in sps:
        env.set_all_setpoints(sp)
        env.step()
        obs = np.array([env.state(i)[3] for i in range(n)])  # what an env hands back
    wall = time.perf_counter() - t0
    env.disconnect()
    assert np.isfinite(obs).all()
    return {
        "wall": wall,
        "env_steps": n * steps,
        "env_step_seconds": 1.0 / CONTROL_HZ,
        "physics_per_env_step": "2 PyBullet steps at 240 Hz",
        "notes": f"{n} drones in one PyBullet world",
    }


if __name__ == "__main__":
    serve({"single": single, "batched": batched})
