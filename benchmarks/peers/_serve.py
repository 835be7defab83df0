"""What every peer driver shares: the paper's helix and the request loop on stdin.

A driver is started once (its own interpreter, in the peer's virtual environment)
and answers one JSON request a line on stdin with one JSON line on stdout, so that
``bench_peers.py`` can interleave timed runs of every peer in the same rounds while
each stays warm (imported, compiled). Requests::

    {"case": "single", "duration": 60.0}
    {"case": "batched", "n": 64, "steps": 200}

A reply carries ``wall`` (s, the timed part only), what was simulated and the
peer's notes; ``{"error": "..."}`` when the case cannot be run. Only the standard
library and numpy are used here: the drivers run outside slungload's environment.
"""

from __future__ import annotations

import json
import math
import sys
import traceback

# The paper's eq. (20) helix, as slungload's ``paper`` scenario flies it
# (src/slungload/data/paper.toml): x = cos 0.3t, y = sin 0.3t, z = 0.4t + 3, psi = cos t.
RADIUS, OMEGA, CLIMB, Z0, YAW_AMP, YAW_OMEGA = 1.0, 0.3, 0.4, 3.0, 1.0, 1.0
# Table 1 of the paper: UAV 1.8 kg, load 0.2 kg, cable 0.3 m, arm 0.2 m, inertia (kg m^2).
UAV_MASS, LOAD_MASS, CABLE, ARM = 1.8, 0.2, 0.3, 0.2
INERTIA = (0.03, 0.03, 0.04)
GRAVITY = 9.81
# The error is scored after the start-up transient (the helix starts 3.2 m from the origin).
SCORE_FROM = 10.0


def helix(t):
    """Position (m), velocity (m/s), acceleration (m/s^2), yaw (rad) and yaw rate at ``t``."""
    c, s = math.cos(OMEGA * t), math.sin(OMEGA * t)
    w = OMEGA
    pos = (RADIUS * c, RADIUS * s, Z0 + CLIMB * t)
    vel = (-RADIUS * w * s, RADIUS * w * c, CLIMB)
    acc = (-RADIUS * w * w * c, -RADIUS * w * w * s, 0.0)
    yaw = YAW_AMP * math.cos(YAW_OMEGA * t)
    yaw_rate = -YAW_AMP * YAW_OMEGA * math.sin(YAW_OMEGA * t)
    return pos, vel, acc, yaw, yaw_rate


class ErrorScore:
    """RMS distance (m) of the UAV from the helix, over samples at ``t >= SCORE_FROM``."""

    def __init__(self):
        self.total, self.count = 0.0, 0

    def add(self, t, position):
        if t >= SCORE_FROM:
            ref = helix(t)[0]
            self.total += sum((float(position[i]) - ref[i]) ** 2 for i in range(3))
            self.count += 1

    def rms(self):
        return math.sqrt(self.total / self.count) if self.count else float("nan")


def serve(cases):
    """Answer requests on stdin with ``cases[name](**request)`` until stdin closes."""
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        if not line.strip():
            continue
        request = json.loads(line)
        name = request.pop("case")
        try:
            if name not in cases:
                raise NotImplementedError(f"no {name} case")
            reply = cases[name](**request)
        except NotImplementedError as exc:
            reply = {"error": str(exc)}
        except Exception as exc:  # a peer's failure is reported, not fatal to the bench
            reply = {"error": f"{type(exc).__name__}: {exc}", "trace": traceback.format_exc()}
        print(json.dumps(reply), flush=True)
