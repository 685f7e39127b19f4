"""Scoring of simulated rescues and the fault script: what the demo table and the scenario JSON say."""
from types import SimpleNamespace

import numpy as np
import pytest

from city_rescue.sim.fault_script import DEMO_DURATION_S, FaultScript, PlannedFault, demo_plan, suits
from city_rescue.common.duckiebot_body import BOT_LENGTH
from city_rescue.sim.scoring import (Scoreboard, ScoringParams, expected_class, fault_table,
                                     summary_rows, summary_table, tile_class)


def truth(veh="autobot01", x=0.0, y=0.0, tile_kind="straight", fsm_state="LANE_FOLLOWING", fault="",
          on_road=True, in_lane=True, in_collision=False, v=0.19):
    return SimpleNamespace(veh=veh, x=x, y=y, tile_kind=tile_kind, fsm_state=fsm_state, fault=fault,
                           on_road=on_road, in_lane=in_lane, in_collision=in_collision, v=v)


def status(veh="autobot01", distress_class=0, in_rescue=False):
    return SimpleNamespace(veh=veh, distress_class=distress_class, in_rescue=in_rescue)


def test_expected_class_follows_the_report_rules():
    assert expected_class("off_road", "straight", "LANE_FOLLOWING") == 1
    assert expected_class("turn_around", "straight", "LANE_FOLLOWING") == 2
    assert expected_class("hold_at_stop_line", "straight", "INTERSECTION_COORDINATION") == 3
    # The FSM check comes first: frozen while INTERSECTION_CONTROL is "stuck at" after 30 s.
    assert expected_class("freeze_in_intersection", "4way", "INTERSECTION_CONTROL") == 3
    assert expected_class("freeze_in_intersection", "4way", "LANE_FOLLOWING") == 4
    assert expected_class("stall", "3way_left", "LANE_FOLLOWING") == 4
    assert expected_class("stall", "curve_left", "LANE_FOLLOWING") == 5
    assert expected_class("crash", "straight", "LANE_FOLLOWING") == 8        # CRASHED
    assert expected_class("hide", "straight", "LANE_FOLLOWING") == 7         # OUT_OF_SIGHT
    assert [tile_class(k) for k in ("straight", "curve_right", "3way_left", "4way", "asphalt")] == \
        ["straight", "curve", "intersection", "intersection", "off_road"]


def drive(board, t0, t1, veh="autobot01", dt=0.1, speed=0.2, **truth_fields):
    """Truth snapshots of a bot driving along +x from t0 to t1; returns the events."""
    events = []
    for t in np.arange(t0, t1, dt):
        events += board.on_truth(t, [truth(veh, x=speed * t, **truth_fields)])
    return events


def test_a_successful_rescue_is_scored_from_the_truth():
    board = Scoreboard()
    drive(board, 0.0, 5.0)
    board.fault_injected(5.0, "autobot01", "stall")
    drive(board, 5.0, 5.5, fault="stall", speed=0.0)
    # The bot stood still: no distance before the detection at 17 s.
    drive(board, 5.5, 17.0, fault="stall", speed=0.0)
    events = board.on_status(17.0, [status(distress_class=5, in_rescue=True)])
    assert [e.kind for e in events] == ["detected", "rescue_started"]
    for k in range(5):
        board.on_command(18.0 + k, "autobot01")
    drive(board, 17.0, 25.0, fsm_state="LANE_RECOVERY", in_lane=False, speed=0.0)
    board.on_status(25.0, [status()])
    events = drive(board, 25.0, 36.0)
    assert "rescue_finished" in [e.kind for e in events]
    record, = board.records
    assert record.result == "success", record.reason
    assert record.expected == 5 and record.detected_class == 5 and record.class_correct
    assert record.detection_delay == pytest.approx(12.0, abs=0.11)
    assert record.distance_m == pytest.approx(0.0, abs=1e-9)
    assert record.rescue_time == pytest.approx(8.0, abs=0.11)
    assert record.commands == 5 and record.collisions == 0
    assert "success" in [e.kind for e in events]
    assert board.false_alarms == []
    assert "STUCK_GENERAL" in fault_table(board.records)


