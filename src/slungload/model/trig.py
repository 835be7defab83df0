"""Sine and cosine for the plant's kernels: arithmetic alone, so the compiler vectorises it.

The C library's ``sin`` and ``cos`` are calls, which no loop over plants can put in
vector registers; the plant's derivative takes ten of them. :func:`sincos` is the
classical construction of fdlibm (Sun Microsystems' freely distributable libm):
the argument reduced by the nearest multiple ``n`` of pi/2, in two parts, then
minimax polynomials of degree 13 (sine) and 14 (cosine) on [-pi/4, pi/4], and the
quadrant of ``n`` chosen by selects rather than branches. Every model kernel takes
its sines and cosines here, so a plant stepped alone and one stepped beside seven
others (:mod:`slungload.model.lanes`) give the same numbers, bit for bit.

Accuracy, against the C library (a test holds it): within one unit in the last place
of its value for ``|x| <= pi / 4``, and within 2.3e-16 (one unit in the last place of
1) for ``|x| <= 1e5`` rad; past ``2**20 * pi / 2`` the two-part reduction loses
digits. The plant's angles stay within a few turns.
"""

from __future__ import annotations

import math

import numpy as np

from slungload._jit import njit

# pi / 2 in two parts: its first 33 bits (so n * _PIO2_HI is exact for n < 2**20)
# and the rest; 2 / pi
_PIO2_HI = 1.57079632673412561417e00
_PIO2_LO = 6.07710050650619224932e-11
_TWO_OVER_PI = 6.36619772367581382433e-01
# fdlibm's __kernel_sin and __kernel_cos coefficients
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(cache=True, inline="always", error_model="numpy")
def sincos(x):  # type: ignore[no-untyped-def]
    """``(sin(x), cos(x))`` of ``x`` in rad, without a call (module docstring)."""
    n = math.floor(x * _TWO_OVER_PI + 0.5)
    r = (x - n * _PIO2_HI) - n * _PIO2_LO
    z = r * r
    s = r + z * r * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    w = z * z
    tail = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    one = 1.0 - hz
    c = one + (((1.0 - one) - hz) + z * tail)
    # the quadrant's choice and signs by arithmetic on n's low bits (two's complement:
    # right for negative n too), exact for the values at hand (a product by 1 or 0, a
    # sum with 0): neither branches nor conditional expressions, which numba's inliner
    # miscompiles in some callers
    q = np.int64(n)
    odd = np.float64(q & 1)  # 1 in quadrants 1 and 3
    even = 1.0 - odd
    sine_sign = np.float64(1 - (q & 2))  # - in quadrants 2 and 3
    cosine_sign = np.float64(1 - ((q + 1) & 2))  # - in quadrants 1 and 2
    return sine_sign * (even * s + odd * c), cosine_sign * (even * c + odd * s)
