# Sourced by both entrypoints: the ROS environment of a City Rescue container.
#   ROS_MASTER_URI     master this container's nodes join (wins when set)
#   LAB_ROS_MASTER_IP  IP or hostname of the lab server; without ROS_MASTER_URI the
#                      master is http://$LAB_ROS_MASTER_IP:11311 (as 2019), else localhost
#   MAP_NAME           selects maps/$MAP_NAME.yaml (default ethz_amod_lab_k31)
# Exports ROS_MASTER_URI and CITY_RESCUE_MAP (absolute path of the map file).

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ ! -f "$repo/.ws/devel/setup.bash" ]; then
  echo "entrypoint: workspace $repo/.ws not built (run scripts/setup)" >&2
  exit 1
fi
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://${LAB_ROS_MASTER_IP:-localhost}:11311}"
set +u  # the ROS setup scripts read unset variables
# shellcheck disable=SC1091
source "$repo/.ws/devel/setup.bash"
set -u
export ROS_HOME="${ROS_HOME:-$repo/.ws/ros_home}"

MAP_NAME="${MAP_NAME:-ethz_amod_lab_k31}"
CITY_RESCUE_MAP="$repo/maps/$MAP_NAME.yaml"
if [ ! -f "$CITY_RESCUE_MAP" ]; then
  available=$(cd "$repo/maps" && ls -- *.yaml 2>/dev/null | sed 's/\.yaml$//' | tr '\n' ' ')
  echo "entrypoint: MAP_NAME=$MAP_NAME: no map file $CITY_RESCUE_MAP (available: ${available:-none})" >&2
  exit 2
fi
export CITY_RESCUE_MAP
