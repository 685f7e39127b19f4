<launch>
  <!-- simple_localization (/simple_localization/loc_node): bot poses from watchtower tag
       detections. Usage:
         roslaunch city_rescue simple_localization.launch
         roslaunch city_rescue simple_localization.launch mode:=legacy
         roslaunch city_rescue simple_localization.launch watchtowers:=/path/lab.yaml tag_mapping:=/path/bot_tag_mapping -->
  <arg name="mode" default="full_chain" doc="full_chain | legacy (2019 planar recipe)"/>
  <arg name="map" default="" doc="city map: its floor tags check each tower's pose (empty: no check)"/>
  <arg name="watchtowers" default="$(find city_rescue)/config/watchtowers/ethz_amod_lab_k31.yaml"
       doc="watchtower config (poses, cameras); empty: poses from TF / cslam only"/>
  <arg name="config" default="$(find city_rescue)/config/simple_localization.yaml"/>
  <arg name="tag_mapping" default="" doc="tag:bot file (2019 format) or YAML; empty: tag 399+N"/>
  <arg name="offsets_file" default="" doc="empty: $ROS_HOME/city_rescue/simple_localization_offsets.yaml"/>
  <arg name="respawn" default="true" doc="true: restarted 1 s after it dies; false: its death ends the launch"/>
  <!-- roslaunch starts nodes in ROS_HOME: relative paths are resolved here, against $PWD. -->
  <arg name="watchtowers_path" value="$(eval arg('watchtowers') if not arg('watchtowers') or arg('watchtowers').startswith('/') else optenv('PWD', '.') + '/' + arg('watchtowers'))"/>
  <arg name="tag_mapping_path" value="$(eval arg('tag_mapping') if not arg('tag_mapping') or arg('tag_mapping').startswith('/') else optenv('PWD', '.') + '/' + arg('tag_mapping'))"/>
  <arg name="offsets_path" value="$(eval arg('offsets_file') if not arg('offsets_file') or arg('offsets_file').startswith('/') else optenv('PWD', '.') + '/' + arg('offsets_file'))"/>
  <arg name="floor_tag_weight" default=""
       doc="tower frames each floor-tag detection stands for (the simulated lab's fast mode: 4); empty: the config's"/>
  <arg name="estimator" default="kalman"
       doc="kalman (per-bot filter, out-of-order detections) | fusion (one output per detection)"/>

  <group ns="simple_localization">
    <node pkg="city_rescue" type="simple_localization_node" name="loc_node" output="screen"
          respawn="$(arg respawn)" respawn_delay="1" required="$(eval not respawn)">
      <rosparam command="load" file="$(arg config)"/>
      <param name="config_file" value="$(arg config)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="map_file" value="$(eval arg('map') if not arg('map') or arg('map').startswith('/') else optenv('PWD', '.') + '/' + arg('map'))"/>
      <param name="watchtowers_file" value="$(arg watchtowers_path)"/>
      <param name="tag_mapping_file" value="$(arg tag_mapping_path)"/>
      <param name="offsets_file" value="$(arg offsets_path)"/>
      <param name="estimator" value="$(arg estimator)"/>
      <param if="$(eval floor_tag_weight != '')" name="floor_tag_weight" type="int" value="$(arg floor_tag_weight)"/>
    </node>
  </group>
</launch>
