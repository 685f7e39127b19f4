"""Every planned fault is accounted for: a map that cannot have it says why, and a fault
goes only to a bot on which it can take effect."""
import os
import random
from types import SimpleNamespace

import numpy as np
import pytest

from city_rescue.sim.applicability import FaultApplicability
from city_rescue.sim.fault_script import FaultScript, PlannedFault
from city_rescue.sim.lane_graph import LaneGraph
from city_rescue.sim.scoring import Scoreboard, fault_table
from city_rescue.sim.world import World, WorldParams

MAPS = os.path.join(os.path.dirname(__file__), "..", "..", "maps")


def applicability(name):
    return FaultApplicability(LaneGraph.from_yaml(os.path.join(MAPS, name + ".yaml")))


def truth_on(graph, segment_index, veh="autobot01"):
    seg = graph.segments[segment_index]
    x, y, heading = seg.point_at(seg.length / 2.0)
    return SimpleNamespace(veh=veh, x=x, y=y, theta=heading, tile_kind=seg.tile_kind, on_road=True,
                           in_lane=True, in_collision=False, v=0.2, fsm_state="LANE_FOLLOWING", fault="")


def test_a_map_without_intersections_cannot_hold_a_bot_at_a_stop_line():
    loop = applicability("l_loop")
    for kind in ("hold_at_stop_line", "freeze_in_intersection"):
        assert "no 3-way or 4-way intersection" in loop.map_reason(kind)
    assert loop.map_reason("stall", "straight") is None
    assert "no curve tile" in applicability("cross_4way").map_reason("stall", "curve")
    assert "two bots" in loop.map_reason("crash", bots=1)


def test_off_road_on_a_curve_of_a_map_without_asphalt_lands_beyond_the_curve():
    loop = applicability("l_loop")
    assert loop.map_reason("off_road", "curve") is None
    graph = loop.graph
    curves = [s.index for s in graph.segments if s.tile_kind.startswith("curve")]
    assert any(loop.possible_now("off_road", truth_on(graph, k)) for k in curves)
    world = World(graph, WorldParams(), seed=0)
    possible = next(k for k in curves if loop.possible_now("off_road", truth_on(graph, k)))
    world.add_bot_on_lane(1, possible, graph.segments[possible].length / 2.0)
    ok, message = world.inject_fault("off_road", 1)
    assert ok, message
    truth = world.truth(1)
    assert not truth.on_road and truth.fault == "off_road"


def test_an_intersection_fault_goes_only_to_a_bot_driving_towards_the_crossing():
    # four dead-end arms around a 4-way tile: one tile on from the crossing a bot stands at the map
    # edge (by the default 2 m no intersection fault is applicable there at all)
    cross = FaultApplicability(applicability("cross_4way").graph, min_lane_after=0.5)
    graph = cross.graph
    arms = [s for s in graph.segments if s.tile_kind == "straight"]
    towards = [s for s in arms if s.successors]
    away = [s for s in arms if not s.successors]
    assert len(towards) == len(away) == 4
    for seg in towards:
        assert cross.possible_now("hold_at_stop_line", truth_on(graph, seg.index))
    for seg in away:
        assert not cross.possible_now("hold_at_stop_line", truth_on(graph, seg.index))
    script = FaultScript([PlannedFault(at=0.0, kind="hold_at_stop_line")], np.random.default_rng(0),
                         applicability=cross)
    truths = [truth_on(graph, s.index, "autobot%02d" % k) for k, s in enumerate(away + towards[:1])]
    chosen = script.due(0.0, truths, lambda veh: True)
    assert [veh for _, veh, _ in chosen] == [truths[-1].veh]


def test_faults_a_map_cannot_have_are_recorded_not_applicable_with_the_reason():
    plan = [PlannedFault(at=0.0, kind="hold_at_stop_line"), PlannedFault(at=0.0, kind="turn_around")]
    script = FaultScript(plan, np.random.default_rng(random.Random(1).randrange(9)),
                         applicability=applicability("l_loop"), bots=3)
    assert [p.kind for p in script.pending] == ["turn_around"]
    (planned, reason), = script.not_applicable
    board = Scoreboard()
    board.not_played(0.0, planned.kind, "not_applicable", "not applicable here: " + reason)
    record = board.records[0]
    assert record.as_dict()["result"] == "not_applicable" and record.tile == "-"
    assert "no 3-way or 4-way intersection" in record.as_dict()["reason"]
    assert "not_applicable" in fault_table(board.records)


