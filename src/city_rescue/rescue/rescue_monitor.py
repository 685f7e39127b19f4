"""The rescue centre's bookkeeping: which bots are watched, what each one is
doing, and when a rescue starts and ends (2019 rescue centre, defects fixed).

RescueMonitor is fed poses, FSM states, manual triggers and the agents'
rescueDone / rescueStopped, and answers with Actions for the node to publish.
Policy beyond 2019:
- a rescue that ends with rescueStopped (monitoring removed, or the agent gave
  up after max_rescue_time) leaves the bot held in LANE_RECOVERY, stopped: no
  new automatic rescue starts for it; it is released (recovery_mode False) as
  soon as it is monitored and classified NORMAL_OPERATION again (put back by
  hand; the stuck timer does not run while held), and a manual trigger starts a
  new DEBUG rescue;
- /cslam_markers poses are used only for bots without a simple_loc pose for
  `cslam_fallback_after` seconds;
- poses older than the latest one of the same bot are dropped;
- a monitored bot found in LANE_RECOVERY without a rescue of this centre (its
  predecessor died mid-rescue) is rescued again if in distress, else released
  (recovery_mode False) on its first pose.
"""
import math
from dataclasses import dataclass
from typing import Optional

from city_rescue.rescue import distress
from city_rescue.common import naming, validate
from city_rescue.common.params import param
from city_rescue.rescue.distress import PoseHistory, classify

SIMPLE_LOC = "simple_loc"
RECOVERY_STATE = "LANE_RECOVERY"
CSLAM = "cslam"


@dataclass(frozen=True)
class InputParams:
    """Limits of the centre's input validation (common.validate), config key `input`."""
    max_pose_age: float = param(5.0, low=0.0, low_open=True)       # s: older /simple_loc_bots
                                    # stamps are dropped (< stuck_time: an old first pose
                                    # cannot fake a stuck bot)
    max_pose_future: float = param(1.0, low=0.0, low_open=True)    # s: stamps further ahead of
                                    # the centre's clock are dropped (a future stamp hides the
                                    # bot's next poses until then)
    cslam_max_age: float = param(10.0, low=0.0, low_open=True)     # s: cslam bot markers are
                                                                   # seconds old by design
    cslam_latency: float = param(3.0, low=0.0, low_open=True)      # s: age assumed for a cslam
                                                                   # marker with a zero stamp
    map_margin: float = param(0.3, low=0.0, low_open=True)         # m: poses further outside
                                                                   # the map are dropped
    warn_period: float = param(5.0, low=0.0, low_open=True)        # s: at most one warning per
                                                                   # topic and reason

    @property
    def simple_loc(self):
        return validate.StampLimits(self.max_pose_age, self.max_pose_future)

    @property
    def cslam(self):
        return validate.StampLimits(self.cslam_max_age, self.max_pose_future)


class MonitoredSet:
    """`all` or an explicit list of bot numbers, changed at run time by add/remove."""

    def __init__(self, every_bot, bots=()):
        self.every_bot = every_bot
        self.listed = set(bots)
        self.removed = set()

    @classmethod
    def parse(cls, value, number_of=naming.bot_number):
        """From the `monitored` parameter: "all", a list of numbers or vehicle names, one
        number, or a comma-separated string. number_of: vehicle name -> number or None."""
        if isinstance(value, int) and not isinstance(value, bool):
            value = [value]
        if isinstance(value, str):
            text = value.strip()
            if text.lower() == "all":
                return cls(True)
            value = [part for part in text.replace(",", " ").split() if part]
        if not isinstance(value, (list, tuple)):
            raise ValueError("monitored must be 'all' or a list of bot numbers, got %r" % (value,))
        bots = []
        for item in value:
            if isinstance(item, str) and not item.strip().isdigit():
                number = number_of(item.strip())
                if number is None:
                    raise ValueError("monitored: %r is neither a bot number nor a known vehicle"
                                     % (item,))
                bots.append(number)
                continue
            try:
                bots.append(validate.bot_number(int(item) if isinstance(item, str) else item))
            except (ValueError, validate.Rejected) as error:
                raise ValueError("monitored: %r is not a bot number (%s)" % (item, error)) from None
        return cls(False, bots)

    def add(self, bot):
        self.removed.discard(bot)
        self.listed.add(bot)

    def remove(self, bot):
        self.listed.discard(bot)
        self.removed.add(bot)

    def __contains__(self, bot):
        if bot in self.removed:
            return False
        return self.every_bot or bot in self.listed

    def describe(self):
        if self.every_bot:
            return "all" + (" except %s" % sorted(self.removed) if self.removed else "")
        return str(sorted(self.listed))


@dataclass
class BotRecord:
    bot: int
    veh: str
    history: PoseHistory
    monitored: bool = False
    fsm_state: str = ""
    distress_class: int = distress.NORMAL_OPERATION
    on_road: bool = False
    in_rescue: bool = False
    rescue_since: float = 0.0
    held: bool = False              # recovery_mode left True after a stopped / failed rescue
    rescue_failed: bool = False
    trigger: bool = False
    last_simple_loc: Optional[float] = None
    recovery_sent: bool = False     # this centre published recovery_mode for the bot

    @property
    def distress_name(self):
        name = distress.class_name(self.distress_class)
        return name + ", rescue failed" if self.rescue_failed else name

    @property
    def pose(self):
        return self.history.latest


