"""Synthetic watchtower images: what a tower camera would see of the city floor and the bots.

The real AprilTag detector has to find the tags in these images, so tags are real
tag36h11 bitmaps (OpenCV's copy of the AprilTag dictionary), drawn where a pinhole
camera puts them and then bent by the tower's plumb_bob distortion.

Cheap by construction: every flat thing (the floor texture, each tag, each bot's roof
plate) is a plane, and a plane maps to an undistorted image by a homography. The floor
and its ground tags never move, so each tower renders them once into a wide undistorted
"render camera" image; a frame copies that, warps each bot's roof tag into its bounding
box, and applies the lens distortion of the whole image with one precomputed cv2.remap.

Tag frame (AprilTag library convention, the one AprilTagExtended.transform uses here):
origin at the tag centre, x to the right and y down on the upright tag image, z into
the tag. A floor tag at map (x, y, theta) has orientation Rz(theta) * Rx(180 deg); a
bot's roof tag sits where the localization's city_rescue.localization.bot_pose.TagMount says (0.13 m
up, z down), so rendered frames and the pose chain agree by construction.
"""
import math

import cv2
import numpy as np

from city_rescue.localization.bot_pose import TagMount
from city_rescue.common.city_map import INTERSECTION_KINDS, ROAD_KINDS
from city_rescue.common.duckiebot_body import BOT_LENGTH, BOT_WIDTH, BOX_CENTRE_BEHIND_AXIS
from city_rescue.common.pose_math import make_transform, rot_x, rot_z

TAG_BLACK_SIZE = 0.065      # m, edge of the black square every lab tag has
TAG_DATA_CELLS = 8          # black border + 6 x 6 data bits
TAG_PRINTED_CELLS = 10      # plus the white border of the printed tag
BOT_BOX_OFFSET = -BOX_CENTRE_BEHIND_AXIS   # m, box centre along the heading from the wheel axis

# Grey levels of an 8-bit camera looking at a Duckietown floor.
ROAD_GREY = 40
ASPHALT_GREY = 55
LAB_FLOOR_GREY = 125
GRASS_GREY = 95
WHITE_LINE_GREY = 215
YELLOW_LINE_GREY = 165
RED_LINE_GREY = 75
BOT_PLATE_GREY = 30
TAG_WHITE = 230
TAG_BLACK = 20

WHITE_LINE_WIDTH = 0.05     # m (docs/interfaces.md / docs/maps.md)
YELLOW_LINE_WIDTH = 0.025
YELLOW_DASH = 0.05          # m dash and gap along the centre line
STOP_LINE_WIDTH = 0.05

_TAG_DICTIONARY = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)


def tag_bitmap(tag_id, cell_px):
    """Upright printed tag image (white border included), `cell_px` pixels per cell.

    OpenCV stores the AprilTag codes rotated by 180 deg with respect to the AprilTag
    library's upright image, hence the rotation: with it the detector's corner order
    (and so the tag frame) matches the frame this module renders.
    """
    size = TAG_DATA_CELLS * cell_px
    if hasattr(cv2.aruco, "generateImageMarker"):
        marker = cv2.aruco.generateImageMarker(_TAG_DICTIONARY, int(tag_id), size)
    else:
        marker = cv2.aruco.drawMarker(_TAG_DICTIONARY, int(tag_id), size)
    marker = np.where(np.rot90(marker, 2) > 127, TAG_WHITE, TAG_BLACK).astype(np.uint8)
    return cv2.copyMakeBorder(marker, cell_px, cell_px, cell_px, cell_px,
                              cv2.BORDER_CONSTANT, value=TAG_WHITE)


def floor_tag_transform(x, y, theta_deg, height=0.0):
    """4x4 map <- tag of a tag lying face up at (x, y, height), yaw theta_deg."""
    return make_transform(rot_z(math.radians(theta_deg)) @ rot_x(math.pi), [x, y, height])


def roof_tag_transform(x, y, theta, mount=TagMount()):
    """4x4 map <- tag of the roof tag of a bot at (x, y) heading theta (radians)."""
    return make_transform(rot_z(theta), [x, y, 0.0]) @ mount.base_from_tag


