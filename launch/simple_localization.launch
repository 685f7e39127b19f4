<launch>
  <!-- simple_localization (/simple_localization/loc_node): bot poses from watchtower tag
       detections. Usage:
         roslaunch city_rescue simple_localization.launch
         roslaunch city_rescue simple_localization.launch mode:=legacy
         roslaunch city_rescue simple_localization.launch watchtowers:=/path/lab.yaml tag_mapping:=/path/bot_tag_mapping -->
  <arg name="mode" default="full_chain" doc="full_chain | legacy (2019 planar recipe)"/>
  <arg name="watchtowers" default="$(find city_rescue)/config/watchtowers/ethz_amod_lab_k31.yaml"
       doc="watchtower config (poses, cameras); empty: poses from TF / cslam only"/>
  <arg name="config" default="$(find city_rescue)/config/simple_localization.yaml"/>
  <arg name="tag_mapping" default="" doc="tag:bot file (2019 format) or YAML; empty: tag 399+N"/>
  <arg name="offsets_file" default="" doc="empty: $ROS_HOME/city_rescue/simple_localization_offsets.yaml"/>

  <group ns="simple_localization">
    <node pkg="city_rescue" type="simple_localization_node" name="loc_node" required="true" output="screen">
      <rosparam command="load" file="$(arg config)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="watchtowers_file" value="$(arg watchtowers)"/>
      <param name="tag_mapping_file" value="$(arg tag_mapping)"/>
      <param name="offsets_file" value="$(arg offsets_file)"/>
    </node>
  </group>
</launch>
