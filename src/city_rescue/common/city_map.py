"""City map: where a bot is on a Duckietown gd1 map and where it should be.

The SimpleMap model of the 2019 City Rescue report (section III-C): each drivable
tile answers with the ideal pose (lane centre point and driving direction) for a
position; non-road tiles answer with a short backwards search toward a straight.

Frame (docs/maps.md): origin at the south-west corner of the grid, x east, y north,
headings in degrees counter-clockwise from +x, normalised to (-180, 180].
YAML tiles[row][col] is tile (i, j) = (col, H - 1 - row).
"""
import math
import os

import numpy as np
import yaml

from city_rescue.common.angles import wrap_angle, wrap_degrees
from city_rescue.common.pose import Pose2D
from city_rescue.common.errors import FileProblem


ROAD_KINDS = ("straight", "curve_left", "curve_right", "3way_left", "3way_right", "4way")
NON_ROAD_KINDS = ("asphalt", "floor", "grass", "calibration_tile")
KINDS = ROAD_KINDS + NON_ROAD_KINDS
CURVE_KINDS = ("curve_left", "curve_right")
INTERSECTION_KINDS = ("3way_left", "3way_right", "4way")
ORIENTATIONS = ("E", "N", "W", "S")

# Tile corners in tile-local units (0 = west/south edge, 1 = east/north edge).
_SW, _SE, _NE, _NW = (0, 0), (1, 0), (1, 1), (0, 1)
# Arc-centre corners per kind and orientation (docs/maps.md, "Orientation semantics").
_ARC_CORNERS = {
    "curve_left": {"E": (_NW,), "N": (_SW,), "W": (_SE,), "S": (_NE,)},
    "curve_right": {"E": (_SW,), "N": (_SE,), "W": (_NE,), "S": (_NW,)},
    "3way_left": {"E": (_NW, _NE), "N": (_SW, _NW), "W": (_SE, _SW), "S": (_NE, _SE)},
    "3way_right": {"E": (_SW, _SE), "N": (_SE, _NE), "W": (_NE, _NW), "S": (_NW, _SW)},
    "4way": {o: (_SW, _SE, _NE, _NW) for o in ORIENTATIONS},
}
# Direction (deg) from a corner into its tile: the arc quadrant starts here.
_QUADRANT_START_DEG = {_SW: 0.0, _SE: 90.0, _NE: 180.0, _NW: 270.0}

INNER_LANE = 0.25   # lane radius / offset in tiles
OUTER_LANE = 0.75
LANE_BOUNDARY = 0.5
CURVE_ROAD_RADIUS = 1.0

# Backwards search on non-road tiles (2019 SimpleMap): directions heading+90..+270
# in 1 deg steps, distances up to a quarter tile in fifths.
SEARCH_DIRECTIONS_DEG = np.arange(90.0, 271.0, 1.0)
SEARCH_DISTANCE_FRACTIONS = np.arange(1, 6) / 20.0
SEARCH_DISTANCE_WEIGHT = 20.0      # per metre
SEARCH_REVERSE_WEIGHT = 0.5        # per radian turned to reverse along the search direction
SEARCH_AFTER_WEIGHT = 0.5          # per radian turned to the lane heading after arriving

_NO_STRAIGHT, _HORIZONTAL, _VERTICAL = 0, 1, 2

# Nearest-lane fallback: lane centre lines sampled this finely (m); a lane point costs
# its distance plus this many metres per radian between the bot's and the lane's heading.
LANE_SAMPLE_SPACING = 0.02
NEAREST_LANE_HEADING_WEIGHT = 0.05

# libyaml's safe loader when available: same result as yaml.safe_load, several times faster.
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class MapError(FileProblem, ValueError):
    """A map file that cannot be used."""



class _Tile:
    """Per-tile data precomputed at load so that queries are a few float operations."""

    __slots__ = ("kind", "orientation", "axis", "corners")

    def __init__(self, kind, orientation, axis, corners):
        self.kind = kind
        self.orientation = orientation
        self.axis = axis
        self.corners = corners   # arc-centre corners: (x, y) in metres, quadrant start deg


