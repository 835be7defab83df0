"""Every script in examples/ runs to completion and prints what it promises."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.py"))
EXPECTED = {
    "drop_and_catch.py": "the cable is taut",
    "fis_round_trip.py": "completed",
    "hover_swing.py": "fuzzy-pid",
    "own_controller.py": "0.01 deg at t = 10 s",
    "python_control_linearisation.py": "6.0277",
}
# documented but not run: they need what CI does not install
NOT_RUN = {
    # stable-baselines3 and torch (the rl-train extra), and minutes of training
    "train_residual_ppo.py",
}


def test_every_example_is_listed():
    assert {p.name for p in EXAMPLES} == set(EXPECTED) | NOT_RUN


@pytest.mark.slow
@pytest.mark.parametrize(
    "script", [p for p in EXAMPLES if p.name not in NOT_RUN], ids=lambda p: p.name
)
def test_example_runs(script):
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert EXPECTED[script.name] in out.stdout
