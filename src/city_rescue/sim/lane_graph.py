"""Lane graph of a gd1 map, built from the tile rules of docs/maps.md alone.

The simulator judges where the lanes are independently of the rescue's own city
map module, so a geometry bug there cannot hide itself. Every drivable tile has
"arms" (the edges a road crosses); a lane segment enters through one arm and
leaves through another: a line when the arms face each other, else a quarter
arc about the corner between them (left turns on the outer radius, right turns
on the inner one; right-hand traffic).
"""
import functools
import math
from dataclasses import dataclass, field

import yaml

from city_rescue.common.angles import wrap_angle


DRIVABLE_KINDS = ("straight", "curve_left", "curve_right", "3way_left", "3way_right", "4way")
INTERSECTION_KINDS = ("3way_left", "3way_right", "4way")
HEADING_OF_LETTER = {"E": 0, "N": 90, "W": 180, "S": 270}
PHYSICAL_LANE_OFFSET = 0.165  # m from the road edge to the lane centre (markings of docs/interfaces.md)



def _unit(heading_deg):
    rad = math.radians(heading_deg)
    return round(math.cos(rad)), round(math.sin(rad))


def tile_arms(kind, heading_deg):
    """Outward headings (deg, 0..270) of the edges the road of a tile crosses."""
    h = heading_deg % 360
    arms = {
        "straight": (h, h + 180),
        "curve_left": (h + 180, h + 90),
        "curve_right": (h + 180, h + 270),
        "3way_left": (h, h + 180, h + 90),
        "3way_right": (h, h + 180, h + 270),
        "4way": (0, 90, 180, 270),
    }.get(kind, ())
    return tuple(sorted({a % 360 for a in arms}))


@dataclass
class Projection:
    """Where a point lies relative to a lane segment (LanePose convention: d > 0 is left)."""
    s: float             # arc length along the segment, clamped to [0, length]
    d: float             # signed lateral offset, m, > 0 left of the lane centre
    heading: float       # lane tangent at s, rad
    curvature: float     # 1/m, > 0 turning left
    beyond: float        # how far the point lies past either end (0 inside), m


@dataclass
class LaneSegment:
    index: int
    tile: tuple          # (i, j)
    tile_kind: str
    heading_in: int      # deg, driving direction when entering
    heading_out: int     # deg, driving direction when leaving
    start: tuple
    end: tuple
    length: float
    centre: tuple = None  # arc centre (None for a line)
    radius: float = 0.0
    turn: str = "straight"  # straight, left, right
    successors: list = field(default_factory=list)

    @property
    def in_intersection(self):
        return self.tile_kind in INTERSECTION_KINDS

    @property
    def curvature(self):
        if self.centre is None:
            return 0.0
        return (1.0 if self.turn == "left" else -1.0) / self.radius

    def _arc_start_angle(self):
        return math.atan2(self.start[1] - self.centre[1], self.start[0] - self.centre[0])

    def point_at(self, s):
        """(x, y, heading rad) at arc length s (clamped)."""
        s = min(max(s, 0.0), self.length)
        if self.centre is None:
            h = math.radians(self.heading_in)
            return (self.start[0] + s * math.cos(h), self.start[1] + s * math.sin(h), wrap_angle(h))
        sign = 1.0 if self.turn == "left" else -1.0
        angle = self._arc_start_angle() + sign * s / self.radius
        return (self.centre[0] + self.radius * math.cos(angle),
                self.centre[1] + self.radius * math.sin(angle),
                wrap_angle(angle + sign * math.pi / 2.0))

    @functools.cached_property
    def _geometry(self):
        """project()'s constants: (ux, uy, heading) of a line, (sign, start angle, sweep) of an
        arc (a segment is fixed once the graph is built; the truth projects every bot on the
        segments around it 25 times per sim second)."""
        if self.centre is None:
            h = math.radians(self.heading_in)
            return math.cos(h), math.sin(h), wrap_angle(h)
        return 1.0 if self.turn == "left" else -1.0, self._arc_start_angle(), self.length / self.radius

    def project(self, x, y):
        if self.centre is None:
            ux, uy, heading = self._geometry
            dx, dy = x - self.start[0], y - self.start[1]
            along = dx * ux + dy * uy
            s = min(max(along, 0.0), self.length)
            beyond = max(-along, along - self.length, 0.0)
            return Projection(s, ux * dy - uy * dx, heading, 0.0, beyond)
        sign, start_angle, full = self._geometry
        dx, dy = x - self.centre[0], y - self.centre[1]
        dist = math.hypot(dx, dy)
        swept = sign * wrap_angle(math.atan2(dy, dx) - start_angle)
        t = min(max(swept, 0.0), full)
        beyond = max(-swept, swept - full, 0.0) * self.radius
        d = sign * (self.radius - dist)
        return Projection(t * self.radius, d, wrap_angle(start_angle + sign * (t + math.pi / 2.0)),
                          self.curvature, beyond)


