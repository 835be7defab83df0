"""Where one MPC ``update`` call's time goes: the QP's vectors, OSQP, the attitude loop.

Run: ``python benchmarks/bench_mpc_split.py`` (about half a minute; ``--duration 5`` for
less). Flies the paper scenario with ``mpc`` once for a record, then replays its
measurements and references through a fresh controller twice (the first pass warms up)
and reports medians per call: at an MPC period and between them, and each part
(``mpc_qp_vectors``, OSQP's ``update`` and ``solve``, the attitude loop's ``set_force`` and
``command``). Not a test.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import slungload
from slungload.control import mpc
from slungload.conventions import STATE_NAMES
from slungload.sim.build import build_run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds (10)")
    args = ap.parse_args()
    scenario = slungload.load_scenario("paper", overrides={"duration": args.duration})
    scenario = scenario.with_controller("mpc")
    result = slungload.simulate(scenario)
    trajectory = build_run(scenario).trajectory
    ys = np.ascontiguousarray(result.columns(list(STATE_NAMES)))
    refs = [trajectory.reference(t) for t in result.t]
    ctrl = mpc.MPCController.from_scenario(scenario)
    parts: dict[str, list[float]] = {}

    def timed(name: str, f: Callable[..., Any]) -> Callable[..., Any]:
        def g(*a: Any, **k: Any) -> Any:
            t0 = time.perf_counter()
            out = f(*a, **k)
            parts.setdefault(name, []).append(time.perf_counter() - t0)
            return out

        return g

    class _Solver:  # the OSQP object's calls, timed
        def __init__(self, solver: Any) -> None:
            self.update = timed("osqp update", solver.update)
            self.solve = timed("osqp solve", solver.solve)
            self.warm_start = solver.warm_start

    mpc.mpc_qp_vectors = timed("mpc_qp_vectors", mpc.mpc_qp_vectors)  # first_move's global
    ctrl._solver = _Solver(ctrl._solver)
    ctrl.loop.set_force = timed("set_force", ctrl.loop.set_force)  # type: ignore[method-assign]
    ctrl.loop.command = timed("attitude command", ctrl.loop.command)  # type: ignore[method-assign]
    outer: list[float] = []
    inner: list[float] = []
    for _ in range(2):
        parts.clear()
        ctrl.reset()
        outer, inner = [], []
        for k, (y, r) in enumerate(zip(ys, refs, strict=True)):
            t0 = time.perf_counter()
            ctrl.update(k * ctrl.inner_period, y, r)
            (outer if k % ctrl._every == 0 else inner).append(time.perf_counter() - t0)

    def med(v: list[float]) -> str:
        return f"{1e6 * float(np.median(v)):8.2f} us"

    print(f"update at an MPC period  {med(outer)} median of {len(outer)}")
    print(f"update between them      {med(inner)} median of {len(inner)}")
    for name, v in parts.items():
        print(f"  {name:22s} {med(v)} median of {len(v)}")


if __name__ == "__main__":
    main()
