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
# worst 1.4e-6 m; 1e-5 leaves a 7x margin (1e-4 would be the looser bound).
MUJOCO_POSITION_ATOL = 1e-5
# The initial MuJoCo state is built from ours by exact formulas: round-off only.
MUJOCO_INITIAL_STATE_ATOL = 1e-12
# Reference integration of our plant for the MuJoCo comparison (DOP853 rtol = atol):
# its error (< 1e-9 m over 3 s) is negligible against MUJOCO_POSITION_ATOL.
MUJOCO_REFERENCE_TOL = 1e-11

# ---- fuzzy engine, gain tuner, PID (tests/unit/test_fuzzy_*.py, test_pid*.py,
# ---- integration/test_fuzzy_oracles.py)
# A membership function against a hand-computed value or scikit-fuzzy's function
# of the same formula: one or two float64 operations apart (exp may differ by an
# ulp between numpy, libm and numba), degrees <= 1.
FUZZY_MF_ATOL = 1e-14
# Two evaluations of the same discretised inference that differ only in the order
# of float64 operations (numba kernel vs numpy path, single point vs batch, before
# vs after a .fis or TOML round trip): the centroid sums over R = 1001 points carry
# a round-off of at most R * eps * max|z| = 1001 * 2.2e-16 * 5 = 1.1e-12; 1e-11
# keeps a 10x margin and is still 1e-12 of the smallest output range.
FUZZY_ROUNDOFF_ATOL = 1e-11
# Hand-computed defuzzified values of small fuzzy sets (a handful of operations).
FUZZY_HAND_ATOL = 1e-12
# scikit-fuzzy's centroid against ours, as a fraction of each output's range,
# both on the same 1001-point output grid. Both integrate the piecewise-linear
# interpolant of the samples (trapezoid weights); skfuzzy also inserts the exact
# points where each set crosses its activation level, so they differ only in the
# cells holding such a kink: per kink the area differs by at most slope * h^2 / 8
# and the moment by as much times |z|, with h = range / 1000, slopes <= 3 / range
# per set, at most 2 kinks per fired set (<= 14): a second-order error of about
# 14 * 3 / 8 * 1e-6 / (area / range) ~ 1e-5 .. 1e-4 of the range. 1e-4 is the
# figure quoted for this comparison. Measured worst: 8.2e-6 (dKd).
SKFUZZY_CENTROID_RANGE_FRACTION = 1e-4
# The same difference is second order in h: at 4x the resolution it must shrink by
# at least this factor (16 in theory; 8 leaves room for the few cells that happen
# to hold kinks and would rule out a first-order discrepancy, factor 4).
SKFUZZY_CONVERGENCE_MIN_RATIO = 8.0
# fuzzylite (C++ CLI) against our engine set up with fuzzylite's own conventions
# (midpoint centroid rule, rules below its activation threshold 1e-6 ignored): the
# same arithmetic, but the FLL file and the results are written with 12 decimals,
# so parameters and outputs carry 5e-13 rounding; times an output sensitivity to
# a parameter of at most ~20 this is 1e-11; 1e-10 keeps a 10x margin.
FUZZYLITE_EXACT_ATOL = 1e-10
# Our default engine (trapezoid on 1001 points, every positive activation) against
# fuzzylite at 1000 midpoint cells: both second-order quadratures of the same
# integrals with h = range / 1000, plus the rules fuzzylite drops below 1e-6
# (changing the aggregated set by <= 1e-6 pointwise); the same budget as scikit-fuzzy.
FUZZYLITE_DEFAULT_RANGE_FRACTION = 1e-4
# Bound of the paper tuner's outputs: the centroid of a lone end Gaussian on the same
# grid, reached at the corners; any point may exceed it by float round-off only.
TUNER_BOUND_RTOL = 1e-12
# That grid centroid against the closed form of a truncated half Gaussian plus the
# Euler-Maclaurin term h^2 / (12 D) of the trapezoid rule: the next term is O(h^4)
# (~1e-14 here) and the truncated far tail phi(-10) ~ 1e-23: 1e-10 is generous.
TUNER_EULER_MACLAURIN_ATOL = 1e-10
# Symmetry laws of the paper tuner's surfaces, where the tables make them exact:
# mirrored points differ only by round-off of sums taken in opposite order.
TUNER_SYMMETRY_ATOL = 1e-11

