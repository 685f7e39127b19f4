"""A script of faults for the simulated lab: what to inject, when, and into which bot.

Each planned fault has an earliest time and the situation it needs (a bot lane following
on a straight for `turn_around`, two free bots for `crash`, ...; the simulator itself
holds `freeze_in_intersection` and `hold_at_stop_line` until the next intersection). At
every ground-truth snapshot `due()` picks, among the bots free for it (healthy, not in
an open fault), one in the wanted situation, with a seeded RNG. A fault that finds no
bot within `give_up_s` (or by its `deadline`) is skipped, so a run never hangs on an unlucky
layout; one that no bot can reach any more along the lanes is not applicable (the bots stand
at dead ends). Faults due are placed in the order of their deadlines, and a
fault still waiting keeps the free bots it needs from the less urgent ones: otherwise a crash,
which needs two free bots close together, found every bot taken by the faults listed after
it, on 24 of the 90 runs of the public-map sweep.
"""
import math
from dataclasses import dataclass

from city_rescue.sim.applicability import INTERSECTION_FAULTS
from city_rescue.sim.scoring import FAULT_KINDS, tile_class

TILE_WANTS = ("any", "straight", "curve", "intersection")

# The FSM state each kind needs (None: any driving state).
_NEEDS_STATE = {
    "off_road": "LANE_FOLLOWING",
    "turn_around": "LANE_FOLLOWING",
    "stall": "LANE_FOLLOWING",
    "freeze_in_intersection": "LANE_FOLLOWING",   # armed: it takes effect in the next crossing
    "hold_at_stop_line": "LANE_FOLLOWING",
    "crash": "LANE_FOLLOWING",
    "hide": "LANE_FOLLOWING",
}
_DEFAULT_TILE = {"turn_around": "straight"}
BUSY_CLEARANCE_M = 0.5      # m, centre to centre, from a bot in a fault or rescue to one given a new fault


@dataclass
class PlannedFault:
    at: float                   # earliest time, s after the script started
    kind: str
    tile: str = "any"           # any, straight, curve, intersection
    bot: str = ""               # a given bot, or "" for any free one
    other_bot: str = ""         # crash partner, or "" for the free bot nearest to `bot`
    give_up_s: float = 60.0
    force_state: str = ""       # FSM state forced (fsm_node/set_state) once the fault is in effect:
                                # e.g. LANE_FOLLOWING on a bot frozen in an intersection, so the
                                # centre sees STUCK_IN_INTERSECTION rather than STUCK_AT_INTERSECTION
    retries: int = 0            # a failed rescue is tried again (another free bot) this many times
    after_armed: bool = False   # placed only while no fault injected before waits to take effect
                                # (a bot stopped by a later fault can block an armed one's way to
                                # its intersection: the demo's freeze took effect 36 s late)
    any_tile_after_s: float = 0.0   # s after `at` from which a bot on any tile will do (0: only
                                # `tile`): a wish, not a need (the demo's stall found no bot
                                # driving on a curve in 54 s and was never placed)
    deadline: float = None      # s after the script started after which it is no longer placed, a
                                # retry neither (None: only give_up_s): later it could not be scored
                                # before the run ends (the demo's freeze placed at 83 s of 150, still
                                # in rescue at the end)

    def __post_init__(self):
        if self.kind not in FAULT_KINDS:
            raise ValueError("unknown fault kind %r (known: %s)" % (self.kind, ", ".join(FAULT_KINDS)))
        if self.kind in _DEFAULT_TILE and self.tile == "any":
            self.tile = _DEFAULT_TILE[self.kind]
        if self.tile not in TILE_WANTS:
            raise ValueError("fault %s: tile must be one of %s, got %r" % (self.kind, TILE_WANTS, self.tile))

    def past_deadline(self, elapsed):
        return self.deadline is not None and elapsed > self.deadline

    @classmethod
    def from_dict(cls, values, source="fault script"):
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(values) - known)
        if unknown or "at" not in values or "kind" not in values:
            raise ValueError("%s: a fault needs 'at' and 'kind' (optional %s), got %s"
                             % (source, sorted(known - {"at", "kind"}), sorted(values)))
        return cls(at=float(values["at"]), kind=str(values["kind"]), tile=str(values.get("tile", "any")),
                   bot=str(values.get("bot", "")), other_bot=str(values.get("other_bot", "")),
                   give_up_s=float(values.get("give_up_s", 60.0)),
                   force_state=str(values.get("force_state", "")), retries=int(values.get("retries", 0)),
                   after_armed=bool(values.get("after_armed", False)),
                   any_tile_after_s=float(values.get("any_tile_after_s", 0.0)),
                   deadline=None if values.get("deadline") is None else float(values["deadline"]))


