"""Tag pose and homography from a tag's four corners, shared by the AprilTag processor and
the simulator's fast path, so both resolve the IPPE ambiguity and fill AprilTagExtended alike.

Conventions: corners in the AprilTag library's order; the homography maps the ideal tag
(corners (-1, 1), (1, 1), (1, -1), (-1, -1)) onto the corner pixels; pose_error is the mean
squared reprojection error of the corners in normalised image units.
"""
import cv2
import numpy as np

IDEAL_CORNERS = np.array([[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]], np.float32)


def solve_tag_pose(object_points, normalized):
    """(rvec, tvec, pose_error) of the tag in the camera frame from its undistorted,
    normalised corners (N x 2), or None when IPPE finds no solution."""
    count, rvecs, tvecs, errors = cv2.solvePnPGeneric(
        object_points, normalized.reshape(-1, 1, 2), np.eye(3), None,
        flags=cv2.SOLVEPNP_IPPE_SQUARE)
    if not count:
        return None
    rvec, tvec = _front_facing_solution(rvecs, tvecs, errors)
    reprojected, _ = cv2.projectPoints(object_points, rvec, tvec, np.eye(3), None)
    pose_error = float(np.mean(np.sum((reprojected.reshape(-1, 2) - normalized) ** 2, axis=1)))
    return rvec, tvec, pose_error


def corner_homography(corners):
    """(homography, centre pixel) of a tag whose corners are at `corners` (4 x 2 pixels)."""
    homography = cv2.getPerspectiveTransform(IDEAL_CORNERS, np.asarray(corners, np.float32))
    centre = homography @ np.array([0.0, 0.0, 1.0])
    return homography, centre[:2] / centre[2]


def _front_facing_solution(rvecs, tvecs, errors):
    """The IPPE solution with the least reprojection error among those showing the tag's
    front (tag z pointing away from the camera): near-fronto-parallel tags have two
    solutions of almost equal error, and the one seen from behind is impossible."""
    order = np.argsort(np.ravel(errors)) if errors is not None else range(len(rvecs))
    facing = [k for k in order
              if cv2.Rodrigues(rvecs[k])[0][:, 2] @ np.ravel(tvecs[k]) > 0.0]
    best = facing[0] if facing else list(order)[0]
    return rvecs[best], tvecs[best]
