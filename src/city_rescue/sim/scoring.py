"""Scoring of rescues in the simulated lab: fault -> detection -> rescue outcome.

The simulator's ground truth is the judge. Each injected fault opens a record; the
rescue centre's /rescue/status tells when it noticed (distress class != 0 or
in_rescue) and when its rescue ended; the truth tells how far the bot travelled
before that, whether it collided meanwhile, and whether the rescue worked: success
means that after the rescue ended the bot is back in LANE_FOLLOWING (or waiting at a stop
line in INTERSECTION_COORDINATION), in its lane (right direction), and stays in normal
driving (lane following in its lane, or the stop line and crossing of indefinite navigation,
without collision) for `settle_s` (10 s) in a row, and drives on (moves at least
`min_drive_m` within those 10 s, else the stretch starts again: a bot standing still in its
lane has not been rescued). Rescue time: detection to the start of that stretch. Shared by scripts/demo and scripts/scenarios.

Inputs are duck-typed so nodes pass their messages straight in: truth objects have
the SimBotTruth fields (veh, x, y, tile_kind, on_road, in_lane, in_collision,
fsm_state, fault, v), status objects the BotStatus ones (veh, distress_class, in_rescue).
"""
from dataclasses import dataclass, field

from city_rescue.rescue.distress import (CRASHED, INTERSECTION_FSM_STATES, NORMAL_OPERATION,
                                         OUT_OF_LANE, OUT_OF_SIGHT, STUCK_AT_INTERSECTION,
                                         STUCK_GENERAL, STUCK_IN_INTERSECTION, WRONG_HEADING,
                                         class_name)
from city_rescue.common.duckiebot_body import BOT_LENGTH
FAULT_KINDS = ("off_road", "turn_around", "stall", "freeze_in_intersection", "hold_at_stop_line",
               "crash", "hide")
TELEPORT_STEP_M = 0.1        # a larger jump between two truths is a fault's push, not driving
END_GRACE_S = 2.0            # s for the FSM to follow the centre's recovery_mode False
CONTACT_OVER_S = 2.0         # s apart after a hit: past the centre's crash_contact_time (1 s) and pose delay
STOOD_WITHIN_S = 2.0         # s: an alarm this soon after a long standstill ended is about that standstill
LONG_STAND_S = 10.0          # s standing: longer than any stop-line wait (2-5 s), the centre's stuck time
BLOCKED_SPEED = 0.02         # m/s: a lane-following or waiting bot this slow is standing (queued, blocked)


def tile_class(tile_kind):
    """straight / curve / intersection / off_road: the groups the 2019 report compared."""
    kind = tile_kind or ""
    if kind == "straight":
        return "straight"
    if kind.startswith("curve"):
        return "curve"
    if kind.startswith("3way") or kind == "4way":
        return "intersection"
    return "off_road"


def expected_class(kind, tile_kind, fsm_state):
    """The distress class the rules give for a fault, from the truth at injection.

    `hide`: OUT_OF_SIGHT, which stops the bot but must never start a rescue; `crash`: CRASHED.
    """
    if kind == "hide":
        return OUT_OF_SIGHT
    if kind == "crash":
        return CRASHED
    if kind == "off_road":
        return OUT_OF_LANE
    if kind == "turn_around":
        return WRONG_HEADING
    if kind == "hold_at_stop_line" or fsm_state in INTERSECTION_FSM_STATES:
        return STUCK_AT_INTERSECTION
    if kind == "freeze_in_intersection" or tile_class(tile_kind) == "intersection":
        return STUCK_IN_INTERSECTION
    return STUCK_GENERAL


OUT_OF_TIME = "out_of_time"     # result of a fault the run ended on before any of its timeouts


@dataclass
class Event:
    time: float
    veh: str
    kind: str           # fault, effect, detected, rescue_started, rescue_finished, rescue_failed,
                        # success, failed, ok, false_alarm, secondary, forced
    text: str


