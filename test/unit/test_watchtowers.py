"""Watchtower config: the lab file is usable (every road seen), the geometry matches the
brief's definition, and a bad file is refused with a message naming it."""
import glob
import math
import os

import cv2
import numpy as np
import pytest
import yaml

from city_rescue.common.city_map import ROAD_KINDS, CityMap
from city_rescue.common.watchtowers import (
    DEFAULT_CAMERA, Watchtower, WatchtowerConfigError, camera_rotation, camera_transform,
    extrinsics_from_transform, load_watchtowers, parse_watchtowers, save_watchtowers)

REPO = os.path.join(os.path.dirname(__file__), "..", "..")
TOWER_FILES = sorted(glob.glob(os.path.join(REPO, "config", "watchtowers", "*.yaml")))
LAB_TOWERS = os.path.join(REPO, "config", "watchtowers", "ethz_amod_lab_k31.yaml")
TAG_HEIGHT = 0.13
TAG_MARGIN_PX = 40  # a whole 0.065 m tag fits in the image


@pytest.fixture(scope="module")
def lab():
    return load_watchtowers(LAB_TOWERS)


@pytest.fixture(scope="module", params=TOWER_FILES, ids=os.path.basename)
def towers_and_map(request):
    """Every shipped watchtower file with the map it names (maps/<map>.yaml)."""
    config = load_watchtowers(request.param)
    return config, CityMap.load(os.path.join(REPO, "maps", config.map_name + ".yaml"))


def road_tile_centres(city_map):
    ts = city_map.tile_size
    return [((i + 0.5) * ts, (j + 0.5) * ts, TAG_HEIGHT)
            for i in range(city_map.width) for j in range(city_map.height)
            if city_map.tile_kind(i, j) in ROAD_KINDS]


def lane_centre_points(city_map):
    points = []
    for line in city_map.lane_centre_lines():
        for (x0, y0), (x1, y1) in zip(line[:-1], line[1:]):
            for t in (0.0, 0.5):
                points.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0), TAG_HEIGHT))
    return points


def tower_views(config, points):
    """towers x points boolean matrix: which tower sees a bot tag at which point."""
    return np.array([tower.sees(points, TAG_MARGIN_PX) for tower in config])


def test_lab_has_towers_101_to_117():
    assert load_watchtowers(LAB_TOWERS).names == ["watchtower%d" % n for n in range(101, 118)]


def test_towers_are_mounted_like_real_watchtowers(towers_and_map):
    config, city_map = towers_and_map
    assert config.map_name == city_map.name
    for tower in config:
        assert 0.58 <= tower.position[2] <= 0.63, tower.name
        assert 60.0 <= tower.pitch_deg <= 80.0, tower.name
        i, j = (math.floor(v / city_map.tile_size) for v in tower.position[:2])
        if city_map.tile_kind(i, j) in ROAD_KINDS:   # a post on a road tile: only at a corner
            corner = [round(v / city_map.tile_size) * city_map.tile_size
                      for v in tower.position[:2]]
            assert math.dist(corner, tower.position[:2]) <= 0.075, tower.name


def test_every_road_tile_centre_is_seen_by_a_tower_and_most_by_two(towers_and_map):
    config, city_map = towers_and_map
    centres = road_tile_centres(city_map)
    seen_by = tower_views(config, centres).sum(axis=0)
    unseen = [c[:2] for c, n in zip(centres, seen_by) if n == 0]
    assert not unseen, "road tile centres no tower sees: %s" % unseen
    assert np.mean(seen_by >= 2) >= 2.0 / 3.0


def test_every_lane_centre_point_is_seen_by_a_tower(towers_and_map):
    config, city_map = towers_and_map
    seen_by = tower_views(config, lane_centre_points(city_map)).sum(axis=0)
    assert np.all(seen_by >= 1)


def test_each_tower_sees_about_three_to_five_tiles(towers_and_map):
    config, city_map = towers_and_map
    step = 0.02
    grid = np.mgrid[-1.0:4.5:step, -1.0:4.5:step].reshape(2, -1).T
    floor = np.column_stack([grid, np.full(len(grid), TAG_HEIGHT)])
    for tower in config:
        tiles = tower.sees(floor, TAG_MARGIN_PX).sum() * step * step / city_map.tile_size ** 2
        assert 3.0 <= tiles <= 5.5, "%s sees %.1f tiles" % (tower.name, tiles)


