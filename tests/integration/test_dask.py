"""A sweep on a real Dask cluster (scheduler + two workers on 127.0.0.1) survives a lost worker.

The cluster is started as the ``dask`` command line starts it, in subprocesses, on
loopback with ports chosen by the OS (``--port 0``, ``--scheduler-file``). After
the first results arrive one worker is killed (SIGKILL, no nanny to restart it);
Dask re-runs its chunks on the other worker, and the file must hold exactly the
rows of the in-process sweep, run for run. No sleeps: every wait polls a condition
with a deadline.
"""

import contextlib
import json
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("distributed", reason="dask.distributed is not installed (the [test] extra)")

from slungload import cluster
from slungload.studies.sweep import run_sweep, spec_from_dict
from slungload.studies.work import Work
from tests.unit.test_sweep import _rows, assert_rows_equal

STARTUP_TIMEOUT = 60.0  # s, scheduler file and two workers registered


def _spec():
    return spec_from_dict(
        {
            "base": "paper",
            "mode": "random",
            "samples": 40,
            "seed": 5,
            "overrides": {"duration": 10.5, "disturbance": {"gust_std_uav": 0.3}},
            "parameter": [
                {"field": "plant.load_mass", "low": 0.1, "high": 0.5},
                {"field": "plant.cable_length", "low": 0.2, "high": 1.0},
                {"field": "disturbance.wind_force_uav.0", "low": 0.0, "high": 2.0},
            ],
        },
        "dask-test",
    )


def _dask(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "dask", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _wait_for(condition, what):
    deadline = time.monotonic() + STARTUP_TIMEOUT
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out waiting for {what}")
        time.sleep(0.05)  # polling a subprocess's state, not a timing crutch


@contextlib.contextmanager
def local_cluster(tmp_path, n_workers):
    """A ``dask scheduler`` and ``n_workers`` ``dask worker`` processes on 127.0.0.1.

    Yields ``(address, worker processes, scheduler process)``; everything is torn down
    on exit.
    """
    from distributed import Client

    scheduler_file = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(
            _dask(
                "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                "--scheduler-file", str(scheduler_file),
            )
        )  # fmt: skip
        _wait_for(scheduler_file.exists, "the scheduler file")
        _wait_for(lambda: "address" in scheduler_file.read_text(), "the scheduler address")
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        workers = [
            _dask(
                "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny",
                "--no-dashboard", "--name", f"w{k}",
            )
            for k in range(n_workers)
        ]  # fmt: skip
        procs += workers
        with Client(address, set_as_default=False) as client:
            client.wait_for_workers(n_workers, timeout=STARTUP_TIMEOUT)
        yield address, workers, procs[0]
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.mark.slow
def test_sweep_on_a_dask_cluster_survives_a_killed_worker_and_equals_in_process(tmp_path):
    with local_cluster(tmp_path, 2) as (address, workers, _):
        killed = []

        def kill_one_worker(done, total):
            if not killed and done < total:
                workers[0].send_signal(signal.SIGKILL)
                workers[0].wait()
                killed.append(done)

        spec = _spec()
        summary = run_sweep(
            spec,
            tmp_path / "dask.parquet",
            chunk_size=2,
            callback=kill_one_worker,
            work=Work(scheduler=address),
        )
        assert killed, "the worker was not killed mid-sweep"
        assert killed[0] < 40 and summary.written == 40 and summary.state == "complete"
        assert workers[1].poll() is None  # the other worker did the rest

        run_sweep(spec, tmp_path / "local.parquet", work=Work(workers=1))
        dask_rows, local_rows = _rows(tmp_path / "dask.parquet"), _rows(tmp_path / "local.parquet")
        assert [r["run"] for r in dask_rows] == list(range(40))
        assert_rows_equal(dask_rows, local_rows)

        # the tuner's path: a population evaluated in chunks on the cluster, in order
        items = [-3, 1, -4, 1, -5, 9, -2, 6]
        assert cluster.map_chunks(abs, items, scheduler=address, chunk_size=3) == list(
            map(abs, items)
        )


@pytest.mark.slow
def test_a_lost_scheduler_keeps_the_finished_runs_and_says_so(tmp_path):
    from slungload.errors import ServiceLost
    from slungload.studies.sweep import sweep_metadata

    out = tmp_path / "dask.parquet"
    with local_cluster(tmp_path, 1) as (address, _, scheduler):
        lost = []

        def kill_the_scheduler(done, total):
            if not lost:
                scheduler.send_signal(signal.SIGKILL)
                scheduler.wait()
                lost.append(done)

        with pytest.raises(ServiceLost) as exc:
            run_sweep(
                _spec(),
                out,
                chunk_size=2,
                callback=kill_the_scheduler,
                work=Work(scheduler=address),
            )
    kept = lost[0]
    assert str(exc.value).startswith(f"lost the Dask scheduler at {address} (")
    assert str(exc.value).endswith(
        f"the {kept} finished runs are in {out} (state = failed): run again with "
        "resume=True for the rest"
    )
    assert "\n" not in str(exc.value)
    meta = sweep_metadata(out)
    assert (meta["slungload.sweep.state"], meta["slungload.sweep.rows"]) == ("failed", str(kept))
    summary = run_sweep(_spec(), out, resume=True, work=Work(workers=1))
    assert (summary.kept, summary.written, summary.state) == (kept, 40, "complete")
    run_sweep(_spec(), tmp_path / "local.parquet", work=Work(workers=1))
    assert_rows_equal(_rows(out), _rows(tmp_path / "local.parquet"))
