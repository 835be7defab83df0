"""Local worker processes end when their parent does, even when it is SIGKILLed.

A parent killed outright cannot stop its pool; its workers must not wait on the task
queue forever (``sweep --workers``, ``tune``, the studies all use
:func:`slungload.cluster.iter_unordered`). The workers inherit the write end of a
pipe; the read end sees end-of-file once the last of them is gone.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.skipif(
    sys.platform == "win32", reason="SIGKILL and select() on a pipe are POSIX"
)

PARENT = textwrap.dedent(
    """
    import os
    import sys
    import time

    from slungload import cluster


    def busy(i):
        sys.stdout.write(f"{os.getpid()}\\n")  # one write: two workers share the pipe
        sys.stdout.flush()
        time.sleep(300)  # a long run: the parent is killed meanwhile


    if __name__ == "__main__":
        for _ in cluster.iter_unordered(busy, [(0,), (1,)], workers=2):
            pass
    """
)

GONE_WITHIN = 30.0
"""Seconds the workers get to end after the parent (the watchdog checks every second)."""


def test_sigkill_of_the_parent_ends_its_workers(tmp_path):
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    r, w = os.pipe()
    proc = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.PIPE, text=True, pass_fds=(w,)
    )
    os.close(w)  # from here only the parent and its workers hold it
    try:
        pids: list[int] = []
        while len(pids) < 2:  # both workers are busy (other output, if any, is not a pid)
            line = proc.stdout.readline()
            assert line, "the parent ended before both workers started"
            if line.strip().isdigit():
                pids.append(int(line))
        assert len(set(pids)) == 2 and proc.pid not in pids
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        readable, _, _ = select.select([r], [], [], GONE_WITHIN)
        # end-of-file: every worker has closed the pipe, which a process does as it exits
        assert readable and os.read(r, 1) == b"", "a worker outlived its parent"
    finally:
        os.close(r)
        proc.stdout.close()
        if proc.poll() is None:
            proc.kill()
