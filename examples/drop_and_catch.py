"""A load dropped on a slack cable under a hovering UAV: snaps, bounces and the catch.

The full plant (``slungload.model.plant``) with the hybrid cable, rigid-body attitude,
rotors and air, driven open loop at the hover command: the load starts 10 cm above the
end of its cable, at rest, falls, and the cable snaps taut (restitution e = 0.4), the
load bouncing ever lower until the cable holds it. Prints every event.
"""

import numpy as np

from slungload.model import Params
from slungload.model.aero import AirParams
from slungload.model.cable import CableParams
from slungload.model.plant import (
    EVENT_SNAP,
    TAUT,
    PlantOptions,
    plant_state,
    plant_step_work,
    plant_work,
)
from slungload.model.rotors import RotorParams
from slungload.plots.events import event_summary, summary_line

p = Params()
rotors = RotorParams()
opts = PlantOptions("rigid-body", rotors, AirParams(), CableParams(restitution=0.4))
pk = opts.packed(p)

u = np.array([p.hover_thrust, 0.0, 0.0, 0.0])  # U1..U4, N
state, mode = plant_state(
    np.zeros(16),
    p,
    rotor_speed=rotors.speeds_for(u, p.L),  # rad/s, the motors settled at hover
    load=((0.0, 0.0, -0.2), (0.0, 0.0, 0.0)),  # 10 cm short of the cable's end, at rest
)
ext = np.zeros(9)  # no disturbance force, no gust
events = np.zeros((8, 4))
log = []  # every event row: time (s), kind (-1 slack, +1 snap), impulse (N s), speed (m/s)
work = plant_work()
dt = 1e-3
print(f"{'t (s)':>10} {'event':>6} {'impulse (N s)':>14} {'speed (m/s)':>12}")
for k in range(1000):
    mode, n = plant_step_work(pk, mode, u, ext, state, k * dt, dt, events, work)
    log += events[:n].tolist()
    for t, kind, impulse, speed in events[:n]:
        name = "snap" if kind == EVENT_SNAP else "slack"
        print(f"{t:10.6f} {name:>6} {impulse:14.6f} {speed:12.6f}")
print(summary_line(event_summary(log, 0.0, 1.0)))  # it started slack: one interval from t = 0
print(
    f"after 1 s the cable is {'taut' if mode == TAUT else 'slack'}, the UAV at z = {state[2]:.4f} m"
)
