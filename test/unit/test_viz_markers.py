"""What the rviz view shows: tile colours, lane directions, tower footprints, bot
colours and labels, rescue desired poses and paths (viz_markers, no ROS)."""
import math
import pathlib

import numpy as np
import pytest

from city_rescue.monitoring import viz_markers as viz
from city_rescue.common.city_map import CityMap
from city_rescue.common.duckiebot_body import BOX_CENTRE_BEHIND_AXIS
from city_rescue.common.watchtowers import Watchtower, load_watchtowers

REPO = pathlib.Path(__file__).resolve().parents[2]
LAB_MAP = REPO / "maps" / "ethz_amod_lab_k31.yaml"
LAB_TOWERS = REPO / "config" / "watchtowers" / "ethz_amod_lab_k31.yaml"


@pytest.fixture(scope="module")
def lab():
    return CityMap.load(LAB_MAP)


def by_ns(markers, ns):
    return [m for m in markers if m.ns == ns]


def test_every_tile_is_drawn_in_the_colour_of_its_kind(lab):
    (tiles,) = by_ns(viz.map_markers(lab), "tiles")
    assert len(tiles.points) == 36 and len(tiles.colors) == 36
    ts = lab.tile_size
    for (x, y, _), colour in zip(tiles.points, tiles.colors):
        i, j = int(x // ts), int(y // ts)
        assert colour == viz.TILE_COLORS[lab.tile_kind(i, j)]
    # the 4-way of the lab (docs/maps.md) is tile (2, 2)
    four_way = [c for p, c in zip(tiles.points, tiles.colors)
                if (int(p[0] // ts), int(p[1] // ts)) == (2, 2)]
    assert four_way == [viz.TILE_COLORS["4way"]]


def test_road_and_non_road_kinds_have_distinct_colours():
    road = {viz.TILE_COLORS[k] for k in ("straight", "curve_left", "3way_left", "4way")}
    assert len(road) == 4
    assert viz.TILE_COLORS["asphalt"] not in road


def test_lane_arrowheads_point_in_the_driving_direction(lab):
    (arrows,) = by_ns(viz.map_markers(lab), "lane_directions")
    triangles = np.array(arrows.points).reshape(-1, 3, 3)[:, :, :2]
    assert len(triangles) == len(lab.lane_centre_lines())
    for tip, base_left, base_right in triangles:
        base = (base_left + base_right) / 2
        middle = (tip + base) / 2
        pointing = math.degrees(math.atan2(*(tip - base)[::-1]))
        lane_heading = math.degrees(lab.ideal_heading(*middle))
        assert abs((pointing - lane_heading + 180.0) % 360.0 - 180.0) < 15.0


def test_the_legend_names_every_bot_state_in_its_colour(lab):
    legend = by_ns(viz.map_markers(lab), "legend")
    assert [m.text for m in legend if m.kind == viz.TEXT] == list(viz.BOT_STATES)
    assert [m.color for m in legend if m.kind == viz.LINE_STRIP] == \
        [viz.BOT_COLORS[state] for state in viz.BOT_STATES]


def test_lane_lines_cover_every_lane_centre_line(lab):
    (lanes,) = by_ns(viz.map_markers(lab), "lanes")
    expected = sum(len(line) - 1 for line in lab.lane_centre_lines())
    assert len(lanes.points) == 2 * expected


def test_a_tower_looking_straight_down_sees_a_rectangle_centred_below_it():
    tower = Watchtower("watchtower05", (1.0, 2.0, 0.6), yaw_deg=90.0, pitch_deg=90.0)
    outline = np.array(viz.view_footprint(tower, samples_per_side=4))
    assert np.allclose(outline.mean(axis=0), (1.0, 2.0), atol=0.05)
    camera = tower.camera
    # the image centre column maps to the tower's x; the image is 640 px wide and
    # barrel distortion makes the true view wider than the pinhole one
    pinhole_half_width = 0.6 * (camera.width / 2) / camera.matrix[0, 0]
    assert np.ptp(outline[:, 0]) / 2 > pinhole_half_width or np.ptp(outline[:, 1]) / 2 > \
        pinhole_half_width


def test_a_pitched_tower_footprint_lies_ahead_and_projects_onto_the_image_border():
    tower = Watchtower("watchtower101", (0.0, 0.0, 0.62), yaw_deg=0.0, pitch_deg=70.0)
    outline = viz.view_footprint(tower, samples_per_side=4, max_range=10.0)
    centre = np.mean(outline, axis=0)
    # ahead (+x) of the post, beyond the floor point of the optical axis (0.62 / tan 70)
    assert centre[0] > 0.62 / math.tan(math.radians(70.0))
    assert abs(centre[1]) < 0.05
    pixels, visible = tower.project([(x, y, 0.0) for x, y in outline])
    on_border = (np.isclose(pixels[:, 0], 0, atol=0.5) | np.isclose(pixels[:, 0], 640, atol=0.5)
                 | np.isclose(pixels[:, 1], 0, atol=0.5) | np.isclose(pixels[:, 1], 480, atol=0.5))
    assert on_border.all()


def test_lab_tower_footprints_are_clipped_to_the_map(lab):
    towers = load_watchtowers(LAB_TOWERS)
    area = viz.map_area(lab)
    views = viz.watchtower_view_markers(towers, area)
    assert views
    for marker in views:
        for x, y, _ in marker.points:
            assert area[0] - 1e-9 <= x <= area[2] + 1e-9 and area[1] - 1e-9 <= y <= area[3] + 1e-9
    names = by_ns(viz.watchtower_markers(towers), "watchtower_names")
    assert {m.text for m in names} == set(towers.names)


def test_clip_polygon_keeps_the_part_inside():
    square = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
    clipped = viz.clip_polygon(square, (0.0, 0.0, 2.0, 2.0))
    assert sorted(clipped) == sorted([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
    assert viz.clip_polygon(square, (5.0, 5.0, 6.0, 6.0)) == []


def make_bot(number, **fields):
    values = dict(pose_valid=True, x=1.0, y=1.0, heading_deg=90.0, fsm_state="LANE_FOLLOWING")
    values.update(fields)
    return viz.BotState(bot_number=number, **values)


@pytest.mark.parametrize("fields,state", [
    ({}, viz.NORMAL),
    ({"distress_class": 1, "distress_name": "OUT_OF_LANE"}, viz.DISTRESSED),
    ({"distress_class": 1, "in_rescue": True}, viz.IN_RESCUE),
    ({"monitored": False, "distress_class": 1, "in_rescue": True}, viz.UNMONITORED),
])
def test_bot_colour_follows_its_state(fields, state):
    bot = make_bot(5, **fields)
    assert viz.bot_state(bot) == state
    (body,) = by_ns(viz.bot_markers([bot]), "bot_bodies")
    assert body.color == viz.BOT_COLORS[state]


def test_bot_label_names_number_fsm_state_and_distress_class():
    assert viz.bot_label(make_bot(5)) == "05 LANE_FOLLOWING"
    label = viz.bot_label(make_bot(26, fsm_state="LANE_RECOVERY", distress_class=2,
                                   distress_name="WRONG_HEADING", in_rescue=True))
    assert label == "26 LANE_RECOVERY\nWRONG_HEADING"
    assert "not monitored" in viz.bot_label(make_bot(7, monitored=False))


def test_bot_arrow_points_along_the_heading_and_the_body_sits_behind_the_axis():
    markers = viz.bot_markers([make_bot(5, x=2.0, y=1.0, heading_deg=90.0)])
    assert markers[0].kind == viz.DELETE_ALL     # bots that left the status disappear
    (arrow,) = by_ns(markers, "bot_headings")
    assert arrow.position[:2] == (2.0, 1.0) and arrow.yaw == pytest.approx(math.pi / 2)
    (body,) = by_ns(markers, "bot_bodies")
    assert body.position[0] == pytest.approx(2.0)
    assert body.position[1] == pytest.approx(1.0 - BOX_CENTRE_BEHIND_AXIS)


def test_a_bot_without_a_pose_is_not_drawn():
    assert viz.bot_markers([make_bot(5, pose_valid=False)]) == [viz.delete_all()]


def test_trail_records_the_path_of_the_current_rescue_only():
    trails = viz.RescueTrails(min_step=0.01, keep_after=30.0)
    trails.update([make_bot(5, x=1.0)], now=0.0)
    assert trails.trails == {}
    for k, x in enumerate([1.0, 1.005, 1.02, 1.04]):
        trails.update([make_bot(5, x=x, in_rescue=True, rescue_since=10.0)], now=k)
    assert [p[0] for p in trails.trails[5].points] == [1.0, 1.02, 1.04]   # 5 mm step skipped
    trails.update([make_bot(5, x=1.05)], now=10.0)
    assert trails.trails[5].ended_at == 10.0                     # kept after the end
    trails.update([make_bot(5, x=2.0, in_rescue=True, rescue_since=50.0)], now=11.0)
    assert trails.trails[5].points == [(2.0, 1.0)]               # a new rescue starts afresh
    trails.update([make_bot(5)], now=12.0)
    trails.update([make_bot(5)], now=43.0)
    assert 5 not in trails.trails                                 # forgotten keep_after later


def test_rescue_markers_show_desired_pose_of_bots_in_rescue_and_their_paths(lab):
    rescued = make_bot(5, x=2.75, y=1.62, heading_deg=150.0, in_rescue=True, rescue_since=1.0)
    healthy = make_bot(1)
    trails = viz.RescueTrails()
    trails.update([rescued], now=0.0)
    trails.update([make_bot(5, x=2.70, y=1.62, heading_deg=150.0, in_rescue=True,
                            rescue_since=1.0)], now=1.0)
    desired = {5: viz.map_desired_pose(lab, rescued), 1: (0.0, 0.0, 0.0)}
    markers = viz.rescue_markers([rescued, healthy], trails, desired)
    (arrow,) = by_ns(markers, "desired_poses")
    assert arrow.id == 5
    assert arrow.yaw == pytest.approx(math.radians(desired[5][2]))
    (path,) = by_ns(markers, "rescue_paths")
    assert [p[:2] for p in path.points] == [(2.75, 1.62), (2.70, 1.62)]


def test_map_desired_pose_is_the_lane_point_the_agent_steers_to(lab):
    # a bot just south of the bottom road's east-bound lane centre, facing east
    ts = lab.tile_size
    bot = make_bot(5, x=3.5 * ts, y=ts / 4 - 0.05, heading_deg=0.0)
    x, y, heading = viz.map_desired_pose(lab, bot)
    assert (x, y, heading) == pytest.approx((3.5 * ts, ts / 4, 0.0))


def test_sim_truth_markers_show_the_body_behind_the_axis_and_the_fault():
    from types import SimpleNamespace
    truth = SimpleNamespace(bot_number=3, veh="autobot03", x=1.0, y=1.0, theta=0.0,
                            fault="stall", in_collision=False)
    body, arrow, label = viz.sim_bot_markers(truth)
    assert body.position[0] == pytest.approx(1.0 - BOX_CENTRE_BEHIND_AXIS)
    assert body.color == viz.SIM_STATE_COLORS["fault"]
    assert arrow.points[1][0] > arrow.points[0][0]
    assert label.text == "autobot03 stall"


def test_a_bot_out_of_sight_is_greyed_at_its_last_pose_with_the_time_unseen():
    bot = make_bot(7, distress_class=7, distress_name="OUT_OF_SIGHT, left the map")
    bot.last_seen = 40.0
    assert viz.bot_state(bot) == viz.OUT_OF_SIGHT
    (label,) = by_ns(viz.bot_markers([bot], now=52.0), "bot_labels")
    assert label.text.endswith("OUT_OF_SIGHT, left the map\nunseen for 12 s")
    (body,) = by_ns(viz.bot_markers([bot], now=52.0), "bot_bodies")
    assert body.color == viz.BOT_COLORS[viz.OUT_OF_SIGHT] and body.position[:2] != (0.0, 0.0)