def test_the_per_map_summary_counts_applicable_faults_successes_and_rescue_times():
    from city_rescue.sim.scoring import FaultRecord, map_rows, map_table
    ok = FaultRecord(1, "autobot01", "stall", 0.0, effective_at=1.0, expected=1, result="success")
    ok.detected_at, ok.succeeded_at = 2.0, 12.0
    failed = FaultRecord(2, "autobot02", "off_road", 0.0, effective_at=1.0, expected=2, result="failed")
    skipped = FaultRecord(3, "-", "hold_at_stop_line", 0.0, result="not_applicable")
    row, = map_rows({"l_loop": [ok, failed, skipped]}, {"l_loop": 2})
    assert (row["planned"], row["applicable"], row["in_effect"], row["rescues_expected"], row["successes"]) == \
        (3, 2, 2, 2, 1)
    assert row["success_rate"] == 0.5 and row["median_rescue_time_s"] == 10.0
    assert row["not_applicable_kinds"] == ["hold_at_stop_line"]
    assert "l_loop" in map_table([row]) and "50%" in map_table([row])


def test_an_intersection_fault_goes_only_to_a_bot_that_reaches_the_crossing_soon():
    """A slow bot (a stop-and-go one, 0.07 m/s) far from its next intersection would take longer
    than the scoring waits for the effect: the fault goes to another bot, or waits."""
    lab = applicability("ethz_amod_lab_k31")
    graph = lab.graph
    far = next(s for s in graph.segments if not s.in_intersection and s.successors
               and not any(graph.segments[k].in_intersection for k in s.successors))
    slow, fast = truth_on(graph, far.index), truth_on(graph, far.index)
    slow.v, fast.v = 0.07, 0.19
    assert not lab.possible_now("freeze_in_intersection", slow)
    assert lab.possible_now("freeze_in_intersection", fast)


def test_a_fault_of_a_tile_kind_goes_to_a_bot_that_stays_on_that_kind_until_it_takes_effect():
    """Near the end of a straight, a bot is on the curve by the time the fault takes effect."""
    lab = applicability("ethz_amod_lab_k31")
    graph = lab.graph
    straight = next(s for s in graph.segments if s.tile_kind == "straight" and s.successors
                    and graph.segments[s.successors[0]].tile_kind.startswith("curve"))
    x, y, heading = straight.point_at(straight.length - 0.1)
    near_the_end = SimpleNamespace(veh="autobot01", x=x, y=y, theta=heading, v=0.19)
    assert not lab.stays_on("straight", near_the_end)
    x, y, heading = straight.point_at(0.1)
    assert lab.stays_on("straight", SimpleNamespace(veh="autobot01", x=x, y=y, theta=heading, v=0.19))
    assert lab.stays_on("any", near_the_end)


def test_an_intersection_fault_skips_a_bot_with_another_in_its_lane_before_the_crossing():
    """Queued behind a bot (held at the stop line, say), it reaches the crossing only once that
    one has gone."""
    cross = FaultApplicability(applicability("cross_4way").graph, min_lane_after=0.5)   # short exits
    graph = cross.graph
    arm = next(s for s in graph.segments if s.tile_kind == "straight" and s.successors)
    behind = truth_on(graph, arm.index)
    x, y, heading = arm.point_at(arm.length - 0.05)
    ahead = SimpleNamespace(veh="autobot02", x=x, y=y, theta=heading, v=0.0)
    assert cross.possible_now("freeze_in_intersection", behind)
    assert not cross.possible_now("freeze_in_intersection", behind, [behind, ahead])
    assert cross.possible_now("freeze_in_intersection", ahead, [behind, ahead])



