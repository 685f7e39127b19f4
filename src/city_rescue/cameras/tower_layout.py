"""Watchtower layout for any gd1 map, placed the way a lab would mount its towers.

Posts stand at tile corners (the corner of a road tile is where a real post goes) and on
non-road tiles; the optical centre is 0.62 m above the floor (URDF nominal, real towers
0.58-0.63 m), pitched 64-72 deg below horizontal (real 60-80 deg), with the 640 x 480
intrinsics of docs/watchtowers.md (the field of view does not depend on the resolution).
A greedy cover picks, one tower at a time, the pose that brings the most road points
(tile centres and lane centre points, at bot-tag height, a whole tag inside the image)
still short of two views, until every point that can be is seen twice. The result is a
WatchtowerConfig in the format of config/watchtowers/<map>.yaml, and its coverage.
"""
import math
from dataclasses import dataclass

import numpy as np

from city_rescue.common.city_map import ROAD_KINDS, CityMap
from city_rescue.common.watchtowers import DEFAULT_CAMERA, Watchtower, WatchtowerConfig

TAG_HEIGHT = 0.13           # m, bot tag above the floor
TAG_MARGIN_PX = 40.0        # px at 640 x 480: a whole 0.065 m tag fits in the image
CAMERA_HEIGHT = 0.62        # m, optical centre (URDF nominal)
PITCHES_DEG = (64.0, 68.0, 72.0)
YAW_STEP_DEG = 30.0
WANTED_VIEWS = 2
TILE_CENTRE_WEIGHT = 3.0    # a tile centre counts more than one lane point
MAX_TOWERS_PER_TILE = 1.5   # safety bound of the greedy loop


@dataclass
class Coverage:
    """How well a layout sees the road (fractions over road points at bot-tag height)."""
    towers: int
    road_tiles: int
    tiles_seen_once: float      # fraction of road tile centres seen by >= 1 tower
    tiles_seen_twice: float     # ... by >= 2 towers
    lane_points_seen: float     # fraction of lane centre points seen by >= 1 tower
    lane_points_seen_twice: float

    @property
    def towers_per_road_tile(self):
        return self.towers / self.road_tiles if self.road_tiles else 0.0

    def summary(self):
        return ("%d towers for %d road tiles (%.2f per tile); road tile centres seen by >= 1 tower %.0f %%, "
                "by >= 2 %.0f %%; lane centre points seen by >= 1 %.0f %%, by >= 2 %.0f %%"
                % (self.towers, self.road_tiles, self.towers_per_road_tile, 100 * self.tiles_seen_once,
                   100 * self.tiles_seen_twice, 100 * self.lane_points_seen, 100 * self.lane_points_seen_twice))


def road_targets(city_map):
    """(tile centres (N, 3), lane centre points (M, 3)) at bot-tag height."""
    ts = city_map.tile_size
    centres = [((i + 0.5) * ts, (j + 0.5) * ts, TAG_HEIGHT)
               for i in range(city_map.width) for j in range(city_map.height)
               if city_map.tile_kind(i, j) in ROAD_KINDS]
    lanes = []
    for line in city_map.lane_centre_lines(arc_segments=4):
        for (x0, y0), (x1, y1) in zip(line[:-1], line[1:]):
            steps = max(1, int(math.ceil(math.hypot(x1 - x0, y1 - y0) / (ts / 4.0))))
            lanes.extend((x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps, TAG_HEIGHT)
                         for k in range(steps))
    return np.array(centres, dtype=float).reshape(-1, 3), np.array(lanes, dtype=float).reshape(-1, 3)


def post_positions(city_map):
    """Where posts may stand: every tile corner, and the centre of every non-road tile."""
    ts = city_map.tile_size
    posts = [(i * ts, j * ts) for i in range(city_map.width + 1) for j in range(city_map.height + 1)]
    posts += [((i + 0.5) * ts, (j + 0.5) * ts) for i in range(city_map.width) for j in range(city_map.height)
              if city_map.tile_kind(i, j) not in ROAD_KINDS]
    return posts


def _axes(yaws_deg, pitch_deg):
    """Optical x, y, z axes in map coordinates, (n, 3) each, as common.watchtowers.camera_rotation
    (roll 0), for many yaws at once."""
    yaw, pitch = np.radians(np.asarray(yaws_deg, dtype=float)), math.radians(pitch_deg)
    z = np.column_stack([math.cos(pitch) * np.cos(yaw), math.cos(pitch) * np.sin(yaw),
                         np.full(len(yaw), -math.sin(pitch))])
    x = np.column_stack([np.sin(yaw), -np.cos(yaw), np.zeros(len(yaw))])
    return x, np.cross(z, x), z


def _seen(camera, points_camera, margin_px):
    pixels, visible = camera.project(points_camera)
    return (visible & (pixels[:, 0] >= margin_px) & (pixels[:, 0] < camera.width - margin_px)
            & (pixels[:, 1] >= margin_px) & (pixels[:, 1] < camera.height - margin_px))


