"""The vector env's plants stepped by several threads are the plants stepped one by one."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from slungload.envs import SlungLoadEnv, SlungLoadVectorEnv
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario
from slungload.studies.arena import arena_scenario

# 0.2 s episodes (20 env steps), gusts, noise and a drawn plant: every sub-env differs
# from the others and autoresets within the 45 steps flown
OPTIONS = dict(
    overrides={
        "duration": 0.2,
        "disturbance": {"gust_std_uav": 0.5},
        "sensors": {"noise_position": 0.01},
    },
    randomize={"load_mass": (0.1, 0.4), "cable_length": (0.3, 0.5)},
    initial_spread={"alpha": 0.1, "beta": 0.1},
)
STEPS = 45


def _fly(env, n, threads=None):
    """Every (obs, reward, terminated, truncated) and the plants' states, step by step."""
    rng = np.random.default_rng(1)
    out = [env.reset(seed=7)[0]]
    states = []
    saved = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(threads)
    try:
        for _ in range(STEPS):
            obs, rew, term, trunc, _ = env.step(rng.uniform(-0.5, 0.5, (n, 4)))
            out += [obs, rew, term, trunc]
            states.append(env._mems.x.copy())  # the plants' states, stacked
    finally:
        numba.set_num_threads(saved)
    return out, states


def _singles(scenario, n, options):
    """The same steps through ``n`` SlungLoadEnv, Gymnasium's NEXT_STEP autoreset by hand."""
    rng = np.random.default_rng(1)
    envs = [SlungLoadEnv(scenario, **options) for _ in range(n)]
    out = [np.array([e.reset(seed=7 + i)[0] for i, e in enumerate(envs)])]
    done = [False] * n
    for _ in range(STEPS):
        actions = rng.uniform(-0.5, 0.5, (n, 4))
        rows = []
        for i, e in enumerate(envs):
            rows.append((e.reset()[0], 0.0, False, False) if done[i] else e.step(actions[i])[:4])
            done[i] = bool(rows[-1][2] or rows[-1][3])
        out += [np.array([r[k] for r in rows]) for k in range(4)]
    return out


@pytest.mark.skipif(numba.get_num_threads() < 2, reason="needs numba with 2 threads")
def test_threads_step_the_plants_as_one_thread_and_as_the_single_env():
    """Residual mode on the paper's cascade: 5 plants in 2 blocks on 2 threads, the same
    5 in one block in the calling thread, the 2 blocks on 1 thread, and 5 single envs:
    every observation, reward, flag and plant state equal, bit for bit."""
    n = 5
    par, par_x = _fly(SlungLoadVectorEnv(n, "paper", **OPTIONS), n)
    one, one_x = _fly(SlungLoadVectorEnv(n, "paper", threads=1, **OPTIONS), n)
    narrow, narrow_x = _fly(SlungLoadVectorEnv(n, "paper", **OPTIONS), n, threads=1)
    single = _singles("paper", n, OPTIONS)
    for got in (one, narrow, single):
        assert len(got) == len(par)
        for a, b in zip(par, got, strict=True):
            np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(par_x, one_x)
    np.testing.assert_array_equal(par_x, narrow_x)
    terminated = np.array(par[3::4])
    truncated = np.array(par[4::4])
    assert truncated.any() and not terminated.all()  # the episodes ran to their end


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fuzzy-pid", "lqr", "adrc", "geometric", "zvd+pid"])
def test_every_kind_in_the_vector_env_is_the_single_env(name):
    """Residual mode flies the scenario's own kind in every plant of the vector env."""
    sc = arena_scenario(load_scenario("paper"), name)
    n = 3
    # one thread: the single env's kernel, compiled once a kind (two threads: the test above)
    vec, _ = _fly(SlungLoadVectorEnv(n, sc, threads=1, **OPTIONS), n)
    single = _singles(sc, n, OPTIONS)
    for a, b in zip(vec, single, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("threads", [0, 1.5, True, 10**6])
def test_a_bad_thread_count_is_a_config_error(threads):
    with pytest.raises(ConfigError, match="threads: a whole number from 1 to numba's thread"):
        SlungLoadVectorEnv(2, "paper", threads=threads, overrides={"duration": 0.1})
