"""Rigid transforms as 4x4 numpy matrices, and the few conversions ROS messages need.

Quaternions are (x, y, z, w) as in geometry_msgs. Everything else stays a rotation
matrix, so composing poses is plain matrix multiplication.
"""
import math

import numpy as np


def rot_x(angle):
    """Rotation matrix about x by `angle` radians."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_from_rpy(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll) (fixed-axis roll, then pitch, then yaw), radians."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def make_transform(rotation=None, translation=None):
    """4x4 homogeneous transform from a 3x3 rotation and a 3-vector."""
    transform = np.eye(4)
    if rotation is not None:
        transform[:3, :3] = rotation
    if translation is not None:
        transform[:3, 3] = translation
    return transform


def invert_transform(transform):
    """Inverse of a rigid transform, without a general matrix inverse."""
    rotation_t = transform[:3, :3].T
    inverse = np.eye(4)
    inverse[:3, :3] = rotation_t
    inverse[:3, 3] = -rotation_t @ transform[:3, 3]
    return inverse


def _rotation_rows(quaternion, min_norm):
    """The three rows of quaternion_to_matrix as lists of floats."""
    try:
        x, y, z, w = (float(v) for v in quaternion)
    except (TypeError, ValueError):
        raise ValueError("quaternion is not 4 finite numbers: %s" % (quaternion,))
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(w)):
        raise ValueError("quaternion is not 4 finite numbers: %s" % (quaternion,))
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm < min_norm:
        raise ValueError("zero quaternion")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return ([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)])


def quaternion_to_matrix(quaternion, min_norm=1e-6):
    """3x3 rotation of an (x, y, z, w) quaternion, normalised first.

    Raises ValueError for a non-finite or (near) zero quaternion: such input is
    malformed, and silently treating it as identity would place a bot wrongly.
    """
    return np.array(_rotation_rows(quaternion, min_norm))


def matrix_to_quaternion(rotation):
    """(x, y, z, w) quaternion of a 3x3 rotation, w >= 0 (numerically stable branch choice)."""
    r = np.asarray(rotation, dtype=float)
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0.0 else -q


def transform_from_translation_quaternion(translation, quaternion):
    """4x4 transform from a translation (x, y, z) and an (x, y, z, w) quaternion.

    Raises ValueError on non-finite numbers or a zero quaternion.
    """
    try:
        t = [float(v) for v in translation]
    except (TypeError, ValueError):
        raise ValueError("translation is not 3 finite numbers: %s" % (translation,))
    if len(t) != 3 or not all(math.isfinite(v) for v in t):
        raise ValueError("translation is not 3 finite numbers: %s" % (translation,))
    # One array from lists: the localizer builds one per detection (np.eye and slices cost 3x).
    first, second, third = _rotation_rows(quaternion, 1e-6)
    first.append(t[0])
    second.append(t[1])
    third.append(t[2])
    return np.array((first, second, third, [0.0, 0.0, 0.0, 1.0]))


def yaw_of(rotation):
    """Heading (radians, CCW from +x) of a rotation's x axis projected on the floor."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


def yaw_quaternion(yaw):
    """(x, y, z, w) quaternion of a pure rotation about z by `yaw` radians."""
    return np.array([0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)])