def _urgency(planned):
    """Of the faults due, the one that must be placed first (its deadline), then the earliest."""
    return math.inf if planned.deadline is None else planned.deadline, planned.at


def scored_deadline(kind, duration_s):
    """The last time (s after the script's start) a fault of this kind can be placed and still
    be scored before a run of `duration_s` ends (SCORED_WITHIN_S)."""
    return duration_s - SCORED_WITHIN_S.get(kind, SCORED_WITHIN_DEFAULT_S)


def with_deadlines(plan, duration_s):
    """The plan with scored_deadline() for every fault that names no deadline (scenario files):
    as in the demo, a fault placed later would be 'out of time', never scored."""
    for planned in plan:
        if planned.deadline is None:
            planned.deadline = scored_deadline(planned.kind, duration_s)
    return plan


REACH_CHECK_S = 1.0  # s between two checks whether any bot can still reach a waiting fault's situation
MIN_SPEED = 0.05     # m/s: a bot standing still (queued behind another) is not driving normally
CRASH_PARTNER_MAX_M = 1.0   # bots that drive into each other are neighbours, not across the city
CRASH_PARTNER_LATE_M = 2.0  # m over road in the last CRASH_LATE_S before the crash's deadline: the
CRASH_LATE_S = 20.0         # crash fault drives both at 0.2 m/s, they touch within 6 s
ANY_TILE_AFTER_S = 20.0     # s the demo's stall waits for a bot on a curve before any tile will do


def suits(kind, tile, truth):
    """Whether a bot's ground truth is the situation a planned fault needs."""
    if truth.fault or not truth.on_road or not truth.in_lane or truth.in_collision or truth.v < MIN_SPEED:
        return False
    if truth.fsm_state != _NEEDS_STATE[kind]:
        return False
    if kind == "hold_at_stop_line" and tile_class(truth.tile_kind) == "intersection":
        return False            # it must still reach the next stop line
    return tile == "any" or tile_class(truth.tile_kind) == tile


