"""slungload beside other quadrotor simulators (udaan, rotorpy, crazyflow, PyFlyt), each
flying the paper's helix with its own built-in controller, in interleaved rounds.

Run: ``python benchmarks/bench_peers.py --venvs DIR`` (about 20 minutes with every
peer on a loaded 2-core machine; ``--quick`` for a short check). Two tables:

* one run: the paper scenario's 60 s helix (``slungload.simulate``, PID), and each
  peer's own loop and controller on the same helix, in the same rounds (the order
  rotated each round); best and median wall time, real-time factor, the ratio to
  slungload's, and the RMS distance from the helix after 10 s (so that a fast peer
  that fell out of the sky shows);
* batched: ``SlungLoadVectorEnv`` (residual mode, zero residual: the PID cascade
  flies) at each ``--n`` beside each peer's own batched form, env steps per second.

Each peer runs in its own interpreter (``benchmarks/peers/drive_*.py``, stdin/stdout
JSON), from ``DIR/NAME/bin/python`` (made by ``benchmarks/peers/setup_venvs.sh DIR``);
udaan also from this interpreter when it imports it. A peer that is not installed is
skipped with a message. What each peer simulates (integrator, rate, precision, load)
is printed under the tables: the peers are not the same plant, and most carry no load.
Not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from bench_fuzzy import machine

from slungload.envs import SlungLoadVectorEnv
from slungload.experiment import simulate
from slungload.sim.run import run_record
from slungload.sim.scenario import load_scenario

HERE = Path(__file__).resolve().parent
DRIVERS = HERE / "peers"
# peer name: (module its interpreter must import, driver script)
PEERS = {
    "udaan": ("udaan", "drive_udaan.py"),
    "rotorpy": ("rotorpy", "drive_rotorpy.py"),
    "crazyflow": ("crazyflow", "drive_crazyflow.py"),
    "pyflyt": ("PyFlyt", "drive_pyflyt.py"),
}
SCORE_FROM = 10.0  # s, as benchmarks/peers/_serve.py
SLUNGLOAD_NOTES = (
    "rigid cable, point-mass load (16 states, Lagrangian), RK4 at 1 kHz, PID cascade "
    "100 Hz / 1 kHz, float64, numba; `simulate` with its metrics and result"
)
LOOP_NOTES = "the same run without `simulate`'s metrics and result: `run_record`, the loop"
SLUNGLOAD_BATCH_NOTES = "residual mode, 10 ms env step = 10 RK4 steps at 1 kHz, numba"


@dataclass
class Peer:
    """A running driver: its process, and what it told us."""

    name: str
    proc: subprocess.Popen
    log: Path
    notes: dict[str, str] = field(default_factory=dict)

    def ask(self, **request: object) -> dict:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return read_reply(self)

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def read_reply(peer: Peer) -> dict:
    """The next JSON line of a driver (peers print their own chatter on stdout too)."""
    assert peer.proc.stdout is not None
    for line in peer.proc.stdout:
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line)
            except json.JSONDecodeError:
                continue
    tail = peer.log.read_text(errors="replace")[-2000:]
    raise RuntimeError(f"{peer.name}: the driver exited ({peer.proc.wait()}); its stderr:\n{tail}")


def interpreter(name: str, module: str, venvs: Path) -> Path | None:
    """The python that imports ``module``: DIR/NAME/bin/python, or (udaan) this one."""
    candidates = [venvs / name / "bin" / "python"]
    if name == "udaan":
        candidates.append(Path(sys.executable))
    for python in candidates:
        if python.exists():
            probe = subprocess.run(
                [str(python), "-c", f"import {module}"], capture_output=True, text=True
            )
            if probe.returncode == 0:
                return python
    return None


def start_peers(names: list[str], venvs: Path, logs: Path) -> list[Peer]:
    peers = []
    for name in names:
        module, script = PEERS[name]
        python = interpreter(name, module, venvs)
        if python is None:
            print(f"  {name}: skipped, not installed (no {venvs / name}/bin/python that "
                  f"imports {module}; benchmarks/peers/setup_venvs.sh {venvs} {name} "
                  "makes one)")  # fmt: skip
            continue
        log = logs / f"{name}.stderr"
        env = {**os.environ, "PYTHONPATH": str(DRIVERS)}
        proc = subprocess.Popen(
            [str(python), str(DRIVERS / script)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=log.open("w"),
            text=True,
            env=env,
            cwd=logs,  # where a peer's own log files land (MuJoCo writes MUJOCO_LOG.TXT)
        )
        peer = Peer(name, proc, log)
        read_reply(peer)  # {"ready": true}: imported
        print(f"  {name}: {python}")
        peers.append(peer)
    return peers


def rms_error(result) -> float:
    """RMS distance (m) of the UAV from its reference at t >= SCORE_FROM."""
    i = [result.labels.index(k) for k in ("x", "y", "z", "x_ref", "y_ref", "z_ref")]
    keep = result.t >= SCORE_FROM
    if not keep.any():
        return float("nan")
    d = result.data[keep][:, i[:3]] - result.data[keep][:, i[3:]]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def slungload_single(duration: float, loop_only: bool = False) -> dict:
    """One paper run through ``simulate`` (or, ``loop_only``, ``run_record``), timed."""
    scenario = load_scenario("paper", overrides={"duration": duration})
    t0 = time.perf_counter()
    result = run_record(scenario) if loop_only else simulate(scenario)
    wall = time.perf_counter() - t0
    return {"wall": wall, "sim_time": float(result.t[-1]), "rms_error": rms_error(result),
            "notes": LOOP_NOTES if loop_only else SLUNGLOAD_NOTES}  # fmt: skip


class SlungloadBatch:
    """``SlungLoadVectorEnv`` at one N, built once; zero residual, so the PID flies."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.env = SlungLoadVectorEnv(
            n, "paper", action_mode="residual", overrides={"duration": 60.0}
        )
        self.env.reset(seed=0)
        self.env.step(np.zeros((n, 4), dtype=np.float32))  # compile
        self.period = self.env.parts.setup.control_period * self.env.parts.packed.substeps

    def __call__(self, steps: int) -> dict:
        actions = np.zeros((self.n, 4), dtype=np.float32)
        self.env.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(steps):
            self.env.step(actions)
        wall = time.perf_counter() - t0
        return {"wall": wall, "env_steps": self.n * steps, "env_step_seconds": self.period,
                "physics_per_env_step": f"{self.env.parts.packed.substeps} RK4 steps at 1 kHz",
                "notes": SLUNGLOAD_BATCH_NOTES}  # fmt: skip


