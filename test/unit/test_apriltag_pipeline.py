"""The server-side AprilTag pipeline on rendered watchtower frames: real detector, PnP,
every AprilTagExtended field, and no crash on bad input."""
import math
import os

import cv2
import numpy as np
import pytest

from city_rescue.cameras import camera_render
from city_rescue.cameras.apriltag_pipeline import AprilTagPipeline, decode_image
from city_rescue.localization.bot_pose import TagMount, full_chain_pose
from city_rescue.common.city_map import CityMap
from city_rescue.common.watchtowers import Watchtower

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAB_MAP = os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml")
# A tower placed like the lab's (0.59 m up, pitched 62 deg).
TOWER_A = Watchtower("watchtower104", (1.17, 2.33, 0.59), 65.0, 62.0)
BOT = (1.46, 2.95, math.radians(80.0), 405)


@pytest.fixture(scope="module")
def tower():
    return TOWER_A


@pytest.fixture(scope="module")
def frame(tower):
    city = CityMap.load(LAB_MAP)
    renderer = camera_render.TowerRenderer(tower, city)
    image = renderer.render([BOT], noise_sigma=2.0, rng=np.random.default_rng(7))
    ok, jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 90])
    assert ok
    return decode_image(jpeg.tobytes())


def _bot_tag(detections):
    found = [d for d in detections if d.tag_id == BOT[3]]
    assert len(found) == 1
    return found[0]


@pytest.mark.parametrize("rectify", ["corners", "image"])
def test_rendered_bot_pose_comes_back_through_detection_pnp_and_the_full_chain(tower, frame,
                                                                             rectify):
    detection = _bot_tag(AprilTagPipeline(tower.camera, rectify=rectify).process(frame))
    pose = full_chain_pose(tower.map_from_camera, detection.camera_from_tag, TagMount())
    x, y, theta, _ = BOT
    assert math.hypot(pose.x - x, pose.y - y) < 0.02
    assert abs(math.degrees(math.remainder(pose.heading - theta, 2 * math.pi))) < 3.0
    assert abs(pose.z) < 0.02 and pose.tilt < math.radians(5.0)


def test_every_apriltag_extended_field_is_filled(tower, frame):
    detection = _bot_tag(AprilTagPipeline(tower.camera).process(frame))
    assert detection.family == "tag36h11"
    assert detection.hamming == 0
    assert detection.decision_margin > 20.0
    assert 0.0 < detection.pose_error < 1e-5
    # The homography carries the ideal tag onto the corners, its centre onto the centre.
    ideal = np.array([[-1, 1, 1], [1, 1, 1], [1, -1, 1], [-1, -1, 1]], float)
    mapped = ideal @ detection.homography.T
    assert np.allclose(mapped[:, :2] / mapped[:, 2:], detection.corners, atol=1e-3)
    expected, _ = tower.project([[BOT[0], BOT[1], TagMount().height]])
    assert np.linalg.norm(detection.center - expected[0]) < 1.0


def test_a_frame_without_tags_gives_no_detection(tower):
    blank = np.full((480, 640), camera_render.ROAD_GREY, np.uint8)
    assert AprilTagPipeline(tower.camera).process(blank) == []


@pytest.mark.parametrize("data", [b"", b"\xff\xd8\xff garbage", bytes(range(256)) * 10])
def test_corrupt_compressed_images_decode_to_none(data):
    assert decode_image(data) is None


def test_unknown_rectify_mode_is_refused(tower):
    with pytest.raises(ValueError):
        AprilTagPipeline(tower.camera, rectify="sideways")
