cmake_minimum_required(VERSION 3.0.2)
project(city_rescue)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs)

catkin_python_setup()

# Every definition in msg/ and srv/ is built; adding one needs no edit here (CONFIGURE_DEPENDS:
# an existing build picks a new file up too).
file(GLOB message_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/msg ${PROJECT_SOURCE_DIR}/msg/*.msg)
file(GLOB service_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/srv ${PROJECT_SOURCE_DIR}/srv/*.srv)
add_message_files(FILES ${message_files})
add_service_files(FILES ${service_files})
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)

# Python nodes (nodes/) and tools (scripts/); catkin_lint fails the tests when one is missing here.
# They carry a /usr/bin/python3 shebang, so they install as they are; catkin_install_python
# would also put relay copies in the devel space, which makes rosrun find each one twice.
install(PROGRAMS
  nodes/acquisition_bridge_node
  nodes/apriltag_processor_node
  nodes/car_cmd_switch_node
  nodes/city_sim_node
  nodes/fsm_node
  nodes/kinematics_node
  nodes/rescue_agent_node
  nodes/rescue_center_node
  nodes/rescue_viz_node
  nodes/sim_watchtowers_node
  nodes/simple_localization_node
  nodes/topic_relay_node
  nodes/watchtower_sim_node
  scripts/bench_bridge_latency
  scripts/bench_camera_accuracy
  scripts/bench_center_load
  scripts/bench_lab_profile
  scripts/bench_localization_lab
  scripts/bench_localization_load
  scripts/bench_rescue
  scripts/bench_sim_speed
  scripts/bench_stop_budget
  scripts/bench_stuck_controller_success
  scripts/calibrate_towers
  scripts/city_map
  scripts/inject_fault
  scripts/record
  scripts/replay
  scripts/rescue_status
  scripts/rviz_screenshot
  scripts/sim_lab_session
  scripts/tower_layout
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# What those tools say when run outside the workspace's environment (imported from beside them).
install(FILES scripts/workspace_hint.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Shell tools.
install(PROGRAMS
  scripts/demo
  scripts/ros
  scripts/scenarios
  scripts/setup
  scripts/test
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch maps DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Docker entrypoints (the images run them from the source tree; ros_env.sh is their common part).
install(PROGRAMS docker/entrypoint_duckiebot.sh docker/entrypoint_server.sh
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES docker/ros_env.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
