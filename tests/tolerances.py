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

# ---- plant model: conservation, linearisation, MuJoCo (test_model_conservation.py,
# ---- test_model_linearization.py, integration/test_mujoco.py)
# DOP853 with rtol = atol = 1e-12 over 10 s (a few thousand steps) is as tight as
# float64 allows with margin; the integration is what the conservation checks trust.
CONSERVATION_INTEGRATOR_TOL = 1e-12
# Drift of an invariant (energy, momentum, angular momentum, pendulum energy) over the
# 10 s run, relative to the size of its largest term along the run. Measured worst:
# 3.7e-11 (accumulated integrator error); 1e-9 keeps a 25x margin and still catches a
# model error (the paper's sign of U_y in the alpha equation drifts by 1e-4 to 2e-3).
CONSERVATION_RTOL = 1e-9
# The conservation runs must stay clear of the beta = +-90 deg coordinate singularity
# (1/cos(beta) in the alpha equation); the simulator itself stops at 85 deg.
CONSERVATION_BETA_LIMIT_DEG = 80.0
# python-control's linearize uses forward differences with step 1e-6: truncation
# error ~ 1e-6 |f''| / |f'| (much less at hover, where the swing terms' second
# derivatives vanish) and round-off ~ 1e-16 / 1e-6 = 1e-10; the operating-point root
# finder converges to ~1e-12. Measured: swing eigenvalues to 8e-14 relative, hover
# thrust to 2e-15 N; the a-priori bound is kept (a model error would be O(1)).
LINEARIZATION_RTOL = 1e-6
LINEARIZATION_ATOL = 1e-6
# MuJoCo against our plant over 3 s, UAV and load positions, m. Budget (see the
# module docstring): load body inertia 1e-9 kg m^2 -> ~1e-7 m; force held over each
# 1 ms step, sampled at its midpoint -> ~1e-6 m; RK4 and DOP853 < 1e-8 m. Measured
# worst 1.4e-6 m; 1e-5 leaves a 7x margin (the brief's bound was 1e-4).
MUJOCO_POSITION_ATOL = 1e-5
# The initial MuJoCo state is built from ours by exact formulas: round-off only.
MUJOCO_INITIAL_STATE_ATOL = 1e-12
# Reference integration of our plant for the MuJoCo comparison (DOP853 rtol = atol):
# its error (< 1e-9 m over 3 s) is negligible against MUJOCO_POSITION_ATOL.
MUJOCO_REFERENCE_TOL = 1e-11
