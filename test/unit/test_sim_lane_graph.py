"""The simulator's own lane graph: it judges the rescue, so it must match docs/maps.md exactly."""
import math
import os

import pytest

from city_rescue.sim.lane_graph import LaneGraph, parse_tiles, tile_arms

LAB_MAP = os.path.join(os.path.dirname(__file__), "..", "..", "maps", "ethz_amod_lab_k31.yaml")
TS = 0.585


@pytest.fixture(scope="module")
def lab():
    return LaneGraph.from_yaml(LAB_MAP)


def lanes_on(graph, tile):
    return {(s.heading_in, s.heading_out): s for s in graph.by_tile[tile]}


def test_lab_map_has_24_road_tiles_and_every_lane_continues(lab):
    assert len(lab.by_tile) == 24
    for seg in lab.segments:
        assert seg.successors, "lane %s %s->%s is a dead end" % (seg.tile, seg.heading_in, seg.heading_out)
        for k in seg.successors:
            nxt = lab.segments[k]
            assert math.dist(seg.end, nxt.start) < 1e-9
            assert nxt.heading_in == seg.heading_out


def test_lane_centres_sit_at_the_lane_offset_from_the_road_edge(lab):
    # Row 5 (south) horizontal road, tile (3, 0): east-bound in the south half, west-bound north.
    lanes = lanes_on(lab, (3, 0))
    assert lanes[(0, 0)].start[1] == pytest.approx(0.165)
    assert lanes[(180, 180)].start[1] == pytest.approx(TS - 0.165)
    # Column 0 vertical road, tile (0, 4): south-bound in the west half.
    lanes = lanes_on(lab, (0, 4))
    assert lanes[(270, 270)].start[0] == pytest.approx(0.165)
    assert lanes[(90, 90)].start[0] == pytest.approx(TS - 0.165)


def test_lane_offset_is_a_parameter():
    graph = LaneGraph.from_yaml(LAB_MAP, lane_offset=TS / 4.0)
    # docs/maps.md worked example with the 1/4-tile model: the northern horizontal road (tiles j = 5,
    # e.g. (1, 5) straight/W) has lane centres y = 3.0713 (heading 0) and 3.3637 (heading 180).
    lanes = lanes_on(graph, (1, 5))
    assert lanes[(0, 0)].start[1] == pytest.approx(3.0713, abs=1e-4)
    assert lanes[(180, 180)].start[1] == pytest.approx(3.3637, abs=1e-4)


def test_curve_arcs_turn_about_the_documented_corner(lab):
    # Tile (0, 5) curve_left/W: arc centre at its SE corner (0.585, 2.925).
    for seg in lab.by_tile[(0, 5)]:
        assert seg.centre == pytest.approx((0.585, 2.925))
        expected = TS - 0.165 if seg.turn == "left" else 0.165
        assert seg.radius == pytest.approx(expected)
        for k in range(5):
            x, y, _ = seg.point_at(seg.length * k / 4.0)
            assert math.hypot(x - 0.585, y - 2.925) == pytest.approx(expected)


def test_intersections_offer_only_the_allowed_turns(lab):
    four_way = lanes_on(lab, (2, 2))
    assert len(four_way) == 12   # 4 entries x (straight, left, right)
    turns = {(s.heading_in, s.turn) for s in four_way.values()}
    assert turns == {(h, t) for h in (0, 90, 180, 270) for t in ("straight", "left", "right")}
    # Tile (2, 5) 3way_left/W: through road W-E, branch south (on the left of a west-bound bot).
    three_way = lanes_on(lab, (2, 5))
    assert set(three_way) == {(180, 180), (0, 0), (180, 270), (90, 180), (90, 0), (0, 270)}
    assert three_way[(180, 270)].turn == "left"
    assert three_way[(0, 270)].turn == "right"


def test_3way_right_is_3way_left_rotated_half_a_turn():
    assert tile_arms("3way_right", 0) == tile_arms("3way_left", 180)
    assert tile_arms("3way_right", 90) == tile_arms("3way_left", 270)


def test_projection_follows_the_lane_pose_convention(lab):
    lane = lanes_on(lab, (3, 0))[(0, 0)]   # east-bound, y = 0.165
    proj = lane.project(3 * TS + 0.2, 0.165 + 0.03)
    assert proj.d == pytest.approx(0.03)        # left of the lane centre is positive
    assert proj.s == pytest.approx(0.2)
    right_turn = next(s for s in lab.by_tile[(0, 5)] if s.turn == "right")
    x, y, heading = right_turn.point_at(right_turn.length / 2.0)
    proj = right_turn.project(x, y)
    assert proj.d == pytest.approx(0.0, abs=1e-9)
    assert proj.heading == pytest.approx(heading)
    assert proj.curvature == pytest.approx(-1.0 / 0.165)


def test_on_road_excludes_asphalt_and_the_outer_corner_of_curves(lab):
    assert lab.on_road(2.5 * TS, 1.5 * TS)            # tile (2, 1) straight/S
    assert not lab.on_road(1.5 * TS, 1.5 * TS)        # tile (1, 1) asphalt
    assert not lab.on_road(0.05, 5 * TS + 0.55)       # curve (0, 5): NW corner, beyond the outer edge
    assert lab.on_road(0.5 * TS, 5.5 * TS)
    assert not lab.on_road(-0.1, 1.0)


def test_bad_maps_are_refused_with_the_file_named(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("tiles: [[straight/E, asphalt], [straight/Q, asphalt]]\ntile_size: 0.585\n")
    with pytest.raises(ValueError, match="broken.yaml"):
        LaneGraph.from_yaml(str(path))
    with pytest.raises(ValueError, match="row 1 has 1 tiles"):
        parse_tiles([["straight/E", "asphalt"], ["asphalt"]])


def test_every_published_map_builds():
    maps = os.path.join(os.path.dirname(LAB_MAP))
    for name in sorted(os.listdir(maps)):
        if name.endswith(".yaml"):
            graph = LaneGraph.from_yaml(os.path.join(maps, name))
            assert graph.segments, name
