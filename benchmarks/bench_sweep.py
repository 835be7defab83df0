"""Sweep throughput on 1 and 2 worker processes, and the peak memory of a large sweep.

The sweep: the paper scenario (60 s, PID on every channel) with the load mass,
cable length and a constant wind force on the UAV (x and y) drawn at random.

    python benchmarks/bench_sweep.py                 # quick look: 40 runs, 200-run sweep
    python benchmarks/bench_sweep.py --runs 10000    # the 10,000-run sweep

Part 1 runs the same ``--speed-runs`` runs with ``workers=1`` (in this process) and
``workers=2`` and prints runs/s side by side. Part 2 runs ``--runs`` runs on
``--workers`` processes into a Parquet file while a thread samples the memory of
this process and its workers every 0.5 s: the peak of the summed RSS (which
counts pages shared by the forked workers once per process, so it overstates)
and of the summed PSS (each shared page split between the processes that share
it; Linux). Needs psutil for the sampling; without it, prints the peak RSS of
this process and the largest worker from ``resource.getrusage``.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import tempfile
import threading
import time
from pathlib import Path

from slungload.experiment import simulate
from slungload.studies.sweep import SweepPlan, read_results, run_sweep, spec_from_dict
from slungload.studies.work import Work


def bench_spec(runs: int, duration: float | None = None):
    data = {
        "name": "bench",
        "base": "paper",
        "controller": "pid",
        "mode": "random",
        "samples": runs,
        "seed": 2026,
        "parameter": [
            {"field": "plant.load_mass", "low": 0.05, "high": 0.5},
            {"field": "plant.cable_length", "low": 0.2, "high": 1.0},
            {"field": "disturbance.wind_force_uav.0", "low": -2.0, "high": 2.0},
            {"field": "disturbance.wind_force_uav.1", "low": -2.0, "high": 2.0},
        ],
    }
    if duration is not None:
        data["overrides"] = {"duration": duration}
    return spec_from_dict(data, "bench")


class MemorySampler:
    """Peak summed RSS and PSS of this process and its children, sampled in a thread."""

    def __init__(self, interval: float = 0.5) -> None:
        import psutil

        self._psutil = psutil
        self.interval = interval
        self.peak_rss = 0
        self.peak_pss = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _sample(self) -> None:
        me = self._psutil.Process()
        procs = [me, *me.children(recursive=True)]
        rss = pss = 0
        for p in procs:
            try:
                rss += p.memory_info().rss
                pss += getattr(p.memory_full_info(), "pss", 0)
            except (self._psutil.NoSuchProcess, self._psutil.AccessDenied):
                pass
        self.peak_rss = max(self.peak_rss, rss)
        self.peak_pss = max(self.peak_pss, pss)

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            self._sample()

    def __enter__(self) -> MemorySampler:
        self._sample()
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        self._sample()


def speed(runs: int, duration: float | None, folder: Path) -> None:
    spec = bench_spec(runs, duration)
    # compile (or load the numba cache) here, so the forked workers inherit the compiled loop
    simulate(SweepPlan.from_spec(spec).scenario(0))
    print(f"throughput: {runs} runs of {duration or 60:g} s simulated (PID)")
    print(f"{'workers':>8} {'wall (s)':>9} {'runs/s':>8} {'speed-up':>9}")
    base = None
    tables = []
    for workers in (1, 2):
        out = folder / f"speed_{workers}.parquet"
        s = run_sweep(spec, out, overwrite=True, work=Work(workers=workers))
        rate = s.runs_per_second
        base = base or rate
        print(f"{workers:>8} {s.wall_time:>9.2f} {rate:>8.2f} {rate / base:>9.2f}")
        tables.append(read_results(out).drop_columns(["wall_time"]))
    same = tables[0].to_pylist() == tables[1].to_pylist() or _nan_equal(tables)
    print(f"1-worker and 2-worker rows identical: {same}")


def _nan_equal(tables) -> bool:
    import math

    a, b = (t.to_pylist() for t in tables)
    return all(
        x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for ra, rb in zip(a, b, strict=True)
        for x, y in zip(ra.values(), rb.values(), strict=True)
    )


def memory(runs: int, workers: int, duration: float | None, folder: Path) -> None:
    spec = bench_spec(runs, duration)
    out = folder / "large.parquet"
    print(f"\nlarge sweep: {runs} runs of {duration or 60:g} s simulated on {workers} workers")
    try:
        sampler = MemorySampler()
    except ImportError:
        sampler = None
    t0 = time.perf_counter()
    if sampler is not None:
        with sampler:
            s = run_sweep(spec, out, overwrite=True, bar=True, work=Work(workers=workers))
    else:
        s = run_sweep(spec, out, overwrite=True, bar=True, work=Work(workers=workers))
    wall = time.perf_counter() - t0
    print(f"wall time {wall:.1f} s ({wall / 60:.1f} min), {s.runs_per_second:.2f} runs/s, "
          f"{s.written - s.failed} completed, {s.failed} failed")  # fmt: skip
    print(f"Parquet file: {out.stat().st_size / 1e6:.2f} MB")
    if sampler is not None:
        print(f"peak memory, this process + workers: RSS sum {sampler.peak_rss / 2**20:.0f} MiB, "
              f"PSS sum {sampler.peak_pss / 2**20:.0f} MiB")  # fmt: skip
    me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"getrusage peak RSS: this process {me:.0f} MiB, largest worker {kids:.0f} MiB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--speed-runs", type=int, default=40, help="runs for the 1-vs-2 comparison")
    ap.add_argument("--runs", type=int, default=200, help="runs of the large sweep")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--duration", type=float, default=None, help="simulated s (default 60)")
    ap.add_argument("--skip-speed", action="store_true")
    args = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"Python {platform.python_version()}, {platform.platform()}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        if not args.skip_speed:
            speed(args.speed_runs, args.duration, Path(tmp))
        memory(args.runs, args.workers, args.duration, Path(tmp))


if __name__ == "__main__":
    main()
