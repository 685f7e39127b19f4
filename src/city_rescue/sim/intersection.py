"""What a Duckiebot does at an intersection, played by the simulator for one bot.

It stands in for the stop-line filter, the coordinator and the intersection
navigation of indefinite navigation: stop at the line (event at_stop_line, FSM
-> INTERSECTION_COORDINATION), wait a random 2 to 5 s and until no other bot is
crossing the same tile (intersection_go, FSM -> INTERSECTION_CONTROL), cross on a
random allowed turn, and report intersection_done on leaving the tile (FSM ->
LANE_FOLLOWING). Events are repeated every `resend_period` while the FSM has not
reacted, so a lost message cannot strand a bot.
"""
from dataclasses import dataclass

AT_STOP_LINE = "at_stop_line"
INTERSECTION_GO = "intersection_go"
INTERSECTION_DONE = "intersection_done"

DRIVE, STOPPING, WAITING, CROSSING = "drive", "stopping", "waiting", "crossing"


@dataclass
class IntersectionParams:
    stop_line_distance: float = 0.07   # m of the approach lane left when the wheel axis stops
    wait_min: float = 2.0              # s in INTERSECTION_COORDINATION
    wait_max: float = 5.0
    resend_period: float = 1.0         # s between repeats of an unanswered event


class IntersectionBehaviour:
    """Phase machine of one bot; the world calls update() at every control tick."""

    def __init__(self, rng, params=None):
        self.rng = rng
        self.params = params or IntersectionParams()
        self.phase = DRIVE
        self.turn_segment = None   # index of the chosen turn while stopping/waiting/crossing
        self.tile = None           # intersection tile being negotiated
        self.go_at = None
        self.hold = False          # fault hold_at_stop_line: never give the go
        self.entered = False       # the bot has reached its turn segment
        self._last_event_at = None

    def reset(self):
        """Forget the intersection in progress (after a rescue took the bot over)."""
        self.phase, self.turn_segment, self.tile, self.go_at, self._last_event_at = DRIVE, None, None, None, None
        self.entered = False

    def _emit(self, now, event, events):
        if self._last_event_at is None or now - self._last_event_at >= self.params.resend_period:
            events.append(event)
            self._last_event_at = now

    def wants_stop(self):
        """True while the bot must stand still at the line."""
        return self.phase in (STOPPING, WAITING)

    def update(self, now, fsm_state, segment, projection, graph, crossing_tiles):
        """Advance the phase; returns the list of events to publish.

        segment/projection: the lane the bot tracks; crossing_tiles: intersection tiles
        another bot has been given the go for or stands in (the coordinator keeps them
        one bot at a time)."""
        events = []
        if self.phase == DRIVE:
            successors = [graph.segments[k] for k in segment.successors]
            approaching = (not segment.in_intersection and successors
                           and all(s.in_intersection for s in successors))
            if approaching and projection.s >= segment.length - self.params.stop_line_distance:
                self.turn_segment = self.rng.choice(successors).index
                self.tile = graph.segments[self.turn_segment].tile
                self.phase, self._last_event_at = STOPPING, None
        if self.phase == STOPPING:
            if fsm_state == "INTERSECTION_COORDINATION":
                self.phase = WAITING
                self.go_at = now + self.rng.uniform(self.params.wait_min, self.params.wait_max)
                self._last_event_at = None
            else:
                self._emit(now, AT_STOP_LINE, events)
        if self.phase == WAITING:
            if fsm_state == "INTERSECTION_CONTROL":
                self.phase = CROSSING
                self._last_event_at = None
            elif not self.hold and now >= self.go_at and self.tile not in crossing_tiles:
                self._emit(now, INTERSECTION_GO, events)
        if self.phase == CROSSING:
            if segment.index == self.turn_segment:
                self.entered = True
            elif self.entered:
                if fsm_state == "INTERSECTION_CONTROL":
                    self._emit(now, INTERSECTION_DONE, events)
                else:
                    self.reset()
        return events

    def claims_tile(self):
        """The intersection tile this bot occupies for the coordinator (after its go)."""
        if self.phase == CROSSING or (self.phase == WAITING and self._last_event_at is not None):
            return self.tile
        return None
