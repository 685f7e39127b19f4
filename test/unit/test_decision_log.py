"""Reading the server's decisions from recorded messages and judging whether a replay
made the same ones (decision_log, no ROS); and the topic groups of record_topics."""
import pathlib
import re
from types import SimpleNamespace

import pytest
import yaml

from city_rescue.monitoring import decision_log as dl
from city_rescue.monitoring.record_topics import STAGES, TopicConfigError, load_topic_config, \
    parse_topic_config

REPO = pathlib.Path(__file__).resolve().parents[2]


def bool_msg(value):
    return SimpleNamespace(data=value)


def cmd(v, omega):
    return SimpleNamespace(v=v, omega=omega)


def test_decision_topics_are_recognised_with_their_bot():
    assert dl.topic_kind("/autobot05/recovery_mode") == ("autobot05", dl.RECOVERY_MODE)
    assert dl.topic_kind("/autobot26/distress_classification") == ("autobot26", dl.DISTRESS)
    assert dl.topic_kind("/autobot05/lane_recovery_node/car_cmd") == ("autobot05", dl.COMMAND)
    assert dl.topic_kind("/rescue/rescue_agents/autobot05/rescueDone") == \
        ("autobot05", dl.RESCUE_DONE)
    assert dl.topic_kind("/rescue/rescue_agents/autobot05/rescueStopped") == \
        ("autobot05", dl.RESCUE_STOPPED)
    assert dl.topic_kind("/autobot05/lane_controller_node/car_cmd") is None
    assert dl.topic_kind("/simple_loc_bots") is None


def test_messages_become_decisions_and_bad_values_are_dropped():
    assert dl.decision_from_message("/autobot05/distress_classification", 3.0,
                                    SimpleNamespace(data="1")) == \
        dl.Decision(3.0, "autobot05", dl.DISTRESS, 1)
    assert dl.decision_from_message("/autobot05/lane_recovery_node/car_cmd", 4.0,
                                    cmd(-0.3, 1.23456)).value == (-0.3, 1.2346)
    assert dl.decision_from_message("/autobot05/distress_classification", 3.0,
                                    SimpleNamespace(data="help")) is None
    assert dl.decision_from_message("/autobot05/lane_recovery_node/car_cmd", 3.0,
                                    cmd(float("nan"), 0.0)) is None
    assert dl.decision_from_message("/rosout", 3.0, bool_msg(True)) is None


def rescue(t0, veh="autobot05", distress=1, omegas=(1.0, 0.5, 0.2), outcome=dl.RESCUE_DONE,
           cycle=1.3):
    """The decisions of one 2019-style rescue starting at t0."""
    decisions = [dl.Decision(t0 - 0.001, veh, dl.COMMAND, (0.0, 0.0)),
                 dl.Decision(t0, veh, dl.DISTRESS, distress),
                 dl.Decision(t0, veh, dl.RECOVERY_MODE, True)]
    t = t0
    for omega in omegas:
        decisions.append(dl.Decision(t, veh, dl.COMMAND, (-0.3, omega)))
        decisions.append(dl.Decision(t + 0.3, veh, dl.COMMAND, (0.0, 0.0)))
        t += cycle
    decisions.append(dl.Decision(t, veh, outcome, True))
    decisions.append(dl.Decision(t, veh, dl.RECOVERY_MODE, False))
    return decisions


def shifted(decisions, dt, domega=0.0):
    return [dl.Decision(d.time + dt, d.veh, d.kind,
                        (d.value[0], d.value[1] + domega) if d.kind == dl.COMMAND
                        and d.value != (0.0, 0.0) else d.value)
            for d in decisions]


def test_decisions_group_into_rescues_with_their_commands():
    (first, second), before = dl.rescues(rescue(10.0) + rescue(40.0, distress=5, omegas=(0.1,)),
                                         "autobot05")
    assert before == []
    assert (first.distress, first.triggered, first.outcome, len(first.drive), first.stops) == \
        (1, True, dl.RESCUE_DONE, 3, 4)     # the centre's stop at the start counts
    assert first.outcome_time == pytest.approx(10.0 + 3 * 1.3)
    assert (second.distress, len(second.drive)) == (5, 1)


def test_the_same_decisions_a_little_late_agree():
    recorded = rescue(10.0) + rescue(40.0, distress=5)
    comparison = dl.compare(recorded, shifted(recorded, 0.2, domega=0.1))
    assert comparison.same, comparison.problems
    assert [note for *_, note in comparison.rows] == ["ok", "ok"]


