# City Rescue: the lab server and a simulated lab on one ROS master (the server's).
#   docker compose -f docker/compose.yaml up --build
#   MAP_NAME=ethz_amod_lab_k31 docker compose -f docker/compose.yaml up
# Every container sets ROS_HOSTNAME to its service name, so the nodes reach each
# other on the compose network; no host ports are needed.
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile.server
    image: city-rescue/server
    init: true
    command: ["server"]
    environment:
      ROS_MASTER_URI: http://server:11311
      ROS_HOSTNAME: server
      MAP_NAME: ${MAP_NAME:-ethz_amod_lab_k31}
    restart: unless-stopped

  lab:
    build:
      context: ..
      dockerfile: docker/Dockerfile.duckiebot
    image: city-rescue/duckiebot
    init: true
    command: ["sim-lab"]
    depends_on:
      - server
    environment:
      ROS_MASTER_URI: http://server:11311
      LAB_ROS_MASTER_IP: server
      ROS_HOSTNAME: lab
      MAP_NAME: ${MAP_NAME:-ethz_amod_lab_k31}
    restart: unless-stopped