@pytest.mark.parametrize("yield_status, success", [
    (dict(held=True), True),                                    # held by the centre for a rescue ahead
    (dict(held=True, rescue_failed=True), False),               # held after a failed rescue: no traffic
])
def test_a_handed_back_bot_the_centre_holds_for_a_rescue_ahead_keeps_its_stretch(yield_status, success):
    """Back in its lane, the bot is held a few seconds (LANE_RECOVERY, standing) while a rescue ahead
    of it lasts: traffic like a stop line's wait, its own rescue time is not restarted."""
    board = Scoreboard()
    drive(board, 0.0, 2.0)
    board.fault_injected(2.0, "autobot01", "stall")
    drive(board, 2.0, 14.0, fault="stall", speed=0.0)
    board.on_status(14.0, [status(distress_class=5, in_rescue=True)])
    drive(board, 14.0, 15.0, fsm_state="LANE_RECOVERY", speed=0.0)
    board.on_status(15.0, [status()])
    drive(board, 15.0, 18.0)                                  # stretch from 15 s
    held = SimpleNamespace(veh="autobot01", distress_class=0, in_rescue=False, **yield_status)
    board.on_status(18.0, [held])
    for t in np.arange(18.0, 22.0, 0.1):
        board.on_truth(t, [truth(x=3.6, fsm_state="LANE_RECOVERY", v=0.0)])
    board.on_status(22.0, [status()])
    drive(board, 22.0, 30.0)
    record, = board.records
    assert (record.result == "success") is success
    if success:
        assert record.rescue_time == pytest.approx(1.0, abs=0.11)
    assert board.false_alarms == []


def test_detection_distance_counts_driving_but_not_the_push():
    board = Scoreboard()
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "off_road")
    board.on_truth(1.0, [truth(x=0.2, y=0.5, fault="off_road", on_road=False, tile_kind="asphalt")])
    assert board.records[0].tile_kind == "straight"     # the road it was pushed from
    for k in range(1, 11):       # 10 steps of 2 cm: 0.2 m = 1.1 bot lengths
        board.on_truth(1.0 + 0.1 * k, [truth(x=0.2 + 0.02 * k, y=0.5, fault="off_road", on_road=False,
                                             tile_kind="asphalt")])
    board.on_status(2.0, [status(distress_class=1, in_rescue=True)])
    record, = board.records
    assert record.expected == 1
    assert record.distance_bot_lengths == pytest.approx(0.2 / BOT_LENGTH)


def test_a_rescue_the_centre_gives_up_fails():
    board = Scoreboard(ScoringParams(rescue_timeout_s=20.0))
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "turn_around")
    drive(board, 1.0, 2.0, fault="turn_around", in_lane=False)
    board.on_status(2.0, [status(distress_class=2, in_rescue=True)])
    board.on_status(6.0, [status()])
    events = drive(board, 6.0, 30.0, fault="turn_around", in_lane=False, fsm_state="LANE_RECOVERY")
    assert [e.kind for e in events] == ["rescue_failed", "failed"]       # the centre holds it stopped
    record, = board.records
    assert record.result == "failed" and record.rescue_time is None and "gave up" in record.reason
    # Its later alarms are the same trouble, not false alarms; and it gets no new fault.
    board.on_status(31.0, [status(distress_class=2, in_rescue=True)])
    assert board.false_alarms == [] and board.busy("autobot01")