@pytest.mark.parametrize("kind", ["hide", "turn_around"])
def test_hide_and_turn_around_go_only_to_a_bot_with_no_other_close_behind_it(kind):
    """The centre stops a hidden bot for the 30 s watch: one close behind queues there at once
    (and is blocked from every later fault meanwhile). A bot turned around in place faces the
    one that followed it: both were CRASHED instead of WRONG_HEADING."""
    lab = applicability("ethz_amod_lab_k31")
    graph = lab.graph
    seg = next(s for s in graph.segments if s.tile_kind == "straight" and s.length > 0.5)
    def on(s, veh):
        x, y, heading = seg.point_at(s)
        return SimpleNamespace(veh=veh, x=x, y=y, theta=heading, v=0.19)
    ahead, behind = on(seg.length - 0.05, "autobot01"), on(0.05, "autobot02")
    assert not lab.possible_now(kind, ahead, [ahead, behind])
    assert lab.possible_now(kind, behind, [ahead, behind])      # the one ahead is no follower
    far = next(s for s in graph.segments if s.tile != seg.tile and not s.in_intersection
               and not lab._ahead_in_lane(truth_on(graph, s.index), ahead, 1.2))
    assert lab.possible_now(kind, ahead, [ahead, truth_on(graph, far.index, "autobot03")])


def test_a_tile_wish_falls_back_to_any_tile_after_its_wait():
    lab = applicability("ethz_amod_lab_k31")
    graph = lab.graph
    straight = next(s for s in graph.segments if s.tile_kind == "straight" and s.length > 0.5)
    truth = truth_on(graph, straight.index)
    for any_after, placed in ((0.0, []), (20.0, [truth.veh])):
        script = FaultScript([PlannedFault(at=0.0, kind="stall", tile="curve", any_tile_after_s=any_after)],
                             np.random.default_rng(0), applicability=lab)
        assert script.due(19.0, [truth], lambda veh: True) == []
        assert [veh for _, veh, _ in script.due(21.0, [truth], lambda veh: True)] == placed


def graph_of(tiles):
    """A lane graph from {(i, j): (kind, heading deg)} (the public maps' tile sizes)."""
    return LaneGraph(tiles, 0.585)


def at_lane_end(graph, seg, veh, before=0.0):
    x, y, heading = seg.point_at(seg.length - before)
    return SimpleNamespace(veh=veh, x=x, y=y, theta=heading, tile_kind=seg.tile_kind, on_road=True,
                           in_lane=True, in_collision=False, v=0.0, fsm_state="LANE_FOLLOWING", fault="")


def test_lane_ahead_is_finite_only_where_every_way_on_leaves_the_map():
    loop = applicability("l_loop").graph
    assert all(room == float("inf") for room in loop.lane_ahead)
    road = graph_of({(i, 0): ("straight", 0) for i in range(4)})     # 4 tiles, both ends open
    eastward = min((s for s in road.segments if s.heading_in == 0), key=lambda s: s.tile)
    assert road.lane_ahead[eastward.index] == pytest.approx(4 * 0.585)
    assert road.reachable(eastward.index) == {s.index for s in road.segments if s.heading_in == 0} - {eastward.index}


def test_a_lone_intersection_tile_has_no_stop_line_for_the_intersection_faults():
    """regress_4way_drivable: one 4-way tile, every arm leaves the map at once, no bot ever
    stops at a line (the faults waited give_up_s and were 'not injected')."""
    lone = FaultApplicability(graph_of({(0, 0): ("4way", 0)}))
    for kind in ("hold_at_stop_line", "freeze_in_intersection"):
        assert "no stop line" in lone.map_reason(kind)
    short = applicability("cross_4way").map_reason("hold_at_stop_line")
    assert "every way on from its stop lines leaves the map within 2.0 m" in short
    assert applicability("ethz_amod_lab_k31").map_reason("hold_at_stop_line") is None


