"""Picture of a CityMap, because people check maps by looking at them.

Tiles coloured by kind (on curves and intersections only the part the map counts as
road), lane centre lines with driving-direction arrows, floor tags with their ids.
"""
import math

import cv2
import numpy as np

from city_rescue.common.city_map import ROAD_KINDS

# BGR colours
TILE_COLOURS = {
    "straight": (96, 96, 96),
    "curve_left": (120, 92, 70),
    "curve_right": (140, 100, 60),
    "3way_left": (70, 100, 140),
    "3way_right": (60, 110, 170),
    "4way": (80, 70, 150),
    "asphalt": (45, 45, 45),
    "floor": (170, 200, 215),
    "grass": (70, 150, 70),
    "calibration_tile": (215, 215, 215),
}
OFF_ROAD_PART = (150, 170, 180)   # corners of curve / 3-way tiles outside the road
LANE_COLOUR = (40, 220, 255)
GRID_COLOUR = (200, 200, 200)
TEXT_COLOUR = (20, 20, 20)
BACKGROUND = (255, 255, 255)
MARGIN_PX = 50
LEGEND_PX = 100
MAX_IMAGE_PX = 2400


def render_map(city_map, pixels_per_tile=150):
    """BGR image (numpy array) of the map."""
    tiles_max = max(city_map.width, city_map.height)
    pixels_per_tile = max(40, min(pixels_per_tile, MAX_IMAGE_PX // tiles_max))
    canvas = _Canvas(city_map, pixels_per_tile)
    for i in range(city_map.width):
        for j in range(city_map.height):
            canvas.draw_tile(i, j)
    canvas.draw_grid()
    for line in city_map.lane_centre_lines():
        canvas.draw_lane(line)
    for tag in city_map.floor_tags:
        canvas.draw_tag(tag)
    canvas.draw_title_and_legend()
    return canvas.image


def write_png(city_map, path, pixels_per_tile=150):
    """Render and write a PNG; raises OSError when the file cannot be written."""
    if not cv2.imwrite(str(path), render_map(city_map, pixels_per_tile)):
        raise OSError("cannot write image %s" % path)


class _Canvas:
    def __init__(self, city_map, pixels_per_tile):
        self.map = city_map
        self.scale = pixels_per_tile / city_map.tile_size   # pixels per metre
        self.ppt = pixels_per_tile
        width = 2 * MARGIN_PX + city_map.width * pixels_per_tile
        height = 2 * MARGIN_PX + city_map.height * pixels_per_tile + LEGEND_PX
        self.image = np.full((height, width, 3), BACKGROUND, dtype=np.uint8)
        self.font_scale = max(0.35, pixels_per_tile / 300.0)

    def px(self, x, y):
        """Pixel of map point (x, y): y up in the map is up in the picture."""
        top = self.map.height * self.map.tile_size
        return (int(round(MARGIN_PX + x * self.scale)),
                int(round(MARGIN_PX + (top - y) * self.scale)))

    def draw_tile(self, i, j):
        ts = self.map.tile_size
        kind = self.map.tile_kind(i, j)
        x0, y0 = i * ts, j * ts
        top_left, bottom_right = self.px(x0, y0 + ts), self.px(x0 + ts, y0)
        colour = TILE_COLOURS[kind]
        if kind in ROAD_KINDS and kind != "straight" and kind != "4way":
            self._fill_road_part(i, j, colour)
        else:
            cv2.rectangle(self.image, top_left, bottom_right, colour, -1)
        if kind == "calibration_tile":
            self._checkerboard(top_left)
        label = "%d,%d %s/%s" % (i, j, _short(kind), self.map.tile_orientation(i, j))
        light = kind in ("floor", "calibration_tile", "grass")
        cv2.putText(self.image, label, (top_left[0] + 4, top_left[1] + int(14 * self.font_scale / 0.5)),
                    cv2.FONT_HERSHEY_SIMPLEX, self.font_scale * 0.8,
                    TEXT_COLOUR if light else (235, 235, 235), 1, cv2.LINE_AA)

    def _fill_road_part(self, i, j, colour):
        """Colour the part of the tile within one tile of an arc corner (the on-road part)."""
        ts = self.map.tile_size
        samples = (np.arange(self.ppt) + 0.5) / self.ppt * ts
        xs, ys = np.meshgrid(i * ts + samples, (j + 1) * ts - samples)
        nearest = np.full(xs.shape, np.inf)
        for cx, cy in self.map.tile_arc_corners(i, j):
            nearest = np.minimum(nearest, np.hypot(xs - cx, ys - cy))
        block = np.where((nearest <= ts)[:, :, None], np.array(colour, dtype=np.uint8),
                         np.array(OFF_ROAD_PART, dtype=np.uint8))
        c0, r0 = self.px(i * ts, (j + 1) * ts)
        self.image[r0:r0 + self.ppt, c0:c0 + self.ppt] = block

    def _checkerboard(self, top_left):
        squares = 6
        side = self.ppt / squares
        for r in range(squares):
            for c in range(squares):
                if (r + c) % 2:
                    p0 = (int(top_left[0] + c * side), int(top_left[1] + r * side))
                    p1 = (int(top_left[0] + (c + 1) * side), int(top_left[1] + (r + 1) * side))
                    cv2.rectangle(self.image, p0, p1, (60, 60, 60), -1)

    def draw_grid(self):
        ts = self.map.tile_size
        for i in range(self.map.width + 1):
            cv2.line(self.image, self.px(i * ts, 0), self.px(i * ts, self.map.height * ts),
                     GRID_COLOUR, 1)
        for j in range(self.map.height + 1):
            cv2.line(self.image, self.px(0, j * ts), self.px(self.map.width * ts, j * ts),
                     GRID_COLOUR, 1)
        for i in range(self.map.width + 1):
            u, v = self.px(i * ts, 0)
            cv2.putText(self.image, "%.2f" % (i * ts), (u - 14, v + 18),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.4, TEXT_COLOUR, 1, cv2.LINE_AA)
        for j in range(self.map.height + 1):
            u, v = self.px(0, j * ts)
            cv2.putText(self.image, "%.2f" % (j * ts), (u - 46, v + 4),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.4, TEXT_COLOUR, 1, cv2.LINE_AA)

    def draw_lane(self, line):
        points = np.array([self.px(x, y) for x, y in line], dtype=np.int32)
        thickness = max(2, self.ppt // 60)
        cv2.polylines(self.image, [points], False, LANE_COLOUR, thickness, cv2.LINE_AA)
        start, end = _point_along(line, 0.35), _point_along(line, 0.65)
        cv2.arrowedLine(self.image, self.px(*start), self.px(*end), LANE_COLOUR,
                        thickness + 1, cv2.LINE_AA, tipLength=0.6)

    def draw_tag(self, tag):
        half = max(4, int(tag["size"] * self.scale / 2))
        u, v = self.px(tag["x"], tag["y"])
        cv2.rectangle(self.image, (u - half, v - half), (u + half, v + half), (0, 0, 0), -1)
        cv2.rectangle(self.image, (u - half, v - half), (u + half, v + half), (255, 255, 255), 1)
        theta = math.radians(tag["theta_deg"])
        tip = (int(round(u + 2 * half * math.cos(theta))), int(round(v - 2 * half * math.sin(theta))))
        cv2.line(self.image, (u, v), tip, (0, 0, 255), 2, cv2.LINE_AA)
        cv2.putText(self.image, str(tag["tag_id"]), (u + half + 2, v - half - 2),
                    cv2.FONT_HERSHEY_SIMPLEX, self.font_scale * 0.9, (0, 0, 200), 2, cv2.LINE_AA)

    def draw_title_and_legend(self):
        m = self.map
        title = "%s: %d x %d tiles of %.3f m" % (m.name, m.width, m.height, m.tile_size)
        cv2.putText(self.image, title, (MARGIN_PX, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.55,
                    TEXT_COLOUR, 1, cv2.LINE_AA)
        top = self.image.shape[0] - LEGEND_PX + 25
        u = MARGIN_PX
        row_width = self.image.shape[1] - MARGIN_PX
        for kind, colour in TILE_COLOURS.items():
            if u + 130 > row_width:
                u, top = MARGIN_PX, top + 22
            cv2.rectangle(self.image, (u, top - 12), (u + 16, top + 4), colour, -1)
            cv2.rectangle(self.image, (u, top - 12), (u + 16, top + 4), (0, 0, 0), 1)
            cv2.putText(self.image, kind, (u + 20, top), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                        TEXT_COLOUR, 1, cv2.LINE_AA)
            u += 30 + 9 * len(kind)
        cv2.putText(self.image, "frame map: x east, y north (m), origin SW; arrows = driving direction",
                    (MARGIN_PX, top + 24), cv2.FONT_HERSHEY_SIMPLEX, 0.4, TEXT_COLOUR, 1, cv2.LINE_AA)


def _short(kind):
    return {"straight": "S", "curve_left": "CL", "curve_right": "CR", "3way_left": "3L",
            "3way_right": "3R", "4way": "4", "asphalt": "asph", "floor": "floor",
            "grass": "grass", "calibration_tile": "calib"}[kind]


def _point_along(line, fraction):
    """Point at `fraction` of the polyline's length."""
    lengths = [math.dist(a, b) for a, b in zip(line, line[1:])]
    remaining = fraction * sum(lengths)
    for (a, b), length in zip(zip(line, line[1:]), lengths):
        if remaining <= length and length > 0:
            t = remaining / length
            return a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        remaining -= length
    return line[-1]
