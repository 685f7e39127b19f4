"""A bot's floor pose from one tag detection: the full chain and the 2019 planar recipe.

Full chain: T_map_base = T_map_cam * T_cam_tag * T_tag_base, with T_tag_base from the
tag's mount on the bot (height 0.13 m, tag z pointing down, tag x to the bot's right by
default). With `upright` (default) the bot is taken to stand on the floor: the roof tag
is level and faces up, so its orientation is one yaw. That yaw is taken from the tag's
axes as the image shows them (the measured axes projected onto the plane normal to the
line of sight: level_tag_rotation); the position is the tag's map position minus the
mount offset turned by the heading. That equals the plain chain for a level tag and
stays right when AprilTag's IPPE returns the other of the two poses a small tag allows
(the normal mirrored about the line of sight, up to 2x the viewing angle from
vertical): both poses show the same image, hence the same projected axes. Without
`upright` such a flip moves the footprint by 0.13 m * sin(tilt) and turns the heading.

Tag position `ray_plane` (upright only): PnP's depth is its weakest output (a small far
tag's scale is a few pixels), while the direction from the camera to the tag centre is
as good as the corner pixels. Since an upright bot's tag centre is at the mount height,
the footprint is taken from where that ray meets the plane z = mount height; the
heading still comes from the chain. The direction is the PnP translation's: it needs no
camera model (towers posed by TF or cslam have none here) and is the tag centre's
projection by construction, unlike a `center` pixel computed on distorted corners.

Legacy (2019): the tower's planar pose (x, y, psi = heading of the image-right axis),
the tag's camera-frame x/y taken as floor offsets (depth ignored), heading = yaw of
R_tag^T * Rz(psi) * Rz(90 deg). Biased by 8-39 cm toward the tower for towers pitched
80-60 deg; the heading is right for a level tag.
"""
import functools
import math
from dataclasses import dataclass

import numpy as np

from city_rescue.common.angles import wrap_angle
from city_rescue.common.pose_math import (
    invert_transform, make_transform, rot_z, rotation_from_rpy, yaw_of)

# apriltag_ros tag frames are the AprilTag library's turned 180 deg about x (docs/watchtowers.md):
# camera_from_tag (library) = camera_from_tag (apriltag_ros) @ APRILTAG_ROS_TO_LIBRARY.
APRILTAG_ROS_TO_LIBRARY = make_transform(np.diag([1.0, -1.0, -1.0]))


@dataclass(frozen=True)
class TagMount:
    """Where the roof tag sits on the bot (base footprint frame: x forward, z up)."""

    x: float = 0.0
    y: float = 0.0
    height: float = 0.13
    roll_deg: float = 180.0   # tag z points down, like floor tags (Rz * Rx(180))
    pitch_deg: float = 0.0
    yaw_deg: float = -90.0    # tag x points to the bot's right, tag top forward

    @functools.cached_property
    def base_from_tag(self):
        """T_base_tag (4 x 4, read-only), computed once per mount: every detection uses it."""
        rotation = rotation_from_rpy(*(math.radians(a) for a in
                                       (self.roll_deg, self.pitch_deg, self.yaw_deg)))
        transform = make_transform(rotation, (self.x, self.y, self.height))
        transform.setflags(write=False)
        return transform

    @functools.cached_property
    def tag_from_base(self):
        transform = invert_transform(self.base_from_tag)
        transform.setflags(write=False)
        return transform

    @functools.cached_property
    def level_heading_offset(self):
        """The bot's heading minus phi for a level tag Rz(phi) Rx(180 deg): yaw_of(Rz(phi) A)
        is phi + yaw_of(A) for any A, here A = Rx(180 deg) R_tag_base."""
        level = np.diag([1.0, -1.0, -1.0]) @ self.tag_from_base[:3, :3]
        return math.atan2(level[1, 0], level[0, 0])


# Roof tag mounts of the Duckietown models, footprint = the wheel axis centre on the floor:
# the tag_mount joints of duckietown/dt-duckiebot-interface,
# packages/duckiebot_interface/urdf/duckiebot.urdf.xacro (DB1X: top plate + (0.008, 0,
# 0.051), plates at 0.042 + 0.003 + 0.034; DB21X: interaction plate + (-0.084, 0, 0),
# plates at 0.042 + 0.003 + 0.031 + 0.044; both rpy (pi, 0, -pi/2), TagMount's default).
_DB1X = TagMount(x=0.008, height=0.130)
_DB21X = TagMount(x=-0.084, height=0.120)
MOUNTS = {"DB18": _DB1X, "DB19": _DB1X, "DB21": _DB21X, "DB21M": _DB21X, "DB21J": _DB21X}


@dataclass(frozen=True)
class RayPlaneGuard:
    """When a ray-plane intersection is trusted; otherwise the PnP position is kept."""

    min_angle_deg: float = 5.0    # ray at least this steep to the plane (else ill-conditioned)
    max_shift: float = 0.30       # m: intersection at most this far from the PnP position


@dataclass(frozen=True)
class FloorPose:
    """A bot footprint pose in the map: x, y (m), heading (rad), and checks on it."""

    x: float
    y: float
    heading: float
    z: float = 0.0          # footprint height the chain gives (0 when all is consistent)
    tilt: float = 0.0       # angle of the chain's base z axis from vertical, rad
    ray_plane: bool = False  # position from the ray-plane intersection (else from PnP)


