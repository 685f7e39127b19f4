# Acquisition bridge (nodes/acquisition_bridge_node, launch/bridge.launch): the only topics
# that cross between the bot's ROS master and the lab server's. Topic names are relative:
# both sides resolve them in the bot's namespace (/<veh>/...).
# Each entry: topic (read here), as (published there, default: same name), msg (a Duckietown
# message name, re-labelled per side, or a full type name kept as is), latch (default false).
to_bot:
  - {topic: recovery_mode, msg: BoolStamped}
  - {topic: lane_recovery_node/car_cmd, msg: Twist2DStamped}
  - {topic: toggleEmergencyStop, msg: std_msgs/Bool}
to_lab:
  - {topic: fsm_node/mode, as: fsm_mode, msg: FSMState, latch: true}
  - {topic: wheels_driver_node/wheels_cmd, as: wheels_driver_node/wheels_cmd_decalibrated, msg: WheelsCmdStamped}

# Package of the Duckietown message types on each side: duckietown_msgs for a bot running
# dt-core, city_rescue for our nodes. Same md5sums, so the bridge only re-labels the type name.
bot_msg_package: duckietown_msgs
lab_msg_package: city_rescue

# Lost link: the lab master is probed every link_check_period s and counts as unreachable
# when it does not answer within link_probe_timeout s; the bot side then publishes a zero
# command on stop_topic at once, and every period while the bot is in LANE_RECOVERY, and
# drops its lab side (nothing relayed by it any more) until the master answers again.
stop_topic: lane_recovery_node/car_cmd
link_check_period: 0.1
link_probe_timeout: 0.3
# Stalled commands: a moving stop_topic command not followed by another within
# command_timeout s gets a zero (checked every command_check_period s).
command_timeout: 0.4
command_check_period: 0.025
