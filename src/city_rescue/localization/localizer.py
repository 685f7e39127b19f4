"""simple_localization core: tag detections of watchtowers in, one pose per bot out.

Per detection: tower name from the frame id, bot from the tag, checks (stamp age by
full stamps, finite transform, non-zero quaternion, tag in front of the camera), a
duplicate check (a lab, or our apriltag_processor, may publish one image's detection
both as AprilTagExtended and in the tower's AprilTagDetectionArray: the copy must not
cost CPU twice nor weigh twice in the fusion), the bot's floor pose by the full chain
(tag position from the ray-plane intersection or PnP) or the 2019 recipe (bot_pose),
plausibility checks (a tag seen from its back is a wrong tag frame convention; upright
bots resolve AprilTag's pose ambiguity with the level roof tag, bot_pose), the tower's offset if it was calibrated, then the per-bot state
estimator (estimator: a constant-velocity Kalman filter that takes delayed and out-of-order
estimates of every tower; `estimator: fusion` keeps the windowed fusion, fusion). Tower poses come from several sources, best first: TF, the
watchtower config file, and /cslam_markers (a full camera pose when the marker carries
one; a yaw-only marker is taken as a camera looking straight down, which is what the
2019 recipe implicitly assumed).
"""
import collections
import math
from dataclasses import dataclass, field

import numpy as np

from city_rescue.localization.bot_pose import (
    APRILTAG_ROS_TO_LIBRARY, RayPlaneGuard, TagMount, faces_camera, full_chain_pose, legacy_pose,
    ray_plane_tag_position,
    straight_down_camera)
from city_rescue.localization.estimator import EstimatorParams, StateEstimator
from city_rescue.localization.fusion import Fusion, FusionParams, TowerEstimate
from city_rescue.common import validate
from city_rescue.common.naming import tower_name
from city_rescue.common.params import param
from city_rescue.localization.offset_calibration import OffsetMeasurement, OffsetStore
from city_rescue.common.pose_math import (
    make_transform, quaternion_to_matrix, transform_from_translation_quaternion, yaw_of)
from city_rescue.localization.tag_mapping import TagMapping
from city_rescue.localization.tower_refinement import TowerRefinement, TowerRefinementParams

MODES = ("full_chain", "legacy")
ESTIMATORS = ("kalman", "fusion")
POSE_SOURCES = ("tf", "config", "cslam")
TAG_FRAMES = ("apriltag", "apriltag_ros")
TAG_POSITIONS = ("auto", "ray_plane", "pnp")
# Rejections that mean the input itself is wrong: worth a warning. Others are normal
# operation (an uncalibrated legacy tower, a late frame, an outlier) and only counted.
MALFORMED = ("unknown_tower", "unknown_tag", "bad_transform", "zero_quaternion",
             "bad_quaternion",
             "no_tower_pose", "stale", "future", "implausible")


# A tag corner error of sigma turns a 0.065 m tag by about sigma / (half its edge).
HEADING_LEVER = 0.0325


def heading_sigma(position_sigma):
    """1-sigma heading uncertainty (rad) that goes with a position sigma (m)."""
    return position_sigma / HEADING_LEVER


# Duckietown's range of floor (localization) tags: never a bot, never warned about.
FLOOR_TAG_RANGE = range(300, 400)


