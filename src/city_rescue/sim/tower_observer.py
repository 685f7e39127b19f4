"""Simulated watchtower detections of the bots' roof tags (the fast localization path).

What a real autolab delivers, generated from the ground truth so that localization
sees realistic errors (docs/watchtowers.md, "An honest synthetic lab"): each tower takes
frames at its own rate (15 to 20 Hz); for every bot tag in view the four corners are
projected through the distorted camera, get pixel noise (0.2 px at the image centre
growing to 0.5 px in the corners), are undistorted again and solved with
`cv2.solvePnP(SOLVEPNP_IPPE_SQUARE)`, exactly as a detector + PnP pipeline would; the
result reaches the server 0.15 to 0.25 s after the image time, so detections of
different towers arrive out of order.

Tag frame convention (the AprilTag C library's, not apriltag_ros's): origin at the tag
centre, x to the right and y down in the upright tag image, z into the tag. Corners are
in the library's order, object points (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2);
the homography maps the ideal tag with corners (-1, 1), (1, 1), (1, -1), (-1, -1) to
(distorted) pixels. `rotation` / `translation` are T_cam_tag: the tag pose in the
camera optical frame (x right, y down, z forward).

A roof tag sits over the wheel axis, 0.13 m up, like a floor tag turned by tag_yaw:
T_map_tag = Trans(x, y, 0.13) * Rz(theta + tag_yaw) * Rx(180 deg), so its z points
down; with the default tag_yaw -90 deg its x axis points to the bot's right and its
top (-y) forward, the mount city_rescue.localization.bot_pose.TagMount assumes by default. Hence
heading = atan2(R_map_tag[1, 0], R_map_tag[0, 0]) - tag_yaw.
"""
import math
from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

from city_rescue.common.naming import tag_for_bot
from city_rescue.common.params import param
from city_rescue.common.pose_math import matrix_to_quaternion, rot_z, yaw_of
from city_rescue.cameras.tag_pnp import corner_homography, solve_tag_pose

_RX_180 = np.diag([1.0, -1.0, -1.0])
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)


@dataclass(frozen=True)
class ObserverParams:
    tag_size: float = 0.065              # black-square edge, m
    tag_height: float = 0.13             # above the floor, m
    tag_yaw_deg: float = -90.0           # tag x axis relative to the bot heading (x to the right)
    noise_px_centre: float = 0.2         # corner noise std dev at the image centre
    noise_px_edge: float = 0.5           # ... in the image corners
    max_obliquity_deg: float = 70.0      # tag normal vs line of sight: beyond, no detection
    min_side_px: float = 8.0             # smaller tags are not decoded
    border_px: float = 2.0               # every corner this far inside the image
    rate_hz: Tuple[float, float] = param((15.0, 20.0), low=0.0, low_open=True, ordered=True)
    # frame rate per tower, drawn once per tower
    latency_s: Tuple[float, float] = param((0.15, 0.25), low=0.0, low_open=True, ordered=True)
    # image time -> delivery, drawn per frame


@dataclass
class TagDetection:
    """One tag in one tower image, with every AprilTagExtended field."""
    tower: str
    tag_id: int
    bot_number: int
    stamp: float                  # image time, s
    deliver_at: float             # when the server receives it, s
    rotation: np.ndarray          # R_cam_tag
    translation: np.ndarray       # t_cam_tag, m
    corners: np.ndarray           # 4 x 2 distorted pixels, library order
    center: np.ndarray            # 2, pixels
    homography: np.ndarray        # 3 x 3
    decision_margin: float
    pose_error: float             # mean squared reprojection error, normalised image units
    hamming: int = 0
    family: str = "tag36h11"

    def quaternion(self):
        """(x, y, z, w) of `rotation`."""
        return matrix_to_quaternion(self.rotation)


def tag_pose_in_map(x, y, theta, params):
    """T_map_tag (R, t) of the roof tag of a bot at (x, y, theta rad)."""
    rotation = rot_z(theta + math.radians(params.tag_yaw_deg)) @ _RX_180
    return rotation, np.array([x, y, params.tag_height])


def heading_from_tag_rotation(r_map_tag, params):
    """Inverse of tag_pose_in_map for the heading (rad), for consumers and tests."""
    return yaw_of(r_map_tag) - math.radians(params.tag_yaw_deg)


