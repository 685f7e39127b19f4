"""Rendered watchtower frames: the real AprilTag detector must find the tags where the
tower geometry puts them, in the orientation the rest of the system assumes."""
import math
from dataclasses import replace

import apriltag
import numpy as np
import pytest

from city_rescue.cameras import camera_render
from city_rescue.localization.bot_pose import TagMount
from city_rescue.common.city_map import CityMap
from city_rescue.common.watchtowers import Watchtower
from lab_towers import LAB_MAP, TOWER_A, TOWER_B


@pytest.fixture(scope="module")
def city():
    return CityMap.load(LAB_MAP)


@pytest.fixture(scope="module")
def texture(city):
    return camera_render.FloorTexture(city)


@pytest.fixture(scope="module")
def detector():
    return apriltag.apriltag("tag36h11")


def test_tag_bitmap_is_decoded_as_its_id_with_the_printed_white_border(detector):
    bitmap = camera_render.tag_bitmap(412, 12)
    assert bitmap.shape == (120, 120)
    assert np.all(bitmap[:12] == camera_render.TAG_WHITE)
    image = np.full((300, 300), 128, np.uint8)
    image[90:210, 90:210] = bitmap
    assert [d["id"] for d in detector.detect(image)] == [412]


def test_upright_floor_tag_seen_from_above_has_the_libraries_corner_order(city, texture,
                                                                         detector):
    # Looking straight down with image right = east: a theta 0 floor tag is upright,
    # so the detector's first corner (tag (-s, +s), "left-bottom") is bottom-left.
    tag = next(t for t in city.floor_tags if t["theta_deg"] == 0.0)
    tower = Watchtower("watchtower01", (tag["x"], tag["y"], 0.5), 90.0, 90.0)
    renderer = camera_render.TowerRenderer(tower, city, texture)
    found = [d for d in detector.detect(renderer.render([])) if d["id"] == tag["tag_id"]]
    assert len(found) == 1
    corners = found[0]["lb-rb-rt-lt"]
    centre = corners.mean(axis=0)
    assert corners[0][0] < centre[0] and corners[0][1] > centre[1]     # left, bottom
    assert corners[1][0] > centre[0] and corners[1][1] > centre[1]     # right, bottom
    assert corners[2][0] > centre[0] and corners[2][1] < centre[1]     # right, top


def test_bot_roof_tags_appear_where_the_distorted_camera_projects_them(city, texture,
                                                                      detector):
    tower = TOWER_A
    renderer = camera_render.TowerRenderer(tower, city, texture)
    bots = [(1.46, 2.90, math.radians(90.0), 401), (1.20, 3.20, math.radians(-30.0), 402)]
    found = {d["id"]: d for d in detector.detect(renderer.render(bots))}
    for x, y, _, tag_id in bots:
        expected, visible = tower.project([[x, y, TagMount().height]])
        assert visible[0]
        # The AprilTag library's pixel centres sit at +0.5 of OpenCV's.
        assert np.linalg.norm(found[tag_id]["center"] - 0.5 - expected[0]) < 0.5


def test_frame_has_the_camera_resolution_and_noise_is_reproducible(city, texture):
    tower = TOWER_A
    big = replace(tower, camera=tower.camera.scaled(1296, 972))
    assert camera_render.TowerRenderer(big, city, texture).render([]).shape == (972, 1296)
    renderer = camera_render.TowerRenderer(tower, city, texture)
    first = renderer.render([], noise_sigma=2.0, rng=np.random.default_rng(3))
    again = renderer.render([], noise_sigma=2.0, rng=np.random.default_rng(3))
    assert first.shape == (480, 640) and first.dtype == np.uint8
    assert np.array_equal(first, again)
    assert not np.array_equal(first, renderer.render([]))


def test_a_frame_without_bots_shows_only_ground_tags(city, texture, detector):
    tower = TOWER_B
    ids = {d["id"] for d in detector.detect(camera_render.TowerRenderer(tower, city, texture)
                                            .render([]))}
    assert ids and ids <= {t["tag_id"] for t in city.floor_tags}


def test_renderer_knows_whether_a_bot_is_in_its_image(city, texture):
    renderer = camera_render.TowerRenderer(TOWER_A, city, texture)
    assert renderer.shows_any([(1.46, 2.90, 1.57, 401)])
    # Behind the tower (it looks north-east from (1.17, 2.33)).
    assert not renderer.shows_any([(0.4, 1.5, 0.0, 401), (0.2, 2.0, 3.0, 402)])
    assert not renderer.shows_any([])
