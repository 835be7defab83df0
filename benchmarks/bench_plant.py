"""Cost of one plant step: the full (optional-terms) plant against the paper's plant.

Run: ``python benchmarks/bench_plant.py`` (under a minute after compilation;
``--quick`` for less). Every figure is measured in this one run, side by side, each as
the best of several interleaved rounds of a compiled loop of N steps at dt = 1 ms; the ratios are
what matter on a shared machine. Not a test.

Rows:

* ``paper (model.rk4_kernel)``: the RK4 step of the paper's 16-state plant (the loop's).
* ``plant_step, all off``: :func:`slungload.model.plant.plant_step` with every option off
  (the same model in the 26-state bundle, with the event machinery switched off).
* ``rigid-body`` / ``+ rotors`` / ``+ air`` / ``+ hybrid cable``: options added one by one,
  hovering with a swinging load (taut throughout: no event is located).
* ``all on, throw-and-catch``: all options, a load thrown upwards so that the cable
  goes slack and snaps taut repeatedly: the price of locating events by bisection.

Then the whole compiled closed loop (PID) on the built-in ``paper`` scenario (every
option off: the paper plant's loop) and on ``realistic`` (every option on).
"""

from __future__ import annotations

import argparse
import math
import platform

import numpy as np
from bench_fuzzy import best_of
from numba import njit

from slungload.model import Params
from slungload.model.aero import AirParams
from slungload.model.cable import CableParams
from slungload.model.dynamics import rk4_kernel, rk4_work
from slungload.model.plant import PlantOptions, plant_state, plant_step_work, plant_work
from slungload.model.rotors import RotorParams
from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario

DT = 1e-3


@njit(cache=True)
def _paper_loop(p, u, wind, x, n, work):
    for _ in range(n):
        rk4_kernel(p, u, wind, x, DT, work)


@njit(cache=True)
def _plant_loop(pk, mode, u, ext, x, n, events):
    count = 0
    work = plant_work()
    for k in range(n):
        mode, e = plant_step_work(pk, mode, u, ext, x, k * DT, DT, events, work)
        count += e
    return count


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    n = 20_000 if args.quick else 100_000
    repeats = 3 if args.quick else 7
    p = Params()
    u = np.array([p.hover_thrust, 0.0, 0.0, 0.0])
    x0 = np.zeros(16)
    x0[6], x0[7], x0[14] = 0.3, -0.2, 0.5
    rot = RotorParams()
    w_hover = math.sqrt(p.hover_thrust / 4 / rot.k_f)

    packed = p.packed()
    wind = np.zeros(6)
    work = rk4_work()

    def paper():
        _paper_loop(packed, u, wind, x0.copy(), n, work)

    runs = [("paper (model.rk4_kernel)", paper, [0])]
    cases = [
        ("plant_step, all off", PlantOptions(), None),
        ("rigid-body", PlantOptions("rigid-body"), None),
        ("  + rotors", PlantOptions("rigid-body", rot), None),
        ("  + air", PlantOptions("rigid-body", rot, AirParams(wind=(2.0, 0.0, 0.0))), None),
        (
            "  + hybrid cable",
            PlantOptions("rigid-body", rot, AirParams(wind=(2.0, 0.0, 0.0)), CableParams()),
            None,
        ),
        (
            "all on, throw-and-catch",
            PlantOptions("rigid-body", rot, AirParams(), CableParams(restitution=0.3)),
            "throw",
        ),
    ]
    events = np.zeros((8, 4))
    ext = np.zeros(9)
    for name, opts, kind in cases:
        pk = opts.packed(p)
        speed = (w_hover,) * 4 if opts.rotors is not None else (0.0,) * 4
        if kind == "throw":
            s0, mode0 = plant_state(
                np.zeros(16), p, rotor_speed=speed, load=((0, 0, -0.05), (0.3, 0.2, 2.5))
            )
        else:
            s0, mode0 = plant_state(x0, p, rotor_speed=speed)
        counted = [0]

        def run(pk=pk, s0=s0, mode0=mode0, counted=counted):
            counted[0] = _plant_loop(pk, mode0, u, ext, s0.copy(), n, events)

        runs.append((name, run, counted))

    for _, fn, _ in runs:
        fn()  # compile / load the numba cache
    # interleaved: every round times each case once, so a change of machine load
    # between rounds hits all cases alike; the best round of each is kept
    best = [float("inf")] * len(runs)
    for _ in range(repeats):
        for i, (_, fn, _) in enumerate(runs):
            best[i] = min(best[i], best_of(fn, 1))
    base = best[0] / n
    rows = [(name, sec / n, counted[0]) for (name, _, counted), sec in zip(runs, best, strict=True)]

    print(f"plant step cost, dt = {DT} s, {n} steps, best of {repeats} ({platform.processor()})")
    print(f"{'plant':<28} {'us/step':>9} {'x paper':>8} {'events':>7}")
    for name, sec, ev in rows:
        print(f"{name:<28} {sec * 1e6:9.3f} {sec / base:8.2f} {ev:7d}")

    # the whole closed loop (PID cascade at 1 kHz), interleaved rounds as above
    duration = 10.0 if args.quick else 60.0
    loops = {
        "paper (options off)": load_scenario("paper", overrides={"duration": duration}),
        "realistic (all on)": load_scenario("realistic", overrides={"duration": duration}),
    }
    for sc in loops.values():
        run_record(sc)  # compile / load the cache
    best = dict.fromkeys(loops, float("inf"))
    for _ in range(repeats):
        for name, sc in loops.items():
            best[name] = min(best[name], best_of(lambda sc=sc: run_record(sc), 1))
    ref = best["paper (options off)"]
    print(f"\nclosed loop, PID, {duration:g} s simulated, best of {repeats}")
    for name, sec in best.items():
        print(f"{name:<28} {sec:9.4f} s {sec / ref:8.2f}x")


if __name__ == "__main__":
    main()