def test_false_alarms_and_secondary_incidents_are_told_apart():
    board = Scoreboard()
    for t in range(12):
        board.on_truth(float(t), [truth("autobot%02d" % n) for n in range(1, 5)])
    board.on_truth(12.0, [truth("autobot01"), truth("autobot02", in_collision=True),
                          truth("autobot03", v=0.0), truth("autobot04")])
    events = board.on_status(12.0, [status("autobot01", 5, True), status("autobot02", 5, True),
                                    status("autobot03", 5, True)])
    assert [e.kind for e in events] == ["false_alarm", "secondary", "secondary"]
    assert board.false_alarms == [(12.0, "autobot01", 5)]
    # A bot that was in trouble moments ago flares up again: the same incident, not a false alarm.
    board.on_status(13.0, [status("autobot04", 0, True)])
    board.on_truth(14.0, [truth("autobot04", fsm_state="LANE_RECOVERY")])
    board.on_status(15.0, [status("autobot04")])
    board.on_truth(16.0, [truth("autobot04")])
    assert [e.kind for e in board.on_status(17.0, [status("autobot04", 1, True)])] == ["secondary"]


def test_armed_faults_start_the_clock_when_they_take_effect():
    board = Scoreboard(ScoringParams(hide_watch_s=10.0))
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "hold_at_stop_line")
    drive(board, 1.0, 14.0)
    # An alarm before the fault is in effect is not its detection.
    assert [e.kind for e in board.on_status(13.0, [status(distress_class=5)])] == ["false_alarm"]
    board.on_status(13.5, [status()])
    board.on_truth(14.0, [truth(fault="hold_at_stop_line", fsm_state="INTERSECTION_COORDINATION")])
    record, = board.records
    assert record.effective_at == 14.0 and record.expected == 3
    names = [row["name"] for row in summary_rows(board.records)]
    assert names == ["STUCK_AT_INTERSECTION", "hold_at_stop_line", "straight"]
    board.finish(30.0)
    # The run ended 16 s after the effect, well within the 60 s detection timeout: not a failure.
    assert record.result == "out_of_time"
    assert record.reason.startswith("not scored: ran out of time")


def test_a_rescue_the_run_ends_on_is_not_scored_but_one_past_its_timeout_fails():
    board = Scoreboard(ScoringParams(rescue_timeout_s=20.0))
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "stall")
    drive(board, 1.0, 12.0, fault="stall", speed=0.0)
    board.on_status(12.0, [status(distress_class=5, in_rescue=True)])
    drive(board, 12.0, 20.0, fsm_state="LANE_RECOVERY", in_lane=False, speed=0.0)
    events = board.finish(20.0)
    record, = board.records
    assert record.result == "out_of_time" and [e.kind for e in events] == ["ok"]
    assert summary_rows(board.records) == []          # no trial: neither a success nor a failure
    late = Scoreboard(ScoringParams(rescue_timeout_s=20.0))
    drive(late, 0.0, 1.0)
    late.fault_injected(1.0, "autobot01", "stall")
    drive(late, 1.0, 12.0, fault="stall", speed=0.0)
    late.on_status(12.0, [status(distress_class=5, in_rescue=True)])
    drive(late, 12.0, 40.0, fsm_state="LANE_RECOVERY", in_lane=False, speed=0.0)
    assert late.records[0].result == "failed"


def test_a_hidden_bot_reported_out_of_sight_and_never_rescued_succeeds_once_it_drives_on():
    board = Scoreboard(ScoringParams(hide_watch_s=10.0, settle_s=5.0))
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "hide")
    board.on_truth(1.0, [truth(fault="hide")])
    board.on_status(6.5, [status(distress_class=7)])
    hide, = board.records
    assert hide.detected_class == 7 and hide.detection_delay == 5.5 and hide.class_correct
    board.on_truth(11.5, [truth(fault="hide", fsm_state="LANE_RECOVERY")])
    assert hide.revealed_at == 11.5 and board.to_clear() == [hide]
    board.on_status(12.0, [status()])
    for k in range(8):
        board.on_truth(12.5 + k, [truth(x=0.1 * k)])
    assert hide.result == "success"


def test_a_rescue_of_a_hidden_bot_fails_the_hide():
    board = Scoreboard()
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "hide")
    board.on_truth(1.0, [truth(fault="hide")])
    board.on_status(3.0, [status(distress_class=1, in_rescue=True)])
    assert board.records[0].result == "rescued_hidden"


