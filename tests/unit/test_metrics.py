"""Tests of slungload.metrics against signals with known answers, plus invariants."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slungload import metrics
from slungload.errors import SlungloadError
from tests.tolerances import (
    METRIC_QUADRATURE_RTOL,
    METRIC_ROUNDOFF_RTOL,
    OVERSHOOT_SAMPLED_RTOL,
    TIME_METRIC_ATOL_STEPS,
)

DT = 1e-3


def grid(duration: float, dt: float = DT, t0: float = 0.0) -> np.ndarray:
    """Uniform time grid from t0 to t0 + duration inclusive."""
    n = round(duration / dt)
    return t0 + dt * np.arange(n + 1)


# --------------------------------------------------------------------------- #
# Settling time
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("e0", [2.0, -0.7])
@pytest.mark.parametrize("tau", [0.5, 1.5])
def test_settling_first_order_two_percent(e0: float, tau: float) -> None:
    t = grid(20.0)
    e = e0 * np.exp(-t / tau)
    expected = tau * math.log(1 / 0.02)
    ts = metrics.settling_time(t, e, band_rel=0.02, band_abs=0.0)
    assert ts == pytest.approx(expected, abs=TIME_METRIC_ATOL_STEPS * DT)
    # A sample time at or after the true crossing, never before.
    assert expected <= ts <= expected + TIME_METRIC_ATOL_STEPS * DT


def test_settling_band_abs_dominates() -> None:
    t = grid(20.0)
    tau = 1.0
    e = np.exp(-t / tau)  # 2 % of e0 is 0.02 < band_abs = 0.1
    ts = metrics.settling_time(t, e, band_rel=0.02, band_abs=0.1)
    assert ts == pytest.approx(tau * math.log(10.0), abs=TIME_METRIC_ATOL_STEPS * DT)


def test_settling_measured_from_t0() -> None:
    t = grid(20.0, t0=5.0)
    e = np.exp(-(t - 5.0))
    ts = metrics.settling_time(t, e, band_abs=0.0)
    assert ts == pytest.approx(math.log(50.0), abs=TIME_METRIC_ATOL_STEPS * DT)


def test_settling_t_start_step_applied_later() -> None:
    t = grid(20.0)
    t_step = 2.0
    e = np.where(t < t_step, 0.0, np.exp(-(t - t_step)))
    ts = metrics.settling_time(t, e, band_abs=0.0, t_start=t_step)
    # Measured from t[0], not from t_start.
    assert ts == pytest.approx(t_step + math.log(50.0), abs=TIME_METRIC_ATOL_STEPS * DT)
    # Without t_start e0 = 0 and the band is 0: the decaying tail is never inside.
    assert metrics.settling_time(t, e, band_abs=0.0) == math.inf


def test_settling_never_settles_is_inf() -> None:
    t = grid(10.0)
    assert metrics.settling_time(t, np.ones_like(t)) == math.inf
    # Inside for a while, then leaves the band at the end.
    e = np.where(t < 9.0, 0.0, 1.0)
    e[0] = 1.0
    assert metrics.settling_time(t, e) == math.inf


def test_settling_always_inside_is_zero() -> None:
    t = grid(10.0)
    assert metrics.settling_time(t, 0.01 * np.sin(t)) == 0.0
    assert metrics.settling_time(t, np.zeros_like(t)) == 0.0


def test_settling_is_inclusive_at_band_edge() -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0])
    e = np.array([1.0, 0.5, 0.02, 0.02])
    assert metrics.settling_time(t, e, band_rel=0.02, band_abs=0.0) == 2.0


def test_settling_moving_reference_damped_sinusoid() -> None:
    # Error of a lightly damped loop tracking a ramp: the reference keeps moving,
    # the error alone decides. Settled once the envelope exp(-t) <= 2 %; the
    # actual crossing is the last sample where |e| > band, at or before that.
    t = grid(20.0)
    e = np.exp(-t) * np.cos(3.0 * t)
    ts = metrics.settling_time(t, e, band_abs=0.0)
    assert ts <= math.log(50.0) + TIME_METRIC_ATOL_STEPS * DT
    tail = np.abs(e[t >= ts])
    assert np.all(tail <= 0.02)
    assert abs(e[np.searchsorted(t, ts) - 1]) > 0.02


# --------------------------------------------------------------------------- #
# Overshoot
# --------------------------------------------------------------------------- #


def second_order_step_error(t: np.ndarray, zeta: float, wn: float = 1.0) -> np.ndarray:
    """Error 1 - y of the unit step response of wn^2 / (s^2 + 2 zeta wn s + wn^2)."""
    wd = wn * math.sqrt(1 - zeta**2)
    phi = math.acos(zeta)
    return np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / math.sqrt(1 - zeta**2)


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.5, 0.7])
def test_overshoot_second_order(zeta: float) -> None:
    t = grid(40.0)
    e = second_order_step_error(t, zeta)
    assert e[0] == pytest.approx(1.0, rel=METRIC_ROUNDOFF_RTOL)
    expected = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert metrics.overshoot(t, e) == pytest.approx(expected, rel=OVERSHOOT_SAMPLED_RTOL)
    assert metrics.overshoot_percent(t, e) == pytest.approx(
        100 * expected, rel=OVERSHOOT_SAMPLED_RTOL
    )
    # The same for the opposite sign convention and for a step of 3 m.
    assert metrics.overshoot(t, -3.0 * e) == pytest.approx(3 * expected, rel=OVERSHOOT_SAMPLED_RTOL)
    assert metrics.overshoot_percent(t, -3.0 * e) == pytest.approx(
        100 * expected, rel=OVERSHOOT_SAMPLED_RTOL
    )


def test_overshoot_none_for_monotone_decay() -> None:
    t = grid(10.0)
    e = np.exp(-t)
    assert metrics.overshoot(t, e) == 0.0
    assert metrics.overshoot_percent(t, e) == 0.0


def test_overshoot_zero_initial_error_uses_first_excursion() -> None:
    # A reference that starts at the vehicle: the error first opens up (+), the
    # controller catches up and overshoots to -0.25.
    t = grid(10.0)
    e = np.sin(t) * np.exp(-0.5 * t)
    expected = -float(np.min(e))
    assert expected > 0
    assert metrics.overshoot(t, e) == expected
    assert math.isnan(metrics.overshoot_percent(t, e))


def test_overshoot_all_zero() -> None:
    t = grid(1.0)
    assert metrics.overshoot(t, np.zeros_like(t)) == 0.0
    assert math.isnan(metrics.overshoot_percent(t, np.zeros_like(t)))


# --------------------------------------------------------------------------- #
# Integral and mean figures
# --------------------------------------------------------------------------- #


def test_ramp_iae_itae_rmse() -> None:
    a, duration = 0.3, 10.0
    t = grid(duration)
    e = a * t
    # Trapezoid is exact for the linear |e|.
    assert metrics.iae(t, e) == pytest.approx(a * duration**2 / 2, rel=METRIC_ROUNDOFF_RTOL)
    # integral t * a t dt = a T^3 / 3
    assert metrics.itae(t, e) == pytest.approx(a * duration**3 / 3, rel=METRIC_QUADRATURE_RTOL)
    # sqrt(integral a^2 t^2 dt / T) = a T / sqrt(3)
    assert metrics.rmse(t, e) == pytest.approx(
        a * duration / math.sqrt(3), rel=METRIC_QUADRATURE_RTOL
    )


def test_itae_weights_from_t0() -> None:
    t = grid(10.0)
    e = 0.3 * t
    shifted = metrics.itae(t + 100.0, e)
    assert shifted == pytest.approx(metrics.itae(t, e), rel=METRIC_QUADRATURE_RTOL)


def test_sinusoid_rms() -> None:
    amplitude, w = 0.7, 2.0
    periods = 5
    n = 10_000
    t = np.linspace(0.0, periods * 2 * math.pi / w, n + 1)
    x = amplitude * np.sin(w * t + 0.4)
    # The trapezoid rule is exact for a trigonometric polynomial over whole periods.
    assert metrics.rms(t, x) == pytest.approx(amplitude / math.sqrt(2), rel=METRIC_ROUNDOFF_RTOL)
    assert metrics.rmse(t, x) == pytest.approx(amplitude / math.sqrt(2), rel=METRIC_ROUNDOFF_RTOL)


def test_steady_state_error_constant() -> None:
    t = grid(30.0)
    e = np.full_like(t, -0.3)
    assert metrics.steady_state_error(t, e) == pytest.approx(0.3, rel=METRIC_ROUNDOFF_RTOL)


def test_steady_state_error_ignores_transient() -> None:
    t = grid(30.0)
    e = np.where(t < 20.0 - 0.5 * DT, 5.0, 0.04)
    assert metrics.steady_state_error(t, e, window=10.0) == pytest.approx(
        0.04, rel=METRIC_ROUNDOFF_RTOL
    )
    # The whole record is allowed as a window.
    assert metrics.steady_state_error(t, e, window=30.0) > 0.04


def test_steady_state_error_is_time_weighted() -> None:
    # Non-uniform samples: 0 on [0, 1], 1 on a dense cluster at the end.
    t = np.concatenate([[0.0], np.linspace(1.0, 1.001, 101)])
    e = np.concatenate([[0.0], np.ones(101)])
    # Mean over [0, 1.001]: the ramp 0 -> 1 on [0, 1] gives 0.5, then 0.001 of 1.
    assert metrics.steady_state_error(t, e, window=1.001) == pytest.approx(
        (0.5 + 0.001) / 1.001, rel=METRIC_ROUNDOFF_RTOL
    )


# --------------------------------------------------------------------------- #
# Swing figures
# --------------------------------------------------------------------------- #


def test_swing_peak_and_steady_of_sinusoid() -> None:
    amplitude = math.radians(0.53)
    t = grid(40.0)
    x = amplitude * np.sin(math.pi * t)  # zeros on the grid every 1 s
    assert metrics.peak_abs(t, x) == pytest.approx(amplitude, rel=OVERSHOOT_SAMPLED_RTOL)
    # Mean |A sin| over whole half periods is 2 A / pi.
    assert metrics.steady_swing(t, x, window=10.0) == pytest.approx(
        2 * amplitude / math.pi, rel=METRIC_QUADRATURE_RTOL
    )
    assert metrics.steady_swing_peak(t, x, window=10.0) == pytest.approx(
        amplitude, rel=OVERSHOOT_SAMPLED_RTOL
    )


def test_swing_response_time_decay_to_zero() -> None:
    peak, tau, duration, window = math.radians(5.0), 2.0, 40.0, 10.0
    t = grid(duration)
    x = -peak * np.exp(-t / tau)
    steady_amp = peak * math.exp(-(duration - window) / tau)
    band = max(0.02 * peak, math.radians(0.5))
    expected = tau * math.log(peak / (steady_amp + band))
    got = metrics.swing_response_time(t, x, window=window)
    assert got == pytest.approx(expected, abs=TIME_METRIC_ATOL_STEPS * DT)


def test_swing_response_time_band_rel_dominates() -> None:
    peak, tau = math.radians(40.0), 2.0
    t = grid(60.0)
    x = peak * np.exp(-t / tau)
    # 2 % of 40 deg = 0.8 deg > 0.5 deg; the steady amplitude is ~1e-7 of the peak.
    steady_amp = peak * math.exp(-50.0 / tau)
    expected = tau * math.log(peak / (steady_amp + 0.02 * peak))
    got = metrics.swing_response_time(t, x, window=10.0, band_rel=0.02)
    assert got == pytest.approx(expected, abs=TIME_METRIC_ATOL_STEPS * DT)


def test_swing_response_time_on_a_cone() -> None:
    # Start-up swing that decays onto the steady helix cone: each component keeps
    # oscillating with the cone amplitude, the response time is still finite and
    # lies where the decaying part has come down to about the band.
    cone, w = math.radians(0.53), 0.3
    peak, tau = math.radians(5.0), 3.0
    t = grid(60.0)
    beta = cone * np.cos(w * t) + peak * np.exp(-t / tau) * np.sin(8.0 * t)
    got = metrics.swing_response_time(t, beta, window=10.0)
    # Transient below the 0.5 deg band (ignoring the cone) at tau ln(10).
    assert 0.0 < got <= tau * math.log(peak / math.radians(0.5)) + TIME_METRIC_ATOL_STEPS * DT
    steady_amp = metrics.steady_swing_peak(t, beta, window=10.0)
    assert np.all(np.abs(beta[t >= got]) <= steady_amp + math.radians(0.5))
    assert abs(beta[np.searchsorted(t, got) - 1]) > steady_amp + math.radians(0.5)


def test_cable_tilt_helix_cone() -> None:
    cone, w = math.radians(0.53), 0.3
    t = grid(30.0)
    # Small-angle load offset along the outward radius: beta ~ cone cos, alpha ~ -cone sin.
    beta = np.arcsin(math.sin(cone) * np.cos(w * t))
    alpha = -np.arctan2(math.sin(cone) * np.sin(w * t), math.cos(cone))
    tilt = metrics.cable_tilt(alpha, beta)
    np.testing.assert_allclose(tilt, cone, rtol=METRIC_ROUNDOFF_RTOL * 1e3)
    # Each component oscillates: its steady mean |angle| is ~2/pi of the cone.
    assert metrics.steady_swing(t, beta) < 0.7 * cone
    assert metrics.steady_swing(t, metrics.cable_tilt(alpha, beta)) == pytest.approx(
        cone, rel=METRIC_ROUNDOFF_RTOL * 1e3
    )


def test_cable_tilt_agrees_with_arccos() -> None:
    rng = np.random.default_rng(7)
    a, b = rng.uniform(-1.0, 1.0, (2, 50))
    np.testing.assert_allclose(
        metrics.cable_tilt(a, b), np.arccos(np.cos(a) * np.cos(b)), rtol=METRIC_ROUNDOFF_RTOL * 1e3
    )


# --------------------------------------------------------------------------- #
# Control effort and aggregates
# --------------------------------------------------------------------------- #


def test_control_effort_constant_inputs() -> None:
    hover = 19.62
    t = grid(5.0)
    u = np.tile([hover + 1.0, -2.0, 3.0, 0.0], (t.size, 1))
    effort = metrics.control_effort(t, u, hover)
    assert list(effort) == ["U1", "U2", "U3", "U4"]
    expected = {"U1": 5.0, "U2": 10.0, "U3": 15.0, "U4": 0.0}
    for key, value in expected.items():
        assert effort[key] == pytest.approx(value, rel=METRIC_ROUNDOFF_RTOL, abs=0.0)


def helix_run(duration: float = 40.0) -> tuple[np.ndarray, ...]:
    t = grid(duration, dt=0.01)
    ref = np.column_stack([np.cos(0.3 * t), np.sin(0.3 * t), 0.4 * t + 3])
    pos = ref - np.column_stack([np.exp(-t), 0.5 * np.sin(t) * np.exp(-t), 3 * np.exp(-t / 4)])
    angles = np.column_stack(
        [
            -math.radians(0.53) * np.sin(0.3 * t),
            math.radians(0.53) * np.cos(0.3 * t) + math.radians(5) * np.exp(-t) * np.sin(8 * t),
        ]
    )
    u = np.tile([19.62, 0.0, 0.1, 0.0], (t.size, 1))
    return t, pos, ref, angles, u


POSITION_KEYS = {
    "settling_time",
    "overshoot",
    "overshoot_percent",
    "rmse",
    "iae",
    "itae",
    "steady_state_error",
}
SWING_KEYS = {"peak", "steady", "steady_peak", "response_time", "rms"}


def assert_plain_floats(tree: dict) -> None:
    for value in tree.values():
        if isinstance(value, dict):
            assert_plain_floats(value)
        else:
            assert type(value) is float


def test_position_metrics_keys_and_values() -> None:
    t, pos, ref, _, _ = helix_run()
    out = metrics.position_metrics(t, pos, ref)
    assert list(out) == ["x", "y", "z"]
    for axis in out.values():
        assert set(axis) == POSITION_KEYS
    assert_plain_floats(out)
    # x error exp(-t), e0 = 1, band 0.02 m: ln(50).
    assert out["x"]["settling_time"] == pytest.approx(math.log(50.0), abs=0.01)
    # y starts at the reference: no step, percent is nan.
    assert math.isnan(out["y"]["overshoot_percent"])
    # z error 3 exp(-t/4), band 0.06 m: 4 ln(50).
    assert out["z"]["settling_time"] == pytest.approx(4 * math.log(50.0), abs=0.01)
    assert out["x"]["settling_time"] == metrics.settling_time(t, ref[:, 0] - pos[:, 0])


def test_swing_and_all_metrics_json() -> None:
    t, pos, ref, angles, u = helix_run()
    swing = metrics.swing_metrics(t, angles)
    assert list(swing) == ["alpha", "beta"]
    for entry in swing.values():
        assert set(entry) == SWING_KEYS
    assert swing["beta"]["peak"] > swing["beta"]["steady_peak"] >= swing["beta"]["steady"]
    out = metrics.all_metrics(t, pos, ref, angles, u, 19.62)
    assert set(out) == {"position", "swing", "effort"}
    assert list(out["swing"]) == ["alpha", "beta", "tilt"]
    assert out["swing"]["tilt"]["steady"] == pytest.approx(math.radians(0.53), rel=1e-3)
    assert_plain_floats(out)
    text = json.dumps(out)
    assert json.loads(text)["swing"]["alpha"] == swing["alpha"]
    assert set(metrics.all_metrics(t, pos, ref, angles)) == {"position", "swing"}


def test_single_column_and_custom_names() -> None:
    t = grid(20.0)
    out = metrics.position_metrics(t, np.zeros_like(t), np.exp(-t), axes=("z",), window=5.0)
    assert list(out) == ["z"]
    swing = metrics.swing_metrics(t, np.exp(-t), names=("theta_load",), window=5.0)
    assert list(swing) == ["theta_load"]


# --------------------------------------------------------------------------- #
# Bad input
# --------------------------------------------------------------------------- #

T_OK = np.linspace(0.0, 1.0, 11)
E_OK = np.linspace(1.0, 0.0, 11)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: metrics.rmse(T_OK, E_OK[:-1]), "error"),
        (lambda: metrics.rmse([0.0], [1.0]), "at least 2"),
        (lambda: metrics.rmse([0.0, 1.0, 1.0], [1.0, 2.0, 3.0]), "strictly increasing"),
        (lambda: metrics.rmse([0.0, 2.0, 1.0], [1.0, 2.0, 3.0]), "strictly increasing"),
        (lambda: metrics.rmse([0.0, np.nan], [1.0, 2.0]), "t must be finite"),
        (lambda: metrics.iae(T_OK, np.where(T_OK > 0.5, np.nan, 1.0)), r"error\[6\]"),
        (lambda: metrics.itae(T_OK, np.full(11, np.inf)), "error must be finite"),
        (lambda: metrics.iae(T_OK.reshape(11, 1), E_OK), "shape"),
        (lambda: metrics.iae(T_OK, np.ones((11, 2))), "error must have shape"),
        (lambda: metrics.iae(T_OK, ["a"] * 11), "error must be an array"),
        (lambda: metrics.settling_time(T_OK, E_OK, band_rel=-0.1), "band_rel"),
        (lambda: metrics.settling_time(T_OK, E_OK, band_abs=math.nan), "band_abs"),
        (lambda: metrics.settling_time(T_OK, E_OK, t_start=2.0), "t_start"),
        (lambda: metrics.steady_state_error(T_OK, E_OK, window=2.0), "window"),
        (lambda: metrics.steady_state_error(T_OK, E_OK, window=0.0), "window"),
        (lambda: metrics.steady_state_error(T_OK, E_OK, window=0.05), "fewer than 2"),
        (lambda: metrics.swing_response_time(T_OK, E_OK, window=5.0), "window"),
        (lambda: metrics.control_effort(T_OK, np.ones((11, 3)), 1.0), r"\(N, 4\)"),
        (lambda: metrics.control_effort(T_OK, np.ones((11, 4)), math.inf), "u_hover"),
        (
            lambda: metrics.position_metrics(T_OK, np.ones((11, 3)), np.ones((11, 2))),
            "pos and pos_ref",
        ),
        (lambda: metrics.position_metrics(T_OK, np.ones((11, 2)), np.ones((11, 2))), "axes"),
        (lambda: metrics.position_metrics(T_OK, np.ones((10, 3)), np.ones((10, 3))), "pos"),
        (lambda: metrics.swing_metrics(T_OK, np.ones((11, 2)), names="ab"), "names"),
        (
            lambda: metrics.swing_metrics(T_OK, np.ones((11, 2)), names=("a", "a"), window=0.5),
            "repeat",
        ),
        (lambda: metrics.cable_tilt([0.0, 1.0], [0.0]), "same shape"),
        (lambda: metrics.cable_tilt([0.0, np.nan], [0.0, 0.0]), "alpha"),
        (
            lambda: metrics.all_metrics(
                T_OK, np.ones((11, 3)), np.ones((11, 3)), np.ones((11, 2)), u=np.ones((11, 4))
            ),
            "u_hover",
        ),
        (
            lambda: metrics.all_metrics(T_OK, np.ones((11, 3)), np.ones((11, 3)), np.ones((11, 3))),
            "angles",
        ),
    ],
)
def test_bad_input_raises_value_error_naming_argument(call, match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        call()
    assert isinstance(info.value, SlungloadError)


# --------------------------------------------------------------------------- #
# Properties
# --------------------------------------------------------------------------- #


@st.composite
def records(
    draw: st.DrawFn, min_size: int = 2, max_size: int = 60
) -> tuple[np.ndarray, np.ndarray]:
    """A non-uniform time grid (s) and a finite error signal on it."""
    n = draw(st.integers(min_size, max_size))
    t0 = draw(st.floats(-100.0, 100.0))
    steps = draw(st.lists(st.floats(1e-3, 2.0), min_size=n - 1, max_size=n - 1))
    # Magnitudes below 1e-6 become 0: scaling a subnormal by c underflows and
    # flips the sign test of the overshoot, an artefact of the input, not a bug.
    values = draw(
        st.lists(
            st.floats(-1e3, 1e3).map(lambda v: 0.0 if abs(v) < 1e-6 else v),
            min_size=n,
            max_size=n,
        )
    )
    t = t0 + np.concatenate([[0.0], np.cumsum(steps)])
    return t, np.array(values)


bands = st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 10.0))


@given(records(), bands)
def test_settling_time_in_range_and_a_sample_time(rec, band) -> None:
    t, e = rec
    ts = metrics.settling_time(t, e, *band)
    if ts == math.inf:
        assert abs(e[-1]) > max(band[0] * abs(e[0]), band[1])
        return
    assert 0.0 <= ts <= t[-1] - t[0]
    k = int(np.argmin(np.abs((t - t[0]) - ts)))
    assert t[k] - t[0] == ts
    limit = max(band[0] * abs(e[0]), band[1])
    assert np.all(np.abs(e[k:]) <= limit)
    assert k == 0 or abs(e[k - 1]) > limit


@given(records(), bands, st.integers(-20, 20))
def test_settling_time_invariant_under_exact_scaling(rec, band, k) -> None:
    # c = 2**k scales exactly in binary floating point, so the band test
    # |c e| <= max(r |c e0|, c a) is decided exactly as before.
    t, e = rec
    c = 2.0**k
    assert metrics.settling_time(t, c * e, band[0], c * band[1]) == metrics.settling_time(
        t, e, *band
    )


@given(records(), bands)
def test_figures_invariant_under_sign_flip(rec, band) -> None:
    t, e = rec
    assert metrics.settling_time(t, -e, *band) == metrics.settling_time(t, e, *band)
    assert metrics.overshoot(t, -e) == metrics.overshoot(t, e)
    for f in (metrics.rmse, metrics.iae, metrics.itae):
        assert f(t, -e) == f(t, e)


@given(records(), st.floats(0.0, 0.5), st.floats(0.0, 0.5), st.floats(0.0, 5.0))
def test_settling_time_monotone_in_band(rec, r1, dr, a) -> None:
    t, e = rec
    assert metrics.settling_time(t, e, r1 + dr, a) <= metrics.settling_time(t, e, r1, a)


@given(records(), st.floats(-1e3, 1e3))
def test_settling_time_independent_of_clock_origin(rec, shift) -> None:
    t, e = rec
    ts = metrics.settling_time(t, e)
    shifted = metrics.settling_time(t + shift, e)
    if ts == math.inf:
        assert shifted == math.inf
    else:
        # Same sample (any other sample is at least one step away); round-off only.
        assert shifted == pytest.approx(ts, abs=0.5 * float(np.min(np.diff(t))))


@given(records())
def test_integral_figures_nonnegative_and_bounded(rec) -> None:
    t, e = rec
    duration = float(t[-1] - t[0])
    peak = float(np.max(np.abs(e)))
    slack = 1 + METRIC_ROUNDOFF_RTOL
    value_iae = metrics.iae(t, e)
    value_rmse = metrics.rmse(t, e)
    assert 0.0 <= value_iae <= peak * duration * slack
    assert 0.0 <= metrics.itae(t, e) <= peak * duration**2 * slack
    assert 0.0 <= value_rmse <= peak * slack
    # Cauchy-Schwarz: the mean |e| is at most the RMS.
    assert value_iae / duration <= value_rmse * slack + 1e-300
    assert 0.0 <= metrics.steady_state_error(t, e, window=duration) <= peak * slack
    assert 0.0 <= metrics.overshoot(t, e) <= peak


@given(records(), st.floats(1e-3, 1e3))
def test_scaling_scales_integral_figures(rec, c) -> None:
    t, e = rec
    for f in (metrics.rmse, metrics.iae, metrics.itae, metrics.overshoot):
        assert f(t, c * e) == pytest.approx(c * f(t, e), rel=METRIC_ROUNDOFF_RTOL, abs=1e-300)


@given(records(min_size=3), st.data())
def test_swing_figures_ordered(rec, data) -> None:
    t, x = rec
    x = np.radians(x / 100)  # up to 10 deg
    m = data.draw(st.integers(0, len(t) - 2))
    window = float(t[-1] - t[m])
    out = metrics.swing_metrics(t, x, names=("a",), window=window)["a"]
    assert out["peak"] >= out["steady_peak"] >= out["steady"] * (1 - METRIC_ROUNDOFF_RTOL) >= 0.0
    assert out["peak"] >= out["rms"] * (1 - METRIC_ROUNDOFF_RTOL)
    # Finite by construction and before the final window starts.
    assert 0.0 <= out["response_time"] <= t[m] - t[0]


@settings(max_examples=50)
@given(records(), st.floats(-50.0, 50.0))
def test_control_effort_nonnegative(rec, hover) -> None:
    t, e = rec
    u = np.column_stack([e, e, -e, 0.5 * e])
    effort = metrics.control_effort(t, u, hover)
    assert all(v >= 0.0 for v in effort.values())
    assert effort["U2"] == effort["U3"] == pytest.approx(2 * effort["U4"], rel=METRIC_ROUNDOFF_RTOL)


@pytest.mark.parametrize("level", [1e-200, 1.0, 1e200])
def test_rms_neither_overflows_nor_underflows(level: float) -> None:
    t = grid(1.0)
    assert metrics.rmse(t, np.full_like(t, -level)) == pytest.approx(
        level, rel=METRIC_ROUNDOFF_RTOL
    )
