"""Speed of the fuzzy gain tuner: ours against scikit-fuzzy and fuzzylite, in one run.

Every figure is the time of one evaluation of all three outputs (dKp, dKi, dKd)
with COG on the same output resolution (default 1001 points), at random points
(e, ec) in [-3, 3]^2. Timings are the best of several repeats (perf_counter).
Ratios are taken between figures measured in this same run.

    python benchmarks/bench_fuzzy.py [--resolution 1001] [--points 20000]
    python benchmarks/bench_fuzzy.py --before-src OTHER/src [--rounds 3]

The second form times the tuner as the fuzzy PID's kernel calls it (``fuzzy_outputs``,
exact inference and the query table, at uniform random points and along a slow
random walk like a closed loop's inputs) and ``evaluate_packed``, for another checkout
and for this tree, in fresh processes, alternated, best of the rounds.

Not a test: nothing here asserts; the targets are printed with "met" / "NOT met".
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit

from slungload.control import FuzzyPID, FuzzyPIDConfig, PIDConfig, PIDGains
from slungload.fuzzy import evaluate_packed, paper_tuner, write_fis


def best_of(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


@njit(cache=True)
def _single_point_loop(packed, x, out):
    y = np.empty(3)
    for k in range(x.shape[0]):
        evaluate_packed(packed, x[k, 0], x[k, 1], y)
        out[k, 0] = y[0]
        out[k, 1] = y[1]
        out[k, 2] = y[2]


def bench_ours(tuner, x, repeats):
    packed = tuner.compiled()
    xs = [x[:, 0], x[:, 1]]
    tuner.evaluate(xs)  # compile / load the numba cache
    out = np.empty((x.shape[0], 3))
    _single_point_loop(packed, x, out)
    n = x.shape[0]
    r = {}
    r["ours: batch evaluate(), compiled, exact"] = best_of(lambda: tuner.evaluate(xs), repeats) / n
    r["ours: evaluate_packed() single point from @njit loop"] = (
        best_of(lambda: _single_point_loop(packed, x, out), repeats) / n
    )
    m = min(n, 2000)
    xm = [x[:m, 0], x[:m, 1]]
    r["ours: batch evaluate(), numpy backend"] = (
        best_of(lambda: tuner.evaluate(xm, backend="numpy"), max(1, repeats // 2)) / m
    )
    k = 2000
    r["ours: evaluate() one scalar point from Python"] = (
        best_of(lambda: [tuner.evaluate({"e": a, "ec": b}) for a, b in x[:k]], 3) / k
    )
    pid = FuzzyPID(FuzzyPIDConfig(PIDConfig(PIDGains(1.0, 0.1, 0.2)), 1.0, 1.0, 0.1, 0.1, 0.1))
    r["ours: FuzzyPID.update() from Python"] = (
        best_of(lambda: [pid.update(a, b, 0.01) for a, b in x[:k]], 3) / k
    )
    return r


def _sk_mf(skf, mf, x):
    p = mf.params
    return skf.trimf(x, list(p)) if mf.matlab_name == "trimf" else skf.gaussmf(x, p[1], p[0])


def skfuzzy_system(tuner, input_points=1001):
    """scikit-fuzzy's ControlSystem for ``tuner`` (trimf/gaussmf sets, AND rules)."""
    import skfuzzy as skf
    from skfuzzy import control as ctrl

    ins = [ctrl.Antecedent(np.linspace(*v.universe, input_points), v.name) for v in tuner.inputs]
    outs = [
        ctrl.Consequent(np.linspace(*v.universe, tuner.resolution), v.name) for v in tuner.outputs
    ]
    for sv, v in zip(ins + outs, tuner.inputs + tuner.outputs, strict=True):
        for t in v.terms:
            sv[t.name] = _sk_mf(skf, t.mf, sv.universe)
    rules = []
    for r in tuner.rules:
        a, b = (ins[k][tuner.inputs[k].term_names[r.antecedent[k] - 1]] for k in (0, 1))
        cons = tuple(
            o[v.term_names[c - 1]]
            for o, v, c in zip(outs, tuner.outputs, r.consequent, strict=True)
        )
        rules.append(ctrl.Rule(a & b, cons))
    return ctrl.ControlSystem(rules)