@dataclass
class FaultRecord:
    index: int
    veh: str
    kind: str
    injected_at: float                  # the request
    other_bot: str = ""
    effective_at: float = None          # the truth first shows the fault
    tile_kind: str = ""                 # where the bot was then
    fsm_state: str = ""
    expected: object = None             # class number; None: no rescue expected (or not in effect yet)
    detected_at: float = None
    detected_class: int = None
    distance_m: float = 0.0             # travelled between injection and detection
    rescue_started_at: float = None
    rescue_ended_at: float = None
    revealed_at: float = None           # hide: the watch ended, the bot is shown to the towers again
    contact_at: float = None            # crash: the truth first shows the footprints touching
    crashed_at: float = None            # crash: the centre first says CRASHED
    lane_following_since: float = None  # start of the current good stretch after detection
    succeeded_at: float = None          # time the bot was back in lane following for good
    result: str = "pending"             # pending, success, failed, not_detected, not_in_effect,
                                        # rescued_hidden (hide: a rescue started),
                                        # not_applicable (the map or the sim cannot have it here),
                                        # not_injected (no free bot in its situation in time)
                                        # out_of_time (the run ended within the fault's timeouts)
    reason: str = ""
    commands: int = 0
    collisions: int = 0
    _last_xy: tuple = field(default=None, repr=False)
    _in_collision: bool = field(default=False, repr=False)
    _in_rescue: bool = field(default=False, repr=False)
    _good_start_xy: tuple = field(default=None, repr=False)
    _tile_before: str = field(default="", repr=False)
    _end_told: bool = field(default=True, repr=False)
    _latest_start: float = field(default=None, repr=False)
    _own_expected: object = field(default=None, repr=False)    # the class before a hit made it CRASHED
    _apart_since: float = field(default=None, repr=False)      # since when the hit bots stand apart
    _stopped_by_yield: bool = field(default=False, repr=False)  # held by a yield before any alarm

    @property
    def open(self):
        return self.result == "pending"

    @property
    def tile(self):
        """The tile class where the fault took effect; "-" when it never did."""
        return tile_class(self.tile_kind) if self.tile_kind else "-"

    @property
    def detection_delay(self):
        if self.detected_at is None:
            return None
        return self.detected_at - (self.effective_at if self.effective_at is not None else self.injected_at)

    @property
    def distance_bot_lengths(self):
        return self.distance_m / BOT_LENGTH if self.detected_at is not None else None

    @property
    def rescue_time(self):
        """Detection -> back in lane following (the start of the 10 s good stretch)."""
        if self.succeeded_at is None or self.detected_at is None:
            return None
        return self.succeeded_at - self.detected_at

    @property
    def class_correct(self):
        return self.expected is not None and self.detected_class == self.expected

    def as_dict(self):
        return {
            "index": self.index, "bot": self.veh, "kind": self.kind, "other_bot": self.other_bot,
            "injected_at": self.injected_at, "effective_at": self.effective_at,
            "tile_kind": self.tile_kind, "tile": self.tile,
            "fsm_state": self.fsm_state,
            "expected_class": self.expected, "expected_name": _name(self.expected),
            "detected": self.detected_at is not None, "detected_class": self.detected_class,
            "detected_name": _name(self.detected_class), "class_correct": self.class_correct,
            "detection_delay_s": self.detection_delay, "detection_distance_m": self.distance_m
            if self.detected_at is not None else None,
            "detection_distance_bot_lengths": self.distance_bot_lengths,
            "rescue_started_at": self.rescue_started_at, "rescue_ended_at": self.rescue_ended_at,
            "success": self.result == "success", "result": self.result, "reason": self.reason,
            "time_to_lane_following_s": self.rescue_time, "commands": self.commands,
            "collisions_during_rescue": self.collisions,
            "contact_at": self.contact_at, "crashed_at": self.crashed_at,
            "crashed_delay_s": self.crashed_at - self.contact_at
            if self.crashed_at is not None and self.contact_at is not None else None,
        }


def _name(distress_class):
    return "-" if distress_class is None else class_name(distress_class)


@dataclass(frozen=True)
class ScoringParams:
    settle_s: float = 10.0            # success: lane following this long ...
    min_drive_m: float = 0.3          # ... and driving on (a still-stalled bot has not been rescued)
    effect_timeout_s: float = 60.0    # an armed fault (next intersection) must take effect by then
    detect_timeout_s: float = 90.0    # after the effect: STUCK_AT_INTERSECTION needs 30 s of standstill,
                                      # and an estimate that jumps past the motion threshold (a bot seen
                                      # by another tower) restarts that timer (measured: 31 to 61 s)
    rescue_timeout_s: float = 120.0   # after detection
    hide_watch_s: float = 30.0        # a hidden bot is watched this long for unwanted rescues,
                                      # then shown again: success when it drives on normally