def rounds_of(runners: dict, rounds: int, request) -> dict[str, list[dict]]:
    """Each runner once a round, the order rotated each round; failures kept as errors."""
    names = list(runners)
    out: dict[str, list[dict]] = {k: [] for k in names}
    for r in range(rounds):
        order = names[r % len(names) :] + names[: r % len(names)]
        for name in order:
            reply = request(name, runners[name])
            if "error" in reply:
                print(f"    {name}: {reply['error']}")
            out[name].append(reply)
        print(f"    round {r + 1}/{rounds} done")
    return out


def ok(replies: list[dict]) -> list[dict]:
    return [x for x in replies if "error" not in x]


def single_table(results: dict[str, list[dict]]) -> list[str]:
    base = ok(results["slungload"])
    b_best = min(x["wall"] for x in base)
    b_med = statistics.median(x["wall"] for x in base)
    lines = [
        "| simulator | best wall (s) | median wall (s) | real-time factor (best) "
        "| x slungload (best / median) | RMS error after 10 s (m) |",
        "|---|---|---|---|---|---|",
    ]
    for name, replies in results.items():
        good = ok(replies)
        if not good:
            lines.append(f"| {name} | failed: {replies[0].get('error', '?')} | | | | |")
            continue
        best = min(x["wall"] for x in good)
        med = statistics.median(x["wall"] for x in good)
        rtf = good[0]["sim_time"] / best
        err = statistics.median(x["rms_error"] for x in good)
        lines.append(f"| {name} | {best:.3f} | {med:.3f} | {rtf:,.0f}x "
                     f"| {best / b_best:.1f}x / {med / b_med:.1f}x | {err:.3f} |")  # fmt: skip
    return lines


