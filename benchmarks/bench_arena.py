"""Arena speed: MPC solve time per step (median, 99th percentile) and real-time factors.

Run: ``python benchmarks/bench_arena.py`` (about a minute; ``--duration 10`` for less).
Every controller flies the paper scenario through the same Python loop in this one
run; the real-time factor is simulated time over wall time of the whole run (plant
and controller), the per-step figures time the controller's ``update`` (and, for MPC,
the OSQP solve alone). Not a test.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from slungload.control.mpc import MPCController
from slungload.experiment import simulate
from slungload.sim.scenario import load_scenario
from slungload.studies.arena import Timed, arena_controller


class _TimedSolves(MPCController):
    """An MPC whose QP solves are timed (s)."""

    def __post_init__(self):
        super().__post_init__()
        self.solve_times = []

    def first_move(self, y, ref):
        t0 = time.perf_counter()
        out = super().first_move(y, ref)
        self.solve_times.append(time.perf_counter() - t0)
        return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds (60)")
    args = ap.parse_args()
    scenario = load_scenario("paper", overrides={"duration": args.duration})
    print(f"paper scenario, {args.duration:g} s, {platform.processor() or platform.machine()}")
    print(f"{'controller':<12} {'wall (s)':>9} {'RTF':>7} {'update median (us)':>19} {'p99':>8}")
    for name in ("pid", "lqr", "adrc", "geometric", "mpc", "zvd+pid"):
        if name == "mpc":
            ctrl = _TimedSolves.from_scenario(scenario)
        else:
            ctrl = arena_controller(scenario, name)
        timed = Timed(ctrl)
        t0 = time.perf_counter()
        result = simulate(scenario, controller=timed)
        wall = time.perf_counter() - t0
        us = np.asarray(timed.times) * 1e6
        print(
            f"{name:<12} {wall:>9.2f} {args.duration / wall:>7.2f} "
            f"{np.median(us):>19.1f} {np.percentile(us, 99):>8.1f}  {result.status.value}"
        )
        if name == "mpc":
            solves = np.asarray(ctrl.solve_times) * 1e3
            print(
                f"  MPC: {solves.size} QP solves (every {ctrl.mpc_period:g} s, horizon "
                f"{ctrl.horizon}): median {np.median(solves):.3f} ms, 99th percentile "
                f"{np.percentile(solves, 99):.3f} ms, max {solves.max():.3f} ms; "
                f"statuses {ctrl.status_counts}"
            )


if __name__ == "__main__":
    main()
