"""Closed-loop rescue: plan a path onto a lane and follow it, one command per tick.

Target: the bot's own lane (the lane of the road half it stands on) when it is on a
straight or curve; in an intersection the nearest lane point ahead (the crossing
finished); otherwise the cheapest lane point anywhere on the map
(CityMap.nearest_lane_pose, intersections only as a last resort). The path joins the
lane a little ahead of that point (a merge at about 45 deg instead of a right angle)
and then runs along the lane; where the lane ahead is too short before an
intersection, the join point lies behind instead. The approach leg is an A* path on
the map grid clear of other bots and the map edge (path_planner), driven forward or
backward, whichever needs less turning; the lane leg is always driven forward.

Following: pure pursuit on a carrot `lookahead` along the path; a carrot more than
`turn_in_place_deg` off the driving direction makes the bot turn in place first.
Poses older than `nominal_pose_age` scale speed and turn rate down by nominal / age.
The path is planned again when the bot is farther than `replan_distance` from it,
every `replan_period`, and when it has been driven to its end. Speeds are capped
near the map edge and near a bot on the side the bot drives toward. A bot for which no path exists while its wheel
axis is within `clearance` of another's (pinned against a crash partner or a bot that
drove into it) drives straight away from it, slowly, instead of standing still until
the rescue times out. Every command is checked against the footprints of the bots
around (their headings known; where they were seen and, with a velocity from
others_motion, where they drive on to): one whose motion over `guard_horizon` would bring the
footprint within `guard_margin` of another's and closer to it than it was is replaced by
a slow straight move away from the nearest bot, or, when the map edge or a third bot blocks
that, by the command slowed down with a smaller margin (`wriggle_margin`), or by a stop when
nothing is safe (a turn in place beside a crash partner swung a corner into it and both stood
pinned for the whole max_rescue_time; a lane leg drove into a bot held ahead). The bot is handed back to lane following
when it stands on a straight or curve within `ready_distance` of its lane centre
and `ready_heading_deg` of its direction.
"""
import math
from dataclasses import dataclass, field

from city_rescue.common.angles import wrap_angle
from city_rescue.common.footprint import REACH, footprint_corners, footprint_gap, pose_footprint
from city_rescue.common.params import from_dict
from city_rescue.common.pose import Pose2D
from city_rescue.rescue.path_planner import PathPlanner, PlannerParams
from city_rescue.rescue.pose_prediction import integrate_arc

SUDDEN_TURN = math.radians(30.0)   # the lane turns this much in one step: the walk stops
GUARD_STEP = 0.05                  # s between the poses a command's motion is checked at
MAX_LEAD = 0.5                     # s at most another bot's pose is moved on by its velocity


@dataclass
class ClosedLoopParams:
    PARAM_CHECKS = {"low": 0.0, "low_open": True}     # every number > 0
    ready_distance: float = 0.05       # m from the lane centre line for the hand-over
    ready_heading_deg: float = 15.0    # deg from the lane direction for the hand-over
    lookahead: float = 0.12            # m, pure-pursuit carrot distance
    approach_speed: float = 0.25       # m/s on the approach leg
    lane_speed: float = 0.2            # m/s on the lane leg
    slow_speed: float = 0.08           # m/s near other bots or the map edge
    slow_near_bot: float = 0.45        # m between wheel axes
    slow_near_edge: float = 0.2        # m from the map edge
    clearance: float = 0.26            # m between wheel axes: closer and no path, drive straight away
    turn_in_place_deg: float = 45.0    # carrot farther off the driving direction: turn in place
    turn_gain: float = 4.0             # rad/s per rad of heading error when turning in place
    max_turn_rate: float = 4.0         # rad/s
    max_merge: float = 0.35            # m along the lane beyond the nearest point to join it
    lane_leg: float = 0.6              # m of lane followed after joining
    min_lane_ahead: float = 0.25       # m of lane needed ahead before an intersection
    exit_reach: float = 0.6            # m: in an intersection, a lane point ahead this close is
                                       # preferred (the crossing is finished, not backed out of)
    replan_distance: float = 0.10      # m off the path: plan again
    replan_period: float = 2.0         # s: plan again anyway (other bots move)
    retry_period: float = 0.5          # s between attempts while no path exists
    pose_timeout: float = 0.4          # s without a new pose: stopped (stop budget 0.5 s)
    max_pose_age: float = 1.0          # s from a pose's image time: older stops the bot
    nominal_pose_age: float = 0.3      # s; older poses slow the bot down in proportion
    guard_horizon: float = 0.3         # s of a command's motion checked against the other bots
    guard_margin: float = 0.10         # m between footprints (the simulator's contact: 0.04 m;
                                       # each tower pose is 2-3 cm off)
    wriggle_margin: float = 0.06       # m kept by a slowed motion when every motion with
                                       # guard_margin is blocked (pinned by the edge or a third bot)
    wriggle_turn_rate: float = 1.0     # rad/s of such a slowed motion
    planner: PlannerParams = field(default_factory=PlannerParams)


