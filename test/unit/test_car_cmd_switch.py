"""car_cmd_switch routing and the City Rescue safety rules (a silent rescue server or an
unknown state must leave the bot stopped, not driving on its last command)."""
import os

import pytest
import yaml

from city_rescue.duckiebot.car_cmd_switch import CarCmdSwitch, SwitchConfigError, parse_config

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "car_cmd_switch.yaml")


def params():
    with open(CONFIG) as stream:
        return yaml.safe_load(stream)


@pytest.fixture
def switch():
    return CarCmdSwitch(parse_config(params()))


@pytest.mark.parametrize("state,source", [
    ("LANE_FOLLOWING", "lane"), ("INTERSECTION_CONTROL", "lane"), ("INTERSECTION_COORDINATION", "stop"),
    ("NORMAL_JOYSTICK_CONTROL", "joystick"), ("LANE_RECOVERY", "recovery")])
def test_each_state_forwards_only_its_source(switch, state, source):
    switch.on_mode(state, now=0.0)
    forwarded = [name for name in ["lane", "joystick", "stop", "recovery"] if switch.on_command(name, now=0.1)]
    assert forwarded == [source]


def test_joystick_is_selected_before_any_mode(switch):
    assert switch.on_command("joystick", 0.0) and not switch.on_command("lane", 0.0)


def test_selecting_stop_publishes_one_zero(switch):
    switch.on_mode("LANE_FOLLOWING", 0.0)
    assert switch.on_mode("INTERSECTION_COORDINATION", 1.0).publish_zero
    assert not switch.on_mode("INTERSECTION_COORDINATION", 1.1).publish_zero


def test_entering_lane_recovery_publishes_one_zero(switch):
    switch.on_mode("LANE_FOLLOWING", 0.0)
    assert switch.on_mode("LANE_RECOVERY", 1.0).publish_zero
    assert not switch.on_mode("LANE_RECOVERY", 1.2).publish_zero


def test_upstream_behaviour_without_the_entry_stop():
    switch = CarCmdSwitch(parse_config(params()), stop_on_recovery_entry=False)
    assert not switch.on_mode("LANE_RECOVERY", 1.0).publish_zero


def test_silent_recovery_source_gives_zero_once_per_timeout(switch):
    switch.on_mode("LANE_RECOVERY", 0.0)
    switch.on_command("recovery", 1.0)
    assert not switch.watchdog(1.4)
    assert switch.watchdog(1.5)
    assert not switch.watchdog(1.6)
    assert switch.watchdog(2.0)
    switch.on_command("recovery", 2.1)
    assert not switch.watchdog(2.5)


def test_watchdog_is_quiet_outside_lane_recovery_and_when_disabled(switch):
    switch.on_mode("LANE_FOLLOWING", 0.0)
    assert not switch.watchdog(10.0)
    disabled = CarCmdSwitch(parse_config(params()), recovery_timeout=0.0)
    disabled.on_mode("LANE_RECOVERY", 0.0)
    assert not disabled.watchdog(10.0)


def test_unmapped_state_warns_and_stops_once(switch):
    switch.on_mode("LANE_FOLLOWING", 0.0)
    result = switch.on_mode("PARKING", 1.0)
    assert result.publish_zero and "PARKING" in result.warning
    assert not switch.on_mode("PARKING", 1.1).publish_zero
    assert not any(switch.on_command(name, 1.2) for name in ["lane", "joystick", "stop", "recovery"])


@pytest.mark.parametrize("mutate,problem", [
    (lambda p: p.pop("mode_topic"), "missing 'mode_topic'"),
    (lambda p: p["mappings"].update(LANE_RECOVERY="rescue"), "undeclared source 'rescue'"),
    (lambda p: p["source_topics"].pop("joystick") and p["mappings"].pop("NORMAL_JOYSTICK_CONTROL"),
     "initial source 'joystick'"),
    (lambda p: p["source_topics"].update(lane=""), "source_topics.lane must be a topic name"),
])
def test_bad_config_is_refused_naming_the_problem(mutate, problem):
    bad = params()
    mutate(bad)
    with pytest.raises(SwitchConfigError, match=problem):
        parse_config(bad, "car_cmd_switch.yaml")


def test_watchdog_tells_whether_its_zero_interrupted_a_moving_command(switch):
    # The rescue agent's own 1 s pauses follow a stop command: the zero that the watchdog
    # then sends is routine; only a silence after a moving command is worth a warning.
    switch.on_mode("LANE_RECOVERY", 0.0)
    switch.on_command("recovery", 1.0, moving=True)
    assert switch.watchdog(1.5) and switch.watchdog_stopped_motion
    assert switch.watchdog(2.0) and not switch.watchdog_stopped_motion
    switch.on_command("recovery", 2.1, moving=False)
    assert switch.watchdog(2.6) and not switch.watchdog_stopped_motion
