"""SlungLoadEnv against Gymnasium's checker, physics and its own seeding contract."""

import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from slungload.envs import ENV_ID, SlungLoadEnv, observation_names
from slungload.envs.env import EnvConfig
from slungload.errors import ConfigError
from tests.tolerances import ENV_ATTITUDE_ROLL_PITCH_ATOL, ENV_ATTITUDE_YAW_ATOL

SHORT = {"duration": 1.0}
NOISY = {
    "duration": 1.0,
    "disturbance": {"gust_std_uav": 0.5, "gust_std_load": 0.05, "gust_tau": 0.5},
    "sensors": {"noise_position": 0.01, "noise_attitude": 0.002},
}
RANDOMIZE = {"load_mass": (0.1, 0.4), "cable_length": (0.2, 0.5)}
SPREAD = {"x": 0.2, "alpha": 0.1, "beta": 0.1}


@pytest.mark.parametrize("mode", ["thrust-moments", "attitude", "residual"])
def test_gymnasium_env_checker_passes(mode):
    env = gymnasium.make(
        ENV_ID, overrides=NOISY, action_mode=mode, n_ahead=2, randomize=RANDOMIZE,
        initial_spread=SPREAD, render_mode="rgb_array" if mode == "residual" else None,
    )  # fmt: skip
    check_env(env.unwrapped, skip_render_check=mode != "residual")
    env.close()


def test_registered_with_gymnasium():
    env = gymnasium.make(ENV_ID, overrides=SHORT, action_mode="attitude")
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert env.unwrapped.parts.packed.mode == 1
    env.close()


def test_observation_layout_and_bounds():
    env = SlungLoadEnv("paper", overrides=SHORT, n_ahead=3, ahead_dt=0.25)
    obs, _ = env.reset(seed=0)
    names = observation_names(3)
    assert env.observation_space.shape == (len(names),)
    # at rest at the origin, the paper's helix starts at (1, 0, 3) with velocity
    # (0, r w, c) = (0, 0.3, 0.4) and yaw cos(0) = 1 (eq. 20)
    want = dict.fromkeys(names, 0.0)
    want.update(e_x=1.0, e_z=3.0, e_yd=0.3, e_zd=0.4, e_psi=1.0)
    for j in range(3):
        t = 0.25 * (j + 1)
        want[f"ahead{j + 1}_x"] = math.cos(0.3 * t)
        want[f"ahead{j + 1}_y"] = math.sin(0.3 * t)
        want[f"ahead{j + 1}_z"] = 3.0 + 0.4 * t
    np.testing.assert_array_equal(obs, np.array([want[n] for n in names], dtype=np.float32))
    high = env.observation_space.high
    assert high[names.index("e_x")] == np.float32(100.0)  # simulation.position_error_max
    assert high[names.index("beta")] == np.float32(math.radians(85.0))  # beta_max of paper


def _episode(env, seed, n=40, action_seed=7):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, 4))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("mode", ["residual", "attitude"])
def test_same_seed_same_episode(mode):
    make = lambda: SlungLoadEnv(  # noqa: E731
        "paper", overrides=NOISY, action_mode=mode, randomize=RANDOMIZE, initial_spread=SPREAD
    )
    a, b = make(), make()
    obs_a, rew_a = _episode(a, seed=11)
    obs_b, rew_b = _episode(b, seed=11)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)
    # the plant parameters were drawn inside their ranges, and the same for both
    pa, pb = a.episode.params, b.episode.params
    assert pa == pb and 0.1 <= pa.m <= 0.4 and 0.2 <= pa.l <= 0.5
    # another seed, or the next episode of the same generator, is another episode
    obs_c, _ = _episode(b, seed=12)
    obs_d, _ = _episode(b, seed=None)
    assert not np.array_equal(obs_a, obs_c) and not np.array_equal(obs_a, obs_d)
    assert b.episode.params != pa


