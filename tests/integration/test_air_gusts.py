"""Gusts as air velocity (``[air] gust_std``, ``gust_tau``): the process and its force.

The gust is a velocity of the air; its force is not given but the drag of the
velocity relative to the air, ``F = -(c_lin + c_quad |v - w|) (v - w)`` with ``w`` the
wind plus that period's gust. Oracles: a plant without drag cannot feel the air, so
the gust must change nothing, bit for bit; with drag, the recorded cable tension at a
sample equals the paper's plant (``derivative_kernel``, which takes forces as given) fed
the drag computed here by hand from the recorded velocity and the gust sample; the
process has the std and the correlation of a first-order Gauss-Markov process.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slungload.errors import ConfigError
from slungload.model.dynamics import derivative_kernel
from slungload.sim.gusts import air_gust_velocities
from slungload.sim.loop import COL_INPUT, COL_TENSION
from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario
from tests.tolerances import AIR_GUST_TENSION_RTOL, GUST_AUTOCORR_ATOL, GUST_STD_RTOL

C_LIN, C_QUAD = 0.2, 0.025  # N s/m, N s^2/m^2: the UAV's drag
WIND = (1.0, 0.5, 0.0)  # m/s


def _scenario(duration: float = 1.0, **air):
    """The paper's helix with air only (paper attitude, no rotors, taut cable)."""
    table = {
        "uav_drag_linear": C_LIN,
        "uav_drag_quadratic": C_QUAD,
        "load_drag_coefficient": 0.0,  # no drag on the load: the UAV's is computed by hand
        "wind": list(WIND),
        "gust_std": 1.5,
        "gust_tau": 0.5,
        **air,
    }
    return load_scenario("paper", overrides={"duration": duration, "air": table})


def test_the_process_is_gauss_markov_with_the_stated_std_and_correlation_time():
    """Same N and tau (in samples) as tests/unit/test_disturbances.py: its tolerances."""
    tau, period = 0.02, 0.001  # 20 samples correlation time
    s = _scenario(200.0, gust_std=0.8, gust_tau=tau)
    gusts = air_gust_velocities(s)
    assert gusts.shape == (200_001, 3)
    np.testing.assert_allclose(gusts.std(axis=0), [0.8] * 3, rtol=GUST_STD_RTOL)
    for axis in range(3):
        g = gusts[:, axis]
        for lag in (1, 20, 40):
            r = np.corrcoef(g[:-lag], g[lag:])[0, 1]
            assert abs(r - math.exp(-lag * period / tau)) < GUST_AUTOCORR_ATOL, (axis, lag, r)
    # off: no sequence; the seed decides it
    assert air_gust_velocities(_scenario(gust_std=0.0)) is None
    assert air_gust_velocities(load_scenario("paper")) is None
    a = air_gust_velocities(_scenario())
    np.testing.assert_array_equal(a, air_gust_velocities(_scenario()))
    other = load_scenario("paper", overrides={"seed": 1, "air": {"gust_std": 1.5}})
    assert not np.array_equal(a, air_gust_velocities(other))


def test_without_drag_the_gust_changes_nothing():
    no_drag = {"uav_drag_linear": 0.0, "uav_drag_quadratic": 0.0}
    calm = run_record(_scenario(gust_std=0.0, **no_drag))
    gusty = run_record(_scenario(**no_drag))
    np.testing.assert_array_equal(gusty.data, calm.data)
    # with drag the same gust moves the UAV (so the comparison above could fail)
    with_drag = run_record(_scenario()).data
    assert not np.array_equal(with_drag, run_record(_scenario(gust_std=0.0)).data)


def test_the_force_is_the_drag_of_the_velocity_relative_to_the_air():
    sc = _scenario()
    rec = run_record(sc)
    gusts = air_gust_velocities(sc)
    p = sc.plant.params().packed()

    def tension(k: int, gust: np.ndarray) -> float:
        x = rec.data[k, :16]
        u_rel = x[8:11] - np.array(WIND) - gust  # m/s, UAV relative to the air
        speed = math.sqrt(float(u_rel @ u_rel))
        f_uav = -(C_LIN + C_QUAD * speed) * u_rel  # N, the drag law by hand
        forces = np.concatenate([f_uav, np.zeros(3)])
        acc, dx = np.zeros(6), np.zeros(16)
        derivative_kernel(p, rec.data[k, COL_INPUT : COL_INPUT + 4].copy(), forces, x.copy(),
                          dx, acc)  # fmt: skip
        return float(acc[5])

    for k in (0, 317, 999):
        recorded = rec.data[k, COL_TENSION]
        assert recorded == pytest.approx(tension(k, gusts[k]), rel=AIR_GUST_TENSION_RTOL)
        # the next period's gust, or none, would not do: the sample is the period's own
        for wrong in (gusts[k + 1], np.zeros(3)):
            assert abs(recorded - tension(k, wrong)) > 100 * AIR_GUST_TENSION_RTOL * recorded


def test_gusts_are_forces_or_air_not_both():
    with pytest.raises(ConfigError, match=r"air\.gust_std.*not both"):
        load_scenario(
            "paper", overrides={"air": {"gust_std": 1.0}, "disturbance": {"gust_std_load": 0.1}}
        )
    for bad, match in (({"gust_std": -1.0}, "air.gust_std"), ({"gust_tau": 0.0}, "air.gust_tau")):
        with pytest.raises(ConfigError, match=match):
            load_scenario("paper", overrides={"air": bad})
    # force gusts with air on, or air gusts alone, are fine
    load_scenario("paper", overrides={"air": {}, "disturbance": {"gust_std_uav": 1.0}})
    load_scenario("paper", overrides={"air": {"gust_std": 1.0}})