def test_timer_drift_over_a_long_rescue_is_tolerated_but_a_late_outcome_is_not():
    recorded = rescue(10.0, omegas=(0.5,) * 40, cycle=1.30)
    drifting = rescue(10.0, omegas=(0.5,) * 40, cycle=1.33)    # 1.2 s later after 40 cycles
    assert dl.compare(recorded, drifting).same
    late = rescue(10.0, omegas=(0.5,) * 45, cycle=1.30)          # 6.5 s later
    problems = dl.compare(recorded, late).problems
    assert any("outcome 52.00 s after the start recorded, 58.50 s replayed" in p for p in problems)


def test_another_distress_class_is_a_difference():
    comparison = dl.compare(rescue(10.0, distress=1), rescue(10.0, distress=2))
    assert comparison.problems == [
        "autobot05 rescue at 10.00 s: class OUT_OF_LANE recorded, WRONG_HEADING replayed"]


def test_a_rescue_starting_later_than_the_event_tolerance_is_a_difference():
    tolerances = dl.Tolerances(event_time=1.0)
    assert dl.compare(rescue(10.0), shifted(rescue(10.0), 0.9), tolerances).same
    late = dl.compare(rescue(10.0), shifted(rescue(10.0), 1.5), tolerances).problems
    assert any("not made by the replayed server" in p for p in late)
    assert any("not in the recording" in p for p in late)


def test_another_outcome_is_a_difference():
    problems = dl.compare(rescue(10.0), rescue(10.0, outcome=dl.RESCUE_STOPPED)).problems
    assert "outcome rescue_done recorded, rescue_stopped replayed" in problems[0]


def test_commands_steering_the_other_way_are_a_difference():
    comparison = dl.compare(rescue(10.0, omegas=(1.0, 1.0, 1.0)),
                            rescue(10.0, omegas=(-1.0, -1.0, -1.0)))
    assert comparison.problems == [
        "autobot05 rescue at 10.00 s: 0 of 3 driving commands agree with the replayed one of "
        "the same rank (0.05 m/s, 1.00 rad/s + 25%; need 80%)"]


def test_omega_tolerance_grows_with_the_command():
    recorded = rescue(10.0, omegas=(-18.0, 5.0, 0.2))
    assert dl.compare(recorded, rescue(10.0, omegas=(-13.0, 6.5, 1.0))).same
    assert not dl.compare(recorded, rescue(10.0, omegas=(-12.0, 7.5, 1.5))).same


def test_a_much_longer_rescue_is_a_difference_in_command_counts():
    recorded = rescue(10.0, omegas=(0.5,) * 4)

    def count_problems(other):
        return [p for p in dl.compare(recorded, other).problems if "commands recorded," in p]

    assert count_problems(rescue(10.0, omegas=(0.5,) * 12)) == [
        "autobot05 rescue at 10.00 s: 4 driving commands recorded, 12 replayed (tolerance 2)",
        "autobot05 rescue at 10.00 s: 5 stop commands recorded, 13 replayed (tolerance 2)"]
    # within the count tolerance (max(2, 25 %)) one command more is fine
    assert count_problems(rescue(10.0, omegas=(0.5,) * 5)) == []


def test_bots_are_compared_separately():
    recorded = rescue(10.0, veh="autobot01") + rescue(10.0, veh="autobot02", distress=3)
    replayed = rescue(10.0, veh="autobot01") + rescue(10.0, veh="autobot02", distress=4)
    problems = dl.compare(recorded, replayed).problems
    assert problems and all(p.startswith("autobot02") for p in problems)


def test_format_lists_both_sides_and_the_verdict():
    recorded = rescue(110.0)
    text = dl.format_comparison(dl.compare(recorded, shifted(recorded, 0.1)), start_time=100.0)
    assert "10.00 s OUT_OF_LANE, done at 13.90 s, 3+4 cmds" in text
    assert "10.10 s OUT_OF_LANE, done at 14.00 s, 3+4 cmds" in text
    assert text.splitlines()[-1] == "replay: SAME decisions within tolerances"
    text = dl.format_comparison(dl.compare(recorded, []))
    assert "DIFFERENT" in text and "MISSING in replay" in text


