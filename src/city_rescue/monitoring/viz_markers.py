"""What the rviz view of the city shows, as plain data (no ROS types).

nodes/rescue_viz_node turns each MarkerSpec into a visualization_msgs/Marker; keeping
the geometry and the colour rules here lets them be unit-tested without a master.

Layers (each published on its own latched MarkerArray topic):
- map: tiles coloured by kind, tile grid, lane centre lines with direction arrowheads,
  and a legend of the bot colours;
- watchtowers: optical centre and name;
- watchtower views: the floor footprint of each camera (the image border's rays
  intersected with z = 0), clipped to the map;
- bots: footprint and heading arrow coloured by state (normal, distressed, in rescue,
  unmonitored), label with number, FSM state and distress class;
- rescues: desired pose of each rescue and the path driven during it.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from city_rescue.common.duckiebot_body import BOT_HEIGHT, BOT_LENGTH, BOT_WIDTH, BOX_CENTRE_BEHIND_AXIS
from city_rescue.common.naming import veh_name
from city_rescue.rescue import distress

# Marker kinds (the node maps them onto visualization_msgs/Marker types).
ARROW, CUBE, SPHERE, CYLINDER, TEXT = "arrow", "cube", "sphere", "cylinder", "text"
LINE_STRIP, LINE_LIST, CUBE_LIST, TRIANGLE_LIST = (
    "line_strip", "line_list", "cube_list", "triangle_list")
DELETE_ALL = "delete_all"   # first marker of a layer: clears what the layer showed before
DELETE = "delete"           # removes the marker (ns, id)

TILE_COLORS = {
    "straight": (0.22, 0.24, 0.28, 1.0),
    "curve_left": (0.16, 0.30, 0.42, 1.0),
    "curve_right": (0.16, 0.30, 0.42, 1.0),
    "3way_left": (0.36, 0.24, 0.46, 1.0),
    "3way_right": (0.36, 0.24, 0.46, 1.0),
    "4way": (0.48, 0.22, 0.34, 1.0),
    "asphalt": (0.52, 0.52, 0.52, 1.0),
    "floor": (0.78, 0.70, 0.58, 1.0),
    "grass": (0.28, 0.56, 0.26, 1.0),
    "calibration_tile": (0.80, 0.78, 0.56, 1.0),
}
UNKNOWN_TILE_COLOR = (1.0, 0.0, 1.0, 1.0)

NORMAL, DISTRESSED, IN_RESCUE, UNMONITORED, OUT_OF_SIGHT = (
    "normal", "distressed", "in rescue", "unmonitored", "out of sight")
BOT_STATES = (NORMAL, DISTRESSED, IN_RESCUE, UNMONITORED, OUT_OF_SIGHT)
BOT_COLORS = {
    NORMAL: (0.10, 0.85, 0.25, 1.0),
    DISTRESSED: (0.95, 0.08, 0.08, 1.0),
    IN_RESCUE: (1.00, 0.55, 0.00, 1.0),
    UNMONITORED: (0.55, 0.78, 0.90, 1.0),
    OUT_OF_SIGHT: (0.60, 0.60, 0.60, 0.55),     # drawn at the last known pose
}
LANE_COLOR = (0.95, 0.95, 0.95, 0.85)
GRID_COLOR = (0.05, 0.05, 0.05, 1.0)
TOWER_COLOR = (1.00, 0.85, 0.10, 1.0)
FOOTPRINT_COLOR = (1.00, 0.85, 0.10, 0.22)
DESIRED_COLOR = (0.95, 0.15, 0.95, 1.0)
TRAIL_COLOR = (1.00, 0.55, 1.00, 1.0)
TEXT_COLOR = (1.0, 1.0, 1.0, 1.0)

# Heights (m) that stack the layers in a top-down view (the desired pose above the bots:
# it is often right under the bot being rescued).
Z_TILE_TOP, Z_GRID, Z_LANE, Z_FOOTPRINT, Z_TRAIL, Z_DESIRED, Z_BOT, Z_LABEL = (
    0.0, 0.002, 0.004, 0.006, 0.010, 0.08, 0.03, 0.30)
TILE_THICKNESS = 0.01
LABEL_HEIGHT = 0.085
LANE_WIDTH_LINE = 0.012
ARROWHEAD_LENGTH, ARROWHEAD_WIDTH = 0.07, 0.06
LEGEND_SWATCH = 0.08


@dataclass(frozen=True)
class MarkerSpec:
    """One marker in the map frame. position/yaw place it; points are map-frame
    (x, y, z) for the list kinds; colors are per point (same length) or empty."""
    ns: str
    id: int
    kind: str
    position: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0                      # rad about +z
    scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)
    color: Tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    points: Tuple[Tuple[float, float, float], ...] = ()
    colors: Tuple[Tuple[float, float, float, float], ...] = ()
    text: str = ""


def delete_all():
    return MarkerSpec("", 0, DELETE_ALL)


# ---------------------------------------------------------------------- map

def map_markers(city_map):
    """Tiles, grid, lane centre lines and their direction, and the colour legend."""
    return [tile_marker(city_map), grid_marker(city_map)] + lane_markers(city_map) + \
        legend_markers(city_map)


def tile_marker(city_map):
    """One flat box per tile, coloured by kind (TILE_COLORS)."""
    ts = city_map.tile_size
    points, colors = [], []
    for i in range(city_map.width):
        for j in range(city_map.height):
            points.append(((i + 0.5) * ts, (j + 0.5) * ts, Z_TILE_TOP - TILE_THICKNESS / 2))
            colors.append(TILE_COLORS.get(city_map.tile_kind(i, j), UNKNOWN_TILE_COLOR))
    return MarkerSpec("tiles", 0, CUBE_LIST, scale=(ts, ts, TILE_THICKNESS),
                      points=tuple(points), colors=tuple(colors))


def grid_marker(city_map):
    ts = city_map.tile_size
    width, height = city_map.width * ts, city_map.height * ts
    points = []
    for i in range(city_map.width + 1):
        points += [(i * ts, 0.0, Z_GRID), (i * ts, height, Z_GRID)]
    for j in range(city_map.height + 1):
        points += [(0.0, j * ts, Z_GRID), (width, j * ts, Z_GRID)]
    return MarkerSpec("tile_grid", 0, LINE_LIST, scale=(0.006, 0.0, 0.0), color=GRID_COLOR,
                      points=tuple(points))


def lane_markers(city_map):
    """Lane centre lines (one line list) and an arrowhead in the driving direction
    at the middle of every polyline (one triangle list)."""
    segments, triangles = [], []
    for line in city_map.lane_centre_lines():
        for a, b in zip(line[:-1], line[1:]):
            segments += [(a[0], a[1], Z_LANE), (b[0], b[1], Z_LANE)]
        triangles += _arrowhead(*_midpoint_and_direction(line))
    return [
        MarkerSpec("lanes", 0, LINE_LIST, scale=(LANE_WIDTH_LINE, 0.0, 0.0), color=LANE_COLOR,
                   points=tuple(segments)),
        MarkerSpec("lane_directions", 0, TRIANGLE_LIST, color=LANE_COLOR,
                   points=tuple(triangles)),
    ]


def legend_markers(city_map):
    """Bot colour legend east of the map, top to bottom. The swatches are outlines: a
    screenshot check counting bot-coloured pixels then counts bots, not the legend."""
    x = city_map.width * city_map.tile_size + 0.08
    top = city_map.height * city_map.tile_size - 0.1
    half = LEGEND_SWATCH / 2
    markers = []
    for index, state in enumerate(BOT_STATES):
        y = top - 0.16 * index
        outline = [(x - half, y - half), (x + half, y - half), (x + half, y + half),
                   (x - half, y + half), (x - half, y - half)]
        markers.append(MarkerSpec("legend", 2 * index, LINE_STRIP, scale=(0.014, 0.0, 0.0),
                                  color=BOT_COLORS[state],
                                  points=tuple((px, py, Z_BOT) for px, py in outline)))
        markers.append(MarkerSpec("legend", 2 * index + 1, TEXT,
                                  position=(x + 0.08 + 0.028 * len(state), y, Z_LABEL),
                                  scale=(0.0, 0.0, LABEL_HEIGHT), color=TEXT_COLOR, text=state))
    return markers


def _midpoint_and_direction(line):
    """Point halfway along a polyline and the unit direction of travel there."""
    points = np.asarray(line, dtype=float)
    steps = np.diff(points, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    half = lengths.sum() / 2.0
    index = min(int(np.searchsorted(np.cumsum(lengths), half)), len(lengths) - 1)
    before = lengths[:index].sum()
    fraction = (half - before) / lengths[index] if lengths[index] > 0 else 0.0
    middle = points[index] + fraction * steps[index]
    direction = steps[index] / lengths[index] if lengths[index] > 0 else np.array([1.0, 0.0])
    return middle, direction


def _arrowhead(middle, direction):
    tip = middle + direction * ARROWHEAD_LENGTH / 2
    base = middle - direction * ARROWHEAD_LENGTH / 2
    side = np.array([-direction[1], direction[0]]) * ARROWHEAD_WIDTH / 2
    return [(float(p[0]), float(p[1]), Z_LANE + 0.001) for p in (tip, base + side, base - side)]


# ---------------------------------------------------------------------- watchtowers

def watchtower_markers(towers):
    """Per tower: a sphere at the optical centre and its name just north of it."""
    markers = []
    for tower in towers:
        x, y, z = tower.position
        markers.append(MarkerSpec("watchtowers", tower.number, SPHERE, position=(x, y, z),
                                  scale=(0.05, 0.05, 0.05), color=TOWER_COLOR))
        markers.append(MarkerSpec("watchtower_names", tower.number, TEXT,
                                  position=(x, y + 0.06, z + 0.05), scale=(0.0, 0.0, 0.05),
                                  color=TOWER_COLOR, text=tower.name))
    return markers


def watchtower_view_markers(towers, area, samples_per_side=8, max_range=3.0):
    """Per tower the outline of its floor footprint, clipped to area = (x_min, y_min,
    x_max, y_max) (the map and a margin: the floor beyond it is of no interest)."""
    markers = []
    for tower in towers:
        outline = clip_polygon(view_footprint(tower, samples_per_side, max_range), area)
        if len(outline) < 3:
            continue
        outline.append(outline[0])
        markers.append(MarkerSpec("watchtower_views", tower.number, LINE_STRIP,
                                  scale=(0.006, 0.0, 0.0), color=FOOTPRINT_COLOR,
                                  points=tuple((px, py, Z_FOOTPRINT) for px, py in outline)))
    return markers


def map_area(city_map, margin=0.1):
    """(x_min, y_min, x_max, y_max) of the map grid grown by margin (m)."""
    return (-margin, -margin, city_map.width * city_map.tile_size + margin,
            city_map.height * city_map.tile_size + margin)


def clip_polygon(polygon, area):
    """Part of a polygon [(x, y), ...] inside an axis-aligned rectangle (Sutherland-Hodgman)."""
    x_min, y_min, x_max, y_max = area
    edges = [(0, x_min, 1.0), (0, x_max, -1.0), (1, y_min, 1.0), (1, y_max, -1.0)]
    points = list(polygon)
    for axis, limit, sign in edges:
        inside = [sign * (p[axis] - limit) >= 0.0 for p in points]
        clipped = []
        for k, point in enumerate(points):
            previous, previous_inside = points[k - 1], inside[k - 1]
            if inside[k] != previous_inside:
                t = (limit - previous[axis]) / (point[axis] - previous[axis])
                clipped.append((previous[0] + t * (point[0] - previous[0]),
                                previous[1] + t * (point[1] - previous[1])))
            if inside[k]:
                clipped.append(point)
        points = clipped
        if not points:
            break
    return points


def view_footprint(tower, samples_per_side=8, max_range=3.0):
    """Floor (z = 0) outline [(x, y), ...] of what a tower's image shows.

    Pixels along the image border are undistorted into rays, rotated into the map and
    intersected with the floor; a ray that never reaches the floor (above the
    horizon) or reaches it farther than max_range (m, horizontally) is cut at
    max_range, so the outline stays finite.
    """
    camera = tower.camera
    w, h = camera.width, camera.height
    ticks = np.linspace(0.0, 1.0, samples_per_side, endpoint=False)
    border = ([(t * w, 0.0) for t in ticks] + [(w, t * h) for t in ticks] +
              [((1 - t) * w, h) for t in ticks] + [(0.0, (1 - t) * h) for t in ticks])
    normalized = undistort_pixels(camera, np.array(border))
    rays_camera = np.column_stack([normalized, np.ones(len(normalized))])
    map_from_camera = tower.map_from_camera
    rays = rays_camera @ map_from_camera[:3, :3].T
    origin = map_from_camera[:3, 3]
    outline = []
    for ray in rays:
        horizontal = math.hypot(ray[0], ray[1])
        if ray[2] < -1e-9:
            t = -origin[2] / ray[2]
            if horizontal * t > max_range:
                t = max_range / horizontal
        else:
            t = max_range / max(horizontal, 1e-9)
        outline.append((float(origin[0] + t * ray[0]), float(origin[1] + t * ray[1])))
    return outline


def undistort_pixels(camera, pixels, iterations=20):
    """Normalised pinhole coordinates (N, 2) of distorted pixels (plumb_bob), by the
    usual fixed-point inversion of the distortion polynomial."""
    k = camera.matrix
    k1, k2, p1, p2, k3 = camera.distortion
    distorted_y = (pixels[:, 1] - k[1, 2]) / k[1, 1]
    distorted_x = (pixels[:, 0] - k[0, 2] - k[0, 1] * distorted_y) / k[0, 0]
    x, y = distorted_x.copy(), distorted_y.copy()
    for _ in range(iterations):
        r2 = x * x + y * y
        radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2
        x = (distorted_x - (2 * p1 * x * y + p2 * (r2 + 2 * x * x))) / radial
        y = (distorted_y - (p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)) / radial
    return np.column_stack([x, y])


# ---------------------------------------------------------------------- bots

@dataclass
class BotState:
    """The fields of one BotStatus record the view uses (times as float seconds)."""
    bot_number: int
    monitored: bool = True
    fsm_state: str = ""
    pose_valid: bool = False
    x: float = 0.0
    y: float = 0.0
    heading_deg: float = 0.0
    distress_class: int = 0
    distress_name: str = "NORMAL_OPERATION"
    in_rescue: bool = False
    rescue_since: float = 0.0
    name: str = ""                 # vehicle name (BotStatus.veh); "" : autobotNN
    last_seen: float = 0.0

    @property
    def veh(self):
        return self.name or veh_name(self.bot_number)


def bot_state(bot):
    """Colour class of a bot: unmonitored beats everything, then in rescue, then distressed."""
    if not bot.monitored:
        return UNMONITORED
    if bot.distress_class == distress.OUT_OF_SIGHT:
        return OUT_OF_SIGHT
    if bot.in_rescue:
        return IN_RESCUE
    if bot.distress_class != 0:
        return DISTRESSED
    return NORMAL


def bot_label(bot, now=None):
    """'05 LANE_FOLLOWING', plus the distress class on a second line when not normal (and for
    a bot out of sight, how long it has been unseen)."""
    first = "%02d %s" % (bot.bot_number, bot.fsm_state or "?")
    if not bot.monitored:
        return first + "\nnot monitored"
    if bot.distress_class == distress.OUT_OF_SIGHT and now is not None and bot.last_seen > 0.0:
        return "%s\n%s\nunseen for %.0f s" % (first, bot.distress_name, max(0.0, now - bot.last_seen))
    if bot.distress_class != 0:
        return first + "\n" + bot.distress_name
    return first


def bot_markers(bots, now=None):
    """Footprint, heading arrow and label of every bot with a pose (ids = bot number); a bot
    out of sight stays at its last known pose, greyed. now: s, for the time since seen."""
    markers = [delete_all()]
    for bot in bots:
        if not bot.pose_valid:
            continue
        color = BOT_COLORS[bot_state(bot)]
        yaw = math.radians(bot.heading_deg)
        box_x = bot.x - BOX_CENTRE_BEHIND_AXIS * math.cos(yaw)
        box_y = bot.y - BOX_CENTRE_BEHIND_AXIS * math.sin(yaw)
        markers.append(MarkerSpec("bot_bodies", bot.bot_number, CUBE,
                                  position=(box_x, box_y, Z_BOT), yaw=yaw,
                                  scale=(BOT_LENGTH, BOT_WIDTH, BOT_HEIGHT), color=color))
        markers.append(MarkerSpec("bot_headings", bot.bot_number, ARROW,
                                  position=(bot.x, bot.y, Z_BOT + BOT_HEIGHT), yaw=yaw,
                                  scale=(0.16, 0.035, 0.035), color=(0.05, 0.05, 0.05, 1.0)))
        markers.append(MarkerSpec("bot_labels", bot.bot_number, TEXT,
                                  position=(bot.x, bot.y + 0.16, Z_LABEL),
                                  scale=(0.0, 0.0, LABEL_HEIGHT), color=TEXT_COLOR,
                                  text=bot_label(bot, now)))
    return markers


# ---------------------------------------------------------------------- rescues

@dataclass
class Trail:
    """Positions a bot drove through during one rescue."""
    rescue_since: float
    points: List[Tuple[float, float]] = field(default_factory=list)
    ended_at: Optional[float] = None


class RescueTrails:
    """Path driven by each bot during its current rescue, kept `keep_after` seconds
    after the rescue ended so it can still be looked at; a new rescue starts a new path."""

    def __init__(self, min_step=0.01, keep_after=30.0):
        self.min_step = min_step
        self.keep_after = keep_after
        self.trails: Dict[int, Trail] = {}

    def update(self, bots, now):
        for bot in bots:
            trail = self.trails.get(bot.bot_number)
            if bot.in_rescue:
                if trail is None or trail.rescue_since != bot.rescue_since:
                    trail = self.trails[bot.bot_number] = Trail(bot.rescue_since)
                trail.ended_at = None
                if bot.pose_valid and (not trail.points or math.hypot(
                        bot.x - trail.points[-1][0], bot.y - trail.points[-1][1]) >= self.min_step):
                    trail.points.append((bot.x, bot.y))
            elif trail is not None and trail.ended_at is None:
                trail.ended_at = now
        for number in [n for n, t in self.trails.items()
                       if t.ended_at is not None and now - t.ended_at > self.keep_after]:
            del self.trails[number]


def rescue_markers(bots, trails, desired_poses):
    """Desired pose (arrow and disc) of each bot in rescue and every kept trail.

    desired_poses: {bot_number: (x, y, heading_deg)} of the bots whose desired pose is known.
    """
    markers = [delete_all()]
    in_rescue = {bot.bot_number for bot in bots if bot.in_rescue}
    for number, (x, y, heading_deg) in sorted(desired_poses.items()):
        if number not in in_rescue:
            continue
        yaw = math.radians(heading_deg)
        markers.append(MarkerSpec("desired_pose_discs", number, CYLINDER,
                                  position=(x, y, Z_DESIRED), scale=(0.1, 0.1, 0.004),
                                  color=DESIRED_COLOR))
        markers.append(MarkerSpec("desired_poses", number, ARROW,
                                  position=(x, y, Z_DESIRED), yaw=yaw,
                                  scale=(0.22, 0.035, 0.035), color=DESIRED_COLOR))
    for number, trail in sorted(trails.trails.items()):
        if len(trail.points) < 2:
            continue
        markers.append(MarkerSpec("rescue_paths", number, LINE_STRIP, scale=(0.025, 0.0, 0.0),
                                  color=TRAIL_COLOR,
                                  points=tuple((px, py, Z_TRAIL) for px, py in trail.points)))
    return markers


def map_desired_pose(city_map, bot):
    """The pose a rescue steers to, from the map as the rescue agent computes it
    (ideal position for the pose, ideal heading there), or None."""
    position = city_map.ideal_position(bot.x, bot.y, math.radians(bot.heading_deg))
    if position is None:
        return None
    heading = city_map.ideal_heading(*position)
    if heading is None:
        return None
    return position[0], position[1], math.degrees(heading)   # BotState's unit (BotStatus)


# ---------------------------------------------------------------------- simulator ground truth

SIM_STATE_COLORS = {"normal": (0.1, 0.8, 0.2, 0.8), "fault": (1.0, 0.55, 0.0, 0.8),
                    "collision": (0.9, 0.1, 0.1, 0.8), "hidden": (0.5, 0.5, 0.5, 0.8)}
SIM_HEADING_COLOR = (0.1, 0.1, 0.9, 1.0)
SIM_LANE_COLOR = (0.9, 0.9, 0.2, 0.6)


def sim_bot_markers(truth):
    """The simulator's true bot (city_sim's BotTruth): body, heading arrow, label."""
    state = ("hidden" if truth.fault == "hide" else "collision" if truth.in_collision
             else "fault" if truth.fault else "normal")
    c, s = math.cos(truth.theta), math.sin(truth.theta)
    body = MarkerSpec("sim_bots", truth.bot_number, CUBE,
                      position=(truth.x - BOX_CENTRE_BEHIND_AXIS * c,
                                truth.y - BOX_CENTRE_BEHIND_AXIS * s, 0.05),
                      yaw=truth.theta, scale=(BOT_LENGTH, BOT_WIDTH, 0.1),
                      color=SIM_STATE_COLORS[state])
    arrow = MarkerSpec("sim_heading", truth.bot_number, ARROW, scale=(0.02, 0.04, 0.04),
                       color=SIM_HEADING_COLOR,
                       points=((truth.x, truth.y, 0.11),
                               (truth.x + 0.15 * c, truth.y + 0.15 * s, 0.11)))
    label = MarkerSpec("sim_labels", truth.bot_number, TEXT, position=(truth.x, truth.y, 0.2),
                       scale=(1.0, 1.0, 0.08), color=TEXT_COLOR,
                       text="%s %s" % (truth.veh, truth.fault))
    return [body, arrow, label]


def sim_lane_marker(segments, pieces=8):
    """The simulator's lane graph: each segment (point_at(s), length) as `pieces` lines."""
    points = []
    for seg in segments:
        samples = [seg.point_at(seg.length * k / pieces) for k in range(pieces + 1)]
        for a, b in zip(samples, samples[1:]):
            points += [(a[0], a[1], 0.0), (b[0], b[1], 0.0)]
    return MarkerSpec("sim_lanes", 0, LINE_LIST, scale=(0.01, 0.0, 0.0), color=SIM_LANE_COLOR,
                      points=tuple(points))
