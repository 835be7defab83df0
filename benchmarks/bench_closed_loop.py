"""Closed-loop speed: the compiled loop (PID, fuzzy PID exact and table), the Python loop
flying the same cascade as an object and a user's own controller, and where the time of
``slungload.simulate`` goes.

Run: ``python benchmarks/bench_closed_loop.py`` (about two minutes; ``--quick`` for less).
Every figure is measured in this one run, side by side; the ratios are what matter on a
shared machine. ``--before-src OTHER/src`` instead times the three compiled runs (PID,
fuzzy PID exact and table) of another checkout and of this tree in fresh processes,
alternated, best of ``--rounds`` rounds. Not a test.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_fuzzy import best_of

from slungload.experiment import compute_metrics, simulate
from slungload.sim.build import build_controller, build_run
from slungload.sim.run import fly, run_record
from slungload.sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).parents[1] / "examples"))
from own_controller import HoverPD


def scenario(kind, duration, inference="exact", engine="compiled"):
    return load_scenario(
        "paper",
        controller=kind,
        overrides={
            "duration": duration,
            "simulation": {"fuzzy_inference": inference, "engine": engine},
        },
    )


def first_call_seconds(cache_dir):
    """Wall time of a fresh process's first fuzzy-PID run (import excluded), given a cache."""
    code = (
        "import time; from slungload.sim.run import run_record;"
        "from slungload.sim.scenario import load_scenario as L;"
        "s = L('paper', controller='fuzzy-pid', overrides={'duration': 1.0});"
        "t = time.perf_counter(); run_record(s); print(time.perf_counter() - t)"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return float(out.stdout.strip().splitlines()[-1])


COMPILED_RUNS = """
import json, sys, time
from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario
reps = int(sys.argv[1])
def sc(kind, inference="exact"):
    return load_scenario("paper", controller=kind, overrides={
        "duration": 60.0, "simulation": {"fuzzy_inference": inference}})
runs = {"PID": sc("pid"), "fuzzy PID exact": sc("fuzzy-pid"),
        "fuzzy PID table": sc("fuzzy-pid", "table")}
out = {}
for name, s in runs.items():
    run_record(s.model_copy(update={"duration": 1.0}))  # compile, build the table
    best = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        run_record(s)
        best = min(best, time.perf_counter() - t)
    out[name] = best
print(json.dumps(out))
"""


def compare_trees(before: Path, rounds: int, reps: int) -> None:
    """Best wall time of the compiled runs of ``before`` and of this tree, alternated."""
    import json

    this = Path(__file__).resolve().parents[1] / "src"
    best: dict[str, dict[str, float]] = {"before": {}, "after": {}}
    for _ in range(rounds):
        for label, src in (("before", before), ("after", this)):
            env = {**os.environ, "PYTHONPATH": str(src)}
            out = subprocess.run([sys.executable, "-c", COMPILED_RUNS, str(reps)], env=env,
                                 capture_output=True, text=True, check=True)  # fmt: skip
            got = json.loads(out.stdout.strip().splitlines()[-1])
            for k, v in got.items():
                best[label][k] = min(best[label].get(k, float("inf")), v)
    print(f"{'60 s paper run, compiled':22s} {'before':>20s} {'after':>20s} {'after/before':>13s}")
    for k in best["after"]:
        b, a = best["before"][k], best["after"][k]
        print(f"{k:22s} {b:8.3f} s ({60 / b:5.0f}x) {a:8.3f} s ({60 / a:5.0f}x) {a / b:13.2f}")


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repeats, shorter slow loops")
    ap.add_argument("--before-src", type=Path, help="another checkout's src/ to compare with")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of --before-src")
    args = ap.parse_args()
    reps = 2 if args.quick else 5
    print(f"machine: {machine()}")
    if args.before_src is not None:
        compare_trees(args.before_src, args.rounds, reps)
        return
    print("one core, the paper scenario (60 s simulated, plant and attitude loops at 1 kHz)\n")

    with tempfile.TemporaryDirectory() as cold:
        cold_s = first_call_seconds(cold)
        warm_s = first_call_seconds(cold)
    print(f"first run in a new process, empty numba cache : {cold_s:8.2f} s (compilation)")
    print(f"first run in a new process, warm numba cache  : {warm_s:8.2f} s\n")

    runs = {
        "PID, compiled": scenario("pid", 60.0),
        "fuzzy PID, compiled, exact": scenario("fuzzy-pid", 60.0),
        "fuzzy PID, compiled, table": scenario("fuzzy-pid", 60.0, "table"),
    }
    for s in runs.values():
        run_record(s.model_copy(update={"duration": 1.0}))  # compile and build tables
    wall = {k: best_of(lambda s=s: run_record(s), reps) for k, s in runs.items()}
    for k, w in wall.items():
        print(f"{k:30s}: {w:7.3f} s per run   {60.0 / w:8.0f}x real time")

    pid = runs["PID, compiled"]
    setup = build_run(pid)
    loop_s = best_of(lambda: fly(setup), reps)
    record = fly(setup)
    metrics_s = best_of(lambda: compute_metrics(record, pid), reps)
    simulate_s = best_of(lambda: simulate(pid), reps)
    print("\nwhere slungload.simulate's time goes (PID, 60 s):")
    print(f"  the loop                 : {loop_s:7.3f} s")
    print(f"  the metrics              : {metrics_s:7.3f} s")
    print(f"  build, metadata, the rest: {simulate_s - loop_s - metrics_s:7.3f} s")
    print(f"  simulate, all            : {simulate_s:7.3f} s   {60.0 / simulate_s:8.0f}x real time")

    dur = 5.0 if args.quick else 20.0
    py_pid = scenario("pid", dur, engine="python")  # an object with compiled() flies compiled
    py_fuzzy = scenario("fuzzy-pid", dur, engine="python")
    hover = load_scenario("paper", overrides={"duration": dur,
                          "trajectory": {"kind": "hover", "position": [0.0, 0.0, 3.0]},
                          "initial": {"z": 3.0}})  # fmt: skip
    for warm in (py_pid, py_fuzzy):  # compile the kernels the Python loop calls
        run_record(warm.model_copy(update={"duration": 0.1}), build_controller(warm))
    run_record(hover.model_copy(update={"duration": 0.1}), HoverPD())
    per_s = {
        "PID, compiled": wall["PID, compiled"] / 60.0,
        "fuzzy PID, compiled, exact": wall["fuzzy PID, compiled, exact"] / 60.0,
        "PID cascade object, Python loop": best_of(
            lambda: run_record(py_pid, build_controller(py_pid)), 1) / dur,
        "fuzzy PID cascade object, Python loop": best_of(
            lambda: run_record(py_fuzzy, build_controller(py_fuzzy)), 1) / dur,
        "user controller (examples/own_controller.py)": best_of(
            lambda: run_record(hover, HoverPD()), 1) / dur,
    }  # fmt: skip
    print(f"\nper simulated second ({dur:g} s horizons for the Python loop):")
    for k, v in per_s.items():
        print(f"  {k:45s}: {v * 1e3:8.2f} ms   {1.0 / v:8.0f}x real time")
    print("\nratios (same run):")
    for kind, compiled in (("PID", "PID, compiled"), ("fuzzy PID", "fuzzy PID, compiled, exact")):
        ratio = per_s[f"{kind} cascade object, Python loop"] / per_s[compiled]
        print(f"  compiled vs Python loop, {kind:9s}: {ratio:8.1f}x")


if __name__ == "__main__":
    main()