# --- compiled closed loop (tests/integration/test_compiled.py) ---

# --- random disturbances (tests/unit/test_disturbances.py) ---
# Sample statistics of N = 200,000 draws: the standard error of a sample standard
# deviation is sigma / sqrt(2N) = 0.16 % (0.5 % is ~3 standard errors); of a lag-k
# autocorrelation of a Gauss-Markov process with time constant tau = 20 samples it is
# about sqrt((1 + a^2) / (1 - a^2) / N) ~ 1.4 %, so 5e-2 absolute.
NOISE_STD_RTOL = 5e-3
GUST_STD_RTOL = 3e-2
GUST_AUTOCORR_ATOL = 5e-2

# --- gusts as air velocity (tests/integration/test_air_gusts.py) ---
# The recorded cable tension against the paper's plant fed the drag computed by hand from
# the recorded velocity and that period's gust: the same float64 arithmetic in another
# order (the drag's norm and products), on tensions ~2 N; round-off only. Measured
# 0 (bit for bit at the samples checked); bound 1e-12 relative. A wrong gust sample
# (the next period's, or none) moves the tension by 2e-4 to 2e-2 relative (measured).
AIR_GUST_TENSION_RTOL = 1e-12

# --- studies (tests/integration/test_studies.py) ---
# Hover with a constant wind F on the UAV: the mean thrust over the final 10 s of a
# 12 s run against hypot((M + m) g, F). The window still holds the z integrator
# recovering from the controller's nominal load mass (0.2 kg against 0.05-0.5 kg),
# a change of vertical momentum of a few 1e-3 N s over 10 s. Measured worst 5.3e-4;
# 2e-3 keeps a 4x margin and still catches a missing load weight (2.5 % to 22 %).
STUDY_STEADY_THRUST_RTOL = 2e-3
# The mean pitch over the same window against -atan(F / ((M + m) g)), deg: the x
# integrator is still settling. Measured worst 0.04 deg; the tilt itself is 5-6 deg.
STUDY_STEADY_PITCH_ATOL_DEG = 0.2

# --- query tables (tests/unit/test_fuzzy_table.py) ---
# The target for table mode: worst deviation from exact inference at most
# 1e-3 of each output's range (measured: 8.8e-4, 6.8e-4, 8.2e-4 at 200k points).
TABLE_VS_EXACT_REL = 1e-3
# At grid nodes bilinear interpolation returns the stored exact value; only the
# weights' round-off (u - int(u) of a node index) separates them.
TABLE_AT_NODES_ATOL = 1e-12
# Closed loop in table mode against exact mode over the 60 s paper run: tuner
# deviations of <= 1e-3 of range, scaled by <= 25 % gain corrections, move the
# trajectory by about 1e-6 m (measured); 1e-4 m and 1e-3 rad leave room for other
# scenarios while still catching a wrong table (a 1 % error gives ~1e-2 m).
TABLE_CLOSED_LOOP_POS_ATOL = 1e-4
TABLE_CLOSED_LOOP_ANGLE_ATOL = 1e-3