def bench_skfuzzy(tuner, x, repeats):
    try:
        from skfuzzy import control as ctrl
    except ImportError:
        return {}
    system = skfuzzy_system(tuner)
    # cache=False: skfuzzy otherwise returns stored results for repeated inputs
    sim = ctrl.ControlSystemSimulation(system, cache=False)
    k = 20

    def single():
        for a, b in x[:k]:
            sim.input["e"], sim.input["ec"] = a, b
            sim.compute()

    res = {"scikit-fuzzy: ControlSystemSimulation.compute(), one point": best_of(single, 2) / k}
    m = 300
    simb = ctrl.ControlSystemSimulation(system, cache=False, flush_after_run=1)

    def batch():
        simb.input["e"], simb.input["ec"] = x[:m, 0], x[:m, 1]
        simb.compute()

    res["scikit-fuzzy: ControlSystemSimulation.compute(), arrays"] = best_of(batch, 2) / m
    return res


def bench_fuzzylite(tuner, x, repeats):
    exe = shutil.which("fuzzylite")
    if exe is None:
        return {}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        write_fis(tuner, d / "t.fis")
        subprocess.run(
            [
                exe,
                "-i",
                str(d / "t.fis"),
                "-if",
                "fis",
                "-of",
                "fll",
                "-decimals",
                "12",
                "-o",
                str(d / "t.fll"),
            ],
            check=True,
            capture_output=True,
        )
        fll = (
            (d / "t.fll")
            .read_text()
            .replace("defuzzifier: Centroid 100", f"defuzzifier: Centroid {tuner.resolution}")
        )
        (d / "t.fll").write_text(fll)
        m = min(1000, x.shape[0])
        (d / "x.fld").write_text(
            "e ec\n" + "".join(f"{float(a)!r} {float(b)!r}\n" for a, b in x[:m])
        )
        subprocess.run(
            [exe, "benchmark", str(d / "t.fll"), str(d / "x.fld"), str(repeats), str(d / "b.tsv")],
            check=True,
            capture_output=True,
        )
        # header: library name inputs outputs ruleBlocks rules runs evaluations ... t1..tN;
        # the row omits the error columns (no expected outputs), so index from both ends
        row = (d / "b.tsv").read_text().strip().split("\n")[1].split("\t")
        runs, evaluations = int(row[6]), int(row[7])
        times_ns = [float(v) for v in row[-runs:]]
    return {"fuzzylite 6.0 C++ (benchmark command), one point": min(times_ns) * 1e-9 / evaluations}


def machine():
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    import numba

    return (
        f"{cpu}, {os.cpu_count()} logical CPUs, load {load:.2f}; Python "
        f"{platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}"
    )


TUNER_CALLS = """
import json, sys, time
import numpy as np
from numba import njit
from slungload.control.channel import fuzzy_outputs, pack_tuner
from slungload.fuzzy import evaluate_packed, paper_tuner

@njit
def through_kernel(tuner, x, quantised, dk):
    total = 0.0
    for k in range(x.shape[0]):
        fuzzy_outputs(tuner, x[k, 0], x[k, 1], quantised, 0, dk)
        total += dk[0] + dk[1] + dk[2]
    return total

@njit
def packed_loop(packed, x, y):
    total = 0.0
    for k in range(x.shape[0]):
        evaluate_packed(packed, x[k, 0], x[k, 1], y)
        total += y[0] + y[1] + y[2]
    return total

n, repeats = int(sys.argv[1]), int(sys.argv[2])
rng = np.random.default_rng(0)
inputs = {"uniform": rng.uniform(-3.0, 3.0, (n, 2)),
          "walk": np.clip(np.cumsum(rng.normal(0.0, 0.01, (n, 2)), axis=0), -3.0, 3.0)}
tuner = paper_tuner()
q, dk, y = np.zeros((1, 2)), np.zeros(3), np.zeros(3)
out = {}
for mode in ("exact", "table"):
    packed = pack_tuner(tuner, mode)
    for name, x in inputs.items():
        through_kernel(packed, x[:10], q, dk)
        best = float("inf")
        for _ in range(repeats):
            t = time.perf_counter()
            through_kernel(packed, x, q, dk)
            best = min(best, time.perf_counter() - t)
        out[f"fuzzy_outputs, {mode}, {name} points"] = best / n
packed_loop(tuner.compiled(), inputs["uniform"][:10], y)
best = float("inf")
for _ in range(repeats):
    t = time.perf_counter()
    packed_loop(tuner.compiled(), inputs["uniform"], y)
    best = min(best, time.perf_counter() - t)
out["evaluate_packed (allocates its scratch), uniform points"] = best / n
print(json.dumps(out))
"""


