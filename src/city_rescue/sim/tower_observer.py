"""Simulated watchtower detections of the bots' roof tags (the fast localization path).

What a real autolab delivers, generated from the ground truth so that localization
sees realistic errors (docs/watchtowers.md, "An honest synthetic lab"): each tower takes
frames at its own rate (15 to 20 Hz); for every bot tag in view the four corners are
projected through the distorted camera, get pixel noise (0.2 px at the image centre
growing to 0.5 px in the corners), are undistorted again and solved with
`cv2.solvePnP(SOLVEPNP_IPPE_SQUARE)`, exactly as a detector + PnP pipeline would; the
result reaches the server 0.15 to 0.25 s after the image time, so detections of
different towers arrive out of order.

With floor_model linear (the lab's, config/sim_watchtowers.yaml; the default and
bench_localization_lab keep ippe): floor tags never move, nor do the towers, so which ones
each tower sees, their clean corners and the response of the IPPE pose to corner noise are
computed once (FloorViews). Each frame then draws the same pixel noise and takes the pose
to first order in it (the least-squares response of the four reprojected corners to their
undistorted noise, and pose_error from what that pose leaves unexplained): the corners are
exactly a detector's, the pose follows the noise as IPPE does to about a tenth of its effect
(1 mm median at 1 m; IPPE's other solution of a small tag's ambiguity, which a detector
sometimes returns, never comes: the localizer uses a floor tag's corners and its direction,
the same for both), at a fraction of the CPU. The stream is mostly floor tags; bots keep
the full IPPE.

Tag frame convention (the AprilTag C library's, not apriltag_ros's): origin at the tag
centre, x to the right and y down in the upright tag image, z into the tag. Corners are
in the library's order, object points (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2);
the homography maps the ideal tag with corners (-1, 1), (1, 1), (1, -1), (-1, -1) to
(distorted) pixels. `rotation` / `translation` are T_cam_tag: the tag pose in the
camera optical frame (x right, y down, z forward).

Without a fleet, a roof tag sits over the wheel axis, 0.13 m up, like a floor tag turned
by tag_yaw: T_map_tag = Trans(x, y, 0.13) * Rz(theta + tag_yaw) * Rx(180 deg), so its z
points down; with the default tag_yaw -90 deg its x axis points to the bot's right and
its top (-y) forward, the mount city_rescue.localization.bot_pose.TagMount assumes by
default. Hence heading = atan2(R_map_tag[1, 0], R_map_tag[0, 0]) - tag_yaw. With a fleet
(a tag database, config/sim_fleet.yaml) each bot carries its own tag at its model's
mount (a DB21's 8.4 cm behind the axis, 0.12 m up), as a real mixed fleet does.
"""
import heapq
import itertools
import math
from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

from city_rescue.common.naming import tag_for_bot
from city_rescue.common.params import param
from city_rescue.common.pose_math import make_transform, matrix_to_quaternion, rot_z, yaw_of
from city_rescue.cameras.tag_pnp import corner_homographies, solve_tag_pose

_RX_180 = np.diag([1.0, -1.0, -1.0])
_ZERO = np.zeros(3)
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
    floor_model: str = param("ippe", choices=("ippe", "linear"))   # floor tags' poses: ippe, solved
    # as the bots' are; linear, the FloorViews' first-order response (the same corners, a fraction
    # of the CPU; module docstring)
    floor_tag_every: int = param(1, low=1)   # floor tags in every Nth frame of a tower (a real
    # detector reports them in every frame; the localization uses about 5 per second of each,
    # its floor_tag_period, so the simulator saves the CPU of the rest)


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
    orientation: tuple = None     # (x, y, z, w) of `rotation`, w >= 0
    hamming: int = 0
    family: str = "tag36h11"

    def quaternion(self):
        """(x, y, z, w) of `rotation`."""
        return self.orientation if self.orientation is not None else matrix_to_quaternion(self.rotation)


def tag_pose_in_map(x, y, theta, params, mount=None):
    """T_map_tag (R, t) of the roof tag of a bot at (x, y, theta rad); mount: its
    bot_pose.TagMount (None: over the axis at params' height and yaw)."""
    if mount is None:
        rotation = rot_z(theta + math.radians(params.tag_yaw_deg)) @ _RX_180
        return rotation, np.array([x, y, params.tag_height])
    map_from_tag = make_transform(rot_z(theta), (x, y, 0.0)) @ mount.base_from_tag
    return map_from_tag[:3, :3], map_from_tag[:3, 3]