# ---- the cascade and the closed loop (tests/unit/test_cascade.py,
# ---- tests/integration/test_closed_loop.py)
# Decoupling (Ux, Uy, Uz, psi) -> (U1, phi_d, theta_d) and back through the plant's
# thrust map: about 20 float64 operations (sqrt, asin, atan2, sin, cos, each within
# an ulp) on forces up to 40 N, tilts <= 35 deg (asin well conditioned); error
# relative to |F|. Measured worst 5.8e-16 over 500 random forces; 1e-13 ~ 500 eps.
CASCADE_DECOUPLING_ATOL_REL = 1e-13
# Hand-computed limit, moment and compensation cases: a handful of operations on
# O(1..40) numbers; values that are zero by hand compared with this atol (N, rad).
CASCADE_HAND_RTOL = 1e-12
CASCADE_HAND_ATOL = 1e-12
# Swing-energy rate from a central difference of model.swing_energy along
# model.dynamics, step h = 1e-6: truncation h^2 E''' / 6 ~ 1e-13 relative,
# round-off eps E / (h dE/dt) ~ 2e-16 * 0.01 / (1e-6 * 0.1) = 2e-11. Measured
# <= 7.5e-12 against the hand rate -(m l Mt / M) kd w^2; 1e-9 keeps a 100x margin.
SWING_POWER_RTOL = 1e-9
# Open loop (hover thrust, no moments) from a 10 deg swing: the relative motion is
# a pendulum, so each period's peak of swing_energy is (M + m) / M times the
# initial energy. Sampling the peak at 1 ms misses it by at most
# (omega_s dt / 2)^2 = (6.03 * 5e-4)^2 = 9e-6 relative; RK4 error ~1e-9.
# Measured 2.8e-7; 2e-5 still catches a wrong reduced mass (10 %).
OPEN_LOOP_SWING_ENVELOPE_RTOL = 2e-5
# Hover equilibrium from rest at the set point: every error, rate and integral is
# exactly zero, so U1 = Mt g and the state stays 0 up to round-off. Measured: 0.
HOVER_EQUILIBRIUM_RTOL = 1e-12
HOVER_EQUILIBRIUM_ATOL = 1e-12
# Hover with an initial alpha = beta = 10 deg (cable tilt 14.1 deg): the 2 % band of
# settling-time practice, reached after six swing periods (6 s). Measured 0.42 %
# (PID) and 0.29 % (fuzzy PID); the swing-off run is still at ~30 % then, the
# undamped plant at 100 %.
HOVER_SWING_SETTLED_FRACTION = 0.02
# ... and the UAV back at its set point in the last second of 12 s: the catch
# moves it up to 0.17-0.19 m (bounded by the cable length l = 0.3 m); integral
# action makes the steady error zero, so 1 cm (6 % of the excursion, l / 30)
# proves return, not a held offset. Measured 3.8 mm (PID), 3.9 mm (fuzzy PID).
HOVER_HOLD_ATOL = 0.01
# Vertical channel with a 2.5 % wrong nominal mass: the late decay rate against
# the slowest root of s^3 + rho (kd s^2 + kp s + ki). The 100 Hz outer loop (zero-
# order hold, a delay of T / 2 = 5 ms) shifts the roots by O(|s| T / 2), at most
# 1.4 rad/s * 5 ms = 0.7 %; the faster pair has decayed by e^(-1.37 * 15) ~ 1e-9.
# Measured 0.18 %.
VERTICAL_RATE_RTOL = 0.01
# ... and at 25 s U1 against the TRUE weight (M + m) g, out_z against the hand
# integral g (1 / rho - 1): the slowest mode is down to e^(-0.263 * 25) = 1.4e-3
# of its start. Measured 3.7e-6 (U1) and 1.5e-4 (out_z); the nominal weight the
# controller believes in is 2.5 % off, 25x outside.
HOVER_MISMATCH_RTOL = 1e-3
# Helix tracking error after the 30 s transient. Steady sources, estimated: the
# swing loop's response to the steady cone (|u| = sqrt(kp^2 + (kd w)^2) * 9.2 mrad
# = 7.2e-3 m/s^2 rotating at w = 0.3 rad/s, times the position loop's
# |s / (s^3 + kd s^2 + kp s + ki)| = 0.38 there: 2.7 mm; measured 3.6 mm with
# constant yaw) and the attitude loop's lag (kd / kp = 0.1 s) behind the yaw
# oscillation psi = cos t (force direction error ~ 0.1 rad of the 0.18 N
# horizontal force: ~3 mm). Measured 7.2 mm (PID), 6.9 mm (fuzzy PID).
HELIX_TRACKING_ATOL = 0.01
# Steady cable tilt on the helix against the cone atan(R w^2 / g) = 0.5271 deg
# (R = r + l sin(tilt), the load's circle). Mean over four whole yaw periods: the
# UAV's radius is off by at most the 7 mm tracking error (0.7 %). Measured 0.06 %.
HELIX_TILT_MEAN_RTOL = 0.01
# Every sample after 30 s: the yaw oscillation makes the tilt ripple by
# delta a / g with delta a the yaw-induced force error (~9e-3 m/s^2, as above):
# up to 0.05 deg. Measured 0.016 deg for both controllers.
HELIX_TILT_BAND_ATOL_DEG = 0.05
# The two controllers' mean tilts: both track within 7 mm, so their circles
# differ by < 1e-2 in radius at worst; the mean cone by far less. Measured 1.9e-5.
HELIX_TILT_CONTROLLER_RTOL = 2e-3
# Helix with constant yaw: nothing periodic but the circle, so the tilt equals
# atan(R w^2 / g) with the load radius R taken from the run; after 25 s the
# slowest transient is down to e^(-0.263 * 25) = 1.4e-3. Measured 6.8e-5.
HELIX_CONSTANT_YAW_TILT_RTOL = 1e-3
# Recorded fuzzy gains against K0 +- scale * max|dK| (max over a 121 x 121 grid
# that contains the corners where the paper tuner attains it, see TUNER_BOUND_RTOL):
# the bound itself is exact to round-off; relative to max(bound, 1).
FUZZY_GAIN_BOUND_RTOL = 1e-9
# Damping ratios of the linearised channels: at the tuner's rest point (Kd lowered
# by 1.67 scale_kd) every channel keeps zeta >= 0.5 (overshoot <= 16 %); measured
# minimum 0.549 (swing). At any corner of the gain box zeta >= 0.4 (overshoot
# <= 25 %); measured minimum 0.471 (swing, kd at its lowest).
FIXED_POINT_MIN_DAMPING = 0.5
GAIN_BOX_MIN_DAMPING = 0.4

