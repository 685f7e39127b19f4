"""City map: the SimpleMap answers (docs/maps.md, report III-C) on the lab map, on every
shipped and public map, off the map, for invalid maps, and through the city_map CLI.

Expected lane geometry is derived here from the map semantics alone ("a bot entering
heading D turns left / right", right-hand traffic, lanes a quarter tile from the road
edge), never from the code under test.
"""
import json
import math
import subprocess
from pathlib import Path

import pytest
import yaml

from city_rescue.common.angles import wrap_angle
from city_rescue.common.city_map import CityMap, MapError
from public_maps import WHERE, public_map_files

REPO = Path(__file__).resolve().parents[2]
MAPS = REPO / "maps"
LAB_MAP = MAPS / "ethz_amod_lab_k31.yaml"
INVALID = REPO / "test" / "data" / "maps_invalid"
CLI = REPO / "scripts" / "city_map"
TS = 0.585

SHIPPED_FILES = sorted(MAPS.glob("*.yaml"))


def heading_deg(city_map, x, y):
    """The map's lane heading at (x, y) in degrees (the expectations here are written in
    degrees), or None."""
    heading = city_map.ideal_heading(x, y)
    return None if heading is None else math.degrees(heading)

SHARED_FILES = public_map_files()
needs_shared = pytest.mark.skipif(len(SHARED_FILES) != 45, reason="the 45 public maps are not in " + WHERE)

NULL_ANSWER = {"tile": None, "kind": None, "on_road": False,
               "ideal_position": None, "ideal_heading": None}
HEADING_OF = {"E": 0.0, "N": 90.0, "W": 180.0, "S": -90.0}
TURN_OF = {"straight": 0.0, "curve_left": 90.0, "curve_right": -90.0}


@pytest.fixture(scope="module")
def lab():
    return CityMap.load(LAB_MAP)


def angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def unit(deg):
    return math.cos(math.radians(deg)), math.sin(math.radians(deg))


def yaml_tiles(path):
    """(i, j, kind, orientation) for every tile, read straight from the YAML."""
    with open(path) as stream:
        data = yaml.safe_load(stream)
    rows = data["tiles"]
    for row_index, row in enumerate(rows):
        for col, text in enumerate(row):
            kind, _, orientation = text.partition("/")
            yield col, len(rows) - 1 - row_index, kind, orientation or "E", data["tile_size"]


def lane_samples(i, j, ts, entry_deg, turn_deg, fractions):
    """Points (x, y, heading) along the lane entering tile (i, j) with heading entry_deg
    and leaving it turned by turn_deg (0 straight, +90 left, -90 right).

    Right-hand traffic: the lane crosses each edge a quarter tile to the right of the
    edge's middle; a turn is a quarter circle about the corner shared by both edges.
    """
    centre = ((i + 0.5) * ts, (j + 0.5) * ts)
    exit_deg = entry_deg + turn_deg

    def edge_crossing(heading, side):
        ahead, right = unit(heading), unit(heading - 90.0)
        return (centre[0] + side * 0.5 * ts * ahead[0] + 0.25 * ts * right[0],
                centre[1] + side * 0.5 * ts * ahead[1] + 0.25 * ts * right[1])

    start, end = edge_crossing(entry_deg, -1), edge_crossing(exit_deg, +1)
    if turn_deg == 0.0:
        return [(start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]),
                 entry_deg) for t in fractions]
    corner = (centre[0] - 0.5 * ts * unit(entry_deg)[0] + 0.5 * ts * unit(exit_deg)[0],
              centre[1] - 0.5 * ts * unit(entry_deg)[1] + 0.5 * ts * unit(exit_deg)[1])
    radius = math.dist(corner, start)
    a0 = math.degrees(math.atan2(start[1] - corner[1], start[0] - corner[0]))
    a1 = math.degrees(math.atan2(end[1] - corner[1], end[0] - corner[0]))
    sweep = (a1 - a0 + 180.0) % 360.0 - 180.0
    assert abs(abs(sweep) - 90.0) < 1e-9 and abs(radius / ts - 0.5) > 0.2
    samples = []
    for t in fractions:
        a = a0 + t * sweep
        samples.append((corner[0] + radius * unit(a)[0], corner[1] + radius * unit(a)[1],
                        entry_deg + t * turn_deg))
    return samples


