"""Results: a warm ``slungload compare`` end to end, its simulations alone, and saving.

Run: ``python benchmarks/bench_results.py [--before-src OLD/src] [--repeats 3]``.

Measured in this one run, side by side:

* the four simulations of ``slungload compare`` (PID, fuzzy PID, both without the
  swing loop), in this process: the floor of a warm ``compare``;
* ``Result.save`` of one fuzzy PID run: every sample as float64 (``rate_hz=None``,
  the size of the old format) against the default (100 Hz, float32 Parquet, 10 Hz
  CSV), time and bytes;
* a warm ``slungload compare`` (``report.html`` included, as by default) in a
  fresh process: wall time, its ratio to the simulations, and the size of the
  folder it writes by file kind, for this source tree and, with ``--before-src``,
  an older one (e.g. a ``git worktree`` of an older revision, its ``src`` folder),
  runs alternated so that both see the same load.

* the four simulations in a fresh process (imports, loading the numba cache and
  the fuzzy query table, the runs, the interpreter's exit): the floor of a warm
  ``compare`` in a fresh process;
* the six figures of ``compare`` drawn from the same saved folder by each tree's
  figure code (best of 2 in a process that drew them once), alternated.

What to read: warm ``compare`` against 2x its simulations, its folder against
10 MB. Not a test.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_fuzzy import best_of

from slungload.experiment import simulate
from slungload.sim.scenario import load_scenario
from slungload.studies.compare import without_swing_loop

SRC = Path(__file__).resolve().parents[1] / "src"


def folder_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


KINDS = ("html", "parquet", "csv", "png", "js")


def bytes_by_kind(folder: Path) -> dict[str, int]:
    """Bytes of the files of ``folder`` by suffix (:data:`KINDS`, the rest as "other")."""
    out = dict.fromkeys((*KINDS, "other"), 0)
    for p in folder.rglob("*"):
        if p.is_file():
            kind = p.suffix.lstrip(".")
            out[kind if kind in KINDS else "other"] += p.stat().st_size
    return out


def cli_compare(src: Path, out: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(src)}
    code = "import sys; from slungload.cli import main; sys.exit(main(sys.argv[1:]))"
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", code, "compare", "--out", str(out), "--overwrite"],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.perf_counter() - t0


FRESH_SIMS = """
import sys, time
t0 = time.perf_counter()
from slungload.experiment import simulate
from slungload.sim.scenario import load_scenario
from slungload.studies.compare import without_swing_loop
scen = [load_scenario("paper", controller=k) for k in ("pid", "fuzzy-pid")]
for s in [*scen, *(without_swing_loop(s) for s in scen)]:
    simulate(s)
"""
"""The four simulations alone in a fresh process: imports, numba cache, query table, runs."""

DRAW = """
import sys, time
from slungload.cli.report import _base_gains
from slungload.results_folder import read_results
from slungload.studies.compare import draw_figures
f = read_results(sys.argv[1])
R = f.runs
runs = {"PID": R["pid"], "fuzzy PID": R["fuzzy_pid"]}
abl = {**runs, "PID, no swing loop": R["pid_no_swing"],
       "fuzzy PID, no swing loop": R["fuzzy_pid_no_swing"]}
jobs = [("fig4_trajectory.png", "trajectory_views", (runs,)),
        ("fig5_position.png", "position_responses", (runs,)),
        ("fig6_swing.png", "swing_responses", (runs,)),
        ("tracking_errors.png", "tracking_errors", (runs,)),
        ("fuzzy_gains.png", "fuzzy_gains", (R["fuzzy_pid"], _base_gains(R["fuzzy_pid"]))),
        ("ablation_swing.png", "swing_responses", (abl,))]
draw_figures(jobs, __import__("pathlib").Path(sys.argv[2]))  # imports, fonts, caches
best = float("inf")
for _ in range(int(sys.argv[3])):
    t = time.perf_counter()
    draw_figures(jobs, __import__("pathlib").Path(sys.argv[2]))
    best = min(best, time.perf_counter() - t)
print(best)
"""
"""The six figures of ``compare`` drawn from a saved folder, best of n, in the tree's code."""


def run_code(src: Path, code: str, *args: str) -> tuple[float, str]:
    """Wall time and stdout of ``python -c code args`` with ``src`` first on the path."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", code, *args], env=env, check=True, capture_output=True, text=True
    )
    return time.perf_counter() - t0, out.stdout


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before-src", type=Path, help="src folder of the version to compare with")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    print(f"python {platform.python_version()}, {os.cpu_count()} CPUs; best of {args.repeats}")

    scen = {k: load_scenario("paper", controller=k) for k in ("pid", "fuzzy-pid")}
    runs = [*scen.values(), *(without_swing_loop(s) for s in scen.values())]
    for s in runs:  # warm the numba cache and the imports
        simulate(s)

    result = simulate(scen["fuzzy-pid"])
    with tempfile.TemporaryDirectory() as tmp:
        for label, opts in (
            ("every sample, float64", {"rate_hz": None, "csv_rate_hz": 100.0}),
            ("default: 100 Hz float32 Parquet + 10 Hz CSV", {}),
            ("no time series", {"timeseries": False}),
        ):
            out = Path(tmp) / "run"
            sec = best_of(lambda o=opts, d=out: result.save(d, overwrite=True, **o), args.repeats)
            print(f"Result.save, {label}: {sec:.3f} s, {folder_bytes(out) / 1e6:.2f} MB")

        trees = [("this tree", SRC)]
        if args.before_src is not None:
            trees.insert(0, ("before", args.before_src.resolve()))
        walls: dict[str, list[float]] = {name: [] for name, _ in trees}
        sizes: dict[str, dict[str, int]] = {}
        for name, src in trees:  # warm each tree's numba cache and bytecode
            cli_compare(src, Path(tmp) / name)
        sim_times, fresh = [], []
        for _ in range(args.repeats):  # interleaved, so that the load of the machine is shared
            sim_times.append(best_of(lambda: [simulate(s) for s in runs], 1))
            fresh.append(run_code(SRC, FRESH_SIMS)[0])
            for name, src in trees:
                walls[name].append(cli_compare(src, Path(tmp) / name))
                sizes[name] = bytes_by_kind(Path(tmp) / name)
        sims = min(sim_times)
        print(f"simulations of compare (4 runs of 60 s), in process: {sims:.2f} s")
        print(
            f"the same in a fresh process (imports, numba cache, exit): {min(fresh):.2f} s "
            f"= {min(fresh) / sims:.2f}x: the floor of a warm compare"
        )
        draws: dict[str, list[float]] = {name: [] for name, _ in trees}
        for _ in range(2):  # each tree's figure code on the same saved records, alternated
            for name, src in trees:
                saved, out = Path(tmp) / "this tree", Path(tmp) / f"figures {name}"
                out.mkdir(exist_ok=True)
                draws[name].append(float(run_code(src, DRAW, str(saved), str(out), "2")[1]))
        for name, _ in trees:
            print(f"the six figures of compare, {name}'s code: {min(draws[name]):.2f} s")
        print(f"wall times of each tree: {walls}")
        for name, _ in trees:
            w = min(walls[name])
            kinds = ", ".join(f"{k} {v / 1e6:.2f}" for k, v in sizes[name].items() if v)
            print(
                f"warm slungload compare, {name}: {w:.2f} s (median "
                f"{statistics.median(walls[name]):.2f} s) = {w / sims:.2f}x its simulations "
                f"({sims:.2f} s); results folder {sum(sizes[name].values()) / 1e6:.2f} MB "
                f"(MB: {kinds})"
            )


if __name__ == "__main__":
    main()
