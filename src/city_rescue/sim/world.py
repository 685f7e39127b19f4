"""The simulated city: N bots on a lane graph, physics, perception, collisions, truth.

ROS-free and deterministic for a seed: the node feeds it wheel commands and FSM
states and publishes what it returns. With `internal_bot_side` the world also
plays the bot's FSM and kinematics itself (unit tests, benchmarks of the node
alone); otherwise the real bot-side nodes close the loop over ROS.
"""
import math
import random
from dataclasses import dataclass, field

from city_rescue.common.angles import wrap_angle
from city_rescue.common.duckiebot_body import BOT_LENGTH, BOT_WIDTH, BOX_CENTRE_BEHIND_AXIS
from city_rescue.common.footprint import REACH
from city_rescue.duckiebot.kinematics import KinematicsParams, inverse
from city_rescue.common.naming import bot_number, veh_name
from city_rescue.common.params import from_dict, param
from city_rescue.sim import faults, placement
from city_rescue.sim.driving import DrivingProfile
from city_rescue.sim.bot import BotBody, MotorParams, boxes_overlap, footprint_corners
from city_rescue.sim.intersection import (
    AT_STOP_LINE, INTERSECTION_DONE, INTERSECTION_GO, STOPPING, WAITING,
    IntersectionBehaviour, IntersectionParams)
from city_rescue.sim.lane_follower import LaneFollower, LaneFollowerParams
from city_rescue.sim.lane_graph import INTERSECTION_KINDS

LANE_CONTROLLED_STATES = ("LANE_FOLLOWING", "INTERSECTION_CONTROL")
INTERNAL_FSM = {
    ("LANE_FOLLOWING", AT_STOP_LINE): "INTERSECTION_COORDINATION",
    ("INTERSECTION_COORDINATION", INTERSECTION_GO): "INTERSECTION_CONTROL",
    ("INTERSECTION_CONTROL", INTERSECTION_DONE): "LANE_FOLLOWING",
}


@dataclass
class WorldParams:
    noise_d: float = 0.005            # m, std of the simulated lane-pose d
    noise_phi: float = 0.02           # rad, std of the simulated lane-pose phi
    lane_lost_distance: float = 0.15  # m: farther from the lane the perception gives up (bot stops)
    lane_lost_heading_deg: float = 60.0   # beyond this from the lane direction, too
    relocalize_distance: float = 0.2  # m: farther from the tracked lane, search the nearest lane again
    in_lane_distance: float = 0.115   # m: truth in_lane needs the axis within half a lane width
    in_lane_heading_deg: float = 30.0     # ... and the heading within this of the lane direction
    follow_distance: float = 0.30     # m axis to axis: a bot this close ahead makes the follower wait
    follow_half_width: float = 0.13   # m: lateral extent of the "ahead" corridor
    follow_body_margin: float = 0.015  # m beside the follower's own width: any part of a bot there,
                                       # in its lane ahead, makes it wait too
    contact_margin: float = 0.02      # m: footprints this close count as touching (truth in_collision)
    internal_bot_side: bool = False   # play FSM + kinematics inside the world (no ROS bot nodes)
    start_state: str = "LANE_FOLLOWING"  # FSM state of the internal bot side
    kinematics: KinematicsParams = field(default_factory=KinematicsParams)
    motors: MotorParams = field(default_factory=MotorParams)
    follower: LaneFollowerParams = field(default_factory=LaneFollowerParams)
    intersection: IntersectionParams = field(default_factory=IntersectionParams)
    fault: faults.FaultParams = param(factory=faults.FaultParams, key="faults")

    def __post_init__(self):
        self.lane_lost_heading = math.radians(self.lane_lost_heading_deg)   # rad, for the hot loop
        self.in_lane_heading = math.radians(self.in_lane_heading_deg)


