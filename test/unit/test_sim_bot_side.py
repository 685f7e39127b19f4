"""The in-process bot side (city_sim bot_side:=in_process) routes like the real bot-side nodes:
FSM events pick the car_cmd source, LANE_RECOVERY stops the bot and takes the rescue's commands,
a silent rescue is stopped by the watchdog, the lane controller drives again afterwards."""
import os

import pytest
import yaml

from city_rescue.duckiebot import car_cmd_switch, fsm
from city_rescue.duckiebot.kinematics import KinematicsParams, inverse
from city_rescue.sim.bot_side import InProcessBotSide

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config")


def load(path):
    with open(os.path.join(CONFIG, path)) as stream:
        return yaml.safe_load(stream)


@pytest.fixture
def side():
    fsm_data = load("fsm/indefinite_navigation_recovery.yaml")
    switch_data = load("car_cmd_switch.yaml")
    fsm_config = fsm.parse_config({k: fsm_data[k] for k in ("initial_state", "events", "nodes",
                                                            "global_transitions", "states") if k in fsm_data})
    switch_config = car_cmd_switch.parse_config({k: switch_data[k] for k in ("mode_topic", "source_topics",
                                                                             "mappings")})
    bot = InProcessBotSide(fsm_config, switch_config, KinematicsParams(), recovery_timeout=0.5)
    bot.start(0.0)
    bot.set_state("LANE_FOLLOWING", 0.0)
    return bot


def test_the_lane_controller_drives_in_lane_following_and_the_rescue_does_not(side):
    assert side.on_command("lane", 0.2, 0.5, 1.0).wheels == inverse(0.2, 0.5, KinematicsParams())
    assert side.on_command("recovery", 0.1, 0.0, 1.0).wheels is None


def test_recovery_mode_stops_the_bot_then_only_the_rescue_drives_until_it_ends(side):
    entered = side.on_event("recovery_mode", True, 2.0)
    assert entered.states == ["LANE_RECOVERY"] and entered.wheels == (0.0, 0.0)
    assert side.on_command("lane", 0.2, 0.0, 2.1).wheels is None
    assert side.on_command("recovery", 0.1, -1.0, 2.1).wheels == inverse(0.1, -1.0, KinematicsParams())
    assert side.watchdog(2.3).wheels is None
    assert side.watchdog(2.7).wheels == (0.0, 0.0)          # the rescue went silent for 0.5 s
    left = side.on_event("recovery_mode", False, 3.0)
    assert left.states == ["LANE_FOLLOWING"] and side.state == "LANE_FOLLOWING"
    assert side.on_command("lane", 0.2, 0.0, 3.1).wheels is not None


def test_a_stop_line_hands_the_wheels_to_the_stop_source_until_the_crossing(side):
    stop = side.on_event("stop_line_filter_node/at_stop_line", True, 1.0)
    assert stop.states == ["INTERSECTION_COORDINATION"] and stop.wheels == (0.0, 0.0)
    assert side.on_command("lane", 0.2, 0.0, 1.1).wheels is None
    assert side.on_event("coordinator_node/intersection_go", True, 3.0).states == ["INTERSECTION_CONTROL"]
    assert side.on_command("lane", 0.2, 0.0, 3.1).wheels is not None


def test_an_unknown_forced_state_is_refused(side):
    with pytest.raises(ValueError):
        side.set_state("FLYING", 1.0)