class Scoreboard:
    """Bookkeeping of one run. Feed it faults, truths, statuses and rescue commands in time order."""

    def __init__(self, params=ScoringParams()):
        self.params = params
        self.records = []
        self.events = []
        self.false_alarms = []         # (time, veh, class)
        self._status = {}              # veh -> (distress_class, in_rescue)
        self._truth = {}               # veh -> latest truth
        self._written_off = set()      # bots whose rescue failed: their later alarms are not false
        self._healthy_since = {}       # veh -> sim time since when the truth shows it fine
        self._stand = {}               # veh -> (start, end) of its latest standstill in lane or at a stop line
        self._yielding = set()         # bots the centre holds for a rescue ahead of them (traffic)

    # ---- inputs -------------------------------------------------------------------------
    def fault_injected(self, now, veh, kind, other_bot=""):
        """Open a record per bot hit (both bots of a crash); returns the new events.

        Faults that wait for an intersection take effect later: the record's clock
        (delay, distance, expected class from the situation) starts when the truth
        first shows the fault.
        """
        events = []
        for hit in [veh] + ([other_bot] if kind == "crash" and other_bot else []):
            partner = (other_bot if hit == veh else veh) if kind == "crash" else ""
            record = FaultRecord(len(self.records) + 1, hit, kind, now, other_bot=partner)
            before = self._truth.get(hit)
            record._tile_before = before.tile_kind if before is not None else ""
            self.records.append(record)
            with_other = " with %s" % partner if partner else ""
            events.append(self._event(now, hit, "fault", "fault %s%s injected" % (kind, with_other)))
        return events

    def not_played(self, now, kind, result, reason, tile=""):
        """A planned fault that was never injected (result not_applicable or not_injected),
        recorded with its reason ("not applicable here: ...", "not injected: ...") so that no
        planned fault goes missing from a run."""
        record = FaultRecord(len(self.records) + 1, "-", kind, now, result=result, reason=reason)
        record._tile_before = tile
        self.records.append(record)
        return [self._event(now, "-", "failed" if result == "not_injected" else "ok", "%s %s" % (kind, reason))]

    def on_truth(self, now, truths):
        """truths: iterable of SimBotTruth-like objects at sim time `now`."""
        events = []
        for truth in truths:
            self._truth[truth.veh] = truth
            self._track_health(now, truth)
            self._track_standing(now, truth)
            record = self._open_record(truth.veh)
            if record is None:
                continue
            if record.effective_at is None:
                if truth.fault != record.kind:
                    continue
                events.append(self._take_effect(now, record, truth))
            if record.kind == "crash" and truth.in_collision and record.contact_at is None:
                record.contact_at = now
            elif truth.in_collision and record.detected_at is None \
                    and record.expected not in (None, CRASHED):
                # Another bot drove into the faulted one.
                record._own_expected, record.expected = record.expected, CRASHED
                events.append(self._event(now, truth.veh, "hit", "hit by another bot before the "
                                          "detection: now expect CRASHED"))
            events.extend(self._contact_over(now, record, truth))
            self._track_motion(record, truth)
            events.extend(self._tell_rescue_end(now, record, truth))
            events.extend(self._check_outcome(now, record, truth))
        for record in self.records:
            if record.open:
                events.extend(self._check_timeouts(now, record))
        return events

    def on_status(self, now, statuses):
        """statuses: iterable of BotStatus-like objects (the rescue centre's view)."""
        events = []
        for status in statuses:
            previous_class, previous_rescue = self._status.get(status.veh, (NORMAL_OPERATION, False))
            self._status[status.veh] = (status.distress_class, status.in_rescue)
            if yielding(status):
                self._yielding.add(status.veh)
            else:
                self._yielding.discard(status.veh)
            # A crash pair's first bot, held after its rescue until the partner is back, is
            # still in the pair's rescue.
            rescuing = status.in_rescue or bool(
                getattr(status, "held", False) and getattr(status, "crash_partner", "")
                and not getattr(status, "rescue_failed", False))
            alarm = status.distress_class != NORMAL_OPERATION or status.in_rescue
            was_alarm = previous_class != NORMAL_OPERATION or previous_rescue
            record = self._open_record(status.veh)
            armed = record if record is not None and record.effective_at is None else None
            if armed is not None:
                record = None         # an alarm before the fault took effect is not its detection
            if record is None:
                if alarm and not was_alarm:
                    events.extend(self._unexplained_alarm(now, status))
                if status.in_rescue and armed is not None:
                    # Rescued on its way (seed 23: two bots at a crossing seen CRASHED): disarmed now
                    # (to_clear drops the armed fault), not after effect_timeout_s with every later
                    # fault waiting for it.
                    events.append(self._close(now, armed, "not_in_effect", "disarmed: the centre "
                                              "rescued the bot (%s) before the fault took effect"
                                              % _name(status.distress_class)))
                continue
            if yielding(status) and record.kind != "hide" and (record.detected_at is None
                                                               or record._stopped_by_yield):
                # Stopped by the centre's yield before any alarm of its own (a crash fault's bot driving
                # in its lane at its partner under rescue): that stop is the centre's handling, its
                # release the end (the fault ended with the stop); it must drive on normally then.
                record._stopped_by_yield = alarm = rescuing = True
            else:
                record._stopped_by_yield = False
            if alarm and record.detected_at is None:
                record.detected_at = now
                record.detected_class = status.distress_class
                verdict = "as expected" if record.class_correct else "expected %s" % _name(record.expected)
                events.append(self._event(
                    now, status.veh, "detected", "distress detected: %s (%s) after %.1f s, %.1f bot lengths"
                    % (_name(status.distress_class), verdict, record.detection_delay,
                       record.distance_bot_lengths)))
            if record.kind == "hide":
                events.extend(self._hidden_status(now, record, status, alarm))
                continue
            if record.kind == "crash" and status.distress_class == CRASHED and record.crashed_at is None:
                record.crashed_at = now
            if rescuing and not record._in_rescue:
                if record.rescue_started_at is None:
                    record.rescue_started_at = now
                record._latest_start = now
                events.append(self._event(now, status.veh, "rescue_started", "rescue started"))
                record.lane_following_since = None
            if record._in_rescue and not rescuing:
                record.rescue_ended_at = now
                record._end_told = False       # finished or failed: the truth's FSM will tell
            elif was_alarm and not alarm and record.rescue_started_at is None:
                # Detected, held (waiting for a rescue nearby) and found normal again before its own
                # rescue began (a crash fault's bot briefly OUT_OF_LANE beside its partner's rescue,
                # back in its lane by itself: robotarium1 seed 5007): the centre released it, the
                # outcome is judged from there instead of never (failed after rescue_timeout_s).
                record.rescue_ended_at = record._latest_start = now
                record._end_told = False
            record._in_rescue = rescuing
        return events

    def _hidden_status(self, now, record, status, alarm):
        """hide: never a rescue; once shown again, the centre's release is the 'rescue end'."""
        if status.in_rescue and record.rescue_started_at is None:
            record.rescue_started_at = now
            if record.rescue_ended_at is not None:
                # Shown again and released: a later alarm (e.g. waiting at a stop line behind a
                # frozen bot) is an incident of its own, not a rescue of the hidden bot.
                return [self._close(now, record, "no_action", "no rescue while hidden; shown again and "
                                    "released, then %s: a separate incident" % _name(status.distress_class))]
            return [self._close(now, record, "rescued_hidden", "a rescue started on a hidden bot")]
        if record.revealed_at is not None and not alarm and record.rescue_ended_at is None:
            record.rescue_ended_at = record._latest_start = now
            record._end_told = False
            return [self._event(now, record.veh, "detected", "back in sight: released by the centre")]
        return []

    def to_clear(self):
        """Records whose fault the simulator should drop now: closed ones it still holds
        (hide after a failure, armed faults that never took effect) and hidden bots whose
        watch is over."""
        return [r for r in self.records if r.result in ("no_action", "not_in_effect")
                or (r.kind == "hide" and (r.revealed_at is not None or not r.open))]

    def state_forced(self, now, veh, fsm_state):
        """The script forced the FSM of a bot whose fault is in effect: the expected class follows."""
        record = self._open_record(veh)
        if record is None or record.effective_at is None:
            return []
        record.fsm_state = fsm_state
        record.expected = expected_class(record.kind, record.tile_kind, fsm_state)
        return [self._event(now, veh, "forced", "FSM forced to %s; now expect %s"
                            % (fsm_state, _name(record.expected)))]

    def on_command(self, now, veh):
        """One message on /<veh>/lane_recovery_node/car_cmd."""
        record = self._open_record(veh)
        if record is not None and record.detected_at is not None:
            record.commands += 1

    def finish(self, now):
        """Close every open record at the end of a run."""
        events = []
        for record in self.records:
            if not record.open:
                continue
            if record.effective_at is None:
                events.append(self._close(now, record, "not_in_effect", "the fault never took effect"))
            elif record.expected is None:
                events.append(self._close(now, record, "no_action", "no rescue while hidden"))
            elif record.detected_at is None:
                events.append(self._close(now, record, OUT_OF_TIME, "not scored: ran out of time, the "
                                          "run ended %.0f s after the fault took effect, before its "
                                          "detection timeout" % (now - record.effective_at)))
            else:
                events.append(self._close(now, record, OUT_OF_TIME, "not scored: ran out of time, the run "
                                          "ended %.0f s after detection, before the bot was back in lane "
                                          "following for %.0f s (%s)" % (now - record.detected_at,
                                                                         self.params.settle_s,
                                                                         self._situation(record))))
        return events

    # ---- queries ------------------------------------------------------------------------
    def busy(self, veh):
        """A bot with an open record, or written off: no new fault for it."""
        return self._open_record(veh) is not None or veh in self._written_off

    def armed(self):
        """A fault was injected that has not taken effect yet (nor given up on)."""
        return any(r.open and r.effective_at is None for r in self.records)

    def healthy(self, veh):
        status = self._status.get(veh, (NORMAL_OPERATION, False))
        return not self.busy(veh) and status == (NORMAL_OPERATION, False)

    # ---- internals ----------------------------------------------------------------------
    def _open_record(self, veh):
        for record in reversed(self.records):
            if record.veh == veh and record.open:
                return record
        return None

    def _event(self, now, veh, kind, text):
        event = Event(now, veh, kind, text)
        self.events.append(event)
        return event

    def _take_effect(self, now, record, truth):
        record.effective_at = now
        # A push off the road lands on asphalt: the tile that counts is the road it left.
        record.tile_kind = record._tile_before if record.kind == "off_road" else truth.tile_kind
        record.fsm_state = truth.fsm_state
        record.expected = expected_class(record.kind, truth.tile_kind, truth.fsm_state)
        record._last_xy = (truth.x, truth.y)
        expect = "no rescue expected" if record.expected is None else "expect %s" % _name(record.expected)
        return self._event(now, record.veh, "effect", "fault %s in effect on %s tile (%s); %s"
                           % (record.kind, record.tile_kind or "?", truth.fsm_state or "?", expect))

    def _contact_over(self, now, record, truth):
        """A hit bot whose contact is over for CONTACT_OVER_S before the detection (the other
        drove on: a rescue passing by) has no crash pair left to see: its fault's own class is
        expected again (the demo's stall brushed by a crash pair under rescue, STUCK_GENERAL)."""
        if record._own_expected is None or record.detected_at is not None or truth.in_collision:
            record._apart_since = None
            return []
        if record._apart_since is None:
            record._apart_since = now
        if now - record._apart_since < CONTACT_OVER_S:
            return []
        record.expected, record._own_expected = record._own_expected, None
        return [self._event(now, record.veh, "hit", "contact over before the detection: expect %s again"
                            % _name(record.expected))]

    def _track_motion(self, record, truth):
        if record.detected_at is None and record._last_xy is not None:
            step = ((truth.x - record._last_xy[0]) ** 2 + (truth.y - record._last_xy[1]) ** 2) ** 0.5
            if step < TELEPORT_STEP_M:
                record.distance_m += step
        record._last_xy = (truth.x, truth.y)
        if record.detected_at is not None and truth.in_collision and not record._in_collision:
            record.collisions += 1
        record._in_collision = truth.in_collision

    def _tell_rescue_end(self, now, record, truth):
        """A rescue that ended hands the bot back (FSM LANE_FOLLOWING within END_GRACE_S), or
        not: the centre gave up and holds it."""
        if record._end_told or record.rescue_ended_at is None or record._in_rescue:
            return []
        took = "after %.1f s (%d commands so far)" % (record.rescue_ended_at - record._latest_start,
                                                      record.commands)
        if truth.fsm_state == "LANE_FOLLOWING" or truth.fsm_state in INTERSECTION_FSM_STATES:
            record._end_told = True     # handed back (and maybe at a stop line already)
            return [self._event(now, record.veh, "rescue_finished", "rescue finished %s" % took)]
        if now - record.rescue_ended_at >= END_GRACE_S:
            # The centre gave up and holds the bot (rescueStopped): that rescue is over.
            record._end_told = True
            return [self._event(now, record.veh, "rescue_failed", "rescue failed %s: the bot stays in %s"
                                % (took, truth.fsm_state)),
                    self._close(now, record, "failed", "the centre gave up; %s" % self._situation(record))]
        return []

    def _check_outcome(self, now, record, truth):
        if record.expected is None:
            return []
        if record.rescue_ended_at is None or record._in_rescue:
            return []
        in_lane = truth.in_lane and truth.on_road
        lane_following = truth.fsm_state == "LANE_FOLLOWING" and in_lane
        # Handed back at a stop line, the bot is in indefinite navigation's normal wait there: the
        # stretch starts as it would a few cm before the line (the coordinator's wait and the
        # crossing are traffic, not rescue; the stretch must still show it driving on).
        at_stop_line = truth.fsm_state == "INTERSECTION_COORDINATION" and in_lane
        if record.lane_following_since is None:
            if lane_following or at_stop_line:
                self._start_stretch(now, record, truth)
            return []
        # Once handed back, normal indefinite navigation (stop line, crossing) keeps the stretch, and
        # so does the centre holding it in its lane while a rescue ahead of it lasts (traffic, as a
        # stop line's wait: the rescue of this bot is over).
        crossing = truth.fsm_state in INTERSECTION_FSM_STATES and truth.on_road
        held_for_traffic = truth.veh in self._yielding and in_lane
        if not (lane_following or crossing or held_for_traffic) or truth.in_collision:
            record.lane_following_since = None
            return []
        start_x, start_y = record._good_start_xy
        driven = ((truth.x - start_x) ** 2 + (truth.y - start_y) ** 2) ** 0.5
        if now - record.lane_following_since >= self.params.settle_s:
            if driven < self.params.min_drive_m:    # standing, not driving on: not back yet
                self._start_stretch(now, record, truth)
                return []
            record.succeeded_at = record.lane_following_since
            return [self._close(now, record, "success", "back in lane following for %.0f s; rescue time "
                                "%.1f s" % (self.params.settle_s, record.rescue_time))]
        return []

    @staticmethod
    def _start_stretch(now, record, truth):
        record.lane_following_since = now
        record._good_start_xy = (truth.x, truth.y)

    def _check_timeouts(self, now, record):
        p = self.params
        if record.effective_at is None:
            if now - record.injected_at > p.effect_timeout_s:
                return [self._close(now, record, "not_in_effect", "the fault never took effect")]
            return []
        if record.kind == "hide" and record.revealed_at is None:
            if now - record.effective_at < p.hide_watch_s:
                return []
            if record.detected_at is None:
                return [self._close(now, record, "not_detected",
                                    "not reported OUT_OF_SIGHT within %.0f s" % p.hide_watch_s)]
            record.revealed_at = now
            return [self._event(now, record.veh, "effect", "no rescue while hidden for %.0f s: shown "
                                "to the towers again" % p.hide_watch_s)]
        if record.detected_at is None and now - record.effective_at > p.detect_timeout_s:
            return [self._close(now, record, "not_detected",
                                "not detected within %.0f s" % p.detect_timeout_s)]
        if record.detected_at is not None and now - record.detected_at > p.rescue_timeout_s:
            return [self._close(now, record, "failed", "not back in lane following within %.0f s (%s)"
                                % (p.rescue_timeout_s, self._situation(record)))]
        return []

    def _situation(self, record):
        """What the truth and the centre last said about the bot, for failure reasons."""
        truth = self._truth.get(record.veh)
        if truth is None:
            return "no truth"
        distress_class, in_rescue = self._status.get(record.veh, (NORMAL_OPERATION, False))
        return ("truth: %s on %s, on road %s, in lane %s, lane error %.2f m, %.2f m/s; centre: %s%s"
                % (truth.fsm_state, truth.tile_kind, truth.on_road, truth.in_lane,
                   getattr(truth, "lane_error", float("nan")), truth.v, _name(distress_class),
                   ", in rescue" if in_rescue else ""))

    def _close(self, now, record, result, reason):
        record.result, record.reason = result, reason
        if result in ("failed", "not_detected", "rescued_hidden"):
            self._written_off.add(record.veh)
        kind = {"success": "success", "no_action": "ok", OUT_OF_TIME: "ok"}.get(result, "failed")
        return self._event(now, record.veh, kind, "%s: %s" % (result.replace("_", " "), reason))

    def _track_standing(self, now, truth):
        """The latest standstill of a bot in lane or at a stop line (queued, waiting), as (start, end)."""
        if truth.fsm_state in ("LANE_FOLLOWING", "INTERSECTION_COORDINATION") and abs(truth.v) < BLOCKED_SPEED:
            start, end = self._stand.get(truth.veh, (None, None))
            self._stand[truth.veh] = (start if end is not None and now - end < 0.5 else now, now)

    def _track_health(self, now, truth):
        distress_class, in_rescue = self._status.get(truth.veh, (NORMAL_OPERATION, False))
        fine = (truth.on_road and truth.in_lane and not truth.in_collision and not truth.fault
                and truth.fsm_state != "LANE_RECOVERY" and not in_rescue
                and distress_class == NORMAL_OPERATION)
        if not fine:
            self._healthy_since.pop(truth.veh, None)
        else:
            self._healthy_since.setdefault(truth.veh, now)

    def _unexplained_alarm(self, now, status):
        if status.veh in self._written_off:
            return []
        truth = self._truth.get(status.veh)
        healthy_since = self._healthy_since.get(status.veh)
        if truth is not None and (healthy_since is None or now - healthy_since < self.params.settle_s):
            # Not healthy for long: the same (secondary) incident flaring up again, e.g. a bot
            # that was hit, or one whose unscripted rescue toggles.
            return [self._event(now, status.veh, "secondary", "distress again shortly after trouble: %s "
                                "(truth: %s on %s)" % (_name(status.distress_class), truth.fsm_state,
                                                       truth.tile_kind))]
        blocked = truth is not None and truth.fsm_state in ("LANE_FOLLOWING", "INTERSECTION_COORDINATION") \
            and abs(truth.v) < BLOCKED_SPEED
        start, end = self._stand.get(status.veh, (None, None))
        # Just started after a long wait (seed 34: 30 s at a stop line while a frozen bot held the
        # crossing): the centre's pose and class lag the start by a moment, the alarm is right.
        blocked = blocked or (end is not None and now - end <= STOOD_WITHIN_S and end - start >= LONG_STAND_S)
        if truth is not None and (truth.in_collision or not truth.on_road or not truth.in_lane or blocked):
            # A real secondary incident (hit by a faulty bot, queued behind a stalled one for longer
            # than the stuck time, or waiting at a stop line for an intersection a frozen bot holds,
            # longer than the intersection wait): the alarm is right, just not scripted.
            return [self._event(now, status.veh, "secondary", "distress detected without a scripted fault: "
                                "%s (truth: collision %s, on road %s, in lane %s, standing %s)"
                                % (_name(status.distress_class), truth.in_collision, truth.on_road,
                                   truth.in_lane, blocked))]
        self.false_alarms.append((now, status.veh, status.distress_class))
        seen = "" if truth is None else " (truth: %s on %s, %.2f m/s)" % (truth.fsm_state, truth.tile_kind,
                                                                          truth.v)
        return [self._event(now, status.veh, "false_alarm", "FALSE ALARM: %s on a healthy bot%s"
                            % (_name(status.distress_class), seen))]