class CityMap:
    """A loaded gd1 map answering position queries in the map frame."""

    def __init__(self, name, source, tile_size, grid, floor_tags):
        self.name = name
        self.source = source
        self.tile_size = tile_size
        self.width = len(grid)
        self.height = len(grid[0])
        self.floor_tags = floor_tags
        self._grid = grid   # grid[i][j] -> _Tile
        self._straight_axis = np.array(
            [[tile.axis for tile in column] for column in grid], dtype=np.int8)
        self._lane_samples = None   # built on the first nearest_lane_pose call

    # ------------------------------------------------------------------ loading

    @classmethod
    def load(cls, path):
        """Read a gd1 map file; raises MapError naming the file and the problem."""
        source = str(path)
        try:
            with open(source, "r") as stream:
                data = yaml.load(stream, Loader=_SAFE_LOADER)
        except (OSError, UnicodeDecodeError) as error:
            raise MapError(source, "cannot read the file (%s)" % error) from None
        except yaml.YAMLError as error:
            raise MapError(source, "not valid YAML (%s)" % " ".join(str(error).split())) from None
        return cls.from_dict(data, source=source)

    @classmethod
    def from_dict(cls, data, source="<dict>"):
        """Build a map from the parsed YAML mapping; raises MapError on any problem."""
        if data is None:
            raise MapError(source, "empty map: no 'tiles' and 'tile_size'")
        if not isinstance(data, dict):
            raise MapError(source, "the map must be a YAML mapping with 'tiles' and "
                                   "'tile_size', got %s" % type(data).__name__)
        tile_size = _parse_tile_size(data, source)
        rows = _parse_rows(data, source)
        height = len(rows)
        width = len(rows[0])
        grid = [[None] * height for _ in range(width)]
        for row_index, row in enumerate(rows):
            j = height - 1 - row_index
            for i, text in enumerate(row):
                kind, orientation = _parse_tile(text, row_index, i, source)
                grid[i][j] = _make_tile(kind, orientation, i, j, tile_size)
        floor_tags = _parse_floor_tags(data.get("objects"), source)
        name = os.path.splitext(os.path.basename(source))[0]
        return cls(name, source, tile_size, grid, floor_tags)

    # ------------------------------------------------------------------ tiles

    def tile_at(self, x, y):
        """(i, j) of the tile containing (x, y), or None off the map (tiles are half-open)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        i = math.floor(x / self.tile_size)
        j = math.floor(y / self.tile_size)
        if 0 <= i < self.width and 0 <= j < self.height:
            return i, j
        return None

    def _tile(self, i, j):
        if 0 <= i < self.width and 0 <= j < self.height:
            return self._grid[i][j]
        return None

    def tile_kind(self, i, j):
        tile = self._tile(i, j)
        return tile.kind if tile else None

    def tile_orientation(self, i, j):
        tile = self._tile(i, j)
        return tile.orientation if tile else None

    def tile_arc_corners(self, i, j):
        """Map (x, y) of the corners a curve / intersection tile's lane arcs turn about."""
        tile = self._tile(i, j)
        return [(c[0], c[1]) for c in tile.corners] if tile else []

    def kind_counts(self):
        """{kind: number of tiles} for the kinds present."""
        counts = {}
        for column in self._grid:
            for tile in column:
                counts[tile.kind] = counts.get(tile.kind, 0) + 1
        return counts

    # ------------------------------------------------------------------ position queries

    def _tile_for(self, x, y):
        index = self.tile_at(x, y)
        return self._grid[index[0]][index[1]] if index else None

    def kind_at(self, x, y):
        tile = self._tile_for(x, y)
        return tile.kind if tile else None

    def is_on_road(self, x, y):
        """Drivable tile, and on curves / intersections within one tile of the arc corner."""
        tile = self._tile_for(x, y)
        if tile is None or tile.kind not in ROAD_KINDS:
            return False
        if tile.axis != _NO_STRAIGHT:
            return True
        corner = _nearest_corner(tile.corners, x, y)
        return math.hypot(x - corner[0], y - corner[1]) <= CURVE_ROAD_RADIUS * self.tile_size

    def is_intersection(self, x, y):
        return self.kind_at(x, y) in INTERSECTION_KINDS

    def is_straight(self, x, y):
        return self.kind_at(x, y) == "straight"

    def is_curve(self, x, y):
        return self.kind_at(x, y) in CURVE_KINDS

    def ideal_pose(self, x, y, heading_rad=None):
        """The Pose2D (unstamped) of the lane point the bot should be at, or None.

        Road tiles ignore heading_rad; non-road tiles need it for the backwards search.
        """
        tile = self._tile_for(x, y)
        if tile is None:
            return None
        if tile.axis != _NO_STRAIGHT:
            return Pose2D(*_straight_pose(tile.axis, x, y, self.tile_size))
        if tile.corners:
            return Pose2D(*_arc_pose(_nearest_corner(tile.corners, x, y), x, y, self.tile_size))
        if heading_rad is None or not math.isfinite(heading_rad):
            return None
        return self._backwards_search(x, y, heading_rad)

    def ideal_position(self, x, y, heading_rad=None):
        pose = self.ideal_pose(x, y, heading_rad)
        return (pose.x, pose.y) if pose else None

    def ideal_heading(self, x, y):
        """Lane heading (rad) at (x, y) on a road tile; None off the map and on non-road tiles."""
        tile = self._tile_for(x, y)
        if tile is None or tile.kind not in ROAD_KINDS:
            return None
        return self.ideal_pose(x, y).heading_rad

    def query(self, x, y, heading_deg=None):
        """Everything about a position as the CLI prints it (JSON-ready; headings in degrees,
        as the tool reads and writes them)."""
        tile = self.tile_at(x, y)
        heading_rad = math.radians(heading_deg) if heading_deg is not None else None
        pose = self.ideal_pose(x, y, heading_rad) if tile else None
        return {
            "tile": list(tile) if tile else None,
            "kind": self._grid[tile[0]][tile[1]].kind if tile else None,
            "on_road": self.is_on_road(x, y),
            "ideal_position": [pose.x, pose.y] if pose else None,
            "ideal_heading": wrap_degrees(math.degrees(pose.heading_rad)) if pose else None,
        }

    def _backwards_search(self, x, y, heading_rad):
        """Cheapest straight-lane point reachable by reversing up to a quarter tile."""
        ts = self.tile_size
        reach = SEARCH_DISTANCE_FRACTIONS[-1] * ts
        i0, i1 = max(0, math.floor((x - reach) / ts)), math.floor((x + reach) / ts) + 1
        j0, j1 = max(0, math.floor((y - reach) / ts)), math.floor((y + reach) / ts) + 1
        if not self._straight_axis[i0:i1, j0:j1].any():
            return None   # no straight within reach: skip the grid
        directions = (heading_rad + np.radians(SEARCH_DIRECTIONS_DEG))[:, None]
        distances = (SEARCH_DISTANCE_FRACTIONS * ts)[None, :]
        directions, distances = np.broadcast_arrays(directions, distances)
        directions = directions.ravel()
        px = x + distances.ravel() * np.cos(directions)
        py = y + distances.ravel() * np.sin(directions)
        i = np.floor(px / ts).astype(int)
        j = np.floor(py / ts).astype(int)
        inside = (i >= 0) & (i < self.width) & (j >= 0) & (j < self.height)
        axis = np.zeros(px.shape, dtype=np.int8)
        axis[inside] = self._straight_axis[i[inside], j[inside]]
        keep = axis != _NO_STRAIGHT
        if not keep.any():
            return None
        px, py, i, j, axis, directions = (a[keep] for a in (px, py, i, j, axis, directions))
        horizontal = axis == _HORIZONTAL
        upper_half = np.where(horizontal, py / ts - j, px / ts - i) >= LANE_BOUNDARY
        offset = np.where(upper_half, OUTER_LANE, INNER_LANE)
        ideal_x = np.where(horizontal, px, (i + offset) * ts)
        ideal_y = np.where(horizontal, (j + offset) * ts, py)
        lane_heading = np.where(horizontal, np.where(upper_half, math.pi, 0.0),
                                np.where(upper_half, math.pi / 2, -math.pi / 2))
        reverse = heading_rad + math.pi
        cost = (SEARCH_DISTANCE_WEIGHT * np.hypot(ideal_x - x, ideal_y - y)
                + SEARCH_REVERSE_WEIGHT * _angle_between(directions, reverse)
                + SEARCH_AFTER_WEIGHT * _angle_between(lane_heading, directions + math.pi))
        best = int(np.argmin(cost))
        return Pose2D(float(ideal_x[best]), float(ideal_y[best]), wrap_angle(float(lane_heading[best])))

    def nearest_lane_pose(self, x, y, heading_rad=None, avoid_intersections=True,
                          blocked=None):
        """The Pose2D (unstamped) of the cheapest lane centre point anywhere on the map, or None.

        The fallback when the backwards search finds nothing (a bot far out on a non-road
        tile): cost = distance + NEAREST_LANE_HEADING_WEIGHT per radian of heading change
        (when heading_rad is given). Intersection lanes are only taken when no other lane
        exists (avoid_intersections); `blocked(x, y)` -> True rejects a point (other bots).
        """
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        samples = self._lane_sample_array()
        if samples.shape[0] == 0:
            return None
        cost = np.hypot(samples[:, 0] - x, samples[:, 1] - y)
        if heading_rad is not None and math.isfinite(heading_rad):
            cost = cost + NEAREST_LANE_HEADING_WEIGHT * _angle_between(samples[:, 2], heading_rad)
        if avoid_intersections and not samples[:, 3].all():
            cost = np.where(samples[:, 3] > 0, cost, np.inf)
        for index in np.argsort(cost):
            if not math.isfinite(cost[index]):
                break
            px, py, lane_heading = (float(v) for v in samples[index, :3])
            if blocked is None or not blocked(px, py):
                return Pose2D(px, py, wrap_angle(lane_heading))
        return None

    def _lane_sample_array(self):
        """Rows (x, y, heading rad, 1 off intersections / 0 on them) along every lane line."""
        if self._lane_samples is None:
            rows = []
            for line in self.lane_centre_lines():
                for (x0, y0), (x1, y1) in zip(line[:-1], line[1:]):
                    length = math.hypot(x1 - x0, y1 - y0)
                    heading = math.atan2(y1 - y0, x1 - x0)
                    count = max(1, int(math.ceil(length / LANE_SAMPLE_SPACING)))
                    for k in range(count):
                        px, py = x0 + (x1 - x0) * k / count, y0 + (y1 - y0) * k / count
                        rows.append((px, py, heading,
                                     0.0 if self.is_intersection(px, py) else 1.0))
            self._lane_samples = np.array(rows, dtype=float).reshape(-1, 4)
        return self._lane_samples

    # ------------------------------------------------------------------ drawing support

    def lane_centre_lines(self, arc_segments=16):
        """Lane centre polylines [(x, y), ...] in driving direction, one or more per road tile.

        On intersections only the arc parts nearest to their own corner are returned:
        those are the points where ideal_position is the point itself.
        """
        lines = []
        ts = self.tile_size
        for i, column in enumerate(self._grid):
            for j, tile in enumerate(column):
                x0, y0 = i * ts, j * ts
                if tile.axis == _HORIZONTAL:
                    lines.append([(x0, y0 + INNER_LANE * ts), (x0 + ts, y0 + INNER_LANE * ts)])
                    lines.append([(x0 + ts, y0 + OUTER_LANE * ts), (x0, y0 + OUTER_LANE * ts)])
                elif tile.axis == _VERTICAL:
                    lines.append([(x0 + OUTER_LANE * ts, y0), (x0 + OUTER_LANE * ts, y0 + ts)])
                    lines.append([(x0 + INNER_LANE * ts, y0 + ts), (x0 + INNER_LANE * ts, y0)])
                else:
                    for corner in tile.corners:
                        lines.extend(_arc_lines(tile, corner, ts, arc_segments))
        return lines


