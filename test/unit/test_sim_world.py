"""The simulated city: bots drive the lab's lanes and intersections, collide, meet walls,
and a seed replays a run exactly."""
import math
import os

import pytest

from city_rescue.duckiebot.kinematics import inverse
from city_rescue.sim.bot import BotBody, MotorParams
from city_rescue.sim.driving import parse_driving
from city_rescue.sim.intersection import AT_STOP_LINE, INTERSECTION_DONE, INTERSECTION_GO
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.world import World, WorldParams, parse_bots, world_params_from_config
from public_maps import FETCHED

LAB_MAP = os.path.join(os.path.dirname(__file__), "..", "..", "maps", "ethz_amod_lab_k31.yaml")
DT = 0.02


@pytest.fixture(scope="module")
def lab():
    return LaneGraph.from_yaml(LAB_MAP)


def run(world, seconds, every=None):
    """Step physics at 50 Hz and control at 25 Hz; yields (events) per control tick."""
    events = []
    for k in range(int(round(seconds / DT))):
        world.step(DT)
        if k % 2 == 1:
            for out in world.control(2 * DT):
                events += [(world.now, out.bot_number, e) for e in out.events]
        if every is not None and k % 10 == 9:
            every(world)
    return events


def test_wheels_hold_the_last_command_and_saturate():
    body = BotBody(0.0, 0.0, 0.0)
    body.command(0.5, 0.5)
    for _ in range(50):
        body.update_wheels(DT)
        body.place(*body.predict(DT))
    assert body.x == pytest.approx(0.5 * 27.0 * 0.0318, rel=1e-6)   # 1 s at the held command
    body.command(3.0, -3.0)
    body.update_wheels(DT)
    assert (body.duty_left, body.duty_right) == (1.0, -1.0)
    assert body.omega == pytest.approx(-2 * 27.0 * 0.0318 / 0.1)


def test_motor_lag_and_trim_make_the_plant_imperfect():
    lagging = BotBody(0.0, 0.0, 0.0, MotorParams(lag=0.2))
    lagging.command(*inverse(0.2, 0.0))
    lagging.update_wheels(DT)
    assert 0.0 < lagging.v < 0.05
    trimmed = BotBody(0.0, 0.0, 0.0, MotorParams(trim=0.05))
    trimmed.command(*inverse(0.2, 0.0))
    trimmed.update_wheels(DT)
    assert trimmed.omega > 0.1   # right wheel faster: it veers left


def test_one_bot_drives_the_lab_for_three_minutes_in_its_lane(lab):
    world = World(lab, WorldParams(internal_bot_side=True), seed=3)
    world.place_bots([1])
    worst, tiles, states = [0.0], set(), set()

    def check(w):
        truth = w.truth(1)
        worst[0] = max(worst[0], truth.lane_error)
        assert truth.on_road and truth.in_lane and not truth.in_collision
        tiles.add((truth.tile_i, truth.tile_j))
        states.add(truth.fsm_state)

    events = run(world, 180.0, check)
    assert worst[0] < 0.05
    assert len(tiles) >= 12
    kinds = [e for _, _, e in events]
    assert kinds.count(AT_STOP_LINE) >= 3
    assert kinds.count(INTERSECTION_GO) == kinds.count(AT_STOP_LINE) >= 3
    assert kinds.count(INTERSECTION_DONE) >= 3
    assert {"LANE_FOLLOWING", "INTERSECTION_COORDINATION", "INTERSECTION_CONTROL"} <= states


def test_bots_wait_two_to_five_seconds_at_the_stop_line(lab):
    world = World(lab, WorldParams(internal_bot_side=True), seed=5)
    world.place_bots([1])
    events = run(world, 120.0)
    stops = [t for t, _, e in events if e == AT_STOP_LINE]
    gos = [t for t, _, e in events if e == INTERSECTION_GO]
    assert stops and len(gos) >= len(stops) - 1
    for stop, go in zip(stops, gos):
        assert 2.0 - 1e-6 <= go - stop <= 5.0 + 2 * DT + 1e-6


