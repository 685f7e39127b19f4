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
- OUT_OF_SIGHT: a monitored bot that was localized and got no new pose (towers or
  cslam) for `out_of_sight_time` is stopped (recovery_mode True, zero commands, remote
  emergency stop) or, with out_of_sight_action "alert", only reported; `left_map` tells a
  bot last seen at the map edge from one lost inside the map. Seen again, it is released
  and classified as usual;
- CRASHED: two bots whose footprints touch (within `crash_margin`) for
  `crash_contact_time` are a crash pair. Both are stopped; the one the rescue can move
  first is rescued first while the other is held, then the other; when the second rescue
  ends both are released together. With a `path_check` (the closed loop's planner) that is
  a bot for which a path to a lane exists; between two with (or two without) one, and with
  no path_check, the one with the longer free path behind it (the faithful rescue reverses).
  A first member that after `crash_swap_after` s of rescue has neither moved nor widened
  its gap to the partner by `crash_swap_progress` is stopped and held, and the partner is
  rescued first (once per pair): a bot ranked first with the map edge just behind it
  wriggled for the whole max_rescue_time while its partner, which had room, waited.
- queues (stuck_rule motion): a bot whose front is within `queue_gap` of another bot
  ahead of it stands still on purpose (behind a bot held at a stop line, or one in
  distress): its stuck timer restarts; the bot ahead is the one classified. While a bot
  the centre stops (in rescue, held, out of sight) is within `queue_gap` in front of a bot
  (not at a stop line), that bot's stuck timer pauses. Touching bots that both keep moving are no crash pair (a follower on a
  curve is seen a few cm from a slow bot ahead).
- one rescue at a time nearby: a bot in distress whose footprint is within `rescue_spacing`
  (two body lengths) of a bot in rescue is held stopped (recovery_mode True, zero commands)
  and its rescue starts only when no rescue is running that close (two bots that crash but
  are detected separately, e.g. one WRONG_HEADING, would otherwise be driven at once into
  each other), or the one nearby has run for `rescue_wait_max` (it may be blocked by the
  bot held for it).
