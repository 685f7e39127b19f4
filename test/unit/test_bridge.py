"""Bridge core: the allow-list of config/bridge.yaml, re-labelling, the lab master address,
the socket frames and the lost-link rule that keeps a rescued bot stopped."""
import os

import pytest
import yaml

from city_rescue.duckiebot.bridge import (DATA, READY, TO_BOT, TO_LAB, BridgeConfigError, FrameDecoder, LinkWatchdog,
                                encode_frame, lab_master_uri, parse_config, relabel)

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "bridge.yaml")


def params():
    with open(CONFIG) as stream:
        return yaml.safe_load(stream)


def test_shipped_allow_list_is_the_2019_one():
    config = parse_config(params())
    crossing = {(rule.direction, rule.source, rule.target) for rule in config.rules}
    assert crossing == {
        (TO_BOT, "recovery_mode", "recovery_mode"),
        (TO_BOT, "lane_recovery_node/car_cmd", "lane_recovery_node/car_cmd"),
        (TO_BOT, "toggleEmergencyStop", "toggleEmergencyStop"),
        (TO_LAB, "fsm_node/mode", "fsm_mode"),
        (TO_LAB, "wheels_driver_node/wheels_cmd", "wheels_driver_node/wheels_cmd_decalibrated")}
    assert [rule.latch for rule in config.rules if rule.target == "fsm_mode"] == [True]


def test_types_are_relabelled_per_side_and_standard_types_kept():
    config = parse_config(params())
    by_target = {rule.target: rule for rule in config.rules}
    assert by_target["recovery_mode"].type_on("duckietown_msgs") == "duckietown_msgs/BoolStamped"
    assert by_target["recovery_mode"].type_on("city_rescue") == "city_rescue/BoolStamped"
    assert by_target["toggleEmergencyStop"].type_on("duckietown_msgs") == "std_msgs/Bool"
    assert relabel("duckietown_msgs/FSMState", "city_rescue") == "city_rescue/FSMState"
    assert relabel("city_rescue/BotStatus", "duckietown_msgs") == "city_rescue/BotStatus"
    assert relabel("std_msgs/Bool", "duckietown_msgs") == "std_msgs/Bool"


@pytest.mark.parametrize("mutate,problem", [
    (lambda p: p.update(to_bot=[], to_lab=[]), "allow-list"),
    (lambda p: p["to_bot"].append({"topic": "cmd"}), "needs 'topic' and 'msg'"),
    (lambda p: p["to_bot"].append({"topic": "x", "msg": "Twist"}), "neither a Duckietown message"),
    (lambda p: p["to_lab"].append({"topic": "other", "as": "fsm_mode", "msg": "FSMState"}), "fsm_mode twice"),
    (lambda p: p.update(bot_msg_package="dt_msgs"), "bot_msg_package"),
    (lambda p: p.update(stop_topic="recovery_mode"), "stop_topic"),
    (lambda p: p.update(link_check_period=0), "link_check_period"),
    (lambda p: p["to_bot"][0].update(latched=True), "unknown keys"),
])
def test_bad_config_is_refused_naming_the_problem(mutate, problem):
    bad = params()
    mutate(bad)
    with pytest.raises(BridgeConfigError, match=problem):
        parse_config(bad, "bridge.yaml")


def test_lab_master_from_param_then_environment():
    assert lab_master_uri("http://lab:11311", {"LAB_ROS_MASTER_IP": "10.0.0.1"}) == "http://lab:11311"
    assert lab_master_uri("", {"LAB_ROS_MASTER_IP": "10.0.0.1"}) == "http://10.0.0.1:11311"
    assert lab_master_uri("", {"LAB_ROS_MASTER_IP": "10.0.0.1:11312"}) == "http://10.0.0.1:11312"
    with pytest.raises(BridgeConfigError, match="LAB_ROS_MASTER_IP"):
        lab_master_uri("", {})


def test_frames_survive_arbitrary_read_sizes():
    stream = encode_frame(READY, 0) + encode_frame(DATA, 3, b"\x00\x01payload") + encode_frame(DATA, 1, b"")
    decoder = FrameDecoder()
    frames = []
    for start in range(0, len(stream), 3):
        frames += decoder.feed(stream[start:start + 3])
    assert frames == [(READY, 0, b""), (DATA, 3, b"\x00\x01payload"), (DATA, 1, b"")]


def test_lost_link_fires_once_and_holds_a_rescued_bot_stopped():
    link = LinkWatchdog()
    assert link.hold_stop("LANE_RECOVERY")          # never linked yet: no rescue commands can come
    assert link.on_probe(True, False) is None        # lab side still starting
    assert link.on_probe(True, True) == "restored"
    assert not link.hold_stop("LANE_RECOVERY")
    assert link.on_probe(False, True) == "lost"
    assert link.on_probe(False, False) is None
    assert link.hold_stop("LANE_RECOVERY") and not link.hold_stop("LANE_FOLLOWING")
    assert link.on_probe(True, True) == "restored"


def test_a_moving_command_nobody_follows_asks_for_one_zero():
    link = LinkWatchdog(command_timeout=0.4)
    link.on_command(10.0, moving=True)
    assert not link.command_stale(10.39)
    assert link.command_stale(10.4)
    assert not link.command_stale(11.0)              # one zero per silence
    link.on_command(12.0, moving=False)              # a stop needs no follow-up
    assert not link.command_stale(13.0)
