"""The Duckiebot footprint (common.duckiebot_body) as a box posed at the wheel axis, and the
overlap test and the distance of two footprints: one definition for the simulator's collisions and the rescue
centre's crash detection."""
import math

from city_rescue.common.duckiebot_body import BOT_LENGTH, BOT_WIDTH, BOX_CENTRE_BEHIND_AXIS

# Farthest footprint point from the wheel axis, for cheap distance pre-checks.
REACH = BOX_CENTRE_BEHIND_AXIS + math.hypot(BOT_LENGTH / 2.0, BOT_WIDTH / 2.0)


def footprint_corners(x, y, theta, margin=0.0):
    """The four corners of the footprint box (grown by margin) of a bot whose wheel axis is at (x, y)."""
    c, s = math.cos(theta), math.sin(theta)
    cx, cy = x - BOX_CENTRE_BEHIND_AXIS * c, y - BOX_CENTRE_BEHIND_AXIS * s
    hl, hw = BOT_LENGTH / 2.0 + margin, BOT_WIDTH / 2.0 + margin
    return [(cx + a * hl * c - b * hw * s, cy + a * hl * s + b * hw * c)
            for a, b in ((1, 1), (1, -1), (-1, -1), (-1, 1))]


def pose_footprint(pose, margin=0.0):
    """footprint_corners of a bot at a Pose2D."""
    return footprint_corners(pose.x, pose.y, pose.heading_rad, margin)


def boxes_overlap(corners_a, corners_b):
    """Separating-axis test of two convex quadrilaterals."""
    for poly in (corners_a, corners_b):
        for k in range(4):
            x1, y1 = poly[k]
            x2, y2 = poly[(k + 1) % 4]
            nx, ny = y2 - y1, x1 - x2
            proj_a = [nx * px + ny * py for px, py in corners_a]
            proj_b = [nx * px + ny * py for px, py in corners_b]
            if max(proj_a) < min(proj_b) or max(proj_b) < min(proj_a):
                return False
    return True


def footprints_touch(pose_a, pose_b, margin):
    """Whether two bots at Pose2D poses are closer than `margin` (each box grown by half)."""
    if math.hypot(pose_a.x - pose_b.x, pose_a.y - pose_b.y) > 2.0 * REACH + margin:
        return False
    return boxes_overlap(pose_footprint(pose_a, margin / 2.0), pose_footprint(pose_b, margin / 2.0))


def footprint_gap(corners_a, corners_b):
    """Distance (m) between two footprint boxes given by their corners; 0 when they overlap."""
    if boxes_overlap(corners_a, corners_b):
        return 0.0
    return min(min(_point_segment(px, py, poly[k], poly[(k + 1) % 4])
                   for px, py in points for k in range(4))
               for points, poly in ((corners_a, corners_b), (corners_b, corners_a)))


def _point_segment(px, py, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((px - a[0]) * dx + (py - a[1]) * dy) / length2))
    return math.hypot(a[0] + t * dx - px, a[1] + t * dy - py)
