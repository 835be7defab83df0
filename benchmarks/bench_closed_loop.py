"""Closed-loop speed: compiled loop (exact and table fuzzy modes) against the reference loop
and against the same loop with scikit-fuzzy doing the fuzzy inference.

Run: ``python benchmarks/bench_closed_loop.py`` (about two minutes; ``--quick`` for less).
Every figure is measured in this one run, side by side; the ratios are what matter on a
shared machine. Not a test.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time

from bench_fuzzy import best_of, skfuzzy_system

from slungload.control.fuzzy_pid import FuzzyPID
from slungload.control.pid import PIDGains
from slungload.experiment import run_record
from slungload.sim.build import build_run
from slungload.sim.scenario import load_scenario
from slungload.sim.simulator import run_closed_loop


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
        "import time; from slungload.experiment import run_record;"
        "from slungload.sim.scenario import load_scenario as L;"
        "s = L('paper', controller='fuzzy-pid', overrides={'duration': 1.0});"
        "t = time.perf_counter(); run_record(s); print(time.perf_counter() - t)"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return float(out.stdout.strip().splitlines()[-1])


class SkfuzzyPID(FuzzyPID):
    """The fuzzy PID as a user would write it today: scikit-fuzzy infers the gain corrections."""

    def __init__(self, config, sim):
        super().__init__(config)
        self._sim = sim

    def _select_gains(self, error, error_rate):
        c = self.fuzzy_config
        self.e_q = min(max(c.ke * error, self._e_lo), self._e_hi)
        self.ec_q = min(max(c.kec * error_rate, self._ec_lo), self._ec_hi)
        sim = self._sim
        sim.input["e"] = self.e_q
        sim.input["ec"] = self.ec_q
        sim.compute()
        dkp, dki, dkd = (float(sim.output[n]) for n in ("dKp", "dKi", "dKd"))
        g0 = c.pid.gains
        return PIDGains(
            max(g0.kp + c.scale_kp * dkp, 0.0),
            max(g0.ki + c.scale_ki * dki, 0.0),
            max(g0.kd + c.scale_kd * dkd, 0.0),
        )


def skfuzzy_simulation(engine):
    """A scikit-fuzzy ControlSystemSimulation of ``engine`` (601-point input universes)."""
    from skfuzzy import control as ctrl

    return ctrl.ControlSystemSimulation(skfuzzy_system(engine, input_points=601))


def skfuzzy_loop_seconds(duration):
    s = scenario("fuzzy-pid", duration, engine="python")
    setup = build_run(s)
    cascade = setup.controller
    sim = skfuzzy_simulation(cascade.channels["x"].tuner)
    for name, ch in list(cascade.channels.items()):
        cascade.channels[name] = SkfuzzyPID(ch.fuzzy_config, sim)
    t0 = time.perf_counter()
    run_closed_loop(setup.params, cascade, setup.trajectory, setup.x0, setup.duration,
                    setup.dt, setup.control_period)  # fmt: skip
    return time.perf_counter() - t0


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
    args = ap.parse_args()
    reps = 2 if args.quick else 5
    print(f"machine: {machine()}")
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

    ref_dur = 2.0 if args.quick else 5.0
    ref = best_of(lambda: run_record(scenario("fuzzy-pid", ref_dur, engine="python")), 1)
    ref_per_s = ref / ref_dur
    sk_dur = 0.02 if args.quick else 0.05
    sk_per_s = skfuzzy_loop_seconds(sk_dur) / sk_dur
    exact_per_s = wall["fuzzy PID, compiled, exact"] / 60.0
    table_per_s = wall["fuzzy PID, compiled, table"] / 60.0
    print(f"\nfuzzy PID, Python reference loop ({ref_dur:g} s horizon): "
          f"{ref_per_s:8.3f} s per simulated s")  # fmt: skip
    print(f"fuzzy PID, scikit-fuzzy inference ({sk_dur:g} s horizon): "
          f"{sk_per_s:8.1f} s per simulated s")  # fmt: skip
    print("\nratios (per simulated second, same run):")
    print(f"  compiled exact vs Python reference : {ref_per_s / exact_per_s:10.0f}x faster")
    print(f"  compiled table vs Python reference : {ref_per_s / table_per_s:10.0f}x faster")
    print(f"  compiled exact vs scikit-fuzzy loop: {sk_per_s / exact_per_s:10.0f}x faster")
    print(f"  compiled table vs scikit-fuzzy loop: {sk_per_s / table_per_s:10.0f}x faster")


if __name__ == "__main__":
    main()
