# car_cmd_switch_node (upstream dt-car-interface format): the FSM mode selects which source's
# Twist2DStamped reaches car_cmd_switch_node/cmd. Topics are relative to the bot namespace.
mode_topic: fsm_node/mode
source_topics:
  lane: lane_controller_node/car_cmd
  joystick: joy_mapper_node/car_cmd          # initial source, before the first mode message
  stop: simple_stop_controller_node/car_cmd  # selecting it publishes one zero command
  recovery: lane_recovery_node/car_cmd       # the lab's rescue agent, through the bridge
mappings:
  LANE_FOLLOWING: lane
  INTERSECTION_CONTROL: lane                 # the lane controller drives through intersections
  INTERSECTION_COORDINATION: stop
  NORMAL_JOYSTICK_CONTROL: joystick
  LANE_RECOVERY: recovery

# City Rescue safety rules (false / 0 restores upstream behaviour):
stop_on_recovery_entry: true   # one zero command when LANE_RECOVERY is entered
recovery_timeout: 0.4          # s without a recovery command in LANE_RECOVERY -> zero command (0: off);
                               # > the agent's command_time + tick (0.35 s), so it never cuts a rescue command
watchdog_period: 0.025         # s between watchdog checks: the zero comes <= 0.425 s + jitter after the
                               # last command (stop budget 0.5 s, README "Stop budgets")
stop_on_unmapped: true         # an unmapped state is warned about and stops the bot once