def test_every_view_covers_lanes_and_overlaps_another(towers_and_map):
    config, city_map = towers_and_map
    views = tower_views(config, lane_centre_points(city_map))
    for index, tower in enumerate(config):
        assert views[index].mean() >= 0.02, "%s sees little road" % tower.name
        others = np.delete(views, index, axis=0).any(axis=0)
        assert np.any(views[index] & others), "%s overlaps no other view" % tower.name


def test_optical_axes_follow_the_brief_definition():
    rotation = camera_rotation(yaw_deg=90.0, pitch_deg=70.0)
    p = math.radians(70.0)
    np.testing.assert_allclose(rotation[:, 2], [0.0, math.cos(p), -math.sin(p)], atol=1e-12)
    np.testing.assert_allclose(rotation[:, 0], [1.0, 0.0, 0.0], atol=1e-12)  # image right = east
    assert rotation[2, 1] < 0.0  # image down points down
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)


def test_roll_turns_image_right_toward_image_down():
    level = camera_rotation(0.0, 70.0, 0.0)
    rolled = camera_rotation(0.0, 70.0, 10.0)
    np.testing.assert_allclose(rolled[:, 2], level[:, 2], atol=1e-12)
    assert rolled[:, 0] @ level[:, 1] == pytest.approx(math.sin(math.radians(10.0)))


@pytest.mark.parametrize("yaw,pitch,roll", [(0, 70, 0), (-135, 62, 3), (100, 80, -7), (179, 5, 1)])
def test_extrinsics_from_transform_inverts_camera_transform(yaw, pitch, roll):
    transform = camera_transform((1.0, 2.0, 0.6), yaw, pitch, roll)
    position, yaw_back, pitch_back, roll_back = extrinsics_from_transform(transform)
    np.testing.assert_allclose(position, [1.0, 2.0, 0.6])
    assert (yaw_back, pitch_back, roll_back) == pytest.approx((yaw, pitch, roll))


def test_straight_down_camera_puts_the_whole_rotation_in_yaw():
    transform = camera_transform((0.0, 0.0, 0.6), 30.0, 90.0, 20.0)
    _, yaw, pitch, roll = extrinsics_from_transform(transform)
    assert (pitch, roll) == pytest.approx((90.0, 0.0))
    np.testing.assert_allclose(camera_transform((0.0, 0.0, 0.6), yaw, pitch, roll), transform,
                               atol=1e-9)


def test_camera_from_map_is_the_inverse_of_map_from_camera(lab):
    tower = lab.get("watchtower107")
    np.testing.assert_allclose(tower.camera_from_map @ tower.map_from_camera, np.eye(4),
                               atol=1e-12)
    again = Watchtower.from_transform("watchtower107", tower.map_from_camera)
    np.testing.assert_allclose(again.map_from_camera, tower.map_from_camera, atol=1e-12)


def test_point_on_the_optical_axis_images_at_the_principal_point():
    tower = Watchtower("watchtower05", (1.0, 1.0, 0.6), 45.0, 70.0)
    ahead = np.array(tower.position) + 0.5 * tower.map_from_camera[:3, 2]
    pixels, visible = tower.project([ahead])
    assert visible[0]
    np.testing.assert_allclose(pixels[0], [313.12, 232.28], atol=1e-9)
    behind = np.array(tower.position) - 0.5 * tower.map_from_camera[:3, 2]
    assert not tower.project([behind])[1][0]


def test_projection_matches_opencv():
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-0.6, 0.6, 50), rng.uniform(-0.5, 0.5, 50),
                              rng.uniform(0.3, 1.5, 50)])
    ours, _ = DEFAULT_CAMERA.project(points)
    theirs, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), DEFAULT_CAMERA.matrix,
                                  DEFAULT_CAMERA.distortion)
    np.testing.assert_allclose(ours, theirs.reshape(-1, 2), atol=1e-6)


def test_planar_yaw_is_the_image_right_heading():
    tower = Watchtower("watchtower101", (0.0, 0.0, 0.6), 90.0, 70.0)
    assert tower.planar_yaw_deg == pytest.approx(0.0)