# ---------------------------------------------------------------------- geometry helpers

def load_maps(paths):
    """(path, CityMap, None) or (path, None, MapError) per path: the tools that go through many
    maps report a bad one and go on."""
    for path in paths:
        try:
            yield path, CityMap.load(path), None
        except MapError as error:
            yield path, None, error


def _angle_between(a, b):
    """Absolute difference of angles in radians, in [0, pi] (numpy-friendly)."""
    return np.abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def _nearest_corner(corners, x, y):
    if len(corners) == 1:
        return corners[0]
    return min(corners, key=lambda c: (x - c[0]) ** 2 + (y - c[1]) ** 2)


def _straight_pose(axis, x, y, ts):
    """Right-hand traffic: E-bound in the south half, N-bound in the east half."""
    if axis == _HORIZONTAL:
        j = math.floor(y / ts)
        if y / ts - j >= LANE_BOUNDARY:
            return x, (j + OUTER_LANE) * ts, math.pi
        return x, (j + INNER_LANE) * ts, 0.0
    i = math.floor(x / ts)
    if x / ts - i >= LANE_BOUNDARY:
        return (i + OUTER_LANE) * ts, y, math.pi / 2.0
    return (i + INNER_LANE) * ts, y, -math.pi / 2.0


def _arc_pose(corner, x, y, ts):
    """Radial projection onto the lane arc about corner = (x, y, quadrant start deg).

    Right-hand traffic keeps the outer lane (3/4 tile) counter-clockwise about the
    corner and the inner lane (1/4 tile) clockwise.
    """
    dx, dy = x - corner[0], y - corner[1]
    radius = math.hypot(dx, dy)
    if radius < 1e-12:
        angle = math.radians(corner[2] + 45.0)   # on the corner itself: middle of the quadrant
    else:
        angle = math.atan2(dy, dx)
    if radius >= LANE_BOUNDARY * ts:
        lane, turn = OUTER_LANE * ts, math.pi / 2
    else:
        lane, turn = INNER_LANE * ts, -math.pi / 2
    return (corner[0] + lane * math.cos(angle), corner[1] + lane * math.sin(angle),
            wrap_angle(angle + turn))


