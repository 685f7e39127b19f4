"""Faults the simulated lab can inject, one per distress the rescue must handle.

- off_road: the bot is pushed sideways off the road, onto the asphalt/floor tile
  beside its lane or beyond a curve's outer edge (right side first; where the road has
  no such side, the nearest non-road spot), its whole footprint off the road, heading
  kept, wheels stopped. Where the world knows what the towers see (World.in_view), the
  spot is one a tower sees: a bot pushed out of every tower's view is an OUT_OF_SIGHT
  case (stopped, never driven blind; scripts/scenarios' `hide`), not an off-road rescue.
- turn_around: the bot is turned 180 deg in place, in its lane.
- stall: the motors deliver nothing, whatever is commanded.
- freeze_in_intersection: the motors stop 40 % into the bot's turn through the
  intersection it is crossing or will cross next, FSM left in INTERSECTION_CONTROL.
- hold_at_stop_line: at its next (or current) stop line the bot never gets intersection_go.
- crash: the bot and another one (the nearest when none is named) drive at each
  other until they touch, then their motors stop.
- hide: the bot stays physically normal but no tower sees it (truth fault "hide").
- clear: remove any fault of the bot.

While a fault holds the motors (stall, freeze, crash) the bot's simulated navigation
pauses too: no stop-line or intersection events, so the FSM state stays what it was.
The physical part of every fault in effect ends when the bot's FSM enters LANE_RECOVERY
(the rescue has taken it over); a fault still armed stays armed. The record (truth
`fault`, `fault_since` = sim time the fault took effect) stays until the bot is back in
LANE_FOLLOWING after that rescue; "hide" stays until "clear". A fault that waits for an
intersection is "armed": it is recorded only when it takes effect.
"""
import math
from dataclasses import dataclass

from city_rescue.common.angles import wrap_angle
from city_rescue.duckiebot.kinematics import inverse
from city_rescue.sim.bot import footprint_corners
from city_rescue.sim.intersection import CROSSING, WAITING

KINDS = ("off_road", "turn_around", "stall", "freeze_in_intersection", "hold_at_stop_line",
         "crash", "hide", "clear")


@dataclass
class FaultParams:
    off_road_min_push: float = 0.20   # m, lateral push search range for off_road
    off_road_max_push: float = 0.90
    crash_speed: float = 0.2          # m/s of both bots of a crash
    crash_timeout: float = 20.0       # s: a crash that has not touched by then just stops both


@dataclass
class FaultState:
    kind: str = ""          # recorded (effective) fault
    since: float = 0.0
    armed: str = ""         # waits for an intersection
    locked: bool = False    # motors deliver nothing
    crash_partner: int = None
    hidden: bool = False


def _record(world, bot, kind, detail=""):
    bot.fault.kind, bot.fault.since = kind, world.now
    world.fault_log.append((world.now, bot.number, kind, detail))


def inject(world, kind, number, other=None):
    """Apply a fault; returns (success, message)."""
    if kind not in KINDS:
        return False, "unknown fault kind %r (known: %s)" % (kind, ", ".join(KINDS))
    if number not in world.bots:
        return False, "no simulated bot %s" % number
    bot = world.bots[number]
    return _INJECTORS[kind](world, bot, other)


def _off_road(world, bot, _other):
    body, p = bot.body, world.params.fault
    heading = bot.projection.heading if bot.projection is not None else body.theta
    others = [(o.body.x, o.body.y) for o in world.bots.values() if o is not bot]
    seen = None if world.in_view is None else \
        (lambda x, y, theta: world.in_view(bot.number, x, y, theta))
    push = off_road_push(world.graph, body.x, body.y, body.theta, heading, p, others, seen)
    if push is None:
        return False, "%s: no asphalt or floor%s within %.1f m" % (
            bot.veh, "" if seen is None else " in a tower's view", p.off_road_max_push)
    dx, dy, how = push
    x, y = body.x + dx, body.y + dy
    body.place(x, y, body.theta)
    body.command(0.0, 0.0)
    detail = "pushed %.2f m %s" % (math.hypot(dx, dy), how)
    if seen is not None and off_road_push(world.graph, body.x - dx, body.y - dy, body.theta, heading, p,
                                          others) != push:
        world.off_road_kept_in_view += 1
        detail += " (nearer spots out of every tower's view skipped)"
    _record(world, bot, "off_road", detail)
    return True, "%s %s off the road to (%.2f, %.2f)" % (bot.veh, detail, x, y)


def off_road_push(graph, x, y, theta, heading, params, others=(), seen=None):
    """(dx, dy, how) of the nearest push that puts a bot at (x, y, theta) wholly off the
    road (no other bot at `others` within 0.3 m; seen(x, y, theta) True when given), or None
    when there is no such spot."""
    for dx, dy, how in _off_road_candidates(heading, params):
        if _off_road_spot_free(graph, x + dx, y + dy, theta, others) and \
                (seen is None or seen(x + dx, y + dy, theta)):
            return dx, dy, how
    return None


def _off_road_candidates(heading, p):
    """Pushes to try: square to the lane (right, then left), then any direction, nearest first."""
    right = (math.sin(heading), -math.cos(heading))
    steps = int(round((p.off_road_max_push - p.off_road_min_push) / 0.05)) + 1
    for side, how in ((1.0, "right"), (-1.0, "left")):
        for k in range(steps):
            push = side * (p.off_road_min_push + 0.05 * k)
            yield push * right[0], push * right[1], how
    for k in range(steps):
        push = p.off_road_min_push + 0.05 * k
        for step in range(24):
            angle = heading - math.pi / 2.0 + math.radians(15.0 * step)
            yield push * math.cos(angle), push * math.sin(angle), "at %.0f deg" % math.degrees(angle)