def both_lanes(kind, orientation):
    """(entry heading, turn) of the two lanes of a straight or curve tile."""
    entry, turn = HEADING_OF[orientation], TURN_OF[kind]
    return [(entry, turn), (entry + turn + 180.0, -turn)]


def assert_lane_point(city_map, x, y, heading, where):
    position = city_map.ideal_position(x, y)
    assert position == pytest.approx((x, y), abs=1e-9), where
    assert angle_diff(heading_deg(city_map, x, y), heading) < 1e-6, where
    assert city_map.is_on_road(x, y), where
    # a point beside the lane (a tenth of a tile to either side) is pulled back onto it
    normal = unit(heading + 90.0)
    for side in (-0.1, 0.1):
        px, py = x + side * city_map.tile_size * normal[0], y + side * city_map.tile_size * normal[1]
        pose = city_map.ideal_pose(px, py)
        assert (pose.x, pose.y) == pytest.approx((x, y), abs=1e-9), where
        assert angle_diff(math.degrees(pose.heading_rad), heading) < 1e-6, where


def check_all_lanes(path):
    city_map = CityMap.load(path)
    checked = 0
    for i, j, kind, orientation, ts in yaml_tiles(path):
        if kind not in TURN_OF:
            continue
        for entry, turn in both_lanes(kind, orientation):
            for x, y, heading in lane_samples(i, j, ts, entry, turn, [0.05 + 0.1 * k for k in range(10)]):
                assert_lane_point(city_map, x, y, heading,
                                  "%s tile (%d, %d) %s/%s at (%.4f, %.4f)"
                                  % (path.name, i, j, kind, orientation, x, y))
                checked += 1
    return checked


# ---------------------------------------------------------------- lab map, docs/maps.md examples

def test_lab_map_is_the_6x6_amod_lab_with_its_tiles_and_tags(lab):
    assert (lab.name, lab.width, lab.height, lab.tile_size) == ("ethz_amod_lab_k31", 6, 6, 0.585)
    assert lab.kind_counts() == {"straight": 14, "curve_left": 4, "curve_right": 3,
                                 "3way_left": 2, "4way": 1, "asphalt": 12}
    assert (lab.tile_kind(0, 5), lab.tile_orientation(0, 5)) == ("curve_left", "W")
    assert (lab.tile_kind(5, 0), lab.tile_orientation(5, 0)) == ("curve_right", "S")
    assert (lab.tile_kind(5, 2), lab.tile_orientation(5, 2)) == ("3way_left", "N")
    assert len(lab.floor_tags) == 19
    tag308 = next(t for t in lab.floor_tags if t["tag_id"] == 308)
    assert tag308 == pytest.approx({"tag_id": 308, "x": 3.425, "y": 0.101,
                                    "theta_deg": -135.0, "size": 0.08})


@pytest.mark.parametrize("y", [1.8, 2.2, 2.9])
def test_lab_column_0_lanes_are_x_0_1462_southbound_and_0_4387_northbound(lab, y):
    for x in (0.02, 0.1462, 0.25):
        assert lab.ideal_position(x, y) == pytest.approx((0.1462, y), abs=1e-4)
        assert heading_deg(lab, x, y) == -90.0
    for x in (0.30, 0.4387, 0.58):
        assert lab.ideal_position(x, y) == pytest.approx((0.4387, y), abs=1e-4)
        assert heading_deg(lab, x, y) == 90.0


