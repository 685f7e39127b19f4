"""Closed-loop rescue: latency compensation, planning around bots and edges, hand-over,
safety stops, and whole rescues against the simulator's plant and lane graph."""
import math
import os
import random
from dataclasses import replace

import pytest

from city_rescue.common.city_map import CityMap
from city_rescue.common.pose import Pose2D
from city_rescue.rescue import distress
from city_rescue.rescue.closed_loop import ClosedLoopController, ClosedLoopParams, params_from_dict
from city_rescue.rescue.path_planner import PathPlanner
from city_rescue.rescue.pose_prediction import CommandHistory
from city_rescue.rescue.rescue_agent_logic import (DONE, STOP, BotView, RescueAgentLogic,
                                                   RescueAgentParams)
from city_rescue.rescue.stuck_controller import StuckController
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.rescue_trial import TrialParams, run_trial
from city_rescue.sim.world import World, WorldParams

MAPS = os.path.join(os.path.dirname(__file__), "..", "..", "maps")
LAB = os.path.join(MAPS, "ethz_amod_lab_k31.yaml")


@pytest.fixture(scope="module")
def lab():
    return CityMap.load(LAB), LaneGraph.from_yaml(LAB)


def closed_logic(city_map, **params):
    return RescueAgentLogic(city_map, RescueAgentParams(mode="closed_loop", **params),
                            StuckController(), ClosedLoopController(city_map))


def pose_of(start, stamp=0.0):
    """The stamped Pose2D of a start (x, y, heading_deg) of run_trial."""
    return Pose2D(start[0], start[1], math.radians(start[2]), stamp)


def straight_lane_pose(city_map):
    """A lane pose on a straight tile (the first one east of (1, 1)): the guard's and the
    hand-over's cases are built beside it."""
    lane = city_map.nearest_lane_pose(1.0, 1.0, 0.0, avoid_intersections=True)
    while not city_map.is_straight(lane.x, lane.y):
        lane = city_map.nearest_lane_pose(lane.x + 0.3, lane.y, lane.heading_rad)
    return lane


def turning_in_lane(city_map):
    """A controller whose plan is a turn in place, and a bot standing on a straight lane:
    (controller, lane pose, bot pose, the turn command); the guard's cases put bots around it."""
    controller = ClosedLoopController(city_map)
    turn = (0.0, 3.0)
    controller._wanted = lambda pose, now, others, pose_age: turn
    lane = straight_lane_pose(city_map)
    return controller, lane, Pose2D(lane.x, lane.y, lane.heading_rad, 0.0), turn


def distress_starts(path, kind, count, seed, tiles=("straight", "curve_left", "curve_right")):
    """Poses of bots the simulator's own fault put in distress, from random lane points."""
    graph = LaneGraph.from_yaml(path)
    rng = random.Random(seed)
    segments = [s for s in graph.segments if s.tile_kind in tiles]
    starts = []
    while len(starts) < count:
        world = World(graph, seed=len(starts))
        seg = rng.choice(segments)
        try:
            bot = world.add_bot_on_lane(1, seg.index, rng.uniform(0.1, 0.9) * seg.length)
        except ValueError:
            continue
        if world.inject_fault(kind, 1)[0]:
            starts.append((bot.body.x, bot.body.y, math.degrees(bot.body.theta)))
    return starts


def test_prediction_integrates_the_commands_sent_since_the_image():
    history = CommandHistory()
    history.add(0.0, 0.0, 0.0)
    history.add(1.0, 0.2, 0.0)                   # straight at 0.2 m/s from t = 1
    pose = history.predict(Pose2D(0.0, 0.0, math.pi / 2, 1.0), 1.5)
    assert (pose.x, pose.y, pose.heading_rad, pose.stamp) == pytest.approx((0.0, 0.1, math.pi / 2, 1.5),
                                                                          abs=1e-9)
    history.add(1.5, 0.0, math.pi)               # then half a turn per second in place
    pose = history.predict(Pose2D(0.0, 0.0, math.pi / 2, 1.2), 2.0)
    assert (pose.x, pose.y) == pytest.approx((0.0, 0.06), abs=1e-9)
    assert abs(pose.heading_rad) == pytest.approx(math.pi, abs=1e-6)