@dataclass
class Actions:
    """What the node publishes after one input."""
    new_bot: bool = False                   # create per-bot topics, start its agent
    recovery_mode: Optional[bool] = None    # publish /<veh>/recovery_mode
    classification: Optional[int] = None    # publish /<veh>/distress_classification
    status_changed: bool = False            # republish /rescue/status now
    pose_updated: bool = False              # republish /<veh>/autobot_info


class RescueMonitor:
    def __init__(self, city_map, distress_params, monitored, cslam_fallback_after=2.0,
                 names=naming.veh_name):
        """names: bot number -> vehicle name (the tag database's name_for_number)."""
        self.map = city_map
        self.names = names
        self.params = distress_params
        self.monitored = monitored
        self.cslam_fallback_after = cslam_fallback_after
        self.bots = {}

    def record(self, bot):
        return self.bots.get(bot)

    def _ensure(self, bot, actions):
        record = self.bots.get(bot)
        if record is None:
            record = BotRecord(bot, self.names(bot), PoseHistory.for_params(self.params),
                               monitored=bot in self.monitored)
            self.bots[bot] = record
            actions.new_bot = True
            actions.status_changed = True
        return record

    def on_pose(self, bot, x, y, heading_deg, stamp, now, source=SIMPLE_LOC):
        """A localization estimate; classifies the bot unless it is being rescued."""
        actions = Actions()
        if not all(math.isfinite(v) for v in (x, y, heading_deg, stamp)):
            return actions
        record = self._ensure(bot, actions)
        if source == CSLAM and record.last_simple_loc is not None and \
                now - record.last_simple_loc < self.cslam_fallback_after:
            return actions
        if source == SIMPLE_LOC:
            record.last_simple_loc = now
        if record.pose is not None and stamp < record.pose[3]:
            return actions
        record.history.add(x, y, heading_deg, stamp, now)
        record.on_road = self.map.is_on_road(x, y)
        actions.pose_updated = True
        self._classify(record, now, actions)
        return actions

    def _classify(self, record, now, actions):
        if not record.monitored or record.in_rescue:
            return
        if record.held:
            record.history.mark_moved(now)      # held bots stand still on purpose
        result = classify(record.history, record.fsm_state, now, self.map, self.params,
                          record.trigger)
        if result != record.distress_class:
            actions.status_changed = True
        record.distress_class = result
        if result == distress.NORMAL_OPERATION:
            if record.held:
                record.held = False
                record.rescue_failed = False
                actions.recovery_mode = False
                actions.status_changed = True
            elif record.fsm_state == RECOVERY_STATE and not record.recovery_sent:
                # left in recovery by a centre that died: this one releases it
                actions.recovery_mode = False
            record.recovery_sent = record.recovery_sent or actions.recovery_mode is not None
            return
        if record.rescue_failed and result != distress.DEBUG:
            return
        record.in_rescue = True
        record.held = False
        record.rescue_failed = False
        record.rescue_since = now
        record.recovery_sent = True
        actions.recovery_mode = True
        actions.classification = result
        actions.status_changed = True

    def on_fsm_state(self, bot, state):
        actions = Actions()
        record = self._ensure(bot, actions)
        if state != record.fsm_state:
            record.fsm_state = state
            actions.status_changed = True
        return actions

    def on_rescue_done(self, bot, now):
        """The agent brought the bot back: release it to lane following, restart its stuck timer."""
        actions = Actions()
        record = self.bots.get(bot)
        if record is None or not record.in_rescue:
            return actions
        record.in_rescue = False
        record.held = False
        record.rescue_failed = False
        record.trigger = False
        record.distress_class = distress.NORMAL_OPERATION
        record.history.mark_moved(now)
        record.recovery_sent = True
        actions.recovery_mode = False
        actions.status_changed = True
        actions.pose_updated = True
        return actions

    def on_rescue_stopped(self, bot, now):
        """The agent stopped the bot without success: hold it (see module docstring)."""
        actions = Actions()
        record = self.bots.get(bot)
        if record is None or not record.in_rescue:
            return actions
        record.in_rescue = False
        record.held = True
        record.rescue_failed = record.monitored
        record.trigger = False
        actions.status_changed = True
        actions.pose_updated = True
        return actions

    def set_trigger(self, bot, value):
        record = self.bots.get(bot)
        if record is not None:
            record.trigger = bool(value)

    def set_monitored(self, bot, monitored):
        """add_duckiebot / remove_duckiebot; a removed bot in rescue is stopped by its agent."""
        actions = Actions()
        if monitored:
            self.monitored.add(bot)
        else:
            self.monitored.remove(bot)
        record = self.bots.get(bot)
        if record is not None and record.monitored != monitored:
            record.monitored = monitored
            if not monitored and not record.in_rescue:
                record.distress_class = distress.NORMAL_OPERATION
            actions.status_changed = True
            actions.pose_updated = True
        return actions
