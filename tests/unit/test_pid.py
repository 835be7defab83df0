"""PID and fuzzy PID: one contract both pass, the PID by hand, the fuzzy PID's gain law."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slungload.control import PID, FuzzyPID, FuzzyPIDConfig, PIDConfig, PIDGains
from slungload.errors import ConfigError
from slungload.fuzzy import FuzzyEngine, Rule, paper_tuner
from tests.tolerances import FUZZY_ROUNDOFF_ATOL

INF = math.inf


def make_pid(cfg):
    return PID(cfg)


def make_fuzzy(cfg):
    return FuzzyPID(FuzzyPIDConfig(cfg, ke=2.0, kec=0.5, scale_kp=0.4, scale_ki=0.8, scale_kd=0.05))


CONTROLLERS = pytest.mark.parametrize("make", [make_pid, make_fuzzy], ids=["PID", "FuzzyPID"])
BASE = PIDConfig(PIDGains(2.0, 1.0, 0.5))


# ------------------------------------------------------------------ contract
@CONTROLLERS
def test_first_step_terms(make):
    c = make(BASE)
    u = c.update(1.0, 0.25, 0.1)
    g = c.gains
    assert isinstance(g, PIDGains)
    assert c.error == 0.75 and c.error_rate == 0.0
    assert c.p_term == g.kp * 0.75
    assert c.i_term == g.ki * 0.75 * 0.1
    assert c.d_term == 0.0  # no history: backward difference is zero on the first call
    assert u == c.p_term + c.i_term + c.d_term == c.output


@CONTROLLERS
def test_backward_difference_and_integral_sum(make):
    c = make(BASE)
    c.update(1.0, 0.0, 0.1)
    i1 = c.i_term
    c.update(1.0, 0.2, 0.1)
    assert c.error_rate == pytest.approx(-2.0, abs=1e-12)  # (0.8 - 1.0) / 0.1
    assert c.d_term == c.gains.kd * c.error_rate
    assert c.i_term == i1 + c.gains.ki * 0.8 * 0.1  # integral stored as sum of Ki e dt


@CONTROLLERS
@pytest.mark.parametrize("on", ["error", "measurement"])
def test_rates_are_used_exactly(make, on):
    c = make(PIDConfig(BASE.gains, derivative_on=on))
    c.update(1.0, 0.0, 0.1, reference_rate=0.3, measurement_rate=1.1)
    assert c.error_rate == 0.3 - 1.1
    expected = 0.3 - 1.1 if on == "error" else -1.1
    assert c.d_term == c.gains.kd * expected
    c.update(1.0, 0.0, 0.1, measurement_rate=2.0)  # reference_rate defaults to 0
    assert c.error_rate == -2.0


@CONTROLLERS
def test_derivative_on_measurement_ignores_reference_steps(make):
    c = make(PIDConfig(BASE.gains, derivative_on="measurement"))
    c.update(0.0, 0.5, 0.01)
    c.update(10.0, 0.5, 0.01)  # a reference step, measurement unchanged
    assert c.d_term == 0.0
    assert c.error_rate == pytest.approx(1000.0)  # the error rate still sees the step


@CONTROLLERS
def test_derivative_filter(make):
    tau, dt = 0.05, 0.01
    c = make(PIDConfig(BASE.gains, derivative_filter_tau=tau))
    c.update(0.0, 0.0, dt, measurement_rate=-1.0)  # raw de/dt = 1: filter starts there
    assert c.error_rate == 1.0
    c.update(0.0, 0.0, dt, measurement_rate=-3.0)  # raw 3
    assert c.error_rate == pytest.approx(1.0 + dt / (tau + dt) * (3.0 - 1.0), abs=1e-15)
    for _ in range(2000):
        c.update(0.0, 0.0, dt, measurement_rate=-3.0)
    assert c.error_rate == pytest.approx(3.0, abs=1e-12)


@CONTROLLERS
def test_output_and_integral_clamps_and_conditional_integration(make):
    cfg = PIDConfig(
        BASE.gains,
        output_limits=(-1.0, 1.0),
        integral_limits=(-0.5, 0.5),
        derivative_on="measurement",
    )  # constant measurement: D = 0 throughout
    c = make(cfg)
    for _ in range(5):
        u = c.update(5.0, 0.0, 0.1)
        assert u == 1.0
    # saturated high with positive error: the integral is held, not wound up
    held = c.i_term
    assert held == 0.0  # held from the very first, saturated, step
    c.update(5.0, 0.0, 0.1)
    assert c.i_term == held
    # error reverses: integration resumes at once (no unwinding delay)
    c.update(-0.1, 0.0, 0.1)
    assert c.i_term == pytest.approx(held - c.gains.ki * 0.1 * 0.1, abs=1e-15)


@CONTROLLERS
def test_integral_limits_clamp_stored_term(make):
    c = make(PIDConfig(BASE.gains, integral_limits=(-0.2, 0.3)))
    for _ in range(50):
        c.update(1.0, 0.0, 0.1)
    assert c.i_term == 0.3
    for _ in range(100):
        c.update(-1.0, 0.0, 0.1)
    assert c.i_term == -0.2


@CONTROLLERS
@settings(max_examples=60, deadline=None)
@given(
    seq=st.lists(
        st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(1e-4, 0.5)),
        min_size=1,
        max_size=40,
    ),
    limits=st.tuples(st.floats(-5, -0.1), st.floats(0.1, 5)),
    ilimits=st.tuples(st.floats(-2, -0.01), st.floats(0.01, 2)),
    on=st.sampled_from(["error", "measurement"]),
    tau=st.sampled_from([0.0, 0.02]),
)
def test_invariants_on_random_sequences(make, seq, limits, ilimits, on, tau):
    cfg = PIDConfig(
        BASE.gains,
        output_limits=limits,
        integral_limits=ilimits,
        derivative_on=on,
        derivative_filter_tau=tau,
    )
    c = make(cfg)
    first = [c.update(r, y, dt) for r, y, dt in seq]
    for u in first:
        assert limits[0] <= u <= limits[1]
    assert ilimits[0] <= c.i_term <= ilimits[1]
    assert min(c.gains.kp, c.gains.ki, c.gains.kd) >= 0.0
    assert c.output == min(max(c.p_term + c.i_term + c.d_term, limits[0]), limits[1])
    c.reset()
    again = [c.update(r, y, dt) for r, y, dt in seq]
    assert again == first  # reset forgets everything; no hidden state, no randomness


@CONTROLLERS
def test_bad_arguments(make):
    c = make(BASE)
    with pytest.raises(ValueError, match="dt must be > 0"):
        c.update(1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="reference must be a finite"):
        c.update(math.nan, 0.0, 0.1)
    with pytest.raises(ValueError, match="reference_rate given without measurement_rate"):
        c.update(1.0, 0.0, 0.1, reference_rate=1.0)


@CONTROLLERS
def test_closed_loop_removes_steady_state_error(make):
    # first-order plant x' = -x + u + d with a constant disturbance d = -0.5: the
    # integral action drives the error to zero (exact Euler discretisation of the plant).
    c = make(BASE)
    x, dt = 0.0, 0.01
    a = math.exp(-dt)
    for _ in range(6000):
        u = c.update(1.0, x, dt)
        x = a * x + (1 - a) * (u - 0.5)
    assert abs(1.0 - x) < 1e-6


# ------------------------------------------------------------------ PID by hand
def test_pid_by_hand():
    c = PID(PIDConfig(PIDGains(2.0, 1.0, 0.5), output_limits=(-10.0, 10.0)))
    # step 1: e = 1, I = 0.1, D = 0 -> u = 2.1
    assert c.update(1.0, 0.0, 0.1) == pytest.approx(2.1, abs=1e-15)
    # step 2: e = 0.5, de = -5, I = 0.15, D = -2.5 -> u = 1 + 0.15 - 2.5 = -1.35
    assert c.update(1.0, 0.5, 0.1) == pytest.approx(-1.35, abs=1e-15)
    assert (c.p_term, c.i_term, c.d_term) == pytest.approx((1.0, 0.15, -2.5), abs=1e-15)


def test_config_validation():
    with pytest.raises(ConfigError, match="output_limits needs low < high"):
        PIDConfig(BASE.gains, output_limits=(1.0, -1.0))
    with pytest.raises(ConfigError, match="derivative_on"):
        PIDConfig(BASE.gains, derivative_on="rate")
    with pytest.raises(ConfigError, match="derivative_filter_tau must be >= 0"):
        PIDConfig(BASE.gains, derivative_filter_tau=-1.0)
    with pytest.raises(ConfigError, match=r"PIDGains\.kp must be a finite"):
        PIDGains(math.inf, 0.0, 0.0)
    with pytest.raises(ConfigError, match="FuzzyPIDConfig: initial gains must be >= 0"):
        FuzzyPIDConfig(PIDConfig(PIDGains(-1.0, 0, 0)), 1, 1, 1, 1, 1)
    with pytest.raises(ConfigError, match="ke must be > 0"):
        FuzzyPIDConfig(BASE, 0.0, 1, 1, 1, 1)
    dimmer_like = paper_tuner().replace(
        outputs=paper_tuner().outputs[:1],
        rules=tuple(Rule(r.antecedent, r.consequent[:1]) for r in paper_tuner().rules),
    )
    with pytest.raises(ConfigError, match=r"2 inputs .* and 3 outputs"):
        FuzzyPIDConfig(BASE, 1, 1, 1, 1, 1, tuner=dimmer_like)


# ------------------------------------------------------------------ fuzzy PID
def _silent_tuner() -> FuzzyEngine:
    """The paper tuner with every rule weight 0: no rule fires, every output is the
    middle of its (symmetric) universe, 0.0 exactly."""
    t = paper_tuner()
    return t.replace(rules=tuple(Rule(r.antecedent, r.consequent, 0.0) for r in t.rules))


@pytest.mark.parametrize("on", ["error", "measurement"])
@pytest.mark.parametrize("tau", [0.0, 0.03])
@pytest.mark.parametrize("how", ["silent tuner", "zero scales"])
def test_fuzzy_pid_with_zero_tuner_equals_pid_exactly(on, tau, how):
    cfg = PIDConfig(
        PIDGains(1.5, 0.7, 0.2),
        output_limits=(-2.0, 2.0),
        integral_limits=(-1.0, 1.0),
        derivative_on=on,
        derivative_filter_tau=tau,
    )
    if how == "silent tuner":
        fcfg = FuzzyPIDConfig(cfg, 1.0, 1.0, 3.0, 3.0, 3.0, tuner=_silent_tuner())
    else:
        fcfg = FuzzyPIDConfig(cfg, 1.0, 1.0, 0.0, 0.0, 0.0)
    a, b = PID(cfg), FuzzyPID(fcfg)
    rng = np.random.default_rng(0)
    for k in range(400):
        r, y, dt = np.sin(0.05 * k), rng.normal(0, 1), 0.01 + 0.01 * rng.random()
        rates = (
            {}
            if k % 3
            else {"reference_rate": 0.05 * np.cos(0.05 * k), "measurement_rate": rng.normal()}
        )
        assert a.update(r, y, dt, **rates) == b.update(r, y, dt, **rates)
        assert (a.p_term, a.i_term, a.d_term) == (b.p_term, b.i_term, b.d_term)
        assert a.gains == b.gains == cfg.gains


def test_fuzzy_pid_gain_law_against_numpy_engine():
    tuner = paper_tuner()
    cfg = FuzzyPIDConfig(
        PIDConfig(PIDGains(1.0, 0.2, 0.3)),
        ke=1.5,
        kec=0.25,
        scale_kp=0.5,
        scale_ki=0.4,
        scale_kd=0.1,
    )
    c = FuzzyPID(cfg)
    rng = np.random.default_rng(1)
    for _ in range(100):
        c.update(rng.uniform(-4, 4), rng.uniform(-4, 4), 0.02)
        e_q = min(max(1.5 * c.error, -3.0), 3.0)
        ec_q = min(max(0.25 * c.error_rate, -3.0), 3.0)
        assert (c.e_q, c.ec_q) == (e_q, ec_q)
        dk = tuner.evaluate({"e": e_q, "ec": ec_q}, backend="numpy")
        for name, k0, s, got in (
            ("dKp", 1.0, 0.5, c.gains.kp),
            ("dKi", 0.2, 0.4, c.gains.ki),
            ("dKd", 0.3, 0.1, c.gains.kd),
        ):
            assert got == pytest.approx(
                max(k0 + s * float(dk[name]), 0.0), abs=s * FUZZY_ROUNDOFF_ATOL
            )


def test_fuzzy_pid_gains_never_negative():
    # K0 = 0: wherever the tuner asks for a negative change the gain is clamped at 0
    cfg = FuzzyPIDConfig(PIDConfig(PIDGains(0.0, 0.0, 0.0)), 1.0, 1.0, 1.0, 1.0, 1.0)
    c = FuzzyPID(cfg)
    seen_clamp = seen_positive = False
    for e in np.linspace(-3, 3, 25):
        c.reset()
        c.update(e, 0.0, 0.1)
        assert min(c.gains.kp, c.gains.ki, c.gains.kd) >= 0.0
        seen_clamp |= c.delta_gains.kp < 0 and c.gains.kp == 0.0
        seen_positive |= c.delta_gains.kp > 0 and c.gains.kp == c.delta_gains.kp
    assert seen_clamp and seen_positive


def test_fuzzy_pid_quantisation_saturates():
    c = FuzzyPID(FuzzyPIDConfig(BASE, 1.0, 1.0, 1.0, 1.0, 1.0))
    c.update(100.0, 0.0, 0.1, measurement_rate=-1e6)
    assert (c.e_q, c.ec_q) == (3.0, 3.0)
