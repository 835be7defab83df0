"""benchmarks/bench_peers.py: the peers fly slungload's paper helix and plant, and the
benchmark measures slungload and names every peer it cannot find."""

import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import pytest

from slungload.sim.build import build_run
from slungload.sim.scenario import load_scenario

BENCH = Path(__file__).parents[2] / "benchmarks"


def drivers_common():
    """benchmarks/peers/_serve.py, the helix and plant every peer driver uses."""
    spec = importlib.util.spec_from_file_location("_serve", BENCH / "peers" / "_serve.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_drivers_fly_the_paper_scenario():
    serve = drivers_common()
    scenario = load_scenario("paper")
    helix = build_run(scenario).trajectory
    for t in (0.0, 1.0, 7.3, 59.9):
        pos, vel, acc, yaw, yaw_rate = serve.helix(t)
        ref = helix.reference(t)
        assert pos == pytest.approx(ref.position, abs=1e-12)
        assert vel == pytest.approx(ref.velocity, abs=1e-12)
        assert acc == pytest.approx(ref.acceleration, abs=1e-12)
        assert (yaw, yaw_rate) == pytest.approx((ref.yaw, ref.yaw_rate), abs=1e-12)
    p = scenario.plant
    assert (serve.UAV_MASS, serve.LOAD_MASS, serve.CABLE, serve.ARM) == (
        p.uav_mass, p.load_mass, p.cable_length, p.arm_length
    )  # fmt: skip
    assert serve.INERTIA == (p.inertia_x, p.inertia_y, p.inertia_z)
    assert serve.GRAVITY == p.gravity


def test_error_score_is_the_rms_distance_after_the_transient():
    serve = drivers_common()
    score = serve.ErrorScore()
    score.add(serve.SCORE_FROM - 1.0, (100.0, 0.0, 0.0))  # before the transient ends: left out
    for t, dz in ((serve.SCORE_FROM, 3.0), (serve.SCORE_FROM + 1.0, 4.0)):
        x, y, z = serve.helix(t)[0]
        score.add(t, (x, y, z + dz))
    assert score.rms() == pytest.approx(math.sqrt((9.0 + 16.0) / 2))


@pytest.mark.slow
def test_bench_measures_slungload_and_skips_missing_peers(tmp_path):
    out = subprocess.run(
        [sys.executable, str(BENCH / "bench_peers.py"), "--venvs", str(tmp_path),
         "--peers", "rotorpy", "crazyflow", "--duration", "1", "--rounds", "1",
         "--n", "2", "--batch-steps", "2"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    for peer in ("rotorpy", "crazyflow"):
        assert f"{peer}: skipped, not installed" in out.stdout
        assert f"| {peer} |" not in out.stdout
    rows = [line for line in out.stdout.splitlines() if line.startswith("| slungload")]
    assert len(rows) == 3  # simulate, the loop alone, the vector env at N = 2
    assert "| slungload | 2 | 10.0 ms | 10 RK4 steps at 1 kHz |" in out.stdout
