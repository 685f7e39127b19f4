"""Watchtower configuration: where each tower camera is, how it is pointed, what it sees.

One YAML file per lab (`config/watchtowers/<map_name>.yaml`, format: docs/watchtowers.md)
gives every tower's optical centre in the map frame, its viewing yaw, its pitch below
horizontal and its roll, plus the camera intrinsics (defaults for all towers, optional
per-tower overrides). Localization, the simulator and the camera pipeline all read it
through this module so the geometry is defined once:

    optical z (viewing direction) = (cos p cos y, cos p sin y, -sin p)
    optical x (image right)       = (sin y, -cos y, 0) rotated by roll about optical z
    optical y (image down)        = z x x
"""
import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np
import yaml

from city_rescue.common.naming import tower_name, tower_number
from city_rescue.common.pose_math import invert_transform, make_transform
from city_rescue.common.errors import FileProblem

OPTICAL_FRAME_FORMAT = "{tower}/camera_optical_frame"
_TOP_LEVEL_KEYS = {"map", "camera", "towers", "description", "calibration"}
_TOWER_KEYS = {"position", "yaw_deg", "pitch_deg", "roll_deg", "camera", "calibration"}
_CAMERA_KEYS = {"width", "height", "K", "D"}


class WatchtowerConfigError(FileProblem):
    """A watchtower file that cannot be used."""


@dataclass(frozen=True)
class CameraModel:
    """Pinhole camera with plumb_bob distortion (OpenCV k1, k2, p1, p2, k3)."""

    width: int
    height: int
    K: tuple  # 9 numbers, row-major 3x3
    D: tuple  # 5 numbers

    @property
    def matrix(self):
        """3x3 intrinsic matrix K as numpy array."""
        return np.array(self.K, dtype=float).reshape(3, 3)

    @property
    def distortion(self):
        return np.array(self.D, dtype=float)

    def scaled(self, width, height):
        """The same camera at another resolution: K scales with the image size ratio."""
        sx, sy = float(width) / self.width, float(height) / self.height
        k = self.matrix
        k[0, :] *= sx
        k[1, :] *= sy
        k[2, :] = [0.0, 0.0, 1.0]
        return replace(self, width=int(width), height=int(height), K=tuple(k.ravel().tolist()))

    def project(self, points_camera):
        """Pixels (N, 2) of camera-frame points (N, 3) and a mask of points in the image.

        A point counts as in the image when it is in front of the camera, inside the
        radius where the distortion polynomial is still monotonic (beyond it the
        model folds points from behind the lens edge back into the image), and its
        pixel lies within [0, width) x [0, height).
        """
        points = np.atleast_2d(np.asarray(points_camera, dtype=float))
        depth = points[:, 2]
        in_front = depth > 1e-6
        safe_depth = np.where(in_front, depth, 1.0)
        a = points[:, 0] / safe_depth
        b = points[:, 1] / safe_depth
        r2 = a * a + b * b
        k1, k2, p1, p2, k3 = self.distortion
        radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2
        xd = a * radial + 2.0 * p1 * a * b + p2 * (r2 + 2.0 * a * a)
        yd = b * radial + p1 * (r2 + 2.0 * b * b) + 2.0 * p2 * a * b
        k = self.matrix
        u = k[0, 0] * xd + k[0, 1] * yd + k[0, 2]
        v = k[1, 1] * yd + k[1, 2]
        pixels = np.stack([u, v], axis=1)
        inside = (u >= 0.0) & (u < self.width) & (v >= 0.0) & (v < self.height)
        visible = in_front & (r2 < self.monotonic_radius ** 2) & inside
        return pixels, visible

    @functools.cached_property
    def monotonic_radius(self):
        """Largest undistorted normalised radius up to which the radial model is monotonic."""
        k1, k2, _, _, k3 = self.distortion
        r = np.linspace(0.0, 5.0, 5001)
        r2 = r * r
        distorted = r * (1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2)
        falling = np.nonzero(np.diff(distorted) <= 0.0)[0]
        return float(r[falling[0]]) if len(falling) else float(r[-1])