@pytest.mark.parametrize("x", [0.6, 1.0, 1.8, 2.3])
def test_lab_top_row_lanes_are_y_3_0713_eastbound_and_3_3637_westbound(lab, x):
    for y in (2.93, 3.0713, 3.2):
        assert lab.ideal_position(x, y) == pytest.approx((x, 3.0713), abs=1e-4)
        assert heading_deg(lab, x, y) == 0.0
    for y in (3.22, 3.3637, 3.5):
        assert lab.ideal_position(x, y) == pytest.approx((x, 3.3637), abs=1e-4)
        assert heading_deg(lab, x, y) == 180.0


@pytest.mark.parametrize("angle", [95.0, 120.0, 135.0, 160.0, 175.0])
def test_lab_curve_0_5_projects_radially_about_its_arc_centre(lab, angle):
    cx, cy = 0.585, 2.925     # SE corner of tile (0, 5), docs/maps.md
    for radius, lane_radius, heading in ((0.2 * TS, 0.25 * TS, angle - 90.0),
                                         (0.6 * TS, 0.75 * TS, angle + 90.0)):
        x, y = cx + radius * unit(angle)[0], cy + radius * unit(angle)[1]
        assert lab.tile_at(x, y) == (0, 5)
        assert lab.ideal_position(x, y) == pytest.approx(
            (cx + lane_radius * unit(angle)[0], cy + lane_radius * unit(angle)[1]), abs=1e-9)
        assert angle_diff(heading_deg(lab, x, y), heading) < 1e-9
    # outer lane: entered heading west, left turn to south; inner: north then east
    assert angle_diff(heading_deg(lab, cx - 0.3, cy + 0.3), -135.0) < 1e-9
    assert angle_diff(heading_deg(lab, cx - 0.1, cy + 0.1), 45.0) < 1e-9


def test_lab_curve_is_off_road_farther_than_one_tile_from_its_corner(lab):
    cx, cy = 0.585, 2.925
    inside = (cx - 0.99 * TS * unit(45)[0], cy + 0.99 * TS * unit(45)[1])
    outside = (cx - 1.01 * TS * unit(45)[0], cy + 1.01 * TS * unit(45)[1])
    assert lab.is_on_road(*inside) and lab.is_curve(*inside)
    assert not lab.is_on_road(*outside) and lab.is_curve(*outside)
    assert lab.query(*outside)["on_road"] is False


def test_lab_4way_is_tile_2_2_and_pulls_toward_the_nearest_corner(lab):
    for x, y in ((1.1701, 1.1701), (1.46, 1.46), (1.7549, 1.7549)):
        assert lab.tile_at(x, y) == (2, 2)
        assert lab.kind_at(x, y) == "4way"
        assert lab.is_intersection(x, y) and lab.is_on_road(x, y)
        assert not lab.is_straight(x, y) and not lab.is_curve(x, y)
    assert lab.tile_at(1.1699, 1.5) == (1, 2)
    assert lab.tile_at(1.5, 1.7551) == (2, 3)
    # near the SW corner (1.170, 1.170): inner arc, radius a quarter tile, clockwise
    pose = lab.ideal_pose(1.17 + 0.1 * math.cos(math.radians(30)), 1.17 + 0.1 * math.sin(math.radians(30)))
    assert (pose.x, pose.y) == pytest.approx((1.17 + 0.25 * TS * math.cos(math.radians(30)),
                                      1.17 + 0.25 * TS * math.sin(math.radians(30))))
    assert angle_diff(math.degrees(pose.heading_rad), -60.0) < 1e-9