class _TowerState:
    """Per-tower precomputation (field of view) and frame clock."""

    def __init__(self, tower, rate_hz, first_frame, tag_height):
        self.name = tower.name
        camera = tower.camera
        self.width, self.height = camera.width, camera.height
        self.K, self.D = camera.matrix, camera.distortion
        transform = tower.map_from_camera
        self.rotation, self.position = transform[:3, :3], transform[:3, 3]
        self.period = 1.0 / rate_hz
        self.next_frame = first_frame
        corners = np.array([[0, 0], [camera.width, 0], [camera.width, camera.height],
                            [0, camera.height]], dtype=np.float64).reshape(-1, 1, 2)
        normalized = cv2.undistortPointsIter(corners, self.K, self.D, None, None,
                                             _UNDISTORT_CRITERIA).reshape(-1, 2)
        # Rays beyond the image corners fold back through the polynomial distortion:
        # projecting them would invent detections, so they are cut before projection.
        self.max_normalized_radius = 1.05 * float(np.max(np.linalg.norm(normalized, axis=1)))
        self.footprint = self._footprint(normalized, tag_height)
        self.centre = np.array([self.K[0, 2], self.K[1, 2]])
        self.corner_radius = float(np.hypot(max(self.centre[0], camera.width - self.centre[0]),
                                            max(self.centre[1], camera.height - self.centre[1])))


    def _footprint(self, corner_rays, tag_height, margin=0.15):
        """(x, y, radius): a circle on the map holding every tag position this camera can see,
        so the exact test runs only for bots near the view (most tower-bot pairs are far)."""
        edge = np.linspace(0.0, 1.0, 9)[:-1, None]
        rays = np.vstack([a + (b - a) * edge for a, b in zip(corner_rays, np.roll(corner_rays, -1, axis=0))])
        directions = np.column_stack([rays, np.ones(len(rays))]) @ self.rotation.T
        down = directions[:, 2] < -1e-6
        if not np.all(down):
            return None     # the view reaches the horizon: no bound, always test exactly
        scale = (tag_height - self.position[2]) / directions[:, 2]
        points = self.position[:2] + directions[:, :2] * scale[:, None]
        centre = points.mean(axis=0)
        return centre[0], centre[1], float(np.max(np.linalg.norm(points - centre, axis=1))) + margin

    def may_see(self, x, y):
        if self.footprint is None:
            return True
        cx, cy, radius = self.footprint
        return (x - cx) ** 2 + (y - cy) ** 2 <= radius * radius