class FloorCheck:
    """Each tower's recent floor-tag misfits: where its pose puts a floor tag it sees against
    where the map has it. A tower whose median misfit exceeds `tolerance` has drifted (it was
    bumped, or its calibration is off), which no bot estimate could reveal. The misfit vectors
    near a bot also correct that tower's estimate of it (correction): a calibration error
    moves a bot tag about as it moves the floor tags around it."""

    def __init__(self, tolerance=0.04, samples=30, reach=0.3, min_samples=3):
        self.tolerance = tolerance
        self.reach = reach              # m: floor tags this far weigh half as much as one at the bot
        self.min_samples = min_samples
        self._misfits = collections.defaultdict(lambda: collections.deque(maxlen=samples))
        self._vectors = collections.defaultdict(dict)   # tower -> tag -> (x, y, deque of (dx, dy))
        self._samples = samples

    def add(self, tower, misfit, tag=None, where=None, vector=None):
        """One floor tag seen by `tower`: misfit (m); tag, its map position and the misfit
        vector (measured - map) for the correction."""
        self._misfits[tower].append(misfit)
        if tag is not None:
            entry = self._vectors[tower].setdefault(
                tag, (where[0], where[1], collections.deque(maxlen=self._samples)))
            entry[2].append(vector)

    def correction(self, tower, x, y):
        """(dx, dy) to subtract from `tower`'s estimate at (x, y), or None (no floor tag seen)."""
        total = cx = cy = 0.0
        for tag_x, tag_y, vectors in self._vectors.get(tower, {}).values():
            if len(vectors) < self.min_samples:
                continue
            weight = 1.0 / ((tag_x - x) ** 2 + (tag_y - y) ** 2 + self.reach ** 2)
            dx, dy = np.median(np.asarray(vectors), axis=0)
            total += weight
            cx += weight * dx
            cy += weight * dy
        return (cx / total, cy / total) if total > 0.0 else None

    def settled(self, tower, tag):
        """Whether `tower` has its `samples` misfits of the floor tag (its average is full)."""
        entry = self._vectors.get(tower, {}).get(tag)
        return entry is not None and len(entry[2]) >= self._samples

    def misfit(self, tower):
        """Median misfit (m) of the tower's recent floor tags, None before the first."""
        values = self._misfits.get(tower)
        return float(np.median(values)) if values else None

    def disagrees(self, tower):
        misfit = self.misfit(tower)
        return misfit is not None and misfit > self.tolerance


class InputRejected(Exception):
    """A detection that was dropped; `reason` is a short key, the message says why."""

    def __init__(self, reason, detail):
        super().__init__(detail)
        self.reason = reason


@dataclass(frozen=True)
class LocalizerParams:
    mode: str = "full_chain"
    tag_ttl: float = 2.0              # s: older detections (image stamp vs now) are dropped
    max_future: float = 0.5           # s: stamps this far ahead of now are dropped
    mount: TagMount = param(TagMount(), key="tag_mount")   # config files: tag_mount
    upright: bool = True              # bots stand on the floor (see bot_pose)
    tag_frame: str = "apriltag"       # tag frame convention of the detections
    tag_position: str = "auto"        # upright full chain: ray_plane, pnp, or auto: ray-plane with a
                                      # pose refined from floor tags, else PnP (bench_localization_lab)
    ray_plane_min_angle_deg: float = 5.0  # rays flatter than this to the floor: PnP
    ray_plane_max_shift: float = 0.30     # m: intersections farther from PnP's: PnP
    pose_sources: tuple = POSE_SOURCES
    sigma_at_1m: float = 0.01         # m: position sigma of a clean detection 1 m away
    pose_error_gain: float = 10.0     # m^2 of variance per unit of AprilTag pose_error
    planar_tower_sigma_factor: float = 3.0  # towers known only by a yaw-only cslam pose
    unrefined_tower_sigma: float = param(0.04, low=0.0)   # m: pose error of a tower not refined
                                      # from floor tags (as calibrated), added to its estimates' sigma
    cslam_tower_height: float = 0.6   # m: optical centre height when a cslam marker has z = 0
    max_height_error: float = 0.10    # m: |footprint z| beyond this means wrong input
    max_tilt_deg: float = 45.0        # upright false: tag normal this far from vertical is dropped
    floor_tolerance: float = 0.04     # m: median floor-tag misfit beyond this = tower pose is off
    floor_correction: bool = True     # towers without a refined pose: subtract the misfit of
                                      # the floor tags around a bot
    tower_refinement: TowerRefinementParams = TowerRefinementParams()
    floor_tag_period: float = param(0.0, low=0.0)   # s: at most one detection of a floor tag per
                                      # tower in this much image time is used (the rest only counted)
    floor_tag_settled_period: float = param(0.0, low=0.0)   # s: the same once the tower's average
                                      # of the tag is full (tower_refinement samples, FloorCheck's):
                                      # the one used stands for the frames skipped
    floor_tag_weight: int = param(1, low=1)   # tower frames each floor-tag detection stands for:
                                      # 1 as a detector reports them; N when only every Nth frame
                                      # carries them (the simulated lab's fast mode)
    estimator: str = "kalman"         # kalman (estimator) | fusion (windowed fusion)
    kalman: EstimatorParams = EstimatorParams()
    fusion: FusionParams = FusionParams()

    def __post_init__(self):
        if self.estimator not in ESTIMATORS:
            raise ValueError("estimator must be one of %s, got %r" % (ESTIMATORS, self.estimator))
        if self.mode not in MODES:
            raise ValueError("mode must be one of %s, got %r" % (MODES, self.mode))
        if self.tag_frame not in TAG_FRAMES:
            raise ValueError("tag_frame must be one of %s, got %r" % (TAG_FRAMES, self.tag_frame))
        if self.tag_position not in TAG_POSITIONS:
            raise ValueError("tag_position must be one of %s, got %r"
                             % (TAG_POSITIONS, self.tag_position))
        if not (0.0 <= self.ray_plane_min_angle_deg < 90.0 and self.ray_plane_max_shift > 0.0):
            raise ValueError("ray_plane_min_angle_deg must be in [0, 90) and "
                             "ray_plane_max_shift > 0, got %r and %r"
                             % (self.ray_plane_min_angle_deg, self.ray_plane_max_shift))
        unknown = [s for s in self.pose_sources if s not in POSE_SOURCES]
        if unknown or not self.pose_sources:
            raise ValueError("pose_sources must be a non-empty list of %s, got %r"
                             % (POSE_SOURCES, list(self.pose_sources)))