DEFAULT_CAMERA = CameraModel(
    width=640,
    height=480,
    K=(339.45, 0.0, 313.12, 0.0, 338.12, 232.28, 0.0, 0.0, 1.0),
    D=(-0.2862, 0.0602, 0.00135, 0.00195, 0.0),
)


def camera_rotation(yaw_deg, pitch_deg, roll_deg=0.0):
    """Rotation map <- camera_optical (columns: optical x, y, z in map coordinates)."""
    yaw, pitch, roll = (math.radians(a) for a in (yaw_deg, pitch_deg, roll_deg))
    z_axis = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw),
                       -math.sin(pitch)])
    x_level = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    y_level = np.cross(z_axis, x_level)
    x_axis = math.cos(roll) * x_level + math.sin(roll) * y_level
    y_axis = np.cross(z_axis, x_axis)
    return np.column_stack([x_axis, y_axis, z_axis])


def camera_transform(position, yaw_deg, pitch_deg, roll_deg=0.0):
    """4x4 transform map <- camera_optical of a tower (position = optical centre, m)."""
    return make_transform(camera_rotation(yaw_deg, pitch_deg, roll_deg),
                          np.asarray(position, dtype=float))


def extrinsics_from_transform(map_from_camera):
    """Inverse of camera_transform: (position, yaw_deg, pitch_deg, roll_deg).

    For a camera looking straight down (pitch 90 deg) yaw and roll are the same
    rotation; the roll is then reported as 0 and the yaw carries it.
    """
    transform = np.asarray(map_from_camera, dtype=float)
    rotation = transform[:3, :3]
    x_axis, z_axis = rotation[:, 0], rotation[:, 2]
    pitch = math.asin(max(-1.0, min(1.0, -z_axis[2])))
    horizontal = math.hypot(z_axis[0], z_axis[1])
    if horizontal > 1e-9:
        yaw = math.atan2(z_axis[1], z_axis[0])
        x_level = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
        y_level = np.cross(z_axis, x_level)
        roll = math.atan2(float(x_axis @ y_level), float(x_axis @ x_level))
    else:
        yaw = math.atan2(x_axis[0], -x_axis[1])
        roll = 0.0
    return (transform[:3, 3].copy(), math.degrees(yaw), math.degrees(pitch), math.degrees(roll))


def planar_yaw_of(map_from_camera):
    """Degrees: floor heading of a camera's optical x axis (the cslam tower yaw)."""
    rotation = np.asarray(map_from_camera, dtype=float)[:3, :3]
    return math.degrees(math.atan2(rotation[1, 0], rotation[0, 0]))