# The exact (closed-form) centroid against the trapezoid rule at resolutions 1001,
# 10001, 100001: the grid's error is second order, so each tenfold refinement must
# shrink the difference about 100x (the constant varies with where the kinks fall in
# their cells: measured 77-220x); 50 rules out a first-order scheme (10x) and any bias
# of the exact value, which would stall the ratio near 1 at fine resolution.
EXACT_CENTROID_CONVERGENCE_MIN_RATIO = 50.0

# --- figures, report, animation (tests/unit/test_plots_layout.py, test_animation.py) ---
# Two text labels "overlap" when their rendered boxes (matplotlib's own extents, in
# display pixels) intersect by more than this many pixels in both directions: one
# pixel absorbs the anti-aliasing fringe matplotlib includes in a box; two labels
# that touch by a full glyph stroke (>= 1.5 px at 100 dpi) are still caught.
TEXT_OVERLAP_PX = 1.0
# The load marker of an animation frame against matplotlib's projection of the
# recorded load position: the marker is 7 pt across (9.7 px at 100 dpi), so its
# pixel centroid lies within its radius (4.9 px) of the projected point unless it is
# drawn somewhere else; half the radius still allows for the cable and rotor strokes
# that hide a few of its pixels.
LOAD_PIXEL_ATOL_PX = 2.5
# body_to_world against model.dynamics.thrust_world (an independent closed form of
# its third column): both are products of sines and cosines in float64.
ROTATION_ATOL = 1e-12
# --- calibration (tests/unit/test_calibration.py, tests/integration/test_calibration.py) ---
# Fake runs whose errors decay as exp(-t kp / 5): the target's 5 % settling time
# (tau ln 20 = 2.996 s at kp = 5) is a sample time (0.01 s), so every kp in
# [4.993, 5.010) reproduces it exactly and D = 0 there; 100 evaluations of
# differential evolution on this one parameter (span 4) land at x 1.998 (measured,
# seed 1, D = 0.002). 1 % allows three neighbouring samples (0.3 % steps in kp).
CALIBRATION_FAKE_GAIN_RTOL = 1e-2
# Recovery from our own simulation (20 s PID runs; z.kp x 2 and x0 = 0.4 m searched
# with budget 60, seed 0): every figure is a sample time (0.01 s) or a sampled
# swing figure, so near the truth D is flat to ~0.01 / 2.6 s (the shortest figure,
# z settling) = 0.004 and measured D = 0.0065 at z.kp x 1.994, x0 = 0.4115 m. A 5 %
# error in z.kp moves z settling by ~5 % (D ~ 0.05 / sqrt 7 = 0.02); x0 off by
# 0.05 m moves x settling by ~0.1 s of 8.5 s. Bounds: D <= 0.03, gain within 2 %,
# x0 within 0.05 m.
CALIBRATION_RECOVERY_MAX_DISTANCE = 0.03
CALIBRATION_RECOVERY_GAIN_RTOL = 2e-2
CALIBRATION_RECOVERY_POSITION_ATOL = 0.05

