"""Grid A* from a bot's pose to a lane point: inside the map and the towers' view, clear of other bots.

The map is cut into square cells. A cell is forbidden when its centre is too close
to the map edge (the footprint would leave the map, where the lab's walls are), to
another bot, or, when the watchtowers are known, where no tower sees a bot's roof tag
(the agent would drive blind and stop on a stale pose); cells a little farther out, and
non-road tiles, cost more, so paths keep to the road and give the edge and the other bots
room. The start's neighbourhood is never forbidden by the edge or the coverage (a bot that
starts there must be able to leave), and a bot that starts closer to another than allowed
may move away from it, never closer. Paths are 8-connected (no diagonal step past a
forbidden cell's corner) and then shortened by dropping points a straight segment can skip.
"""
import heapq
import math
from dataclasses import astuple, dataclass

import numpy as np


@dataclass
class PlannerParams:
    PARAM_CHECKS = {"low": 0.0, "low_open": True}     # every number > 0
    cell: float = 0.04                 # m, grid resolution
    edge_forbidden: float = 0.14       # m from the map edge: no path (footprint half-diagonal)
    edge_costly: float = 0.22          # m: costly up to here
    bot_forbidden: float = 0.32        # m between wheel axes: no path (footprints can touch from
                                       # 2 x REACH = 0.28 m; 4 cm for tracking and pose error)
    bot_costly: float = 0.40           # m: costly up to here
    costly_factor: float = 4.0         # cost per metre in costly cells
    off_road_factor: float = 2.0       # cost per metre on non-road tiles
    start_free_radius: float = 0.10    # m around the start never forbidden by the edge or coverage
    coverage_margin_px: float = 40.0   # a tag seen this far inside a 640 px wide image counts as seen
    tag_height: float = 0.13           # m, roof tag above the floor (coverage is computed there)
    hole_reach: float = 0.6            # m: a start outside the coverage may leave it this far at most


_NEIGHBOURS = [(di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1)
               if (di, dj) != (0, 0)]


_LAYER_CACHE = {}          # key -> (city map, towers, layers): both kept, so their ids stay theirs
_LAYER_CACHE_SIZE = 4


def _static_layers(planner, city_map, towers):
    """The planner's static layers, built once per map, towers and parameters (the same
    objects): the agents hosted in one process (100 bots) share the centre's map and towers and
    would otherwise each build the same grid and coverage (seconds each on a large map) and
    hold a copy of it. The layers are read-only (plan() copies them)."""
    key = (id(city_map), id(towers), astuple(planner.params))
    cached = _LAYER_CACHE.get(key)
    if cached is not None and cached[0] is city_map and cached[1] is towers:
        return cached[2]
    layers = planner._layers(city_map, towers)
    for layer in layers:
        if layer is not None:
            layer.setflags(write=False)
    if len(_LAYER_CACHE) >= _LAYER_CACHE_SIZE:
        _LAYER_CACHE.pop(next(iter(_LAYER_CACHE)))
    _LAYER_CACHE[key] = (city_map, towers, layers)
    return layers


