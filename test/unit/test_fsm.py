"""FSM engine and config validation: the shipped configs behave as the lab expects, and a
broken config is refused with a message that names the problem."""
import copy
import os

import pytest
import yaml

from city_rescue.duckiebot.fsm import FsmConfigError, StateMachine, parse_config

CONFIG_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "config", "fsm")


def load(name):
    with open(os.path.join(CONFIG_DIR, name)) as stream:
        return yaml.safe_load(stream)


@pytest.fixture(params=["lane_following_recovery.yaml", "indefinite_navigation_recovery.yaml"])
def machine(request):
    return StateMachine(parse_config(load(request.param), request.param))


@pytest.fixture
def navigation():
    return StateMachine(parse_config(load("indefinite_navigation_recovery.yaml")))


def test_shipped_configs_start_in_joystick_control(machine):
    assert machine.state == "NORMAL_JOYSTICK_CONTROL"


def test_recovery_round_trip_from_lane_following(machine):
    assert machine.on_message("joy_mapper_node/joystick_override", False) == ["LANE_FOLLOWING"]
    assert machine.on_message("recovery_mode", True) == ["LANE_RECOVERY"]
    assert machine.on_message("recovery_mode", False) == ["LANE_FOLLOWING"]


def test_lane_controller_is_off_in_lane_recovery(machine):
    machine.set_state("LANE_FOLLOWING")
    machine.switch_updates()
    machine.fire("recovery_on")
    updates = machine.switch_updates()
    assert updates["lane_controller_node"] is False
    assert "lane_filter_node" not in updates  # unchanged switches are not re-sent


@pytest.mark.parametrize("start", ["INTERSECTION_CONTROL", "INTERSECTION_COORDINATION"])
def test_recovery_reaches_bots_stuck_at_intersections(navigation, start):
    navigation.set_state(start)
    assert navigation.fire("recovery_on") == "LANE_RECOVERY"
    assert navigation.fire("recovery_off") == "LANE_FOLLOWING"


def test_joystick_override_wins_over_recovery(machine):
    machine.set_state("LANE_RECOVERY")
    assert machine.fire("joystick_override_on") == "NORMAL_JOYSTICK_CONTROL"
    # recovery_on while a human drives is a self-transition: the mode is re-published, unchanged
    assert machine.fire("recovery_on") == "NORMAL_JOYSTICK_CONTROL"


def test_recovery_off_outside_recovery_does_nothing(navigation):
    navigation.set_state("LANE_FOLLOWING")
    assert navigation.on_message("recovery_mode", False) == []
    assert navigation.state == "LANE_FOLLOWING"


def test_indefinite_navigation_cycle(navigation):
    navigation.set_state("LANE_FOLLOWING")
    assert navigation.fire("at_stop_line") == "INTERSECTION_COORDINATION"
    assert navigation.fire("intersection_go") == "INTERSECTION_CONTROL"
    assert navigation.fire("intersection_done") == "LANE_FOLLOWING"


def test_state_transition_overrides_global():
    params = load("lane_following_recovery.yaml")
    params["states"]["LANE_FOLLOWING"]["transitions"]["recovery_on"] = "NORMAL_JOYSTICK_CONTROL"
    machine = StateMachine(parse_config(params))
    machine.set_state("LANE_FOLLOWING")
    assert machine.fire("recovery_on") == "NORMAL_JOYSTICK_CONTROL"


def test_self_transition_is_reported_so_the_mode_is_republished():
    params = load("lane_following_recovery.yaml")
    params["states"]["LANE_RECOVERY"]["transitions"]["recovery_on"] = "LANE_RECOVERY"
    machine = StateMachine(parse_config(params))
    machine.set_state("LANE_RECOVERY")
    assert machine.fire("recovery_on") == "LANE_RECOVERY"


def test_first_switch_update_sends_every_node_then_only_changes(machine):
    first = machine.switch_updates()
    assert set(first) == set(machine.config.nodes) and not any(first.values())
    assert machine.switch_updates() == {}
    machine.fire("joystick_override_off")
    assert machine.switch_updates()["lane_controller_node"] is True
    assert machine.switch_updates() == {}


def test_set_state_refuses_unknown_state(machine):
    with pytest.raises(ValueError, match="PARKING"):
        machine.set_state("PARKING")
    assert machine.state == "NORMAL_JOYSTICK_CONTROL"


def broken(mutate):
    params = copy.deepcopy(load("lane_following_recovery.yaml"))
    mutate(params)
    return params


@pytest.mark.parametrize("mutate,problem", [
    (lambda p: p.pop("initial_state"), "missing 'initial_state'"),
    (lambda p: p.update(initial_state="PARKING"), "initial_state 'PARKING'"),
    (lambda p: p["global_transitions"].update(recovery_on="LANE_RESCUE"), "undeclared state 'LANE_RESCUE'"),
    (lambda p: p["states"]["LANE_RECOVERY"]["transitions"].update(recovery_of="LANE_FOLLOWING"),
     "undeclared event 'recovery_of'"),
    (lambda p: p["events"]["recovery_on"].pop("trigger"), "events.recovery_on has no 'trigger'"),
    (lambda p: p["events"]["recovery_on"].pop("topic"), "events.recovery_on has no 'topic'"),
    (lambda p: p["events"]["recovery_on"].pop("msg_type"), "events.recovery_on has no 'msg_type'"),
    (lambda p: p["events"]["recovery_on"].update(trigger="yes"), "trigger must be True or False"),
    (lambda p: p["events"]["recovery_on"].update(msg_type="Bool"), "msg_type 'Bool' is not supported"),
    (lambda p: p["states"]["LANE_FOLLOWING"].update(active_nodes=["lane_ctrl"]), "undeclared node 'lane_ctrl'"),
    (lambda p: p.update(states={}), "declares no state"),
])
def test_invalid_config_is_refused_naming_the_problem(mutate, problem):
    with pytest.raises(FsmConfigError) as err:
        parse_config(broken(mutate), "my_fsm.yaml")
    assert problem in str(err.value) and "my_fsm.yaml" in str(err.value)