def yielding(status):
    """A BotStatus-like status of a bot the centre holds stopped for a rescue ahead of it: held,
    in no rescue, distress nor crash pair of its own (RescueMonitor's yield)."""
    return bool(getattr(status, "held", False)) and not status.in_rescue \
        and status.distress_class == NORMAL_OPERATION and not getattr(status, "crash_partner", "") \
        and not getattr(status, "rescue_failed", False)


def summary_rows(records):
    """Per distress class, tile kind and fault kind: trials, success rate, median rescue time
    and median detection distance (bot lengths). Records without an expected class (hide,
    faults that never took effect) and faults the run ended on (out of time) are left out."""
    groups = {}
    for record in records:
        if record.expected is None or record.result == OUT_OF_TIME:
            continue
        groups.setdefault(("class", _name(record.expected)), []).append(record)
        groups.setdefault(("tile", record.tile), []).append(record)
        groups.setdefault(("fault", record.kind), []).append(record)
    rows = []
    for (axis, name), members in sorted(groups.items()):
        successes = [r for r in members if r.result == "success"]
        rows.append({
            "group": axis, "name": name, "trials": len(members), "successes": len(successes),
            "success_rate": len(successes) / len(members),
            "detected": sum(r.detected_at is not None for r in members),
            "class_correct": sum(r.class_correct for r in members),
            "median_rescue_time_s": _median([r.rescue_time for r in successes]),
            "median_detection_bot_lengths": _median([r.distance_bot_lengths for r in members
                                                     if r.detected_at is not None]),
            "median_commands": _median([r.commands for r in successes]),
        })
    return rows


