"""Fly your own controller: a PD hover with swing damping, in about thirty lines.

Any object with ``inner_period``, ``reset()`` and ``update(t, measurement, reference)
-> [U1, U2, U3, U4]`` runs through ``slungload.simulate`` and gets the same records,
metrics, checks and saving as the built-in controllers (docs/controllers.md). From a
scenario file the same class is ``[controller] kind = "python"``,
``class = "own_controller:HoverPD"`` with a ``[controller.options]`` table.
"""

import math

import numpy as np

import slungload


class HoverPD:
    """PD on position, swing damping on the horizontal force, PD on attitude."""

    inner_period = 0.001  # s: attitude needs a fast loop

    def __init__(self, kp=4.0, kd=3.0, k_swing=2.0, k_att=400.0, d_att=40.0, mass=2.0, arm=0.2,
                 inertia=(0.03, 0.03, 0.04), g=9.81):  # fmt: skip
        self.kp, self.kd, self.k_swing, self.k_att, self.d_att = kp, kd, k_swing, k_att, d_att
        self.mass, self.arm, self.inertia, self.g = mass, arm, inertia, g

    def reset(self):
        pass  # no memory

    def update(self, t, y, ref):
        pos, vel, acc = (np.asarray(v) for v in (ref.position, ref.velocity, ref.acceleration))
        a = self.kp * (pos - y[0:3]) + self.kd * (vel - y[8:11]) + acc + (0.0, 0.0, self.g)
        a[0] += self.k_swing * y[15]  # beta swings the load towards +x: follow it
        a[1] -= self.k_swing * y[14]  # alpha swings it towards -y
        fx, fy, fz = self.mass * a
        u1 = math.sqrt(fx * fx + fy * fy + fz * fz)
        c, s = math.cos(y[5]), math.sin(y[5])
        att_ref = (math.asin((fx * s - fy * c) / u1), math.atan2(fx * c + fy * s, fz), ref.yaw)
        moments = [
            inertia * (self.k_att * (r - y[3 + i]) - self.d_att * y[11 + i]) / self.arm
            for i, (r, inertia) in enumerate(zip(att_ref, self.inertia, strict=True))
        ]
        return [u1, *moments]


if __name__ == "__main__":
    scenario = slungload.load_scenario(
        "paper",
        overrides={
            "duration": 10.0,
            "trajectory": {"kind": "hover", "position": [0.0, 0.0, 3.0]},
            "initial": {"z": 3.0, "alpha_deg": 10.0, "beta_deg": -10.0},
        },
    )
    result = slungload.simulate(scenario, controller=HoverPD())
    swing = np.degrees(np.hypot(result["alpha"], result["beta"]))
    print(f"status: {result.status.value}")
    print(f"swing: {swing[0]:.1f} deg at t = 0 s, {swing[-1]:.2f} deg at t = 10 s")
    x_rmse = result.metrics["position"]["x"]["rmse"]
    print(f"x RMSE {x_rmse:.3f} m")
