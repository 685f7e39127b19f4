"""Server-side AprilTag processing of one watchtower image: decode, rectify, detect, PnP.

The detector is the Debian AprilTag 3 library (`python3-apriltag`), which finds tags and
their corners but gives no pose; each tag's pose comes from its four corners with
cv2.solvePnP(SOLVEPNP_IPPE_SQUARE) on the undistorted corners.

Two ways to rectify, same output:
- "corners": detect on the received (distorted) image and undistort only the four
  corners of each tag: the whole field of view at native resolution, and cheap.
- "image": undistort the whole image first (cv2.remap, camera matrix kept), detect
  there, as the 2020 Duckietown detector did; the image corners beyond the rectified
  frame are lost.

Output conventions (the same as the simulator's fast path, city_rescue.sim.tower_observer):
`camera_from_tag` is the tag pose in the camera optical frame, tag frame of the AprilTag
library (x right, y down on the upright tag, z into the tag); corners in the library's
order, in pixels of the received image; homography maps the ideal tag (corners (-1, 1),
(1, 1), (1, -1), (-1, -1)) onto those pixels; pose_error is the mean squared
reprojection error of the corners in normalised image units (about 1e-7 for a clean
detection, as the AprilTag library's own pose error).
"""
from dataclasses import dataclass

import apriltag
import cv2
import numpy as np

from city_rescue.cameras.camera_render import TAG_BLACK_SIZE, tag_corners
from city_rescue.common.params import param
from city_rescue.common.pose_math import make_transform
from city_rescue.cameras.tag_pnp import corner_homography, solve_tag_pose
from city_rescue.common.watchtowers import CameraModel

# The AprilTag library puts pixel (0, 0)'s centre at (0.5, 0.5); OpenCV at (0, 0).
DETECTOR_PIXEL_OFFSET = 0.5
RECTIFY_MODES = ("corners", "image")
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)


@dataclass
class TagDetection:
    """One tag found in one image, with every AprilTagExtended field."""

    tag_id: int
    family: str
    hamming: int
    decision_margin: float
    homography: np.ndarray      # 3 x 3, ideal tag -> received-image pixels
    center: np.ndarray          # 2, received-image pixels
    corners: np.ndarray         # 4 x 2, received-image pixels, library order
    camera_from_tag: np.ndarray  # 4 x 4
    pose_error: float
    normalized_corners: np.ndarray  # 4 x 2 undistorted normalised coordinates


@dataclass(frozen=True)
class DetectorOptions:
    family: str = "tag36h11"
    threads: int = param(1, low=1)
    decimate: float = param(1.0, low=0.0, low_open=True)
    blur: float = param(0.0, low=0.0)
    refine_edges: bool = True
    max_hamming: int = param(1, low=0)

    def make(self):
        return apriltag.apriltag(self.family, threads=int(self.threads),
                                 maxhamming=int(self.max_hamming), decimate=float(self.decimate),
                                 blur=float(self.blur), refine_edges=bool(self.refine_edges))


@dataclass(frozen=True)
class ProcessorParams:
    """The `processor:` section of config/watchtower_cameras.yaml (common/params.from_dict)."""
    rectify: str = param("corners", choices=RECTIFY_MODES)   # undistort the corners or the image
    tag_size: float = param(TAG_BLACK_SIZE, low=0.0, low_open=True)   # m, black-square edge
    tag_sizes: dict = param(factory=dict)                   # {tag_id: edge m} exceptions
    detector: DetectorOptions = DetectorOptions()


def pipeline_settings(processor):
    """AprilTagPipeline keyword arguments from ProcessorParams; ValueError on a bad tag size."""
    try:
        tag_sizes = {int(k): float(v) for k, v in processor.tag_sizes.items()}
    except (TypeError, ValueError):
        raise ValueError("processor: tag_sizes must map tag ids to edges in m, got %r"
                         % (processor.tag_sizes,))
    return {"options": processor.detector, "rectify": processor.rectify,
            "tag_size": processor.tag_size, "tag_sizes": tag_sizes}


def camera_for_image(info_camera, width, height):
    """The calibration for an image of width x height: camera_info's, with K scaled when only
    the resolution differs (a 640 x 480 calibration for the lab's 1296 x 972 images); None
    when the aspect ratio differs too, since no scaling makes that calibration valid."""
    if (width, height) == (info_camera.width, info_camera.height):
        return info_camera
    if abs(width * info_camera.height - height * info_camera.width) > 0.01 * width * info_camera.height:
        return None
    return info_camera.scaled(width, height)