def test_tolerances_come_from_the_config_file_and_bad_entries_are_named():
    with open(REPO / "config" / "replay_tolerances.yaml") as stream:
        tolerances = dl.Tolerances.from_dict(yaml.safe_load(stream))
    assert tolerances == dl.Tolerances()      # the file documents the defaults
    assert isinstance(tolerances.command_count_abs, int)
    with pytest.raises(ValueError, match="event_tme"):
        dl.Tolerances.from_dict({"event_tme": 1.0})
    with pytest.raises(ValueError, match="command_v"):
        dl.Tolerances.from_dict({"command_v": -1})


def test_the_full_stage_compares_the_decisions_not_the_commands():
    with open(REPO / "config" / "replay_tolerances_full.yaml") as stream:
        decisions_only = dl.Tolerances.from_dict(yaml.safe_load(stream))
    assert not decisions_only.commands
    recorded = rescue(10.0, omegas=(1.0,) * 4)
    other_commands = rescue(10.0, omegas=(-1.0, -1.0, -1.0, -1.0), cycle=1.25)   # same end, other commands
    assert not dl.compare(recorded, other_commands).same
    assert dl.compare(recorded, other_commands, decisions_only).same
    # the decisions still count: another class, or an outcome later than the tolerance
    assert not dl.compare(recorded, rescue(10.0, distress=2), decisions_only).same
    assert not dl.compare(recorded, shifted(recorded, 2.5), decisions_only).same
    with pytest.raises(ValueError, match="commands must be true or false"):
        dl.Tolerances.from_dict({"commands": 1})


def test_record_topics_cover_the_server_contract():
    topics = load_topic_config(REPO / "config" / "record_topics.yaml")
    lab = ["/poses_acquisition/poses", "/watchtower101/apriltag_detector_node/detections",
           "/watchtower05/apriltag_detector_node/detections", "/cslam_markers",
           "/autobot26/fsm_mode", "/simple_loc_bots", "/autobot26/recovery_mode",
           "/autobot26/distress_classification", "/autobot26/lane_recovery_node/car_cmd",
           "/rescue/rescue_agents/autobot26/rescueDone",
           "/rescue/rescue_agents/autobot26/rescueStopped", "/rescue/status",
           "/autobot26/lane_controller_node/car_cmd", "/sim/ground_truth", "/rosout"]
    assert topics.select(lab, STAGES["full"]) == sorted(
        lab[:5])
    assert topics.select(lab, STAGES["center"]) == ["/autobot26/fsm_mode", "/simple_loc_bots"]
    decisions = topics.select(lab, ["decisions"])
    assert all(dl.topic_kind(t) for t in decisions) and len(decisions) == 5
    regex = re.compile(topics.record_regex())
    recorded = [t for t in lab if regex.match(t)]
    assert "/sim/ground_truth" not in recorded and "/rosout" not in recorded
    assert "/autobot26/lane_controller_node/car_cmd" not in recorded
    assert len(recorded) == 12


def test_a_bad_topic_file_is_refused_with_the_group_named():
    with pytest.raises(TopicConfigError, match="outputs"):
        parse_topic_config({"outputs": ["/x"]}, "t.yaml")
    with pytest.raises(TopicConfigError, match="decisions: bad expression"):
        parse_topic_config({"decisions": ["/x(["]}, "t.yaml")


def test_a_rescue_under_way_when_the_recording_began_is_found_by_its_old_stamp():
    triggers = {"autobot01": [(100.0, 95.0, True), (104.0, 104.0, False), (120.0, 120.0, True)],
                "autobot02": [(110.0, 110.0, True), (115.0, 115.0, False)],      # started after 100
                "autobot03": [(100.0, 96.0, True)]}                               # never released
    assert dl.rescues_under_way(triggers, start_time=100.0, end_time=130.0) == \
        {"autobot01": 104.0, "autobot03": 130.0}
    decisions = [dl.Decision(100.0, "autobot01", dl.DISTRESS, 1), dl.Decision(104.5, "autobot01", dl.COMMAND,
                                                                              (0.0, 0.0)),
                 dl.Decision(106.0, "autobot01", dl.COMMAND, (0.1, 0.0)),
                 dl.Decision(101.0, "autobot02", dl.COMMAND, (0.1, 0.0))]
    kept = dl.without_rescues_under_way(decisions, {"autobot01": 104.0}, slack=1.0)
    assert kept == decisions[2:]


def test_problems_give_times_from_the_start_of_the_recording_like_the_table():
    comparison = dl.compare(rescue(110.0, distress=1), [], origin=100.0)
    assert "rescue at 10.00 s not made" in comparison.problems[0]
    assert "10.00 s OUT_OF_LANE" in dl.format_comparison(comparison, 100.0)