def test_ten_bots_share_the_lab_without_collisions(lab):
    world = World(lab, WorldParams(internal_bot_side=True), seed=1)
    world.place_bots(list(range(1, 11)))
    start = {n: (b.body.x, b.body.y) for n, b in world.bots.items()}
    run(world, 90.0)
    assert world.collisions == []
    moved = [math.dist(start[n], (b.body.x, b.body.y)) > 0.3 for n, b in world.bots.items()]
    assert sum(moved) >= 8


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_followers_of_slow_bots_keep_their_distance_in_curves_and_intersections(lab, seed):
    """Bots 4 (stop and go) and 7 (crawl) of config/sim.yaml slow the others down: a follower
    waits behind them in curves too (it drove into a slow bot that had turned away from its
    straight corridor, and both stood there for good), and no bot enters an intersection
    that a slow bot's rear has not left yet. Before, 10 bots gridlocked in 2 to 5 minutes."""
    world = World(lab, WorldParams(internal_bot_side=True), seed=seed)
    world.place_bots(list(range(1, 11)))
    for number, profile in parse_driving({"4": "stop_and_go", "7": "crawl"}, list(range(1, 11)),
                                         lambda name: None).items():
        world.set_driving(number, profile)
    start = {n: (b.body.x, b.body.y) for n, b in world.bots.items()}
    run(world, 120.0)
    assert world.collisions == []
    moved = [math.dist(start[n], (b.body.x, b.body.y)) > 0.3 for n, b in world.bots.items()]
    assert sum(moved) >= 8


@pytest.mark.parametrize("heading_deg", [0.0, 45.0, -90.0])
def test_a_follower_waits_for_a_bot_sticking_into_its_lane_with_its_axis_outside(lab, heading_deg):
    """A bot under rescue standing across the lane edge (its wheel axis 0.14 m off the lane
    centre, outside the axis checks' corridor, its body in the follower's way): the follower's
    vehicle detection sees the body and waits short of it (it drove into such bots)."""
    world = World(lab, WorldParams(internal_bot_side=True), seed=0)
    world.add_bot(1, 0.42, 1.80, math.pi / 2.0)                # northbound lane at x = 0.42
    world.add_bot(2, 0.42 - 0.14, 2.40, math.radians(heading_deg))
    world.set_fsm_state(2, "LANE_RECOVERY")
    run(world, 6.0)
    assert world.collisions == []
    assert 1.80 + 0.2 < world.bots[1].body.y < 2.40             # it drove, then waited


def test_same_seed_same_trajectory_other_seed_other_trajectory(lab):
    def trajectory(seed):
        world = World(lab, WorldParams(internal_bot_side=True), seed=seed)
        world.place_bots([1, 2, 3])
        points = []
        run(world, 40.0, lambda w: points.extend((b.body.x, b.body.y) for b in w.bots.values()))
        return points

    assert trajectory(7) == trajectory(7)
    assert trajectory(7) != trajectory(8)


def test_head_on_bots_stop_each_other_and_the_contact_is_recorded(lab):
    world = World(lab, WorldParams(), seed=0)
    world.add_bot(1, 1.0, 0.1625, 0.0)
    world.add_bot(2, 1.3, 0.1625, math.pi)
    for number in (1, 2):
        world.set_wheels(number, *inverse(0.2, 0.0))
    run(world, 2.0)
    assert world.collisions and world.collisions[0][1:] == (1, 2)
    assert world.truth(1).in_collision and world.truth(2).in_collision
    gap = world.bots[2].body.x - world.bots[1].body.x
    assert 0.13 < gap < 0.3                      # stopped at the contact, not through each other
    assert world.bots[1].body.cmd_left == 0.0    # motors stopped until a new command