def _arc_lines(tile, corner, ts, segments):
    """Outer (counter-clockwise) and inner (clockwise) lane arcs about one corner."""
    lines = []
    for radius, clockwise in ((OUTER_LANE, False), (INNER_LANE, True)):
        angles = [math.radians(corner[2] + 90.0 * k / segments) for k in range(segments + 1)]
        if clockwise:
            angles.reverse()
        points = [(corner[0] + radius * ts * math.cos(a), corner[1] + radius * ts * math.sin(a))
                  for a in angles]
        lines.extend(_runs_nearest_to(points, corner, tile.corners))
    return lines


def _runs_nearest_to(points, corner, corners):
    """Consecutive runs of points for which `corner` is the nearest of `corners`."""
    runs, current = [], []
    for point in points:
        if _nearest_corner(corners, *point) is corner:
            current.append(point)
        else:
            if len(current) > 1:
                runs.append(current)
            current = []
    if len(current) > 1:
        runs.append(current)
    return runs


# ---------------------------------------------------------------------- parsing helpers

def _parse_tile_size(data, source):
    if "tile_size" not in data:
        raise MapError(source, "missing 'tile_size' (tile edge length in metres)")
    value = data["tile_size"]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MapError(source, "'tile_size' must be a number of metres, got %r" % (value,))
    if not math.isfinite(value) or value <= 0:
        raise MapError(source, "'tile_size' must be positive and finite, got %r" % (value,))
    return float(value)


