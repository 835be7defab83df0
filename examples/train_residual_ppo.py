"""Train a residual policy with stable-baselines3 PPO and compare it with PID and fuzzy PID.

Needs ``pip install 'slungload[rl-train]'`` (stable-baselines3 brings torch, which is large);
documented in ``docs/envs.md`` and not run by the tests. The policy adds a correction of at
most 10 % of half of each input's range to the built-in PID cascade's U1..U4, one action per
outer control period (10 ms), on the paper's helix shortened to 10 s, with the load mass and
cable length randomised per episode. The comparison flies each controller on the nominal
paper scenario (20 s) through the same env, so every row is the same plant and the same
compiled loop: "PID" and "fuzzy PID" are the residual env with a zero correction, which is
``slungload.simulate``'s run bit for bit (``tests/integration/test_env_simulate.py``).

Usage: ``python examples/train_residual_ppo.py [--timesteps 200000] [--out ppo_residual]``.
Not run or timed on the project's machine (no torch there); its evaluation path
(``evaluate``) was run with a zero policy and gives the PID row exactly.
"""

from __future__ import annotations

import argparse

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

from slungload.envs import SlungLoadEnv
from slungload.metrics import cable_tilt, peak_abs, rms, rmse
from slungload.sim.scenario import load_scenario

TRAIN = dict(
    overrides={"duration": 10.0},
    action_mode="residual",
    n_ahead=2,
    randomize={"load_mass": (0.1, 0.4), "cable_length": (0.2, 0.5)},
    initial_spread={"alpha": 0.05, "beta": 0.05},
)


def evaluate(kind: str, policy=None, duration: float = 20.0) -> dict[str, float]:
    """Fly the nominal paper scenario with the ``kind`` cascade (plus ``policy``'s residual)."""
    scenario = load_scenario("paper", controller=kind, overrides={"duration": duration})
    env = SlungLoadEnv(scenario, action_mode="residual", n_ahead=2, keep_record=True)
    obs, _ = env.reset(seed=0)
    ret, done = 0.0, False
    while not done:
        action = np.zeros(4) if policy is None else policy.predict(obs, deterministic=True)[0]
        obs, reward, term, trunc, info = env.step(action)
        ret += reward
        done = term or trunc
    t, data, names = env.record()
    col = {n: i for i, n in enumerate(names)}
    err = np.linalg.norm([data[:, col[f"{c}_ref"]] - data[:, col[c]] for c in "xyz"], axis=0)
    tilt = cable_tilt(data[:, col["alpha"]], data[:, col["beta"]])
    return {
        "status": info["status"],
        "return": ret,
        "rms position error (m)": rmse(t, err),
        "rms cable tilt (deg)": np.degrees(rms(t, tilt)),
        "peak cable tilt (deg)": np.degrees(peak_abs(t, tilt)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=200_000)
    ap.add_argument("--out", default="ppo_residual")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    venv = make_vec_env(lambda: SlungLoadEnv("paper", **TRAIN), n_envs=2, seed=args.seed)
    model = PPO("MlpPolicy", venv, n_steps=1024, batch_size=256, gamma=0.995,
                learning_rate=3e-4, seed=args.seed, verbose=1)  # fmt: skip
    model.learn(total_timesteps=args.timesteps)
    model.save(args.out)
    rows = {
        "PID": evaluate("pid"),
        "fuzzy PID": evaluate("fuzzy-pid"),
        "PID + PPO residual": evaluate("pid", model),
    }
    keys = list(next(iter(rows.values())))
    print("| controller | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for name, row in rows.items():
        cells = [v if isinstance(v, str) else f"{v:.4g}" for v in row.values()]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