def compare_trees(before: Path, rounds: int, points: int, repeats: int) -> None:
    """Per-call time of the tuner in ``before``'s tree and in this one, alternated."""
    import json

    this = Path(__file__).resolve().parents[1] / "src"
    best: dict[str, dict[str, float]] = {"before": {}, "after": {}}
    for _ in range(rounds):
        for label, src in (("before", before), ("after", this)):
            env = {**os.environ, "PYTHONPATH": str(src)}
            out = subprocess.run(
                [sys.executable, "-c", TUNER_CALLS, str(points), str(repeats)],
                env=env, capture_output=True, text=True, check=True,
            )  # fmt: skip
            for k, v in json.loads(out.stdout.strip().splitlines()[-1]).items():
                best[label][k] = min(best[label].get(k, float("inf")), v)
    width = max(len(k) for k in best["after"])
    head = "one tuner call (3 outputs)"
    print(f"{head:{width}s}  {'before':>10s}  {'after':>10s}  {'speed-up':>8s}")
    for k in best["after"]:
        b, a = best["before"][k], best["after"][k]
        print(f"{k:{width}s}  {b * 1e6:7.3f} us  {a * 1e6:7.3f} us  {b / a:7.2f}x")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=int, default=1001)
    ap.add_argument("--points", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--before-src", type=Path, help="another checkout's src/ to compare with")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of --before-src")
    args = ap.parse_args()
    if args.before_src is not None:
        print(f"machine: {machine()}")
        compare_trees(args.before_src, args.rounds, args.points, args.repeats)
        return
    tuner = paper_tuner().replace(resolution=args.resolution)
    x = np.random.default_rng(0).uniform(-3, 3, (args.points, 2))
    print(f"machine: {machine()}")
    print(
        f"engine: paper tuner, 49 rules, 3 outputs, COG on {args.resolution} points; "
        f"{args.points} random points\n"
    )
    results = {}
    results.update(bench_ours(tuner, x, args.repeats))
    results.update(bench_fuzzylite(tuner, x, args.repeats))
    results.update(bench_skfuzzy(tuner, x, args.repeats))
    ref = results["ours: batch evaluate(), compiled, exact"]
    width = max(len(k) for k in results)
    print(f"{'method':<{width}}  {'time / evaluation':>18}  {'x ours batch':>12}")
    for k, v in results.items():
        print(f"{k:<{width}}  {v * 1e6:>15.3f} us  {v / ref:>12.1f}")
    print()
    single = results["ours: evaluate_packed() single point from @njit loop"]
    fl = results.get("fuzzylite 6.0 C++ (benchmark command), one point")
    sk = results.get("scikit-fuzzy: ControlSystemSimulation.compute(), one point")
    for label, ours in (("batch", ref), ("compiled single point", single)):
        if fl is not None:
            r = fl / ours
            print(
                f"target: {label} >= 10x faster than fuzzylite C++: {r:.1f}x "
                f"({'met' if r >= 10 else 'NOT met'})"
            )
        if sk is not None:
            r = sk / ours
            print(
                f"target: {label} >= 10,000x faster than scikit-fuzzy: {r:,.0f}x "
                f"({'met' if r >= 1e4 else 'NOT met'})"
            )


if __name__ == "__main__":
    main()
