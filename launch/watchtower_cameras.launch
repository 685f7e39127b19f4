<!-- Watchtower cameras (issue 7): simulated tower images from /sim/ground_truth and the
     server-side AprilTag processor that turns them into /poses_acquisition/poses.
     roslaunch city_rescue watchtower_cameras.launch [towers:=all | towers:="104,105"] [fps:=10]
       sim:=false: only the processor, for a real lab's images (or a bag).
       calibrate:=true calibration_output:=/tmp/towers.yaml: also estimate every tower's
         pose from the ground tags (scripts/calibrate_towers), write it there, publish TF.
     Numbers: config/watchtower_cameras.yaml; tower poses: watchtowers_file. -->
<launch>
  <arg name="map" default="$(find city_rescue)/maps/ethz_amod_lab_k31.yaml"/>
  <arg name="watchtowers_file" default="$(find city_rescue)/config/watchtowers/ethz_amod_lab_k31.yaml"/>
  <arg name="config" default="$(find city_rescue)/config/watchtower_cameras.yaml"/>
  <arg name="towers" default="all" doc="'all' or a list of tower names / numbers"/>
  <arg name="fps" default="10.0" doc="rendered frames per second per tower"/>
  <arg name="sim" default="true" doc="render the images (false: a real lab sends them)"/>
  <arg name="calibrate" default="false"/>
  <arg name="calibration_output" default="" doc="required with calibrate:=true"/>
  <arg name="output" default="log"/>
  <!-- roslaunch starts nodes in ROS_HOME: relative paths are resolved here, against $PWD. -->
  <arg name="map_path" value="$(eval arg('map') if arg('map').startswith('/') else optenv('PWD', '.') + '/' + arg('map'))"/>
  <arg name="watchtowers_path" value="$(eval arg('watchtowers_file') if not arg('watchtowers_file') or arg('watchtowers_file').startswith('/') else optenv('PWD', '.') + '/' + arg('watchtowers_file'))"/>
  <arg name="calibration_output_path" value="$(eval arg('calibration_output') if not arg('calibration_output') or arg('calibration_output').startswith('/') else optenv('PWD', '.') + '/' + arg('calibration_output'))"/>

  <node if="$(arg sim)" pkg="city_rescue" type="watchtower_sim_node" name="watchtower_sim"
        output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="config_file" value="$(arg config)"/>
    <param name="sim/fps" value="$(arg fps)"/>
    <param name="map" value="$(arg map_path)"/>
    <param name="watchtowers_file" value="$(arg watchtowers_path)"/>
    <param name="towers" value="$(arg towers)" type="str"/>
  </node>

  <node pkg="city_rescue" type="apriltag_processor_node" name="apriltag_processor"
        output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="config_file" value="$(arg config)"/>
    <param name="watchtowers_file" value="$(arg watchtowers_path)"/>
    <param name="towers" value="$(arg towers)" type="str"/>
  </node>

  <node if="$(arg calibrate)" pkg="city_rescue" type="calibrate_towers" name="calibrate_towers"
        output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="config_file" value="$(arg config)"/>
    <param name="map" value="$(arg map_path)"/>
    <param name="watchtowers_file" value="$(arg watchtowers_path)"/>
    <param name="towers" value="$(arg towers)" type="str"/>
    <param name="output" value="$(arg calibration_output_path)"/>
  </node>
</launch>
