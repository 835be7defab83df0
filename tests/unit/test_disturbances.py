import math

import numpy as np

from slungload.sim.build import random_sequences
from slungload.sim.scenario import load_scenario
from tests.tolerances import GUST_AUTOCORR_ATOL, GUST_STD_RTOL, NOISE_STD_RTOL


def _scenario(**over):
    return load_scenario("paper", overrides={"duration": 200.0, **over})


def test_off_by_default():
    assert random_sequences(load_scenario("paper")) == (None, None)


def test_sensor_noise_has_the_stated_std_per_component():
    s = _scenario(sensors={"noise_position": 0.02, "noise_attitude_deg": 0.5, "noise_rate": 0.1})
    _, noise = random_sequences(s)
    assert noise.shape == (200_001, 16)
    std = noise.std(axis=0)
    expected = s.sensors.std_vector()
    np.testing.assert_allclose(std[expected > 0], expected[expected > 0], rtol=NOISE_STD_RTOL)
    assert np.all(std[expected == 0] == 0)
    assert expected[3] == math.radians(0.5)


def test_gusts_are_gauss_markov_with_the_stated_std_and_correlation_time():
    tau, period = 0.02, 0.001  # 20 samples correlation time
    s = _scenario(disturbance={"gust_std_uav": 1.5, "gust_std_load": 0.3, "gust_tau": tau})
    gusts, _ = random_sequences(s)
    np.testing.assert_allclose(gusts.std(axis=0), [1.5] * 3 + [0.3] * 3, rtol=GUST_STD_RTOL)
    for lag in (1, 20, 40):
        g = gusts[:, 0]
        r = np.corrcoef(g[:-lag], g[lag:])[0, 1]
        assert abs(r - math.exp(-lag * period / tau)) < GUST_AUTOCORR_ATOL, (lag, r)


def test_sequences_are_deterministic_and_independent():
    over = {"disturbance": {"gust_std_uav": 1.0}, "sensors": {"noise_position": 0.1}}
    g1, n1 = random_sequences(_scenario(**over, seed=3))
    g2, n2 = random_sequences(_scenario(**over, seed=3))
    np.testing.assert_array_equal(g1, g2)
    np.testing.assert_array_equal(n1, n2)
    g3, _ = random_sequences(_scenario(**over, seed=4))
    assert not np.array_equal(g1, g3)
    # switching the sensor noise off leaves the gusts unchanged
    g4, n4 = random_sequences(_scenario(disturbance={"gust_std_uav": 1.0}, seed=3))
    np.testing.assert_array_equal(g1, g4)
    assert n4 is None