def test_a_rescue_after_the_hidden_bot_was_shown_and_released_is_a_separate_incident():
    board = Scoreboard(ScoringParams(hide_watch_s=10.0))
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "hide")
    board.on_truth(1.0, [truth(fault="hide")])
    board.on_status(6.5, [status(distress_class=7)])
    board.on_truth(11.5, [truth(fault="hide")])
    board.on_status(12.0, [status()])              # released by the centre
    board.on_truth(13.0, [truth(fsm_state="INTERSECTION_COORDINATION", v=0.0)])
    board.on_status(45.0, [status(distress_class=3, in_rescue=True)])
    hide, = board.records
    assert hide.result == "no_action" and "separate incident" in hide.reason


def test_a_bot_waiting_long_at_a_stop_line_is_a_secondary_incident():
    board = Scoreboard()
    for t in range(12):
        board.on_truth(float(t), [truth("autobot01"), truth("autobot02")])
    board.on_truth(40.0, [truth("autobot01", fsm_state="INTERSECTION_COORDINATION", v=0.0),
                          truth("autobot02", fsm_state="INTERSECTION_COORDINATION", v=0.15)])
    events = board.on_status(40.0, [status("autobot01", 3, True), status("autobot02", 3, True)])
    assert [e.kind for e in events] == ["secondary", "false_alarm"]


def test_the_first_bot_of_a_crash_pair_held_for_its_partner_is_still_in_rescue():
    board = Scoreboard(ScoringParams(settle_s=5.0))
    board.on_truth(0.0, [truth("autobot01"), truth("autobot02", x=0.5)])
    board.fault_injected(0.0, "autobot01", "crash", other_bot="autobot02")
    board.on_truth(1.0, [truth("autobot01", fault="crash", in_collision=True),
                         truth("autobot02", x=0.5, fault="crash")])
    board.on_status(2.5, [status("autobot01", 8, True)])
    assert board.records[0].as_dict()["crashed_delay_s"] == 1.5
    held = SimpleNamespace(veh="autobot01", distress_class=8, in_rescue=False, held=True,
                           crash_partner="autobot02", rescue_failed=False)
    board.on_status(5.0, [held])
    for k in range(5):
        board.on_truth(6.0 + k, [truth("autobot01", fault="crash", fsm_state="LANE_RECOVERY")])
    first = board.records[0]
    assert first.open and first.rescue_ended_at is None


def test_crash_opens_a_record_for_each_bot():
    board = Scoreboard()
    board.on_truth(0.0, [truth("autobot01"), truth("autobot02", x=0.5)])
    events = board.fault_injected(0.0, "autobot01", "crash", other_bot="autobot02")
    assert [r.veh for r in board.records] == ["autobot01", "autobot02"]
    assert [r.other_bot for r in board.records] == ["autobot02", "autobot01"]
    assert len(events) == 2


def test_summary_groups_by_class_and_tile():
    board = Scoreboard()
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "stall")
    board.on_truth(1.0, [truth(fault="stall", tile_kind="curve_left")])
    rows = summary_rows(board.records)
    assert {(r["group"], r["name"]) for r in rows} == {("class", "STUCK_GENERAL"), ("tile", "curve"),
                                                       ("fault", "stall")}
    assert rows[0]["success_rate"] == 0.0 and rows[0]["median_rescue_time_s"] is None
    assert "STUCK_GENERAL" in summary_table(rows)


def test_fault_script_waits_for_the_situation_and_is_seeded():
    plan = [PlannedFault(at=5.0, kind="stall", tile="intersection"), PlannedFault(at=0.0, kind="turn_around")]
    assert plan[1].tile == "straight"
    bots = [truth("autobot01", tile_kind="curve_left"), truth("autobot02", x=1.0, tile_kind="straight"),
            truth("autobot03", x=2.0, tile_kind="4way")]
    script = FaultScript(plan, np.random.default_rng(0))
    assert [(p.kind, veh) for p, veh, _ in script.due(1.0, bots, lambda veh: True)] == \
        [("turn_around", "autobot02")]
    assert script.due(4.0, bots, lambda veh: True) == []
    assert [(p.kind, veh) for p, veh, _ in script.due(5.0, bots, lambda veh: veh != "autobot01")] == \
        [("stall", "autobot03")]
    assert script.done


