"""Long studies interrupted at about half and resumed give the files of an uninterrupted run.

The interruption is injected deterministically: the simulator raises
KeyboardInterrupt at its (N + 1)-th call (``--workers 1``: every run is in this
process), as Ctrl-C would mid-run. The uninterrupted run of the same command is the
independent reference; the folders must hold the same files, byte for byte. One
test sends a real SIGINT to a ``slungload tune`` subprocess with worker processes.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from slungload import experiment
from slungload.cli import main
from slungload.studies.journal import JOURNAL_FILE, STATE_FILE

SHORT = "2"  # s of simulated time per run: the studies' arithmetic, not the physics


class StopAfter:
    """The simulator, raising KeyboardInterrupt instead of running its (n + 1)-th call."""

    def __init__(self, n: int) -> None:
        self.n, self.calls = n, 0
        self.simulate = experiment.simulate

    def __call__(self, *args, **kwargs):
        if self.calls >= self.n:
            raise KeyboardInterrupt
        self.calls += 1
        return self.simulate(*args, **kwargs)


def folder_bytes(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def journal_records(folder: Path) -> list[dict]:
    lines = (folder / JOURNAL_FILE).read_text().splitlines()
    return [json.loads(line) for line in lines[1:]]


def interrupt_and_resume(tmp_path, monkeypatch, capsys, argv: list[str], n: int) -> None:
    """Run ``argv`` whole; again stopped after ``n`` runs, then resumed: same files."""
    full, part = tmp_path / "full", tmp_path / "part"
    assert main([*argv, "--workers", "1", "--out", str(full)]) in (0, 1)
    with monkeypatch.context() as m:
        m.setattr(experiment, "simulate", StopAfter(n))
        assert main([*argv, "--workers", "1", "--out", str(part)]) == 130
    err = capsys.readouterr().err
    assert f"{n} of " in err and "kept in" in err and "--resume" in err
    assert len(journal_records(part)) == n
    state = json.loads((part / STATE_FILE).read_text())
    assert state["state"] == "interrupted" and state["evaluations kept"] == n
    # without --resume the interrupted folder is neither reused nor overwritten
    assert main([*argv, "--workers", "1", "--out", str(part)]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main([*argv, "--workers", "1", "--out", str(part), "--resume"]) in (0, 1)
    assert not (part / JOURNAL_FILE).exists() and not (part / STATE_FILE).exists()
    a, b = folder_bytes(full), folder_bytes(part)
    assert sorted(a) == sorted(b)
    for name in a:
        assert a[name] == b[name], name


def test_tune_interrupted_at_half_resumes_to_the_same_files(tmp_path, monkeypatch, capsys):
    argv = ["tune", "--controller", "pid", "--budget", "10", "--duration", SHORT]
    interrupt_and_resume(tmp_path, monkeypatch, capsys, argv, 6)


@pytest.mark.slow
def test_tune_of_two_controllers_interrupted_in_the_second(tmp_path, monkeypatch, capsys):
    argv = ["tune", "--budget", "10", "--duration", SHORT]
    interrupt_and_resume(tmp_path, monkeypatch, capsys, argv, 13)


def test_calibrate_interrupted_at_half_resumes_to_the_same_files(tmp_path, monkeypatch, capsys):
    # its figures read the final 10 s window, so a run lasts at least that; with the swing
    # bound (penalised candidates) and the peak reading, which the resume must repeat
    argv = ["calibrate", "--controller", "pid", "--budget", "10", "--duration", "10",
            "--swing-peak-max", "5", "--swing-reading", "peak"]  # fmt: skip
    interrupt_and_resume(tmp_path, monkeypatch, capsys, argv, 5)


def test_robustness_interrupted_at_half_resumes_to_the_same_files(tmp_path, monkeypatch, capsys):
    argv = ["robustness", "--masses", "0.1,0.3", "--cables", "1", "--winds", "0",
            "--duration", SHORT, "--no-report"]  # fmt: skip
    interrupt_and_resume(tmp_path, monkeypatch, capsys, argv, 2)


@pytest.mark.slow
def test_transfer_interrupted_in_its_tuning_resumes_to_the_same_files(
    tmp_path, monkeypatch, capsys
):
    argv = ["transfer", "--controllers", "pid", "--budget", "10", "--duration", SHORT]
    interrupt_and_resume(tmp_path, monkeypatch, capsys, argv, 7)


@pytest.mark.slow
def test_sensitivity_interrupted_at_half_resumes_to_the_same_files(tmp_path, monkeypatch, capsys):
    argv = ["compare", "--sensitivity", "--duration", "1", "--no-report"]
    interrupt_and_resume(tmp_path, monkeypatch, capsys, argv, 28)


def test_resume_with_other_settings_is_refused_naming_them(tmp_path, monkeypatch, capsys):
    argv = ["tune", "--controller", "pid", "--budget", "10", "--duration", SHORT, "--workers", "1"]
    out = tmp_path / "t"
    with monkeypatch.context() as m:
        m.setattr(experiment, "simulate", StopAfter(3))
        assert main([*argv, "--out", str(out)]) == 130
    capsys.readouterr()
    assert main([*argv, "--seed", "1", "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "journal.jsonl" in err and "seed" in err and "Traceback" not in err
    assert len(journal_records(out)) == 3  # the refused resume kept the journal as it was


@pytest.mark.slow
def test_ctrl_c_in_tune_with_workers_keeps_the_work_and_resumes(tmp_path, monkeypatch, capsys):
    """A real SIGINT to the process group, as a terminal's Ctrl-C: no worker traceback.

    Fuzzy PID with exact inference over 20 s (about 0.3 s a run) so that the interrupt,
    sent once the journal holds a few runs, comes while most of the budget is still ahead.
    """
    argv = [
        "tune", "--controller", "fuzzy-pid", "--budget", "40", "--duration", "20", "--workers", "2",
    ]  # fmt: skip
    part, full = tmp_path / "part", tmp_path / "full"
    src = str(Path(experiment.__file__).parents[1])
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "slungload.cli", *argv, "--out", str(part)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
    )
    journal = part / JOURNAL_FILE
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and len(journal.read_text().splitlines()) > 6:
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    text = err.decode()
    assert proc.returncode == 130, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text
    assert "kept in" in text and "--resume" in text
    kept = len(journal_records(part))
    assert 6 <= kept < 40
    assert main([*argv, "--out", str(part), "--resume"]) == 0
    assert main([*argv, "--out", str(full)]) == 0
    a, b = folder_bytes(full), folder_bytes(part)
    assert sorted(a) == sorted(b)
    for name in a:
        assert a[name] == b[name], name


def test_a_journal_the_optimiser_does_not_replay_is_refused(tmp_path, monkeypatch, capsys):
    argv = ["tune", "--controller", "pid", "--budget", "10", "--duration", SHORT, "--workers", "1"]
    out = tmp_path / "t"
    with monkeypatch.context() as m:
        m.setattr(experiment, "simulate", StopAfter(3))
        assert main([*argv, "--out", str(out)]) == 130
    lines = (out / JOURNAL_FILE).read_text().splitlines()
    rec = json.loads(lines[2])  # evaluation 1: a point of the initial Latin hypercube
    rec["v"]["x"][0] += 1e-12  # as another optimiser (another scipy) would have proposed
    lines[2] = json.dumps(rec)
    (out / JOURNAL_FILE).write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main([*argv, "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "evaluation 1 of pid was at another point" in err and "internal error" not in err


def test_bad_input_found_by_the_optimiser_runs_is_bad_input_not_a_bug(tmp_path, capsys):
    # calibrate reads figures over the final 10 s: a 2 s run cannot give them
    argv = ["calibrate", "--controller", "pid", "--budget", "10", "--duration", "2",
            "--workers", "1", "--out", str(tmp_path / "c")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "window = 10.0 s is longer than the record" in err and "internal error" not in err
    assert not (tmp_path / "c").exists()  # nothing finished, nothing left behind