def test_a_fault_no_bot_can_reach_any_more_is_not_applicable_at_once_with_the_reason():
    """calibration_map_ext: a single straight tile; the bots stand at its end (the map edge)
    before the script starts. Every fault is not applicable, naming the bots, instead of
    waiting give_up_s for nothing."""
    lab = FaultApplicability(graph_of({(0, 0): ("straight", 0)}))
    graph = lab.graph
    truths = [at_lane_end(graph, seg, "autobot%02d" % k) for k, seg in enumerate(graph.segments, 1)]
    plan = [PlannedFault(at=0.0, kind=kind, give_up_s=50.0) for kind in ("stall", "crash", "turn_around", "hide")]
    script = FaultScript(plan, np.random.default_rng(0), applicability=lab, bots=2)
    assert script.due(0.0, truths, lambda veh: True) == []
    assert not script.pending and not script.skipped
    reasons = dict((p.kind, reason) for p, reason in script.not_applicable)
    assert "no bot can still reach any lane" in reasons["stall"]
    assert "autobot01 stands at the end of a lane that leaves the map" in reasons["stall"]
    assert "a straight tile" in reasons["turn_around"]
    assert reasons["crash"].startswith("a crash needs two bots that still drive")


def test_a_bot_with_lane_left_before_a_dead_end_still_gets_the_fault():
    """straight_road_down: a dead-end road, but a bot still driving toward its end can stall."""
    lab = FaultApplicability(graph_of({(i, 0): ("straight", 0) for i in range(6)}))
    graph = lab.graph
    first = min((s for s in graph.segments if s.heading_in == 0), key=lambda s: s.tile)
    driving = truth_on(graph, first.index, "autobot01")
    standing = at_lane_end(graph, max((s for s in graph.segments if s.heading_in == 180), key=lambda s: -s.tile[0]),
                           "autobot02")
    assert lab.reach_reason("stall", "any", [driving, standing]) is None
    near_the_end = graph.segments[sorted(graph.reachable(first.index), key=lambda k: graph.segments[k].tile)[-2]]
    late = truth_on(graph, near_the_end.index, "autobot03")       # 0.9 m left: no 10 s of driving on
    assert "autobot03 has only 0.9 m of lane left before the map edge" in lab.reach_reason("stall", "any", [late])
    assert lab.possible_now("stall", driving) and not lab.possible_now("stall", late)
    assert "a crash needs two bots" in lab.reach_reason("crash", "any", [driving, standing])
    assert "autobot01 still drives" in lab.reach_reason("crash", "any", [driving, standing])
    script = FaultScript([PlannedFault(at=0.0, kind="stall")], np.random.default_rng(0), applicability=lab)
    assert [veh for _, veh, _ in script.due(0.0, [driving, standing], lambda veh: True)] == ["autobot01"]


def spread_truths(lab, count):
    """Bots lane following on straights of different tiles, more than 1 m apart (no crash pair)."""
    graph, chosen = lab.graph, []
    for seg in graph.segments:
        truth = truth_on(graph, seg.index, "autobot%02d" % (len(chosen) + 1))
        if seg.tile_kind == "straight" and all(
                np.hypot(truth.x - other.x, truth.y - other.y) > 1.2 for other in chosen):
            chosen.append(truth)
        if len(chosen) == count:
            return chosen
    raise AssertionError("the map has no %d straights that far apart" % count)


def test_a_waiting_crash_keeps_two_free_bots_from_less_urgent_faults():
    """The public-map sweep planned every fault at t = 0: the crash, waiting for two free bots
    close together, lost every bot to the faults after it (not injected on 24 of 90 runs)."""
    lab = applicability("ethz_amod_lab_k31")
    plan = [PlannedFault(at=0.0, kind="crash", deadline=60.0), PlannedFault(at=0.0, kind="stall", deadline=75.0)]
    script = FaultScript(plan, np.random.default_rng(0), applicability=lab, bots=3)
    two = spread_truths(lab, 2)
    assert script.due(20.0, two, lambda veh: True) == []     # the stall would leave the crash one bot
    three = spread_truths(lab, 3)
    (planned, veh, _), = script.due(21.0, three, lambda veh: True)
    assert planned.kind == "stall"                           # a third free bot: it may have it
    assert [p.kind for p in script.pending] == ["crash"]