class RecentDetections:
    """The (tower, image stamp, tag) keys seen within `window` seconds, oldest first.

    Bounded memory: keys whose stamp is older than now - window are forgotten (a copy
    that late is stale anyway), and at most `capacity` keys are kept. A clock that goes
    back (a looped bag, a restarted simulation) forgets everything: the same stamps
    are then new images.
    """

    def __init__(self, window, capacity=100000):
        self.window = window
        self.capacity = capacity
        self._stamps = collections.OrderedDict()   # key -> image stamp, in arrival order
        self._now = -math.inf

    def __len__(self):
        return len(self._stamps)

    def seen_before(self, key, stamp, now):
        """Whether `key` was seen within the window; remembers it if not."""
        if now < self._now:
            self._stamps.clear()
        self._now = now
        oldest = now - self.window
        while self._stamps and (len(self._stamps) >= self.capacity
                                or next(iter(self._stamps.values())) < oldest):
            self._stamps.popitem(last=False)
        if key in self._stamps:
            return True
        self._stamps[key] = stamp
        return False


@dataclass(frozen=True)
class TowerPose:
    map_from_camera: np.ndarray = field(compare=False)
    source: str                       # tf, config or cslam
    planar: tuple                     # (x, y, psi): the 2019 planar pose, psi = image-right heading
    six_dof: bool = True              # False: only x, y, psi are known (yaw-only cslam marker)


@dataclass(frozen=True)
class Result:
    """Outcome of one detection: the tower's own estimate and the fused output (or None)."""

    estimate: TowerEstimate
    fused: object            # BotState (kalman) or FusedEstimate (fusion), or None
    dropped: str = None      # reason when fused is None