def test_fault_script_gives_up_and_picks_crash_partners():
    script = FaultScript([PlannedFault(at=0.0, kind="stall", tile="curve", give_up_s=10.0),
                          PlannedFault(at=0.0, kind="crash")], np.random.default_rng(1))
    bots = [truth("autobot01", x=0.0), truth("autobot02", x=2.0), truth("autobot03", x=0.4)]
    chosen = script.due(0.0, bots, lambda veh: True)
    assert len(chosen) == 1 and chosen[0][0].kind == "crash"
    _, veh, other = chosen[0]
    assert other != veh and {veh, other} <= {"autobot01", "autobot02", "autobot03"}
    script.due(11.0, bots, lambda veh: True)
    assert script.done and [p.kind for p in script.skipped] == ["stall"]


def test_a_fault_after_armed_waits_until_the_armed_one_took_effect():
    """A bot stopped by a later fault must not block an armed bot's way to its crossing."""
    board = Scoreboard()
    bots = [truth("autobot01"), truth("autobot02", x=2.0)]
    board.on_truth(0.0, bots)
    board.fault_injected(0.0, "autobot01", "freeze_in_intersection")
    assert board.armed()
    script = FaultScript([PlannedFault(at=0.0, kind="stall", after_armed=True, give_up_s=30.0)],
                         np.random.default_rng(0))
    assert script.due(1.0, bots, board.healthy, board.armed()) == []
    board.on_truth(8.0, [truth("autobot01", fault="freeze_in_intersection", tile_kind="4way"), bots[1]])
    assert not board.armed()
    assert [(p.kind, veh) for p, veh, _ in script.due(8.0, bots, board.healthy, board.armed())] == \
        [("stall", "autobot02")]


def test_a_fault_is_not_placed_beside_a_bot_in_a_fault_or_rescue():
    """Held-out demo seed 22: a stall placed 0.1 m from a crash-pair member backing out of its
    rescue was classified CRASHED with the pair; a bot that far from the tangle waits."""
    stall = PlannedFault(at=0.0, kind="stall", give_up_s=30.0)
    beside = [truth("autobot01"), truth("autobot02", x=0.3)]
    script = FaultScript([stall], np.random.default_rng(0))
    assert script.due(1.0, beside, lambda veh: veh != "autobot01") == []
    apart = [truth("autobot01"), truth("autobot02", x=0.8)]
    assert [veh for _, veh, _ in script.due(2.0, apart, lambda veh: veh != "autobot01")] == ["autobot02"]


def test_faults_after_armed_are_placed_one_per_call():
    bots = [truth("autobot01"), truth("autobot02", x=2.0)]
    script = FaultScript([PlannedFault(at=0.0, kind="stall", after_armed=True),
                          PlannedFault(at=0.0, kind="hide", after_armed=True)], np.random.default_rng(0))
    assert len(script.due(0.0, bots, lambda veh: True)) == 1
    assert all(p.after_armed for p in demo_plan(150.0))


def test_fault_plans_are_validated():
    with pytest.raises(ValueError, match="unknown fault kind"):
        PlannedFault(at=0.0, kind="explode")
    with pytest.raises(ValueError, match="needs 'at' and 'kind'"):
        PlannedFault.from_dict({"kind": "stall"})
    assert not suits("hold_at_stop_line", "any", truth(tile_kind="4way"))
    assert not suits("stall", "any", truth(v=0.0))        # queued behind another bot
    kinds = [p.kind for p in demo_plan(300.0)]
    assert sorted(kinds) == sorted(["off_road", "stall", "turn_around", "hold_at_stop_line",
                                    "freeze_in_intersection", "crash", "hide"])


