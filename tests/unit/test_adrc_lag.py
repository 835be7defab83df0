"""ADRC behind a first-order actuator lag: why the default flies the full plant.

One channel, ``y'' = v_a``, ``v_a' = (u - v_a) / tau`` (the rotors' 30 ms of
``realistic``), ``u`` the ADRC output, held over each 1 ms period. The reference is
the closed loop's linear map over one period, built by hand from the module
docstring's equations (forward-Euler ESO, the law, the lag model) and the plant's
exact zero-order-hold discretisation (``scipy.linalg.expm``): its spectral radius
gives the growth rate of the channel flown by :class:`ADRC`. At the attitude
bandwidths (wc 20, wo 100 rad/s) an ESO that does not model the lag is unstable; one
that does (``input_lag = tau``) is stable, as the separation of observer and law
predicts (the law on the lagged plant: ``tau s^3 + s^2 + 2 wc s + wc^2``, stable while
``2 wc > tau wc^2``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import slungload
from slungload.control.adrc import ADRC, ADRCConfig, ADRCController
from slungload.studies.arena import arena_scenario

TAU, DT = 0.03, 0.001  # s: realistic's motor time constant, the attitude period
WC, WO = 20.0, 100.0  # rad/s: the default tilt bandwidths


def _plant_step() -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH of ``[y, yd, v_a]`` over ``DT`` with ``u`` held: ``s+ = Phi s + Gam u``."""
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0 / TAU]])
    b = np.array([0.0, 0.0, 1.0 / TAU])
    m = np.zeros((4, 4))
    m[:3, :3], m[:3, 3] = a * DT, b * DT
    e = scipy.linalg.expm(m)
    return e[:3, :3], e[:3, 3]


def _loop_matrix(lag_model: float) -> np.ndarray:
    """The closed loop over one period, by hand: the state after a call is
    ``[y, yd, v_a, z1, z2, z3, v, u]`` (the plant before the command acts, the ESO, the
    input the ESO takes as applied, the command held over the next period)."""
    phi, gam = _plant_step()
    a = 1.0 - math.exp(-DT / lag_model) if lag_model > 0 else 1.0
    cols = []
    for j in range(8):
        y, yd, va, z0, z1, z2, v, u = np.eye(8)[j]
        plant = phi @ np.array([y, yd, va]) + gam * u
        e = plant[0] - z0
        n0 = z0 + DT * (z1 + 3.0 * WO * e)
        n1 = z1 + DT * (z2 + v + 3.0 * WO**2 * e)
        n2 = z2 + DT * (WO**3 * e)
        nu = -(WC**2) * n0 - 2.0 * WC * n1 - n2
        nv = v + a * (nu - v) if lag_model > 0 else nu
        cols.append([*plant, n0, n1, n2, nv, nu])
    return np.array(cols).T


def _predicted(lag_model: float) -> float:
    """Growth rate (1/s) of the loop's slowest-decaying mode: ``ln(spectral radius) / DT``."""
    return math.log(np.abs(np.linalg.eigvals(_loop_matrix(lag_model))).max()) / DT


def _growth(lag_model: float, seconds: float = 3.0) -> float:
    """Growth rate (1/s) of ``|y|`` of the :class:`ADRC` channel flown on the exact plant."""
    phi, gam = _plant_step()
    ch = ADRC(ADRCConfig(wc=WC, wo=WO, input_lag=lag_model))
    s = np.array([0.01, 0.0, 0.0])
    ys = []
    for _ in range(round(seconds / DT)):
        u = ch.update(0.0, s[0], DT, 0.0, s[1])
        s = phi @ s + gam * u
        ys.append(abs(s[0]))
    n, w = len(ys), round(0.5 / DT)
    early, late = max(ys[n // 2 - w : n // 2]), max(ys[n - w :])
    return math.log(late / early) / (DT * (n - n // 2))


def test_an_eso_blind_to_the_lag_diverges_at_the_rate_the_loop_predicts():
    predicted = _predicted(0.0)
    assert predicted > 2.0  # unstable: |y| grows e-fold in under 0.5 s
    assert _growth(0.0) == pytest.approx(predicted, rel=0.02)


def test_an_eso_that_models_the_lag_is_stable():
    predicted = _predicted(TAU)
    assert predicted < -5.0
    assert _growth(TAU, seconds=1.0) == pytest.approx(predicted, rel=0.02)


def test_from_scenario_takes_the_plant_lag():
    paper = slungload.load_scenario("paper")
    realistic = slungload.load_scenario("realistic")
    assert ADRCController.from_scenario(paper).input_lag == 0.0
    assert ADRCController.from_scenario(realistic).input_lag == realistic.rotors.time_constant
    lagged = slungload.load_scenario(
        "paper", overrides={"actuators": {"motor_time_constant": 0.02}}
    )
    assert ADRCController.from_scenario(lagged).input_lag == 0.02
    told = slungload.load_scenario("realistic", overrides={"adrc": {"input_lag": 0.0}})
    ctrl = ADRCController.from_scenario(told)
    assert ctrl.input_lag == 0.0
    # the lag is the attitude channels' (the rotors act on the moments); the position
    # channels' outputs are accelerations the slow outer loop asks of the thrust vector
    lags = [ctrl.channels[c].config.input_lag for c in ("x", "y", "z", "phi", "theta", "psi")]
    assert lags == [0.0] * 6
    lags = [ADRCController.from_scenario(realistic).channels[c].config.input_lag
            for c in ("x", "y", "z", "phi", "theta", "psi")]  # fmt: skip
    assert lags == [0.0, 0.0, 0.0, TAU, TAU, TAU]


def test_attitude_outputs_are_clamped_at_the_moment_limit():
    """The ESO's input is the command the moment limit lets through (no windup)."""
    ctrl = ADRCController()
    p, lim = ctrl.params, ctrl.limits
    assert lim is not None
    for name, inertia in (("phi", p.Ix), ("theta", p.Iy), ("psi", p.Iz)):
        assert ctrl.channels[name].config.output_limit == lim.moment_max / inertia


@pytest.mark.slow
def test_adrc_flies_the_realistic_scenario():
    """60 s of the helix on the full plant with the defaults; without the lag model the
    roll loop is held only by the moment limit (a limit cycle of the unstable loop)."""
    sc = arena_scenario(slungload.load_scenario("realistic"), "adrc")
    result = slungload.simulate(sc)
    assert result.status.value == "completed"
    late = result.t > 10.0
    roll_rate_rms = float(np.sqrt(np.mean(result["phid"][late] ** 2)))
    assert roll_rate_rms < 0.05  # rad/s
    assert math.degrees(float(np.abs(result["phi"]).max())) < 35.0  # within the tilt limit
    blind = slungload.simulate(
        arena_scenario(
            slungload.load_scenario("realistic", overrides={"adrc": {"input_lag": 0.0}}), "adrc"
        )
    )
    blind_rms = float(np.sqrt(np.mean(blind["phid"][blind.t > 10.0] ** 2)))
    assert blind_rms > 20 * roll_rate_rms