def test_the_map_edge_blocks(lab):
    world = World(lab, WorldParams(), seed=0)
    world.add_bot(1, 0.3, 1.5, math.pi)           # heading west toward x = 0
    world.set_wheels(1, *inverse(0.3, 0.0))
    run(world, 3.0)
    body = world.bots[1].body
    assert 0.0 < body.x < 0.2
    assert body.v == 0.0


def test_asphalt_is_drivable(lab):
    world = World(lab, WorldParams(), seed=0)
    world.add_bot(1, 0.7, 2.0, 0.0)               # tile (1, 3) asphalt, heading east
    world.set_wheels(1, *inverse(0.2, 0.0))
    run(world, 1.0)
    assert world.bots[1].body.x == pytest.approx(0.9, abs=0.01)
    assert not world.truth(1).on_road


def test_lost_lane_stops_the_simulated_lane_controller(lab):
    world = World(lab, WorldParams(internal_bot_side=True), seed=0)
    world.add_bot(1, 0.7, 2.0, 0.0)               # on asphalt, in LANE_FOLLOWING
    outputs = world.control(0.04)
    assert outputs[0].car_cmd == (0.0, 0.0)


def test_config_dict_builds_params_and_refuses_unknown_keys():
    params = world_params_from_config({"follower": {"v_bar": 0.23}, "in_lane_heading_deg": 20.0})
    assert params.follower.v_bar == 0.23
    assert params.in_lane_heading == pytest.approx(math.radians(20.0))
    with pytest.raises(ValueError, match="unknown keys"):
        world_params_from_config({"intersection": {"wait": 3}})


def test_pi_law_steers_back_to_the_lane_with_clipped_error_and_integral():
    from city_rescue.sim.lane_follower import LaneFollower, LaneFollowerParams
    follower = LaneFollower(LaneFollowerParams(curvature_feedforward=False))
    v, omega = follower.command(0.05, 0.0, 0.0, 0.04)        # left of the centre: turn right
    assert v == 0.19 and omega < 0.0
    assert follower.command(0.0, 0.1, 0.0, 0.04)[1] < 0.0    # rotated CCW: turn back clockwise
    far = LaneFollower(LaneFollowerParams(curvature_feedforward=False))
    for _ in range(1000):
        _, omega = far.command(5.0, 0.0, 0.0, 0.04)
    assert far.integral == pytest.approx(0.3)
    assert omega == pytest.approx(-6.0 * 0.2615 - 0.3 * 0.3)
    assert follower.command(0.05, 0.0, 0.0, 0.04, speed_scale=0.0) == (0.0, 0.0)


def test_bots_argument_is_a_count_or_a_list():
    assert parse_bots(3) == parse_bots("3") == [1, 2, 3]
    assert parse_bots("5,7") == parse_bots("autobot05 autobot07") == parse_bots([5, "autobot07"]) == [5, 7]
    with pytest.raises(ValueError):
        parse_bots("5,5")
    with pytest.raises(ValueError):
        parse_bots("duckie")


def test_a_bot_whose_tracked_lane_is_lost_takes_the_lane_it_stands_in():
    """Handed back on the straight just before a crossing, 12 deg off its lane, the bot still
    tracked the crossing's turn it had been rescued from (78 deg off, 0.19 m away: lost, but
    inside relocalize_distance) and stood in lane following for good, its rear in the
    intersection (ETH_intersection_map seed 8004): a lost lane is searched again."""
    path = FETCHED / "ETH_intersection_map.yaml"
    if not path.exists():
        pytest.skip("needs %s (scripts/setup fetches it)" % path)
    graph = LaneGraph.from_yaml(str(path))
    world = World(graph, WorldParams(internal_bot_side=True), seed=0)
    bot = world.add_bot(1, 1.32, 2.36, math.radians(-77.6))
    turn = graph.segments[38]
    assert turn.in_intersection and 0.15 < abs(turn.project(1.32, 2.36).d) < 0.2
    bot.segment, bot.projection = turn.index, turn.project(1.32, 2.36)
    run(world, 2.0)
    assert world.bots[1].body.y < 2.36 - 0.2              # drove on south along its lane