def decode_image(data):
    """Grayscale uint8 image of compressed (jpeg / png) bytes, or None when corrupt."""
    buffer = np.frombuffer(bytes(data), dtype=np.uint8)
    if buffer.size == 0:
        return None
    image = cv2.imdecode(buffer, cv2.IMREAD_GRAYSCALE)
    if image is None or image.size == 0:
        return None
    return image


def camera_from_info(width, height, k, d, distortion_model="plumb_bob"):
    """CameraModel of a sensor_msgs/CameraInfo's fields; ValueError when unusable."""
    if distortion_model not in ("plumb_bob", "") or len(d) > 5:
        raise ValueError("distortion model %r with %d coefficients is not plumb_bob"
                         % (distortion_model, len(d)))
    k = [float(v) for v in k]
    if width <= 0 or height <= 0 or len(k) != 9 or k[0] <= 0 or k[4] <= 0:
        raise ValueError("camera_info without a valid size and K")
    return CameraModel(int(width), int(height), tuple(k),
                       tuple(float(v) for v in d) + (0.0,) * (5 - len(d)))


class AprilTagPipeline:
    """Detect tags and their poses in images of one camera (intrinsics + distortion)."""

    def __init__(self, camera, options=DetectorOptions(), rectify="corners",
                 tag_size=TAG_BLACK_SIZE, tag_sizes=None):
        """camera: city_rescue.common.watchtowers.CameraModel; tag_sizes: {tag_id: black edge m}."""
        if rectify not in RECTIFY_MODES:
            raise ValueError("rectify must be one of %s, got %r" % (RECTIFY_MODES, rectify))
        self.camera = camera
        self.options = options
        self.rectify = rectify
        self.tag_size = float(tag_size)
        self.tag_sizes = dict(tag_sizes or {})
        self.detector = options.make()
        self._k = camera.matrix
        self._d = camera.distortion
        self._maps = None
        if rectify == "image":
            self._maps = cv2.initUndistortRectifyMap(self._k, self._d, None, self._k,
                                                     (camera.width, camera.height), cv2.CV_16SC2)

    def fits(self, image):
        """Whether an image has the resolution this pipeline's camera model is for."""
        return image.shape[1] == self.camera.width and image.shape[0] == self.camera.height

    def detect_raw(self, image):
        """The bare detector on a grayscale image (for benchmarks): the library's dicts."""
        return self.detector.detect(image)

    def process(self, image):
        """All tag detections (list of TagDetection) in a grayscale received image."""
        if self._maps is not None:
            rectified = cv2.remap(image, self._maps[0], self._maps[1], cv2.INTER_LINEAR)
            raw = self.detector.detect(rectified)
        else:
            raw = self.detector.detect(image)
        detections = []
        for found in raw:
            detection = self._solve(found)
            if detection is not None:
                detections.append(detection)
        return detections

    def _solve(self, found):
        pixels = np.asarray(found["lb-rb-rt-lt"], dtype=np.float64) - DETECTOR_PIXEL_OFFSET
        if self._maps is not None:
            normalized = (pixels - self._k[:2, 2]) / np.diag(self._k)[:2]
            corners, _ = cv2.projectPoints(
                np.column_stack([normalized, np.ones(4)]), np.zeros(3), np.zeros(3),
                self._k, self._d)
            corners = corners.reshape(4, 2)
        else:
            corners = pixels
            normalized = cv2.undistortPointsIter(pixels.reshape(-1, 1, 2), self._k, self._d,
                                                 None, None, _UNDISTORT_CRITERIA).reshape(4, 2)
        object_points = tag_corners(self.tag_sizes.get(int(found["id"]), self.tag_size))
        solution = solve_tag_pose(object_points, normalized)
        if solution is None:
            return None
        rvec, tvec, pose_error = solution
        homography, centre = corner_homography(corners)
        return TagDetection(
            tag_id=int(found["id"]), family=self.options.family, hamming=int(found["hamming"]),
            decision_margin=float(found["margin"]), homography=homography,
            center=centre, corners=corners,
            camera_from_tag=make_transform(cv2.Rodrigues(rvec)[0], tvec.reshape(3)),
            pose_error=pose_error, normalized_corners=normalized)
