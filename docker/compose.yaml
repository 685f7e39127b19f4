# City Rescue: the lab server and a simulated lab (3 bots, simulated watchtowers) on one
# ROS master, the server's; the server monitors every bot and runs on the lab's /clock.
# Debian 12 ships Compose v1 (scripts/setup installs it): the command is `docker-compose`.
#   docker-compose -f docker/compose.yaml up --build
#   MAP_NAME=ethz_amod_lab_k31 ROS_MASTER_PORT=11411 docker-compose -f docker/compose.yaml up
#   docker-compose -f docker/compose.yaml exec lab docker/entrypoint_duckiebot.sh \
#     scripts/inject_fault 1 off_road
# Both containers use the host's network: a ROS 1 node is reached on ports it picks itself,
# which no port mapping can publish in advance. So the lab is watched from the host as any
# local one, with the master on localhost:${ROS_MASTER_PORT:-11311} (free on the host):
#   export ROS_MASTER_URI=http://localhost:11311
#   ./scripts/ros rosrun city_rescue rescue_status --watch
#   ./scripts/ros roslaunch city_rescue rviz.launch
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile.server
    image: city-rescue/server
    init: true
    network_mode: host
    command: ["server", "monitored:=all"]
    environment:
      ROS_MASTER_URI: http://localhost:${ROS_MASTER_PORT:-11311}
      ROS_HOSTNAME: localhost
      MAP_NAME: ${MAP_NAME:-ethz_amod_lab_k31}
      USE_SIM_TIME: "true"
    restart: unless-stopped

  lab:
    build:
      context: ..
      dockerfile: docker/Dockerfile.duckiebot
    image: city-rescue/duckiebot
    init: true
    network_mode: host
    command: ["sim-lab", "bots:=3"]
    depends_on:
      - server
    environment:
      ROS_MASTER_URI: http://localhost:${ROS_MASTER_PORT:-11311}
      LAB_ROS_MASTER_IP: localhost
      ROS_HOSTNAME: localhost
      MAP_NAME: ${MAP_NAME:-ethz_amod_lab_k31}
    restart: unless-stopped
