"""Distress classification of one bot (report §III-D), as a pure function.

The rescue centre keeps a PoseHistory per bot and calls classify() on every
pose update. Order of the checks and numbers follow the 2019 rescue centre:
manual trigger, off-road, wrong heading on a straight, then "not moved" with
the intersection special cases.
"""
import math
from dataclasses import dataclass

from city_rescue.common.angles import heading_difference_deg
from city_rescue.common.param_checks import finite_number, reject_unknown_keys


NORMAL_OPERATION = 0
OUT_OF_LANE = 1
WRONG_HEADING = 2
STUCK_AT_INTERSECTION = 3
STUCK_IN_INTERSECTION = 4
STUCK_GENERAL = 5
DEBUG = 6

NAMES = {
    NORMAL_OPERATION: "NORMAL_OPERATION",
    OUT_OF_LANE: "OUT_OF_LANE",
    WRONG_HEADING: "WRONG_HEADING",
    STUCK_AT_INTERSECTION: "STUCK_AT_INTERSECTION",
    STUCK_IN_INTERSECTION: "STUCK_IN_INTERSECTION",
    STUCK_GENERAL: "STUCK_GENERAL",
    DEBUG: "DEBUG",
}

# FSM states in which a bot legitimately waits at an intersection.
INTERSECTION_FSM_STATES = ("INTERSECTION_COORDINATION", "INTERSECTION_CONTROL")


def class_name(distress_class):
    return NAMES.get(distress_class, "UNKNOWN(%s)" % distress_class)


@dataclass
class DistressParams:
    """2019 defaults. movement_threshold is in metres: the 2019 launch file set
    `dist_thres: 0.5`, which the code compared against metres."""
    stuck_time: float = 10.0               # s without movement before STUCK_*
    intersection_wait_time: float = 30.0   # s allowed in INTERSECTION_* FSM states
    max_heading_error_deg: float = 70.0    # the code used 70 (report text: 90)
    movement_threshold: float = 0.5        # m

    @classmethod
    def from_dict(cls, values, source="rescue centre ~distress"):
        """Build from a parameter dict, rejecting unknown keys and bad numbers."""
        if not isinstance(values, dict):
            raise ValueError("%s must be a mapping, got %r" % (source, values))
        reject_unknown_keys(cls, values, source)
        return cls(**{name: finite_number(value, name, source, low=0.0)
                      for name, value in values.items()})


class PoseHistory:
    """What the classifier needs of a bot's past: its latest pose and when it
    last moved more than the movement threshold from where it stood still."""

    def __init__(self, movement_threshold):
        self.movement_threshold = movement_threshold
        self.latest = None          # (x, y, heading_deg, stamp)
        self.anchor = None          # (x, y) where the bot was when it last moved
        self.last_moved = None      # s

    def add(self, x, y, heading_deg, stamp):
        self.latest = (x, y, heading_deg, stamp)
        if self.anchor is None or math.hypot(x - self.anchor[0], y - self.anchor[1]) \
                > self.movement_threshold:
            self.anchor = (x, y)
            self.last_moved = stamp

    def mark_moved(self, now):
        """Restart the stuck timer (after a rescue, as 2019 did)."""
        if self.latest is not None:
            self.anchor = (self.latest[0], self.latest[1])
        self.last_moved = now

    @property
    def empty(self):
        return self.latest is None



def classify(history, fsm_state, now, city_map, params, manual_trigger=False):
    """Distress class of a bot. history: PoseHistory; fsm_state: plain string or
    None; now: s; city_map: CityMap. Without any pose only DEBUG can be
    returned (the operator asked for it); otherwise nothing is known."""
    if manual_trigger:
        return DEBUG
    if history.empty:
        return NORMAL_OPERATION
    x, y, heading_deg, _ = history.latest
    if not city_map.is_on_road(x, y):
        return OUT_OF_LANE
    if city_map.is_straight(x, y):
        ideal = city_map.ideal_heading(x, y)
        if ideal is not None and \
                abs(heading_difference_deg(heading_deg, ideal)) > params.max_heading_error_deg:
            return WRONG_HEADING
    still_for = now - history.last_moved
    if still_for > params.stuck_time:
        if fsm_state in INTERSECTION_FSM_STATES:
            if still_for > params.intersection_wait_time:
                return STUCK_AT_INTERSECTION
            return NORMAL_OPERATION
        if city_map.is_intersection(x, y):
            return STUCK_IN_INTERSECTION
        return STUCK_GENERAL
    return NORMAL_OPERATION
