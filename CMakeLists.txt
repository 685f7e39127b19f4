cmake_minimum_required(VERSION 3.0.2)
project(city_rescue)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs)

catkin_python_setup()

# Every definition in msg/ and srv/ is built; adding one needs no edit here.
file(GLOB message_files RELATIVE ${PROJECT_SOURCE_DIR}/msg ${PROJECT_SOURCE_DIR}/msg/*.msg)
file(GLOB service_files RELATIVE ${PROJECT_SOURCE_DIR}/srv ${PROJECT_SOURCE_DIR}/srv/*.srv)
add_message_files(FILES ${message_files})
add_service_files(FILES ${service_files})
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)

# Python nodes and tools (catkin_lint fails the tests when one is missing here).
# They carry a /usr/bin/python3 shebang, so they install as they are; catkin_install_python
# would also put relay copies in the devel space, which makes rosrun find each one twice.
install(PROGRAMS
  scripts/acquisition_bridge_node
  scripts/apriltag_processor_node
  scripts/bench_bridge
  scripts/bench_localization
  scripts/bench_rescue_center
  scripts/bench_sim
  scripts/bench_simple_localization
  scripts/bench_stuck_controller
  scripts/calibrate_towers
  scripts/car_cmd_switch_node
  scripts/city_map
  scripts/city_sim_node
  scripts/fsm_node
  scripts/inject_fault
  scripts/kinematics_node
  scripts/record
  scripts/replay
  scripts/rescue_agent_node
  scripts/rescue_center_node
  scripts/rescue_status
  scripts/rescue_viz_node
  scripts/rviz_screenshot
  scripts/sim_lab_session
  scripts/sim_watchtowers_node
  scripts/simple_localization_node
  scripts/topic_relay_node
  scripts/watchtower_sim_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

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