- yielding: a healthy lane follower whose footprint, swept `yield_reach` along its lane
  ahead, comes within `yield_margin` of a bot in rescue is held stopped (recovery_mode
  True, a zero command: the override crash partners are held with) and released when that
  sweep is clear by yield_margin + `yield_release_margin`, the rescue is over, or it has run
  for `rescue_wait_max` (as for a bot held for a rescue nearby: the follower standing in its
  lane may be what blocks the rescue; held-out demo seed 4: a follower yielding in a frozen
  bot's only way out left it 'no path' for 60 s, and it yielded for all of them). A real
  Duckiebot stops only for what its camera sees: a bot under rescue merging across its lane
  or turning in place in front of it was seen too late, and the follower drove into it (the
  rescue's guard keeps the rescued bot off the others, not the others off it).
"""
import math
from dataclasses import dataclass, field, replace
from typing import Optional

from city_rescue.common import naming, validate
from city_rescue.common.angles import wrap_angle
from city_rescue.common.params import param
from city_rescue.common.duckiebot_body import BOT_LENGTH, BOT_WIDTH
from city_rescue.common.pose import Pose2D
from city_rescue.common.footprint import REACH, footprint_gap, footprints_touch, pose_footprint
from city_rescue.common.spatial_grid import SpatialGrid
from city_rescue.rescue import distress
from city_rescue.rescue.distress import PoseHistory, classify

SIMPLE_LOC = "simple_loc"
RECOVERY_STATE = "LANE_RECOVERY"
STOP_LINE_STATE = "INTERSECTION_COORDINATION"
CSLAM = "cslam"
STOP, ALERT = "stop", "alert"            # out_of_sight_action
NEXT, RESCUED = "next", "rescued"        # crash_turn of a pair member held stopped
FREE_PATH_STEPS = (0.05, 0.10, 0.15, 0.20, 0.25, 0.30)   # m reversed, to rank a crash pair
YIELD_STATES = ("LANE_FOLLOWING",)      # FSM states of a bot that may yield (drives its lane on its own)
YIELD_STEP = 0.05                       # m between the poses of a follower's lane ahead
YIELD_TURN_MAX = math.radians(60.0)     # a lane heading farther from the bot's own is not the lane it follows
YIELD_HEADING_MAX = math.radians(30.0)  # farther off its lane a bot is not driving it: the classifier's case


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
    rescue_from: Optional[Pose2D] = None    # where the current rescue started
    held: bool = False              # recovery_mode left True after a stopped / failed rescue
    rescue_failed: bool = False
    trigger: bool = False
    last_simple_loc: Optional[float] = None
    recovery_sent: bool = False     # this centre published recovery_mode for the bot
    last_seen: Optional[float] = None       # ROS time of the latest accepted pose
    out_of_sight: bool = False
    left_map: bool = False                  # out of sight with its last pose at the map edge
    sight_stopped: bool = False             # stopped by the centre because out of sight
    contacts: dict = field(default_factory=dict)   # bot -> ROS time the footprints began touching
    crash_partner: Optional[int] = None     # the other bot of a crash pair
    crash_partner_veh: str = ""
    crash_turn: str = ""                    # NEXT: held, rescued after the partner;
                                            # RESCUED: held until the partner is back too
    crash_swapped: bool = False             # the pair's turns were swapped (crash_swap_after)
    waiting_for: Optional[int] = None       # in distress, held stopped while this bot nearby
                                            # is in rescue (rescue_spacing)
    waiting_veh: str = ""
    yielding_to: Optional[int] = None       # healthy, held stopped while this bot in rescue is in
                                            # its lane ahead (yield_reach)
    yielding_veh: str = ""

    @property
    def distress_name(self):
        name = distress.class_name(self.distress_class)
        if self.out_of_sight:
            name += ", left the map" if self.left_map else ", lost inside the map"
        if self.crash_partner is not None:
            name += ", %s %s" % ({NEXT: "after", RESCUED: "rescued, waiting for"}.get(
                self.crash_turn, "with"), self.crash_partner_veh)
        elif self.waiting_for is not None:
            name += ", waiting for the rescue of %s" % self.waiting_veh
        elif self.yielding_to is not None:
            name += ", yielding to the rescue of %s" % self.yielding_veh
        return name + ", rescue failed" if self.rescue_failed else name

    @property
    def pose(self):
        return self.history.latest

    @property
    def held_stopped(self):
        """Held stopped by the centre without a rescue of its own (a crash partner's hold, or
        yielding to a rescue ahead): BotStatus.held, as /rescue/status and the scoreboard see it."""
        return self.held or self.yielding_to is not None


@dataclass
class Actions:
    """What the node publishes after one input."""
    new_bot: bool = False                   # create per-bot topics, start its agent
    recovery_mode: Optional[bool] = None    # publish /<veh>/recovery_mode
    classification: Optional[int] = None    # publish /<veh>/distress_classification
    status_changed: bool = False            # republish /rescue/status now
    pose_updated: bool = False              # republish /<veh>/autobot_info
    emergency_stop: Optional[bool] = None   # publish /<veh>/toggleEmergencyStop
    stop_now: bool = False                  # publish one zero command on lane_recovery car_cmd
    note: str = ""                          # a decision the log should explain (a pair's turns swapped)
    others: dict = field(default_factory=dict)   # bot -> Actions of other bots (crash partner)

    def of(self, bot):
        """The Actions of another bot, created on first use."""
        return self.others.setdefault(bot, Actions())


class RescueMonitor:
    def __init__(self, city_map, distress_params, monitored, cslam_fallback_after=2.0,
                 names=naming.veh_name, out_of_sight_action=STOP, path_check=None):
        """names: bot number -> vehicle name (the tag database's name_for_number); path_check:
        (Pose2D, [(x, y, heading rad) of the other bots]) -> whether the rescue finds a path to a
        lane from there (ClosedLoopController.finds_path), ranks a crash pair; None: free path only."""
        if out_of_sight_action not in (STOP, ALERT):
            raise ValueError("out_of_sight_action must be %s or %s, got %r"
                             % (STOP, ALERT, out_of_sight_action))
        self.map = city_map
        self.names = names
        self.params = distress_params
        self.monitored = monitored
        self.cslam_fallback_after = cslam_fallback_after
        self.out_of_sight_action = out_of_sight_action
        self.path_check = path_check
        self.bots = {}
        # Contacts, queues and rescues nearby are checked against the bots around a pose only.
        self.nearby = SpatialGrid(max(2.0 * REACH + distress_params.crash_margin
                                      + distress_params.crash_release_margin,
                                      BOT_LENGTH + distress_params.queue_gap,
                                      2.0 * REACH + distress_params.rescue_spacing,
                                      2.0 * REACH + distress_params.yield_reach + distress_params.yield_margin
                                      + distress_params.yield_release_margin))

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

    def on_pose(self, bot, pose, now, source=SIMPLE_LOC):
        """A localization estimate (a stamped Pose2D); classifies the bot unless it is being rescued."""
        actions = Actions()
        if not (pose.finite and pose.stamp is not None and math.isfinite(pose.stamp)):
            return actions
        record = self._ensure(bot, actions)
        if source == CSLAM and record.last_simple_loc is not None and \
                now - record.last_simple_loc < self.cslam_fallback_after:
            return actions
        if source == SIMPLE_LOC:
            record.last_simple_loc = now
        if record.pose is not None and pose.stamp < record.pose.stamp:
            return actions
        record.history.add(pose, now)
        self.nearby.move(bot, pose.x, pose.y)
        record.last_seen = now
        record.on_road = self.map.is_on_road(pose.x, pose.y)
        actions.pose_updated = True
        if record.out_of_sight:
            self._back_in_sight(record, now, actions)
        self._check_contacts(record, now, actions)
        self._check_swap(record, now, actions)
        self._check_yield(record, now, actions)
        self._classify(record, now, actions)
        return actions

    def tick(self, now):
        """Time-driven checks (no pose arrives for a bot out of sight): {bot: Actions}."""
        result = {}
        for record in self.bots.values():
            if record.monitored and not record.out_of_sight and record.last_seen is not None \
                    and now - record.last_seen > self.params.out_of_sight_time:
                actions = result.setdefault(record.bot, Actions())
                self._lost_sight(record, now, actions)
        return result

    # ---------------------------------------------------------------- out of sight

    def _lost_sight(self, record, now, actions):
        record.out_of_sight = True
        record.left_map = self._near_map_edge(record.pose.x, record.pose.y)
        record.distress_class = distress.OUT_OF_SIGHT
        record.trigger = False
        actions.status_changed = actions.pose_updated = True
        # A bot in rescue or held is in LANE_RECOVERY already: it stays stopped in any mode.
        record.sight_stopped = self.out_of_sight_action == STOP or record.in_rescue or record.held \
            or record.waiting_for is not None or record.yielding_to is not None
        record.in_rescue = False            # its agent stops the bot and ends that rescue
        record.waiting_for, record.waiting_veh = None, ""
        record.yielding_to, record.yielding_veh = None, ""
        self._leave_pair(record, now, actions)
        if record.sight_stopped:
            record.recovery_sent = True
            actions.classification = distress.OUT_OF_SIGHT
            actions.recovery_mode = True
            actions.emergency_stop = True
            actions.stop_now = True

    def _back_in_sight(self, record, now, actions):
        """Seen again: normal monitoring (this pose is classified next)."""
        record.out_of_sight = record.left_map = False
        record.distress_class = distress.NORMAL_OPERATION
        record.history.mark_moved(now)      # it stood still on purpose meanwhile
        actions.status_changed = True
        if record.sight_stopped:
            record.sight_stopped = record.held = record.rescue_failed = False
            actions.emergency_stop = False
            actions.recovery_mode = False   # overridden by the classification if in distress

    def _near_map_edge(self, x, y):
        width = self.map.width * self.map.tile_size
        height = self.map.height * self.map.tile_size
        margin = self.params.map_edge_margin
        return not (margin <= x <= width - margin and margin <= y <= height - margin)

    # ---------------------------------------------------------------- crashes

    def _check_contacts(self, record, now, actions):
        """Start or end the contact clocks of this bot with every other; a contact held for
        crash_contact_time makes a crash pair. Only the bots around it, and those it was
        touching (their contact ends), are looked at; only against a pose newer than
        crash_contact_time: a bot no tower sees any more (not yet OUT_OF_SIGHT) has driven on
        from its last pose, which the bot behind it then 'touched' (a false CRASHED in the
        5-seed demo check). A contact begins within crash_margin and ends only beyond
        crash_margin + crash_release_margin: two bots stopped nose to nose about crash_margin
        apart are seen by the towers a cm either side of it, which restarted the clock (a
        replayed crash was missed this way). Both bots must have been seen touching for
        crash_contact_time: a bot hidden from every tower 0.6 s after the bot ahead of it turned
        around was CRASHED (and rescued) on its last pose."""
        pose, margin = record.pose, self.params.crash_margin
        held_margin = margin + self.params.crash_release_margin
        reach = 2.0 * REACH + held_margin
        around = self.nearby.near(pose.x, pose.y)
        if record.contacts:
            around = sorted(set(around) | set(record.contacts))
        for other in (self.bots[bot] for bot in around):
            other_pose = other.pose
            if other is record or other_pose is None or not (record.monitored or other.monitored):
                continue
            if now - other.last_seen > self.params.crash_contact_time:
                continue        # not known where it is now: its contact clocks stay as they are
            touching = abs(other_pose.x - pose.x) <= reach and abs(other_pose.y - pose.y) <= reach \
                and not other.out_of_sight and footprints_touch(
                    pose, other_pose, held_margin if other.bot in record.contacts else margin)
            if not touching:
                if record.contacts:
                    record.contacts.pop(other.bot, None)
                    other.contacts.pop(record.bot, None)
                continue
            since = record.contacts.setdefault(other.bot, other.contacts.setdefault(record.bot, now))
            if self._may_crash(record) and self._may_crash(other) \
                    and self._contact_held(record, other, since, now):
                self._start_pair(record, other, now, actions)

    def _contact_held(self, record, other, since, now):
        """Both bots seen touching since `since` (None: released touching) for crash_contact_time,
        and not both driving on."""
        wait = self.params.crash_contact_time
        return since is not None and other.last_seen - since >= wait and now - since >= wait \
            and not self._both_driving(record, other)

    def _crashed_into(self, record, now):
        """A bot this one has touched for crash_contact_time but cannot pair with (in a pair
        already, or held), or None. A bot stopped against the back of a pair member stood
        'queued' behind it and was never classified (bench_rescue crash plans, robotarium1
        seeds 5102, 5103: not detected in 90 s, the member it pinned failed its rescue)."""
        if not self._may_crash(record):
            return None
        for bot, since in record.contacts.items():
            if self._contact_held(record, self.bots[bot], since, now):
                return self.bots[bot]
        return None

    def _release_contacts(self, record):
        """No new crash with the bots it still touches until they are apart (a bot released
        touching another would be CRASHED again on its next pose)."""
        for bot in record.contacts:
            record.contacts[bot] = self.bots[bot].contacts[record.bot] = None

    def _both_driving(self, record, other):
        """Both bots moved over the last crash_contact_time: they drive on, crashed bots stand. A slow
        bot's follower on a curve is seen 5-8 cm from it (a false CRASHED of two lane-following
        bots in the 5-seed demo check)."""
        return record.history.moving and other.history.moving

    @staticmethod
    def _may_crash(record):
        """Free for a new crash pair: not held, out of sight or in a pair already. A bot in a
        rescue of another class may be: bots that drive into each other often leave the lane
        or turn first, and a rescue may push into a parked bot."""
        return not (record.held or record.out_of_sight or record.crash_partner is not None)

    def _start_pair(self, record, other, now, actions):
        pair = [r for r in (record, other) if r.monitored]
        if not pair:
            return
        pair.sort(key=lambda r: (not self._path_found(r), -self.free_path(r), r.bot))
        for member in pair:
            partner = other if member is record else record
            member.crash_partner = partner.bot if len(pair) == 2 else None
            member.crash_partner_veh = partner.veh if len(pair) == 2 else ""
            member.crash_swapped = False
            member.distress_class = distress.CRASHED
            member.trigger = False
            member.waiting_for, member.waiting_veh = None, ""
            member.yielding_to, member.yielding_veh = None, ""
            member_actions = actions if member is record else actions.of(member.bot)
            member_actions.classification = distress.CRASHED
            member_actions.recovery_mode = True
            member.recovery_sent = True
            member_actions.stop_now = True
            member_actions.status_changed = member_actions.pose_updated = True
        self._begin_rescue(pair[0], now)
        if len(pair) == 2:
            self._hold_next(pair[1], now)

    @staticmethod
    def _hold_next(record, now):
        """Held stopped, rescued after its partner."""
        record.in_rescue = False       # its agent, if rescuing, stops it and ends that rescue
        record.held = True
        record.crash_turn = NEXT
        record.history.mark_moved(now)

    def _check_swap(self, record, now, actions):
        """The first member of a pair, in rescue for crash_swap_after without progress (neither
        moved nor its gap to the partner widened by crash_swap_progress), is stopped and held
        and the partner, waiting with crash_turn NEXT, is rescued first; once per pair."""
        after = self.params.crash_swap_after
        partner = self.bots.get(record.crash_partner)
        if after <= 0.0 or not record.in_rescue or record.crash_swapped or partner is None \
                or partner.crash_turn != NEXT or partner.out_of_sight or partner.pose is None \
                or now - record.rescue_since < after or record.rescue_from is None:
            return
        start, pose, progress = record.rescue_from, record.pose, self.params.crash_swap_progress
        partner_box = pose_footprint(partner.pose)
        widened = footprint_gap(pose_footprint(pose), partner_box) - footprint_gap(pose_footprint(start), partner_box)
        record.crash_swapped = partner.crash_swapped = True
        if math.hypot(pose.x - start.x, pose.y - start.y) >= progress or widened >= progress:
            return
        self._hold_next(record, now)
        actions.note = "%s made no progress in %.0f s of rescue: its crash partner %s goes first" \
            % (record.veh, now - record.rescue_since, partner.veh)
        actions.stop_now = True
        actions.status_changed = actions.pose_updated = True
        self._rescue_partner(partner, now, actions)

    def _path_found(self, record):
        """Whether the rescue's planner finds a path to a lane for this bot among the others
        (True without a path_check). A pinned bot ranked first by its free reverse path alone
        found none, stood until max_rescue_time and only then let its partner go (60 s)."""
        if self.path_check is None:
            return True
        others = [(o.pose.x, o.pose.y, o.pose.heading_rad) for o in self.bots.values()
                  if o is not record and o.pose is not None and not o.out_of_sight]
        return bool(self.path_check(record.pose, others))

    def free_path(self, record):
        """How far (m, up to 0.3) the bot can reverse before touching another bot or leaving
        the map: the rescue drives backwards, so the freer bot goes first."""
        pose = record.pose
        others = [o.pose for o in self.bots.values() if o is not record and o.pose is not None]
        free = 0.0
        for step in FREE_PATH_STEPS:
            moved = replace(pose, x=pose.x - step * math.cos(pose.heading_rad),
                            y=pose.y - step * math.sin(pose.heading_rad))
            if any(self.map.tile_at(cx, cy) is None
                   for cx, cy in pose_footprint(moved)):
                break
            if any(footprints_touch(moved, o, 0.0) and not footprints_touch(record.pose, o, 0.0)
                   for o in others):
                break
            free = step
        return free

    def _begin_rescue(self, record, now):
        record.recovery_sent = True
        record.in_rescue = True
        record.held = record.rescue_failed = False
        record.crash_turn = ""
        record.rescue_since = now
        record.rescue_from = record.pose

    def _rescue_partner(self, partner, now, actions):
        self._begin_rescue(partner, now)
        partner_actions = actions.of(partner.bot)
        partner_actions.recovery_mode = True
        partner_actions.classification = distress.CRASHED
        partner_actions.status_changed = partner_actions.pose_updated = True

    def _pair_rescue_ended(self, record, now, actions):
        """A pair member's rescue ended (done or failed): rescue the partner next, holding
        this one (True), or, after the second rescue, dissolve the pair (False)."""
        partner = self.bots.get(record.crash_partner)
        if partner is not None and partner.crash_turn == NEXT and not partner.in_rescue \
                and not partner.out_of_sight:
            record.held = True
            record.crash_turn = RESCUED
            self._rescue_partner(partner, now, actions)
            return True
        self._leave_pair(record, now, actions)
        return False

    def _leave_pair(self, record, now, actions):
        """The record leaves its pair (second rescue over, or out of sight): a partner still
        to be rescued is rescued now; one rescued and held for this one is released."""
        partner = self.bots.get(record.crash_partner)
        record.crash_partner, record.crash_turn, record.crash_swapped = None, "", False
        if partner is None or partner.crash_partner != record.bot:
            return
        turn = partner.crash_turn
        partner.crash_partner, partner.crash_turn, partner.crash_swapped = None, "", False
        if partner.bot in record.contacts:      # released touching: no new pair until apart
            record.contacts[partner.bot] = partner.contacts[record.bot] = None
        if turn == NEXT and not partner.in_rescue:
            self._rescue_partner(partner, now, actions)
        elif turn == RESCUED and partner.held and not partner.rescue_failed:
            partner.held = False
            partner.distress_class = distress.NORMAL_OPERATION
            partner.history.mark_moved(now)
            partner_actions = actions.of(partner.bot)
            partner_actions.recovery_mode = False
            partner_actions.status_changed = partner_actions.pose_updated = True

    # ---------------------------------------------------------------- classification

    def _classify(self, record, now, actions):
        if not record.monitored or record.in_rescue or record.out_of_sight \
                or record.crash_partner is not None:
            return
        if not record.trigger and any(since is not None and self._may_crash(self.bots[bot])
                                      for bot, since in record.contacts.items()):
            # Touching a bot free to pair: a crash pair in the making, not OUT_OF_LANE & co. A bot
            # against one in a pair already (or held) pairs with no one and is classified as usual:
            # in three-bot tangles it waited unclassified for the pair's whole rescue. Once it has
            # touched for crash_contact_time it is CRASHED on its own (rescued alone).
            return
        waiting = record.waiting_for is not None
        if waiting and self._keeps_waiting(record, now, actions):
            return
        if not record.trigger and self._crashed_into(record, now) is not None:
            result = distress.CRASHED   # stopped against a bot: no queue, no standstill rule
        else:
            result = self._classify_usual(record, now)
        if result != record.distress_class:
            actions.status_changed = True
        record.distress_class = result
        if result == distress.NORMAL_OPERATION:
            if record.held or waiting:
                record.held = False
                record.rescue_failed = False
                record.waiting_for, record.waiting_veh = None, ""
                actions.recovery_mode = False
                actions.status_changed = True
            elif record.fsm_state == RECOVERY_STATE and not record.recovery_sent:
                # left in recovery by a centre that died: this one releases it
                actions.recovery_mode = False
            record.recovery_sent = record.recovery_sent or actions.recovery_mode is not None
            return
        if record.rescue_failed and result != distress.DEBUG:
            return
        record.yielding_to, record.yielding_veh = None, ""     # in distress itself: no longer yielding
        nearby = self._rescue_nearby(record, now)
        if nearby is not None:                  # stopped now, rescued when that one is over
            record.recovery_sent = True
            record.waiting_for, record.waiting_veh = nearby.bot, nearby.veh
            actions.recovery_mode = True
            actions.classification = result
            actions.stop_now = actions.status_changed = True
            return
        record.waiting_for, record.waiting_veh = None, ""
        self._begin_rescue(record, now)
        actions.recovery_mode = True
        actions.classification = result
        actions.status_changed = True

    def _classify_usual(self, record, now):
        """classify() with the stuck timer of a held or queued bot restarted, and paused while
        a bot the centre stops stands in front of it."""
        if record.held or (record.fsm_state not in distress.INTERSECTION_FSM_STATES
                           and self._queued_behind(record) is not None):
            # Held or queued bots stand still on purpose. A bot at a stop line or crossing is no
            # queue (its FSM waits, which intersection_wait_time allows): a bot held at the line
            # with another frozen in the crossing ahead was detected 30-60 s late.
            record.history.mark_moved(now)
        elif self._stopped_in_front(record) is not None:
            record.history.pause()      # waiting for it: that time is no standstill of its own
        return classify(record.history, record.fsm_state, now, self.map, self.params, record.trigger)

    def _keeps_waiting(self, record, now, actions):
        """A waiting bot stays held, unclassified (its stuck timer runs: it is in distress
        already), while a rescue runs nearby; True while it does."""
        nearby = self._rescue_nearby(record, now)
        if nearby is None:
            return False
        if nearby.bot != record.waiting_for:
            record.waiting_for, record.waiting_veh = nearby.bot, nearby.veh
            actions.status_changed = True
        return True

    def _rescue_nearby(self, record, now):
        """A bot in rescue for less than rescue_wait_max whose footprint is within
        rescue_spacing of this one's, or None: one rescue at a time among close bots."""
        spacing, since = self.params.rescue_spacing, now - self.params.rescue_wait_max
        if spacing <= 0.0:
            return None
        pose, reach = record.pose, 2.0 * REACH + spacing
        for other in (self.bots[bot] for bot in self.nearby.near(pose.x, pose.y)):
            other_pose = other.pose
            if other is record or not other.in_rescue or other_pose is None or other.out_of_sight \
                    or other.rescue_since < since:
                continue
            if abs(other_pose.x - pose.x) <= reach and abs(other_pose.y - pose.y) <= reach \
                    and footprints_touch(pose, other_pose, spacing):
                return other
        return None

    def _stopped_in_front(self, record):
        """A bot the centre stops (in rescue, held, out of sight and stopped: by its last pose)
        whose footprint is within queue_gap of this one's, its axis in front of this one's, or
        None. The bots behind a bot hidden for 30 s were rescued as STUCK_GENERAL every 10 s, one
        standing in a crossing beside a 60 s rescue got STUCK_AT_INTERSECTION (5-seed demo check).
        A bot at a stop line waits for its turn, which intersection_wait_time allows."""
        gap = self.params.queue_gap
        if gap <= 0.0 or record.pose is None or self.params.stuck_rule == "2019" \
                or record.fsm_state == STOP_LINE_STATE:
            return None
        pose, reach = record.pose, 2.0 * REACH + gap
        cos_h, sin_h = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
        for other in (self.bots[bot] for bot in self.nearby.near(pose.x, pose.y)):
            other_pose = other.pose
            if other is record or other_pose is None or not self._stopped_by_centre(other):
                continue
            dx, dy = other_pose.x - pose.x, other_pose.y - pose.y
            if abs(dx) <= reach and abs(dy) <= reach and dx * cos_h + dy * sin_h > 0.0 \
                    and footprints_touch(pose, other_pose, gap):
                return other.bot
        return None

    @staticmethod
    def _stopped_by_centre(record):
        if record.out_of_sight:
            return record.sight_stopped
        return record.in_rescue or record.held or record.waiting_for is not None \
            or record.crash_partner is not None or record.yielding_to is not None

    def _queued_behind(self, record):
        """The bot in front of this one's nose within queue_gap (centres within a body width
        across its heading, facing the same way: two bots nose to nose block each other and
        are not a queue), or None; the 2019 stuck rule knows no queues."""
        gap = self.params.queue_gap
        if gap <= 0.0 or record.pose is None or self.params.stuck_rule == "2019":
            return None
        pose, reach = record.pose, BOT_LENGTH + gap
        cos_h, sin_h = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
        for other in (self.bots[bot] for bot in self.nearby.near(pose.x, pose.y)):
            if other is record or other.pose is None or other.out_of_sight:
                continue
            dx, dy = other.pose.x - pose.x, other.pose.y - pose.y
            if abs(dx) > reach or abs(dy) > reach:
                continue
            ahead, across = dx * cos_h + dy * sin_h, -dx * sin_h + dy * cos_h
            same_way = math.cos(other.pose.heading_rad - pose.heading_rad) > 0.0
            if 0.0 < ahead <= reach and abs(across) <= BOT_WIDTH and same_way:
                return other.bot
        return None

    # ---------------------------------------------------------------- yielding to a rescue

    def _check_yield(self, record, now, actions):
        """Hold a healthy lane follower whose lane ahead a bot in rescue blocks, or release it
        once clear (see module docstring)."""
        yielding = record.yielding_to is not None
        if not yielding and not self._may_yield(record):
            return
        blocker = self._rescue_ahead(record, yielding, now) if self.params.yield_reach > 0.0 else None
        if blocker is not None:
            if not yielding:
                record.recovery_sent = True
                actions.recovery_mode = True
                actions.stop_now = True
                actions.note = "%s yields to the rescue of %s in its lane ahead" % (record.veh, blocker.veh)
            if blocker.bot != record.yielding_to:
                actions.status_changed = True
            record.yielding_to, record.yielding_veh = blocker.bot, blocker.veh
            record.history.mark_moved(now)      # it stands on the centre's order
            return
        if yielding:
            record.yielding_to, record.yielding_veh = None, ""
            record.history.mark_moved(now)
            actions.recovery_mode = False
            actions.status_changed = True

    def _may_yield(self, record):
        """A monitored bot driving its lane on its own (moving, within YIELD_HEADING_MAX of its
        lane's heading, off intersections), in no distress nor hold of the centre's. A bot turned
        toward another (the simulator's crash fault) is not held so: stopped, it was never
        classified; nor is a standing one (it drives into nothing, and a stalled bot held so was
        never STUCK: rescue_classes.test); it yields once it starts."""
        if not (record.monitored and record.fsm_state in YIELD_STATES and record.pose is not None
                and record.distress_class == distress.NORMAL_OPERATION
                and record.history.moving) or record.in_rescue \
                or record.held or record.out_of_sight or record.trigger \
                or record.waiting_for is not None or record.crash_partner is not None:
            return False
        pose = record.pose
        lane = None if self.map.is_intersection(pose.x, pose.y) else self.map.ideal_heading(pose.x, pose.y)
        return lane is not None and abs(wrap_angle(lane - pose.heading_rad)) <= YIELD_HEADING_MAX

    def _rescue_ahead(self, record, yielding, now):
        """The first bot in rescue for less than rescue_wait_max, partly ahead of this bot's wheel
        axis, within yield_margin (yielding: plus yield_release_margin) of this bot's footprint
        swept along its lane ahead (lane_ahead), or None."""
        p = self.params
        since = now - p.rescue_wait_max
        margin = p.yield_margin + (p.yield_release_margin if yielding else 0.0)
        pose, reach = record.pose, 2.0 * REACH + p.yield_reach + margin
        rescued = [other for other in (self.bots[bot] for bot in self.nearby.near(pose.x, pose.y))
                   if other is not record and other.in_rescue and other.pose is not None
                   and not other.out_of_sight and other.rescue_since >= since and abs(other.pose.x - pose.x) <= reach
                   and abs(other.pose.y - pose.y) <= reach and _partly_ahead(pose, other.pose)]
        if not rescued:
            return None
        for ahead in self.lane_ahead(pose, p.yield_reach):
            for other in rescued:
                if footprints_touch(ahead, other.pose, margin):
                    return other
        return None

    def lane_ahead(self, pose, reach):
        """Poses of a lane follower from `pose` every YIELD_STEP up to `reach` along its lane: on
        straights and curves it turns with the map's lane heading (when that is within
        YIELD_TURN_MAX of its own: the lane it follows); in intersections and off the lanes it
        keeps its heading (the centre does not know the turn it chose)."""
        x, y, heading = pose.x, pose.y, pose.heading_rad
        poses = []
        for _ in range(int(math.ceil(reach / YIELD_STEP - 1e-9))):
            if not self.map.is_intersection(x, y):
                lane = self.map.ideal_heading(x, y)
                if lane is not None and abs(wrap_angle(lane - heading)) <= YIELD_TURN_MAX:
                    heading = lane
            x, y = x + YIELD_STEP * math.cos(heading), y + YIELD_STEP * math.sin(heading)
            poses.append(Pose2D(x, y, heading))
        return poses

    def on_fsm_state(self, bot, state):
        actions = Actions()
        record = self._ensure(bot, actions)
        if state != record.fsm_state:
            record.fsm_state = state
            actions.status_changed = True
        return actions

    def _end_rescue(self, bot, actions, failed):
        """The record of `bot` with its rescue ended (failed: counted as a failure while
        monitored), or None when it was in none."""
        record = self.bots.get(bot)
        if record is None or not record.in_rescue:
            return None
        record.in_rescue = False
        record.rescue_failed = failed and record.monitored
        record.trigger = False
        actions.status_changed = True
        actions.pose_updated = True
        return record

    def on_rescue_done(self, bot, now):
        """The agent brought the bot back: release it to lane following, restart its stuck timer."""
        actions = Actions()
        record = self._end_rescue(bot, actions, failed=False)
        if record is None or (record.crash_partner is not None
                              and self._pair_rescue_ended(record, now, actions)):
            return actions      # (a crash pair member: held in LANE_RECOVERY until its partner is back too)
        if record.distress_class == distress.CRASHED:
            self._release_contacts(record)      # rescued alone (the other bot unmonitored or paired)
        record.held = False
        record.distress_class = distress.NORMAL_OPERATION
        record.history.mark_moved(now)
        record.recovery_sent = True
        actions.recovery_mode = False
        return actions

    def on_rescue_stopped(self, bot, now):
        """The agent stopped the bot without success: hold it (see module docstring)."""
        actions = Actions()
        record = self._end_rescue(bot, actions, failed=True)
        if record is not None:
            record.held = True
            if record.crash_partner is not None:
                self._pair_rescue_ended(record, now, actions)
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


def _partly_ahead(pose, other):
    """Whether a corner of the footprint of a bot at `other` lies ahead of the wheel axis of one at
    `pose`: a rescue behind a follower (its own rear swept along its lane touches it) is no reason
    to hold it, driving on takes it away."""
    cos_h, sin_h = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
    return any((cx - pose.x) * cos_h + (cy - pose.y) * sin_h > 0.0 for cx, cy in pose_footprint(other))