def test_query_matches_the_single_answers(lab):
    for x, y, heading in ((0.1, 2.0, None), (0.3, 3.2, 45.0), (1.46, 1.4, None),
                          (1.1, 0.9, 180.0), (0.3, 0.3, None)):
        answer = lab.query(x, y, heading)
        assert set(answer) == set(NULL_ANSWER)
        tile = lab.tile_at(x, y)
        assert answer["tile"] == list(tile)
        assert answer["kind"] == lab.tile_kind(*tile)
        assert answer["on_road"] == lab.is_on_road(x, y)
        position = lab.ideal_position(x, y, None if heading is None else math.radians(heading))
        assert answer["ideal_position"] == (list(position) if position else None)
        if position and answer["kind"] != "4way":
            assert answer["ideal_heading"] == heading_deg(lab, *position)
    json.dumps(lab.query(0.1, 2.0))


# ---------------------------------------------------------------- lanes of every map

@pytest.mark.parametrize("path", SHIPPED_FILES, ids=lambda p: p.name)
def test_shipped_map_lane_points_are_their_own_ideal_pose(path):
    assert check_all_lanes(path) > 0


@needs_shared
def test_public_maps_lane_points_are_their_own_ideal_pose():
    checked = sum(check_all_lanes(path) for path in SHARED_FILES)
    lane_tiles = sum(1 for path in SHARED_FILES for tile in yaml_tiles(path) if tile[2] in TURN_OF)
    assert lane_tiles > 800 and checked == 2 * 10 * lane_tiles


def intersection_right_turns(kind, orientation):
    """Entry headings of the right turns of an intersection (both arms must exist)."""
    ahead = HEADING_OF[orientation]
    arms = {"4way": [0.0, 90.0, 180.0, -90.0],
            "3way_left": [ahead, ahead + 180.0, ahead + 90.0],
            "3way_right": [ahead, ahead + 180.0, ahead - 90.0]}[kind]
    arms = {round(a % 360.0) for a in arms}
    return [h for h in (0.0, 90.0, 180.0, 270.0)
            if round((h + 180.0) % 360.0) in arms and round((h - 90.0) % 360.0) in arms]


@pytest.mark.parametrize("path", SHIPPED_FILES + SHARED_FILES, ids=lambda p: p.name)
def test_intersection_right_turn_lanes_are_their_own_ideal_pose(path):
    city_map = CityMap.load(path)
    for i, j, kind, orientation, ts in yaml_tiles(path):
        if kind not in ("3way_left", "3way_right", "4way"):
            continue
        turns = intersection_right_turns(kind, orientation)
        assert len(turns) == (4 if kind == "4way" else 2)
        for entry in turns:
            for x, y, heading in lane_samples(i, j, ts, entry, -90.0, [0.1 * k for k in range(1, 10)]):
                pose = city_map.ideal_pose(x, y)
                assert (pose.x, pose.y) == pytest.approx((x, y), abs=1e-9), (path.name, i, j)
                assert angle_diff(math.degrees(pose.heading_rad), heading) < 1e-6, (path.name, i, j)


def test_lane_centre_lines_run_in_the_driving_direction():
    for path in SHIPPED_FILES:
        city_map = CityMap.load(path)
        lines = city_map.lane_centre_lines()
        assert lines
        for line in lines:
            for (x0, y0), (x1, y1) in zip(line, line[1:]):
                xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
                pose = city_map.ideal_pose(xm, ym)
                assert pose is not None
                travel = math.degrees(math.atan2(y1 - y0, x1 - x0))
                assert angle_diff(math.degrees(pose.heading_rad), travel) < 10.0, (path.name, line[0])


# ---------------------------------------------------------------- backwards search (non-road)

def test_asphalt_search_finds_the_straight_behind_the_bot(lab):
    # tile (1, 1) is asphalt; the straight/S tile (2, 1) starts 0.07 m east of x = 1.1
    x, y = 1.1, 0.9
    assert lab.kind_at(x, y) == "asphalt" and not lab.is_on_road(x, y)
    answer = lab.query(x, y, heading_deg=180.0)      # facing west, reversing east
    ix, iy = answer["ideal_position"]
    assert ix == pytest.approx(1.31625)
    assert abs(iy - y) <= TS / 4
    assert answer["ideal_heading"] == -90.0
    assert lab.kind_at(ix, iy) == "straight"