class LaneGraph:
    """All lane segments of a map and how they connect."""

    def __init__(self, tiles, tile_size, lane_offset=PHYSICAL_LANE_OFFSET):
        """tiles: {(i, j): (kind, heading_deg)} for every tile; tile_size in m."""
        if not 0.0 < lane_offset < tile_size / 2.0:
            raise ValueError("lane offset %.3f m must lie in (0, tile_size/2)" % lane_offset)
        self.tiles = dict(tiles)
        self.tile_size = float(tile_size)
        self.lane_offset = float(lane_offset)
        self._reachable = {}        # segment index -> reachable(index)
        self.width = 1 + max(i for i, _ in self.tiles)
        self.height = 1 + max(j for _, j in self.tiles)
        self.segments = []
        self.by_tile = {}
        for (i, j), (kind, heading) in sorted(self.tiles.items()):
            arms = tile_arms(kind, heading)
            for entry in arms:
                for exit_arm in arms:
                    if exit_arm != entry:
                        self._add_segment(i, j, kind, (entry + 180) % 360, exit_arm)
        for seg in self.segments:
            di, dj = _unit(seg.heading_out)
            nxt = (seg.tile[0] + di, seg.tile[1] + dj)
            seg.successors = [other.index for other in self.by_tile.get(nxt, [])
                              if other.heading_in == seg.heading_out]

    @classmethod
    def from_yaml(cls, path, lane_offset=PHYSICAL_LANE_OFFSET):
        """Load a gd1 map file; a bad file raises ValueError naming the file and the problem."""
        try:
            with open(path) as stream:
                data = yaml.safe_load(stream)
        except (OSError, yaml.YAMLError) as err:
            raise ValueError("%s: cannot read map (%s)" % (path, err))
        if not isinstance(data, dict) or "tiles" not in data or "tile_size" not in data:
            raise ValueError("%s: a gd1 map needs 'tiles' and 'tile_size'" % path)
        return cls(parse_tiles(data["tiles"], path), float(data["tile_size"]), lane_offset)

    def _add_segment(self, i, j, kind, heading_in, heading_out):
        ts, half = self.tile_size, self.tile_size / 2.0
        lateral = half - self.lane_offset
        cx, cy = (i + 0.5) * ts, (j + 0.5) * ts
        uin, uout = _unit(heading_in), _unit(heading_out)
        start = (cx - uin[0] * half + uin[1] * lateral, cy - uin[1] * half - uin[0] * lateral)
        end = (cx + uout[0] * half + uout[1] * lateral, cy + uout[1] * half - uout[0] * lateral)
        turn_deg = (heading_out - heading_in) % 360
        seg = LaneSegment(len(self.segments), (i, j), kind, heading_in, heading_out, start, end, ts)
        if turn_deg != 0:
            seg.turn = "left" if turn_deg == 90 else "right"
            seg.centre = (cx - uin[0] * half + uout[0] * half, cy - uin[1] * half + uout[1] * half)
            seg.radius = math.hypot(start[0] - seg.centre[0], start[1] - seg.centre[1])
            seg.length = seg.radius * math.pi / 2.0
        self.segments.append(seg)
        self.by_tile.setdefault((i, j), []).append(seg)

    def ends_at_stop_line(self, seg):
        """Whether a bot driving this segment stops at a stop line at its end: it leads only
        into intersection turns (the rule of sim.intersection)."""
        return (not seg.in_intersection and bool(seg.successors)
                and all(self.segments[k].in_intersection for k in seg.successors))

    @functools.cached_property
    def lane_ahead(self):
        """Per segment, the most lane a bot entering it can drive before it stands at a dead end
        (a lane that leaves the map, m; inf where a loop is reachable). Dead ends first, then
        every segment whose successors all have a finite length."""
        room = [None] * len(self.segments)
        left = [len(seg.successors) for seg in self.segments]
        before = {seg.index: [] for seg in self.segments}
        for seg in self.segments:
            for k in seg.successors:
                before[k].append(seg.index)
        todo = [seg.index for seg in self.segments if not seg.successors]
        while todo:
            index = todo.pop()
            seg = self.segments[index]
            room[index] = seg.length + max((room[k] for k in seg.successors), default=0.0)
            for earlier in before[index]:
                left[earlier] -= 1
                if left[earlier] == 0:
                    todo.append(earlier)
        return [math.inf if r is None else r for r in room]

    def reachable(self, index):
        """Indices of the segments a bot on segment `index` can drive into (itself excluded
        unless a loop leads back to it); computed once per segment, in this graph (a method
        lru_cache would keep every graph of a long benchmark alive)."""
        cache = self._reachable
        if index not in cache:
            seen, todo = set(), list(self.segments[index].successors)
            while todo:
                k = todo.pop()
                if k not in seen:
                    seen.add(k)
                    todo.extend(self.segments[k].successors)
            cache[index] = frozenset(seen)
        return cache[index]

    def tile_at(self, x, y):
        """(i, j) of the tile under a point, or None off the map."""
        i, j = math.floor(x / self.tile_size), math.floor(y / self.tile_size)
        if 0 <= i < self.width and 0 <= j < self.height:
            return i, j
        return None

    def tile_kind(self, tile):
        return self.tiles[tile][0] if tile in self.tiles else ""

    def inside_map(self, x, y):
        return 0.0 <= x <= self.width * self.tile_size and 0.0 <= y <= self.height * self.tile_size

    def on_road(self, x, y):
        """On the road surface: a drivable tile, except beyond the outer edge of a curve."""
        tile = self.tile_at(x, y)
        if tile is None or self.tile_kind(tile) not in DRIVABLE_KINDS:
            return False
        for seg in self.by_tile[tile]:
            if seg.centre is not None and self.tile_kind(tile).startswith("curve"):
                return math.hypot(x - seg.centre[0], y - seg.centre[1]) <= self.tile_size
        return True

    def nearest_lane(self, x, y, theta, max_heading_diff=math.pi / 2.0, tiles=None):
        """(segment, projection) of the closest lane whose direction is within max_heading_diff
        of theta, searched on the given tiles (default: the tile under the point and its
        neighbours), then on the whole map; (None, None) when there is none."""
        if tiles is None:
            tile = self.tile_at(x, y)
            tiles = [] if tile is None else [(tile[0] + di, tile[1] + dj)
                                             for di in (-1, 0, 1) for dj in (-1, 0, 1)]
        nearby = [seg for t in tiles for seg in self.by_tile.get(t, [])]
        best, best_proj = self._nearest_among(nearby, x, y, theta, max_heading_diff)
        if best is None:
            best, best_proj = self._nearest_among(self.segments, x, y, theta, max_heading_diff)
        return best, best_proj

    @staticmethod
    def _nearest_among(candidates, x, y, theta, max_heading_diff):
        best, best_proj, best_cost = None, None, float("inf")
        for seg in candidates:
            proj = seg.project(x, y)
            if abs(wrap_angle(theta - proj.heading)) > max_heading_diff:
                continue
            cost = math.hypot(proj.d, proj.beyond)
            if cost < best_cost:
                best, best_proj, best_cost = seg, proj, cost
        return best, best_proj


def parse_tiles(rows, source="map"):
    """YAML tile rows (row 0 north) -> {(i, j): (kind, heading_deg)}; j grows northward."""
    if not isinstance(rows, list) or not rows or not all(isinstance(r, list) for r in rows):
        raise ValueError("%s: 'tiles' must be a non-empty list of rows" % source)
    width = len(rows[0])
    height = len(rows)
    tiles = {}
    for row_index, row in enumerate(rows):
        if len(row) != width:
            raise ValueError("%s: tile row %d has %d tiles, row 0 has %d" % (source, row_index, len(row), width))
        for i, text in enumerate(row):
            kind, _, letter = str(text).partition("/")
            letter = letter or "E"
            if letter not in HEADING_OF_LETTER:
                raise ValueError("%s: tile %r at row %d col %d has an unknown orientation" % (source, text, row_index, i))
            tiles[(i, height - 1 - row_index)] = (kind, HEADING_OF_LETTER[letter])
    return tiles