def test_a_failed_fault_with_retries_is_planned_again_at_once():
    planned = PlannedFault(at=5.0, kind="off_road", tile="straight", retries=1)
    script = FaultScript([], np.random.default_rng(0))
    assert script.retry(planned, elapsed=40.0)
    again, = script.pending
    assert (again.at, again.kind, again.tile, again.retries) == (40.0, "off_road", "straight", 0)
    assert not script.retry(again, elapsed=80.0)


def test_a_stop_line_after_the_hand_back_does_not_break_the_good_stretch():
    board = Scoreboard()
    drive(board, 0.0, 2.0)
    board.fault_injected(2.0, "autobot01", "stall")
    drive(board, 2.0, 14.0, fault="stall", speed=0.0)
    board.on_status(14.0, [status(distress_class=5, in_rescue=True)])
    board.on_status(18.0, [status()])
    drive(board, 18.0, 21.0)
    drive(board, 21.0, 25.0, fsm_state="INTERSECTION_COORDINATION")
    drive(board, 25.0, 28.5)
    record, = board.records
    assert record.result == "success" and record.rescue_time == pytest.approx(4.0, abs=0.11)


def test_a_bot_handed_back_at_its_stop_line_is_back_from_the_hand_back():
    """The coordinator's wait and the crossing after it are traffic, not rescue time."""
    board = Scoreboard()
    drive(board, 0.0, 2.0)
    board.fault_injected(2.0, "autobot01", "hold_at_stop_line")
    drive(board, 2.0, 34.0, fault="hold_at_stop_line", fsm_state="INTERSECTION_COORDINATION", speed=0.0)
    board.on_status(34.0, [status(distress_class=3, in_rescue=True)])
    drive(board, 34.0, 34.2, fsm_state="LANE_RECOVERY", speed=0.0)
    board.on_status(34.2, [status()])
    drive(board, 34.2, 39.0, fsm_state="INTERSECTION_COORDINATION", speed=0.0)    # waits again
    drive(board, 39.0, 43.0, fsm_state="INTERSECTION_CONTROL")
    drive(board, 43.0, 45.0)
    record, = board.records
    assert record.result == "success" and record.rescue_time == pytest.approx(0.2, abs=0.11)


def test_a_bot_standing_after_the_hand_back_is_not_back_until_it_drives_on():
    board = Scoreboard()
    drive(board, 0.0, 2.0)
    board.fault_injected(2.0, "autobot01", "stall")
    drive(board, 2.0, 14.0, fault="stall", speed=0.0)
    board.on_status(14.0, [status(distress_class=5, in_rescue=True)])
    board.on_status(18.0, [status()])
    drive(board, 18.0, 30.0, speed=0.0)            # 12 s in lane following without moving
    drive(board, 30.0, 40.0)
    record, = board.records
    assert record.result == "success" and record.rescue_time == pytest.approx(14.0, abs=0.11)


def test_a_rescue_that_never_gets_the_bot_back_fails_at_the_timeout():
    board = Scoreboard(ScoringParams(rescue_timeout_s=20.0))
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "off_road")
    drive(board, 1.0, 2.0, fault="off_road", on_road=False, in_lane=False)
    board.on_status(2.0, [status(distress_class=1, in_rescue=True)])
    drive(board, 2.0, 23.0, fault="off_road", on_road=False, in_lane=False, fsm_state="LANE_RECOVERY")
    record, = board.records
    assert record.result == "failed" and "within 20 s" in record.reason


def test_a_stalled_bot_hit_by_another_before_the_detection_is_expected_crashed():
    """The truth decides the class: a stalled bot rear-ended by a healthy one is a crash."""
    board = Scoreboard()
    drive(board, 0.0, 5.0)
    board.fault_injected(5.0, "autobot01", "stall")
    drive(board, 5.0, 8.0, fault="stall", speed=0.0)
    events = drive(board, 8.0, 9.0, fault="stall", speed=0.0, in_collision=True)
    assert [e.kind for e in events] == ["hit"]
    board.on_status(9.5, [status(distress_class=8, in_rescue=True)])
    assert board.records[0].class_correct