def _off_road_spot_free(graph, x, y, theta, others):
    """Every corner and the axis off the road surface (asphalt, floor, grass, or beyond a
    curve's outer edge) and inside the map; no other bot near."""
    for cx, cy in footprint_corners(x, y, theta) + [(x, y)]:
        if graph.tile_at(cx, cy) is None or graph.on_road(cx, cy):
            return False
    return all(math.hypot(ox - x, oy - y) > 0.3 for ox, oy in others)


def _turn_around(world, bot, _other):
    body = bot.body
    body.place(body.x, body.y, body.theta + math.pi)
    body.command(0.0, 0.0)
    _record(world, bot, "turn_around")
    return True, "%s turned around to heading %.0f deg" % (bot.veh, math.degrees(body.theta))


def _stall(world, bot, _other):
    bot.fault.locked = True
    _record(world, bot, "stall")
    return True, "%s motors stalled until its rescue starts" % bot.veh


def _freeze(world, bot, _other):
    bot.fault.armed = "freeze_in_intersection"
    return True, "%s will freeze inside its current or next intersection crossing" % bot.veh


def _hold(world, bot, _other):
    bot.intersection.hold = True
    if bot.intersection.phase == WAITING:
        _record(world, bot, "hold_at_stop_line")
        return True, "%s held at its stop line" % bot.veh
    bot.fault.armed = "hold_at_stop_line"
    return True, "%s will be held at its next stop line" % bot.veh


def _crash(world, bot, other):
    if other is None:
        others = [o for o in world.bots.values() if o is not bot]
        if not others:
            return False, "crash needs a second bot"
        partner = min(others, key=lambda o: math.hypot(o.body.x - bot.body.x, o.body.y - bot.body.y))
    elif other in world.bots and other != bot.number:
        partner = world.bots[other]
    else:
        return False, "crash: no second simulated bot %s" % other
    for a, b in ((bot, partner), (partner, bot)):
        a.fault.crash_partner = b.number
        _record(world, a, "crash", "with %s" % b.veh)
    return True, "%s and %s drive into each other" % (bot.veh, partner.veh)


def _hide(world, bot, _other):
    bot.fault.hidden = True
    _record(world, bot, "hide")
    return True, "%s hidden from every tower" % bot.veh


def _clear(world, bot, _other):
    bot.fault = FaultState()
    bot.intersection.hold = False
    bot.body.override = None
    world.fault_log.append((world.now, bot.number, "clear", ""))
    return True, "%s has no fault" % bot.veh


_INJECTORS = {"off_road": _off_road, "turn_around": _turn_around, "stall": _stall,
              "freeze_in_intersection": _freeze, "hold_at_stop_line": _hold, "crash": _crash,
              "hide": _hide, "clear": _clear}


def before_physics(world, bot):
    """Impose the fault on the motors for the coming step."""
    fault, body = bot.fault, bot.body
    if fault.crash_partner is not None:
        partner = world.bots[fault.crash_partner]
        if partner.number in bot.contacts or world.now - fault.since > world.params.fault.crash_timeout:
            fault.crash_partner, fault.locked = None, True
        else:
            bearing = math.atan2(partner.body.y - body.y, partner.body.x - body.x)
            omega = 4.0 * wrap_angle(bearing - body.theta)
            v = world.params.fault.crash_speed if abs(wrap_angle(bearing - body.theta)) < 1.0 else 0.0
            body.override = inverse(v, omega, world.params.kinematics)
            return
    body.override = (0.0, 0.0) if fault.locked else None


def after_physics(world, bot):
    """Arm -> effect for freeze_in_intersection: half-way along the turn."""
    if bot.fault.armed == "freeze_in_intersection" and bot.intersection.phase == CROSSING:
        seg = world.graph.segments[bot.segment]
        if bot.segment == bot.intersection.turn_segment and bot.projection.s >= 0.4 * seg.length:
            bot.fault.armed, bot.fault.locked = "", True
            _record(world, bot, "freeze_in_intersection")


def after_intersection_update(world, bot):
    """Arm -> effect for hold_at_stop_line: the bot is waiting at the line."""
    if bot.fault.armed == "hold_at_stop_line" and bot.intersection.phase == WAITING:
        bot.fault.armed = ""
        _record(world, bot, "hold_at_stop_line")


def on_fsm_change(world, bot, previous, state):
    """The rescue takes over (LANE_RECOVERY) and hands back (LANE_FOLLOWING). A fault still armed
    (not in effect) stays armed: the centre may hold a healthy bot in LANE_RECOVERY for a moment
    (yielding to a rescue ahead of it), which dropped a hold_at_stop_line in 4 of 21 bench runs;
    a rescue of an armed bot is the referee's to disarm (Scoreboard.to_clear)."""
    fault = bot.fault
    if state == "LANE_RECOVERY":
        fault.locked, fault.crash_partner = False, None
        if fault.kind:
            fault.armed = ""
            bot.intersection.hold = False
        bot.body.override = None
    elif previous == "LANE_RECOVERY" and state == "LANE_FOLLOWING" and fault.kind and fault.kind != "hide":
        world.fault_log.append((world.now, bot.number, "recovered", fault.kind))
        fault.kind, fault.since = "", 0.0
