import numpy as np
import pytest

from slungload.fuzzy import paper_tuner
from slungload.fuzzy.table import (
    DEFAULT_TABLE_RESOLUTION,
    build_table,
    cached_table,
    engine_key,
    table_deviation,
)
from tests.tolerances import TABLE_AT_NODES_ATOL, TABLE_VS_EXACT_REL


@pytest.fixture(scope="module")
def tuner():
    return paper_tuner()


@pytest.fixture(scope="module")
def table(tuner):
    return cached_table(tuner)


def test_default_table_meets_the_accuracy_target(tuner, table):
    assert table.resolution == DEFAULT_TABLE_RESOLUTION
    dev = table_deviation(tuner, table, n_points=50_000, seed=11)
    assert set(dev) == {"dKp", "dKi", "dKd"}
    for name, d in dev.items():
        assert d <= TABLE_VS_EXACT_REL, (name, d)


def test_table_is_exact_at_the_nodes(tuner, table):
    rng = np.random.default_rng(5)
    i, j = rng.integers(0, table.resolution, (2, 200))
    e = table.lo[0] + i * table.step[0]
    ec = table.lo[1] + j * table.step[1]
    exact = tuner.evaluate({"e": e, "ec": ec})
    got = table.lookup(e, ec)
    for o, name in enumerate(tuner.output_names):
        np.testing.assert_allclose(got[o], exact[name], rtol=0, atol=TABLE_AT_NODES_ATOL)


def test_inputs_outside_the_universe_are_clipped(tuner, table):
    got = table.lookup(np.array([-7.0, 9.0]), np.array([4.0, -3.5]))
    want = table.lookup(np.array([-3.0, 3.0]), np.array([3.0, -3.0]))
    np.testing.assert_array_equal(got, want)


def test_coarse_table_is_measurably_worse(tuner):
    # the deviation measure is not vacuous: a 21-point table misses by far more
    coarse = build_table(tuner, 21)
    assert max(table_deviation(tuner, coarse, n_points=20_000).values()) > 10 * TABLE_VS_EXACT_REL


def test_disk_cache_round_trip_and_key(tmp_path, tuner):
    t1 = cached_table(tuner, resolution=101, directory=tmp_path)
    files = list(tmp_path.glob("table-*.npz"))
    assert len(files) == 1
    t2 = cached_table(tuner, resolution=101, directory=tmp_path)
    np.testing.assert_array_equal(t1.values, t2.values)
    assert engine_key(tuner, 101) != engine_key(tuner, 201)
    other = paper_tuner()
    assert engine_key(other, 101) == engine_key(tuner, 101)


def test_unwritable_cache_is_ignored(tmp_path, tuner):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    t = cached_table(tuner, resolution=31, directory=blocker / "sub")
    assert t.values.shape == (31, 31, 3)


def test_the_disk_cache_keeps_the_most_recently_used_tables_within_its_bounds(
    tmp_path, monkeypatch
):
    from slungload.fuzzy import table as table_mod

    monkeypatch.setattr(table_mod, "TABLE_CACHE_COUNT", 3)
    tuner = paper_tuner()

    def cached():
        return {p.name for p in tmp_path.glob("table-*.npz")}

    def name(resolution):
        return f"table-{table_mod.engine_key(tuner, resolution)}.npz"

    for resolution in (11, 12, 13):
        cached_table(tuner, resolution=resolution, directory=tmp_path)
    cached_table(tuner, resolution=11, directory=tmp_path)  # used again: now the newest
    cached_table(tuner, resolution=14, directory=tmp_path)  # the fourth: 12 goes
    assert cached() == {name(11), name(13), name(14)}

    one = (tmp_path / name(14)).stat().st_size
    monkeypatch.setattr(table_mod, "TABLE_CACHE_BYTES", 2 * one + one // 2)
    cached_table(tuner, resolution=15, directory=tmp_path)  # bytes bound: two fit
    assert len(cached()) == 2 and name(15) in cached() and name(14) in cached()