class Localizer:
    def __init__(self, params=LocalizerParams(), tag_mapping=None, offsets=None, floor_tags=()):
        """floor_tags: CityMap.floor_tags (tag_id, x, y): the map's floor tags, checked
        against each tower's pose (FloorCheck) instead of being taken for bots."""
        self.params = params
        self.tag_mapping = tag_mapping or TagMapping()
        self.offsets = offsets or OffsetStore()
        self.fusion = (StateEstimator(params.kalman, heading_sigma) if params.estimator == "kalman"
                       else Fusion(params.fusion))
        self.measurement = None
        self.floor_tags = {int(t["tag_id"]): (float(t["x"]), float(t["y"])) for t in floor_tags}
        self.floor_check = FloorCheck(params.floor_tolerance)
        self.refinement = (TowerRefinement(floor_tags, params.tower_refinement)
                           if params.tower_refinement.enabled and params.mode == "full_chain"
                           else None)
        self.recent = RecentDetections(params.tag_ttl)
        self._ray_plane = RayPlaneGuard(params.ray_plane_min_angle_deg,
                                        params.ray_plane_max_shift)
        self._poses = {}          # tower -> {source: TowerPose}
        self._refined_used = {}   # (tower, bot) -> whether its last estimate had a refined pose
        self._floor_used = {}     # (tower, floor tag) -> [image stamp of the last one used,
                                  # detections skipped since, settled]

    # ------------------------------------------------------------------ tower poses

    def set_tower_pose(self, tower, source, map_from_camera):
        """A 6-DoF tower pose (source 'tf' or 'config'): map <- camera_optical."""
        transform = np.asarray(map_from_camera, dtype=float)
        planar = (transform[0, 3], transform[1, 3], yaw_of(transform[:3, :3]))
        self._poses.setdefault(tower, {})[source] = TowerPose(transform, source, planar)

    def set_planar_tower_pose(self, tower, x, y, z, psi):
        """A yaw-only tower pose (psi = heading of image right), as 2019 cslam gave it."""
        height = z if z > 0.0 else self.params.cslam_tower_height
        transform = straight_down_camera(x, y, height, psi)
        self._poses.setdefault(tower, {})["cslam"] = TowerPose(transform, "cslam", (x, y, psi),
                                                               six_dof=False)

    def set_cslam_tower_pose(self, tower, position, quaternion):
        """A tower marker of /cslam_markers; raises ValueError on a malformed orientation.

        A marker whose orientation is a camera looking down (optical axis at least 10 deg
        below the horizon) is a full camera pose; anything else (the 2019 yaw-only
        markers) gives only the planar pose.
        """
        position = np.asarray(position, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ValueError("tower position is not 3 finite numbers")
        rotation = quaternion_to_matrix(quaternion)
        if rotation[2, 2] < -math.sin(math.radians(10.0)):
            self.set_tower_pose(tower, "cslam", make_transform(rotation, position))
        else:
            self.set_planar_tower_pose(tower, position[0], position[1], position[2],
                                       yaw_of(rotation))

    def forget_tower_pose(self, tower, source):
        self._poses.get(tower, {}).pop(source, None)

    def tower_pose(self, tower):
        """The best known pose of a tower, or None."""
        known = self._poses.get(tower, {})
        for source in self.params.pose_sources:
            if source in known:
                return known[source]
        return None

    def known_towers(self):
        return sorted(t for t in self._poses if self.tower_pose(t) is not None)

    def is_calibrated(self, tower):
        return self.offsets.get(self.params.mode, tower) is not None

    def publishes(self, tower):
        """Legacy mode: only calibrated towers (2019). Full chain: every tower with a pose."""
        if self.tower_pose(tower) is None:
            return False
        return self.params.mode == "full_chain" or self.is_calibrated(tower)

    # ------------------------------------------------------------------ detections

    def process(self, frame_id, tag_id, stamp, translation, quaternion, pose_error, now):
        """One detection; returns a Result or raises InputRejected."""
        tower = tower_name(frame_id)
        if tower is None:
            raise InputRejected("unknown_tower", "frame id %r names no watchtower" % (frame_id,))
        if self.is_floor_tag(tag_id):
            self.floor_tag(tower, int(tag_id), stamp, translation, quaternion)
            raise InputRejected("floor_tag", "floor tag %s from %s" % (tag_id, tower))
        vehicle = self.tag_mapping.vehicle_for(tag_id)
        bot = vehicle.number if vehicle else None
        if bot is None:
            raise InputRejected("unknown_tag", "tag %s from %s is not a bot tag (%s)"
                                % (tag_id, tower, self.tag_mapping.source))
        if not math.isfinite(stamp):
            raise InputRejected("bad_transform", "non-finite stamp from %s" % tower)
        age = now - stamp
        if age > self.params.tag_ttl:
            raise InputRejected("stale", "tag %d from %s is %.2f s old (tag_ttl %.2f s)"
                                % (tag_id, tower, age, self.params.tag_ttl))
        if -age > self.params.max_future:
            raise InputRejected("future", "tag %d from %s is stamped %.2f s in the future"
                                % (tag_id, tower, -age))
        finite = all(math.isfinite(v) for v in quaternion)
        if finite and math.sqrt(sum(v * v for v in quaternion)) < 1e-6:
            raise InputRejected("zero_quaternion", "tag %d from %s has a zero quaternion"
                                % (tag_id, tower))
        if finite:
            try:
                validate.unit_quaternion(*quaternion)
            except validate.Rejected as rejection:
                raise InputRejected(rejection.reason, "tag %d from %s: %s"
                                    % (tag_id, tower, rejection))
        try:
            camera_from_tag = transform_from_translation_quaternion(translation, quaternion)
        except ValueError as error:
            raise InputRejected("bad_transform", "tag %d from %s: %s" % (tag_id, tower, error))
        if camera_from_tag[2, 3] <= 0.0:
            raise InputRejected("bad_transform", "tag %d from %s is behind the camera (z = %.3f)"
                                % (tag_id, tower, camera_from_tag[2, 3]))
        if self.recent.seen_before((tower, stamp, tag_id), stamp, now):
            raise InputRejected("duplicate", "tag %d from %s at %.3f was already processed"
                                % (tag_id, tower, stamp))
        if self.params.tag_frame == "apriltag_ros":
            camera_from_tag = camera_from_tag @ APRILTAG_ROS_TO_LIBRARY
        pose = self.tower_pose(tower)
        if pose is None:
            raise InputRejected("no_tower_pose", "no pose known for %s (sources: %s)"
                                % (tower, ", ".join(self.params.pose_sources)))
        refined = (self.refinement.pose(tower, pose.map_from_camera)
                   if self.refinement is not None and pose.six_dof else None)
        ray_plane = self.params.tag_position == "ray_plane" or (
            self.params.tag_position == "auto" and refined is not None)
        floor = self._floor_pose(tower, pose, camera_from_tag, vehicle.tag_mount(self.params.mount),
                                 pose.map_from_camera if refined is None else refined, ray_plane)
        key = (tower, bot)
        if self._refined_used.get(key, refined is not None) != (refined is not None) \
                and hasattr(self.fusion, "forget_offset"):
            self.fusion.forget_offset(bot, tower)     # PnP on the calibrated pose -> ray-plane
        self._refined_used[key] = refined is not None
        distance = math.sqrt(sum(float(v) * float(v) for v in translation))
        x, y = floor.x, floor.y
        correction = (self.floor_check.correction(tower, x, y)
                      if refined is None and self.params.floor_correction
                      and self.params.mode == "full_chain" else None)
        if correction is not None:
            x, y = x - correction[0], y - correction[1]
        estimate = TowerEstimate(bot, tower, stamp, x, y, floor.heading,
                                 self._sigma(pose, distance, pose_error, refined is not None),
                                 refined is None or self.refinement.fit_settled(tower))
        if self.measurement is not None and (tower, bot) == (self.measurement.tower,
                                                             self.measurement.bot):
            self.measurement.add_estimate(stamp, estimate.x, estimate.y, estimate.heading)
        if not self.publishes(tower):
            return Result(estimate, None, "uncalibrated")
        offset = self.offsets.get(self.params.mode, tower)
        if offset is not None:
            x, y, heading = offset.apply(estimate.x, estimate.y, estimate.heading)
            estimate = TowerEstimate(bot, tower, stamp, x, y, heading, estimate.sigma,
                                     estimate.settled)
        fused, reason = self.fusion.add(estimate)
        return Result(estimate, fused, reason)

    def is_floor_tag(self, tag_id):
        """A map floor tag or one of Duckietown's floor tag range: never a bot."""
        return int(tag_id) in self.floor_tags or int(tag_id) in FLOOR_TAG_RANGE

    def floor_tag(self, tower, tag_id, stamp, translation, quaternion):
        """A floor tag detection of `tower` (is_floor_tag): checked and used, or only counted.

        The floor does not move and the stream is mostly floor tags: at most one per
        floor_tag_period is used, and once the tower's average of the tag is full, one per
        floor_tag_settled_period, standing for the frames skipped (a skipped one costs this
        look-up), each of them for floor_tag_weight frames. Returns whether it was used."""
        key = (tower, tag_id)
        used = self._floor_used.get(key)
        # Older than the last one used (a frame delivered out of order) counts as within the period.
        if used is not None and stamp < used[0] + self._floor_period(used, tower, tag_id):
            used[1] += 1
            return False
        weight = (1 if used is None else used[1] + 1) * self.params.floor_tag_weight
        self._floor_used[key] = [stamp, 0, used is not None and used[2]]
        self._check_floor_tag(tower, tag_id, stamp, translation, quaternion, weight)
        return True

    def _floor_period(self, used, tower, tag_id):
        period, settled_period = self.params.floor_tag_period, self.params.floor_tag_settled_period
        if settled_period <= period:
            return period
        if not used[2]:
            used[2] = (self.floor_check.settled(tower, tag_id)
                       and (self.refinement is None or self.refinement.settled(tower, tag_id)))
        return settled_period if used[2] else period

    def _check_floor_tag(self, tower, tag_id, stamp, translation, quaternion, weight=1):
        """A map floor tag as `tower` sees it: its corners refine the tower's pose (standing for
        `weight` frames); its misfit against the configured pose checks that pose and corrects
        the bot estimates of a tower not refined, so it is measured as those are (ray-plane only
        with tag_position ray_plane: auto puts bots by PnP on such a tower)."""
        where = self.floor_tags.get(tag_id)
        if where is None or not math.isfinite(stamp):
            return
        try:
            camera_from_tag = transform_from_translation_quaternion(translation, quaternion)
        except ValueError:
            return
        if not camera_from_tag[2, 3] > 0.0:
            return
        if self.params.tag_frame == "apriltag_ros":
            camera_from_tag = camera_from_tag @ APRILTAG_ROS_TO_LIBRARY
        if self.refinement is not None:
            self.refinement.add(tower, tag_id, camera_from_tag, stamp, weight)
        pose = self.tower_pose(tower)
        if pose is None or not pose.six_dof:
            return
        point = None
        if self.params.tag_position == "ray_plane":
            point = ray_plane_tag_position(pose.map_from_camera, camera_from_tag, 0.0,
                                           self._ray_plane)
        if point is None:
            point = (pose.map_from_camera @ camera_from_tag)[:3, 3]
        vector = (point[0] - where[0], point[1] - where[1])
        self.floor_check.add(tower, math.hypot(*vector), tag_id, where, vector)

    def _floor_pose(self, tower, pose, camera_from_tag, mount, map_from_camera, ray_plane):
        if self.params.mode == "legacy":
            return legacy_pose(*pose.planar, camera_from_tag, math.radians(mount.yaw_deg))
        # A yaw-only cslam tower's stand-in camera has a guessed height: its rays mean nothing.
        ray_plane = self._ray_plane if ray_plane and pose.six_dof else None
        floor = full_chain_pose(map_from_camera, camera_from_tag, mount,
                                self.params.upright, ray_plane)
        if not faces_camera(map_from_camera, camera_from_tag):
            raise InputRejected("implausible", "%s sees a bot tag's back: wrong tag frame "
                                "convention (~tag_frame %s)?" % (tower, self.params.tag_frame))
        if not self.params.upright and floor.tilt > math.radians(self.params.max_tilt_deg):
            raise InputRejected("tilted", "%s: bot tag pose tilted %.0f deg from level, the "
                                "other pose of a small tag's ambiguity (upright: true resolves it)"
                                % (tower, math.degrees(floor.tilt)))
        if pose.six_dof and abs(floor.z) > self.params.max_height_error:
            raise InputRejected("implausible", "%s puts a bot footprint %.2f m off the floor: "
                                "wrong tower pose or tag mount?" % (tower, floor.z))
        return floor

    def _sigma(self, pose, distance, pose_error, refined):
        variance = (self.params.sigma_at_1m * distance) ** 2
        if not refined and self.params.mode == "full_chain":
            variance += self.params.unrefined_tower_sigma ** 2
        if math.isfinite(pose_error) and pose_error > 0.0:
            variance += self.params.pose_error_gain * pose_error
        sigma = math.sqrt(variance) if variance > 0.0 else 1e-4
        return sigma * (1.0 if pose.six_dof else self.params.planar_tower_sigma_factor)

    # ------------------------------------------------------------------ offset calibration

    def start_measurement(self, tower, bot, match_window=0.25):
        self.measurement = OffsetMeasurement(tower, bot, match_window)

    def add_reference(self, bot, stamp, x, y, heading):
        """A cslam pose of a bot; feeds the running measurement when it is that bot."""
        if self.measurement is not None and bot == self.measurement.bot:
            return self.measurement.add_reference(stamp, x, y, heading)
        return False

    def commit_measurement(self):
        """Store the running measurement's offset (None when it had no pair) and stop it."""
        measurement, self.measurement = self.measurement, None
        if measurement is None:
            return None
        offset = measurement.offset()
        if offset is not None:
            self.offsets.set(self.params.mode, measurement.tower, offset)
        return offset