class PathPlanner:
    def __init__(self, city_map, params=None, towers=None):
        """towers: the lab's watchtowers (common.watchtowers objects with sees()); None: the
        towers' coverage is not known and not a constraint."""
        self.map = city_map
        self.params = params or PlannerParams()
        p = self.params
        self.width_m = city_map.width * city_map.tile_size
        self.height_m = city_map.height * city_map.tile_size
        self.nx = max(1, int(math.ceil(self.width_m / p.cell)))
        self.ny = max(1, int(math.ceil(self.height_m / p.cell)))
        self._cx, self._cy, self._base, self._base_forbidden, self.covered = \
            _static_layers(self, city_map, towers)

    def _layers(self, city_map, towers):
        """(cell centres x, y, base cost, forbidden, covered or None): what depends on the map,
        the towers and the parameters only."""
        p = self.params
        xs = (np.arange(self.nx) + 0.5) * p.cell
        ys = (np.arange(self.ny) + 0.5) * p.cell
        cx, cy = np.meshgrid(xs, ys, indexing="ij")
        edge = np.minimum.reduce([cx, cy, self.width_m - cx, self.height_m - cy])
        road = np.array([[city_map.is_on_road(x, y) for y in ys] for x in xs])
        base = np.where(road, 1.0, p.off_road_factor)
        base = np.where(edge < p.edge_costly, base * p.costly_factor, base)
        forbidden = edge < p.edge_forbidden
        covered = None
        if towers is not None:
            covered = self._coverage(towers, cx, cy)
            forbidden = forbidden | ~covered
        return cx, cy, base, forbidden, covered

    def _coverage(self, towers, cx, cy):
        """Cells whose centre, at roof-tag height, at least one tower sees a whole tag at."""
        p = self.params
        points = np.column_stack([cx.ravel(), cy.ravel(), np.full(cx.size, p.tag_height)])
        seen = np.zeros(cx.size, dtype=bool)
        for tower in towers:
            seen |= tower.sees(points, p.coverage_margin_px * tower.camera.width / 640.0)
        return seen.reshape(cx.shape)

    def _window(self, x, y, radius):
        """Index slices of the grid that hold every cell whose centre is within radius of (x, y)."""
        cell = self.params.cell
        return (slice(max(0, int(math.floor((x - radius) / cell))),
                      max(0, min(self.nx, int(math.ceil((x + radius) / cell)) + 1))),
                slice(max(0, int(math.floor((y - radius) / cell))),
                      max(0, min(self.ny, int(math.ceil((y + radius) / cell)) + 1))))

    def cell_of(self, x, y):
        p = self.params
        return (min(self.nx - 1, max(0, int(x / p.cell))),
                min(self.ny - 1, max(0, int(y / p.cell))))

    def centre_of(self, cell):
        return ((cell[0] + 0.5) * self.params.cell, (cell[1] + 0.5) * self.params.cell)

    def blocked(self, x, y, others):
        """A point the planner will not go to: off the map, at its edge, out of the towers' view,
        or at another bot."""
        if not (0.0 <= x < self.width_m and 0.0 <= y < self.height_m):
            return True
        if self._base_forbidden[self.cell_of(x, y)]:
            return True
        return any(math.hypot(x - o[0], y - o[1]) < self.params.bot_forbidden for o in others)

    def plan(self, start, goal, others=()):
        """[(x, y), ...] from start to goal (both (x, y)), or None when no path exists."""
        p = self.params
        cost = self._base.copy()
        forbidden = self._base_forbidden.copy()
        near = self._window(start[0], start[1], p.start_free_radius)
        forbidden[near] &= np.hypot(self._cx[near] - start[0], self._cy[near] - start[1]) > p.start_free_radius
        if self.covered is not None and not self.covered[self.cell_of(*start)]:
            self._open_coverage_hole(start, cost, forbidden)
        for ox, oy, *_ in others:   # each one changes the cells around it only (100 bots: 99 others)
            near = self._window(ox, oy, max(p.bot_costly, p.bot_forbidden))
            distance = np.hypot(self._cx[near] - ox, self._cy[near] - oy)
            cost[near] = np.where(distance < p.bot_costly, cost[near] * p.costly_factor, cost[near])
            # A bot that starts closer than bot_forbidden (a crash partner, a queue) may move
            # away, never closer: the limit is its own distance less one cell.
            limit = min(p.bot_forbidden, math.hypot(start[0] - ox, start[1] - oy) - p.cell)
            forbidden[near] |= distance < limit
        start_cell, goal_cell = self.cell_of(*start), self.cell_of(*goal)
        if forbidden[goal_cell]:
            return None
        cells = self._astar(start_cell, goal_cell, cost, forbidden)
        if cells is None:
            return None
        points = [tuple(start)] + [self.centre_of(c) for c in cells[1:-1]] + [tuple(goal)]
        return self._shorten(points, forbidden)

    def _open_coverage_hole(self, start, cost, forbidden):
        """A bot the towers see where the coverage model says none does (it asks for a whole tag
        40 px inside an image) may leave that hole the shortest way: the uncovered cells closer
        to the start than the nearest covered one (plus a cell) are allowed, at costly_factor.
        An off-road push into such a hole on a grass tile (held-out ETH_intersection_map, seed
        8008) found no path and stood until max_rescue_time."""
        p = self.params
        near = self._window(start[0], start[1], p.hole_reach)
        cx, cy, covered = self._cx[near], self._cy[near], self.covered[near]
        distance = np.hypot(cx - start[0], cy - start[1])
        if not covered.any():
            return
        edge = np.minimum.reduce([cx, cy, self.width_m - cx, self.height_m - cy])
        hole = ~covered & (distance <= distance[covered].min() + p.cell) & (edge >= p.edge_forbidden)
        forbidden[near] &= ~hole
        cost[near] = np.where(hole, cost[near] * p.costly_factor, cost[near])

    def _astar(self, start, goal, cost, forbidden):
        step = self.params.cell
        gx, gy = goal

        def heuristic(cell):
            return step * math.hypot(cell[0] - gx, cell[1] - gy)

        best = {start: 0.0}
        came_from = {}
        frontier = [(heuristic(start), 0.0, start)]
        while frontier:
            _, so_far, cell = heapq.heappop(frontier)
            if cell == goal:
                path = [cell]
                while cell in came_from:
                    cell = came_from[cell]
                    path.append(cell)
                return path[::-1]
            if so_far > best.get(cell, math.inf):
                continue
            for di, dj, length in _NEIGHBOURS:
                nxt = (cell[0] + di, cell[1] + dj)
                if not (0 <= nxt[0] < self.nx and 0 <= nxt[1] < self.ny) or forbidden[nxt]:
                    continue
                if di and dj and (forbidden[cell[0] + di, cell[1]] or forbidden[cell[0], cell[1] + dj]):
                    continue        # a diagonal step would cut the corner of a forbidden cell
                total = so_far + step * length * 0.5 * (cost[cell] + cost[nxt])
                if total < best.get(nxt, math.inf):
                    best[nxt] = total
                    came_from[nxt] = cell
                    heapq.heappush(frontier, (total + heuristic(nxt), total, nxt))
        return None

    def _shorten(self, points, forbidden):
        """Drop points a straight, unforbidden segment of uniform cost can skip."""
        if len(points) <= 2:
            return points
        kept = [points[0]]
        anchor = 0
        for k in range(2, len(points)):
            if not self._segment_clear(points[anchor], points[k], forbidden):
                kept.append(points[k - 1])
                anchor = k - 1
        kept.append(points[-1])
        return kept

    def _segment_clear(self, a, b, forbidden):
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        samples = max(2, int(length / (0.25 * self.params.cell)) + 1)
        start_cost = self._base[self.cell_of(*a)]
        for k in range(samples + 1):
            t = k / samples
            cell = self.cell_of(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            if forbidden[cell] or self._base[cell] != start_cost:
                return False
        return True
