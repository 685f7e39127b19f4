"""The centre's neighbour look-up finds every bot within reach, as checking all of them would."""
import math
import random

import pytest

from city_rescue.common.spatial_grid import SpatialGrid


def test_near_holds_every_key_within_one_cell_of_the_point_after_moves():
    rng = random.Random(4)
    grid, where = SpatialGrid(0.45), {}
    for step in range(3000):
        key = rng.randrange(60)
        where[key] = (rng.uniform(-1.0, 6.0), rng.uniform(-1.0, 4.0))   # also below zero
        grid.move(key, *where[key])
        if step % 10 == 0:
            x, y = rng.uniform(-1.0, 6.0), rng.uniform(-1.0, 4.0)
            near = grid.near(x, y)
            within = {k for k, (kx, ky) in where.items() if math.hypot(kx - x, ky - y) <= 0.45}
            assert within <= set(near)
            assert all(abs(where[k][0] - x) < 0.9 + 1e-9 and abs(where[k][1] - y) < 0.9 + 1e-9 for k in near)
            assert near == sorted(near) and len(near) == len(set(near))


def test_a_key_is_only_where_it_was_last_moved_to():
    grid = SpatialGrid(0.5)
    grid.move(7, 0.1, 0.1)
    grid.move(7, 5.0, 5.0)
    assert grid.near(0.1, 0.1) == [] and grid.near(5.1, 4.9) == [7]


@pytest.mark.parametrize("cell", [0.0, -1.0, float("nan"), float("inf")])
def test_a_cell_size_that_is_no_size_is_refused(cell):
    with pytest.raises(ValueError):
        SpatialGrid(cell)
