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
catkin_install_python(PROGRAMS
  scripts/rescue_viz_node
  scripts/fsm_node
  scripts/car_cmd_switch_node
  scripts/kinematics_node
  scripts/topic_relay_node
  scripts/city_map
  scripts/city_sim_node
  scripts/inject_fault
  scripts/bench_sim
  scripts/rescue_center_node
  scripts/rescue_agent_node
  scripts/rescue_status
  scripts/bench_rescue_center
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Shell tools.
install(PROGRAMS
  scripts/ros
  scripts/setup
  scripts/test
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch maps DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