@dataclass
class Plan:
    points: list          # [(x, y), ...] from the bot's pose then along the lane
    lane_start: int       # index of the first point of the lane leg
    backward: bool        # approach leg driven backward
    made_at: float
    target: Pose2D        # where the path joins the lane


class ClosedLoopController:
    """One instance per agent; reset() at the start of each rescue."""

    def __init__(self, city_map, params=None, towers=None):
        """towers: the lab's watchtowers; the path stays where they see the bot (None: unknown)."""
        self.map = city_map
        self.params = params or ClosedLoopParams()
        self.planner = PathPlanner(city_map, self.params.planner, towers)
        self.plan = None
        self._planned_at = None
        self._progress = 0
        self._turn_sign = 0.0
        self.replans = 0

    def reset(self):
        self.plan = None
        self._planned_at = None
        self._progress = 0
        self._turn_sign = 0.0
        self.replans = 0

    # ------------------------------------------------------------------ hand-over

    def lane_error(self, pose):
        """(distance m, heading error rad) of a Pose2D to its own lane, or None off straights
        and curves."""
        kind = self.map.kind_at(pose.x, pose.y)
        if kind not in ("straight", "curve_left", "curve_right"):
            return None
        lane = self.map.ideal_pose(pose.x, pose.y, pose.heading_rad)
        if lane is None:
            return None
        return (math.hypot(pose.x - lane.x, pose.y - lane.y),
                abs(wrap_angle(pose.heading_rad - lane.heading_rad)))

    def ready(self, pose):
        error = self.lane_error(pose)
        return error is not None and error[0] < self.params.ready_distance and \
            error[1] < math.radians(self.params.ready_heading_deg)

    # ------------------------------------------------------------------ control

    def command(self, pose, now, others=(), pose_age=0.0):
        """(v, omega) toward the lane from the Pose2D `pose` at `now`; others = [(x, y) or
        (x, y, heading rad) or (x, y, heading, vx, vy, stamp) (others_motion)] (with a heading,
        the command is guarded against its footprint; with a velocity, both where it was seen and
        where it moves on to: a velocity measured over the last 0.5 s still moves a bot that has
        just been stopped); pose_age: s since the image the pose was predicted from (older: slower)."""
        others = [entry for o in others for entry in _where(o, now)]
        return self._guarded(pose, self._wanted(pose, now, others, pose_age), others, pose_age)

    def _wanted(self, pose, now, others, pose_age):
        x, y, theta = pose.x, pose.y, pose.heading_rad
        if self._needs_plan(x, y, now):
            self.plan = self._make_plan(pose, now, others)
            self._planned_at = now
            self._progress = 0
            self._turn_sign = 0.0
            self.replans += 1
        if self.plan is None:       # no path: a bot pinned against another backs off from it
            away = self._away_from_contact(pose, others)
            return (0.0 if away is None else away * self.params.slow_speed * self._age_factor(pose_age)), 0.0
        carrot, forward = self._carrot(x, y)
        facing = theta if forward else theta + math.pi
        alpha = wrap_angle(math.atan2(carrot[1] - y, carrot[0] - x) - facing)
        p = self.params
        if abs(alpha) > math.radians(p.turn_in_place_deg if self._turn_sign == 0.0 else 10.0):
            if self._turn_sign == 0.0 or abs(alpha) < math.pi / 2:
                self._turn_sign = 1.0 if alpha >= 0 else -1.0
            rate = min(p.max_turn_rate, p.turn_gain * abs(alpha))
            return 0.0, self._turn_sign * max(rate, 1.0) * self._age_factor(pose_age)
        self._turn_sign = 0.0
        speed = self._speed_limit(x, y, facing, others, p.lane_speed if self._on_lane_leg() else
                                  p.approach_speed) * self._age_factor(pose_age)
        distance = math.hypot(carrot[0] - x, carrot[1] - y)
        omega = 2.0 * speed * math.sin(alpha) / max(distance, 0.05)
        return (speed if forward else -speed), omega

    def _guarded(self, pose, command, others, pose_age):
        """`command`, or else the first of these whose motion keeps the footprint clear of every
        other bot with a known heading: a slow straight move away from the nearest bot; the
        command slowed to a wriggle (slow_speed, wriggle_turn_rate) that keeps only
        `wriggle_margin`; a slow straight move toward it; the slow straight move or turn in place
        that narrows the gaps least and keeps `wriggle_margin`; a stop. A crash partner pinned
        against the map edge (or a third bot) had its turn and its back-off both blocked by the
        full margin and stood until max_rescue_time; turned slowly it swings by with 7 cm."""
        if command == (0.0, 0.0):
            return command
        p = self.params
        reach = 2.0 * REACH + p.guard_margin + p.guard_horizon * (abs(command[0]) + 0.1)
        near = [o for o in others if len(o) > 2 and math.hypot(o[0] - pose.x, o[1] - pose.y) <
                reach + (p.guard_horizon * math.hypot(o[3], o[4]) if len(o) > 4 else 0.0)]
        if not near or self._motion_clear(pose, command, near):
            return command
        nearest = min(near, key=lambda o: math.hypot(o[0] - pose.x, o[1] - pose.y))
        ahead = (nearest[0] - pose.x) * math.cos(pose.heading_rad) + \
            (nearest[1] - pose.y) * math.sin(pose.heading_rad)
        factor = self._age_factor(pose_age)
        speed, turn = p.slow_speed * factor, p.wriggle_turn_rate * factor
        away, toward = [(sign * speed, 0.0) if not self._edge_on_the_way(pose, sign) else None
                        for sign in ((-1.0, 1.0) if ahead >= 0.0 else (1.0, -1.0))]
        if away is not None and self._motion_clear(pose, away, near):
            return away
        scale = min(1.0, speed / max(abs(command[0]), 1e-9), turn / max(abs(command[1]), 1e-9))
        wriggle = (command[0] * scale, command[1] * scale)
        if self._motion_clear(pose, wriggle, near, p.wriggle_margin):
            return wriggle
        if toward is not None and self._motion_clear(pose, toward, near):
            return toward
        candidates = [c for c in (away, toward) if c is not None]
        if not self.planner.blocked(pose.x, pose.y, ()):       # corners stay on the map
            candidates += [(0.0, turn), (0.0, -turn)]
        allowed = [c for c in candidates if self._motion_clear(pose, c, near, p.wriggle_margin)]
        if allowed:
            return max(allowed, key=lambda c: self._narrowing(pose, c, near))
        return 0.0, 0.0

    def _edge_on_the_way(self, pose, sign):
        """Whether a straight move (sign +1 forward, -1 backward) leads within the planner's
        edge, out of the towers' view or off the map within 8 cm."""
        return self.planner.blocked(pose.x + sign * 0.08 * math.cos(pose.heading_rad),
                                    pose.y + sign * 0.08 * math.sin(pose.heading_rad), ())

    def _motion_clear(self, pose, command, near, margin=None):
        """Whether driving `command` for guard_horizon keeps the footprint `margin` (default
        guard_margin) clear of the footprints in `near` ((x, y, heading[, vx, vy]): a bot with
        a velocity is moved on with it), or at least never brings it closer to one it is that
        close to already (sliding along it, backing out of a contact: an overlap only moving the
        axes apart)."""
        margin = self.params.guard_margin if margin is None else margin
        gaps = self._gaps_now(pose, near)
        distances = [math.hypot(o[0] - pose.x, o[1] - pose.y) for o in near]
        for k, distance, gap in self._along(pose, command, near):
            if gap >= margin:
                continue
            if gap == 0.0:
                if gaps[k] > 0.0 or distance <= distances[k]:
                    return False
                distances[k] = distance
            elif gap < gaps[k] - 1e-4:
                return False
            gaps[k] = gap
        return True

    def _narrowing(self, pose, command, near):
        """The smallest change (m, negative: narrower) of a gap to a bot in `near` over
        guard_horizon of `command`, from the gap now to the narrowest on the way."""
        now = self._gaps_now(pose, near)
        return min((gap - now[k] for k, _, gap in self._along(pose, command, near)), default=math.inf)

    @staticmethod
    def _gaps_now(pose, near):
        mine = pose_footprint(pose)
        return [footprint_gap(mine, footprint_corners(*o[:3])) for o in near]

    def _along(self, pose, command, near):
        """(k, centre distance, footprint gap) to each bot k of `near` (moved on with its
        velocity) at every step of driving `command` for guard_horizon."""
        p = self.params
        x, y, theta = pose.x, pose.y, pose.heading_rad
        others = [footprint_corners(*o[:3]) for o in near]
        steps = max(1, int(math.ceil(p.guard_horizon / GUARD_STEP)))
        for step in range(1, steps + 1):
            x, y, theta = integrate_arc(x, y, theta, command[0], command[1], p.guard_horizon / steps)
            mine = footprint_corners(x, y, theta)
            for k, o in enumerate(near):
                ox, oy, corners = _moved_on(o, others[k], step * p.guard_horizon / steps)
                yield k, math.hypot(ox - x, oy - y), footprint_gap(mine, corners)

    def _away_from_contact(self, pose, others):
        """+1 (forward) or -1 (backward) to get clear of the nearest bot closer than
        `clearance`, whichever increases the distance and does not lead toward the map edge,
        out of the towers' view or toward a third bot; None when no bot is that close (or
        neither direction is free: the plan is followed)."""
        x, y = pose.x, pose.y
        near = sorted((math.hypot(o[0] - x, o[1] - y), o[0], o[1]) for o in others)
        if not near or near[0][0] >= self.params.clearance:
            return None
        _, ox, oy = near[0]
        cos_h, sin_h = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
        first = 1.0 if (x - ox) * cos_h + (y - oy) * sin_h >= 0.0 else -1.0
        rest = [(px, py) for _, px, py in near[1:]]
        for sign in (first, -first):
            px, py = x + sign * 0.08 * cos_h, y + sign * 0.08 * sin_h
            if not self.planner.blocked(px, py, ()) and \
                    all(math.hypot(px - qx, py - qy) >= math.hypot(x - qx, y - qy) or
                        math.hypot(x - qx, y - qy) >= self.params.slow_near_bot for qx, qy in rest):
                return sign
        return None

    def _needs_plan(self, x, y, now):
        plan = self.plan
        if plan is None:
            return self._planned_at is None or now - self._planned_at >= self.params.retry_period
        if now - plan.made_at > self.params.replan_period:
            return True
        if self._progress >= len(plan.points) - 1:
            return True
        return _distance_to_polyline(x, y, plan.points[self._progress:]) > \
            self.params.replan_distance

    def _on_lane_leg(self):
        return self.plan is not None and self._progress >= self.plan.lane_start

    def _carrot(self, x, y):
        """The point `lookahead` ahead along the current leg, and whether to drive forward.

        The approach leg ends at the join point; the lane leg starts there (the two may
        overlap, e.g. when the join lies behind the bot), so progress only passes to the
        lane leg once the bot has reached the join point.
        """
        plan, points = self.plan, self.plan.points
        on_approach = self._progress < plan.lane_start
        last = plan.lane_start if on_approach else len(points) - 1
        best, best_distance = self._progress, math.inf
        for k in range(self._progress, min(last, self._progress + 12) + 1):
            d = math.hypot(points[k][0] - x, points[k][1] - y)
            if d < best_distance:
                best, best_distance = k, d
        self._progress = best
        if on_approach and math.hypot(points[last][0] - x, points[last][1] - y) < \
                self.params.lookahead / 2.0:
            self._progress, on_approach, last = plan.lane_start, False, len(points) - 1
        carrot_index = self._progress
        while carrot_index < last and math.hypot(points[carrot_index][0] - x,
                                                 points[carrot_index][1] - y) < self.params.lookahead:
            carrot_index += 1
        if not on_approach and carrot_index == last and \
                math.hypot(points[last][0] - x, points[last][1] - y) < self.params.lookahead / 2.0:
            self._progress = last
        return points[carrot_index], not (on_approach and plan.backward)

    def _age_factor(self, pose_age):
        """1 for poses up to `nominal_pose_age` old, then inversely to the age: the distance
        driven on prediction alone stays what it is at the nominal latency."""
        nominal = self.params.nominal_pose_age
        return 1.0 if pose_age <= nominal else nominal / pose_age

    def _speed_limit(self, x, y, facing, others, speed):
        """`speed`, or slow_speed near the map edge or with a bot within slow_near_bot on the
        side the bot drives toward (facing: rad, the driving direction). A bot behind or
        beside it needs no crawl: the guard keeps the footprints apart, and a rescue among
        queued bots crawled through all of it (15 s in an intersection)."""
        p = self.params
        cos_f, sin_f = math.cos(facing), math.sin(facing)
        near_bot = any(math.hypot(x - o[0], y - o[1]) < p.slow_near_bot and
                       (o[0] - x) * cos_f + (o[1] - y) * sin_f > 0.0 for o in others)
        edge = min(x, y, self.planner.width_m - x, self.planner.height_m - y)
        if near_bot or edge < p.slow_near_edge:
            return min(speed, p.slow_speed)
        return speed

    # ------------------------------------------------------------------ planning

    def lane_target(self, pose, others=()):
        """The Pose2D of the lane point the rescue heads for from `pose`, or None.

        In an intersection: the nearest lane point ahead (the crossing finished, within
        `exit_reach`) first. Backing out to the stop line would hand the bot back for a new
        wait and crossing, and reverse it toward the bots queued at that line.
        """
        x, y = pose.x, pose.y
        if self.map.is_intersection(x, y):
            cos_h, sin_h = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
            reach = self.params.exit_reach

            def not_ahead(px, py):
                dx, dy = px - x, py - y
                return dx * cos_h + dy * sin_h <= 0.0 or math.hypot(dx, dy) > reach or \
                    self.planner.blocked(px, py, others)
            exit_lane = self.map.nearest_lane_pose(x, y, pose.heading_rad, blocked=not_ahead)
            if exit_lane is not None:
                return exit_lane
        lane = None
        if self.map.kind_at(x, y) in ("straight", "curve_left", "curve_right"):
            lane = self.map.ideal_pose(x, y, pose.heading_rad)
        if lane is None or self.planner.blocked(lane.x, lane.y, others):
            lane = self.map.nearest_lane_pose(
                x, y, pose.heading_rad, blocked=lambda px, py: self.planner.blocked(px, py, others))
        return lane

    def finds_path(self, pose, others=()):
        """Whether a path to a lane exists from the Pose2D `pose` among `others` ((x, y) or
        (x, y, heading rad)): the centre ranks a crash pair by it (this controller's plan is
        left as it was)."""
        return self._make_plan(pose, 0.0, others) is not None

    def _make_plan(self, pose, now, others):
        p = self.params
        x, y = pose.x, pose.y
        lane = self.lane_target(pose, others)
        if lane is None:
            return None
        for join in self._join_candidates(x, y, lane):
            if self.planner.blocked(join.x, join.y, others):
                continue
            approach = self.planner.plan((x, y), (join.x, join.y), others)
            if approach is None:
                continue
            lane_leg = self.lane_walk(join, p.lane_leg)
            points = _resample(approach, 0.03)
            lane_start = len(points) - 1
            points += _resample([(q.x, q.y) for q in lane_leg], 0.03)[1:]
            backward = self._backward_is_better(pose, points, lane_start, join.heading_rad)
            return Plan(points, lane_start, backward, now, join)
        return None

    def _join_candidates(self, x, y, lane):
        """Where to join the lane, best first: ahead at a merge angle of about 45 deg when
        the lane ahead leaves room to align, else behind, else as far ahead as it goes."""
        p = self.params
        merge = min(p.max_merge, math.hypot(lane.x - x, lane.y - y))
        ahead = self.lane_walk(lane, merge + p.min_lane_ahead)
        candidates = []
        if _length(ahead) >= merge + p.min_lane_ahead - 1e-6:
            candidates.append(_pose_along(ahead, merge))
        behind = self.lane_walk(lane, merge + p.min_lane_ahead, backward=True)
        candidates.append(behind[-1])
        candidates.extend(_pose_along(ahead, d) for d in (merge, 0.0))
        return candidates

    def _backward_is_better(self, pose, points, lane_start, lane):
        """Compare the turning the approach leg needs driven forward and backward (lane: the
        lane's heading at the join, rad)."""
        if lane_start < 2:
            return False
        probe = points[min(lane_start, _index_at_distance(points, 0.15))]
        leg = math.atan2(probe[1] - pose.y, probe[0] - pose.x)
        theta = pose.heading_rad
        forward = abs(wrap_angle(leg - theta)) + abs(wrap_angle(lane - leg))
        backward = abs(wrap_angle(leg + math.pi - theta)) + abs(wrap_angle(lane - leg - math.pi))
        return backward + math.radians(20.0) < forward

    def lane_walk(self, start, length, backward=False, step=0.03):
        """Lane poses (Pose2D) from `start` along (or against) the driving direction, stopping
        before an intersection tile, at a sudden turn (30 deg), or off the road."""
        poses = [start]
        sign = -1.0 if backward else 1.0
        travelled = 0.0
        while travelled < length:
            last = poses[-1]
            nx = last.x + sign * step * math.cos(last.heading_rad)
            ny = last.y + sign * step * math.sin(last.heading_rad)
            if self.map.kind_at(nx, ny) not in ("straight", "curve_left", "curve_right"):
                break
            nxt = self.map.ideal_pose(nx, ny, last.heading_rad)
            if nxt is None or abs(wrap_angle(nxt.heading_rad - last.heading_rad)) > SUDDEN_TURN:
                break
            poses.append(nxt)
            travelled += step
        return poses