def test_a_config_object_is_the_same_env_as_its_keywords():
    options = {"action_mode": "attitude", "randomize": RANDOMIZE, "initial_spread": SPREAD}
    by_keywords = SlungLoadEnv("paper", overrides=NOISY, **options)
    by_config = SlungLoadEnv("paper", overrides=NOISY, config=EnvConfig(**options))
    obs_a, rew_a = _episode(by_keywords, seed=5)
    obs_b, rew_b = _episode(by_config, seed=5)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)
    assert by_config.config == by_keywords.config
    with pytest.raises(ConfigError, match=r"give config or keywords \(n_ahead\), not both"):
        SlungLoadEnv("paper", config=EnvConfig(), n_ahead=2)


def test_gusts_and_noise_follow_the_seed():
    env = SlungLoadEnv("paper", overrides=NOISY)
    env.reset(seed=3)
    g1, n1 = env.episode.gusts.copy(), env.episode.sensor_noise.copy()
    env.reset(seed=3)
    np.testing.assert_array_equal(g1, env.episode.gusts)
    np.testing.assert_array_equal(n1, env.episode.sensor_noise)
    env.reset(seed=4)
    assert not np.array_equal(g1, env.episode.gusts)
    # the measurement is the state plus this period's noise
    np.testing.assert_array_equal(env.measurement, env.state + env.episode.sensor_noise[0])


def test_free_fall_terminates_when_the_position_check_fails():
    # zero thrust (action -1 clips U1 to 0) and zero moments: UAV and load fall
    # together, z = -g t^2 / 2 (RK4 is exact on a quadratic); the reference is the
    # helix (cos 0.3t, sin 0.3t, 3 + 0.4t), so the distance is
    # sqrt(1 + (3 + 0.4 t + g t^2 / 2)^2), checked every inner period of 1 ms
    limit = 5.0
    env = SlungLoadEnv(
        "paper", overrides={"duration": 2.0, "simulation": {"position_error_max": limit}},
        action_mode="thrust-moments",
    )  # fmt: skip
    env.reset(seed=0)
    k = np.arange(2001)
    t = k * 1e-3
    dist = np.sqrt(1.0 + (3.0 + 0.4 * t + 9.81 * t * t / 2.0) ** 2)
    k_fail = int(np.argmax(dist > limit))
    assert dist[k_fail] - limit > 1e-6 and limit - dist[k_fail - 1] > 1e-6  # no tie
    steps, term = 0, False
    while not term:
        _, reward, term, trunc, info = env.step(np.array([-1.0, 0.0, 0.0, 0.0]))
        steps += 1
        assert not trunc
    assert info["status"] == "diverged"
    assert reward == -100.0  # the default failure weight
    assert round(env.time * 1000) == k_fail
    assert steps == math.ceil(k_fail / 10)  # 10 inner periods per env step
    with pytest.raises(RuntimeError, match="after the episode ended"):
        env.step(np.zeros(4))


def test_truncated_at_the_duration():
    env = SlungLoadEnv("paper", overrides=SHORT)
    env.reset(seed=0)
    n, done = 0, False
    while not done:
        _, _, term, trunc, info = env.step(np.zeros(4))
        done = term or trunc
        n += 1
    assert (n, trunc, term, info["status"]) == (100, True, False, "completed")


def test_attitude_mode_flies_its_set_points():
    # tolerances.py derives the settled errors of the built-in attitude loop
    env = SlungLoadEnv("paper", overrides={"duration": 2.0}, action_mode="attitude")
    env.reset(seed=0)
    action = np.array([0.0, 0.1, -0.05, 0.5])
    tilt_max, yaw_rate_max = math.radians(35.0), math.pi / 2  # paper limits, env default
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(action)
        done = term or trunc
    assert trunc and not term
    x = env.state
    assert abs(x[3] - 0.1 * tilt_max) < ENV_ATTITUDE_ROLL_PITCH_ATOL
    assert abs(x[4] + 0.05 * tilt_max) < ENV_ATTITUDE_ROLL_PITCH_ATOL
    assert abs(x[5] - 0.5 * yaw_rate_max * 2.0) < ENV_ATTITUDE_YAW_ATOL


def test_human_render_draws_without_a_display():
    import matplotlib

    matplotlib.use("Agg")
    env = SlungLoadEnv("paper", overrides=SHORT, render_mode="human")
    env.reset(seed=0)  # human mode draws on reset and on every step
    env.step(np.zeros(4))
    assert env.render() is None
    # the reset state and one step (drawn twice, on the step and by render: one point)
    assert len(env._renderer.fig.axes) == 2 and len(env._renderer.path) == 2
    env.close()