@dataclass
class BotTruth:
    """Mirror of SimBotTruth.msg."""
    veh: str
    bot_number: int
    x: float
    y: float
    theta: float
    v: float
    omega: float
    tile_i: int
    tile_j: int
    tile_kind: str
    on_road: bool
    lane_error: float
    in_lane: bool
    in_collision: bool
    fsm_state: str
    fault: str
    fault_since: float


@dataclass
class ControlOutput:
    """What the simulated perception/controllers of one bot say at a control tick."""
    bot_number: int
    events: list
    car_cmd: tuple = None  # (v, omega) while the lane controller is active, else None


class SimBot:
    def __init__(self, number, body, segment, rng, params, veh=None):
        self.number = number
        self.veh = veh or veh_name(number)
        self.body = body
        self.segment = segment
        self.projection = None
        self.rng = rng
        self.follower = LaneFollower(params.follower)
        self.intersection = IntersectionBehaviour(rng, params.intersection)
        self.fsm_state = params.start_state if params.internal_bot_side else ""
        self.fault = faults.FaultState()
        self.contacts = set()       # bots whose footprint touches this one's
        self.driving = DrivingProfile()
        self.driving_since = 0.0


class World:
    def __init__(self, graph, params=None, seed=0, start_time=0.0, names=veh_name):
        """names: bot number -> vehicle name (a tag database's name_for_number)."""
        self.graph = graph
        self.names = names
        self.params = params or WorldParams()
        self.seed = seed
        self.rng = random.Random(seed)
        self.now = float(start_time)
        self.bots = {}
        self.collisions = []   # (time, bot_a, bot_b) at the start of every contact
        self.contact_ends = []  # (time, bot_a, bot_b) at its end (how long two crashed bots stood touching)
        self.fault_log = []    # (time, bot, kind, detail)
        self.in_view = None    # (bot, x, y, theta) -> a tower sees its tag there; set by a lab
                               # that knows its towers (faults: off_road stays in view)
        self.off_road_kept_in_view = 0   # off_road pushes that skipped nearer spots out of view
        self._touching = set()  # pairs (a < b) whose footprints touch
        self._map_size = (graph.width * graph.tile_size, graph.height * graph.tile_size)
        self._lane_reach = 2.0 * self.params.follow_distance   # m along the lane: a bot within
        # follow_distance in a straight line may be this far along a curve

    # ---- setup -------------------------------------------------------------------------
    def add_bot(self, number, x, y, theta):
        if number in self.bots:
            raise ValueError("bot %d added twice" % number)
        width, height = self._map_size
        if not all(0.0 <= cx <= width and 0.0 <= cy <= height for cx, cy in footprint_corners(x, y, theta)):
            raise ValueError("bot %d at (%.2f, %.2f) does not fit inside the map" % (number, x, y))
        body = BotBody(x, y, theta, self.params.motors)
        seg, _ = self.graph.nearest_lane(x, y, theta)
        if seg is None:
            seg, _ = self.graph.nearest_lane(x, y, theta, max_heading_diff=math.pi)
        bot = SimBot(number, body, seg.index, random.Random("%s/%d" % (self.seed, number)), self.params,
                     self.names(number))
        bot.projection = seg.project(x, y)
        self.bots[number] = bot
        return bot

    def add_bot_on_lane(self, number, segment_index, s):
        x, y, heading = self.graph.segments[segment_index].point_at(s)
        bot = self.add_bot(number, x, y, heading)
        bot.segment = segment_index
        bot.projection = self.graph.segments[segment_index].project(x, y)
        return bot

    def place_bots(self, numbers, source="the map"):
        """Start bots on lane middles of any kind (sim.placement), seeded; MapTooSmall
        (a ValueError naming `source` and the limit) when the map cannot hold them."""
        for number, (segment, s) in zip(numbers, placement.start_spots(self.graph, len(numbers), self.rng,
                                                                       source)):
            self.add_bot_on_lane(number, segment, s)

    # ---- inputs ------------------------------------------------------------------------
    def set_driving(self, number, profile):
        """The bot drives by `profile` (sim.driving) from now on."""
        bot = self.bots[number]
        bot.driving, bot.driving_since = profile, self.now

    def set_wheels(self, number, duty_left, duty_right):
        self.bots[number].body.command(duty_left, duty_right)

    def set_fsm_state(self, number, state):
        """A new FSM mode of a bot (from its fsm_node, or the internal FSM)."""
        bot = self.bots[number]
        previous, bot.fsm_state = bot.fsm_state, state
        if state == previous:
            return
        if state not in LANE_CONTROLLED_STATES + ("INTERSECTION_COORDINATION",):
            bot.intersection.reset()
            bot.follower.reset()
        faults.on_fsm_change(self, bot, previous, state)

    def inject_fault(self, kind, number, other=None):
        return faults.inject(self, kind, number, other)

    # ---- physics -----------------------------------------------------------------------
    def step(self, dt):
        """Advance the physics by dt seconds."""
        self.now += dt
        for bot in self.bots.values():
            faults.before_physics(self, bot)
        for bot in self.bots.values():
            self._move(bot, dt)
        self._update_contacts()
        for bot in self.bots.values():
            self._track(bot)
            faults.after_physics(self, bot)

    def _update_contacts(self):
        """Touching pairs; a pair's collision is recorded when its contact starts, and its end."""
        numbers = sorted(self.bots)
        touching = {(a, b) for k, a in enumerate(numbers) for b in numbers[k + 1:] if self._in_contact(a, b)}
        for pair in sorted(touching - self._touching):
            self.collisions.append((self.now,) + pair)
        for pair in sorted(self._touching - touching):
            self.contact_ends.append((self.now,) + pair)
        self._touching = touching
        for bot in self.bots.values():
            bot.contacts = {b if a == bot.number else a for a, b in touching if bot.number in (a, b)}

    def _in_contact(self, a, b):
        body_a, body_b = self.bots[a].body, self.bots[b].body
        if math.hypot(body_a.x - body_b.x, body_a.y - body_b.y) > 0.35:
            return False
        margin = self.params.contact_margin
        return boxes_overlap(footprint_corners(body_a.x, body_a.y, body_a.theta, margin),
                             footprint_corners(body_b.x, body_b.y, body_b.theta, margin))

    def _move(self, bot, dt):
        body = bot.body
        body.update_wheels(dt)
        if body.v == 0.0 and body.omega == 0.0:
            return
        x, y, theta = body.predict(dt)
        corners = footprint_corners(x, y, theta)
        width, height = self._map_size
        if any(not (0.0 <= cx <= width and 0.0 <= cy <= height) for cx, cy in corners):
            body.v = body.omega = 0.0
            return
        for other in self.bots.values():
            if other is bot or math.hypot(other.body.x - x, other.body.y - y) > 0.3:
                continue
            if boxes_overlap(corners, footprint_corners(other.body.x, other.body.y, other.body.theta)):
                was_overlapping = boxes_overlap(footprint_corners(body.x, body.y, body.theta),
                                                footprint_corners(other.body.x, other.body.y, other.body.theta))
                separating = math.hypot(other.body.x - x, other.body.y - y) > \
                    math.hypot(other.body.x - body.x, other.body.y - body.y)
                if not (was_overlapping and separating):
                    self._stop_both(bot, other)
                    return
        body.place(x, y, theta)

    @staticmethod
    def _stop_both(bot, other):
        """Bot-bot overlap: neither moves and both motors stop until a new command."""
        for b in (bot, other):
            b.body.command(0.0, 0.0)
            b.body.duty_left = b.body.duty_right = 0.0
            b.body.v = b.body.omega = 0.0

    # ---- perception --------------------------------------------------------------------
    def _track(self, bot):
        """Keep the lane the bot is on: advance along successors, search again when lost. A lane
        the perception has lost (lane_pose None) is searched again too: a real lane filter reads the
        lines in front of the bot and keeps no memory of a turn. A bot handed back on the straight
        just before a crossing, 12 deg off its lane, still tracked the crossing's turn it had been
        on (78 deg off, 0.19 m away) and stood in lane following for good, its rear in the
        intersection, which no other bot then got the go for (ETH_intersection_map seed 8004)."""
        body, graph = bot.body, self.graph
        seg = graph.segments[bot.segment]
        proj = seg.project(body.x, body.y)
        for _ in range(3):
            if not (proj.beyond > 0.0 and proj.s >= seg.length / 2.0 and seg.successors):
                break
            choices = [graph.segments[k] for k in seg.successors]
            turn = bot.intersection.turn_segment
            if turn in seg.successors:
                seg = graph.segments[turn]
            elif len(choices) == 1:
                seg = choices[0]
            else:
                seg = min(choices, key=lambda c: self._fit_cost(c, body))
            proj = seg.project(body.x, body.y)
        phi = abs(wrap_angle(body.theta - proj.heading))
        lost = abs(proj.d) > self.params.lane_lost_distance or phi > self.params.lane_lost_heading
        if (lost or abs(proj.d) > self.params.relocalize_distance or proj.beyond > 0.05
                or phi > math.pi / 2.0):
            found, found_proj = graph.nearest_lane(body.x, body.y, body.theta)
            if found is not None:
                seg, proj = found, found_proj
        bot.segment, bot.projection = seg.index, proj

    @staticmethod
    def _fit_cost(seg, body):
        proj = seg.project(body.x, body.y)
        return abs(proj.d) + proj.beyond + 0.1 * abs(wrap_angle(body.theta - proj.heading))

    def lane_pose(self, bot):
        """Noisy (d, phi, curvature) of the tracked lane, or None when the lane is lost."""
        body, proj = bot.body, bot.projection
        phi = wrap_angle(body.theta - proj.heading)
        if (abs(proj.d) > self.params.lane_lost_distance or abs(phi) > self.params.lane_lost_heading
                or proj.beyond > 0.05 or not self.graph.on_road(body.x, body.y)):
            return None
        return (proj.d + bot.rng.gauss(0.0, self.params.noise_d),
                phi + bot.rng.gauss(0.0, self.params.noise_phi), proj.curvature)

    def _blocked_ahead(self, bot):
        """A bot within follow_distance (axis to axis) just ahead (the simulated vehicle
        detection): in the straight corridor ahead, or ahead in this bot's lane. The lane
        matters where the bot ahead turns (a curve): its axis leaves the straight corridor
        while its rear is still in this bot's path; a faster follower that saw only the
        corridor drove into it."""
        body, p = bot.body, self.params
        c, s = math.cos(body.theta), math.sin(body.theta)
        crossing = bot.intersection.phase not in (STOPPING, WAITING) and bot.fsm_state == "INTERSECTION_CONTROL"
        path = None
        for other in self.bots.values():
            if other is bot:
                continue
            if crossing and other.intersection.phase in (STOPPING, WAITING):
                continue
            dx, dy = other.body.x - body.x, other.body.y - body.y
            distance2 = dx * dx + dy * dy
            if distance2 > (p.follow_distance + REACH) ** 2:
                continue
            near = distance2 <= p.follow_distance ** 2
            if near:
                ahead, side = dx * c + dy * s, -dx * s + dy * c
                if 0.0 < ahead < p.follow_distance and abs(side) < p.follow_half_width:
                    return True
            path = self._lane_ahead(bot) if path is None else path
            if (near and self._in_lane_ahead(other.body, path)) or self._body_in_path(other.body, path):
                return True
        return False

    def _body_in_path(self, body, path):
        """Whether any part of a bot's footprint lies in the strip this bot drives through next:
        its own width plus follow_body_margin, along its lane, from its nose up to the gap that
        follow_distance leaves between two bots in line. The vehicle detection sees the whole
        bot: one under rescue standing across the lane with its axis outside it (a slow merge,
        a turn in place) was invisible to the axis checks, and its followers drove into it."""
        nose = BOT_LENGTH / 2.0 - BOX_CENTRE_BEHIND_AXIS
        far = nose + self.params.follow_distance - BOT_LENGTH
        half = BOT_WIDTH / 2.0 + self.params.follow_body_margin
        for px, py in _outline_points(body.x, body.y, body.theta):
            for seg, offset in path:
                proj = seg.project(px, py)
                if proj.beyond <= 0.0 and abs(proj.d) < half and nose < offset + proj.s < far:
                    return True
        return False

    def _lane_ahead(self, bot):
        """[(segment, arc length of its start ahead of the bot)] of the lane the bot follows, up to
        lane_reach ahead: its segment, then the turn it chose or every possible successor."""
        seg, reach = self.graph.segments[bot.segment], self._lane_reach
        path, frontier = [(seg, -bot.projection.s)], [(seg, -bot.projection.s)]
        while frontier:
            seg, offset = frontier.pop()
            if offset + seg.length >= reach:
                continue
            following = [bot.intersection.turn_segment] if bot.intersection.turn_segment in seg.successors \
                else seg.successors
            for index in following:
                step = (self.graph.segments[index], offset + seg.length)
                path.append(step)
                frontier.append(step)
        return path

    def _in_lane_ahead(self, body, path):
        """Whether a wheel axis lies in one of `path`'s segments, driving its way, ahead along it."""
        for seg, offset in path:
            proj = seg.project(body.x, body.y)
            if proj.beyond > 0.0 or abs(proj.d) >= self.params.follow_half_width:
                continue
            if abs(wrap_angle(body.theta - proj.heading)) < math.pi / 2.0 and \
                    0.0 < offset + proj.s < self._lane_reach:
                return True
        return False

    # ---- control -----------------------------------------------------------------------
    def control(self, dt):
        """One tick of every bot's simulated perception and controllers (dt since the last)."""
        outputs = []
        claimed = {b.intersection.claims_tile() for b in self.bots.values()} | self._occupied_intersections()
        for bot in self.bots.values():
            seg = self.graph.segments[bot.segment]
            events = []
            driving_itself = bot.body.override is None   # a fault holding the motors pauses navigation
            if driving_itself and bot.fsm_state in LANE_CONTROLLED_STATES + ("INTERSECTION_COORDINATION",):
                own = bot.intersection.claims_tile()
                events = bot.intersection.update(self.now, bot.fsm_state, seg, bot.projection,
                                                 self.graph, claimed - {own})
                claimed.add(bot.intersection.claims_tile())
                faults.after_intersection_update(self, bot)
            car_cmd = None
            if bot.fsm_state in LANE_CONTROLLED_STATES:
                car_cmd = (0.0, 0.0)
                lane = self.lane_pose(bot)     # (d, phi, curvature) as the lane filter sees it
                if lane is not None and not bot.intersection.wants_stop():
                    scale = 0.0 if self._blocked_ahead(bot) else self._driving_scale(bot)
                    car_cmd = bot.follower.command(*lane, dt, scale)
            out = ControlOutput(bot.number, events, car_cmd)
            if self.params.internal_bot_side:
                self._play_bot_side(bot, out)
            outputs.append(out)
        return outputs

    def _driving_scale(self, bot):
        """The profile's speed. Its stops only in lane following, and never right after an
        intersection (the cycle restarts with driving): a stop that followed the wait at a
        stop line would make one long standstill, which is a real stuck bot's signature."""
        if bot.fsm_state != "LANE_FOLLOWING":
            bot.driving_since = self.now
        return bot.driving.scale_at(self.now - bot.driving_since)

    def _occupied_intersections(self):
        """Intersection tiles with a bot's wheel axis or the rear of its footprint inside: the
        coordinator keeps them clear (a slow bot that just left still has its rear in the tile
        it crossed; the front of a bot at the stop line may reach over the line)."""
        tiles = set()
        for bot in self.bots.values():
            body = bot.body
            rear = footprint_corners(body.x, body.y, body.theta)[2:]
            for x, y in [(body.x, body.y)] + rear:
                tile = self.graph.tile_at(x, y)
                if tile is not None and self.graph.tile_kind(tile) in INTERSECTION_KINDS:
                    tiles.add(tile)
        return tiles

    def _play_bot_side(self, bot, out):
        for event in out.events:
            target = INTERNAL_FSM.get((bot.fsm_state, event))
            if target:
                self.set_fsm_state(bot.number, target)
                if target == "INTERSECTION_COORDINATION":
                    bot.body.command(0.0, 0.0)
        if out.car_cmd is not None and bot.fsm_state in LANE_CONTROLLED_STATES:
            bot.body.command(*inverse(out.car_cmd[0], out.car_cmd[1], self.params.kinematics))

    # ---- truth -------------------------------------------------------------------------
    def truth(self, number):
        bot = self.bots[number]
        body, graph = bot.body, self.graph
        tile = graph.tile_at(body.x, body.y)
        seg, proj = graph.nearest_lane(body.x, body.y, body.theta)
        lane_error = math.hypot(proj.d, proj.beyond) if seg is not None else math.inf
        in_lane = (seg is not None and lane_error <= self.params.in_lane_distance
                   and abs(wrap_angle(body.theta - proj.heading)) <= self.params.in_lane_heading)
        return BotTruth(
            veh=bot.veh, bot_number=number, x=body.x, y=body.y, theta=body.theta, v=body.v,
            omega=body.omega, tile_i=tile[0] if tile else -1, tile_j=tile[1] if tile else -1,
            tile_kind=graph.tile_kind(tile) if tile else "", on_road=graph.on_road(body.x, body.y),
            lane_error=lane_error, in_lane=in_lane,
            in_collision=bool(bot.contacts),
            fsm_state=bot.fsm_state, fault=bot.fault.kind, fault_since=bot.fault.since)

    def truths(self):
        return [self.truth(n) for n in sorted(self.bots)]


