# Duckiebot FSM for indefinite navigation (lane following plus stop lines and intersections)
# with City Rescue's LANE_RECOVERY (dt-core fsm_node schema). Loaded as private params of
# fsm_node.
#
# LANE_FOLLOWING -at_stop_line-> INTERSECTION_COORDINATION -intersection_go->
# INTERSECTION_CONTROL -intersection_done-> LANE_FOLLOWING. recovery_on reaches
# LANE_RECOVERY from every autonomous state (global transition; a bot stuck at or in an
# intersection is rescued too), recovery_off returns to LANE_FOLLOWING. The joystick always
# wins: joystick_override_on leaves any state, and recovery_on is ignored while a human
# drives (self-transition, which re-publishes the mode).
initial_state: NORMAL_JOYSTICK_CONTROL

events:
  joystick_override_on: {topic: joy_mapper_node/joystick_override, msg_type: BoolStamped, trigger: True}
  joystick_override_off: {topic: joy_mapper_node/joystick_override, msg_type: BoolStamped, trigger: False}
  at_stop_line: {topic: stop_line_filter_node/at_stop_line, msg_type: BoolStamped, trigger: True}
  intersection_go: {topic: coordinator_node/intersection_go, msg_type: BoolStamped, trigger: True}
  intersection_done: {topic: intersection_navigation_node/intersection_done, msg_type: BoolStamped, trigger: True}
  recovery_on: {topic: recovery_mode, msg_type: BoolStamped, trigger: True}
  recovery_off: {topic: recovery_mode, msg_type: BoolStamped, trigger: False}

nodes:
  line_detector_node: line_detector_node/switch
  lane_filter_node: lane_filter_node/switch
  lane_controller_node: lane_controller_node/switch
  stop_line_filter_node: stop_line_filter_node/switch
  coordinator_node: coordinator_node/switch
  intersection_navigation_node: intersection_navigation_node/switch
  apriltag_node: apriltag_node/switch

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
    transitions:
      at_stop_line: INTERSECTION_COORDINATION
    active_nodes: [line_detector_node, lane_filter_node, lane_controller_node, stop_line_filter_node]
  INTERSECTION_COORDINATION:
    transitions:
      intersection_go: INTERSECTION_CONTROL
    active_nodes: [coordinator_node, apriltag_node, line_detector_node, lane_filter_node]
  INTERSECTION_CONTROL:
    transitions:
      intersection_done: LANE_FOLLOWING
    active_nodes: [intersection_navigation_node, lane_controller_node, line_detector_node, lane_filter_node]
  LANE_RECOVERY:
    transitions:
      recovery_off: LANE_FOLLOWING
    active_nodes: [line_detector_node, lane_filter_node]
