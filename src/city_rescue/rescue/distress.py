"""Distress classification of one bot (report §III-D), as a pure function.

The rescue centre keeps a PoseHistory per bot and calls classify() on every
pose update. Order of the checks and numbers follow the 2019 rescue centre:
manual trigger, off-road, wrong heading on a straight, then "not moved" with
the intersection special cases.

"Not moved" has two rules (DistressParams.stuck_rule):
- `motion` (default): the bot counts as moving whenever its position, averaged over
  `motion_smoothing` seconds (localization noise averages out), is more than
  `motion_threshold` from where it last moved. Any real motion, however slow (above
  motion_threshold / stuck_time, 4 mm/s by default), or a stop shorter than stuck_time
  keeps the stuck timer from running out; a standing bot whose estimate only jitters
  (about 1 cm) does not reset it. The latest pose's delay (received - stamp) is not
  counted as standstill, so a localization that lags does not lengthen it.
- `2019`: moved more than `movement_threshold` (0.5 m) from where it last moved. A bot
  slower than 0.05 m/s, or one that stood for a while and then crawled, was declared
  stuck while lane following (a false rescue on real lab data).
"""
import collections
import math
from dataclasses import dataclass

from city_rescue.common.angles import wrap_angle
from city_rescue.common.duckiebot_body import BOT_LENGTH
from city_rescue.common.params import param


NORMAL_OPERATION = 0
OUT_OF_LANE = 1
WRONG_HEADING = 2
STUCK_AT_INTERSECTION = 3
STUCK_IN_INTERSECTION = 4
STUCK_GENERAL = 5
DEBUG = 6
OUT_OF_SIGHT = 7    # beyond 2019: localized once, then seen by no tower nor cslam
CRASHED = 8         # beyond 2019: footprint touching another bot's

NAMES = {
    NORMAL_OPERATION: "NORMAL_OPERATION",
    OUT_OF_LANE: "OUT_OF_LANE",
    WRONG_HEADING: "WRONG_HEADING",
    STUCK_AT_INTERSECTION: "STUCK_AT_INTERSECTION",
    STUCK_IN_INTERSECTION: "STUCK_IN_INTERSECTION",
    STUCK_GENERAL: "STUCK_GENERAL",
    DEBUG: "DEBUG",
    OUT_OF_SIGHT: "OUT_OF_SIGHT",
    CRASHED: "CRASHED",
}

# FSM states in which a bot legitimately waits at an intersection.
INTERSECTION_FSM_STATES = ("INTERSECTION_COORDINATION", "INTERSECTION_CONTROL")

STUCK_RULES = ("motion", "2019")


def class_name(distress_class):
    return NAMES.get(distress_class, "UNKNOWN(%s)" % distress_class)


@dataclass
class DistressParams:
    """2019 numbers, except the stuck rule (module docstring; `2019` restores it).
    movement_threshold is in metres: the 2019 launch file set `dist_thres: 0.5`,
    which the code compared against metres."""
    stuck_time: float = param(10.0, low=0.0)               # s without movement before STUCK_*
    intersection_wait_time: float = param(30.0, low=0.0)   # s allowed in INTERSECTION_* FSM states
    max_heading_error_deg: float = param(70.0, low=0.0)    # the code used 70 (report text: 90)
    movement_threshold: float = param(0.5, low=0.0)        # m, stuck_rule 2019
    stuck_rule: str = param("motion", choices=STUCK_RULES)   # motion | 2019
    motion_threshold: float = param(0.04, low=0.0)         # m, stuck_rule motion: 4 x a still bot's noise
    motion_smoothing: float = param(1.0, low=0.0)          # s, stuck_rule motion: position averaging window
    out_of_sight_time: float = param(5.0, low=0.0)         # s without a new pose (towers or cslam): OUT_OF_SIGHT
    map_edge_margin: float = param(0.15, low=0.0)          # m: last pose this close to the map edge = left the map
    crash_margin: float = param(0.05, low=0.0)             # m: footprints closer than this touch
    crash_release_margin: float = param(0.03, low=0.0)     # m: a contact ends only this far beyond crash_margin
    crash_contact_time: float = param(1.0, low=0.0)        # s of continuous touching before CRASHED
    crash_swap_after: float = param(8.0, low=0.0)          # s: a pair's first rescue without progress
                                    # by then is held and the partner rescued first; 0: never
    crash_swap_progress: float = param(0.04, low=0.0)      # m moved or gap to the partner widened: progress
    queue_gap: float = param(0.25, low=0.0)                # m, stuck_rule motion: a bot this close behind another waits in a queue
    rescue_spacing: float = param(2.0 * BOT_LENGTH, low=0.0)   # m between footprints: a bot in distress
                                    # this close to a bot in rescue is held stopped until that rescue
                                    # is over (two body lengths); 0: no such hold (2019)
    rescue_wait_max: float = param(10.0, low=0.0)          # s: a rescue nearby running longer than
                                    # this holds no one, nor makes anyone yield (it may be blocked
                                    # by the bot held for it)
    yield_reach: float = param(0.35, low=0.0)              # m of lane ahead of a lane follower checked
                                    # for a bot in rescue (its footprint swept along it); 0: no yield
    yield_margin: float = param(0.08, low=0.0)             # m between that sweep and the rescued bot's
                                    # footprint: closer, the follower is held stopped (yields)
    yield_release_margin: float = param(0.04, low=0.0)     # m more before a yielding bot is released