def test_a_bot_kept_for_a_waiting_fault_may_go_to_one_scored_before_that_ones_deadline():
    """At t = 0 a stall (scored within 45 s) gives its bot back before the crash's deadline of
    60 s; a bot idle until then would be lost to both."""
    lab = applicability("ethz_amod_lab_k31")
    plan = [PlannedFault(at=0.0, kind="crash", deadline=60.0), PlannedFault(at=0.0, kind="stall", deadline=75.0)]
    script = FaultScript(plan, np.random.default_rng(0), applicability=lab, bots=2)
    (planned, _, _), = script.due(10.0, spread_truths(lab, 2), lambda veh: True)
    assert planned.kind == "stall"


def crash_partners_over_time(segments_ahead, offset, times):
    """A bot lane following on a straight and one waiting at a stop line `segments_ahead` lane
    segments further, `offset` past that one's middle: their distance and the crash pairs a
    script whose crash has a deadline of 60 s places at each of `times`."""
    lab = FaultApplicability(graph_of({(i, 0): ("straight", 0) for i in range(4)}))
    graph = lab.graph
    seg = min((s for s in graph.segments if s.heading_in == 0), key=lambda s: s.tile)
    driver = truth_on(graph, seg.index, "autobot01")
    for _ in range(segments_ahead):
        seg = graph.segments[seg.successors[0]]
    x, y, heading = seg.point_at(seg.length / 2.0 + offset)
    waiting = SimpleNamespace(**dict(vars(driver), veh="autobot02", x=x, y=y, theta=heading, v=0.0,
                                     fsm_state="INTERSECTION_COORDINATION"))
    placed = []
    for at in times:
        script = FaultScript([PlannedFault(at=0.0, kind="crash", deadline=60.0)], np.random.default_rng(0),
                             applicability=lab, bots=2)
        placed.append([(veh, other) for _, veh, other in script.due(at, [driver, waiting], lambda veh: True)])
    return np.hypot(waiting.x - driver.x, waiting.y - driver.y), placed


def test_a_crash_takes_a_partner_waiting_at_its_stop_line_only_late():
    """Held-out demo seed 23: a crash into a bot waiting at its stop line at t = 9 s tangled the
    queue behind it; such a partner is taken only in the crash's last CRASH_LATE_S."""
    distance, placed = crash_partners_over_time(0, 0.4, (10.0, 45.0))
    assert distance < 1.0 and placed == [[], [("autobot01", "autobot02")]]


def test_late_a_crash_takes_a_partner_up_to_2_m_away_over_road_or_waiting_at_its_stop_line():
    distance, placed = crash_partners_over_time(2, 0.1, (30.0, 45.0))
    assert 1.0 < distance < 2.0 and placed == [[], [("autobot01", "autobot02")]]


def test_of_the_faults_due_the_one_with_the_earliest_deadline_is_placed_first():
    lab = applicability("ethz_amod_lab_k31")
    plan = [PlannedFault(at=0.0, kind="stall", deadline=75.0), PlannedFault(at=0.0, kind="hide", deadline=70.0)]
    script = FaultScript(plan, np.random.default_rng(0), applicability=lab, bots=1)
    (planned, _, _), = script.due(0.0, spread_truths(lab, 1), lambda veh: True)
    assert planned.kind == "hide"


def test_scenario_faults_get_the_demo_deadlines_and_a_skipped_one_says_why():
    from city_rescue.sim.fault_script import SCORED_WITHIN_S, scored_deadline, with_deadlines
    plan = with_deadlines([PlannedFault(at=0.0, kind="freeze_in_intersection"),
                           PlannedFault(at=0.0, kind="stall", deadline=10.0)], 120.0)
    assert plan[0].deadline == 120.0 - SCORED_WITHIN_S["freeze_in_intersection"] == scored_deadline(
        "freeze_in_intersection", 120.0)
    assert plan[1].deadline == 10.0
    lab = applicability("ethz_amod_lab_k31")
    script = FaultScript(plan[1:], np.random.default_rng(0), applicability=lab)
    truths = spread_truths(lab, 1)
    assert script.due(0.0, truths, lambda veh: False) == []     # every bot busy
    assert script.due(11.0, truths, lambda veh: False) == []    # past its deadline
    (skipped,) = script.skipped
    assert "none (every bot was in another fault)" in script.waited_text(skipped)
