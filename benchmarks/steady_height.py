"""The steady height error of each controller across the robustness grid, per load mass.

Run: ``python benchmarks/steady_height.py`` (the small grid, 27 conditions, 30 s each,
geometric and MPC: a few minutes on one core; ``--grid full`` for 75 conditions,
``--controllers geometric,mpc,pid`` for others). Flies each condition exactly as
``slungload robustness`` does (:func:`slungload.studies.robustness.condition_scenario`:
the controller's model keeps the scenario's load mass, the cascade kinds' integral
limits sized for the grid) and prints, per controller, load mass and cable, the largest
and the median of the steady height error over the winds: the mean ``|z - z_ref|``
over the final 10 s (``metrics.position_metrics``' ``steady_state_error``, m;
``docs/metrics.md``). Not a test; ``docs/results.md`` (robustness) quotes its output.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

import slungload
from slungload.studies.robustness import (
    GRIDS,
    cascade_kinds,
    condition_scenario,
    integral_limits,
)


def _steady_height(task: tuple[Any, ...]) -> tuple[str, float, float, str, float]:
    scenario, name, condition, duration, limits = task
    sc = condition_scenario(scenario, name, condition, duration, limits=limits)
    result = slungload.simulate(sc)
    error = result.metrics["position"]["z"]["steady_state_error"]
    mass, cable = condition["load mass (kg)"], condition["cable (m)"]
    return name, mass, cable, result.status.value, float(error)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--grid", choices=sorted(GRIDS), default="small")
    ap.add_argument("--controllers", default="geometric,mpc")
    ap.add_argument("--duration", type=float, default=30.0, help="simulated seconds (30)")
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args()
    scenario = slungload.load_scenario("paper")
    grid = GRIDS[args.grid]
    names = args.controllers.split(",")
    sized = integral_limits(scenario, grid)
    cascade = set(cascade_kinds())
    tasks = [
        (scenario, name, cond, args.duration, sized if name.rpartition("+")[2] in cascade else None)
        for name in names
        for cond in grid.conditions()
    ]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_steady_height, tasks))
    print(f"{len(rows)} runs in {time.perf_counter() - t0:.0f} s; steady height error (mm):")
    print("controller  load (kg)  cable (m)  runs  failed  max      median")
    for name in names:
        for m in grid.masses:
            for c in grid.cables:
                mine = [r for r in rows if r[0] == name and r[1] == m and r[2] == c]
                errors = np.array([r[4] for r in mine if r[3] == "completed"])
                failed = sum(r[3] != "completed" for r in mine)
                peak = 1e3 * errors.max() if errors.size else float("nan")
                mid = 1e3 * float(np.median(errors)) if errors.size else float("nan")
                print(f"{name:10s}  {m:9.2f}  {c:9.2f}  {len(mine):4d}  {failed:6d}  "
                      f"{peak:7.3f}  {mid:7.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
