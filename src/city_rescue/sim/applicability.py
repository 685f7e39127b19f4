"""Whether a planned fault can happen on a map, and whether it can happen to a bot now.

Every planned fault of a run ends up accounted for: it takes effect, or the run reports it
"not applicable here" with the reason. Two levels:

- the map (`map_reason`): hold_at_stop_line and freeze_in_intersection need a 3-way or
  4-way tile (stop lines); a fault planned for a tile kind needs that kind; off_road needs
  ground off the road next to a lane of that kind; crash needs two bots;
- the lanes the bots can still drive (`reach_reason`): a bot drives its lane on, so where a lane
  leaves the map it stands at its end for good; a fault is not applicable once no bot can
  reach its situation (a stop line, a tile of the wanted kind, ground off the road beside the
  lane; for a crash two bots that still drive) with `MIN_LANE_AFTER` of lane after it, since a
  rescue is scored only once the bot drives on in its lane (a single straight tile, a
  dead-end road: the bots stood at the map edge before the script started, and the faults
  waited give_up_s for nothing);
- the bot (`possible_now`): an intersection fault goes to a bot whose lane leads into an
  intersection it reaches soon at its speed (on a dead-end arm it never would; a slow bot far
  from one would take longer than the scoring waits for the effect), off_road to a bot that
  has off-road ground beside it, hide and turn_around to a bot with no other bot close behind it.
"""
import math

from city_rescue.sim.faults import FaultParams, off_road_push
from city_rescue.sim.lane_graph import INTERSECTION_KINDS

INTERSECTION_FAULTS = ("hold_at_stop_line", "freeze_in_intersection")
LOOKAHEAD_SEGMENTS = 6          # tiles: an intersection fault must take effect soon (< 60 s) ...
REACH_TIME_S = 15.0             # ... so the bot reaches the intersection this soon at its speed: a
# stop-and-go bot (config/sim.yaml: 0.07 m/s, standing 8 s of every 14) still needs 35 s, while
# one 6 tiles away took over 60 s and its armed freeze never took effect
MIN_SPEED = 0.05                # m/s assumed of a bot that stands (fault_script gives none of them)
LANE_HALF_WIDTH = 0.13          # m: a bot this close to a lane's centre line is in that lane
CLEAR_BEHIND_M = {              # m along the lanes: the kind goes to a bot with no other bot this close
    "hide": 1.2,                # behind it. The centre stops the hidden bot once out of sight (5 s) for
    # the 30 s watch; a bot that close behind queued there at once, blocked from every later fault
    "turn_around": 0.5,         # turned in place, its footprint swings 5 cm back, facing the bot that
    # followed it 12 cm behind: both CRASHED instead of WRONG_HEADING
}
STAY_S = 0.75                   # s a bot chosen for a fault of a tile kind stays on that kind of tile:
# the referee's fault takes effect 0.5 s after its decision (sim_lab_session INJECT_LEAD_S), by
# when a bot near the end of a straight had turned into the curve (a turn-around there is no
# WRONG_HEADING: that class is judged on straights). Short enough for a right turn's 0.26 m
# arc at 0.19 m/s: with 1.5 s no bot driving a loop of right turns ever got its stall.
MIN_LANE_AFTER = 2.0            # m of lane a bot needs after the fault's place: the rescue hands it
# back there and the score wants 10 s of driving on in its lane (1.9 m at 0.19 m/s); at a lane's end
# the bot stands past it, out of its lane (calibration_map_ext: OUT_OF_LANE every 2 s, and a hidden
# bot rescued as soon as it was shown again)
_SITUATIONS = {"hold_at_stop_line": "a stop line", "freeze_in_intersection": "a stop line and its crossing",
               "off_road": "a lane with ground off the road beside it"}
_TILE_KINDS = {"straight": ("straight",), "curve": ("curve_left", "curve_right"),
               "intersection": INTERSECTION_KINDS}


def _tile_group(kind):
    for group, kinds in _TILE_KINDS.items():
        if kind in kinds:
            return group
    return ""