def tag_corners(black_size=TAG_BLACK_SIZE):
    """Corners of the black square in the tag frame, in the AprilTag detector's order.

    The order (-s, s), (s, s), (s, -s), (-s, -s) is both the detector's p[0..3] and
    the order cv2.SOLVEPNP_IPPE_SQUARE requires.
    """
    s = black_size / 2.0
    return np.array([[-s, s, 0.0], [s, s, 0.0], [s, -s, 0.0], [-s, -s, 0.0]])


class FloorTexture:
    """Top-down grey image of the city floor (tiles and lane markings), map-aligned."""

    def __init__(self, city_map, px_per_m=400.0, margin=1.0):
        self.px_per_m = float(px_per_m)
        self.margin = float(margin)
        self.extent = (city_map.width * city_map.tile_size, city_map.height * city_map.tile_size)
        width = int(math.ceil((self.extent[0] + 2 * margin) * px_per_m))
        height = int(math.ceil((self.extent[1] + 2 * margin) * px_per_m))
        self.image = np.full((height, width), LAB_FLOOR_GREY, np.uint8)
        for i in range(city_map.width):
            for j in range(city_map.height):
                _draw_tile(self, city_map.tile_kind(i, j), city_map.tile_orientation(i, j),
                           i * city_map.tile_size, j * city_map.tile_size, city_map.tile_size)

    @property
    def map_from_pixel(self):
        """3x3 affine (homogeneous) taking texture pixel (col, row, 1) to map (x, y, 1)."""
        scale = 1.0 / self.px_per_m
        top = self.extent[1] + self.margin
        return np.array([[scale, 0.0, -self.margin + 0.5 * scale],
                         [0.0, -scale, top - 0.5 * scale],
                         [0.0, 0.0, 1.0]])

    def to_pixels(self, points):
        """Texture pixel coordinates (N, 2) of map points (N, 2), for OpenCV drawing."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        cols = (points[:, 0] + self.margin) * self.px_per_m - 0.5
        rows = (self.extent[1] + self.margin - points[:, 1]) * self.px_per_m - 0.5
        return np.stack([cols, rows], axis=1)

    def polygon(self, corners, grey):
        pixels = np.round(self.to_pixels(corners) * 16).astype(np.int32)
        cv2.fillPoly(self.image, [pixels], int(grey), cv2.LINE_AA, shift=4)

    def band(self, start, end, width, grey):
        """A straight painted line of `width` m between two map points."""
        start, end = np.asarray(start, float), np.asarray(end, float)
        direction = end - start
        length = np.linalg.norm(direction)
        if length <= 0:
            return
        normal = np.array([-direction[1], direction[0]]) / length * width / 2.0
        self.polygon([start + normal, end + normal, end - normal, start - normal], grey)

    def arc(self, centre, radius, start_deg, width, grey, dashed=False):
        """A quarter-circle painted line (counter-clockwise from start_deg, map frame)."""
        steps = max(8, int(radius * math.pi / 2 / 0.01))
        angles = np.radians(np.linspace(start_deg, start_deg + 90.0, steps + 1))
        points = np.stack([centre[0] + radius * np.cos(angles),
                           centre[1] + radius * np.sin(angles)], axis=1)
        for k in range(steps):
            if dashed and int(k * radius * (math.pi / 2) / steps / YELLOW_DASH) % 2:
                continue
            self.band(points[k], points[k + 1], width, grey)


def _draw_tile(texture, kind, orientation, x0, y0, size):
    """Paint one tile: background, then its markings in the tile's rotated local frame."""
    corners = [(x0, y0), (x0 + size, y0), (x0 + size, y0 + size), (x0, y0 + size)]
    background = {"asphalt": ASPHALT_GREY, "floor": LAB_FLOOR_GREY, "grass": GRASS_GREY,
                  "calibration_tile": LAB_FLOOR_GREY}.get(kind, ROAD_GREY)
    texture.polygon(corners, background)
    if kind not in ROAD_KINDS:
        return
    quarter_turns = {"E": 0, "N": 1, "W": 2, "S": 3}.get(orientation or "E", 0)
    centre = np.array([x0 + size / 2.0, y0 + size / 2.0])
    angle = quarter_turns * math.pi / 2.0
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])

    def local(u, v):
        """Map point of tile-local (u, v) in [0, 1]^2 of the orientation-E tile."""
        return centre + rotation @ (np.array([u, v]) - 0.5) * size

    edge = WHITE_LINE_WIDTH / 2.0 / size
    mid_width = YELLOW_LINE_WIDTH
    if kind == "straight":
        texture.band(local(0, edge), local(1, edge), WHITE_LINE_WIDTH, WHITE_LINE_GREY)
        texture.band(local(0, 1 - edge), local(1, 1 - edge), WHITE_LINE_WIDTH, WHITE_LINE_GREY)
        dashes = int(round(size / (2 * YELLOW_DASH)))
        for k in range(dashes):
            start = (2 * k + 0.5) * YELLOW_DASH / size
            texture.band(local(start, 0.5), local(start + YELLOW_DASH / size, 0.5),
                         mid_width, YELLOW_LINE_GREY)
        return
    corner_uv = {"curve_left": [(0, 1)], "curve_right": [(0, 0)],
                 "3way_left": [(0, 1), (1, 1)], "3way_right": [(0, 0), (1, 0)],
                 "4way": [(0, 0), (1, 0), (1, 1), (0, 1)]}[kind]
    start_of = {(0, 0): 0.0, (1, 0): 90.0, (1, 1): 180.0, (0, 1): 270.0}
    for uv in corner_uv:
        corner = local(*uv)
        start = start_of[uv] + math.degrees(angle)
        texture.arc(corner, WHITE_LINE_WIDTH / 2.0, start, WHITE_LINE_WIDTH, WHITE_LINE_GREY)
        if kind.startswith("curve"):
            texture.arc(corner, size / 2.0, start, mid_width, YELLOW_LINE_GREY, dashed=True)
            texture.arc(corner, size - WHITE_LINE_WIDTH / 2.0, start, WHITE_LINE_WIDTH,
                        WHITE_LINE_GREY)
    if kind in ("3way_left", "3way_right"):
        v = edge if kind == "3way_left" else 1 - edge
        texture.band(local(0, v), local(1, v), WHITE_LINE_WIDTH, WHITE_LINE_GREY)
    if kind in INTERSECTION_KINDS:
        # Stop lines across the incoming right-hand lane of every open arm.
        arms = {"3way_left": ("W", "E", "N"), "3way_right": ("W", "E", "S"),
                "4way": ("W", "E", "N", "S")}[kind]
        w = STOP_LINE_WIDTH / size
        near, far = WHITE_LINE_WIDTH / size, 0.5
        stop_lines = {"W": ((w / 2, near), (w / 2, far)),
                      "E": ((1 - w / 2, 1 - near), (1 - w / 2, 1 - far)),
                      "N": ((near, 1 - w / 2), (far, 1 - w / 2)),
                      "S": ((1 - near, w / 2), (1 - far, w / 2))}
        for arm in arms:
            start, end = stop_lines[arm]
            texture.band(local(*start), local(*end), STOP_LINE_WIDTH, RED_LINE_GREY)