@dataclass(frozen=True)
class Watchtower:
    """One tower: its hostname, extrinsics (map frame) and camera."""

    name: str
    position: tuple  # optical centre (x, y, z) in the map frame, m
    yaw_deg: float
    pitch_deg: float
    roll_deg: float = 0.0
    camera: CameraModel = DEFAULT_CAMERA
    _map_from_camera: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "position", tuple(float(v) for v in self.position))
        object.__setattr__(self, "_map_from_camera", camera_transform(
            self.position, self.yaw_deg, self.pitch_deg, self.roll_deg))

    @classmethod
    def from_transform(cls, name, map_from_camera, camera=DEFAULT_CAMERA):
        """A tower whose extrinsics are given as a map <- camera_optical transform."""
        position, yaw_deg, pitch_deg, roll_deg = extrinsics_from_transform(map_from_camera)
        return cls(name, tuple(position.tolist()), yaw_deg, pitch_deg, roll_deg, camera)

    @property
    def number(self):
        """Tower number from the hostname: watchtower05 -> 5, watchtower101 -> 101."""
        return tower_number(self.name)

    @property
    def optical_frame(self):
        """TF frame of the camera, e.g. 'watchtower101/camera_optical_frame'."""
        return OPTICAL_FRAME_FORMAT.format(tower=self.name)

    @property
    def map_from_camera(self):
        """4x4 transform map <- camera_optical (a copy: callers may modify it)."""
        return self._map_from_camera.copy()

    @property
    def camera_from_map(self):
        """4x4 transform camera_optical <- map."""
        return invert_transform(self._map_from_camera)

    def to_camera(self, points_map):
        """Map-frame points (N, 3) expressed in the camera optical frame."""
        points = np.atleast_2d(np.asarray(points_map, dtype=float))
        transform = self.camera_from_map
        return points @ transform[:3, :3].T + transform[:3, 3]

    def project(self, points_map):
        """Pixels (N, 2) of map-frame points and the mask of those inside the image."""
        return self.camera.project(self.to_camera(points_map))

    def sees(self, points_map, margin_px=0.0):
        """Mask of map-frame points imaged at least `margin_px` inside the image border.

        A margin of about 40 px at 640 x 480 keeps a whole bot tag in the image.
        """
        pixels, visible = self.project(points_map)
        width, height = self.camera.width, self.camera.height
        return (visible & (pixels[:, 0] >= margin_px) & (pixels[:, 0] < width - margin_px)
                & (pixels[:, 1] >= margin_px) & (pixels[:, 1] < height - margin_px))

    @property
    def planar_yaw_deg(self):
        """Floor heading of the optical x axis (image right), yaw_deg - 90 without roll.

        This is the yaw-only tower orientation cslam put on /cslam_markers and the one
        the 2019 planar recipe expects (see planar_yaw_of).
        """
        return planar_yaw_of(self._map_from_camera)

    def to_dict(self, default_camera=DEFAULT_CAMERA):
        """YAML-ready entry (without the name); camera only when it differs from the default."""
        entry = {
            "position": [round(float(v), 6) for v in self.position],
            "yaw_deg": round(float(self.yaw_deg), 6),
            "pitch_deg": round(float(self.pitch_deg), 6),
            "roll_deg": round(float(self.roll_deg), 6),
        }
        if self.camera != default_camera:
            entry["camera"] = _camera_to_dict(self.camera)
        return entry


@dataclass(frozen=True)
class WatchtowerConfig:
    """All towers of one lab, in file order."""

    map_name: str
    towers: tuple  # of Watchtower
    camera: CameraModel = DEFAULT_CAMERA
    source: str = "<memory>"

    @property
    def names(self):
        return [tower.name for tower in self.towers]

    def get(self, name):
        """The tower called `name` (any frame id naming it works), or None."""
        wanted = tower_name(name)
        for tower in self.towers:
            if tower.name == wanted:
                return tower
        return None

    def by_number(self, number):
        """The tower with this number (5 finds watchtower05, 101 finds watchtower101), or None."""
        for tower in self.towers:
            if tower.number == int(number):
                return tower
        return None

    def __iter__(self):
        return iter(self.towers)

    def __len__(self):
        return len(self.towers)

    def to_dict(self):
        return {
            "map": self.map_name,
            "camera": _camera_to_dict(self.camera),
            "towers": {tower.name: tower.to_dict(self.camera) for tower in self.towers},
        }


def load_watchtowers(path):
    """Read and validate a watchtower file; raises WatchtowerConfigError naming the file."""
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise WatchtowerConfigError(path, "cannot read: %s" % error.strerror)
    except yaml.YAMLError as error:
        raise WatchtowerConfigError(path, "not valid YAML: %s" % error)
    return parse_watchtowers(data, source=str(path))


def save_watchtowers(config, path):
    """Write a config in the format load_watchtowers reads (for calibration tools)."""
    with open(path, "w") as stream:
        yaml.safe_dump(config.to_dict(), stream, default_flow_style=None, sort_keys=False)


