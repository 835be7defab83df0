"""``tune --scheduler``: a generation's population evaluated on a real Dask cluster
gives exactly the tuning run that local evaluation gives."""

import json

import pytest

pytest.importorskip("distributed", reason="dask.distributed is not installed (the [test] extra)")

from slungload.sim.scenario import load_scenario
from slungload.studies.tuning import tune
from tests.integration.test_dask import STARTUP_TIMEOUT, _dask, _wait_for


@pytest.mark.slow
def test_tuning_on_a_dask_cluster_equals_local_tuning(tmp_path):
    from distributed import Client

    scenario = load_scenario("paper")
    kw = {"budget": 10, "seed": 3, "duration": 1.0}
    local = tune(scenario, "pid", workers=1, **kw)
    scheduler_file = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(
            _dask(
                "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                "--scheduler-file", str(scheduler_file),
            )
        )  # fmt: skip
        _wait_for(lambda: scheduler_file.exists() and "address" in scheduler_file.read_text(),
                  "the scheduler address")  # fmt: skip
        address = json.loads(scheduler_file.read_text())["address"]
        procs.append(
            _dask(
                "worker",
                address,
                "--host",
                "127.0.0.1",
                "--nthreads",
                "1",
                "--no-nanny",
                "--no-dashboard",
            )
        )
        with Client(address, set_as_default=False) as client:
            client.wait_for_workers(1, timeout=STARTUP_TIMEOUT)
        remote = tune(scenario, "pid", scheduler=address, **kw)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            p.wait(timeout=30)
    assert len(remote.history) == len(local.history) == 10
    assert remote.history.tolist() == local.history.tolist()
    assert remote.gains() == local.gains()