def test_two_and_three_digit_tower_names_are_both_accepted():
    config = parse_watchtowers({"map": "m", "towers": {
        "watchtower05": {"position": [0, 0, 0.6], "yaw_deg": 0, "pitch_deg": 70},
        "watchtower101": {"position": [1, 0, 0.6], "yaw_deg": 0, "pitch_deg": 70}}})
    assert config.by_number(5).name == "watchtower05"
    assert config.by_number(101).name == "watchtower101"
    assert config.get("/watchtower05/camera_optical_frame").number == 5
    assert config.get("watchtower06") is None
    assert config.get("watchtower05").roll_deg == 0.0


def test_per_tower_camera_overrides_the_defaults():
    config = parse_watchtowers({"map": "m", "towers": {
        "watchtower01": {"position": [0, 0, 0.6], "yaw_deg": 0, "pitch_deg": 70,
                         "camera": {"width": 1296, "height": 972}},
        "watchtower02": {"position": [1, 0, 0.6], "yaw_deg": 0, "pitch_deg": 70,
                         "camera": {"D": [0.0, 0.0, 0.0, 0.0]}}}})
    big = config.get("watchtower01").camera
    assert (big.width, big.height) == (1296, 972)
    assert big.matrix[0, 0] == pytest.approx(339.45 * 1296 / 640)
    assert big.matrix[1, 2] == pytest.approx(232.28 * 972 / 480)
    assert config.get("watchtower02").camera.D == (0.0,) * 5
    assert config.get("watchtower02").camera.K == DEFAULT_CAMERA.K


def test_saved_config_loads_back_equal(lab, tmp_path):
    path = tmp_path / "towers.yaml"
    save_watchtowers(lab, str(path))
    again = load_watchtowers(str(path))
    assert again.towers == lab.towers and again.camera == lab.camera


@pytest.mark.parametrize("data,problem", [
    ([1, 2], "top level"),
    ({"towers": {}}, "'map'"),
    ({"map": "m"}, "'towers'"),
    ({"map": "m", "towers": {"tower1": {}}}, "watchtower05"),
    ({"map": "m", "towers": {"watchtower01": {"position": [0, 0], "yaw_deg": 0,
                                              "pitch_deg": 70}}}, "position"),
    ({"map": "m", "towers": {"watchtower01": {"position": [0, 0, 0.6], "pitch_deg": 70}}},
     "yaw_deg"),
    ({"map": "m", "towers": {"watchtower01": {"position": [0, 0, 0.6], "yaw_deg": 0,
                                              "pitch_deg": 110}}}, "pitch_deg"),
    ({"map": "m", "towers": {"watchtower01": {"position": [0, 0, 0.6], "yaw_deg": 0,
                                              "pitch_deg": 70, "pich_deg": 1}}}, "pich_deg"),
    ({"map": "m", "towers": {"watchtower01": {"position": [0, 0, 0.6], "yaw_deg": 0,
                                              "pitch_deg": 70},
                             "watchtower001": {"position": [0, 0, 0.6], "yaw_deg": 0,
                                               "pitch_deg": 70}}}, "used twice"),
    ({"map": "m", "camera": {"K": [0] * 9}, "towers": {"watchtower01": {
        "position": [0, 0, 0.6], "yaw_deg": 0, "pitch_deg": 70}}}, "fx"),
])
def test_bad_config_is_refused_naming_file_and_problem(data, problem):
    with pytest.raises(WatchtowerConfigError) as error:
        parse_watchtowers(data, source="lab.yaml")
    assert str(error.value).startswith("lab.yaml: ")
    assert problem in str(error.value)


def test_missing_or_broken_file_is_refused_naming_it(tmp_path):
    with pytest.raises(WatchtowerConfigError, match="nowhere.yaml: cannot read"):
        load_watchtowers(str(tmp_path / "nowhere.yaml"))
    broken = tmp_path / "broken.yaml"
    broken.write_text("map: [unclosed\n")
    with pytest.raises(WatchtowerConfigError, match="broken.yaml: not valid YAML"):
        load_watchtowers(str(broken))


@pytest.mark.parametrize("path", TOWER_FILES, ids=os.path.basename)
def test_shipped_files_are_plain_yaml_named_after_their_map(path):
    with open(path) as stream:
        data = yaml.safe_load(stream)
    assert set(data) <= {"map", "camera", "towers"}
    assert os.path.basename(path) == data["map"] + ".yaml"