def test_a_demo_fault_is_not_placed_once_it_could_not_be_scored_before_the_end():
    """At 150 s the freeze (up to 36 s to its crossing, 31 s to its detection, rescue, 10 s of
    driving) placed at 83 s was still in rescue when the run ended: from 75 s on it is skipped."""
    freeze = next(p for p in demo_plan(150.0) if p.kind == "freeze_in_intersection")
    assert freeze.deadline == 75.0 and freeze.at < freeze.deadline
    script = FaultScript([freeze], np.random.default_rng(0))
    assert script.due(76.0, [truth()], lambda veh: True) == []
    assert script.skipped == [freeze]
    on_time = FaultScript([next(p for p in demo_plan(150.0) if p.kind == "freeze_in_intersection")],
                          np.random.default_rng(0))
    assert [veh for _, veh, _ in on_time.due(74.0, [truth()], lambda veh: True)] == ["autobot01"]
    for planned in demo_plan(300.0):
        assert planned.at < planned.deadline <= 300.0 - 45.0


def test_the_demo_cap_gives_its_faults_time_not_a_later_schedule():
    """The cap of a run is not its schedule: at the demo's cap the faults start as at 150 s (a
    run ends once they are scored) and only wait longer for a free bot."""
    assert [p.at for p in demo_plan(DEMO_DURATION_S)] == [p.at for p in demo_plan(150.0)]
    assert [p.at for p in demo_plan(60.0)] == pytest.approx([5.0 + k * 30.0 / 7 for k in range(7)])
    assert demo_plan() == demo_plan(DEMO_DURATION_S)


def test_a_demo_fault_waits_for_a_free_bot_until_its_deadline():
    """Seed 21: every bot in or queued behind another fault until the hide's time ran out. A
    demo fault is given up on only at its deadline (the cap minus its SCORED_WITHIN_S)."""
    bots = [truth("autobot01"), truth("autobot02", x=0.5)]
    for planned in demo_plan(DEMO_DURATION_S):
        script = FaultScript([planned], np.random.default_rng(0))
        for now in np.arange(planned.at, planned.deadline - 1.0, 5.0):
            assert script.due(now, bots, lambda veh: False) == [], planned.kind      # every bot busy
        assert [p.kind for p, _, _ in script.due(planned.deadline - 1.0, bots, lambda veh: True)] == \
            [planned.kind]
        assert planned.deadline >= DEMO_DURATION_S - 75.0


def test_a_retry_keeps_the_deadline():
    hold = next(p for p in demo_plan(150.0) if p.kind == "hold_at_stop_line")
    assert hold.retries == 1
    script = FaultScript([], np.random.default_rng(0))
    assert not script.retry(hold, elapsed=hold.deadline + 1.0)
    assert script.retry(hold, elapsed=hold.deadline - 10.0)
    assert script.pending[0].deadline == hold.deadline
    assert PlannedFault.from_dict({"at": 1, "kind": "stall", "deadline": 50}).deadline == 50.0


def test_an_armed_fault_whose_bot_the_centre_rescues_first_is_disarmed_at_once():
    """Seed 23: the armed bot and another, standing at a crossing, were seen CRASHED and rescued;
    the simulator dropped the armed freeze on LANE_RECOVERY while the referee waited 60 s for its
    effect, and every later fault behind it."""
    board = Scoreboard()
    drive(board, 0.0, 1.0)
    board.fault_injected(1.0, "autobot01", "freeze_in_intersection")
    drive(board, 1.0, 5.0, speed=0.0)
    assert board.armed()
    board.on_status(5.0, [status(distress_class=8, in_rescue=True)])
    record, = board.records
    assert record.result == "not_in_effect" and "rescued the bot (CRASHED)" in record.reason
    assert not board.armed() and record in board.to_clear()