class FaultScript:
    """Hands out planned faults as the situation allows; deterministic for a seed."""

    def __init__(self, plan, rng, start_time=0.0, applicability=None, bots=2):
        """applicability: a sim.applicability.FaultApplicability of the run's map (None: every
        fault is taken as possible); faults the map cannot have go to `not_applicable`
        [(planned, reason)] at once."""
        self.not_applicable = []
        self._applicability = applicability
        if applicability is not None:
            reasons = [(f, applicability.map_reason(f.kind, f.tile, bots)) for f in plan]
            self.not_applicable = [(f, reason) for f, reason in reasons if reason]
            plan = [f for f, reason in reasons if not reason]
        self.pending = sorted(plan, key=lambda f: f.at)
        self.start_time = start_time
        self.skipped = []
        self.waited = {}        # id(planned) -> [most free bots seen, seen one in its situation]
        self._reach_checked = {}    # id(planned) -> elapsed s of its last reach_reason
        self._rng = rng

    @property
    def done(self):
        return not self.pending

    def retry(self, planned, elapsed):
        """Plan a failed fault once more, at once; False when it has no retries left or its
        deadline passed."""
        if planned.retries <= 0 or planned.past_deadline(elapsed):
            return False
        self.pending.append(PlannedFault(at=elapsed, kind=planned.kind, tile=planned.tile,
                                         other_bot=planned.other_bot, give_up_s=planned.give_up_s,
                                         force_state=planned.force_state, retries=planned.retries - 1,
                                         after_armed=planned.after_armed,
                                         any_tile_after_s=planned.any_tile_after_s,
                                         deadline=planned.deadline))
        self.pending.sort(key=lambda f: f.at)
        return True

    def due(self, now, truths, is_free, armed=False):
        """[(planned, veh, other_veh)] to inject now. truths: SimBotTruth-likes; is_free(veh) -> bool;
        armed: a fault injected before has not taken effect yet. A fault that no bot can reach
        any more goes to `not_applicable` with the reason."""
        elapsed = now - self.start_time
        chosen, taken, reserved, lend_by = [], set(), 0, math.inf
        for planned in sorted((p for p in self.pending if p.at <= elapsed), key=_urgency):
            if planned.past_deadline(elapsed):
                self.skipped.append(planned)
                self.pending.remove(planned)
                continue
            waits = planned.after_armed and (armed or chosen)
            free = [] if waits else [t for t in truths if is_free(t.veh) and t.veh not in taken]
            busy = [t for t in truths if not is_free(t.veh) or t.veh in taken]
            free = [t for t in free if _clear_of(t, busy)]
            tile = "any" if 0.0 < planned.any_tile_after_s <= elapsed - planned.at else planned.tile
            candidates = [t for t in free if suits(planned.kind, tile, t)
                          and (not planned.bot or t.veh == planned.bot)
                          and self._possible(planned, tile, t, truths)]
            other = ""
            if planned.kind == "crash":
                candidates, partner_of = self._with_partner(candidates, free, planned, elapsed)
            seen = self.waited.setdefault(id(planned), [0, False])
            seen[0], seen[1] = max(seen[0], len(free)), seen[1] or bool(candidates)
            needs = 2 if planned.kind == "crash" else 1
            # A bot kept for a more urgent fault may go to one that is scored before that one's
            # deadline: it is free again by then.
            gives_back = elapsed + SCORED_WITHIN_S.get(planned.kind, SCORED_WITHIN_DEFAULT_S) <= lend_by
            if candidates and (len(free) - needs >= reserved or gives_back):
                truth = candidates[int(self._rng.integers(len(candidates)))]
                if planned.kind == "crash":
                    other = partner_of[truth.veh]
                    taken.add(other)
                taken.add(truth.veh)
                chosen.append((planned, truth.veh, other))
                self.pending.remove(planned)
                continue
            reason = None if candidates else self._unreachable(planned, tile, truths, elapsed)
            if reason:
                self.not_applicable.append((planned, reason))
                self.pending.remove(planned)
            elif elapsed - planned.at > planned.give_up_s:
                self.skipped.append(planned)
                self.pending.remove(planned)
            elif not waits:
                reserved += needs
                lend_by = min(lend_by, math.inf if planned.deadline is None else planned.deadline)
        return chosen

    def _unreachable(self, planned, tile, truths, elapsed):
        """Why no bot can reach the fault's situation any more, checked once per REACH_CHECK_S."""
        if self._applicability is None or elapsed - self._reach_checked.get(id(planned), -math.inf) < REACH_CHECK_S:
            return None
        self._reach_checked[id(planned)] = elapsed
        return self._applicability.reach_reason(planned.kind, tile, truths)

    def _possible(self, planned, tile, truth, truths):
        applicability = self._applicability
        return applicability is None or (applicability.possible_now(planned.kind, truth, truths)
                                         and applicability.stays_on(tile, truth))

    def put_back(self, planned):
        """A fault the simulator refused (the situation changed meanwhile): it waits again."""
        self.pending.append(planned)
        self.pending.sort(key=lambda f: f.at)

    def waited_text(self, planned):
        """Why a skipped fault found no bot: '; free bots while it waited: at most 1, none of them
        in its situation' (bots busy with other faults, or a situation that never came)."""
        most, situation = self.waited.get(id(planned), (0, False))
        return "; free bots while it waited: %s%s" % (
            "none (every bot was in another fault)" if most == 0 else "at most %d" % most,
            "" if most == 0 else (", one in its situation while the faults before it kept the free bots"
                                  if situation else ", none of them in its situation"))

    def _with_partner(self, candidates, free, planned, elapsed):
        """Crash candidates that have a partner: the nearest other free bot lane following on its
        lane (one drives into the other) within CRASH_PARTNER_MAX_M; in the last CRASH_LATE_S
        before the deadline also one waiting at a stop line, within CRASH_PARTNER_LATE_M over
        road only (on the public maps two free bots driving within 1 m of each other came too
        rarely: 4way's bots stand at stop lines most of the time). Not earlier: a crash into a
        bot at a stop line tangles the queue behind it too (held-out demo seed 23: a third bot
        drove in, the pair's rescue found no path for 60 s and the bots queued behind stood for
        the rest of the run)."""
        late = planned.deadline is not None and elapsed >= planned.deadline - CRASH_LATE_S
        reach = CRASH_PARTNER_LATE_M if late else CRASH_PARTNER_MAX_M
        partner_of = {}
        for truth in candidates:
            others = [t for t in free if t.veh != truth.veh and _crash_partner(t, late)
                      and (not planned.other_bot or t.veh == planned.other_bot)
                      and math.hypot(t.x - truth.x, t.y - truth.y) <= reach
                      and self._over_road(truth, t)]
            if others:
                nearest = min(others, key=lambda t: math.hypot(t.x - truth.x, t.y - truth.y))
                partner_of[truth.veh] = nearest.veh
        return [t for t in candidates if t.veh in partner_of], partner_of

    def _over_road(self, a, b):
        """Whether the straight line between two bots farther apart than CRASH_PARTNER_MAX_M
        stays on the road (they drive it into each other; across grass both would be OUT_OF_LANE
        long before they touch)."""
        distance = math.hypot(b.x - a.x, b.y - a.y)
        if distance <= CRASH_PARTNER_MAX_M or self._applicability is None:
            return True
        steps = int(distance / 0.05) + 1
        return all(self._applicability.graph.on_road(a.x + (b.x - a.x) * k / steps, a.y + (b.y - a.y) * k / steps)
                   for k in range(steps + 1))