def test_rgb_array_frame():
    env = SlungLoadEnv("paper", overrides=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(4))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.min() < frame.max()  # something was drawn
    env.close()


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"action_mode": "torque"}, "'action_mode': got 'torque'; allowed: 'thrust-moments'"),
        ({"step_period": "half"}, "'step_period': got 'half'; allowed: 'outer', 'inner'"),
        ({"reward_weights": {"speed": 1.0}}, "'reward_weights': got 'speed'; allowed: 'tracking'"),
        ({"reward_weights": {"swing": -1.0}}, "'reward_weights.swing': must be a finite number"),
        ({"randomize": {"mass": (1, 2)}}, "'randomize': got 'mass'; allowed: 'uav_mass'"),
        ({"randomize": {"load_mass": (0.3, 0.1)}}, "'randomize.load_mass': low 0.3 above high 0.1"),
        ({"randomize": {"load_mass": 0.3}}, "'randomize.load_mass[0]': must be a finite"),
        ({"randomize": {"attitude": (0, 1)}}, "'randomize': 'attitude' is not a number .one of"),
        ({"initial_spread": {"zz": 1.0}}, "'initial_spread': got 'zz'; allowed: 'x', 'y'"),
        ({"n_ahead": -1}, "'n_ahead': must be a whole number >= 0, got -1"),
        ({"speed": 1}, "'speed': unknown; allowed: 'action_mode', 'step_period', 'n_ahead'"),
        ({"terminate_on_slack": 1}, "'terminate_on_slack': True, False or None, got 1"),
        ({"render_mode": "ansi"}, "'render_mode': got 'ansi'; allowed: 'rgb_array', 'human'"),
        ({"scenario": 3}, "'scenario': a Scenario, a built-in name or a TOML path, got int"),
        ({"overrides": {"duration": -1}}, "duration"),
        (
            {"overrides": {"controller": {"kind": "mpc"}}},
            "residual mode steps the scenario's own controller in compiled code",
        ),
    ],
)
def test_bad_options_are_config_errors(options, message):
    options = {"scenario": "paper", **options}
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        SlungLoadEnv(options.pop("scenario"), **options)


def test_make_vec_builds_the_compiled_vector_env():
    from slungload.envs import SlungLoadVectorEnv

    vec = gymnasium.make_vec(
        ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", overrides=SHORT
    )
    assert isinstance(vec, SlungLoadVectorEnv)
    obs, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)
    obs, rewards, term, trunc, _ = vec.step(vec.action_space.sample())
    assert term.shape == trunc.shape == (3,)
    assert vec.observation_space.contains(obs) and rewards.shape == (3,)
    with pytest.raises(ConfigError, match="num_envs: must be a whole number >= 1, got 0"):
        SlungLoadVectorEnv(0)


def test_a_frame_drawn_at_the_end_shows_the_reference_and_every_recorded_step():
    """Rendered once, after steps the env recorded: the path holds every step, the
    reference runs from the start to 2 s ahead (its points: the trajectory's own)."""
    from slungload.envs.render import LOOK_AHEAD_S

    env = SlungLoadEnv("paper", overrides=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    traj = env.parts.setup.trajectory
    env.render()
    renderer = env._renderer
    for _ in range(3):
        env.step(np.zeros(4))
        renderer.record(env.time, env.state)  # what the env's step hands the renderer
    env.render()
    assert len(renderer.path) == 4  # the reset state and three steps, none drawn twice
    past, ahead = renderer.reference_path(env.time)
    np.testing.assert_allclose(past[0], traj.reference(0.0).position, atol=1e-12)
    np.testing.assert_allclose(ahead[-1], traj.reference(env.time + LOOK_AHEAD_S).position,
                               atol=1e-12)  # fmt: skip
    ax = renderer.fig.axes[1]  # the top view
    drawn = {ln.get_label(): ln for ln in ax.get_lines()}
    assert {"reference", "reference now", "UAV path", "load"} <= set(drawn)
    np.testing.assert_allclose(drawn["UAV path"].get_xdata(), [p[0] for p in renderer.path])
    env.close()