def _moved_on(other, corners, t):
    """(x, y, footprint corners) of an entry of `near` `t` s on: moved with its velocity if it
    has one (corners: its footprint where it was seen)."""
    if len(other) <= 4 or not (other[3] or other[4]):
        return other[0], other[1], corners
    x, y = other[0] + other[3] * t, other[1] + other[4] * t
    return x, y, footprint_corners(x, y, other[2])


def _where(other, now):
    """The entries an other bot stands for: without a velocity, itself; with one, where it was
    seen (x, y, heading) and where it drives on to, from its stamp to `now` (at most MAX_LEAD)
    and on during the guard's horizon (x, y, heading, vx, vy)."""
    if len(other) < 6:
        return (other,)
    x, y, heading, vx, vy, stamp = other[:6]
    if vx == 0.0 and vy == 0.0:
        return ((x, y, heading),)
    lead = min(max(now - stamp, 0.0), MAX_LEAD)
    return ((x, y, heading), (x + vx * lead, y + vy * lead, heading, vx, vy))


def _length(poses):
    return sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in zip(poses[:-1], poses[1:]))


def _pose_along(poses, distance):
    travelled = 0.0
    for a, b in zip(poses[:-1], poses[1:]):
        travelled += math.hypot(b.x - a.x, b.y - a.y)
        if travelled >= distance:
            return b
    return poses[-1]


def _resample(points, spacing):
    """Points at most `spacing` apart, the originals kept."""
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        count = max(1, int(math.ceil(length / spacing)))
        for k in range(1, count + 1):
            out.append((a[0] + (b[0] - a[0]) * k / count, a[1] + (b[1] - a[1]) * k / count))
    return out


def _index_at_distance(points, distance):
    travelled = 0.0
    for k in range(1, len(points)):
        travelled += math.hypot(points[k][0] - points[k - 1][0], points[k][1] - points[k - 1][1])
        if travelled >= distance:
            return k
    return len(points) - 1


def _distance_to_polyline(x, y, points):
    if len(points) == 1:
        return math.hypot(points[0][0] - x, points[0][1] - y)
    best = math.inf
    for (ax, ay), (bx, by) in zip(points[:-1], points[1:]):
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / length2))
        best = min(best, math.hypot(ax + t * dx - x, ay + t * dy - y))
    return best


def params_from_dict(values, source="closed_loop"):
    """ClosedLoopParams from a parameter dict (planner: nested); ParamError names the key."""
    return from_dict(ClosedLoopParams, values, source)
