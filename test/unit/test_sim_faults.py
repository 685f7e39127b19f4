"""Every fault of the simulated lab changes the ground truth as faults.py documents, and the
rescue (LANE_RECOVERY, then LANE_FOLLOWING) ends it."""
import math
import os

import pytest

from city_rescue.common.angles import wrap_angle
from city_rescue.duckiebot.kinematics import inverse
from city_rescue.sim.intersection import WAITING
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.world import World, WorldParams

LAB_MAP = os.path.join(os.path.dirname(__file__), "..", "..", "maps", "ethz_amod_lab_k31.yaml")
DT = 0.02


@pytest.fixture(scope="module")
def lab():
    return LaneGraph.from_yaml(LAB_MAP)


def make_world(lab, bots=(1,), seed=2):
    world = World(lab, WorldParams(internal_bot_side=True), seed=seed)
    world.place_bots(list(bots))
    return world


def run(world, seconds, until=None):
    for k in range(int(round(seconds / DT))):
        world.step(DT)
        if k % 2 == 1:
            world.control(2 * DT)
        if until is not None and until(world):
            return True
    return until is None


def test_off_road_puts_the_bot_on_asphalt_beside_its_lane(lab):
    world = make_world(lab)
    run(world, 5.0)
    before = world.truth(1)
    ok, message = world.inject_fault("off_road", 1)
    assert ok, message
    after = world.truth(1)
    assert not after.on_road and not after.in_lane
    assert after.tile_kind not in ("straight", "curve_left", "curve_right", "3way_left", "3way_right", "4way")
    assert after.fault == "off_road" and after.fault_since == pytest.approx(world.now)
    assert after.theta == pytest.approx(before.theta)
    assert math.hypot(after.x - before.x, after.y - before.y) < 1.0
    run(world, 5.0)
    assert math.hypot(world.truth(1).x - after.x, world.truth(1).y - after.y) < 0.01  # lane lost: it stops


def test_turn_around_reverses_the_bot_in_its_lane(lab):
    world = make_world(lab)
    run(world, 3.0)
    before = world.truth(1)
    assert world.inject_fault("turn_around", 1)[0]
    after = world.truth(1)
    assert abs(wrap_angle(after.theta - before.theta - math.pi)) < 1e-9
    assert (after.x, after.y) == (before.x, before.y)
    assert after.on_road and not after.in_lane and after.fault == "turn_around"


def test_stall_stops_the_motors_until_the_rescue_starts(lab):
    world = make_world(lab)
    run(world, 3.0)
    assert world.inject_fault("stall", 1)[0]
    run(world, 0.1)
    stalled = world.truth(1)
    run(world, 5.0)
    assert world.truth(1).v == 0.0 and (world.truth(1).x, world.truth(1).y) == (stalled.x, stalled.y)
    assert world.truth(1).fault == "stall"
    world.set_fsm_state(1, "LANE_RECOVERY")
    world.set_wheels(1, *inverse(-0.3, 0.0))          # the rescue reverses the bot
    run(world, 0.5)
    assert world.truth(1).v < 0.0
    world.set_fsm_state(1, "LANE_FOLLOWING")
    assert world.truth(1).fault == ""
    assert ("recovered" in [entry[2] for entry in world.fault_log])


def test_freeze_in_intersection_stops_the_bot_inside_the_intersection(lab):
    world = make_world(lab)
    assert world.inject_fault("freeze_in_intersection", 1)[0]
    assert world.truth(1).fault == ""                 # armed, not yet in effect
    assert run(world, 120.0, lambda w: w.truth(1).fault == "freeze_in_intersection")
    frozen = world.truth(1)
    assert frozen.tile_kind in ("3way_left", "3way_right", "4way")
    assert frozen.fsm_state == "INTERSECTION_CONTROL"
    run(world, 10.0)
    assert (world.truth(1).x, world.truth(1).y) == (frozen.x, frozen.y)


