"""Tag pose and homography from a tag's four corners, shared by the AprilTag processor and
the simulator's fast path, so both resolve the IPPE ambiguity and fill AprilTagExtended alike.

Conventions: corners in the AprilTag library's order; the homography maps the ideal tag
(corners (-1, 1), (1, 1), (1, -1), (-1, -1)) onto the corner pixels; pose_error is the mean
squared reprojection error of the corners in normalised image units.
"""
import math

import cv2
import numpy as np

_EYE = np.eye(3)
IDEAL_CORNERS = np.array([[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]], np.float32)
# (u, v) = ((x + 1) / 2, (1 - y) / 2): the ideal corners onto (0, 0), (1, 0), (1, 1), (0, 1).
_IDEAL_TO_UNIT_SQUARE = np.array([[0.5, 0.0, 0.5], [0.0, -0.5, 0.5], [0.0, 0.0, 1.0]])


def solve_tag_pose(object_points, normalized):
    """(rvec, tvec, pose_error) of the tag in the camera frame from its undistorted,
    normalised corners (N x 2), or None when IPPE finds no solution."""
    count, rvecs, tvecs, errors = cv2.solvePnPGeneric(
        object_points, normalized.reshape(-1, 1, 2), _EYE, None,
        flags=cv2.SOLVEPNP_IPPE_SQUARE)
    if not count:
        return None
    best = _front_facing_solution(rvecs, tvecs, errors)
    # solvePnPGeneric's error is the RMS over the 2N pixel coordinates: twice its square is the
    # mean squared corner distance.
    return rvecs[best], tvecs[best], 2.0 * float(errors[best][0]) ** 2


def corner_homography(corners):
    """(homography, centre pixel) of a tag whose corners are at `corners` (4 x 2 pixels)."""
    homographies, centres = corner_homographies(np.asarray(corners, float).reshape(1, 4, 2))
    return homographies[0], centres[0]


def corner_homographies(corners):
    """corner_homography of M tags at once: (M x 3 x 3 homographies, M x 2 centres) for M x 4 x 2
    corner pixels. The closed-form square-to-quadrilateral homography (Heckbert 1989) of the unit
    square, composed with the map from the ideal tag onto it; scaled to h33 = 1."""
    corners = np.asarray(corners, float)
    (x0, x1, x2, x3), (y0, y1, y2, y3) = corners[:, :, 0].T, corners[:, :, 1].T
    dx1, dx2, dy1, dy2 = x1 - x2, x3 - x2, y1 - y2, y3 - y2
    sx, sy = x0 - x1 + x2 - x3, y0 - y1 + y2 - y3
    det = dx1 * dy2 - dx2 * dy1
    g, h = (sx * dy2 - dx2 * sy) / det, (dx1 * sy - sx * dy1) / det
    square = np.empty((len(corners), 3, 3))
    square[:, 0] = np.stack([x1 - x0 + g * x1, x3 - x0 + h * x3, x0], axis=1)
    square[:, 1] = np.stack([y1 - y0 + g * y1, y3 - y0 + h * y3, y0], axis=1)
    square[:, 2] = np.stack([g, h, np.ones_like(g)], axis=1)
    homographies = square @ _IDEAL_TO_UNIT_SQUARE
    homographies /= homographies[:, 2:, 2:]
    centres = homographies[:, :2, 2] / homographies[:, 2:, 2]
    return homographies, centres


def _front_facing_solution(rvecs, tvecs, errors):
    """Index of the IPPE solution with the least reprojection error among those showing the
    tag's front (tag z pointing away from the camera): near-fronto-parallel tags have two
    solutions of almost equal error, and the one seen from behind is impossible."""
    order = sorted(range(len(rvecs)), key=lambda k: float(errors[k][0])) if errors is not None \
        else list(range(len(rvecs)))
    for k in order:
        if _tag_z_axis(np.ravel(rvecs[k])) @ np.ravel(tvecs[k]) > 0.0:
            return k
    return order[0]


def _tag_z_axis(rvec):
    """Third column of the rotation of a Rodrigues vector (the tag z axis in the camera frame)."""
    x, y, z = float(rvec[0]), float(rvec[1]), float(rvec[2])
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return np.array([0.0, 0.0, 1.0])
    x, y, z = x / angle, y / angle, z / angle
    c, s = math.cos(angle), math.sin(angle)
    return np.array([x * z * (1.0 - c) + y * s, y * z * (1.0 - c) - x * s, c + z * z * (1.0 - c)])