def test_prediction_of_an_arc():
    history = CommandHistory()
    history.add(0.0, 0.1, 0.5)
    pose = history.predict(Pose2D(0.0, 0.0, 0.0, 0.0), math.pi)     # quarter circle, r = 0.2
    assert (pose.x, pose.y, pose.heading_rad) == pytest.approx((0.2, 0.2, math.pi / 2), abs=1e-6)


def test_planner_keeps_clear_of_another_bot_and_of_the_map_edge(lab):
    city_map, _ = lab
    planner = PathPlanner(city_map)
    start, goal = (1.61, 0.6), (1.61, 1.8)
    blocker = (1.61, 1.2)
    path = planner.plan(start, goal, [blocker])
    assert path[0] == start and path[-1] == goal
    samples = [(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
               for a, b in zip(path[:-1], path[1:]) for t in [k / 20.0 for k in range(21)]]
    assert min(math.hypot(x - blocker[0], y - blocker[1]) for x, y in samples) >= \
        planner.params.bot_forbidden - 0.03
    size = city_map.width * city_map.tile_size
    assert all(min(x, y, size - x, size - y) > planner.params.edge_forbidden - 0.03
               for x, y in samples[5:])
    assert planner.plan(start, (0.05, 0.05)) is None          # a goal at the edge: no path


def test_a_bot_touching_another_may_only_move_away_from_it(lab):
    """A crash partner 0.2 m away (closer than bot_forbidden): a path exists, and no point of
    it comes closer to the partner than the start."""
    city_map, _ = lab
    planner = PathPlanner(city_map)
    start, partner, goal = (1.61, 1.0), (1.61, 1.2), (1.61, 0.4)
    path = planner.plan(start, goal, [partner])
    assert path is not None and path[-1] == goal
    distance = math.hypot(start[0] - partner[0], start[1] - partner[1])
    assert min(math.hypot(x - partner[0], y - partner[1]) for x, y in _samples(path)) >= distance - 0.03
    assert planner.plan(start, (1.61, 1.35), [partner]) is None     # past it: never closer


class _HalfBlindTower:
    """A tower that sees every point except a band of x (the coverage gap of a lab)."""

    class camera:
        width = 640

    def __init__(self, blind_from, blind_to):
        self.blind = (blind_from, blind_to)

    def sees(self, points, margin_px=0.0):
        return ~((points[:, 0] > self.blind[0]) & (points[:, 0] < self.blind[1]))


def _samples(path, per_segment=20):
    return [(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            for a, b in zip(path[:-1], path[1:]) for t in [k / float(per_segment) for k in range(per_segment + 1)]]


def test_planned_path_stays_inside_the_towers_coverage(lab):
    """A gap in the towers' view between start and goal: the path goes round it; without
    towers the planner would cut straight through."""
    city_map, _ = lab
    start, goal = (1.0, 1.2), (2.2, 1.2)
    blind = (1.45, 1.75)
    straight = PathPlanner(city_map).plan(start, goal)
    assert any(blind[0] < x < blind[1] and abs(y - 1.2) < 0.1 for x, y in _samples(straight))
    planner = PathPlanner(city_map, towers=[_GapTower(blind, open_y=(0.35, 0.75))])
    path = planner.plan(start, goal)
    assert path is not None and path[0] == start and path[-1] == goal
    for x, y in _samples(path):
        assert planner.covered[planner.cell_of(x, y)], "(%.2f, %.2f) is out of the towers' view" % (x, y)
    assert planner.blocked(1.6, 1.2, ()) and not planner.blocked(1.2, 1.2, ())
    assert planner.plan(start, (1.6, 1.2)) is None          # a goal nobody sees: no path
    cut = PathPlanner(city_map, towers=[_HalfBlindTower(*blind)])
    assert cut.plan(start, goal) is None                     # no seen way across the band: none


def test_a_bot_seen_inside_a_coverage_hole_leaves_it_the_shortest_way(lab):
    """The coverage model is stricter than the towers (a whole tag 40 px inside an image): an
    off-road push left a bot, seen, in a hole of it 0.15 m from its rim (held-out
    ETH_intersection_map, seed 8008), and no path started there. The hole's cells closer than
    its rim open up for that start only; a goal in the hole stays out of reach."""
    city_map, _ = lab
    planner = PathPlanner(city_map, towers=[_HalfBlindTower(1.45, 1.75)])
    start, goal = (1.6, 1.2), (2.2, 1.2)
    path = planner.plan(start, goal)
    assert path is not None and path[0] == start and path[-1] == goal
    for x, y in _samples(path):
        assert planner.covered[planner.cell_of(x, y)] or math.hypot(x - start[0], y - start[1]) < 0.2
    assert planner.plan((1.0, 1.2), (1.6, 1.2)) is None
    assert planner.plan(start, (1.6, 0.6)) is None


class _GapTower(_HalfBlindTower):
    """Blind in a band of x except for a window of y."""

    def __init__(self, blind, open_y):
        super().__init__(*blind)
        self.open_y = open_y

    def sees(self, points, margin_px=0.0):
        window = (points[:, 1] > self.open_y[0]) & (points[:, 1] < self.open_y[1])
        return super().sees(points, margin_px) | window


class _CountingTower(_HalfBlindTower):
    def __init__(self, *blind):
        super().__init__(*blind)
        self.calls = 0

    def sees(self, points, margin_px=0.0):
        self.calls += 1
        return super().sees(points, margin_px)


def test_agents_of_one_map_and_towers_share_one_coverage_grid(lab):
    """100 hosted agents on a large map: the coverage (seconds per agent) is built once, and
    no planner can change what the others plan on; other towers get their own grid."""
    city_map, _ = lab
    towers = [_CountingTower(1.45, 1.75)]
    planners = [PathPlanner(city_map, towers=towers) for _ in range(3)]
    assert towers[0].calls == 1
    assert all(p.covered is planners[0].covered for p in planners)
    with pytest.raises(ValueError):
        planners[0].covered[0, 0] = not planners[0].covered[0, 0]
    assert planners[1].plan((1.0, 1.2), (1.2, 1.2)) is not None
    other = [_CountingTower(0.0, 0.1)]
    assert PathPlanner(city_map, towers=other).covered is not planners[0].covered
    assert other[0].calls == 1


def test_coverage_of_the_lab_towers_covers_its_lanes(lab):
    """With the lab's real tower layout, coverage is computed from the cameras: every lane
    centre point the layout sees is plannable, the far corners outside every view are not."""
    from city_rescue.common.watchtowers import load_watchtowers
    city_map, graph = lab
    towers = load_watchtowers(os.path.join(os.path.dirname(LAB), "..", "config", "watchtowers",
                                           "ethz_amod_lab_k31.yaml"))
    planner = PathPlanner(city_map, towers=towers)
    lane_points = [seg.point_at(s * seg.length) for seg in graph.segments for s in (0.25, 0.5, 0.75)]
    covered = [planner.covered[planner.cell_of(x, y)] for x, y, _ in lane_points]
    assert sum(covered) >= 0.9 * len(covered)
    assert 0.0 < planner.covered.mean() < 1.0


def test_hand_over_needs_lane_position_and_heading(lab):
    city_map, _ = lab
    controller = ClosedLoopController(city_map)
    lane = straight_lane_pose(city_map)
    x, y, heading = lane.x, lane.y, lane.heading_rad
    assert controller.ready(lane)
    normal = heading + math.pi / 2
    assert controller.ready(Pose2D(x + 0.04 * math.cos(normal), y + 0.04 * math.sin(normal),
                                   heading + math.radians(10.0)))
    assert not controller.ready(Pose2D(x + 0.07 * math.cos(normal), y + 0.07 * math.sin(normal), heading))
    assert not controller.ready(Pose2D(x, y, heading + math.radians(20.0)))


@pytest.mark.parametrize("tiles", [("straight",), ("curve_left", "curve_right")])
def test_off_road_bots_are_rescued_into_their_lane_quickly(lab, tiles):
    city_map, graph = lab
    results = [run_trial(closed_logic(city_map), graph, start, seed=k)
               for k, start in enumerate(distress_starts(LAB, "off_road", 12, seed=len(tiles),
                                                         tiles=tiles))]
    assert all(r.success for r in results), [(r.outcome, r.final_pose) for r in results]
    assert all(r.collisions == 0 and not r.left_map for r in results)
    assert sorted(r.time_s for r in results)[len(results) // 2] < 4.0


def test_wrong_heading_turns_in_place_and_hands_over_aligned(lab):
    city_map, graph = lab
    for k, start in enumerate(distress_starts(LAB, "turn_around", 6, seed=3)):
        result = run_trial(closed_logic(city_map), graph, start, seed=k,
                           distress_class=distress.WRONG_HEADING)
        assert result.success, (start, result)
        assert math.hypot(result.final_pose[0] - start[0], result.final_pose[1] - start[1]) < 0.6
        assert result.lane_error[1] < 15.0


def test_rescue_drives_around_a_bot_standing_in_the_way(lab):
    city_map, graph = lab
    start = distress_starts(LAB, "off_road", 1, seed=11, tiles=("straight",))[0]
    target = ClosedLoopController(city_map).lane_target(pose_of(start))
    blocker = (target.x, target.y, math.degrees(target.heading_rad))   # a bot right where the lane is nearest
    result = run_trial(closed_logic(city_map), graph, start, others=[blocker], seed=1)
    assert result.success and result.collisions == 0


def frozen_in_intersection(path, count):
    """Poses of bots the simulator's freeze fault stopped part-way through a turn."""
    graph = LaneGraph.from_yaml(path)
    starts = []
    for seed in range(3 * count):
        world = World(graph, WorldParams(internal_bot_side=True), seed=seed)
        world.place_bots([1])
        world.inject_fault("freeze_in_intersection", 1)
        for k in range(3000):
            world.step(0.02)
            if k % 2:
                world.control(0.04)
            if world.truth(1).fault == "freeze_in_intersection":
                body = world.bots[1].body
                starts.append((body.x, body.y, math.degrees(body.theta)))
                break
        if len(starts) == count:
            break
    return starts


def test_a_bot_frozen_in_an_intersection_finishes_its_crossing(lab):
    """Backing out to the stop line would mean a new wait and crossing after the hand-over, and
    reversing toward the bots queued there: the rescue drives on to the exit lane instead."""
    city_map, graph = lab
    starts = frozen_in_intersection(LAB, 4)
    assert len(starts) == 4
    for k, start in enumerate(starts):
        heading = math.radians(start[2])
        target = ClosedLoopController(city_map).lane_target(pose_of(start))
        assert not city_map.is_intersection(target.x, target.y)
        assert (target.x - start[0]) * math.cos(heading) + (target.y - start[1]) * math.sin(heading) > 0.0
        result = run_trial(closed_logic(city_map), graph, start, seed=k,
                           distress_class=distress.STUCK_IN_INTERSECTION)
        assert result.success and result.collisions == 0, (start, result)
        ahead = (result.final_pose[0] - start[0]) * math.cos(heading) + \
            (result.final_pose[1] - start[1]) * math.sin(heading)
        assert ahead > 0.1, (start, result.final_pose)


def test_far_off_road_bots_need_the_nearest_lane_fallback(lab):
    """Bots beyond the backwards search's quarter tile: the 2019 loop reversing straight
    brings fewer back than the same loop steering to the nearest lane point; the closed
    loop brings every one back."""
    city_map, graph = lab
    far = [s for s in distress_starts(LAB, "off_road", 60, seed=5)
           if city_map.ideal_pose(s[0], s[1], math.radians(s[2])) is None]
    assert len(far) >= 8, "too few off-road starts beyond the backwards search"
    params = TrialParams(max_time=45.0, physics_dt=0.02)

    def successes(make_logic):
        return sum(run_trial(make_logic(), graph, start, seed=k, params=params).success
                   for k, start in enumerate(far))

    reverse = successes(lambda: RescueAgentLogic(city_map, RescueAgentParams(mode="faithful_2019"),
                                                 StuckController()))
    nearest = successes(lambda: RescueAgentLogic(
        city_map, RescueAgentParams(mode="faithful_2019", no_pose_fallback="nearest_lane"),
        StuckController()))
    assert nearest > reverse
    assert successes(lambda: closed_logic(city_map)) == len(far)


def test_no_fresh_pose_no_motion(lab):
    """No new pose for pose_timeout (0.4 s) or a pose older than max_pose_age (1 s): one zero
    command, then silence until poses return."""
    city_map, _ = lab
    logic = closed_logic(city_map)
    start = distress_starts(LAB, "off_road", 1, seed=2)[0]
    view = BotView(monitored=True, in_rescue=True, distress_class=distress.OUT_OF_LANE,
                   rescue_since=0.0, pose=pose_of(start), pose_received=0.2)
    logic.update(view)
    early = [logic.step(0.05 * k).command for k in range(1, 12)]        # up to 0.55 s
    assert any(c not in (None, STOP) for c in early)
    late = [logic.step(0.6 + 0.05 * k) for k in range(1, 20)]            # 0.45 s after arrival
    assert late[0].command == STOP and all(s.command in (None, STOP) for s in late)
    view.pose, view.pose_received = replace(view.pose, stamp=1.5), 1.7
    assert logic.step(1.75).command not in (None, STOP)
    view.pose, view.pose_received = replace(view.pose, stamp=1.8), 2.85   # arrives 1.05 s old
    assert logic.step(2.9).command == STOP


def test_old_poses_slow_the_bot_down(lab):
    city_map, _ = lab
    start = distress_starts(LAB, "off_road", 1, seed=2)[0]
    speeds = {}
    for age in (0.2, 0.6):
        logic = closed_logic(city_map)
        logic.update(BotView(monitored=True, in_rescue=True, distress_class=distress.OUT_OF_LANE,
                             rescue_since=0.0, pose=pose_of(start), pose_received=age))
        commands = [logic.step(age + 0.01 * k).command for k in range(10)]
        speeds[age] = max(max(abs(c[0]), abs(c[1]) / 10.0) for c in commands if c is not None)
    assert speeds[0.6] == pytest.approx(speeds[0.2] * 0.5, rel=0.1)


def test_rescues_survive_a_slow_pose_pipeline(lab):
    """Poses 0.5-0.9 s late (a loaded lab server): slower, but every bot comes back."""
    city_map, graph = lab
    slow = TrialParams(latency=(0.5, 0.9), pose_rate=8.0)
    results = [run_trial(closed_logic(city_map), graph, start, seed=k, params=slow)
               for k, start in enumerate(distress_starts(LAB, "off_road", 8, seed=9))]
    assert all(r.success and r.collisions == 0 for r in results), results


def test_no_pose_at_all_is_never_driven(lab):
    city_map, _ = lab
    logic = closed_logic(city_map)
    logic.update(BotView(monitored=True, in_rescue=True, distress_class=distress.OUT_OF_LANE,
                         rescue_since=0.0))
    assert all(logic.step(0.05 * k).command in (None, STOP) for k in range(40))


def test_a_bot_in_lane_and_aligned_is_handed_over_at_once(lab):
    city_map, graph = lab
    start = distress_starts(LAB, "stall", 1, seed=4)[0]
    result = run_trial(closed_logic(city_map), graph, start, seed=0,
                       distress_class=distress.STUCK_GENERAL)
    assert result.outcome == DONE and result.success and result.time_s < 0.5


def test_params_from_config_dict():
    params = params_from_dict({"ready_distance": 0.04, "planner": {"cell": 0.05}})
    assert params.ready_distance == 0.04 and params.planner.cell == 0.05
    assert params_from_dict({}) == ClosedLoopParams()
    with pytest.raises(ValueError, match="lookahaed"):
        params_from_dict({"lookahaed": 0.1})
    with pytest.raises(ValueError, match="planner: cell"):
        params_from_dict({"planner": {"cell": -1}})
    with pytest.raises(ValueError, match="lookahead"):
        params_from_dict({"lookahead": "far"})


def test_a_bot_pinned_against_another_without_a_path_backs_off_from_it(lab):
    """Standing still for want of a path next to a crash partner lasts until the rescue times out."""
    city_map, _ = lab
    controller = ClosedLoopController(city_map)
    controller._make_plan = lambda pose, now, others: None          # no path anywhere
    lane = straight_lane_pose(city_map)
    pose = Pose2D(lane.x, lane.y, lane.heading_rad, 0.0)
    behind = (lane.x - 0.2 * math.cos(lane.heading_rad), lane.y - 0.2 * math.sin(lane.heading_rad))
    assert controller.command(pose, 0.0, others=[behind]) == (controller.params.slow_speed, 0.0)
    ahead = (lane.x + 0.2 * math.cos(lane.heading_rad), lane.y + 0.2 * math.sin(lane.heading_rad))
    controller.reset()
    assert controller.command(pose, 0.0, others=[ahead]) == (-controller.params.slow_speed, 0.0)
    far = (lane.x - 0.5 * math.cos(lane.heading_rad), lane.y - 0.5 * math.sin(lane.heading_rad))
    controller.reset()
    assert controller.command(pose, 0.0, others=[far]) == (0.0, 0.0)     # nobody that close: it waits


def test_a_turn_that_would_swing_into_a_bot_becomes_a_back_off_or_a_stop(lab):
    """Nose to nose with a crash partner, a turn in place swings a corner into it (both stood
    pinned until max_rescue_time): the bot backs straight off first; with a third bot right
    behind it, it stops; with the partner farther away the turn is driven as planned. Driving
    along a bot close beside it brings it no closer and is driven too (a bot wedged between
    two stood still for the whole rescue)."""
    controller, lane, pose, turn = turning_in_lane(lab[0])
    h = lane.heading_rad

    def at(distance, heading):
        return (lane.x + distance * math.cos(h), lane.y + distance * math.sin(h), heading)

    partner = at(0.2, h + math.pi)
    assert controller.command(pose, 0.0, others=[partner]) == (-controller.params.slow_speed, 0.0)
    assert controller.command(pose, 0.0, others=[partner, at(-0.2, h)]) == (0.0, 0.0)
    assert controller.command(pose, 0.0, others=[at(0.45, h + math.pi)]) == turn
    assert controller.command(pose, 0.0, others=[partner[:2]]) == turn       # heading unknown: no guard
    drive = (0.2, 0.0)
    controller._wanted = lambda pose, now, others, pose_age: drive
    side = h + math.pi / 2.0
    alongside = (lane.x + 0.1 * math.cos(h) + 0.18 * math.cos(side),          # 3 cm beside it,
                 lane.y + 0.1 * math.sin(h) + 0.18 * math.sin(side), h)        # a little ahead
    assert controller.command(pose, 0.0, others=[alongside]) == drive       # sliding past it: no closer


def test_a_rescue_crawls_only_toward_a_bot_near_it_not_away_from_one(lab):
    """Slow within slow_near_bot of a bot on the side it drives toward; a bot on the side it
    drives away from leaves the speed as it is (a rescue among bots queued at an intersection
    crawled through all of it). Near the end of a straight the path joins the lane behind."""
    city_map, _ = lab
    lane = straight_lane_pose(city_map)
    h = lane.heading_rad
    side = h + math.pi / 2.0          # the bot stands 6 cm left of its lane
    pose = Pose2D(lane.x + 0.06 * math.cos(side), lane.y + 0.06 * math.sin(side), h, 0.0)

    def command_with(along, across):
        other = (lane.x + along * math.cos(h) + across * math.cos(side),
                 lane.y + along * math.sin(h) + across * math.sin(side), h)
        return ClosedLoopController(city_map).command(pose, 0.0, others=[other])

    p = ClosedLoopParams()
    assert command_with(-0.3, 0.25)[0] == pytest.approx(p.approach_speed)      # forward, away from it
    assert command_with(0.3, 0.25)[0] == pytest.approx(-p.approach_speed)      # backward, away from it
    assert command_with(-0.2, 0.3)[0] == pytest.approx(-p.slow_speed)          # backward, toward it


def test_a_turn_is_not_driven_to_within_the_pose_error_of_a_bot_ahead(lab):
    """The simulator's bots touch 4 cm apart (contact_margin on each footprint) and each tower
    pose is 2-3 cm off: a turn in place that would swing the nose from 11 cm to about 7.5 cm of
    a bot ahead is replaced by a back-off (with 6 cm of guard margin, such turns of crash
    partners swung into each other)."""
    controller, lane, pose, turn = turning_in_lane(lab[0])
    h = lane.heading_rad
    nose = 0.09 - 0.024                       # wheel axis to the front of the footprint
    ahead = 2.0 * nose + 0.11                 # another bot nose to nose, 11 cm between them
    other = (lane.x + ahead * math.cos(h), lane.y + ahead * math.sin(h), h + math.pi)
    assert controller.command(pose, 0.0, others=[other]) == (-controller.params.slow_speed, 0.0)
    farther = ahead + 0.06
    other = (lane.x + farther * math.cos(h), lane.y + farther * math.sin(h), h + math.pi)
    assert controller.command(pose, 0.0, others=[other]) == turn


def test_finds_path_tells_a_free_bot_from_a_boxed_in_one(lab):
    """The centre ranks crash pairs by it; asking leaves the controller's own plan alone."""
    city_map, _ = lab
    controller = ClosedLoopController(city_map)
    lane = straight_lane_pose(city_map)
    pose = Pose2D(lane.x + 0.08 * math.cos(lane.heading_rad + 1.5), lane.y + 0.08 * math.sin(lane.heading_rad + 1.5),
                  lane.heading_rad + 0.8, 0.0)
    assert controller.finds_path(pose, [])
    ring = [(pose.x + 0.2 * math.cos(a / 4.0 * math.pi), pose.y + 0.2 * math.sin(a / 4.0 * math.pi), 0.0)
            for a in range(8)]
    assert not controller.finds_path(pose, ring)
    assert controller.plan is None


def test_the_guard_sees_where_a_bot_driving_up_behind_will_be(lab):
    """A rescue backing slowly while a lane follower drove up behind it: seen standing 15 cm
    behind, the follower left room for the back-up; moving on with its velocity (0.2 m/s,
    from others_motion) it closes in, and the bot moves slowly forward instead."""
    city_map, _ = lab
    controller = ClosedLoopController(city_map)
    back_up = (-0.08, 0.0)
    controller._wanted = lambda pose, now, others, pose_age: back_up
    lane = straight_lane_pose(city_map)
    h = lane.heading_rad
    pose = Pose2D(lane.x, lane.y, h, 10.0)
    behind = 0.18 + 0.15                      # axis to axis: 15 cm between its nose and our rear
    x, y = lane.x - behind * math.cos(h), lane.y - behind * math.sin(h)
    assert controller.command(pose, 10.0, others=[(x, y, h)]) == back_up
    follower = (x, y, h, 0.2 * math.cos(h), 0.2 * math.sin(h), 10.0)
    assert controller.command(pose, 10.0, others=[follower]) == (controller.params.slow_speed, 0.0)
    older = (x - 0.1 * math.cos(h), y - 0.1 * math.sin(h)) + follower[2:5] + (9.5,)   # seen 0.5 s ago
    assert controller.command(pose, 10.0, others=[older]) == (controller.params.slow_speed, 0.0)
    close = 0.18 + 0.05                       # 5 cm behind, measured driving away: it may have
    leaving = (lane.x - close * math.cos(h), lane.y - close * math.sin(h), h,   # just been stopped
               -0.2 * math.cos(h), -0.2 * math.sin(h), 10.0)
    assert controller.command(pose, 10.0, others=[leaving]) == (controller.params.slow_speed, 0.0)


def test_a_bot_pinned_between_its_partner_and_the_map_edge_wriggles_free(lab):
    """A crash partner nose to nose 10 cm away and the map edge close behind (held-out
    ETH_intersection_map, seed 5002): the back-off is blocked by the edge and the planned turn
    by the full guard margin, and the bot stood until max_rescue_time. It turns slowly the way
    it wants instead, keeping wriggle_margin; with the partner 7 cm away that turn would come
    closer than that, and it stops."""
    city_map, _ = lab
    controller = ClosedLoopController(city_map)
    p = controller.params
    turn = (0.0, -3.0)
    controller._wanted = lambda pose, now, others, pose_age: turn
    pose = Pose2D(0.19, city_map.height * city_map.tile_size / 2.0, 0.0, 0.0)   # rear to the edge
    nose = 0.09 - 0.024                       # wheel axis to the front of the footprint

    def partner(gap):
        return (pose.x + 2.0 * nose + gap, pose.y, math.pi)

    assert controller.command(pose, 0.0, others=[partner(0.10)]) == (0.0, -p.wriggle_turn_rate)
    assert controller.command(pose, 0.0, others=[partner(0.07)]) == (0.0, 0.0)
    assert controller.command(pose, 0.0, others=[partner(0.30)]) == turn