def _candidates(city_map, targets, camera):
    """[(x, y, yaw, pitch)] and their view matrix over the targets (only poses seeing road)."""
    poses, views = [], []
    reach = CAMERA_HEIGHT / math.tan(math.radians(min(PITCHES_DEG) - 30.0)) + city_map.tile_size
    yaws = [-180.0 + k * YAW_STEP_DEG for k in range(int(round(360.0 / YAW_STEP_DEG)))]
    margin = TAG_MARGIN_PX * camera.width / 640.0
    for x, y in post_positions(city_map):
        near = np.nonzero(np.hypot(targets[:, 0] - x, targets[:, 1] - y) < reach)[0]
        if not len(near):
            continue
        offsets = targets[near] - np.array([x, y, CAMERA_HEIGHT])
        for pitch in PITCHES_DEG:
            axes = _axes(yaws, pitch)
            points = np.stack([offsets @ axis.T for axis in axes], axis=-1)   # (targets, yaws, 3)
            seen = _seen(camera, points.transpose(1, 0, 2).reshape(-1, 3), margin).reshape(len(yaws), -1)
            for yaw, row in zip(yaws, seen):
                if row.any():
                    full = np.zeros(len(targets), dtype=bool)
                    full[near] = row
                    poses.append((x, y, yaw, pitch))
                    views.append(full)
    return poses, np.array(views, dtype=bool).reshape(len(poses), len(targets))


def tower_names(count):
    """watchtower01 ... (two digits, as labs other than the AMoD lab use; three beyond 99)."""
    return ["watchtower%02d" % n for n in range(1, count + 1)]


def generate_layout(city_map, camera=DEFAULT_CAMERA):
    """(WatchtowerConfig, Coverage) of a greedy lab-like layout for a CityMap."""
    centres, lanes = road_targets(city_map)
    targets = np.vstack([centres, lanes])
    weights = np.concatenate([np.full(len(centres), TILE_CENTRE_WEIGHT), np.ones(len(lanes))])
    poses, views = _candidates(city_map, targets, camera)
    reachable = views.any(axis=0) if len(poses) else np.zeros(len(targets), dtype=bool)
    # A point seen by a single candidate pose can never be seen twice: one view is its best.
    wanted = np.where(views.sum(axis=0) >= WANTED_VIEWS, WANTED_VIEWS, reachable.astype(int)) \
        if len(poses) else np.zeros(len(targets), dtype=int)
    counts = np.zeros(len(targets), dtype=int)
    chosen = []
    limit = max(4, int(MAX_TOWERS_PER_TILE * len(centres)))
    matrix = views.astype(np.float32)
    post_index = {}
    posts = np.array([post_index.setdefault(pose[:2], len(post_index)) for pose in poses])
    gains = matrix @ (weights * (counts < wanted)).astype(np.float32)
    while len(chosen) < limit and len(poses):
        best = int(np.argmax(gains))
        if gains[best] <= 0.0:
            break
        chosen.append(poses[best])
        before = counts < wanted
        counts += views[best]
        satisfied = before & ~(counts < wanted)
        if satisfied.any():            # those points no longer add to any pose's gain
            gains -= matrix[:, satisfied] @ weights[satisfied].astype(np.float32)
        gains[posts == posts[best]] = 0.0     # one camera per post, as real watchtowers
    names = tower_names(len(chosen))
    towers = tuple(Watchtower(name, (round(x, 4), round(y, 4), CAMERA_HEIGHT), yaw, pitch, 0.0, camera)
                   for name, (x, y, yaw, pitch) in zip(names, chosen))
    config = WatchtowerConfig(city_map.name, towers, camera, "generated for %s" % city_map.source)
    return config, coverage(config, city_map)


def coverage(config, city_map):
    """Coverage of any tower config over a map's road."""
    centres, lanes = road_targets(city_map)

    def seen_by(points):
        if not len(points) or not len(config):
            return np.zeros(len(points), dtype=int)
        return np.array([t.sees(points, TAG_MARGIN_PX * t.camera.width / 640.0) for t in config]).sum(axis=0)

    tiles, lane_views = seen_by(centres), seen_by(lanes)

    def share(values, n):
        return float(np.mean(values >= n)) if len(values) else 0.0

    return Coverage(len(config), len(centres), share(tiles, 1), share(tiles, 2), share(lane_views, 1),
                    share(lane_views, 2))


def layout_yaml(config, cover, map_path):
    """The text of a config/watchtowers/<map>.yaml file with a header naming its origin."""
    import yaml
    header = ("# Watchtowers of the %s map (%s), generated by scripts/tower_layout\n"
              "# (city_rescue.cameras.tower_layout): posts at tile corners and on non-road tiles, optical\n"
              "# centres %.2f m high, pitched %s deg down, 640 x 480 intrinsics of docs/watchtowers.md.\n"
              "# Coverage at bot-tag height: %s.\n"
              % (config.map_name, map_path, CAMERA_HEIGHT, "/".join("%.0f" % p for p in PITCHES_DEG),
                 cover.summary()))
    data = {"map": config.map_name,
            "towers": {t.name: t.to_dict(config.camera) for t in config.towers}}
    return header + yaml.safe_dump(data, default_flow_style=None, sort_keys=False)


def generate_file(map_path, out_path):
    """Generate and write the layout of a map file; returns its Coverage."""
    city_map = CityMap.load(map_path)
    config, cover = generate_layout(city_map)
    if not len(config):
        raise ValueError("%s: no watchtower pose sees any road of this map" % map_path)
    with open(out_path, "w") as stream:
        stream.write(layout_yaml(config, cover, map_path))
    return cover