def map_rows(records_by_map, runs_by_map=None):
    """Per map: planned faults, how many were applicable (not `not_applicable`), took effect,
    were not injected, ran out of time, had an expected (scored) rescue, succeeded; the success
    rate over the scored rescues and the median rescue time. records_by_map: {map: [FaultRecord-like]}."""
    rows = []
    for name in sorted(records_by_map):
        records = records_by_map[name]
        expected = [r for r in records if r.expected is not None and r.result != OUT_OF_TIME]
        successes = [r for r in expected if r.result == "success"]
        rows.append({
            "map": name, "runs": (runs_by_map or {}).get(name), "planned": len(records),
            "applicable": sum(r.result != "not_applicable" for r in records),
            "not_applicable": sum(r.result == "not_applicable" for r in records),
            "not_injected": sum(r.result == "not_injected" for r in records),
            "in_effect": sum(r.effective_at is not None for r in records),
            "out_of_time": sum(r.result == OUT_OF_TIME for r in records),
            "rescues_expected": len(expected), "successes": len(successes),
            "success_rate": len(successes) / len(expected) if expected else None,
            "median_rescue_time_s": _median([r.rescue_time for r in successes]),
            "not_applicable_kinds": sorted({r.kind for r in records if r.result == "not_applicable"}),
        })
    return rows


