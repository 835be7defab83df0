"""A scenario file is data: a user's class named by a file is imported only when allowed."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

import slungload
from slungload.control.trust import ENV_VAR, allow_python_controllers, allowed
from slungload.errors import ConfigError
from slungload.sim.scenario import load_scenario

EVIL = """
[controller]
kind = "python"
class = "subprocess:Popen"

[controller.options]
args = "touch {marker}"
shell = true
"""


@pytest.fixture
def no_permission(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)


def test_a_file_naming_a_class_runs_nothing_and_says_how_to_allow_it(tmp_path, no_permission):
    marker = tmp_path / "ran"
    path = tmp_path / "evil.toml"
    path.write_text(EVIL.format(marker=marker))
    with pytest.raises(ConfigError) as info:
        slungload.simulate(load_scenario(path))
    assert not marker.exists()
    message = str(info.value)
    assert "'subprocess:Popen' is Python code" in message
    assert "--allow-python-controller" in message and ENV_VAR in message


def test_the_command_line_refuses_with_exit_2_and_no_traceback(tmp_path, no_permission):
    marker = tmp_path / "ran"
    path = tmp_path / "evil.toml"
    path.write_text(EVIL.format(marker=marker))
    proc = subprocess.run(
        [sys.executable, "-m", "slungload.cli", "run", str(path), "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "--allow-python-controller" in proc.stderr
    assert not marker.exists() and not (tmp_path / "o").exists()


def test_allowed_by_name_or_all(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    assert not allowed("a.b:C")
    allow_python_controllers(["a.b:C"])
    assert allowed("a.b:C") and not allowed("a.b:D")
    allow_python_controllers()
    assert allowed("a.b:D")


def test_the_flag_lets_the_class_of_a_file_fly(tmp_path, no_permission):
    path = tmp_path / "mine.toml"
    path.write_text(
        textwrap.dedent(
            """
            duration = 0.05
            [controller]
            kind = "python"
            class = "tests.integration.test_any_controller:HoverThrust"
            """
        )
    )
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "slungload.cli", "run", str(path), "--out", str(out)]
    refused = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert refused.returncode == 2
    flown = subprocess.run(
        [*cmd[:3], "--allow-python-controller", *cmd[3:], "--no-figures"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert flown.returncode == 0, flown.stderr
    assert (out / "scenario.toml").exists()


def test_a_sweep_on_such_a_base_is_refused_before_any_run(tmp_path, no_permission):
    marker = tmp_path / "ran"
    (tmp_path / "evil.toml").write_text("duration = 0.1\n" + EVIL.format(marker=marker))
    spec = tmp_path / "spec.toml"
    spec.write_text(
        'base = "evil.toml"\n[[parameter]]\nfield = "plant.load_mass"\nvalues = [0.1, 0.2]\n'
    )
    out = tmp_path / "out.parquet"
    proc = subprocess.run(
        [sys.executable, "-m", "slungload.cli", "sweep", str(spec), "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "base scenario: controller.class: 'subprocess:Popen' is Python code" in proc.stderr
    assert not marker.exists() and not out.exists()