# --- saved results (tests/unit/test_results.py) ---
# The CSV copy of a time series writes each value with 7 significant digits
# ("%.7g"): the relative rounding error is at most 0.5e-6 of the value.
TIMESERIES_CSV_RTOL = 5e-7
# A Parquet file's overhead beyond its raw column bytes (schema, metadata with the
# units map, page headers): measured 9 kB for 65 columns; 64 kB bounds it.
PARQUET_OVERHEAD_BYTES = 65536
# Steady z error of a PID whose integrator sits at its clamp, against
# (a_needed - integral_limit) / kp: the final-window mean still carries the helix's
# residual tracking error (a few mm on the nominal run), so 1 cm.
CLAMPED_STEADY_ERROR_ATOL = 0.01
# --- Gymnasium env (tests/unit/test_env.py) ---
# Attitude mode held at roll/pitch set-points phi_d, theta_d and a yaw-rate set-point
# r_d for 2 s. The roll and pitch channels (kp 400, kd 40) are a critically damped
# wn = 20 rad/s loop on a plant whose gyroscopic terms the cascade cancels exactly
# (nominal = true inertias): e(2 s) = e0 (1 + 40) e^-40 ~ 1e-19, so round-off only
# (measured 1.5e-16 rad). The yaw set-point ramps at r_d and its rate is fed to the
# D term: e'' + 20 e' + 100 e = 0 with e(0) = 0, e'(0) = r_d, so
# e(t) = r_d t e^(-10 t) = 3.1e-9 rad at t = 2 s for r_d = pi/4 (measured 3.8e-9,
# the 1 kHz loop against the continuous law); without the rate feed-forward the
# lag would be kd r_d / kp = 0.16 rad.
ENV_ATTITUDE_ROLL_PITCH_ATOL = 1e-12
ENV_ATTITUDE_YAW_ATOL = 1e-7
# ---- anti-swing baselines (tests/unit/test_lqr.py, test_adrc.py, test_shaping.py,
# ---- test_geometric.py, test_mpc.py)
# Our central-difference hover Jacobians (step 1e-5: truncation h^2 |f'''| / 6 ~ 1e-10,
# round-off eps |f| / h ~ 1e-11) against python-control's forward differences, run
# with eps = 1e-7: truncation eps |f''| / 2 with |f''| <= ~20 at hover (measured 4.9e-6
# error at its default eps = 1e-6, i.e. |f''| ~ 10) -> 1e-6, round-off
# 2.2e-16 * |f| / eps with |f| <= 20 -> 4e-8. Bound 2e-6; a model error would be O(1).
BASELINE_JACOBIAN_ATOL = 2e-6
PYTHON_CONTROL_LINEARIZE_EPS = 1e-7
# The same Riccati equation on the same matrices solved by two routes (scipy's
# solve_continuous_are vs python-control's lqr, slycot or scipy underneath): both
# backward stable, the gain well conditioned here; 1e-6 of the largest entry.
BASELINE_RICCATI_RTOL = 1e-6
# Eigenvalues of the same 20 x 20 closed-loop matrix from two routes: round-off of
# the eigen solver times the conditioning of the (non-normal) matrix; rates in 1/s.
BASELINE_POLES_ATOL = 1e-6
# Shaper residual from the formula against lsim of the oscillator on a 40,001-point
# grid (dt ~ 1e-4 s): the residual is read from a backward difference at the end,
# whose error dt w / 2 ~ 3e-4 of the amplitude, and lsim's ZOH of the step edges at
# grid points (shifts of <= dt / 2, phase w dt / 2 ~ 3e-4). Bound 2e-3.
SHAPER_LSIM_ATOL = 2e-3
# The criterion: the ZV-shaped residual swing of a step is at most 5 % of the
# unshaped one (measured 1.4 % with the mode identified from the unshaped run).
SHAPER_ZV_RESIDUAL_FRACTION = 0.05
# Closed loop on the nonlinear plant with the PID cascade: the swing is not a single
# linear mode (the position loop's own modes, the nonlinear cone, the fitted bias),
# so the measured residual ratio follows V(w) only to about a hundredth. Measured
# worst 0.010 (ZV at -15 %: 0.301 against 0.290); the curve's values span 0.02 to 0.30.
SHAPER_CLOSED_LOOP_V_ATOL = 0.02
# ADRC (tests/unit/test_adrc.py): the analytic curves are continuous-time; the test's
# ESO is forward Euler at h = 1 ms with wo = 10 rad/s (wo h = 0.01): poles at 0.990
# instead of exp(-0.01) = 0.99005, and the force reaches the observer only through the
# sampled y. The global Euler error is ~ wo h = 1 % of the curve: measured 3.0e-3 of d
# at worst (bound 6e-3). Near the 2 % point (~1e-3 off there) over the curve's slope of
# 0.16 /s that is ~6 ms: measured 2 % reached at 0.7580 s against the analytic 0.7517 s
# (6.3 steps); the bound is 10 steps either side.
ADRC_ESO_CURVE_ATOL = 6e-3
ADRC_ESO_LAG_STEPS = 10
# Height step of 0.5 m, wc = 1.7 rad/s, outer period h: the hold of the command and
# the Euler ESO make a first-order error in h. Measured 4.25e-3 m at h = 10 ms,
# 2.15e-3 at 5 ms, 4.3e-4 at 1 ms (ratio 1.98 per halving): bound 6e-3 m at 10 ms, and
# halving h must divide it by 2 +- 10 % (a law error would not shrink with h).
ADRC_STEP_ATOL = 6e-3
ADRC_STEP_ORDER_RATIO = (1.8, 2.2)
# Geometric controller against udaan (the same formulas in float64, evaluated in a
# different order; forces ~20 N): round-off only.
GEOMETRIC_UDAAN_ATOL = 1e-12
# Backward differences at h = 0.01 s of the reference cable direction against its
# derivatives at the differences' centre times (the helix's cable turns at 0.3 rad/s):
# second-order error (w h)^2 / 24 ~ 4e-7 relative for the first difference and
# (w h)^2 / 12 for the second; the tiny-step central differences of the closed form
# add ~1e-8. Bound 1e-5.
GEOMETRIC_FEEDFORWARD_RTOL = 1e-5
# MPC first move against the DARE gain (tests/unit/test_mpc.py): with the constraints
# inactive, OSQP's polishing solves the reduced KKT system exactly, so only round-off
# separates the two (measured 4e-15 relative); the required bound is 1e-6.
MPC_DARE_RTOL = 1e-6
# OSQP's primal feasibility at eps_abs = eps_rel = 1e-6 on constraints of size ~20 N,
# after polishing: a few 1e-5 N at worst.
MPC_QP_FEASIBILITY_ATOL = 1e-4
# Soft swing bound in closed loop on the nonlinear plant: the QP predicts with the
# linear model and a first-order lag for the (second-order) attitude loop, so the real
# swing can exceed the bound by the prediction error. Measured 3.171 deg at a 3 deg
# bound (5.7 %) and 5.085 at 5 deg (1.7 %) on a 2 m step; bound 10 %.
MPC_SWING_BOUND_RTOL = 0.10

