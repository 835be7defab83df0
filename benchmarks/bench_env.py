"""Env speed: one SlungLoadEnv, gymnasium's SyncVectorEnv over N of them, and the
compiled SlungLoadVectorEnv over N plants, measured side by side in this one run.

Run: ``python benchmarks/bench_env.py`` (about a minute after the first compile;
``--mode``, ``--n``, ``--steps`` to change it). Figures are env steps per second
(one env step = one outer control period, 10 ms of the paper scenario); the ratio of
the vector env to SyncVectorEnv is what matters on a shared machine. Not a test.
"""

from __future__ import annotations

import argparse
import platform
import time

import gymnasium
import numpy as np

from slungload.envs import SlungLoadEnv, SlungLoadVectorEnv


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    modes = ["residual", "thrust-moments", "attitude"]
    ap.add_argument("--mode", default="residual", choices=modes)
    ap.add_argument("--step-period", default="outer", choices=["outer", "inner"])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--steps", type=int, default=300, help="vector steps per timing")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    options = {
        "overrides": {"duration": 60.0},
        "action_mode": args.mode,
        "step_period": args.step_period,
    }
    n, steps = args.n, args.steps
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.1, 0.1, (steps, n, 4)).astype(np.float32)

    single = SlungLoadEnv("paper", **options)
    sync = gymnasium.vector.SyncVectorEnv([lambda: SlungLoadEnv("paper", **options)] * n)
    vec = SlungLoadVectorEnv(n, "paper", **options)
    for env in (single, sync, vec):  # compile and warm up
        env.reset(seed=0)
        env.step(actions[0, 0] if env is single else actions[0])

    def run_single():
        single.reset(seed=0)
        for k in range(steps):
            _, _, term, trunc, _ = single.step(actions[k, 0])
            if term or trunc:
                single.reset()

    def run_batched(env):
        def go():
            env.reset(seed=0)
            for k in range(steps):
                env.step(actions[k])

        return go

    t_single = best_of(run_single, args.repeats) / steps
    t_sync = best_of(run_batched(sync), args.repeats) / (steps * n)
    t_vec = best_of(run_batched(vec), args.repeats) / (steps * n)
    print(f"slungload env benchmark: mode {args.mode}, step_period {args.step_period}, "
          f"N = {n}, {steps} vector steps, best of {args.repeats}; "
          f"{platform.processor() or platform.machine()}")  # fmt: skip
    print(f"  SlungLoadEnv                  {1 / t_single:12,.0f} env steps/s")
    print(f"  SyncVectorEnv x {n:<3d}           {1 / t_sync:12,.0f} env steps/s")
    print(f"  SlungLoadVectorEnv({n})        {1 / t_vec:12,.0f} env steps/s")
    print(f"  vector env / SyncVectorEnv    {t_sync / t_vec:12.1f} x (goal 20 x)")
    period = vec.parts.setup.control_period * vec.parts.packed.substeps
    print(f"  simulated time per wall time  {period / t_vec:12,.0f} x real time (vector env)")


if __name__ == "__main__":
    main()
