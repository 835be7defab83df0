"""The closed loop and ``simulate`` of this source tree against an older one, side by side.

Run: ``python benchmarks/bench_loop_versions.py --before-src OLD/src [--rounds 3]`` where
``OLD`` is e.g. ``git worktree add /tmp/old REV``, a checkout of another revision (one
whose loop is ``slungload.sim.compiled.run_compiled`` works too). Each round runs the old and
the new tree in fresh processes, alternated, best of five runs each, for PID and fuzzy PID
(exact inference, and its query table) on the paper scenario (60 s). ``--clock cpu`` times
the CPU time of the running thread instead of the wall: on a machine other processes load,
it counts only the loop's own work. Not a test.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

CODE = """
import time, sys, slungload
kind = sys.argv[1]
clock = time.thread_time if sys.argv[2] == "cpu" else time.perf_counter
table = kind.endswith("-table")
settings = ["simulation.fuzzy_inference=table"] if table else []
sc = slungload.load_scenario("paper", controller=kind.removesuffix("-table"), settings=settings)
try:
    from slungload.sim.build import build_run
    from slungload.sim.run import fly
    loop, arg = fly, build_run(sc)
except ImportError:  # the tree before the refactor
    from slungload.sim.compiled import run_compiled
    loop, arg = run_compiled, sc
loop(arg)
slungload.simulate(sc)
def best(fn):
    out = float("inf")
    for _ in range(5):
        t = clock()
        fn()
        out = min(out, clock() - t)
    return out
print(best(lambda: loop(arg)), best(lambda: slungload.simulate(sc)))
"""


def measure(src: Path, kind: str, clock: str) -> tuple[float, float]:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, "-c", CODE, kind, clock], env=env, capture_output=True,
                         text=True, check=True)  # fmt: skip
    loop_s, sim_s = (float(v) for v in out.stdout.split()[-2:])
    return loop_s, sim_s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before-src", required=True, type=Path, help="the older tree's src/")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument(
        "--clock", choices=("wall", "cpu"), default="wall",
        help="wall time, or the CPU time of the running thread (steadier on a loaded machine)",
    )  # fmt: skip
    args = ap.parse_args()
    this = Path(__file__).resolve().parents[1] / "src"
    for kind in ("pid", "fuzzy-pid", "fuzzy-pid-table"):
        best = {"before": [float("inf")] * 2, "after": [float("inf")] * 2}
        for _ in range(args.rounds):
            for label, src in (("before", args.before_src), ("after", this)):
                got = measure(src, kind, args.clock)
                best[label] = [min(a, b) for a, b in zip(best[label], got, strict=True)]
        for label, (loop_s, sim_s) in best.items():
            print(f"{kind:15s} {label:6s}: loop {loop_s:6.3f} s ({60 / loop_s:5.0f}x real time), "
                  f"simulate {sim_s:6.3f} s ({60 / sim_s:5.0f}x)")  # fmt: skip
        (bl, bs), (al, as_) = best["before"], best["after"]
        print(f"{kind:15s} after/before: loop {al / bl:.2f}, simulate {as_ / bs:.2f}")


if __name__ == "__main__":
    main()
