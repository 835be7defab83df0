"""``tune --scheduler``: a generation's population evaluated on a real Dask cluster
gives exactly the tuning run that local evaluation gives."""

import pytest

pytest.importorskip("distributed", reason="dask.distributed is not installed (the [test] extra)")

from slungload.sim.scenario import load_scenario
from slungload.studies.tuning import tune
from slungload.studies.work import Work
from tests.integration.test_dask import local_cluster


@pytest.mark.slow
def test_tuning_on_a_dask_cluster_equals_local_tuning(tmp_path):
    scenario = load_scenario("paper")
    kw = {"budget": 10, "seed": 3, "duration": 1.0}
    local = tune(scenario, "pid", **kw, work=Work(workers=1))
    with local_cluster(tmp_path, 1) as (address, _, _):
        remote = tune(scenario, "pid", **kw, work=Work(scheduler=address))
    assert len(remote.history) == len(local.history) == 10
    assert remote.history.tolist() == local.history.tolist()
    assert remote.gains() == local.gains()


@pytest.mark.slow
def test_robustness_on_a_dask_cluster_equals_local(tmp_path):
    from slungload.studies.robustness import RobustnessGrid, run_robustness

    scenario = load_scenario("paper", overrides={"duration": 1.0})
    grid = RobustnessGrid(masses=(0.1, 0.5), cables=(0.3,), winds=(0.0, 2.0))
    local = run_robustness(scenario, grid, work=Work(workers=1))
    with local_cluster(tmp_path, 1) as (address, _, _):
        remote = run_robustness(scenario, grid, work=Work(scheduler=address))
    assert len(remote.rows) == len(local.rows) == 8
    assert remote.rows == local.rows  # same runs, same order, bit for bit


@pytest.mark.slow
def test_a_front_on_a_dask_cluster_equals_the_local_front(tmp_path):
    pytest.importorskip("pymoo")
    from slungload.studies.fronts import tune_front

    scenario = load_scenario("paper")
    kw = {"budget": 10, "seed": 3, "duration": 1.0}
    local = tune_front(scenario, "pid", **kw, work=Work(workers=1))
    with local_cluster(tmp_path, 1) as (address, _, _):
        remote = tune_front(scenario, "pid", **kw, work=Work(scheduler=address))
    assert remote.X.tobytes() == local.X.tobytes() and remote.F.tobytes() == local.F.tobytes()
    assert remote.front.tolist() == local.front.tolist()
