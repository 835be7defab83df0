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

# --- trajectories and integrators (tests/unit/test_trajectories.py, test_integrators.py) ---
# Central differences of analytic trajectories with step h = 1e-5 s: truncation
# error h^2 f'''/6 ~ 1e-11 for the slow helix, round-off eps*|f|/h ~ 1e-11; 1e-7
# still catches any wrong factor of a derivative.
TRAJ_DERIVATIVE_ATOL = 1e-7
# RK4 at dt = 1 ms against DOP853 at rtol 1e-12 over a 10 s open-loop run with a
# swinging load: the global RK4 error is C dt^4 with C ~ |f^(5)| T / 180, here about
# 1e-9 m in position and 1e-8 rad in swing; bound 1e-7 in every state component.
RK4_VS_REFERENCE_ATOL = 1e-7
# RK4 is fourth order: halving dt divides the global error by 16; a measured ratio
# within [14, 18] rules out a lower-order scheme (ratio 8 for third order).
RK4_ORDER_RATIO_RANGE = (14.0, 18.0)