def ray_plane_tag_position(map_from_camera, camera_from_tag, height, guard=RayPlaneGuard(), ray=None):
    """Map point where the camera ray through the tag centre meets z = height, or None.

    None (keep the PnP position) when the ray is within guard.min_angle_deg of the
    plane, the plane lies behind the camera along the ray, or the point is more than
    guard.max_shift from the PnP tag position. ray: R_map_cam t_cam_tag when the caller has it.
    """
    origin = map_from_camera[:3, 3]
    if ray is None:
        ray = map_from_camera[:3, :3] @ camera_from_tag[:3, 3]
    rx, ry, rz = float(ray[0]), float(ray[1]), float(ray[2])
    length = math.sqrt(rx * rx + ry * ry + rz * rz)
    if length <= 0.0 or abs(rz) < length * math.sin(math.radians(guard.min_angle_deg)):
        return None
    scale = (height - origin[2]) / rz
    if scale <= 0.0:
        return None
    # The point is scale times the ray from the camera, the PnP tag position once the ray.
    if abs(scale - 1.0) * length > guard.max_shift:
        return None
    return origin + scale * np.array([rx, ry, rz])


def level_tag_rotation(map_from_camera, camera_from_tag):
    """R_map_tag of the level, face-down-z tag that the camera sees like the measured one.

    u, w: the measured tag x and y axes (map frame) without their component along the
    line of sight d. The level tag Rz(phi) Rx(180 deg) has axes x = (cos, sin, 0),
    y = (sin, -cos, 0); phi maximises u.x + w.y, which is exact for a level tag (the
    derivative vanishes at the true phi) and the same for both IPPE solutions.
    """
    return rot_z(_level_tag_yaw(map_from_camera[:3, :3] @ camera_from_tag[:3, :])) @ np.diag([1.0, -1.0, -1.0])


def _level_tag_yaw(axes_and_sight):
    """phi of level_tag_rotation from R_map_cam [R_cam_tag | t_cam_tag] (3 x 4: the measured
    tag's axes and the line of sight in the map frame), in plain floats (per detection)."""
    (ux, wx, _, dx), (uy, wy, _, dy), (uz, wz, _, dz) = axes_and_sight.tolist()
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    dx, dy, dz = dx / norm, dy / norm, dz / norm
    along_u, along_w = ux * dx + uy * dy + uz * dz, wx * dx + wy * dy + wz * dz
    return math.atan2((uy - along_u * dy) + (wx - along_w * dx), (ux - along_u * dx) - (wy - along_w * dy))


def faces_camera(map_from_camera, camera_from_tag):
    """Whether the tag's front (-z, library frame) faces the camera: false for a tag frame
    of the other convention (apriltag_ros), whatever IPPE chose."""
    return float(camera_from_tag[:3, 2] @ camera_from_tag[:3, 3]) > 0.0


def full_chain_pose(map_from_camera, camera_from_tag, mount, upright=True, ray_plane=None):
    """Bot footprint pose from the tower's 6-DoF pose and one tag detection.

    ray_plane: a RayPlaneGuard to take an upright bot's tag position from the ray-plane
    intersection (module docstring); None keeps the PnP position. z (the height check)
    always comes from PnP.
    """
    map_from_tag = map_from_camera @ camera_from_tag
    map_from_base = map_from_tag @ mount.tag_from_base
    rotation = map_from_base[:3, :3]
    heading = yaw_of(rotation)
    tilt = math.acos(max(-1.0, min(1.0, rotation[2, 2])))
    if not upright:
        x, y, z = map_from_base[:3, 3]
        return FloorPose(float(x), float(y), heading, float(z), tilt)
    axes_and_sight = map_from_camera[:3, :3] @ camera_from_tag[:3, :]
    heading = wrap_angle(_level_tag_yaw(axes_and_sight) + mount.level_heading_offset)
    c, s = math.cos(heading), math.sin(heading)
    z = float(map_from_tag[2, 3]) - mount.height
    tag_position = None
    if ray_plane is not None:
        tag_position = ray_plane_tag_position(map_from_camera, camera_from_tag, mount.height,
                                              ray_plane, ray=axes_and_sight[:, 3])
    used_ray_plane = tag_position is not None
    if not used_ray_plane:
        tag_position = map_from_tag[:3, 3]
    x = float(tag_position[0]) - (c * mount.x - s * mount.y)
    y = float(tag_position[1]) - (s * mount.x + c * mount.y)
    return FloorPose(x, y, heading, z, tilt, used_ray_plane)


def legacy_pose(tower_x, tower_y, tower_psi, camera_from_tag, tag_yaw=-math.pi / 2.0):
    """The 2019 planar recipe (tower_psi = floor heading of image right, rad).

    2019 added a fixed 90 deg to the heading: that is -tag_yaw for the tag mounted with
    its x axis to the bot's right (TagMount's default), the mount it implies.
    """
    tx, ty = camera_from_tag[0, 3], camera_from_tag[1, 3]
    c, s = math.cos(tower_psi), math.sin(tower_psi)
    x = tower_x + c * tx + s * ty
    y = tower_y + s * tx - c * ty
    composed = camera_from_tag[:3, :3].T @ rot_z(tower_psi) @ rot_z(-tag_yaw)
    return FloorPose(float(x), float(y), wrap_angle(yaw_of(composed)))


def straight_down_camera(x, y, z, psi):
    """6-DoF stand-in for a tower known only by its planar pose (yaw-only cslam marker).

    A camera looking straight down with image right at heading `psi`: the full chain
    then gives the 2019 recipe's floor position, plus the real depth.
    """
    return make_transform(rot_z(psi) @ np.diag([1.0, -1.0, -1.0]), (x, y, z))


def camera_from_tag_for(map_from_camera, x, y, heading, mount=TagMount()):
    """The exact tag pose a camera sees for a bot at (x, y, heading): the inverse chain.

    Ground truth for simulators, tests and benchmarks (tag frame: AprilTag library).
    """
    map_from_base = make_transform(rot_z(heading), (x, y, 0.0))
    return invert_transform(map_from_camera) @ map_from_base @ mount.base_from_tag
