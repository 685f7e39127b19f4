# City Rescue: the lab server and a simulated lab (3 bots, simulated watchtowers) on one
# ROS master, the server's; the server monitors every bot and runs on the lab's /clock.
#   docker compose -f docker/compose.yaml up --build
#   MAP_NAME=ethz_amod_lab_k31 docker compose -f docker/compose.yaml up
#   docker compose -f docker/compose.yaml exec lab docker/entrypoint_duckiebot.sh \
#     scripts/inject_fault 1 off_road
# Every container sets ROS_HOSTNAME to its service name, so the nodes reach each
# other on the compose network; no host ports are needed.
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile.server
    image: city-rescue/server
    init: true
    command: ["server", "monitored:=all"]
    environment:
      ROS_MASTER_URI: http://server:11311
      ROS_HOSTNAME: server
      MAP_NAME: ${MAP_NAME:-ethz_amod_lab_k31}
      USE_SIM_TIME: "true"
    restart: unless-stopped

  lab:
    build:
      context: ..
      dockerfile: docker/Dockerfile.duckiebot
    image: city-rescue/duckiebot
    init: true
    command: ["sim-lab", "bots:=3"]
    depends_on:
      - server
    environment:
      ROS_MASTER_URI: http://server:11311
      LAB_ROS_MASTER_IP: server
      ROS_HOSTNAME: lab
      MAP_NAME: ${MAP_NAME:-ethz_amod_lab_k31}
    restart: unless-stopped