def _crash_partner(truth, late):
    """A free bot on its lane another can drive into: lane following, or (late) waiting at a
    stop line."""
    if truth.fault or not truth.on_road or not truth.in_lane or truth.in_collision:
        return False
    return suits("crash", "any", truth) or (late and truth.fsm_state == "INTERSECTION_COORDINATION")


def _clear_of(truth, busy):
    """Whether a bot stands farther than BUSY_CLEARANCE_M from every bot in a fault or rescue
    (a stall placed beside a crash-pair member backing out of its rescue, 0.1 m off, was
    classified CRASHED with the pair: the fault tested the tangle, not the stall)."""
    return all(math.hypot(t.x - truth.x, t.y - truth.y) > BUSY_CLEARANCE_M for t in busy)


# s from placing a demo fault to its score (taking effect, detection, rescue and the 10 s of
# driving on), seen on the demo's seeds 11-25 at rtf 0: a freeze 45-70 s (its crossing 8-36 s
# after it is placed, STUCK_AT_INTERSECTION 31 s later), a hold 40-50 s, a hidden bot 41-46 s
# (watched for 30 s), a crash pair up to 52 s, the others up to 30 s.
SCORED_WITHIN_S = {"freeze_in_intersection": 75.0, "hold_at_stop_line": 60.0, "hide": 50.0, "crash": 60.0}
SCORED_WITHIN_DEFAULT_S = 45.0     # off_road, stall, turn_around
INTERSECTION_RETRIES = 1    # an intersection fault disarmed on its way (the centre rescued the bot
                            # first: the simulator drops an armed fault on LANE_RECOVERY) goes to
                            # another bot while its deadline allows
DEMO_DURATION_S = 300.0     # sim s the demo runs at most (scripts/demo --duration, the demo check): a
                            # cap, not a schedule; the run ends once every fault is scored (115-175 s)
DEMO_SPREAD_S = 75.0        # sim s over which the demo's faults are spread (their earliest times),
                            # whatever the cap: a longer cap gives a fault more time to find a free
                            # bot, not a later start (at a cap of 150 s the freeze had to be placed
                            # by 75 s, the hide by 100 s: on 3 held-out seeds in 10 one found no free
                            # bot by then, every bot in or queued behind another fault)


def demo_plan(duration_s=DEMO_DURATION_S):
    """Every fault kind once, earliest times spread over DEMO_SPREAD_S (half the run for a cap
    shorter than twice that); a fault waits for a free bot in its situation for as long as it
    can still be scored before the cap (deadline: duration_s - SCORED_WITHIN_S), later it is not
    placed. The crash comes first: it needs two free bots driving close to each other, which is
    likeliest (and has the longest wait) while no other fault holds a bot. The stall comes
    before the intersection faults: it needs a bot driving (on a curve; after ANY_TILE_AFTER_S on
    any tile), and once two bots stood at intersections for 30 s and more (and a third hidden)
    the last one was often queued behind them until the stall gave up. The intersection faults
    take effect only at the bot's next intersection and are detected 30 s later
    (intersection_wait_time). Each fault waits until the ones before it took effect (after_armed)."""
    kinds = ["crash", "off_road", "stall", "hold_at_stop_line", "freeze_in_intersection", "turn_around",
             "hide"]
    tiles = {"off_road": "straight", "stall": "curve"}
    spacing = max(3.0, min(DEMO_SPREAD_S, 0.5 * duration_s) / len(kinds))
    plan = []
    for k, kind in enumerate(kinds):
        at = 5.0 + k * spacing
        deadline = scored_deadline(kind, duration_s)
        plan.append(PlannedFault(at=at, kind=kind, tile=tiles.get(kind, "any"),
                                 give_up_s=max(10.0, deadline - at), after_armed=True,
                                 any_tile_after_s=ANY_TILE_AFTER_S if kind == "stall" else 0.0,
                                 deadline=deadline,
                                 retries=INTERSECTION_RETRIES if kind in INTERSECTION_FAULTS else 0))
    return plan
