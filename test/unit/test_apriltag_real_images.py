"""The AprilTag processor on frames like a real lab's, not only clean 640 x 480 renders:
1296 x 972 images under the 640 x 480 calibration of docs/watchtowers.md (K scaled by the image
size ratio, as apriltag_processor_node does), and JPEG, blur, sensor noise and uneven light."""
import math
from dataclasses import replace

import cv2
import numpy as np
import pytest

from city_rescue.cameras import camera_render
from city_rescue.cameras.apriltag_pipeline import (AprilTagPipeline, camera_for_image, camera_from_info,
                                           decode_image)
from city_rescue.localization.bot_pose import TagMount, full_chain_pose
from city_rescue.common.city_map import CityMap
from city_rescue.common.watchtowers import DEFAULT_CAMERA
from lab_towers import LAB_MAP, TOWER_A
from test_apriltag_pipeline import BOT, _bot_tag

LAB_SIZE = (1296, 972)   # docs/watchtowers.md: the lab towers' image size
# The lab camera, written out rather than made by CameraModel.scaled: the renderer must
# not share the processor's scaling, or a wrong scaling would go unseen.
_FX, _, _CX, _, _FY, _CY = DEFAULT_CAMERA.K[:6]
_RATIO = 1296.0 / 640.0   # = 972 / 480
LAB_CAMERA = replace(DEFAULT_CAMERA, width=LAB_SIZE[0], height=LAB_SIZE[1],
                     K=(_FX * _RATIO, 0.0, _CX * _RATIO, 0.0, _FY * _RATIO, _CY * _RATIO,
                        0.0, 0.0, 1.0))
JPEG_QUALITY = 70
NOISE_SIGMA = 4.0   # grey levels


@pytest.fixture(scope="module")
def renderers():
    """TOWER_A's renderer at the lab size and at the calibration size, one floor texture."""
    assert TOWER_A.camera == DEFAULT_CAMERA   # the docs/watchtowers.md calibration
    city = CityMap.load(LAB_MAP)
    texture = camera_render.FloorTexture(city)
    lab_tower = replace(TOWER_A, camera=LAB_CAMERA)
    return {size: camera_render.TowerRenderer(tower, city, texture)
            for size, tower in ((LAB_SIZE, lab_tower), ((640, 480), TOWER_A))}


def _info_camera():
    """The camera model of the towers' camera_info: the 640 x 480 calibration."""
    return camera_from_info(640, 480, list(DEFAULT_CAMERA.K), list(DEFAULT_CAMERA.D),
                            "plumb_bob")


def _pipeline_for(image, rectify="corners"):
    """What the node does: the calibration of camera_info, scaled to the image size."""
    height, width = image.shape[:2]
    pipeline = AprilTagPipeline(camera_for_image(_info_camera(), width, height), rectify=rectify)
    assert pipeline.fits(image)
    return pipeline


def _assert_bot_pose(image, rectify="corners"):
    detection = _bot_tag(_pipeline_for(image, rectify).process(image))
    pose = full_chain_pose(TOWER_A.map_from_camera, detection.camera_from_tag, TagMount())
    x, y, theta, _ = BOT
    assert math.hypot(pose.x - x, pose.y - y) < 0.02
    assert abs(math.degrees(math.remainder(pose.heading - theta, 2 * math.pi))) < 3.0


def _jpeg(image):
    ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
    assert ok
    return decode_image(data.tobytes())


def _blur(image):
    return cv2.GaussianBlur(image, (0, 0), sigmaX=1.0)


def _brightness_gradient(image):
    """Uneven lighting: gain 0.5 on the left edge rising to 1.15 on the right."""
    gain = np.linspace(0.5, 1.15, image.shape[1], dtype=np.float32)[None, :]
    return np.clip(image * gain, 0, 255).astype(np.uint8)


def _sensor_noise(image):
    noise = np.random.default_rng(11).normal(0.0, NOISE_SIGMA, image.shape)
    return np.clip(image + noise, 0, 255).astype(np.uint8)


def _real_camera(image):
    """Light, lens, sensor, then the camera's JPEG encoder, in that order."""
    return _jpeg(_sensor_noise(_blur(_brightness_gradient(image))))


# Blur is checked at the lab size only: at 640 x 480 the bot tag's cells are 2 px across its
# foreshortened side, and a 1 px blur there is a 2 px blur of a lab frame.
DEGRADATIONS = [("jpeg70", _jpeg, LAB_SIZE), ("blur1px", _blur, LAB_SIZE),
                ("noise", _sensor_noise, LAB_SIZE), ("gradient", _brightness_gradient, LAB_SIZE),
                ("all", _real_camera, LAB_SIZE), ("jpeg70", _jpeg, (640, 480)),
                ("noise", _sensor_noise, (640, 480)),
                ("gradient", _brightness_gradient, (640, 480))]


@pytest.mark.parametrize("rectify", ["corners", "image"])
def test_lab_resolution_frame_with_the_640x480_camera_info_gives_the_bot_pose(renderers,
                                                                              rectify):
    frame = renderers[LAB_SIZE].render([BOT])
    assert frame.shape == (LAB_SIZE[1], LAB_SIZE[0])
    assert not AprilTagPipeline(_info_camera()).fits(frame)
    _assert_bot_pose(frame, rectify)


@pytest.mark.parametrize("degrade, size", [(d, s) for _, d, s in DEGRADATIONS],
                         ids=["%s-%dx%d" % (name, *size) for name, _, size in DEGRADATIONS])
def test_bot_pose_survives_real_camera_degradations(renderers, degrade, size):
    _assert_bot_pose(degrade(renderers[size].render([BOT])))


def test_calibration_of_another_aspect_ratio_is_refused():
    assert camera_for_image(_info_camera(), 640, 480) == _info_camera()
    assert camera_for_image(_info_camera(), 1296, 972).width == 1296
    assert camera_for_image(_info_camera(), 1280, 720) is None
