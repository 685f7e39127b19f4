"""Each tower's pose refined online from the floor tags it sees.

A calibration leaves a tower a couple of centimetres and about a degree off; every bot
estimate of that tower then carries the same bias, and two towers seeing one bot
disagree by it (bench_localization_lab: 1.8 cm median with the misfit interpolation of
FloorCheck, 0.15 cm with exact poses). The map's floor tags, most of a lab's detection
stream, pin the pose down: the corners of each floor tag, reprojected from its detected
pose, are averaged per tag over the recent frames (the floor does not move, so the
pixel noise averages out; the corner bearings are the same for both poses of AprilTag's
ambiguity), and one PnP of every corner against the tags' map poses gives the camera
pose (the method of scripts/calibrate_towers, here run on the live stream). The fit is
redone at most once per `period` of image time; a fit that lands farther than
`max_shift` / `max_angle_deg` from the configured pose or leaves corners off by more
than `max_rms` is not used (wrong map, tags moved), and the configured pose stays.
"""
import math
from dataclasses import dataclass

import numpy as np

from city_rescue.cameras.camera_render import TAG_BLACK_SIZE, floor_tag_transform, tag_corners
from city_rescue.cameras.tower_calibration import solve_camera_pose
from city_rescue.common.pose_math import invert_transform


@dataclass(frozen=True)
class TowerRefinementParams:
    enabled: bool = True          # false: bots are localized with the configured tower poses
    min_tags: int = 2             # floor tags a tower must see (each seen min_samples times)
    min_samples: int = 5          # frames per tag before its averaged corners are used
    samples: int = 300            # frames per tag averaged (at 15-20 Hz: 15-20 s;
                                  # older ones fade, so a bumped tower is followed)
    period: float = 0.5           # s of image time between two fits of a tower
    max_shift: float = 0.30       # m: a fit farther from the configured pose is not used ...
    max_angle_deg: float = 15.0   # ... nor one rotated more than this from it
    max_rms: float = 0.004        # normalised image units (about 2 px): a worse fit is not used
    settled_samples: int = 40     # frames of each tag a fit must average to be settled (its first
                                  # fits are up to ~2 cm off at a bot's tag height)
    tag_size: float = TAG_BLACK_SIZE   # m, black-square edge of the floor tags

    def __post_init__(self):
        if self.min_tags < 1 or self.min_samples < 1 or self.samples < self.min_samples \
                or self.settled_samples < 1:
            raise ValueError("tower_refinement: need min_tags >= 1, samples >= min_samples >= 1 "
                             "and settled_samples >= 1")
        numbers = (self.period, self.max_shift, self.max_angle_deg, self.max_rms, self.tag_size)
        if not all(math.isfinite(v) and v > 0.0 for v in numbers):
            raise ValueError("tower_refinement: period, max_shift, max_angle_deg, max_rms and "
                             "tag_size must be finite and > 0")


class _TagCorners:
    """Running mean of one floor tag's corners in one tower's image (normalised units)."""

    __slots__ = ("mean", "count")

    def __init__(self, corners, count=1):
        self.mean, self.count = corners, count

    def add(self, corners, samples, weight=1):
        """weight: how many frames this detection stands for (the localizer thins a settled
        tag's detections), so the average spans the same image time."""
        self.count = min(self.count + weight, samples)
        self.mean = self.mean + (corners - self.mean) * weight / self.count


class TowerRefinement:
    """Refined map <- camera poses of the towers, from floor-tag detections."""

    def __init__(self, floor_tags, params=TowerRefinementParams()):
        """floor_tags: CityMap.floor_tags (dicts with tag_id, x, y, theta_deg)."""
        self.params = params
        self._corners_tag = tag_corners(params.tag_size)
        self._map_corners = {}
        for tag in floor_tags:
            map_from_tag = floor_tag_transform(float(tag["x"]), float(tag["y"]),
                                               float(tag.get("theta_deg", 0.0)))
            self._map_corners[int(tag["tag_id"])] = (self._corners_tag @ map_from_tag[:3, :3].T
                                                     + map_from_tag[:3, 3])
        self._seen = {}        # tower -> {tag: _TagCorners}
        self._fitted = {}      # tower -> (stamp of the fit, map_from_camera or None, rms)
        self._due = {}         # tower -> stamp after which it is fitted again
        self._checked = {}     # tower -> (fit, configured pose, pose() answer): checked once per fit

    def knows(self, tag_id):
        return tag_id in self._map_corners

    def settled(self, tower, tag_id):
        """Whether `tower`'s running average of the floor tag is full (`samples` frames)."""
        entry = self._seen.get(tower, {}).get(tag_id)
        return entry is not None and entry.count >= self.params.samples

    def add(self, tower, tag_id, camera_from_tag, stamp, weight=1):
        """One detection of a map floor tag (camera_from_tag 4x4, AprilTag library frame),
        standing for `weight` frames of it."""
        corners = self._corners_tag @ camera_from_tag[:3, :3].T + camera_from_tag[:3, 3]
        if corners[:, 2].min() <= 0.0:
            return
        normalized = corners[:, :2] / corners[:, 2:3]
        tags = self._seen.setdefault(tower, {})
        entry = tags.get(tag_id)
        if entry is None:
            tags[tag_id] = _TagCorners(normalized, min(weight, self.params.samples))
        else:
            entry.add(normalized, self.params.samples, weight)
        if stamp >= self._due.get(tower, -math.inf):
            self._fit(tower, stamp)

    def pose(self, tower, configured):
        """The refined map <- camera of `tower`, or None (not enough floor tags, or a fit not
        plausible against `configured`, the 4x4 pose it would otherwise be localized with)."""
        fitted = self._fitted.get(tower)
        if fitted is None or fitted[1] is None:
            return None
        checked = self._checked.get(tower)
        if checked is not None and checked[0] is fitted and checked[1] is configured:
            return checked[2]
        refined = fitted[1]
        shift = float(np.linalg.norm(refined[:3, 3] - configured[:3, 3]))
        cosine = (np.trace(refined[:3, :3].T @ configured[:3, :3]) - 1.0) / 2.0
        angle = math.degrees(math.acos(max(-1.0, min(1.0, cosine))))
        plausible = shift <= self.params.max_shift and angle <= self.params.max_angle_deg
        self._checked[tower] = (fitted, configured, refined if plausible else None)
        return self._checked[tower][2]

    def fit_settled(self, tower):
        """Whether the tower's last fit averaged settled_samples frames of every tag it used."""
        fitted = self._fitted.get(tower)
        return fitted is not None and fitted[4] >= self.params.settled_samples

    def fit_summary(self, tower):
        """(tags used, rms) of the last fit of `tower`, or None."""
        fitted = self._fitted.get(tower)
        return None if fitted is None else (fitted[3], fitted[2])

    def _fit(self, tower, stamp):
        p = self.params
        usable = [(tag, entry) for tag, entry in sorted(self._seen[tower].items())
                  if entry.count >= p.min_samples]
        if len(usable) < p.min_tags:
            return
        self._due[tower] = stamp + p.period
        objects = np.vstack([self._map_corners[tag] for tag, _ in usable])
        images = np.vstack([entry.mean for _, entry in usable])
        camera_from_map, rms = solve_camera_pose(objects, images)
        refined = None
        if camera_from_map is not None and rms <= p.max_rms:
            refined = invert_transform(camera_from_map)
        self._fitted[tower] = (stamp, refined, rms, len(usable),
                               min(entry.count for _, entry in usable))
