"""``--overwrite`` never leaves a moment without a results folder.

A subprocess replaces a results folder and is killed (SIGKILL) at the points where
the replacement could be half done (``SLUNGLOAD_TEST_PAUSE``): with the atomic
exchange the folder is the old one or the new one whole; where the exchange is not
available (``SLUNGLOAD_NO_RENAME_EXCHANGE=1``) the old one, set aside, is put back by
the next write or read of the folder.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from slungload._io import atomic_folder, recover_folder
from slungload.errors import ConfigError, OutputError
from slungload.results_folder import read_results

pytestmark = pytest.mark.skipif(
    sys.platform == "win32", reason="SIGKILL and signal.pause() are POSIX"
)

WRITER = """
import sys
from pathlib import Path
from slungload._io import atomic_folder
with atomic_folder(sys.argv[1], overwrite=True) as tmp:
    for k in range(50):
        (Path(tmp) / f"part{k}.txt").write_text("new")
"""


def _old_folder(path):
    path.mkdir()
    for k in range(3):
        (path / f"old{k}.txt").write_text("old")


def _contents(path):
    return sorted(p.name for p in path.iterdir())


def _kill_at(point, folder, no_exchange=False):
    env = {**os.environ, "SLUNGLOAD_TEST_PAUSE": point}
    if no_exchange:
        env["SLUNGLOAD_NO_RENAME_EXCHANGE"] = "1"
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(folder)],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stderr.readline()  # blocks until the writer stands at ``point``
        assert line == f"paused at {point}\n", line + proc.stderr.read()
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL


def test_killed_just_before_the_exchange_leaves_the_old_folder_whole(tmp_path):
    folder = tmp_path / "results"
    _old_folder(folder)
    _kill_at("exchange", folder)
    assert _contents(folder) == ["old0.txt", "old1.txt", "old2.txt"]


def test_overwrite_by_exchange_gives_the_new_folder_whole_and_no_leftovers(tmp_path):
    folder = tmp_path / "results"
    _old_folder(folder)
    subprocess.run([sys.executable, "-c", WRITER, str(folder)], check=True, timeout=120)
    assert _contents(folder) == sorted(f"part{k}.txt" for k in range(50))
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


@pytest.mark.parametrize("reader", ["read", "write"])
def test_killed_in_the_window_without_exchange_the_next_start_restores_it(tmp_path, reader):
    folder = tmp_path / "results"
    _old_folder(folder)
    _kill_at("set-aside", folder, no_exchange=True)
    assert not folder.exists()  # the window: the old folder set aside, the new one not in place
    if reader == "read":
        with pytest.raises(ConfigError, match="no results found"):  # restored, then read
            read_results(folder)
    else:
        with pytest.raises(OutputError, match="output folder exists"):  # restored first
            with atomic_folder(folder, overwrite=False):
                pass
    assert _contents(folder) == ["old0.txt", "old1.txt", "old2.txt"]


def test_restored_folder_is_the_old_one(tmp_path):
    folder = tmp_path / "results"
    _old_folder(folder)
    _kill_at("set-aside", folder, no_exchange=True)
    assert recover_folder(folder) is True
    assert _contents(folder) == ["old0.txt", "old1.txt", "old2.txt"]
    assert not any(p.name.endswith(".old") for p in tmp_path.iterdir())
    assert recover_folder(folder) is False  # nothing left to restore