def batched_table(results: dict[tuple[str, int], list[dict]]) -> list[str]:
    lines = [
        "| simulator | N | env step | physics per env step | env steps/s (best) "
        "| env steps/s (median) | simulated s per wall s (best) | slungload / it (best) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    best_of = {}
    for key, replies in results.items():
        good = ok(replies)
        if good:
            best_of[key] = max(x["env_steps"] / x["wall"] for x in good)
    for (name, n), replies in results.items():
        good = ok(replies)
        if not good:
            lines.append(f"| {name} | {n} | | | not timed (below) | | | |")
            continue
        rates = [x["env_steps"] / x["wall"] for x in good]
        step_s = good[0].get("env_step_seconds", 0.01)
        base = best_of.get(("slungload", n))
        ratio = f"{base / best_of[(name, n)]:.1f}x" if base else ""
        lines.append(
            f"| {name} | {n} | {step_s * 1e3:.1f} ms | {good[0]['physics_per_env_step']} "
            f"| {max(rates):,.0f} | {statistics.median(rates):,.0f} "
            f"| {max(rates) * step_s:,.0f} | {ratio} |"
        )
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venvs", type=Path, default=Path(os.environ.get(
        "SLUNGLOAD_PEER_VENVS", Path.home() / ".cache" / "slungload-peers")),
        help="folder of the peers' virtual environments (default $SLUNGLOAD_PEER_VENVS "
             "or ~/.cache/slungload-peers)")  # fmt: skip
    ap.add_argument("--peers", nargs="*", default=list(PEERS), choices=list(PEERS))
    ap.add_argument("--duration", type=float, default=60.0, help="s simulated per run")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--n", type=int, nargs="*", default=[64, 1024], help="batch sizes")
    ap.add_argument("--batch-steps", type=int, default=100, help="env steps per batched timing")
    ap.add_argument("--quick", action="store_true", help="10 s runs, 1 round, N = 64, 20 steps")
    args = ap.parse_args()
    if args.quick:
        args.duration, args.rounds, args.n, args.batch_steps = 10.0, 1, [64], 20
    print(f"machine: {machine()}")
    print(f"the paper helix, {args.duration:g} s; {args.rounds} interleaved rounds")

    with tempfile.TemporaryDirectory() as logs:
        peers = start_peers(args.peers, args.venvs, Path(logs))
        try:
            print("  warming up (imports, JIT compiles) ...")
            slungload_single(2.0)
            for p in peers:
                reply = p.ask(case="single", duration=2.0)
                if "error" in reply:
                    print(f"    {p.name}: {reply['error']}")
            ours = ("slungload", "slungload loop")
            runners: dict[str, object] = {k: None for k in ours}
            runners.update({p.name: p for p in peers})

            def single(name, peer):
                if peer is None:
                    return slungload_single(args.duration, loop_only=name == ours[1])
                return peer.ask(case="single", duration=args.duration)

            print("  one run:")
            singles = rounds_of(runners, args.rounds, single)
            batched: dict[tuple[str, int], list[dict]] = {}
            for n in args.n:
                print(f"  batched, N = {n}:")
                vec = SlungloadBatch(n)

                def batch(name, peer, n=n, vec=vec):
                    if peer is None:
                        return vec(args.batch_steps)
                    return peer.ask(case="batched", n=n, steps=args.batch_steps)

                batch_runners = {k: v for k, v in runners.items() if k != ours[1]}
                out = rounds_of(batch_runners, args.rounds, batch)
                for name, replies in out.items():
                    batched[(name, n)] = replies
                del vec
        finally:
            for p in peers:
                p.close()

    print()
    print(f"One run, the {args.duration:g} s helix, best and median of {args.rounds}:\n")
    print("\n".join(single_table(singles)))
    print(f"\nBatched, {args.batch_steps} env steps a timing, best and median of "
          f"{args.rounds}:\n")  # fmt: skip
    print("\n".join(batched_table(batched)))
    print("\nWhat each simulates:\n")
    notes = {name: ok(r)[0]["notes"] for name, r in singles.items() if ok(r)}
    for (name, n), r in batched.items():
        if n == args.n[-1]:
            notes[f"{name} (batched)"] = ok(r)[0]["notes"] if ok(r) else r[0]["error"]
    for name, note in notes.items():
        print(f"- {name}: {note}")


if __name__ == "__main__":
    main()