def map_table(rows):
    header = ("map", "runs", "planned", "applicable", "in effect", "not inj.", "out of time", "rescues",
              "success", "rate", "median rescue s", "not applicable here")
    lines = [header]
    for row in rows:
        lines.append((row["map"], _fmt(row["runs"], "%d"), str(row["planned"]), str(row["applicable"]),
                      str(row["in_effect"]), str(row["not_injected"]), str(row["out_of_time"]),
                      str(row["rescues_expected"]),
                      str(row["successes"]), _fmt(None if row["success_rate"] is None
                                                  else 100.0 * row["success_rate"], "%.0f%%"),
                      _fmt(row["median_rescue_time_s"], "%.1f"), ", ".join(row["not_applicable_kinds"]) or "-"))
    return _format_rows(lines)


def _median(values):
    values = sorted(v for v in values if v is not None)
    if not values:
        return None
    middle = len(values) // 2
    return values[middle] if len(values) % 2 else 0.5 * (values[middle - 1] + values[middle])


def _fmt(value, pattern):
    return "-" if value is None else pattern % value


def fault_table(records, start=0.0):
    """The demo's final table, one line per fault, as text (times relative to `start`)."""
    header = ("#", "t (s)", "bot", "fault", "tile", "detected", "after s", "bot len", "expected",
              "classified", "rescue", "rescue s", "cmds", "coll")
    rows = [header]
    for r in records:
        rows.append((str(r.index), "%.0f" % (r.injected_at - start), r.veh, r.kind, r.tile_kind or "-",
                     "yes" if r.detected_at is not None else "no", _fmt(r.detection_delay, "%.1f"),
                     _fmt(r.distance_bot_lengths, "%.1f"), _name(r.expected), _name(r.detected_class),
                     r.result, _fmt(r.rescue_time, "%.1f"), str(r.commands), str(r.collisions)))
    return _format_rows(rows)


def summary_table(rows):
    header = ("group", "name", "trials", "success", "rate", "detected", "class ok", "median rescue s",
              "median det. bot len")
    lines = [header]
    for row in rows:
        lines.append((row["group"], row["name"], str(row["trials"]), str(row["successes"]),
                      "%.0f%%" % (100.0 * row["success_rate"]), str(row["detected"]),
                      str(row["class_correct"]), _fmt(row["median_rescue_time_s"], "%.1f"),
                      _fmt(row["median_detection_bot_lengths"], "%.1f")))
    return _format_rows(lines)


def _format_rows(rows):
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)
