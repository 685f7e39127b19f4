#!/usr/bin/env bash
# Bot-side container. Environment: see docker/ros_env.sh (ROS_MASTER_URI = the bot's
# own master, LAB_ROS_MASTER_IP = the lab server, MAP_NAME) and VEHICLE_NAME (autobotNN).
# Commands:
#   bot (default)  launch/duckiebot.launch for $VEHICLE_NAME and, when LAB_ROS_MASTER_IP
#                  names another master than ROS_MASTER_URI, launch/bridge.launch to it
#   sim-lab [ARG:=VALUE ...]  the simulated lab (docker/simulated_lab.launch: simulator,
#                  bots, simulated watchtowers) on the selected map and its
#                  config/watchtowers/$MAP_NAME.yaml, joining the master of ROS_MASTER_URI
#                  (waits for it); e.g. bots:=3 seed:=1
#   anything else  run as is in the same environment
set -euo pipefail
# shellcheck source=docker/ros_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/ros_env.sh"

case "${1:-bot}" in
  bot)
    shift $(($# > 0 ? 1 : 0))
    if [[ ! "${VEHICLE_NAME:-}" =~ ^autobot[0-9]{2,}$ ]]; then
      echo "entrypoint: VEHICLE_NAME must name the bot, e.g. autobot26 (got '${VEHICLE_NAME:-}')" >&2
      exit 2
    fi
    lab_master_uri="http://${LAB_ROS_MASTER_IP:-localhost}:11311"
    if [ -n "${LAB_ROS_MASTER_IP:-}" ] && [ "$lab_master_uri" != "$ROS_MASTER_URI" ]; then
      # Two launches: the bot's nodes (starting the bot's master) and the bridge.
      # Either one ending, or a stop signal, ends both.
      roslaunch city_rescue duckiebot.launch veh:="$VEHICLE_NAME" "$@" &
      pids=($!)
      roslaunch --wait city_rescue bridge.launch veh:="$VEHICLE_NAME" \
        lab_master_uri:="$lab_master_uri" &
      pids+=($!)
      stop_all() { kill -TERM "${pids[@]}" 2>/dev/null || true; }
      trap stop_all INT TERM
      status=0
      wait -n || status=$?
      stop_all
      wait || true
      exit "$status"
    fi
    exec roslaunch city_rescue duckiebot.launch veh:="$VEHICLE_NAME" "$@"
    ;;
  sim-lab)
    shift
    towers="$repo/config/watchtowers/$MAP_NAME.yaml"
    if [ ! -f "$towers" ]; then
      echo "entrypoint: MAP_NAME=$MAP_NAME: no watchtower file $towers" >&2
      exit 2
    fi
    exec roslaunch --wait "$repo/docker/simulated_lab.launch" map:="$CITY_RESCUE_MAP" \
      watchtowers:="$towers" "$@"
    ;;
  *)
    exec "$@"
    ;;
esac
