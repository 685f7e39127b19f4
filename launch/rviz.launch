<!-- rviz view of the city and every rescue: the visualization node (latched
     MarkerArrays /rescue/viz/*, fed by /rescue/status) and rviz with
     config/rviz/city_rescue.rviz (fixed frame map, top-down orthographic view).
     roslaunch city_rescue rviz.launch [map:=...] [watchtowers:=...] [rviz:=false] -->
<launch>
  <arg name="map" default="$(find city_rescue)/maps/ethz_amod_lab_k31.yaml"/>
  <!-- empty: config/watchtowers/<map name>.yaml of this package, when it exists -->
  <arg name="watchtowers" default=""/>
  <arg name="rviz" default="true"/>
  <arg name="rviz_config" default="$(find city_rescue)/config/rviz/city_rescue.rviz"/>
  <!-- roslaunch starts nodes in ROS_HOME: relative paths are resolved here, against $PWD. -->
  <arg name="map_path" value="$(eval arg('map') if arg('map').startswith('/') else optenv('PWD', '.') + '/' + arg('map'))"/>
  <arg name="watchtowers_path" value="$(eval arg('watchtowers') if not arg('watchtowers') or arg('watchtowers').startswith('/') else optenv('PWD', '.') + '/' + arg('watchtowers'))"/>

  <node pkg="city_rescue" type="rescue_viz_node" name="rescue_viz" ns="rescue" output="screen">
    <rosparam file="$(find city_rescue)/config/rescue_viz.yaml" command="load"/>
    <param name="config_file" value="$(find city_rescue)/config/rescue_viz.yaml"/>
    <param name="map" value="$(arg map_path)"/>
    <param name="watchtowers" value="$(arg watchtowers_path)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"
        required="false"/>
</launch>
