"""Stacked bundles: a row in compiled code is the plant's own bundle, its arrays views."""

import numpy as np
import pytest

from slungload._jit import kernel
from slungload.model.params import Params
from slungload.sim.loop import new_loop_memory
from slungload.sim.stacked import put_row, row, row_of, stack
from slungload.sim.trajectories import Helix


@kernel
def _row_sum_and_write(plants, mems, i):
    p, m = row_of(plants, i), row_of(mems, i)
    m.x[0] = p.M + p.l  # written through the view into the stack
    return m.work.k1.shape[0] + p.g


def test_a_row_is_the_bundle_of_its_plant_and_writes_through():
    plants = [Params(M=1.0 + i).packed() for i in range(3)]
    stacked = stack(plants)
    mems = stack([new_loop_memory()] * 3)
    assert type(row(stacked, 2)) is type(plants[2]) and row(stacked, 2) == plants[2]
    assert _row_sum_and_write(stacked, mems, 1) == 16 + plants[1].g
    assert mems.x[1, 0] == plants[1].M + plants[1].l
    assert mems.x[0, 0] == 0.0 and mems.x[2, 0] == 0.0  # the other rows untouched


def test_put_row_replaces_one_row_and_refuses_another_shape():
    packed = Helix().packed()
    stacked = stack([packed] * 2)
    other = Helix(radius=2.0).packed()
    put_row(stacked, 1, other)
    np.testing.assert_array_equal(stacked.par[1], other.par)
    np.testing.assert_array_equal(stacked.par[0], packed.par)
    with pytest.raises(ValueError, match=r"bundle\.points: shape \(2, 3\), the stacked rows"):
        put_row(stacked, 0, packed._replace(points=np.zeros((2, 3))))
