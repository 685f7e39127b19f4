"""A watchtower's map pose from the ground tags it sees: every corner of every visible
floor tag in one PnP against the tags' map poses.

Single-tag anchoring leaves towers 2 to 12 cm and 4 to 12 deg off (docs/watchtowers.md);
tens of corners spread over the view pin position and rotation down to millimetres and
a fraction of a degree. Corners of the same tag seen in several frames are averaged
first (the floor does not move), which removes most of the pixel noise.
"""
from dataclasses import dataclass

import cv2
import numpy as np
import yaml

from city_rescue.cameras.camera_render import TAG_BLACK_SIZE, floor_tag_transform, tag_corners
from city_rescue.common.pose_math import invert_transform, make_transform
from city_rescue.common.watchtowers import Watchtower, WatchtowerConfig


@dataclass
class TowerPoseEstimate:
    """Result of one tower's calibration."""

    map_from_camera: np.ndarray   # 4 x 4, map <- camera_optical
    tag_ids: list                 # ground tags used
    frames: int                   # images the corners were averaged over
    rms_px: float                 # corner reprojection error after the fit, pixels


class GroundTagAccumulator:
    """Collects the ground-tag corners one tower sees over several frames."""

    def __init__(self, floor_tags, black_size=TAG_BLACK_SIZE):
        """floor_tags: CityMap.floor_tags (dicts with tag_id, x, y, theta_deg)."""
        self.floor_tags = {int(tag["tag_id"]): tag for tag in floor_tags}
        self.black_size = black_size
        self._sums = {}
        self._counts = {}
        self.frames = 0

    def add(self, detections):
        """Add one frame's detections (apriltag_pipeline.TagDetection); others are ignored."""
        self.frames += 1
        for detection in detections:
            if detection.tag_id not in self.floor_tags or detection.hamming > 0:
                continue
            corners = np.asarray(detection.normalized_corners, dtype=float)
            self._sums[detection.tag_id] = self._sums.get(detection.tag_id, 0.0) + corners
            self._counts[detection.tag_id] = self._counts.get(detection.tag_id, 0) + 1

    @property
    def tag_ids(self):
        return sorted(self._sums)

    def estimate(self, focal_px=1.0, min_tags=2):
        """TowerPoseEstimate, or None with fewer than `min_tags` ground tags seen.

        `focal_px` only scales the reported reprojection error into pixels.
        """
        if len(self._sums) < min_tags:
            return None
        object_points, image_points = [], []
        for tag_id in self.tag_ids:
            tag = self.floor_tags[tag_id]
            map_from_tag = floor_tag_transform(tag["x"], tag["y"], tag["theta_deg"])
            corners = tag_corners(self.black_size)
            object_points.append(corners @ map_from_tag[:3, :3].T + map_from_tag[:3, 3])
            image_points.append(self._sums[tag_id] / self._counts[tag_id])
        camera_from_map, rms = solve_camera_pose(np.vstack(object_points), np.vstack(image_points))
        if camera_from_map is None:
            return None
        return TowerPoseEstimate(invert_transform(camera_from_map), self.tag_ids, self.frames,
                                 rms * focal_px)


def solve_camera_pose(map_points, normalized_points):
    """(camera <- map 4x4, rms error in normalised units) of coplanar (z = 0) map points.

    IPPE gives the planar solution, Levenberg-Marquardt refines it over all points.
    """
    objects = np.asarray(map_points, dtype=np.float64).reshape(-1, 1, 3)
    images = np.asarray(normalized_points, dtype=np.float64).reshape(-1, 1, 2)
    ok, rvec, tvec = cv2.solvePnP(objects, images, np.eye(3), None, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        return None, float("inf")
    rvec, tvec = cv2.solvePnPRefineLM(objects, images, np.eye(3), None, rvec, tvec)
    reprojected, _ = cv2.projectPoints(objects, rvec, tvec, np.eye(3), None)
    rms = float(np.sqrt(np.mean(np.sum((reprojected - images) ** 2, axis=2))))
    return make_transform(cv2.Rodrigues(rvec)[0], tvec.reshape(3)), rms


def calibrated_config(base, estimates):
    """WatchtowerConfig like `base` with every estimated tower's pose replaced.

    estimates: {tower name: TowerPoseEstimate}; towers without one keep their pose.
    """
    towers = []
    for tower in base.towers:
        estimate = estimates.get(tower.name)
        if estimate is None:
            towers.append(tower)
        else:
            towers.append(Watchtower.from_transform(tower.name, estimate.map_from_camera,
                                                    tower.camera))
    return WatchtowerConfig(base.map_name, tuple(towers), base.camera, base.source)


def config_yaml(config, estimates):
    """YAML text of a calibrated config, each calibrated tower with a `calibration` record."""
    data = config.to_dict()
    for name, estimate in estimates.items():
        if estimate is not None and name in data["towers"]:
            data["towers"][name]["calibration"] = {
                "method": "ground tags, one PnP",
                "tags": [int(t) for t in estimate.tag_ids],
                "frames": int(estimate.frames),
                "rms_px": round(float(estimate.rms_px), 4),
            }
    header = ("# Watchtower poses estimated from the ground tags each tower sees "
              "(scripts/calibrate_towers).\n")
    return header + yaml.safe_dump(data, default_flow_style=None, sort_keys=False)
