"""Bots start on any lane kind (curves and intersections too), never in each other's way,
and a map too small for the fleet says so with its limit."""
import math
import os
import random

import pytest

from city_rescue.sim.bot import boxes_overlap, footprint_corners
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.placement import MapTooSmall, capacity, start_spots
from city_rescue.sim.world import World, WorldParams

MAPS = os.path.join(os.path.dirname(__file__), "..", "..", "maps")


def graph(name):
    return LaneGraph.from_yaml(os.path.join(MAPS, name + ".yaml"))


def test_a_map_without_straights_holds_bots_on_its_curves_and_crossings():
    loops = graph("two_loops_3way")        # curves and two 3-way tiles only
    world = World(loops, WorldParams(internal_bot_side=True), seed=2)
    world.place_bots([1, 2, 3, 4, 5])
    kinds = {world.truth(n).tile_kind for n in world.bots}
    assert kinds <= {"curve_left", "3way_left", "3way_right"} and "curve_left" in kinds
    for n in world.bots:
        truth = world.truth(n)
        assert truth.on_road and truth.in_lane and truth.lane_error < 1e-6


@pytest.mark.parametrize("name", ["two_loops_3way", "l_loop", "cross_4way", "ethz_amod_lab_k31"])
def test_every_spot_of_a_full_map_is_clear_of_the_others(name):
    lanes = graph(name)
    limit = capacity(lanes)
    assert limit >= 3
    spots = start_spots(lanes, limit, random.Random(4))
    poses = [lanes.segments[index].point_at(s) for index, s in spots]
    for k, a in enumerate(poses):
        for b in poses[k + 1:]:
            assert not boxes_overlap(footprint_corners(*a), footprint_corners(*b))
            assert math.dist(a[:2], b[:2]) > 0.2


def test_more_bots_than_the_map_holds_is_one_error_naming_the_map_and_limit():
    loops = graph("two_loops_3way")
    limit = capacity(loops)
    world = World(loops, WorldParams(), seed=0)
    with pytest.raises(MapTooSmall) as error:
        world.place_bots(list(range(1, limit + 2)), source="maps/two_loops_3way.yaml")
    assert "maps/two_loops_3way.yaml" in str(error.value) and "at most %d" % limit in str(error.value)
    assert error.value.limit == limit


def test_the_seed_spreads_the_bots_differently():
    lab = graph("ethz_amod_lab_k31")
    assert start_spots(lab, 4, random.Random(1)) == start_spots(lab, 4, random.Random(1))
    assert start_spots(lab, 4, random.Random(1)) != start_spots(lab, 4, random.Random(2))
