<!-- Added by entrypoint_server.sh when USE_SIM_TIME=true: the server's nodes then run on
     the /clock of a simulated lab (docker/compose.yaml). -->
<launch>
  <param name="/use_sim_time" value="true"/>
</launch>