class FaultApplicability:
    def __init__(self, graph, fault_params=None, min_lane_after=MIN_LANE_AFTER):
        self.graph = graph
        self.params = fault_params or FaultParams()
        self.min_lane_after = min_lane_after
        self._off_road_tiles = None

    # ---- the map --------------------------------------------------------------------------
    def map_reason(self, kind, tile="any", bots=2):
        """Why the map cannot have this fault at all, or None when it can."""
        groups = {_tile_group(seg.tile_kind) for seg in self.graph.segments}
        if not self.graph.segments:
            return "the map has no lanes"
        if kind in INTERSECTION_FAULTS and "intersection" not in groups:
            return "the map has no 3-way or 4-way intersection (no stop lines)"
        if kind == "hold_at_stop_line" and tile == "intersection":
            return "a bot held at a stop line waits before the intersection tile, not on it"
        if tile != "any" and tile not in groups:
            return "the map has no %s tile" % tile
        if kind in INTERSECTION_FAULTS and not self.situation_segments(kind, tile):
            if not any(self.graph.ends_at_stop_line(seg) for seg in self.graph.segments):
                return "no lane leads into its intersections (no stop line: every arm leaves the map)"
            return "every way on from its stop lines leaves the map within %.1f m (a rescue is scored " \
                "once the bot drives on in its lane for 10 s)" % self.min_lane_after
        if kind == "crash" and bots < 2:
            return "a crash needs two bots (the run has %d)" % bots
        if kind == "off_road":
            wanted = [t for t in self.off_road_tiles() if tile == "any" or _tile_group(self.graph.tile_kind(t)) == tile]
            if not wanted:
                where = "any lane" if tile == "any" else "a %s lane" % tile
                return "no asphalt, floor or ground beyond a curve within %.1f m of %s" % (
                    self.params.off_road_max_push, where)
        return None

    def situation_segments(self, kind, tile="any"):
        """Indices of the lane segments where a bot driving on meets the fault's situation (a stop
        line at the segment's end; a tile of the wanted kind; off-road ground beside it) with
        `min_lane_after` of lane after it."""
        graph, room = self.graph, self.graph.lane_ahead
        found = set()
        for seg in graph.segments:
            if kind in INTERSECTION_FAULTS:
                if graph.ends_at_stop_line(seg) and max(room[k] for k in seg.successors) >= self.min_lane_after:
                    found.add(seg.index)
                continue
            if room[seg.index] < self.min_lane_after or (tile != "any" and _tile_group(seg.tile_kind) != tile):
                continue
            if kind == "off_road" and seg.tile not in self.off_road_tiles():
                continue
            found.add(seg.index)
        return found

    def reach_reason(self, kind, tile, truths):
        """Why no bot (free or not) can reach the fault's situation along the lanes any more, or
        None while one can. A bot's place is its nearest lane either way (one under rescue may
        face the other one)."""
        wanted = self.situation_segments(kind, tile)
        room = self.graph.lane_ahead
        bots = []
        for truth in truths:
            reach, most = False, 0.0
            for limit in (math.pi / 2.0, math.pi):
                seg, proj = self.graph.nearest_lane(truth.x, truth.y, truth.theta, limit)
                if seg is None:
                    continue
                ahead = room[seg.index] - proj.s
                most = max(most, ahead)
                reach = reach or (seg.index in wanted and ahead >= self.min_lane_after) or \
                    bool(wanted & self.graph.reachable(seg.index))
            bots.append((truth.veh, most, reach))
        able = sum(reach for _, _, reach in bots)
        if kind == "crash" and able < 2:
            return "a crash needs two bots that still drive on their lanes: %s" % _lanes_left(
                bots, "any lane", self.min_lane_after)
        if kind != "crash" and not able:
            what = _SITUATIONS.get(kind, "any lane" if tile == "any" else "a %s tile" % tile)
            return "no bot can still reach %s with %.1f m of lane after it: %s" % (
                what, self.min_lane_after, _lanes_left(bots, what, self.min_lane_after))
        return None

    def off_road_tiles(self):
        """Road tiles with a lane point from which off_road finds a spot (cached)."""
        if self._off_road_tiles is None:
            tiles = set()
            for seg in self.graph.segments:
                if seg.tile in tiles:
                    continue
                for fraction in (0.25, 0.5, 0.75):
                    x, y, heading = seg.point_at(fraction * seg.length)
                    if off_road_push(self.graph, x, y, heading, heading, self.params) is not None:
                        tiles.add(seg.tile)
                        break
            self._off_road_tiles = tiles
        return self._off_road_tiles

    # ---- one bot now ----------------------------------------------------------------------
    def possible_now(self, kind, truth, others=()):
        """Whether the fault can take effect on the bot whose ground truth this is (others:
        the truths of the other bots, which an off_road push must not land on), and be scored:
        `min_lane_after` of lane ahead of it (calibration_map_ext's bot got an off_road with
        0.3 m of lane left)."""
        if self.lane_left(truth) < self.min_lane_after:
            return False
        if kind in INTERSECTION_FAULTS:
            return self._intersection_ahead(truth, [o for o in others if o.veh != truth.veh])
        if kind in CLEAR_BEHIND_M:
            return not any(self._ahead_in_lane(other, truth, CLEAR_BEHIND_M[kind])
                           for other in others if other.veh != truth.veh)
        if kind == "off_road":
            seg, proj = self.graph.nearest_lane(truth.x, truth.y, truth.theta)
            heading = proj.heading if seg is not None else truth.theta
            near = [(o.x, o.y) for o in others if o.veh != truth.veh]
            return off_road_push(self.graph, truth.x, truth.y, truth.theta, heading, self.params, near) is not None
        return True

    def lane_left(self, truth):
        """m of lane ahead of the bot before it stands at a dead end (inf on a loop)."""
        seg, proj = self.graph.nearest_lane(truth.x, truth.y, truth.theta)
        return 0.0 if seg is None else self.graph.lane_ahead[seg.index] - proj.s

    def stays_on(self, tile, truth, seconds=STAY_S):
        """Whether the bot is still on a `tile` kind of tile (straight, curve, intersection;
        any: always) after driving on along its lane for `seconds` at its speed."""
        if tile == "any":
            return True
        seg, proj = self.graph.nearest_lane(truth.x, truth.y, truth.theta)
        if seg is None:
            return False
        ahead = seconds * abs(truth.v) + proj.s
        for _ in range(LOOKAHEAD_SEGMENTS):
            if _tile_group(seg.tile_kind) != tile:
                return False
            if ahead <= seg.length or not seg.successors:
                return True
            ahead -= seg.length
            seg = self.graph.segments[seg.successors[0]]
        return True

    def _intersection_ahead(self, truth, others=()):
        """An intersection tile ahead along the bot's lane within LOOKAHEAD_SEGMENTS and
        REACH_TIME_S at its speed (the distance to that tile's turn segment), with no other bot
        in the lane before it: a bot queued behind one held at the stop line reached its
        crossing only once that one was rescued (an armed freeze 46 s late, or never)."""
        seg, proj = self.graph.nearest_lane(truth.x, truth.y, truth.theta)
        if seg is None:
            return False
        reach, distance, start = REACH_TIME_S * max(abs(truth.v), MIN_SPEED), -proj.s, proj.s
        for _ in range(LOOKAHEAD_SEGMENTS + 1):
            if seg.in_intersection:
                return distance <= reach
            if not seg.successors or any(self._in_lane(seg, other, start) for other in others):
                return False
            distance, start = distance + seg.length, 0.0
            seg = self.graph.segments[seg.successors[0]]
        return False

    def _ahead_in_lane(self, behind, truth, distance):
        """Whether the bot of `truth` stands within `distance` along the lanes ahead of `behind`
        (every turn at an intersection)."""
        seg, proj = self.graph.nearest_lane(behind.x, behind.y, behind.theta)
        if seg is None:
            return False
        todo, seen = [(seg, proj.s, -proj.s)], set()
        while todo:
            seg, start, before = todo.pop()
            if before > distance or seg.index in seen:
                continue
            seen.add(seg.index)
            if self._in_lane(seg, truth, start):
                return True
            todo.extend((self.graph.segments[k], 0.0, before + seg.length) for k in seg.successors)
        return False

    @staticmethod
    def _in_lane(seg, truth, after):
        """Whether a bot stands in this lane segment beyond arc length `after`."""
        proj = seg.project(truth.x, truth.y)
        return proj.beyond == 0.0 and abs(proj.d) < LANE_HALF_WIDTH and proj.s > after


def _lanes_left(bots, what, needed):
    """'autobot01 stands at the end of a lane that leaves the map; autobot02 still drives; ...'."""
    parts = []
    for veh, ahead, reach in bots:
        if reach:
            parts.append("%s still drives" % veh)
        elif ahead < 0.1:
            parts.append("%s stands at the end of a lane that leaves the map" % veh)
        elif ahead < needed:
            parts.append("%s has only %.1f m of lane left before the map edge" % (veh, ahead))
        elif ahead == math.inf:
            parts.append("%s drives lanes that never lead to %s" % (veh, what))
        else:
            parts.append("%s has %.1f m of lane left before the map edge, none of it %s" % (veh, ahead, what))
    return "; ".join(parts)