class PoseHistory:
    """What the classifier needs of a bot's past: its latest pose and when it
    last moved more than the movement threshold from where it stood still.

    smoothing 0 compares every pose with the anchor (the 2019 rule); smoothing > 0
    compares the mean position of the poses of the last `smoothing` seconds."""

    def __init__(self, movement_threshold, smoothing=0.0, motion_window=0.0):
        """motion_window: s over which `moving` measures the displacement (0: never moving)."""
        self.movement_threshold = movement_threshold
        self.smoothing = smoothing
        self.motion_window = motion_window
        self.latest = None          # Pose2D, stamped
        self.anchor = None          # (x, y) where the bot was when it last moved
        self.last_moved = None      # s
        self.lag = 0.0              # s the latest pose arrived after its stamp
        self._recent = collections.deque()   # (stamp, x, y) within `smoothing`
        self._track = collections.deque()    # (stamp, position) over motion_window
        self._previous_stamp = None

    @classmethod
    def for_params(cls, params):
        """The history that implements params.stuck_rule."""
        if params.stuck_rule == "2019":
            return cls(params.movement_threshold)
        return cls(params.motion_threshold, params.motion_smoothing, params.crash_contact_time)

    def add(self, pose, received=None):
        """A stamped Pose2D, received at `received` (None: at once)."""
        self._previous_stamp = self.latest.stamp if self.latest is not None else None
        self.latest = pose
        stamp = pose.stamp
        self.lag = max(0.0, received - stamp) if received is not None else 0.0
        position = self._smoothed(pose.x, pose.y, stamp)
        if self.anchor is None or math.hypot(position[0] - self.anchor[0],
                                             position[1] - self.anchor[1]) \
                > self.movement_threshold:
            self.anchor = position
            self.last_moved = stamp
        if self.motion_window > 0.0:
            self._track.append((stamp, position))
            while len(self._track) > 1 and self._track[1][0] <= stamp - self.motion_window:
                self._track.popleft()

    def _smoothed(self, x, y, stamp):
        if self.smoothing <= 0.0:
            return x, y
        self._recent.append((stamp, x, y))
        while self._recent[0][0] < stamp - self.smoothing:
            self._recent.popleft()
        return self._mean()

    def _mean(self):
        count = len(self._recent)
        return (sum(p[1] for p in self._recent) / count, sum(p[2] for p in self._recent) / count)

    @property
    def moving(self):
        """Whether the position moved more than the threshold over the last motion_window s,
        whatever mark_moved did (a held or queued bot's stuck timer restarts: it still stands)."""
        if len(self._track) < 2 or self._track[0][0] > self.latest.stamp - self.motion_window:
            return False        # too short a history to tell
        (_, start), (_, end) = self._track[0], self._track[-1]
        return math.hypot(end[0] - start[0], end[1] - start[1]) > self.movement_threshold

    def pause(self):
        """The time since the previous pose does not count as standing still (the stuck timer
        pauses, unlike mark_moved)."""
        if self.last_moved is not None and self._previous_stamp is not None:
            self.last_moved = min(self.latest.stamp,
                                  self.last_moved + max(0.0, self.latest.stamp - self._previous_stamp))

    def mark_moved(self, now):
        """Restart the stuck timer (after a rescue, as 2019 did) from the current (smoothed)
        position; the smoothing window and `moving` go on."""
        if self.latest is not None:
            self.anchor = self._mean() if self._recent else (self.latest.x, self.latest.y)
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
    pose = history.latest
    x, y = pose.x, pose.y
    if not city_map.is_on_road(x, y):
        return OUT_OF_LANE
    if city_map.is_straight(x, y):
        ideal = city_map.ideal_heading(x, y)
        if ideal is not None and abs(wrap_angle(pose.heading_rad - ideal)) \
                > math.radians(params.max_heading_error_deg):
            return WRONG_HEADING
    # The motion rule counts observed time: poses that reach the centre late (a loaded
    # localization) must not add their delay to a bot's standstill.
    still_for = now - history.last_moved - (0.0 if params.stuck_rule == "2019" else history.lag)
    if still_for > params.stuck_time:
        if fsm_state in INTERSECTION_FSM_STATES:
            if still_for > params.intersection_wait_time:
                return STUCK_AT_INTERSECTION
            return NORMAL_OPERATION
        if city_map.is_intersection(x, y):
            return STUCK_IN_INTERSECTION
        return STUCK_GENERAL
    return NORMAL_OPERATION
