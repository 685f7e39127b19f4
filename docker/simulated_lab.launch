<!-- The simulated lab of docker/compose.yaml (entrypoint_duckiebot.sh sim-lab): the
     simulator with its bots' nodes (launch/sim_lab.launch) and the simulated watchtowers
     and cslam (sim_watchtowers_node), as launch/demo.launch runs them, without the server. -->
<launch>
  <arg name="map"/>
  <arg name="watchtowers"/>
  <arg name="bots" default="3"/>
  <arg name="seed" default="0"/>
  <arg name="rtf" default="1.0"/>

  <include file="$(find city_rescue)/launch/sim_lab.launch">
    <arg name="map" value="$(arg map)"/>
    <arg name="bots" value="$(arg bots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rtf" value="$(arg rtf)"/>
  </include>

  <node pkg="city_rescue" type="sim_watchtowers_node" name="sim_watchtowers" required="true">
    <rosparam command="load" file="$(find city_rescue)/config/sim_watchtowers.yaml"/>
    <param name="watchtowers_file" value="$(arg watchtowers)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
