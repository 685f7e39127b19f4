# Duckiebot FSM for lane following with City Rescue's LANE_RECOVERY (dt-core fsm_node schema:
# the same file loads into dt-core's own fsm_node). Loaded as private params of fsm_node.
#
# LANE_RECOVERY: the lab's rescue center sends /<veh>/recovery_mode True to hand the bot to
# its rescue agent (car_cmd_switch then forwards lane_recovery_node/car_cmd) and False to
# give it back to lane following. The joystick always wins: joystick_override_on leaves
# any state for NORMAL_JOYSTICK_CONTROL, and recovery_on is ignored while a human drives
# (state-level self-transition, which re-publishes the mode so the server sees it).
initial_state: NORMAL_JOYSTICK_CONTROL

events:
  joystick_override_on: {topic: joy_mapper_node/joystick_override, msg_type: BoolStamped, trigger: True}
  joystick_override_off: {topic: joy_mapper_node/joystick_override, msg_type: BoolStamped, trigger: False}
  recovery_on: {topic: recovery_mode, msg_type: BoolStamped, trigger: True}
  recovery_off: {topic: recovery_mode, msg_type: BoolStamped, trigger: False}

nodes:
  line_detector_node: line_detector_node/switch
  lane_filter_node: lane_filter_node/switch
  lane_controller_node: lane_controller_node/switch

global_transitions:
  joystick_override_on: NORMAL_JOYSTICK_CONTROL
  recovery_on: LANE_RECOVERY

states:
  NORMAL_JOYSTICK_CONTROL:
    transitions:
      joystick_override_off: LANE_FOLLOWING
      recovery_on: NORMAL_JOYSTICK_CONTROL
    active_nodes: []
  LANE_FOLLOWING:
    transitions: {}
    active_nodes: [line_detector_node, lane_filter_node, lane_controller_node]
  LANE_RECOVERY:
    transitions:
      recovery_off: LANE_FOLLOWING
    active_nodes: [line_detector_node, lane_filter_node]