def test_asphalt_search_gives_none_without_heading_or_road_behind(lab):
    assert lab.ideal_position(1.1, 0.9) is None
    assert heading_deg(lab, 1.1, 0.9) is None
    assert lab.ideal_position(1.1, 0.9, heading_rad=math.radians(0.0)) is None    # reversing west: asphalt
    assert lab.ideal_position(0.3, 0.3, heading_rad=math.radians(45.0)) is None   # corner of asphalt
    assert lab.query(1.1, 0.9, 0.0) == {"tile": [1, 1], "kind": "asphalt", "on_road": False,
                                        "ideal_position": None, "ideal_heading": None}


def test_grass_floor_and_calibration_tiles_search_like_asphalt():
    cross = CityMap.load(MAPS / "cross_4way.yaml")     # tile size 0.595
    ts = cross.tile_size
    grass = cross.query(0.55, 0.3, heading_deg=180.0)
    assert grass["kind"] == "grass" and grass["on_road"] is False
    assert grass["ideal_position"][0] == pytest.approx(1.25 * ts)
    assert grass["ideal_heading"] == -90.0
    calibration = cross.query(1.22, 0.3, heading_deg=0.0)
    assert calibration["kind"] == "calibration_tile"
    assert calibration["ideal_position"][0] == pytest.approx(1.75 * ts)
    assert calibration["ideal_heading"] == 90.0
    floor = CityMap.from_dict({"tiles": [["floor", "straight/N"]], "tile_size": 0.5})
    answer = floor.query(0.45, 0.2, heading_deg=180.0)
    assert answer["kind"] == "floor"
    assert answer["ideal_position"] == pytest.approx([0.625, answer["ideal_position"][1]])
    assert answer["ideal_heading"] == -90.0


# ---------------------------------------------------------------- off the map

OFF_MAP = [(-0.01, 1.0), (1.0, -0.01), (-5.0, -5.0), (-0.0001, -0.0001), (3.51, 1.0),
           (1.0, 3.51), (1e12, 1.0), (float("nan"), 1.0), (1.0, float("inf")),
           (float("-inf"), float("nan"))]


@pytest.mark.parametrize("x,y", OFF_MAP)
def test_off_map_positions_answer_none_never_raise(lab, x, y):
    assert lab.tile_at(x, y) is None
    assert lab.kind_at(x, y) is None
    assert lab.is_on_road(x, y) is False
    assert not (lab.is_intersection(x, y) or lab.is_straight(x, y) or lab.is_curve(x, y))
    assert lab.ideal_position(x, y) is None
    assert lab.ideal_position(x, y, heading_rad=math.radians(90.0)) is None
    assert heading_deg(lab, x, y) is None
    assert lab.query(x, y, 90.0) == NULL_ANSWER


def test_off_grid_tile_indices_answer_none(lab):
    for i, j in ((-1, 0), (0, -1), (6, 0), (0, 6)):
        assert lab.tile_kind(i, j) is None and lab.tile_orientation(i, j) is None


def test_search_near_the_map_edge_ignores_points_off_the_map(lab):
    assert lab.ideal_position(0.01, 0.01, heading_rad=math.radians(45.0)) is None


# ---------------------------------------------------------------- loading all kinds of maps

@needs_shared
def test_all_45_public_maps_load():
    for path in SHARED_FILES:
        city_map = CityMap.load(path)
        assert sum(city_map.kind_counts().values()) == city_map.width * city_map.height


def test_bare_straight_is_east_and_4way_letter_is_kept():
    city_map = CityMap.from_dict({"tiles": [["straight", "4way/N", "asphalt/E"]], "tile_size": 1,
                                  "version": 2, "~odd": "x", "objects": None})
    assert (city_map.tile_kind(0, 0), city_map.tile_orientation(0, 0)) == ("straight", "E")
    assert heading_deg(city_map, 0.5, 0.2) == 0.0
    assert city_map.tile_kind(1, 0) == "4way" and city_map.tile_kind(2, 0) == "asphalt"
    assert city_map.floor_tags == [] and city_map.name == "<dict>"


