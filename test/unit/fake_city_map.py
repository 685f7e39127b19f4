"""A 2 x 2 tile stand-in for city_map.CityMap, so core tests do not depend on map files.

Tile (0, 0): vertical straight (south-bound lane x = ts/4, north-bound x = 3ts/4);
tile (0, 1): 4-way north of it; tiles (1, 0) and (1, 1): asphalt. The backwards
search is faked: asphalt within a quarter tile of the straight answers with the
north-bound lane, farther asphalt has no answer. Everything else is off the map.
"""
import math

from city_rescue.common.pose import Pose2D

TS = 0.585
_KINDS = {(0, 0): "straight", (0, 1): "4way", (1, 0): "asphalt", (1, 1): "asphalt"}


class FakeCityMap:
    tile_size = TS
    width = height = 2

    def tile_at(self, x, y):
        if 0.0 <= x < 2 * TS and 0.0 <= y < 2 * TS:
            return int(x // TS), int(y // TS)
        return None

    def kind_at(self, x, y):
        tile = self.tile_at(x, y)
        return None if tile is None else _KINDS[tile]

    def is_on_road(self, x, y):
        return self.kind_at(x, y) in ("straight", "4way")

    def is_straight(self, x, y):
        return self.kind_at(x, y) == "straight"

    def is_intersection(self, x, y):
        return self.kind_at(x, y) == "4way"

    def is_curve(self, x, y):
        return False

    def ideal_heading(self, x, y):
        if self.is_straight(x, y):
            return -math.pi / 2 if x < TS / 2 else math.pi / 2
        if self.is_intersection(x, y):
            return math.pi / 2
        return None

    def ideal_position(self, x, y, heading_rad=None):
        kind = self.kind_at(x, y)
        if kind == "straight":
            return (0.25 * TS if x < TS / 2 else 0.75 * TS), y
        if kind == "4way":
            return 0.75 * TS, y
        if kind == "asphalt" and x < 1.25 * TS and y < TS:
            return 0.75 * TS, y
        return None

    def ideal_pose(self, x, y, heading_rad=None):
        position = self.ideal_position(x, y, heading_rad)
        if position is None:
            return None
        return Pose2D(position[0], position[1], self.ideal_heading(*position))
