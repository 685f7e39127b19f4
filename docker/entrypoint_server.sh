#!/usr/bin/env bash
# Lab server container. Environment: see docker/ros_env.sh (ROS_MASTER_URI,
# LAB_ROS_MASTER_IP, MAP_NAME) and USE_SIM_TIME (true: run on the /clock of a simulated
# lab). Commands:
#   server [ARG:=VALUE ...]  launch/rescue_server.launch on the selected map (e.g.
#                     monitored:=all); roslaunch starts the master itself when
#                     ROS_MASTER_URI is this host
#   anything else     run as is in the same environment (e.g. bash, rostopic list)
set -euo pipefail
# shellcheck source=docker/ros_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/ros_env.sh"

case "${1:-server}" in
  server)
    shift $(($# > 0 ? 1 : 0))
    launch_files=("$repo/launch/rescue_server.launch")
    [ "${USE_SIM_TIME:-false}" = "true" ] && launch_files+=("$repo/docker/sim_time.launch")
    exec roslaunch "${launch_files[@]}" map:="$CITY_RESCUE_MAP" "$@"
    ;;
  *)
    exec "$@"
    ;;
esac
