"""The plant in python-control: linearise at hover and read off the swing frequency.

Needs python-control, an optional dependency: pip install 'slungload[linear]'
(or, from a clone, pip install -e '.[linear]').
"""

import sys

import numpy as np

try:
    import control
except ModuleNotFoundError:
    sys.exit(
        "this example needs python-control: pip install 'slungload[linear]' "
        "(from a clone: pip install -e '.[linear]')"
    )

from slungload.model import Params, dynamics

p = Params()
# dynamics has python-control's f(t, x, u, params) signature; params=None means Table 1
plant = control.nlsys(dynamics, None, states=16, inputs=4)
x0, u0 = np.zeros(16), np.array([p.hover_thrust, 0.0, 0.0, 0.0])
linear = plant.linearize(x0, u0)
swing = sorted({round(abs(ev.imag), 6) for ev in np.linalg.eigvals(linear.A) if abs(ev.imag) > 0})
print(f"swing eigenvalues: +-{swing[0]:.4f} j rad/s")
print(f"sqrt((M + m) g / (M l)) = {p.swing_frequency:.4f} rad/s")
