"""Env speed: one SlungLoadEnv and the compiled SlungLoadVectorEnv over N plants, and,
with ``--before-src``, the same figures of another source tree side by side.

Run: ``python benchmarks/bench_env.py [--before-src OLD/src]`` where ``OLD`` is e.g. the
main checkout or ``git worktree add /tmp/old REV``. Each round measures every tree in a
fresh process (alternated, so a change of the machine's load hits both), best of the
rounds. Figures are env steps per second (one env step = one outer control period, 10 ms
of the paper scenario) in wall time, and the CPU time of the process per env step (all
threads; what a core costs). ``--sync`` adds gymnasium's SyncVectorEnv over N single
envs (slow to build for a large N). Not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

CODE = r"""
import json, resource, sys, time
import numpy as np
import gymnasium
from slungload.envs import SlungLoadEnv, SlungLoadVectorEnv

mode, step_period, sizes, budget, repeats, sync = json.loads(sys.argv[1])
options = {"overrides": {"duration": 60.0}, "action_mode": mode, "step_period": step_period}


def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def best_of(fn, steps):
    wall = cpu_s = float("inf")
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), cpu()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu_s = min(cpu_s, cpu() - c0)
    return steps / wall, cpu_s / steps


def batched(env, actions):
    def go():
        for a in actions:
            env.step(a)

    return go


out = {}
single = SlungLoadEnv("paper", **options)
single.reset(seed=0)
steps = max(100, budget // 64)
acts = np.random.default_rng(0).uniform(-0.1, 0.1, (steps, 4)).astype(np.float32)
single.step(acts[0])
out["single"] = best_of(batched(single, acts), steps)
for n in sizes:
    steps = max(10, budget // n)
    acts = np.random.default_rng(0).uniform(-0.1, 0.1, (steps, n, 4)).astype(np.float32)
    kinds = [("vector", lambda: SlungLoadVectorEnv(n, "paper", **options))]
    if sync:
        make = lambda: SlungLoadEnv("paper", **options)  # noqa: E731
        kinds.append(("sync", lambda: gymnasium.vector.SyncVectorEnv([make] * n)))
    for name, build in kinds:
        env = build()
        env.reset(seed=0)
        env.step(acts[0])  # compile and warm up
        out[f"{name} {n}"] = best_of(batched(env, acts), steps * n)
print("RESULT " + json.dumps(out))
"""


def measure(src: Path, args: argparse.Namespace, mode: str) -> dict[str, list[float]]:
    """One fresh process of the tree at ``src``: ``{row: [env steps/s, cpu s per step]}``."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    spec = json.dumps([mode, args.step_period, args.n, args.budget, args.repeats, args.sync])
    proc = subprocess.run([sys.executable, "-c", CODE, spec], env=env, capture_output=True,
                          text=True, check=False)  # fmt: skip
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        sys.exit(f"bench_env: the tree at {src} failed:\n{proc.stderr[-2000:]}")
    result: dict[str, list[float]] = json.loads(lines[-1][len("RESULT ") :])
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    modes = ["residual", "thrust-moments", "attitude"]
    ap.add_argument("--mode", nargs="+", default=["residual", "attitude"], choices=modes)
    ap.add_argument("--step-period", default="outer", choices=["outer", "inner"])
    ap.add_argument("--n", type=int, nargs="+", default=[64, 256, 1024], help="plants")
    ap.add_argument("--budget", type=int, default=50_000,
                    help="env steps per timing (budget / N vector steps)")  # fmt: skip
    ap.add_argument("--repeats", type=int, default=3, help="timings per process")
    ap.add_argument("--rounds", type=int, default=2, help="processes per tree")
    ap.add_argument("--sync", action="store_true", help="add SyncVectorEnv rows")
    ap.add_argument("--before-src", type=Path, help="another tree's src/, measured too")
    args = ap.parse_args()
    trees = {"after": Path(__file__).resolve().parents[1] / "src"}
    if args.before_src is not None:
        trees = {"before": args.before_src.resolve(), **trees}
    cpu = platform.processor() or platform.machine()
    print(f"slungload env benchmark: step_period {args.step_period}, best of {args.rounds} "
          f"rounds x {args.repeats}; {cpu}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f} at the start")  # fmt: skip
    for mode in args.mode:
        best: dict[str, dict[str, list[float]]] = {label: {} for label in trees}
        for _ in range(args.rounds):
            for label, src in trees.items():
                for row, (rate, cpu_s) in measure(src, args, mode).items():
                    old = best[label].get(row, [0.0, float("inf")])
                    best[label][row] = [max(old[0], rate), min(old[1], cpu_s)]
        print(f"\nmode {mode}: env steps/s (wall), CPU us per env step")
        labels = list(trees)
        print(f"  {'':24s}" + "".join(f"{lb:>24s}" for lb in labels)
              + ("      after / before" if len(labels) == 2 else ""))  # fmt: skip
        for row in best[labels[-1]]:
            name = {"single": "SlungLoadEnv"}.get(row, row)
            name = name.replace("vector ", "SlungLoadVectorEnv N=").replace(
                "sync ", "SyncVectorEnv N="
            )
            cells = [best[lb].get(row, [float("nan")] * 2) for lb in labels]
            line = f"  {name:24s}" + "".join(
                f"{rate:12,.0f} {cpu_s * 1e6:8.1f} us" for rate, cpu_s in cells
            )
            if len(labels) == 2:
                line += f"{cells[1][0] / cells[0][0]:12.2f} x"
            print(line)
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
