#!/usr/bin/env bash
# Lab server container. Environment: see docker/ros_env.sh (ROS_MASTER_URI,
# LAB_ROS_MASTER_IP, MAP_NAME). Commands:
#   server (default)  roslaunch city_rescue rescue_server.launch on the selected map;
#                     roslaunch starts the master itself when ROS_MASTER_URI is this host
#   anything else     run as is in the same environment (e.g. bash, rostopic list)
set -euo pipefail
# shellcheck source=docker/ros_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/ros_env.sh"

case "${1:-server}" in
  server)
    shift $(($# > 0 ? 1 : 0))
    exec roslaunch city_rescue rescue_server.launch map:="$CITY_RESCUE_MAP" "$@"
    ;;
  *)
    exec "$@"
    ;;
esac