def _parse_rows(data, source):
    if "tiles" not in data:
        raise MapError(source, "missing 'tiles' (list of rows of tile strings)")
    rows = data["tiles"]
    if not isinstance(rows, list) or not rows:
        raise MapError(source, "'tiles' must be a non-empty list of rows, got %r" % (rows,))
    for index, row in enumerate(rows):
        if not isinstance(row, list) or not row:
            raise MapError(source, "'tiles' row %d must be a non-empty list of tile strings, "
                                   "got %r" % (index, row))
        if len(row) != len(rows[0]):
            raise MapError(source, "ragged 'tiles': row %d has %d tiles but row 0 has %d"
                           % (index, len(row), len(rows[0])))
    return rows


def _parse_tile(text, row, col, source):
    where = "tile at row %d, column %d" % (row, col)
    if not isinstance(text, str):
        raise MapError(source, "%s must be a string like 'straight/E', got %r" % (where, text))
    kind, _, orientation = text.partition("/")
    if kind not in KINDS:
        raise MapError(source, "%s: unknown kind %r in %r (known: %s)"
                       % (where, kind, text, ", ".join(KINDS)))
    if not orientation:
        orientation = "E"
    if orientation not in ORIENTATIONS:
        raise MapError(source, "%s: unknown orientation %r in %r (known: E, N, W, S)"
                       % (where, orientation, text))
    return kind, orientation


def _make_tile(kind, orientation, i, j, ts):
    axis = _NO_STRAIGHT
    if kind == "straight":
        axis = _HORIZONTAL if orientation in ("E", "W") else _VERTICAL
    corners = tuple(((i + cx) * ts, (j + cy) * ts, _QUADRANT_START_DEG[(cx, cy)])
                    for cx, cy in _ARC_CORNERS.get(kind, {}).get(orientation, ()))
    return _Tile(kind, orientation, axis, corners)


def _parse_floor_tags(objects, source):
    if objects is None:
        return []
    if isinstance(objects, dict):
        items = list(objects.items())
    elif isinstance(objects, list):
        items = [(str(index), obj) for index, obj in enumerate(objects)]
    else:
        raise MapError(source, "'objects' must be a mapping, got %s" % type(objects).__name__)
    tags = []
    for name, obj in items:
        if not isinstance(obj, dict) or obj.get("kind") != "floor_tag":
            continue
        try:
            pose = obj["pose"]["~SE2Transform"]
            tag = obj["tag"]["~TagInstance"]
            tags.append({
                "tag_id": int(tag["tag_id"]),
                "x": float(pose["p"][0]),
                "y": float(pose["p"][1]),
                "theta_deg": wrap_degrees(float(pose.get("theta_deg", 0.0))),
                "size": float(tag["size"]),
            })
        except (KeyError, IndexError, TypeError, ValueError) as error:
            raise MapError(source, "floor tag object %r is malformed (%s: %s); expected "
                                   "pose.~SE2Transform.{p, theta_deg} and "
                                   "tag.~TagInstance.{tag_id, size}"
                           % (name, type(error).__name__, error)) from None
    return tags
