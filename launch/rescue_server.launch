<launch>
  <!-- Lab server: simple_localization and the rescue centre (which starts one rescue agent
       per monitored bot itself, under /rescue/rescue_agents).
       Usage: roslaunch city_rescue rescue_server.launch monitored:=all
              roslaunch city_rescue rescue_server.launch monitored:="[26, 27]" localization_mode:=legacy -->
  <arg name="map" default="$(find city_rescue)/maps/ethz_amod_lab_k31.yaml"
       doc="city map (gd1 YAML); a relative path is taken from the directory roslaunch runs in"/>
  <!-- roslaunch starts nodes in ROS_HOME: relative paths are resolved here, against $PWD. -->
  <arg name="map_path" value="$(eval arg('map') if arg('map').startswith('/') else optenv('PWD', '.') + '/' + arg('map'))"/>
  <arg name="monitored" default="[]"
       doc="bots rescued: all, or a YAML list of numbers; [] (2019) waits for ~add_duckiebot"/>
  <arg name="localization_mode" default="full_chain" doc="simple_localization ~mode (full_chain | legacy)"/>
  <arg name="watchtowers" default=""
       doc="watchtower poses and cameras of the lab; empty: config/watchtowers/MAP_NAME.yaml of the map"/>
  <arg name="watchtowers_path" value="$(eval (arg('watchtowers') if arg('watchtowers').startswith('/') else optenv('PWD', '.') + '/' + arg('watchtowers')) if arg('watchtowers') else find('city_rescue') + '/config/watchtowers/' + arg('map').split('/')[-1].rsplit('.', 1)[0] + '.yaml')"/>
  <arg name="tag_database" default=""
       doc="tag -> vehicle file (tag:bot lines, YAML tag: name, or apriltagsDB.yaml); empty: tag 399+N is autobotNN"/>
  <arg name="tag_database_path" value="$(eval arg('tag_database') if not arg('tag_database') or arg('tag_database').startswith('/') else optenv('PWD', '.') + '/' + arg('tag_database'))"/>
  <arg name="agent_mode" default="" doc="in_process | processes (default: center_config's)"/>
  <arg name="with_localization" default="true" doc="false: poses come from elsewhere (tests, bags)"/>
  <arg name="floor_tag_weight" default="" doc="simple_localization ~floor_tag_weight; empty: its config's"/>
  <arg name="center_config" default="$(find city_rescue)/config/rescue_center.yaml"/>
  <arg name="agent_config" default="$(find city_rescue)/config/rescue_agent.yaml"
       doc="parameters the centre gives every rescue agent it starts"/>
  <arg name="rescue_mode" default="" doc="faithful_2019 | closed_loop; empty: agent_config's rescue/mode"/>
  <arg name="stuck_rule" default="" doc="motion | 2019; empty: center_config's distress/stuck_rule"/>

  <arg name="respawn" default="true"
       doc="true: a dead centre / localization is restarted after 1 s (the new centre stops the old agents and picks up bots left in recovery); false: it ends the launch"/>

  <include if="$(arg with_localization)" file="$(find city_rescue)/launch/simple_localization.launch">
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="mode" value="$(arg localization_mode)"/>
    <arg name="watchtowers" value="$(arg watchtowers_path)"/>
    <arg name="tag_mapping" value="$(arg tag_database)"/>
    <arg name="map" value="$(arg map_path)"/>
    <arg name="floor_tag_weight" value="$(arg floor_tag_weight)"/>
  </include>

  <group ns="rescue">
    <node pkg="city_rescue" type="rescue_center_node" name="rescue_center" output="screen"
          respawn="$(arg respawn)" respawn_delay="1" required="$(eval not respawn)">
      <rosparam command="load" file="$(arg center_config)"/>
      <param name="config_file" value="$(arg center_config)"/>
      <rosparam command="load" file="$(arg agent_config)" ns="agent"/>
      <param if="$(eval rescue_mode != '')" name="agent/rescue/mode" value="$(arg rescue_mode)"/>
      <param if="$(eval stuck_rule != '')" name="distress/stuck_rule" type="str" value="$(arg stuck_rule)"/>
      <param name="agent/config_file" value="$(arg agent_config)"/>
      <param name="agent/watchtowers_file" value="$(arg watchtowers_path)"/>
      <param name="map_file" value="$(arg map_path)"/>
      <param name="tag_database" value="$(arg tag_database_path)"/>
      <rosparam param="monitored" subst_value="true">$(arg monitored)</rosparam>
      <param if="$(eval arg('agent_mode') != '')" name="agent_mode" value="$(arg agent_mode)"/>
    </node>
  </group>
</launch>