def _outline_points(x, y, theta):
    """The footprint's corners, edge midpoints and centre: closer together than the strip
    _body_in_path checks is wide, so no edge crosses that strip between two of them."""
    corners = footprint_corners(x, y, theta)
    middles = [((ax + bx) / 2.0, (ay + by) / 2.0)
               for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1])]
    centre = (sum(px for px, _ in corners) / 4.0, sum(py for _, py in corners) / 4.0)
    return corners + middles + [centre]


def world_params_from_config(config, source="simulator config"):
    """WorldParams from a config dict (sim.yaml's world section): nested sections follower,
    intersection, motors, faults, kinematics; a typo or a bad value raises ParamError."""
    return from_dict(WorldParams, config, source)


def parse_bots(value, number_of=bot_number):
    """Bot numbers from a launch argument: a count (3 -> bots 1..3), a list of numbers or
    names, or a string such as '5,7' or 'autobot05 autobot07'; number_of: vehicle name ->
    number or None (a tag database's number_for_name)."""
    if isinstance(value, int):
        return list(range(1, value + 1))
    items = value if isinstance(value, list) else str(value).replace(",", " ").split()
    if not isinstance(value, list) and len(items) == 1 and str(items[0]).isdigit():
        return list(range(1, int(items[0]) + 1))
    numbers = []
    for item in items:
        number = int(item) if str(item).isdigit() else number_of(str(item))
        if number is None:
            raise ValueError("bots: %r is neither a bot number nor a vehicle name" % item)
        numbers.append(number)
    if not numbers or len(set(numbers)) != len(numbers):
        raise ValueError("bots: %r must name each bot once" % (value,))
    return numbers
