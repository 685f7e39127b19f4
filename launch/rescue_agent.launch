<launch>
  <!-- One rescue agent, for running agents by hand (the rescue centre normally starts them
       itself; set its spawn_agents: false then).
       Usage: roslaunch city_rescue rescue_agent.launch botID:=26 [veh:=autobot26] -->
  <arg name="botID" doc="bot number N (the numeric id of /simple_loc_bots)"/>
  <arg name="veh" default="$(eval 'autobot%02d' % int(arg('botID')))"
       doc="vehicle name: node /rescue/rescue_agents/VEH, its topics and ~trigger_rescue there"/>
  <arg name="map" default="$(find city_rescue)/maps/ethz_amod_lab_k31.yaml"/>
  <arg name="agent_config" default="$(find city_rescue)/config/rescue_agent.yaml"/>
  <arg name="rescue_mode" default="" doc="faithful_2019 | closed_loop; empty: agent_config's rescue/mode"/>

  <group ns="rescue/rescue_agents">
    <node pkg="city_rescue" type="rescue_agent_node" name="$(arg veh)" output="screen">
      <rosparam command="load" file="$(arg agent_config)"/>
      <param if="$(eval rescue_mode != '')" name="rescue/mode" value="$(arg rescue_mode)"/>
      <param name="config_file" value="$(arg agent_config)"/>
      <param name="bot_number" value="$(arg botID)"/>
      <param name="distressed_veh" value="$(arg veh)"/>
      <param name="map_file" value="$(arg map)"/>
    </node>
  </group>
</launch>