def test_a_faulted_bot_brushed_by_a_passing_one_keeps_its_own_class():
    """Seed 22: a crash pair under rescue brushed the stalled bot and drove on; the centre said
    STUCK_GENERAL, right for a stalled bot with nobody touching it."""
    board = Scoreboard()
    drive(board, 0.0, 5.0)
    board.fault_injected(5.0, "autobot01", "stall")
    drive(board, 5.0, 6.0, fault="stall", speed=0.0, in_collision=True)
    assert board.records[0].expected == 8
    events = drive(board, 6.0, 15.0, fault="stall", speed=0.0)
    assert [e.text for e in events if e.kind == "hit"] == ["contact over before the detection: expect "
                                                           "STUCK_GENERAL again"]
    board.on_status(16.0, [status(distress_class=5, in_rescue=True)])
    assert board.records[0].class_correct


def test_an_alarm_as_a_bot_starts_after_a_long_wait_is_no_false_alarm():
    """Seed 34: 30 s at its stop line while a frozen bot held the crossing, the bot was
    STUCK_AT_INTERSECTION by the centre just as it started to cross (0.07 m/s)."""
    board = Scoreboard()
    drive(board, 0.0, 35.0, speed=0.0, v=0.0, fsm_state="INTERSECTION_COORDINATION")
    drive(board, 35.0, 35.6, speed=0.07, v=0.07, fsm_state="INTERSECTION_CONTROL")
    events = board.on_status(35.6, [status(distress_class=3)])
    assert [e.kind for e in events] == ["secondary"] and board.false_alarms == []
    short = Scoreboard()        # a normal 3 s wait at the line: the same alarm is a false one
    drive(short, 0.0, 20.0)
    drive(short, 20.0, 23.0, speed=0.0, v=0.0, fsm_state="INTERSECTION_COORDINATION")
    drive(short, 23.0, 23.6, speed=0.07, v=0.07, fsm_state="INTERSECTION_CONTROL")
    assert [e.kind for e in short.on_status(23.6, [status(distress_class=3)])] == ["false_alarm"]


def test_a_faulted_bot_stopped_by_a_yield_before_any_alarm_is_handled_by_that_stop():
    """A crash fault's bot driving in its lane at its partner under rescue is held by the centre's
    yield (the fault ends with the stop) and released when that rescue is over: the stop was the
    centre's handling, scored like a rescue (detected as NORMAL_OPERATION, so class not correct)."""
    board = Scoreboard()
    drive(board, 0.0, 2.0)
    board.fault_injected(2.0, "autobot01", "crash", "autobot02")
    drive(board, 2.0, 3.0, fault="crash")
    board.on_status(3.0, [SimpleNamespace(veh="autobot01", distress_class=0, in_rescue=False, held=True)])
    for t in np.arange(3.0, 6.0, 0.1):
        board.on_truth(t, [truth(x=0.6, fsm_state="LANE_RECOVERY", fault="crash", v=0.0)])
    board.on_status(6.0, [status()])
    drive(board, 6.0, 18.0)
    record = board.records[0]
    assert record.result == "success", record.reason
    assert record.detected_at == 3.0 and not record.class_correct
    assert board.false_alarms == []


def test_a_bot_detected_and_found_normal_again_before_its_rescue_began_is_judged_from_its_release():
    """Held beside a rescue nearby (waiting, OUT_OF_LANE) and back in its lane by itself before its
    own rescue began (robotarium1 seed 5007): it drives on normally from its release, a success;
    it was scored failed after rescue_timeout_s (no rescue end was ever seen)."""
    board = Scoreboard()
    drive(board, 0.0, 2.0)
    board.fault_injected(2.0, "autobot01", "crash", "autobot02")
    drive(board, 2.0, 3.0, fault="crash")
    board.on_status(3.0, [status(distress_class=1)])          # OUT_OF_LANE, waiting: no rescue
    for t in np.arange(3.0, 5.0, 0.1):
        board.on_truth(t, [truth(x=0.6, fsm_state="LANE_RECOVERY", fault="crash", v=0.0)])
    board.on_status(5.0, [status()])                           # normal again: released
    drive(board, 5.0, 17.0)
    record = board.records[0]
    assert record.result == "success", record.reason
    assert record.rescue_time == pytest.approx(2.0, abs=0.11)