@pytest.mark.parametrize("kind", ["hold_at_stop_line", "freeze_in_intersection"])
def test_an_armed_fault_outlasts_a_short_hold_in_lane_recovery(lab, kind):
    """The centre holds a healthy bot in LANE_RECOVERY for a moment when it yields to a rescue
    ahead of it: a fault armed for the next intersection still takes effect there."""
    world = make_world(lab)
    assert world.inject_fault(kind, 1)[0]
    world.set_fsm_state(1, "LANE_RECOVERY")
    run(world, 1.0)
    world.set_fsm_state(1, "LANE_FOLLOWING")
    assert world.truth(1).fault == ""
    assert run(world, 120.0, lambda w: w.truth(1).fault == kind)


def test_hold_at_stop_line_never_gives_the_go(lab):
    world = make_world(lab)
    assert world.inject_fault("hold_at_stop_line", 1)[0]
    assert run(world, 120.0, lambda w: w.truth(1).fault == "hold_at_stop_line")
    held = world.truth(1)
    assert held.fsm_state == "INTERSECTION_COORDINATION"
    assert world.bots[1].intersection.phase == WAITING
    run(world, 30.0)
    assert world.truth(1).fsm_state == "INTERSECTION_COORDINATION"
    assert (world.truth(1).x, world.truth(1).y) == (held.x, held.y)


def test_crash_drives_two_bots_into_each_other(lab):
    world = make_world(lab, bots=(1, 2), seed=4)
    run(world, 2.0)
    ok, message = world.inject_fault("crash", 1, 2)
    assert ok, message
    assert world.truth(1).fault == "crash" and world.truth(2).fault == "crash"
    assert run(world, 30.0, lambda w: w.truth(1).in_collision)
    assert world.truth(2).in_collision
    assert world.collisions and world.collisions[0][1:] == (1, 2)
    run(world, 5.0)
    assert world.truth(1).v == 0.0 and world.truth(2).v == 0.0


def test_hide_changes_only_the_truth_fault(lab):
    world = make_world(lab)
    run(world, 2.0)
    assert world.inject_fault("hide", 1)[0]
    assert world.truth(1).fault == "hide"
    start = world.truth(1)
    run(world, 15.0)
    assert world.truth(1).in_lane and math.hypot(world.truth(1).x - start.x, world.truth(1).y - start.y) > 0.5
    world.set_fsm_state(1, "LANE_RECOVERY")
    world.set_fsm_state(1, "LANE_FOLLOWING")
    assert world.truth(1).fault == "hide"             # only clear ends it
    assert world.inject_fault("clear", 1)[0]
    assert world.truth(1).fault == ""


def test_unknown_kinds_and_bots_are_refused(lab):
    world = make_world(lab)
    ok, message = world.inject_fault("explode", 1)
    assert not ok and "unknown fault kind" in message
    assert not world.inject_fault("stall", 9)[0]
    assert not world.inject_fault("crash", 1)[0]      # nobody to crash into


def test_off_road_keeps_the_bot_where_a_tower_sees_it(lab):
    """A bot pushed out of every tower's view is an OUT_OF_SIGHT case, not an off-road one."""
    free = make_world(lab)
    run(free, 5.0)
    assert free.inject_fault("off_road", 1)[0]
    nearest = free.truth(1)
    world = make_world(lab)
    run(world, 5.0)
    world.in_view = lambda bot, x, y, theta: math.hypot(x - nearest.x, y - nearest.y) > 0.1
    ok, message = world.inject_fault("off_road", 1)
    assert ok, message
    pushed = world.truth(1)
    assert not pushed.on_road and math.hypot(pushed.x - nearest.x, pushed.y - nearest.y) > 0.1
    assert world.off_road_kept_in_view == 1 and "view skipped" in world.fault_log[-1][3]
    blind = make_world(lab)
    blind.in_view = lambda bot, x, y, theta: False
    ok, message = blind.inject_fault("off_road", 1)
    assert not ok and "in a tower's view" in message
