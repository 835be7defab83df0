"""Every numeric tolerance of the test suite, in one place, each with its reason."""

# Numeric form of the model against the symbolic Lagrangian derivation: both are
# exact formulas evaluated in float64, so only round-off separates them.
MODEL_SYMBOLIC_RTOL = 1e-10
MODEL_SYMBOLIC_ATOL = 1e-9

# --- metrics (tests/unit/test_metrics.py) ---
# Time metrics (settling and response times) return a sample time: the first
# sample of the final inside-band run, so the true crossing lies at most one
# sample spacing before the reported time. Compare with atol = this many dt.
TIME_METRIC_ATOL_STEPS = 1.0
# Figures that are exact in exact arithmetic (trapezoid of a linear integrand,
# of a trigonometric polynomial over whole periods, of a constant; scaling by c):
# only float64 round-off of sums over ~1e4 samples separates them.
METRIC_ROUNDOFF_RTOL = 1e-12
# Trapezoid rule on smooth test signals sampled at dt = 1e-3 s with frequencies
# <= pi rad/s (or a t^2 integrand over 10 s): the error (w dt)^2 / 12 is ~1e-6
# relative; 1e-5 still catches a sample mean used instead of a time-weighted one
# (an O(1/N) = 1e-4 difference).
METRIC_QUADRATURE_RTOL = 1e-5
# Peak of a damped second-order step response sampled at dt = 1e-3 s with
# wn = 1 rad/s: the sampled maximum misses the true one by at most
# |e''| (dt/2)^2 / 2 = wn^2 dt^2 / 8 * overshoot, ~1.3e-7 relative.
OVERSHOOT_SAMPLED_RTOL = 1e-6
