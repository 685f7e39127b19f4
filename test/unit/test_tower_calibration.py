"""Tower extrinsics from the ground tags in rendered frames: all tags in one PnP must
land within 2 cm and 1 deg of the tower that rendered them."""
import math

import numpy as np
import pytest
import yaml

from city_rescue.cameras import camera_render
from city_rescue.cameras.apriltag_pipeline import AprilTagPipeline
from city_rescue.common.city_map import CityMap
from city_rescue.cameras.tower_calibration import GroundTagAccumulator, calibrated_config, config_yaml
from city_rescue.common.watchtowers import Watchtower, WatchtowerConfig, parse_watchtowers
from lab_towers import LAB_MAP, TOWER_A, TOWER_B


@pytest.fixture(scope="module")
def city():
    return CityMap.load(LAB_MAP)


@pytest.fixture(scope="module")
def lab():
    other = Watchtower("watchtower101", (-0.15, 2.78, 0.61), 345.0, 66.0)
    return WatchtowerConfig("ethz_amod_lab_k31", (other, TOWER_A, TOWER_B))


def _calibrate(tower, city, frames=3, bots=()):
    renderer = camera_render.TowerRenderer(tower, city)
    pipeline = AprilTagPipeline(tower.camera)
    accumulator = GroundTagAccumulator(city.floor_tags)
    rng = np.random.default_rng(11)
    for _ in range(frames):
        accumulator.add(pipeline.process(renderer.render(bots, noise_sigma=2.0, rng=rng)))
    return accumulator.estimate(focal_px=tower.camera.matrix[0, 0])


def _rotation_error_deg(a, b):
    cosine = (np.trace(a[:3, :3].T @ b[:3, :3]) - 1.0) / 2.0
    return math.degrees(math.acos(max(-1.0, min(1.0, cosine))))


@pytest.mark.parametrize("name", ["watchtower104", "watchtower108"])
def test_ground_tags_recover_the_tower_pose(city, lab, name):
    tower = lab.get(name)
    # A bot in view must not disturb the calibration: its tag is no ground tag.
    estimate = _calibrate(tower, city, bots=[(1.46, 2.9, 1.5, 401)])
    assert len(estimate.tag_ids) >= 3
    assert np.linalg.norm(estimate.map_from_camera[:3, 3] - tower.position) < 0.02
    assert _rotation_error_deg(estimate.map_from_camera, tower.map_from_camera) < 1.0
    assert estimate.rms_px < 1.0


def test_a_tower_seeing_no_ground_tag_gives_no_estimate(city):
    # Looking out of the map, over the lab floor.
    tower = Watchtower("watchtower01", (-0.6, 1.7, 0.6), 180.0, 70.0)
    assert _calibrate(tower, city, frames=1) is None


def test_calibrated_file_loads_back_with_the_estimated_poses(city, lab):
    tower = lab.get("watchtower104")
    estimate = _calibrate(tower, city, frames=1)
    config = calibrated_config(lab, {tower.name: estimate})
    text = config_yaml(config, {tower.name: estimate})
    reloaded = parse_watchtowers(yaml.safe_load(text))
    assert reloaded.names == lab.names
    assert np.allclose(reloaded.get(tower.name).map_from_camera, estimate.map_from_camera,
                       atol=1e-5)
    assert reloaded.get("watchtower101") == lab.get("watchtower101")
    assert yaml.safe_load(text)["towers"][tower.name]["calibration"]["tags"] == estimate.tag_ids