INVALID_CASES = [
    ("missing_tiles.yaml", "missing 'tiles'"),
    ("missing_tile_size.yaml", "missing 'tile_size'"),
    ("ragged_rows.yaml", "ragged 'tiles': row 1 has 1 tiles but row 0 has 2"),
    ("unknown_kind.yaml", "row 0, column 1: unknown kind 'roundabout'"),
    ("unknown_orientation.yaml", "row 0, column 1: unknown orientation 'Q'"),
    ("tile_size_not_numeric.yaml", "'tile_size' must be a number of metres, got 'large'"),
    ("not_a_mapping.yaml", "must be a YAML mapping"),
    ("broken_yaml.yaml", "not valid YAML"),
    ("empty_tiles.yaml", "'tiles' must be a non-empty list"),
    ("malformed_floor_tag.yaml", "floor tag object 'tag5' is malformed"),
]


@pytest.mark.parametrize("name,problem", INVALID_CASES)
def test_invalid_map_raises_one_error_naming_file_and_problem(name, problem):
    path = INVALID / name
    with pytest.raises(MapError) as error:
        CityMap.load(path)
    assert str(error.value).startswith(str(path) + ": ")
    assert problem in str(error.value)
    assert error.value.source == str(path) and problem in error.value.problem
    assert isinstance(error.value, ValueError)


def test_unreadable_file_is_a_map_error():
    with pytest.raises(MapError, match="no_such_map.yaml: cannot read the file"):
        CityMap.load(INVALID / "no_such_map.yaml")


@pytest.mark.parametrize("data,problem", [
    ({"tiles": [["straight/E"]], "tile_size": True}, "'tile_size' must be a number"),
    ({"tiles": [["straight/E"]], "tile_size": -0.5}, "must be positive"),
    ({"tiles": [["straight/E"]], "tile_size": float("nan")}, "must be positive and finite"),
    ({"tiles": [["straight/E", 7]], "tile_size": 1}, "row 0, column 1 must be a string"),
    ({"tiles": ["straight/E"], "tile_size": 1}, "row 0 must be a non-empty list"),
    ({"tiles": [["straight/E/N"]], "tile_size": 1}, "unknown orientation 'E/N'"),
    ({"tiles": [["straight/E"]], "tile_size": 1, "objects": 3}, "'objects' must be a mapping"),
    (None, "empty map"),
])
def test_invalid_dicts_raise_map_error(data, problem):
    with pytest.raises(MapError) as error:
        CityMap.from_dict(data, source="inline.yaml")
    assert str(error.value).startswith("inline.yaml: ") and problem in str(error.value)


# ---------------------------------------------------------------- CLI

def run_cli(*args, stdin=None):
    return subprocess.run([str(CLI), *map(str, args)], input=stdin, capture_output=True,
                          text=True, timeout=60)


@needs_shared
def test_cli_check_accepts_all_45_public_maps():
    result = run_cli("check", *SHARED_FILES)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 45 and all(line.startswith("OK ") for line in lines)
    lab_line = next(line for line in lines if "ethz_amod_lab_k31" in line)
    assert "6 x 6 tiles" in lab_line and "24 road" in lab_line and "19 floor tags" in lab_line


def test_cli_check_reports_every_invalid_map_and_still_checks_the_others():
    result = run_cli("check", INVALID / "ragged_rows.yaml", LAB_MAP, INVALID / "unknown_kind.yaml")
    assert result.returncode == 1
    assert result.stdout.count("OK ") == 1 and "ethz_amod_lab_k31.yaml" in result.stdout
    assert "ragged_rows.yaml: ragged 'tiles'" in result.stderr
    assert "unknown_kind.yaml: tile at row 0, column 1: unknown kind" in result.stderr