# ---- higher-fidelity plant (tests/unit/test_model_rigid_body.py, test_model_rotors.py,
# ---- test_model_aero.py, test_model_cable.py, test_model_plant.py,
# ---- integration/test_mujoco_plant.py)
# Rigid-body attitude against MuJoCo's free body, both RK4 at 1 ms with the same body-frame
# torques held over each step (site actuators), 5 s: the two integrate different
# coordinates (Euler angles, quaternion), so they differ by their RK4 truncation errors,
# C dt^4 ~ 1e-12 per unit time at rates ~1 rad/s. Measured 3e-14 rad (rotation angle
# between the two attitudes) and rad/s; the required bound 1e-8 is kept.
RIGID_BODY_MUJOCO_ATOL = 1e-8
# Torque-free rigid body, RK4 at 1 ms over 10 s from rates ~1 rad/s: world angular
# momentum and rotational energy drift by the accumulated RK4 error, O(dt^4 w^5 T) ~
# 1e-11 relative (measured 1.2e-13); 1e-9 keeps a margin and still catches a missing or
# wrong-signed gyroscopic term or a kinematics error (wrong attitude -> H_world turns).
RIGID_BODY_CONSERVATION_RTOL = 1e-9
# With every option off the plant runs the paper plant's functions compiled: the derivative
# is the same arithmetic (bit-identical, measured 0), and 2 s of RK4 against
# model.dynamics.rk4_kernel differ only by libm/LLVM last bits: 1e-12.
PLANT_OFF_ATOL = 1e-12
# Mixer arithmetic (a 4 x 4 inverse and a few sums on thrusts <= 10 N): round-off, N.
MIXER_ATOL = 1e-12
# RK4 on smooth scalar ODEs with analytic solutions (first-order motor lag, drag decay,
# tanh fall, parabola) at dt = 1 ms: the global error is ~ dt^4 |x^(5)| T / 180, below
# 1e-11 here; 1e-9 relative to the scale of each signal catches any wrong coefficient.
ANALYTIC_ODE_RTOL = 1e-9
# Momentum across a snap: the impulse is equal and opposite, so only round-off of
# v + J n / M and v_load - J n / m on velocities of a few m/s: 1e-12 (kg m/s).
# Measured 1.1e-16 at the snap and 8.9e-16 over the run (energy: 2.2e-16 J).
SNAP_MOMENTUM_ATOL = 1e-12
# Kinetic energy lost at a snap against (1 - e^2) mu v_n^2 / 2: a handful of float64
# operations on energies ~1 J; any RK4 motion in the rest of the step conserves energy
# to ~1e-15 at g = 0. 1e-12 J.
SNAP_ENERGY_ATOL = 1e-12
# An event time located by bisection to CableParams.event_tolerance = 1e-9 s against
# the analytic crossing (a straight relative line meeting the sphere |rho| = l, or the
# pendulum's slack angle reached at the time given by quadrature): the bracket width
# plus the RK4 error of the state (~1e-13 m) over the crossing speed (>= 0.1 m/s):
# 2e-9 s. Measured 1e-11 s (snap) and 8.1e-10 s (slack).
EVENT_TIME_ATOL = 2e-9
# First-order motor lag w' = (w_c - w) / tau under RK4: the step's amplification factor
# differs from exp(-h / tau) by (h / tau)^5 / 120, so after n steps the error is
# n (h/tau)^5 / 120 exp(-n h / tau) <= max_x(x e^-x) (h/tau)^4 / 120 of the initial gap
# |w_0 - w_c|: 0.37 * (1/30)^4 / 120 = 3.8e-9 at h = 1 ms, tau = 30 ms. Measured 9.6e-10;
# bound 5e-9 of the gap (a wrong time constant by 1e-6 already exceeds it).
MOTOR_LAG_GAP_RTOL = 5e-9
# Throw-and-catch against MuJoCo (two free bodies joined by a spatial tendon limited to
# [0, l]; slack emerges by itself). MuJoCo's limit is soft: solreflimit (1e-4 s,
# dampratio 3), solimplimit (0.99, 0.99, 0.001), RK4 at 5e-5 s; it stretches by 0.05 mm
# at 1 m/s and its snaps restitute e = 0.0277 (measured in the test by a head-on snap,
# and given to our model). The load paths then differ by the stretch, by the soft
# snap's duration (~0.5 ms) times the relative speeds (~1 m/s), and by the lag of
# MuJoCo's damped limit in letting go (its relaxation time b / k = 2 d tc dampratio^2
# = 1.8 ms). Measured over 2 s: 0.94 mm and event times within 2 ms (both sampled every
# 1 ms); bounds 3 mm and 5 ms ("a few"). Our plastic model (e = 0) against the same
# MuJoCo misses by 3.3 mm and a catch by 13 ms: the calibrated e is what the test holds.
CATCH_MUJOCO_POSITION_ATOL = 3e-3
CATCH_MUJOCO_EVENT_ATOL = 5e-3
# Geometric controller's SO(3) attitude law (tests/unit/test_geometric_so3.py).
# Products and differences of 3 x 3 rotation matrices (entries <= 1) in float64: a few
# eps per entry. Measured <= 8e-16 (e_R against sin(theta) n, Rd against udaan's frame).
GEOMETRIC_SO3_ROUNDOFF_ATOL = 1e-14
# Heading rates at hover from Rd of successive yaw references psi_d = cos t, h = 1 ms:
# Wd = e_R(Rd_k, Rd_k-1) / h is sin(dpsi) / h, off by dpsi^3 / (6 h) <= 1.7e-7 rad/s,
# plus the centred difference's h^2 |psi'''| / 24 = 4e-8; Wd_dot (a difference of two
# such rates) by h^2 |psi''''| / 12 = 8e-8 plus the change of the sine error over one
# step, (psi'^2 psi'' h^2 / 2) ~ 5e-7, plus round-off eps / h^2 ~ 2e-10. Bound 1e-6
# (rad/s and rad/s^2); a rate off by one step (h |psi''| = 1e-3) fails it. Measured over
# 6 s: 2.1e-7 (Wd) and 2.4e-7 (Wd_dot).
GEOMETRIC_SO3_HEADING_RATE_ATOL = 1e-6
# Decay rate of a 60 deg roll step on the rigid-body plant (wn = 20 rad/s, zeta = 0.5)
# from |phi| peaks 2 and 5 against the sampled linear loop's eigenvalues: the peaks sit
# on the 1 ms grid, so the time between them (3 half periods, 0.54 s) is off by at most
# h = 1 ms (0.19 %) and their values by (wd h)^2 / 8 = 4e-5; below 1.5 deg sin(phi) =
# phi to 1e-4 and the damping term is exactly linear. Bound 0.3 %; measured 0.09 %.
GEOMETRIC_SO3_DECAY_RTOL = 3e-3
# SO(3) law against the Euler PD loop at hover for attitude and rate errors of eps =
# 1e-4 rad (rad/s): e_R = sin-like and R^T Rd differ from the Euler-angle errors by
# O(eps^2) (products of two small angles), relative O(eps) = 1e-4 of the commanded
# angular acceleration (a few 1e-2 rad/s^2); bound 1e-3 of the largest component. A
# wrong sign, axis or gain (e.g. kR = J kd) misses it by order 1. Measured 4.0e-5.
GEOMETRIC_SO3_LINEARISATION_RTOL = 1e-3
# A slack cable's parabola against the closed-form arc length of a parabola,
# L = sqrt(c^2 + 16 h^2) / 2 + c^2 / (8 h) asinh(4 h / c) (chord c, sag h): the
# drawn polyline of n points is shorter than the curve by O(1/n^2); with 2001
# points and a sag of order l the gap is below 1e-6 l.
SLACK_CABLE_LENGTH_RTOL = 1e-6
# A slack cable in a frame: the pixels of its colour lie off the straight segment
# between the projected UAV and load by at least this share of the projected sag of
# the drawn curve's midpoint (anti-aliasing and the 1.6 pt stroke blur its edge by
# about a pixel; a straight cable gives 0).
SLACK_CABLE_SAG_SHARE = 0.5
# Text of a figure at a journal width, in points after placement: nothing smaller
# (the journals' minimum, IEEE and Elsevier: 7-8 pt); 1e-6 pt absorbs float round-off.
MIN_TEXT_PT_ATOL = 1e-6
