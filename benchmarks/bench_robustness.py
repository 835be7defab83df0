"""Robustness study speed: wall time per run of each controller, and the whole-grid estimate.

Run: ``python benchmarks/bench_robustness.py`` (about a minute with pid,fuzzy-pid at
30 s). Each controller first flies one untimed run (numba compiles on first use and
caches on disk), then ``--repeats`` conditions of the small grid through
``run_robustness`` with ``Work(workers=1)`` in this process, side by side in this one run;
the figure is wall time per run (s) and the real-time factor (simulated over wall
time). The estimate for a grid is ``conditions x sum(per-run times) / workers``,
which ignores the pool's start-up and the machine's other load. Not a test.

    python benchmarks/bench_robustness.py --controllers pid,fuzzy-pid --duration 30
"""

from __future__ import annotations

import argparse
import platform
import time

from slungload.sim.scenario import load_scenario
from slungload.studies.robustness import GRIDS, RobustnessGrid, run_robustness
from slungload.studies.work import Work


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--controllers", default="pid,fuzzy-pid", help="comma-separated kinds")
    ap.add_argument("--duration", type=float, default=30.0, help="simulated seconds (30)")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per controller (3)")
    ap.add_argument("--workers", type=int, default=2, help="workers of the estimate (2)")
    args = ap.parse_args()
    names = [n.strip() for n in args.controllers.split(",") if n.strip()]
    paper = load_scenario("paper")
    small = GRIDS["small"]
    warm = RobustnessGrid(masses=(0.2,), cables=(0.5,), winds=(0.0,))
    timed = RobustnessGrid(masses=small.masses[: args.repeats], cables=(0.5,), winds=(1.0,))
    print(f"{platform.processor() or platform.machine()}, python {platform.python_version()}")
    per_run = {}
    for name in names:
        run_robustness(
            paper, warm, controllers=[name], duration=args.duration, work=Work(workers=1)
        )
        t0 = time.perf_counter()
        run_robustness(
            paper, timed, controllers=[name], duration=args.duration, work=Work(workers=1)
        )
        per_run[name] = (time.perf_counter() - t0) / len(timed.conditions())
        rtf = args.duration / per_run[name]
        print(
            f"{name:>12}: {per_run[name]:.3f} s per {args.duration:g} s run (x{rtf:.0f} real time)"
        )
    for grid_name, grid in GRIDS.items():
        n = len(grid.conditions())
        est = n * sum(per_run.values()) / args.workers
        print(f"estimate, --grid {grid_name} ({n} conditions), {args.workers} workers: {est:.0f} s")


if __name__ == "__main__":
    main()