def test_cli_query_prints_the_query_object(lab):
    result = run_cli("query", LAB_MAP, 1.0, 3.0)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == lab.query(1.0, 3.0)
    result = run_cli("query", LAB_MAP, 1.1, 0.9, "--heading", 180)
    assert json.loads(result.stdout) == lab.query(1.1, 0.9, 180.0)
    result = run_cli("query", LAB_MAP, -0.5, 1)
    assert result.returncode == 0 and json.loads(result.stdout) == NULL_ANSWER


def test_cli_query_of_an_invalid_map_exits_1_naming_it():
    result = run_cli("query", INVALID / "missing_tiles.yaml", 1, 1)
    assert result.returncode == 1 and "missing_tiles.yaml: missing 'tiles'" in result.stderr


def test_cli_batch_answers_every_line_in_order(lab):
    queries = [(x * 0.13, y * 0.17, h) for x in range(28) for y in range(21)
               for h in (None, 30.0 * x - 180.0)]
    text = "".join("%r %r\n" % (x, y) if h is None else "%r %r %r\n" % (x, y, h)
                   for x, y, h in queries)
    result = run_cli("query", LAB_MAP, "--batch", stdin=text)
    assert result.returncode == 0, result.stderr
    answers = [json.loads(line) for line in result.stdout.splitlines()]
    assert answers == [lab.query(x, y, h) for x, y, h in queries]


def test_cli_batch_malformed_lines_give_a_null_object_and_an_error(lab):
    text = "1.0 3.0\nnot numbers\n\n1 2 3 4\n1.1 0.9 180\nnan 1\n"
    result = run_cli("query", LAB_MAP, "--batch", stdin=text)
    assert result.returncode == 1
    answers = [json.loads(line) for line in result.stdout.splitlines()]
    assert answers == [lab.query(1.0, 3.0), NULL_ANSWER, NULL_ANSWER, NULL_ANSWER,
                       lab.query(1.1, 0.9, 180.0), NULL_ANSWER]
    for number in (2, 3, 4, 6):
        assert "line %d:" % number in result.stderr


def test_cli_render_writes_a_png(tmp_path):
    out = tmp_path / "lab.png"
    result = run_cli("render", LAB_MAP, "-o", out)
    assert result.returncode == 0, result.stderr
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 10000


def test_nearest_lane_pose_finds_the_road_from_anywhere_off_it(lab):
    size = lab.width * lab.tile_size
    for x, y, heading in [(0.1, 0.1, 0.0), (size - 0.1, size / 2, 90.0), (1.0, 1.3, -90.0)]:
        lane = lab.nearest_lane_pose(x, y, math.radians(heading))
        px, py = lane.x, lane.y
        assert lab.is_on_road(px, py) and not lab.is_intersection(px, py)
        ideal = lab.ideal_pose(px, py)
        assert (ideal.x, ideal.y) == pytest.approx((px, py), abs=0.02)
        assert abs(wrap_angle(ideal.heading_rad - lane.heading_rad)) < math.radians(15.0)


def test_nearest_lane_pose_prefers_the_lane_of_the_bots_direction_and_skips_blocked_points(lab):
    nearest = lab.nearest_lane_pose(0.3, 0.3)
    x, y = nearest.x, nearest.y
    east = lab.nearest_lane_pose(0.3, 0.3, 0.0)
    west = lab.nearest_lane_pose(0.3, 0.3, math.pi)
    assert abs(wrap_angle(east.heading_rad)) < abs(wrap_angle(west.heading_rad)) or east == west
    blocked = lab.nearest_lane_pose(0.3, 0.3, blocked=lambda px, py: math.hypot(px - x, py - y) < 0.3)
    assert math.hypot(blocked.x - x, blocked.y - y) >= 0.3
    assert lab.nearest_lane_pose(float("nan"), 0.3) is None
