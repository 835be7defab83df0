"""Hover with a 10 degree initial swing: how fast does each controller damp it?"""

import math

import slungload
from slungload.metrics import cable_tilt

for controller in ("pid", "fuzzy-pid"):
    scenario = slungload.load_scenario(
        "paper",
        controller=controller,
        overrides={
            "duration": 8.0,
            "trajectory": {"kind": "hover", "position": [0.0, 0.0, 0.0]},
            "initial": {"alpha_deg": 10.0},
        },
    )
    result = slungload.simulate(scenario)
    tilt = cable_tilt(result["alpha"], result["beta"])
    late = tilt[result.t >= 6.0]
    print(
        f"{controller:9s}: cable tilt {math.degrees(tilt[0]):.1f} deg at t = 0, "
        f"at most {math.degrees(late.max()):.2f} deg after 6 s ({result.status.value})"
    )