class TowerRenderer:
    """Renders one watchtower's distorted grayscale frames of the floor and the bots."""

    def __init__(self, tower, city_map, floor_texture=None, tag_black_size=TAG_BLACK_SIZE,
                 mount=TagMount()):
        self.tower = tower
        self.camera = tower.camera
        self.tag_black_size = tag_black_size
        self.mount = mount
        self._camera_from_map = tower.camera_from_map
        self._build_render_camera()
        texture = floor_texture or FloorTexture(city_map)
        self._static = self._render_floor(texture)
        for tag in city_map.floor_tags:
            self._draw_tag(self._static, tag["tag_id"],
                           floor_tag_transform(tag["x"], tag["y"], tag["theta_deg"]))

    def _build_render_camera(self):
        """Undistorted pinhole camera covering every output pixel, and the remap into it."""
        camera = self.camera
        k, d = camera.matrix, camera.distortion
        cols, rows = np.meshgrid(np.arange(camera.width, dtype=np.float64),
                                 np.arange(camera.height, dtype=np.float64))
        pixels = np.stack([cols.ravel(), rows.ravel()], axis=1).reshape(-1, 1, 2)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-10)
        normalized = cv2.undistortPointsIter(pixels, k, d, None, None, criteria).reshape(-1, 2)
        low = normalized.min(axis=0)
        high = normalized.max(axis=0)
        fx, fy = k[0, 0], k[1, 1]
        self._render_size = (int(math.ceil((high[0] - low[0]) * fx)) + 4,
                             int(math.ceil((high[1] - low[1]) * fy)) + 4)
        self._render_k = np.array([[fx, 0.0, -low[0] * fx + 2.0],
                                   [0.0, fy, -low[1] * fy + 2.0],
                                   [0.0, 0.0, 1.0]])
        map_x = (normalized[:, 0] * fx + self._render_k[0, 2]).reshape(camera.height, camera.width)
        map_y = (normalized[:, 1] * fy + self._render_k[1, 2]).reshape(camera.height, camera.width)
        self._map1, self._map2 = cv2.convertMaps(map_x.astype(np.float32),
                                                 map_y.astype(np.float32), cv2.CV_16SC2)

    def _plane_homography(self, map_from_plane):
        """3x3 homography: plane (x, y, 1) of a 4x4 map <- plane transform -> render pixel."""
        camera_from_plane = self._camera_from_map @ map_from_plane
        basis = camera_from_plane[:3, [0, 1, 3]]
        return self._render_k @ basis

    def _render_floor(self, texture):
        homography = self._plane_homography(np.eye(4)) @ texture.map_from_pixel
        image = cv2.warpPerspective(texture.image, homography, self._render_size,
                                    flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                    borderValue=LAB_FLOOR_GREY)
        # Pixels whose ray does not reach the floor (above the horizon) see the lab wall.
        cols, rows = np.meshgrid(np.arange(self._render_size[0]), np.arange(self._render_size[1]))
        rays = np.stack([cols, rows, np.ones_like(cols)], axis=-1).reshape(-1, 3).astype(float)
        rays = rays @ np.linalg.inv(self._render_k).T @ self.tower.map_from_camera[:3, :3].T
        above = (rays[:, 2] >= -1e-3).reshape(image.shape)
        image[above] = LAB_FLOOR_GREY
        return image

    def _project(self, points_map):
        """Render-camera pixels (N, 2) and depths (N,) of map points (N, 3)."""
        transform = self._camera_from_map
        camera_points = np.asarray(points_map) @ transform[:3, :3].T + transform[:3, 3]
        depth = camera_points[:, 2]
        pixels = camera_points[:, :2] / np.maximum(depth, 1e-9)[:, None]
        pixels = pixels @ self._render_k[:2, :2].T + self._render_k[:2, 2]
        return pixels, depth

    def _draw_tag(self, image, tag_id, map_from_tag):
        """Warp the tag bitmap into the bounding box of its projection (no-op if unseen)."""
        outer = self.tag_black_size * TAG_PRINTED_CELLS / TAG_DATA_CELLS
        half = outer / 2.0
        corners_tag = np.array([[-half, -half, 0, 1], [half, -half, 0, 1],
                                [half, half, 0, 1], [-half, half, 0, 1]])
        pixels, depth = self._project((map_from_tag @ corners_tag.T).T[:, :3])
        camera_from_tag = self._camera_from_map @ map_from_tag
        facing = camera_from_tag[:3, 2] @ camera_from_tag[:3, 3] > 0.0
        if np.any(depth < 0.05) or not facing:
            return
        edge_px = max(np.linalg.norm(pixels[k] - pixels[(k + 1) % 4]) for k in range(4))
        cell_px = int(min(32, max(2, math.ceil(edge_px / TAG_PRINTED_CELLS))))
        bitmap = tag_bitmap(tag_id, cell_px)
        size_px = bitmap.shape[0]
        scale = outer / size_px
        plane_from_bitmap = np.array([[scale, 0.0, -half + 0.5 * scale],
                                      [0.0, scale, -half + 0.5 * scale],
                                      [0.0, 0.0, 1.0]])
        homography = self._plane_homography(map_from_tag) @ plane_from_bitmap
        self._warp_into(image, bitmap, homography, pixels)

    @staticmethod
    def _warp_into(image, source, homography, pixels):
        """Paste `source` warped by `homography` into `image`, touching only its footprint."""
        x0, y0 = np.floor(pixels.min(axis=0)).astype(int) - 1
        x1, y1 = np.ceil(pixels.max(axis=0)).astype(int) + 2
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, image.shape[1]), min(y1, image.shape[0])
        if x1 <= x0 or y1 <= y0:
            return
        shift = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])
        roi = np.ascontiguousarray(image[y0:y1, x0:x1])
        cv2.warpPerspective(source, shift @ homography, (x1 - x0, y1 - y0), dst=roi,
                            flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_TRANSPARENT)
        image[y0:y1, x0:x1] = roi

    def _draw_bot(self, image, x, y, theta, tag_id):
        heading = np.array([math.cos(theta), math.sin(theta)])
        left = np.array([-heading[1], heading[0]])
        centre = np.array([x, y]) + BOT_BOX_OFFSET * heading
        plate = [centre + a * BOT_LENGTH / 2 * heading + b * BOT_WIDTH / 2 * left
                 for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        points = np.array([[p[0], p[1], self.mount.height] for p in plate])
        pixels, depth = self._project(points)
        if np.any(depth < 0.05):
            return
        cv2.fillConvexPoly(image, np.round(pixels * 16).astype(np.int32), BOT_PLATE_GREY,
                           cv2.LINE_AA, shift=4)
        if tag_id is not None:
            self._draw_tag(image, tag_id, roof_tag_transform(x, y, theta, self.mount))

    def shows_any(self, bots):
        """Whether any bot of `bots` ((x, y, theta, tag_id) tuples) is inside the image:
        when none is, a frame differs from the empty floor only by its noise."""
        for x, y, theta, _ in bots:
            heading = np.array([math.cos(theta), math.sin(theta)])
            left = np.array([-heading[1], heading[0]])
            centre = np.array([x, y]) + BOT_BOX_OFFSET * heading
            points = [np.append(centre + a * BOT_LENGTH / 2 * heading + b * BOT_WIDTH / 2 * left,
                                self.mount.height)
                      for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1), (0, 0))]
            if np.any(self.tower.project(np.array(points))[1]):
                return True
        return False

    def render(self, bots, noise_sigma=0.0, rng=None):
        """Distorted uint8 frame showing `bots`: iterable of (x, y, theta_rad, tag_id or None).

        Farther bots are drawn first so nearer ones occlude them; `noise_sigma` adds
        Gaussian sensor noise (grey levels) drawn from `rng` (numpy Generator).
        """
        image = self._static.copy()
        position = self.tower.map_from_camera[:3, 3]
        ordered = sorted(bots, key=lambda bot: -math.hypot(bot[0] - position[0],
                                                           bot[1] - position[1]))
        for x, y, theta, tag_id in ordered:
            self._draw_bot(image, x, y, theta, tag_id)
        frame = cv2.remap(image, self._map1, self._map2, cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)
        if noise_sigma > 0.0:
            rng = rng if rng is not None else np.random.default_rng()
            noise = rng.standard_normal(frame.shape, dtype=np.float32) * noise_sigma
            frame = np.clip(frame + noise, 0, 255).astype(np.uint8)
        return frame


def select_towers(config, selection):
    """Towers of a WatchtowerConfig named by `selection`: 'all' / '' / None for every
    tower, else a list or comma / space separated names or numbers ('104,watchtower105').
    Raises ValueError naming an unknown tower."""
    if selection in (None, "", "all") or selection == []:
        return list(config.towers)
    items = selection if isinstance(selection, list) else str(selection).replace(",", " ").split()
    towers = []
    for item in items:
        tower = config.by_number(item) if str(item).isdigit() else config.get(str(item))
        if tower is None:
            raise ValueError("no tower %r in %s (towers: %s)" % (item, config.source,
                                                                 ", ".join(config.names)))
        towers.append(tower)
    return towers
