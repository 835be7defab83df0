"""The env steps the simulator's own loop: its episodes are slungload.simulate's records."""

import numpy as np
import pytest

from slungload.envs import SlungLoadEnv, SlungLoadVectorEnv
from slungload.sim.build import build_controller
from slungload.sim.loop import SIGNAL_SLICES
from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario
from slungload.sim.trajectories import reference_point

S = SIGNAL_SLICES
# every column the plant and the loop write, without the controller's diagnostics
PLANT_COLUMNS = np.r_[S["state"], S["reference"], S["input"], S["tension"], S["load"]]
# the last row (t = duration) holds the state reached; its command is the env's last
# action held, where simulate asks the controller once more
LAST_ROW_COLUMNS = np.r_[S["state"], S["reference"], S["load"]]


def _same(a, b):
    return np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize(
    "duration", [3.0, pytest.param(60.0, marks=pytest.mark.slow)], ids=["3s", "paper-60s"]
)
def test_thrust_moments_driven_by_the_pid_is_simulate_bit_for_bit(duration):
    # the built-in PID changes U1..U4 every inner period (1 ms), so the env steps at
    # the inner period (step_period="inner"); the PID runs outside the env on the
    # env's measurement and reference, and its command goes in as a normalised action
    scenario = load_scenario("paper", overrides={"duration": duration})
    record = run_record(scenario)
    env = SlungLoadEnv(
        scenario, action_mode="thrust-moments", step_period="inner", keep_record=True
    )
    env.reset(seed=0)
    pid = build_controller(scenario)
    pid.reset()
    done = False
    while not done:
        u = pid.update(env.time, env.measurement, reference_point(env.reference))
        _, _, term, trunc, _ = env.step(env.command_to_action(u))
        done = term or trunc
    t, data, _ = env.record()
    assert trunc and not term
    assert _same(t, record.t)
    assert _same(data[:-1][:, PLANT_COLUMNS], record.data[:-1][:, PLANT_COLUMNS])
    assert _same(data[-1, LAST_ROW_COLUMNS], record.data[-1, LAST_ROW_COLUMNS])


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_residual_zero_is_the_builtin_cascade_bit_for_bit(kind):
    # a zero correction leaves the compiled cascade's command as it is: every column,
    # the channels' outputs and gains included, is simulate's
    scenario = load_scenario("paper", controller=kind, overrides={"duration": 2.0})
    record = run_record(scenario)
    env = SlungLoadEnv(scenario, action_mode="residual", keep_record=True)
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(4))
        done = term or trunc
        steps += 1
    assert steps == 200  # 2 s of outer periods of 10 ms
    _, data, _ = env.record()
    assert _same(data[:-1], record.data[:-1])
    assert _same(data[-1, LAST_ROW_COLUMNS], record.data[-1, LAST_ROW_COLUMNS])


def test_an_episode_without_its_record_is_the_episode_with_it():
    # the env keeps no record unless asked: the observations, rewards and flags of
    # an episode are the same, bit for bit, either way, a failing episode included
    scenario = load_scenario("paper", overrides={"duration": 1.0})
    # the cascade flies the first to its end; the second's roll moment tips the UAV over
    flights = (("residual", np.zeros(4)), ("thrust-moments", np.array([0.0, 0.3, 0.0, 0.0])))
    for mode, action in flights:
        runs = []
        for keep in (False, True):
            env = SlungLoadEnv(scenario, action_mode=mode, keep_record=keep)
            obs, _ = env.reset(seed=3)
            steps, done = [obs], False
            while not done:
                obs, reward, term, trunc, _ = env.step(action)
                steps += [obs, reward, term, trunc]
                done = term or trunc
            runs.append(steps)
        assert len(runs[0]) == len(runs[1])
        for a, b in zip(*runs, strict=True):
            assert _same(a, b)
    assert term  # the tipped episode failed its checks


def test_vector_env_is_n_single_envs():
    options = dict(
        overrides={
            "duration": 0.3,
            "disturbance": {"gust_std_uav": 0.5},
            "sensors": {"noise_position": 0.01},
        },
        action_mode="attitude",
        n_ahead=1,
        randomize={"load_mass": (0.1, 0.4)},
        initial_spread={"beta": 0.2},
    )
    n = 4
    vec = SlungLoadVectorEnv(n, "paper", **options)
    singles = [SlungLoadEnv("paper", **options) for _ in range(n)]
    obs, _ = vec.reset(seed=20)
    first = [s.reset(seed=20 + i)[0] for i, s in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.array(first))
    rng = np.random.default_rng(0)
    done = [False] * n
    autoresets = 0
    for _ in range(45):  # 30 steps per episode: every sub-env autoresets once
        actions = rng.uniform(-0.2, 0.2, (n, 4))
        obs, rew, term, trunc, _ = vec.step(actions)
        for i, s in enumerate(singles):
            if done[i]:  # Gymnasium's NEXT_STEP autoreset: a reset, reward 0
                want = (s.reset()[0], 0.0, False, False)
                autoresets += 1
            else:
                want = s.step(actions[i])[:4]
            got = (obs[i], rew[i], term[i], trunc[i])
            np.testing.assert_array_equal(got[0], want[0])
            assert got[1:] == want[1:]
            done[i] = bool(want[2] or want[3])
    assert autoresets == n