def parse_watchtowers(data, source="<memory>"):
    """Validate already-loaded YAML data (dict) into a WatchtowerConfig."""
    if not isinstance(data, dict):
        raise WatchtowerConfigError(source, "top level must be a mapping with 'map' and 'towers'")
    _reject_unknown(source, "top level", data, _TOP_LEVEL_KEYS)
    map_name = data.get("map")
    if not isinstance(map_name, str) or not map_name:
        raise WatchtowerConfigError(source, "'map' must be the map name, e.g. ethz_amod_lab_k31")
    default_camera = _parse_camera(source, "camera", data.get("camera") or {}, DEFAULT_CAMERA)
    towers_data = data.get("towers")
    if not isinstance(towers_data, dict) or not towers_data:
        raise WatchtowerConfigError(source, "'towers' must be a non-empty mapping name -> tower")
    towers = tuple(_parse_tower(source, name, entry, default_camera)
                   for name, entry in towers_data.items())
    numbers = [tower.number for tower in towers]
    duplicates = sorted({n for n in numbers if numbers.count(n) > 1})
    if duplicates:
        raise WatchtowerConfigError(source, "tower numbers used twice: %s" % duplicates)
    return WatchtowerConfig(map_name, towers, default_camera, source)


def _parse_tower(source, name, entry, default_camera):
    where = "tower %r" % (name,)
    if not isinstance(name, str) or tower_name(name) != name:
        raise WatchtowerConfigError(source, "%s: name must look like watchtower05 or "
                                            "watchtower101" % where)
    if not isinstance(entry, dict):
        raise WatchtowerConfigError(source, "%s: must be a mapping" % where)
    _reject_unknown(source, where, entry, _TOWER_KEYS)
    position = _numbers(source, "%s: position" % where, entry.get("position"), (3,))
    yaw_deg = _number(source, "%s: yaw_deg" % where, entry.get("yaw_deg"))
    pitch_deg = _number(source, "%s: pitch_deg" % where, entry.get("pitch_deg"))
    roll_deg = _number(source, "%s: roll_deg" % where, entry.get("roll_deg", 0.0))
    if not -90.0 <= pitch_deg <= 90.0:
        raise WatchtowerConfigError(source, "%s: pitch_deg must be in [-90, 90] (degrees below "
                                            "horizontal), got %s" % (where, pitch_deg))
    camera = _parse_camera(source, "%s: camera" % where, entry.get("camera") or {},
                           default_camera)
    return Watchtower(name, tuple(position), yaw_deg, pitch_deg, roll_deg, camera)


def _parse_camera(source, where, entry, base):
    """Camera from a (partial) mapping; missing keys come from `base`.

    Giving only width/height scales the base K to that resolution.
    """
    if not isinstance(entry, dict):
        raise WatchtowerConfigError(source, "%s: must be a mapping" % where)
    _reject_unknown(source, where, entry, _CAMERA_KEYS)
    width = int(_number(source, "%s: width" % where, entry.get("width", base.width)))
    height = int(_number(source, "%s: height" % where, entry.get("height", base.height)))
    if width <= 0 or height <= 0:
        raise WatchtowerConfigError(source, "%s: width and height must be positive" % where)
    camera = base.scaled(width, height) if "K" not in entry else base
    if "K" in entry:
        k = _numbers(source, "%s: K" % where, entry["K"], (9,))
        if k[0] <= 0 or k[4] <= 0 or k[8] != 1.0:
            raise WatchtowerConfigError(source, "%s: K needs fx, fy > 0 and K[8] = 1" % where)
        camera = replace(camera, width=width, height=height, K=tuple(k))
    if "D" in entry:
        d = _numbers(source, "%s: D" % where, entry["D"], (4, 5))
        camera = replace(camera, D=tuple(d) + (0.0,) * (5 - len(d)))
    return camera


def _camera_to_dict(camera):
    return {"width": camera.width, "height": camera.height,
            "K": [float(v) for v in camera.K], "D": [float(v) for v in camera.D]}


def _reject_unknown(source, where, entry, allowed):
    unknown = sorted(str(key) for key in entry if key not in allowed)
    if unknown:
        raise WatchtowerConfigError(source, "%s: unknown keys %s (allowed: %s)"
                                    % (where, unknown, sorted(allowed)))


def _number(source, where, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise WatchtowerConfigError(source, "%s must be a finite number, got %r" % (where, value))
    return float(value)


def _numbers(source, where, value, lengths):
    if not isinstance(value, (list, tuple)) or len(value) not in lengths:
        raise WatchtowerConfigError(source, "%s must be a list of %s numbers, got %r"
                                    % (where, " or ".join(map(str, lengths)), value))
    return [_number(source, where, v) for v in value]
