"""Where bots start: the middles of lanes, any lane kind, none in another's way.

A start spot is the middle of one lane segment. Straights come first, then curves,
then the turns through intersections (a bot that starts inside a crossing has no stop
line behind it, so those are the last resort); within a kind, one spot per tile first.
Two spots are compatible when the footprints keep a margin and neither lies in the
other's "ahead" corridor (the simulated vehicle detection would hold it forever).
How many bots a map holds is the number of spots this greedy choice finds in the
fixed order (`capacity`); a seeded order spreads the bots differently per seed.
"""
import math

from city_rescue.sim.bot import boxes_overlap, footprint_corners

KIND_ORDER = ("straight", "curve", "intersection")
SPOT_MARGIN = 0.03          # m between the footprints of two start spots
AHEAD_DISTANCE = 0.35       # m: no other spot this far ahead of a spot ...
AHEAD_HALF_WIDTH = 0.13     # ... within this lateral half-width (the follower's corridor)


class MapTooSmall(ValueError):
    """More bots than the map holds; the message gives the limit."""

    def __init__(self, wanted, limit, source="the map"):
        super().__init__("%d bots do not fit on %s: it holds at most %d (one per lane middle, "
                         "none in another's way)" % (wanted, source, limit))
        self.wanted, self.limit = wanted, limit


def _kind_group(seg):
    if seg.tile_kind == "straight":
        return 0
    if seg.tile_kind.startswith("curve"):
        return 1
    return 2


def _spot(graph, seg):
    x, y, heading = seg.point_at(seg.length / 2.0)
    return seg.index, x, y, heading


def _inside_map(graph, x, y, heading):
    return all(graph.inside_map(cx, cy) for cx, cy in footprint_corners(x, y, heading))


def _ahead(a, b):
    """b lies in a's ahead corridor."""
    _, ax, ay, ah = a
    _, bx, by, _ = b
    dx, dy = bx - ax, by - ay
    along = dx * math.cos(ah) + dy * math.sin(ah)
    side = -dx * math.sin(ah) + dy * math.cos(ah)
    return 0.0 < along < AHEAD_DISTANCE and abs(side) < AHEAD_HALF_WIDTH


def _compatible(a, b):
    if math.hypot(a[1] - b[1], a[2] - b[2]) < 0.6 and boxes_overlap(
            footprint_corners(a[1], a[2], a[3], SPOT_MARGIN), footprint_corners(b[1], b[2], b[3], SPOT_MARGIN)):
        return False
    return not (_ahead(a, b) or _ahead(b, a))


def _ordered(graph, rng=None):
    """Segments by kind group, one per tile first within a group; shuffled by rng if given."""
    ordered = []
    for group in range(len(KIND_ORDER)):
        members = [s for s in graph.segments if _kind_group(s) == group]
        if rng is not None:
            rng.shuffle(members)
        seen, first, second = set(), [], []
        for seg in members:
            (second if seg.tile in seen else first).append(seg)
            seen.add(seg.tile)
        ordered.extend(first + second)
    return ordered


def _choose(graph, segments, count=None):
    chosen = []
    for seg in segments:
        spot = _spot(graph, seg)
        if _inside_map(graph, *spot[1:]) and all(_compatible(spot, other) for other in chosen):
            chosen.append(spot)
            if count is not None and len(chosen) == count:
                break
    return chosen


def capacity(graph):
    """How many bots the map holds (start spots found in the fixed order)."""
    return len(_choose(graph, _ordered(graph)))


def start_spots(graph, count, rng=None, source="the map"):
    """`count` start spots [(segment index, s)], spread in a seeded order; MapTooSmall when
    the map cannot hold them."""
    chosen = _choose(graph, _ordered(graph, rng), count)
    if len(chosen) < count:
        chosen = _choose(graph, _ordered(graph), count)
    if len(chosen) < count:
        raise MapTooSmall(count, len(chosen), source)
    return [(index, graph.segments[index].length / 2.0) for index, _, _, _ in chosen]