def heading_from_tag_rotation(r_map_tag, params):
    """Inverse of tag_pose_in_map for the heading (rad), for consumers and tests."""
    return yaw_of(r_map_tag) - math.radians(params.tag_yaw_deg)


def _level_tag_rotations(yaws):
    """R_map_tag = Rz(yaw) Rx(180 deg) of tags lying face down (roof and floor tags), N x 3 x 3."""
    c, s = np.cos(yaws), np.sin(yaws)
    rotations = np.zeros((len(yaws), 3, 3))
    rotations[:, 0, 0], rotations[:, 0, 1] = c, s
    rotations[:, 1, 0], rotations[:, 1, 1] = s, -c
    rotations[:, 2, 2] = -1.0
    return rotations


def _rotations_and_quaternions(rvecs):
    """Rotation matrices (N x 3 x 3) and (x, y, z, w) quaternions (N x 4, w >= 0) of N Rodrigues
    vectors."""
    angles = np.linalg.norm(rvecs, axis=1)
    safe = np.where(angles > 1e-12, angles, 1.0)
    axes = rvecs / safe[:, None]
    axes[angles <= 1e-12] = (1.0, 0.0, 0.0)
    c, s = np.cos(angles), np.sin(angles)
    kx, ky, kz = axes[:, 0], axes[:, 1], axes[:, 2]
    cross = np.zeros((len(rvecs), 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -kz, ky, -kx
    cross[:, 1, 0], cross[:, 2, 0], cross[:, 2, 1] = kz, -ky, kx
    rotations = (c[:, None, None] * np.eye(3) + (1.0 - c)[:, None, None] * axes[:, :, None] * axes[:, None, :]
                 + s[:, None, None] * cross)
    quaternions = np.concatenate([axes * np.sin(angles / 2.0)[:, None], np.cos(angles / 2.0)[:, None]], axis=1)
    return rotations, quaternions


class _TowerState:
    """Per-tower precomputation (field of view) and frame clock."""

    def __init__(self, tower, rate_hz, first_frame, tag_height):
        self.name = tower.name
        camera = self.camera = tower.camera
        self.width, self.height = camera.width, camera.height
        self.K, self.D = camera.matrix, camera.distortion
        transform = tower.map_from_camera
        self.rotation, self.position = transform[:3, :3], transform[:3, 3]
        self.period = 1.0 / rate_hz
        self.next_frame = first_frame
        self.frames = 0             # frames taken (floor tags come in every floor_tag_every-th)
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


class _Towers:
    """Every tower's constants stacked (index = position in the observer's sorted tower list), so
    one frame set of all due towers is computed with array operations."""

    def __init__(self, states):
        self.rotation = np.array([t.rotation for t in states]).reshape(-1, 3, 3)       # R_map_cam
        self.position = np.array([t.position for t in states]).reshape(-1, 3)
        self.footprint = np.array([t.footprint[:2] if t.footprint else (0.0, 0.0) for t in states]).reshape(-1, 2)
        self.reach = np.array([t.footprint[2] if t.footprint else np.inf for t in states])
        self.max_radius = np.array([t.max_normalized_radius for t in states])
        self.size = np.array([(t.width, t.height) for t in states], float).reshape(-1, 2)
        self.centre = np.array([t.centre for t in states]).reshape(-1, 2)
        self.corner_radius = np.array([t.corner_radius for t in states])
        self.cameras = list(dict.fromkeys(t.camera for t in states))     # distinct models, in order
        self.camera = np.array([self.cameras.index(t.camera) for t in states], int)

    def may_see(self, towers, xy):
        """(tower, tag) pairs whose tag position can be in the tower's view at all (footprints):
        two index arrays, by tower in the order given, then by tag."""
        distance = np.sum((xy[None, :, :] - self.footprint[towers][:, None, :]) ** 2, axis=2)
        rows, tags = np.nonzero(distance <= self.reach[towers][:, None] ** 2)
        return towers[rows], tags


def _quaternion_products(a, b):
    """a * b of N (x, y, z, w) quaternion pairs (N x 4), w >= 0."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    products = np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                         aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz], axis=1)
    return np.where(products[:, 3:] < 0.0, -products, products)


class _FloorViews:
    """Every (tower, floor tag) pair a tower detects, computed once (neither moves), row per pair
    by tower then tag: clean pixel corners, their noise std dev, the undistortion's Jacobian at
    each corner (px -> normalised), the clean pose (IPPE of the clean corners), and its linear
    response to normalised corner noise: a small turn (rotation vector, camera frame, applied
    before the clean rotation) and shift, response @ noise, and the part of the noise no pose
    explains, unexplained @ noise (the reprojection residual)."""

    STEP = 1e-3       # px, finite differences of the undistortion

    def __init__(self, observer, rotations, xyz):
        count = len(observer._towers)
        pair_towers, pair_tags = observer._arrays.may_see(np.arange(count), xyz[:, :2])
        visible, clean = observer._project(pair_towers, pair_tags, rotations, xyz)
        self.tower, self.tag, self.clean = pair_towers[visible], pair_tags[visible], clean
        self.rows = [np.flatnonzero(self.tower == k) for k in range(count)]
        self.sigma = observer._noise_sigma(self.tower, clean)
        size = len(self.tower)
        self.undistort = np.zeros((size, 4, 2, 2))
        self.rotation, self.quaternion = np.zeros((size, 3, 3)), np.zeros((size, 4))
        self.translation = np.zeros((size, 3))
        self.response, self.unexplained = np.zeros((size, 6, 8)), np.zeros((size, 8, 8))
        arrays, objects = observer._arrays, observer._object_points
        keep = np.ones(size, bool)
        for row in range(size):
            model = arrays.cameras[arrays.camera[self.tower[row]]]
            undistorted = self._undistort(model, clean[row])
            for axis in range(2):
                step = np.zeros(2)
                step[axis] = self.STEP
                self.undistort[row, :, :, axis] = (self._undistort(model, clean[row] + step)
                                                   - self._undistort(model, clean[row] - step)) / (2 * self.STEP)
            solution = solve_tag_pose(objects, undistorted)
            if solution is None:
                keep[row] = False
                continue
            rotation, quaternion = _rotations_and_quaternions(np.ravel(solution[0])[None])
            self.rotation[row], self.quaternion[row] = rotation[0], quaternion[0]
            self.translation[row] = solution[1].reshape(3)
            jacobian = self._projection_jacobian(objects @ rotation[0].T, self.translation[row])
            self.response[row] = np.linalg.pinv(jacobian)
            self.unexplained[row] = np.eye(8) - jacobian @ self.response[row]
        if not np.all(keep):
            self._keep_only(keep, count)

    def _keep_only(self, keep, count):
        for name in ("tower", "tag", "clean", "sigma", "undistort", "rotation", "quaternion", "translation",
                     "response", "unexplained"):
            setattr(self, name, getattr(self, name)[keep])
        self.rows = [np.flatnonzero(self.tower == k) for k in range(count)]

    @staticmethod
    def _undistort(model, pixels):
        return cv2.undistortPointsIter(np.asarray(pixels, float).reshape(-1, 1, 2), model.matrix, model.distortion,
                                       None, None, _UNDISTORT_CRITERIA).reshape(-1, 2)

    @staticmethod
    def _projection_jacobian(turned, translation):
        """d(normalised corners, 8) / d(turn, shift) of a tag whose corners are at
        turned + translation in the camera frame (turned: R_cam_tag @ corner, 4 x 3)."""
        jacobian = np.zeros((8, 6))
        for corner, (a, b, c) in enumerate(turned):
            x, y, z = np.array([a, b, c]) + translation
            projection = np.array([[1.0 / z, 0.0, -x / z ** 2], [0.0, 1.0 / z, -y / z ** 2]])
            # A turn w moves the corner by w x (R corner) = -[R corner]x w; a shift by itself.
            cross = np.array([[0.0, c, -b], [-c, 0.0, a], [b, -a, 0.0]])
            jacobian[2 * corner:2 * corner + 2, :3] = projection @ cross
            jacobian[2 * corner:2 * corner + 2, 3:] = projection
        return jacobian


class TowerObserver:
    """Every tower's tag detections for a stream of ground-truth snapshots.

    Call `capture(now, bots)` with each ground-truth snapshot (bots: iterable of
    (bot_number, x, y, theta)) to take the frames that are due, and `deliver(now)` as
    often as possible (at least as often as the truth) for the detections whose
    delivery time has come; `step` does both. All due frames' tags are projected, disturbed
    and undistorted together (array operations); only IPPE runs once per tag.
    """

    def __init__(self, towers, params=ObserverParams(), seed=0, start_time=0.0, floor_tags=(),
                 fleet=None):
        """towers: city_rescue.common.watchtowers.Watchtower objects (true poses and calibrations);
        floor_tags: the map's floor tags (CityMap.floor_tags), seen in every
        params.floor_tag_every-th frame with the bots (a real lab's stream is mostly floor
        tags), with bot_number 0; fleet: a localization.tag_mapping.TagMapping giving each bot
        number its tag and mount (None: tag 399 + N over the axis)."""
        self.params = params
        self.fleet = fleet
        self._tags = {}             # bot number -> (tag id, TagMount or None)
        self._floor_tags = [(int(t["tag_id"]), 0) for t in floor_tags]
        self._floor_xyz = np.array([[float(t["x"]), float(t["y"]), 0.0] for t in floor_tags]).reshape(-1, 3)
        self._floor_rotations = _level_tag_rotations(
            np.radians([float(t["theta_deg"]) for t in floor_tags]))
        self._rng = np.random.default_rng(seed)
        self._towers = []
        for tower in sorted(towers, key=lambda t: t.name):
            rate = self._rng.uniform(*params.rate_hz)
            self._towers.append(_TowerState(tower, rate, start_time + self._rng.uniform(0.0, 1.0 / rate),
                                            params.tag_height))
        self._arrays = _Towers(self._towers)
        half = params.tag_size / 2.0
        self._object_points = np.array([[-half, half, 0.0], [half, half, 0.0],
                                        [half, -half, 0.0], [-half, -half, 0.0]])
        self._min_facing = math.cos(math.radians(params.max_obliquity_deg))
        self._floor_views = (_FloorViews(self, self._floor_rotations, self._floor_xyz)
                             if floor_tags and params.floor_model == "linear" else None)
        self._pending = []          # heap of (deliver_at, sequence, detection)
        self._sequence = itertools.count()

    @property
    def tower_names(self):
        return [tower.name for tower in self._towers]

    def step(self, now, bots):
        """capture() then deliver(): the whole pipeline for one ground-truth snapshot."""
        self.capture(now, bots)
        return self.deliver(now)

    def capture(self, now, bots):
        """Take the frames due at `now` (image time = now) of the bots (bot_number, x, y, theta)."""
        due = [k for k, tower in enumerate(self._towers) if tower.next_frame <= now]
        if not due:
            return
        for k in due:
            # A frame clock that fell far behind (sim paused, rtf jump) restarts rather than bursting.
            tower = self._towers[k]
            tower.next_frame = max(tower.next_frame + tower.period, now)
        latency = dict(zip(due, self._rng.uniform(*self.params.latency_s, size=len(due))))
        bots = list(bots)
        poses = [tag_pose_in_map(x, y, theta, self.params, self.tag_of(number)[1])
                 for number, x, y, theta in bots]
        rotations = np.array([r for r, _ in poses]).reshape(-1, 3, 3)
        xyz = np.array([t for _, t in poses]).reshape(-1, 3)
        tags = [(self.tag_of(b[0])[0], int(b[0])) for b in bots]
        found = self._detect(np.array(due), rotations, xyz, tags, now) if bots else []
        with_floor = []
        for k in due:
            tower = self._towers[k]
            tower.frames += 1
            if (tower.frames - 1) % self.params.floor_tag_every == 0:
                with_floor.append(k)
        if with_floor and self._floor_views is not None:
            found += self._detect_floor(with_floor, now)
        elif with_floor and self._floor_tags:
            found += self._detect(np.array(with_floor), self._floor_rotations, self._floor_xyz,
                                  self._floor_tags, now)
        for index, detection in found:
            detection.deliver_at = now + latency[index]
            heapq.heappush(self._pending, (detection.deliver_at, next(self._sequence), detection))

    def tag_of(self, bot_number):
        """(tag id, TagMount or None) of a bot."""
        known = self._tags.get(bot_number)
        if known is None:
            if self.fleet is None:
                known = (tag_for_bot(bot_number), None)
            else:
                vehicle = self.fleet.vehicle_by_number(bot_number)
                known = (self.fleet.tag_for_number(bot_number),
                         vehicle.tag_mount(None) if vehicle is not None else None)
            self._tags[bot_number] = known
        return known

    def deliver(self, now):
        """The detections whose delivery time has come, in delivery order."""
        due = []
        while self._pending and self._pending[0][0] <= now:
            due.append(heapq.heappop(self._pending)[2])
        return due

    def visible(self, tower_name, x, y, theta, bot_number=None):
        """Whether the tower named `tower_name` would detect a bot tag at this pose (noise-free)."""
        index = self.tower_names.index(tower_name)
        mount = None if bot_number is None else self.tag_of(bot_number)[1]
        rotation, position = tag_pose_in_map(x, y, theta, self.params, mount)
        return len(self._project(np.array([index]), np.zeros(1, int), rotation[None], position[None])[0]) == 1

    def seen_by_any(self, bot_number, x, y, theta):
        """Whether at least one tower would detect the bot's tag at this pose (noise-free)."""
        return any(self.visible(name, x, y, theta, bot_number) for name in self.tower_names)

    def observe(self, tower, bot_number, x, y, theta, stamp):
        """The noisy detection of one bot's tag in one tower frame (tower: an entry of
        self._towers), or None when not detectable."""
        tag_id, mount = self.tag_of(bot_number)
        rotation, position = tag_pose_in_map(x, y, theta, self.params, mount)
        detections = self._detect(np.array([self._towers.index(tower)]), rotation[None], position[None],
                                  [(tag_id, int(bot_number))], stamp)
        return detections[0][1] if detections else None

    def _project(self, towers, tags, r_map_tag, t_map_tag):
        """The detectable ones of (tower, tag) pairs (towers, tags: index arrays; r_map_tag,
        t_map_tag: the tags' map poses): (pair indices, clean pixel corners M x 4 x 2)."""
        p, arrays = self.params, self._arrays
        rotation = arrays.rotation[towers]
        r_cam_tag = np.einsum("pji,pjk->pik", rotation, r_map_tag[tags])
        t_cam_tag = np.einsum("pji,pj->pi", rotation, t_map_tag[tags] - arrays.position[towers])
        points_cam = np.einsum("kj,pij->pki", self._object_points, r_cam_tag) + t_cam_tag[:, None, :]
        keep = np.flatnonzero(np.all(points_cam[:, :, 2] >= 0.05, axis=1))
        normalized = points_cam[keep, :, :2] / points_cam[keep, :, 2:3]
        keep = keep[np.max(np.linalg.norm(normalized, axis=2), axis=1) <= arrays.max_radius[towers[keep]]]
        # The tag's front (-z of the tag frame) must face the camera, not too obliquely.
        sight = -t_cam_tag[keep] / np.linalg.norm(t_cam_tag[keep], axis=1)[:, None]
        facing = np.einsum("ni,ni->n", -r_cam_tag[keep, :, 2], sight)
        keep = keep[facing >= self._min_facing]
        pixels = np.zeros((len(keep), 4, 2))
        for camera in np.unique(arrays.camera[towers[keep]]):
            rows = np.flatnonzero(arrays.camera[towers[keep]] == camera)
            model = arrays.cameras[camera]
            projected, _ = cv2.projectPoints(points_cam[keep[rows]].reshape(-1, 3), _ZERO, _ZERO,
                                             model.matrix, model.distortion)
            pixels[rows] = projected.reshape(-1, 4, 2)
        size = arrays.size[towers[keep]][:, None, :]
        inside = np.all((pixels >= p.border_px) & (pixels <= size - p.border_px), axis=(1, 2))
        sides = np.linalg.norm(pixels - np.roll(pixels, 1, axis=1), axis=2)
        visible = inside & (np.min(sides, axis=1) >= p.min_side_px)
        return keep[visible], pixels[visible]

    def _detect(self, towers, r_map_tag, t_map_tag, tags, stamp):
        """The noisy detections of tags (N map poses; tags: N (tag_id, bot_number)) in frames of
        the towers (indices), as (tower index, TagDetection) by tower then tag, leaving out those
        not detectable."""
        pair_towers, pair_tags = self._arrays.may_see(towers, t_map_tag[:, :2])
        visible, clean = self._project(pair_towers, pair_tags, r_map_tag, t_map_tag)
        if not len(visible):
            return []
        arrays = self._arrays
        pair_towers, pair_tags = pair_towers[visible], pair_tags[visible]
        corners = clean + self._rng.normal(size=clean.shape) * self._noise_sigma(pair_towers, clean)[:, :, None]
        normalized = np.zeros_like(corners)
        for camera in np.unique(arrays.camera[pair_towers]):
            rows = np.flatnonzero(arrays.camera[pair_towers] == camera)
            model = arrays.cameras[camera]
            normalized[rows] = cv2.undistortPointsIter(corners[rows].reshape(-1, 1, 2), model.matrix,
                                                       model.distortion, None, None,
                                                       _UNDISTORT_CRITERIA).reshape(-1, 4, 2)
        solutions = [solve_tag_pose(self._object_points, points) for points in normalized]
        solved = [k for k, solution in enumerate(solutions) if solution is not None]
        if not solved:
            return []
        rotations, quaternions = _rotations_and_quaternions(
            np.array([np.ravel(solutions[k][0]) for k in solved]))
        return self._detections(pair_towers[solved], [tags[k] for k in pair_tags[solved]], stamp, corners[solved],
                                rotations, quaternions, [solutions[k][1].reshape(3) for k in solved],
                                [solutions[k][2] for k in solved])

    def _noise_sigma(self, pair_towers, clean):
        """Corner noise std dev (px) of M tags at clean pixels (M x 4 x 2) in the towers' images."""
        p, arrays = self.params, self._arrays
        edge_fraction = (np.linalg.norm(clean - arrays.centre[pair_towers][:, None, :], axis=2)
                         / arrays.corner_radius[pair_towers][:, None])
        return p.noise_px_centre + (p.noise_px_edge - p.noise_px_centre) * np.clip(edge_fraction, 0.0, 1.0)

    def _detect_floor(self, towers, stamp):
        """The noisy detections of the map's floor tags in frames of the towers (indices), as
        _detect gives them (the same noise draws), with the pose from the FloorViews' linear
        response instead of an IPPE solve per tag."""
        views = self._floor_views
        rows = np.concatenate([views.rows[k] for k in towers])
        if not len(rows):
            return []
        clean = views.clean[rows]
        corners = clean + self._rng.normal(size=clean.shape) * views.sigma[rows][:, :, None]
        noise = np.einsum("mcij,mcj->mci", views.undistort[rows], corners - clean).reshape(-1, 8)
        delta = np.einsum("mkj,mj->mk", views.response[rows], noise)
        residual = np.einsum("mkj,mj->mk", views.unexplained[rows], noise)
        turn, turn_quaternions = _rotations_and_quaternions(delta[:, :3])
        rotations = turn @ views.rotation[rows]
        quaternions = _quaternion_products(turn_quaternions, views.quaternion[rows])
        translations = views.translation[rows] + delta[:, 3:]
        pose_errors = np.sum(residual ** 2, axis=1) / 4.0    # solve_tag_pose's mean squared corner distance
        return self._detections(views.tower[rows], [self._floor_tags[k] for k in views.tag[rows]], stamp,
                                corners, rotations, quaternions, translations, pose_errors.tolist())

    def _detections(self, pair_towers, tags, stamp, corners, rotations, quaternions, translations, pose_errors):
        """(tower index, TagDetection) of M solved tags (tags: their (tag_id, bot_number))."""
        homographies, centres = corner_homographies(corners)
        sides = np.mean(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2), axis=1)
        # Margin grows with the tag's size in the image, as the decoder's contrast does.
        margins = np.minimum(250.0, 4.0 * sides).tolist()
        detections = []
        for row, (tag_id, bot_number) in enumerate(tags):
            tower = int(pair_towers[row])
            detections.append((tower, TagDetection(
                tower=self._towers[tower].name, tag_id=tag_id, bot_number=bot_number,
                stamp=stamp, deliver_at=stamp, rotation=rotations[row], translation=translations[row],
                corners=corners[row], center=centres[row], homography=homographies[row],
                decision_margin=margins[row], pose_error=pose_errors[row],
                orientation=tuple(quaternions[row].tolist()))))
        return detections
