"""Arena speed: every controller kind flies the paper scenario through ``simulate``, beside PID.

Run: ``python benchmarks/bench_arena.py [--duration 20] [--rounds 3] [--before-src OLD/src]``.
Each kind of the registry (and ``zvd+pid``) flies the paper scenario through
``slungload.simulate`` in a fresh process of its own (the numba cache warm: one untimed run
first), best of five runs per round, the rounds interleaved across kinds; the table gives the
wall time, the real-time factor and the ratio to PID measured in the same round. With
``--before-src``, the same kinds are also flown by another source tree (e.g. ``git worktree add
/tmp/old <commit>``) in the same rounds, so before and after are side by side. The MPC's own
split (QP solve, bounds, attitude loop) is ``benchmarks/bench_mpc_split.py``. Not a test.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

CODE = """
import sys, time
import slungload
from slungload.sim.scenario import load_scenario
name, duration = sys.argv[1], float(sys.argv[2])
try:
    from slungload.studies.arena import arena_scenario
except ImportError:
    arena_scenario = None
sc = load_scenario("paper", overrides={"duration": duration})
sc = arena_scenario(sc, name)
slungload.simulate(sc)
best = float("inf")
for _ in range(5):
    t = time.perf_counter()
    slungload.simulate(sc)
    best = min(best, time.perf_counter() - t)
print(best)
"""

NAMES = ("pid", "fuzzy-pid", "lqr", "adrc", "geometric", "mpc", "zvd+pid")


def timed(src: str | None, name: str, duration: float) -> float | None:
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src
    proc = subprocess.run(
        [sys.executable, "-c", CODE, name, str(duration)], capture_output=True, text=True, env=env
    )
    if proc.returncode != 0:
        print(f"  {name} ({src or 'this tree'}): failed: {proc.stderr.strip().splitlines()[-1]}")
        return None
    return float(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=20.0, help="simulated seconds (20)")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds (3)")
    ap.add_argument("--before-src", default=None, help="another tree's src/ to fly beside")
    ap.add_argument("--names", default=",".join(NAMES), help="comma-separated arena names")
    args = ap.parse_args()
    names = [n for n in args.names.split(",") if n]
    trees = {"this tree": None, **({"before": args.before_src} if args.before_src else {})}
    best: dict[tuple[str, str], float] = {}
    for r in range(args.rounds):
        for name in names:
            for tree, src in trees.items():
                t = timed(src, name, args.duration)
                if t is not None:
                    key = (tree, name)
                    best[key] = min(best.get(key, float("inf")), t)
        print(f"round {r + 1} of {args.rounds} done", flush=True)
    print(f"\npaper scenario, {args.duration:g} s simulated, best of 5 x {args.rounds} rounds")
    head = f"{'controller':<12}" + "".join(
        f" {tree + ' (s)':>16} {'RTF':>7} {'x PID':>6}" for tree in trees
    )
    print(head)
    for name in names:
        row = f"{name:<12}"
        for tree in trees:
            t, pid = best.get((tree, name)), best.get((tree, "pid"))
            if t is None:
                row += f" {'-':>16} {'-':>7} {'-':>6}"
                continue
            ratio = f"{t / pid:.2f}" if pid else "-"
            row += f" {t:>16.3f} {args.duration / t:>7.0f} {ratio:>6}"
        print(row)


if __name__ == "__main__":
    main()