class TowerObserver:
    """Every tower's tag detections for a stream of ground-truth snapshots.

    Call `capture(now, bots)` with each ground-truth snapshot (bots: iterable of
    (bot_number, x, y, theta)) to take the frames that are due, and `deliver(now)` as
    often as possible (at least as often as the truth) for the detections whose
    delivery time has come; `step` does both.
    """

    def __init__(self, towers, params=ObserverParams(), seed=0, start_time=0.0, floor_tags=()):
        """towers: city_rescue.common.watchtowers.Watchtower objects (true poses and calibrations);
        floor_tags: the map's floor tags (CityMap.floor_tags), seen in the same frames as the
        bots (a real lab's stream is mostly floor tags), with bot_number 0."""
        self.params = params
        self._floor_tags = [(int(t["tag_id"]), float(t["x"]), float(t["y"]),
                             rot_z(math.radians(float(t["theta_deg"]))) @ _RX_180)
                            for t in floor_tags]
        self._rng = np.random.default_rng(seed)
        self._towers = []
        for tower in sorted(towers, key=lambda t: t.name):
            rate = self._rng.uniform(*params.rate_hz)
            self._towers.append(_TowerState(tower, rate, start_time + self._rng.uniform(0.0, 1.0 / rate),
                                            params.tag_height))
        half = params.tag_size / 2.0
        self._object_points = np.array([[-half, half, 0.0], [half, half, 0.0],
                                        [half, -half, 0.0], [-half, -half, 0.0]])
        self._pending = []

    @property
    def tower_names(self):
        return [tower.name for tower in self._towers]

    def step(self, now, bots):
        """capture() then deliver(): the whole pipeline for one ground-truth snapshot."""
        self.capture(now, bots)
        return self.deliver(now)

    def capture(self, now, bots):
        """Take the frames due at `now` (image time = now) of the bots (bot_number, x, y, theta)."""
        bots = list(bots)
        for tower in self._towers:
            if tower.next_frame > now:
                continue
            # A frame clock that fell far behind (sim paused, rtf jump) restarts rather than bursting.
            tower.next_frame = max(tower.next_frame + tower.period, now)
            latency = self._rng.uniform(*self.params.latency_s)
            for bot_number, x, y, theta in bots:
                if not tower.may_see(x, y):
                    continue
                detection = self.observe(tower, bot_number, x, y, theta, now)
                if detection is not None:
                    detection.deliver_at = now + latency
                    self._pending.append(detection)
            for tag_id, x, y, rotation in self._floor_tags:
                if not tower.may_see(x, y):
                    continue
                detection = self._detect(tower, rotation, np.array([x, y, 0.0]), now)
                if detection is not None:
                    detection.tag_id, detection.bot_number = tag_id, 0
                    detection.deliver_at = now + latency
                    self._pending.append(detection)

    def deliver(self, now):
        """The detections whose delivery time has come, in delivery order."""
        due = [d for d in self._pending if d.deliver_at <= now]
        self._pending = [d for d in self._pending if d.deliver_at > now]
        due.sort(key=lambda d: d.deliver_at)
        return due

    def visible(self, tower_name, x, y, theta):
        """Whether the tower named `tower_name` would detect a bot tag at this pose (noise-free)."""
        tower = next(t for t in self._towers if t.name == tower_name)
        return self._project(tower, x, y, theta) is not None

    def _project(self, tower, x, y, theta):
        """(R_cam_tag, t_cam_tag, clean pixel corners) when the tag is detectable, else None."""
        return self._project_tag(tower, *tag_pose_in_map(x, y, theta, self.params))

    def _project_tag(self, tower, r_map_tag, t_map_tag):
        """_project for a tag at any map pose."""
        p = self.params
        r_cam_map = tower.rotation.T
        r_cam_tag = r_cam_map @ r_map_tag
        t_cam_tag = r_cam_map @ (t_map_tag - tower.position)
        points_cam = self._object_points @ r_cam_tag.T + t_cam_tag
        if np.any(points_cam[:, 2] < 0.05):
            return None
        normalized = points_cam[:, :2] / points_cam[:, 2:3]
        if np.max(np.linalg.norm(normalized, axis=1)) > tower.max_normalized_radius:
            return None
        # The tag's front (-z of the tag frame) must face the camera, not too obliquely.
        line_of_sight = -t_cam_tag / np.linalg.norm(t_cam_tag)
        facing = float(np.dot(-r_cam_tag[:, 2], line_of_sight))
        if facing < math.cos(math.radians(p.max_obliquity_deg)):
            return None
        rvec, _ = cv2.Rodrigues(r_cam_tag)
        pixels, _ = cv2.projectPoints(self._object_points, rvec, t_cam_tag, tower.K, tower.D)
        pixels = pixels.reshape(-1, 2)
        inside = ((pixels[:, 0] >= p.border_px) & (pixels[:, 0] <= tower.width - p.border_px)
                  & (pixels[:, 1] >= p.border_px) & (pixels[:, 1] <= tower.height - p.border_px))
        if not np.all(inside):
            return None
        sides = np.linalg.norm(pixels - np.roll(pixels, 1, axis=0), axis=1)
        if np.min(sides) < p.min_side_px:
            return None
        return r_cam_tag, t_cam_tag, pixels

    def observe(self, tower, bot_number, x, y, theta, stamp):
        """The noisy detection of one bot's tag in one tower frame, or None when not detectable."""
        detection = self._detect(tower, *tag_pose_in_map(x, y, theta, self.params), stamp)
        if detection is not None:
            detection.tag_id, detection.bot_number = tag_for_bot(bot_number), int(bot_number)
        return detection

    def _detect(self, tower, r_map_tag, t_map_tag, stamp):
        """The noisy detection of a tag at a map pose in one tower frame, or None."""
        projected = self._project_tag(tower, r_map_tag, t_map_tag)
        if projected is None:
            return None
        _, _, clean = projected
        p = self.params
        edge_fraction = np.linalg.norm(clean - tower.centre, axis=1) / tower.corner_radius
        sigma = p.noise_px_centre + (p.noise_px_edge - p.noise_px_centre) * np.clip(edge_fraction, 0.0, 1.0)
        corners = clean + self._rng.normal(size=clean.shape) * sigma[:, None]
        normalized = cv2.undistortPointsIter(corners.reshape(-1, 1, 2), tower.K, tower.D, None, None,
                                             _UNDISTORT_CRITERIA).reshape(-1, 2)
        solution = solve_tag_pose(self._object_points, normalized)
        if solution is None:
            return None
        rvec, tvec, pose_error = solution
        homography, centre = corner_homography(corners)
        side_px = float(np.mean(np.linalg.norm(corners - np.roll(corners, 1, axis=0), axis=1)))
        return TagDetection(
            tower=tower.name, tag_id=0, bot_number=0,
            stamp=stamp, deliver_at=stamp, rotation=cv2.Rodrigues(rvec)[0], translation=tvec.reshape(3),
            corners=corners, center=centre, homography=homography,
            # Margin grows with the tag's size in the image, as the decoder's contrast does.
            decision_margin=float(min(250.0, 4.0 * side_px)), pose_error=pose_error)

