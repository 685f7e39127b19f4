<!-- The whole simulated lab on one master, under simulated time: the lab server
     (rescue_server.launch: simple_localization + rescue centre, every bot monitored),
     the simulator with every bot's real Duckiebot-side nodes (sim_lab.launch) and the
     simulated watchtowers + cslam (sim_watchtowers_node). scripts/demo and
     scripts/scenarios start it on a free port and drive the faults; by hand:
       roslaunch -p 11411 city_rescue demo.launch bots:=3 seed:=1 rtf:=1.0 [rviz:=true]
     cameras:=true: the tag detections come from rendered tower images through the AprilTag
     processor (watchtower_cameras.launch) instead of the fast path; sim_watchtowers then
     only emulates cslam. Rendering is CPU-heavy: lower camera_fps or rtf on a small machine. -->
<launch>
  <arg name="map" default="$(find city_rescue)/maps/ethz_amod_lab_k31.yaml"/>
  <arg name="watchtowers" default=""
       doc="the watchtower file; empty: config/watchtowers/MAP_NAME.yaml of the map"/>
  <arg name="exact_towers" default="false"
       doc="true: the lab server localizes with the watchtower file's poses, the ones the towers render with; false: with their calibration, the true poses plus the seeded calibration_error of config/sim_watchtowers.yaml, which sim_watchtowers publishes on /tf_static"/>
  <arg name="bots" default="3" doc="a count N (bots 1..N) or a list of bot numbers, e.g. '2,5'"/>
  <arg name="seed" default="0"/>
  <arg name="rtf" default="1.0" doc="sim s per wall s; 0: as fast as the CPU allows"/>
  <arg name="monitored" default="all"/>
  <arg name="localization_mode" default="full_chain"/>
  <arg name="rviz" default="false"/>
  <arg name="rescue_mode" default="" doc="faithful_2019 | closed_loop; empty: config/rescue_agent.yaml"/>
  <arg name="stuck_rule" default="" doc="motion | 2019; empty: config/rescue_center.yaml distress/stuck_rule"/>
  <arg name="output" default="log"/>
  <arg name="bot_side" default="nodes"
       doc="nodes: every bot's real fsm/car_cmd_switch/kinematics nodes; in_process: their cores inside city_sim (fast)"/>
  <arg name="cameras" default="false" doc="detections from rendered images (true) or the fast path"/>
  <arg name="floor_tags" default="true" doc="the simulated towers detect the map's floor tags too (config/sim_watchtowers.yaml)"/>
  <arg name="fast" default="false"
       doc="the fast mode (scripts/demo --fast, scenarios --fast): the simulated towers detect the floor tags in every 4th frame and the localization counts each for 4 frames (its refinement averages the same image time)"/>
  <arg name="fast_floor_tag_every" value="4"/>
  <arg name="camera_fps" default="5.0" doc="with cameras:=true: rendered frames per sim s per tower"/>
  <arg name="start_param" default=""
       doc="time stands still until this ROS parameter is true (scripts/demo: once the referee is up); empty: at once"/>
  <arg name="tag_database" default="$(find city_rescue)/config/sim_fleet.yaml"
       doc="the fleet (names, models: tag mounts) the simulator drives and the server knows; empty: autobotNN"/>
  <!-- roslaunch starts nodes in ROS_HOME: relative paths are resolved here, against $PWD. -->
  <arg name="map_path" value="$(eval arg('map') if arg('map').startswith('/') else optenv('PWD', '.') + '/' + arg('map'))"/>
  <arg name="watchtowers_path" value="$(eval (arg('watchtowers') if arg('watchtowers').startswith('/') else optenv('PWD', '.') + '/' + arg('watchtowers')) if arg('watchtowers') else find('city_rescue') + '/config/watchtowers/' + arg('map').split('/')[-1].rsplit('.', 1)[0] + '.yaml')"/>

  <param name="/use_sim_time" value="true"/>

  <include file="$(find city_rescue)/launch/rescue_server.launch">
    <arg name="map" value="$(arg map_path)"/>
    <arg name="watchtowers" value="$(arg watchtowers_path)"/>
    <arg name="monitored" value="$(arg monitored)"/>
    <arg name="localization_mode" value="$(arg localization_mode)"/>
    <arg name="rescue_mode" value="$(arg rescue_mode)"/>
    <arg name="stuck_rule" value="$(arg stuck_rule)"/>
    <arg name="tag_database" value="$(arg tag_database)"/>
    <arg name="floor_tag_weight" value="$(eval arg('fast_floor_tag_every') if arg('fast') else '')"/>
  </include>

  <include file="$(find city_rescue)/launch/sim_lab.launch">
    <arg name="tag_database" value="$(arg tag_database)"/>
    <arg name="map" value="$(arg map_path)"/>
    <arg name="bots" value="$(arg bots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rtf" value="$(arg rtf)"/>
    <arg name="bot_side" value="$(arg bot_side)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="start_param" value="$(arg start_param)"/>
  </include>

  <node pkg="city_rescue" type="sim_watchtowers_node" name="sim_watchtowers" output="$(arg output)"
        required="true">
    <rosparam command="load" file="$(find city_rescue)/config/sim_watchtowers.yaml"/>
    <param name="config_file" value="$(find city_rescue)/config/sim_watchtowers.yaml"/>
    <param name="watchtowers_file" value="$(arg watchtowers_path)"/>
    <param name="map_file" value="$(arg map_path)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="publish_detections" value="$(eval not arg('cameras'))"/>
    <param name="floor_tags" value="$(arg floor_tags)"/>
    <param if="$(arg fast)" name="observer/floor_tag_every" type="int" value="$(arg fast_floor_tag_every)"/>
    <param if="$(arg exact_towers)" name="publish_calibration" value="false"/>
    <param name="tag_database" value="$(eval arg('tag_database') if not arg('tag_database') or arg('tag_database').startswith('/') else optenv('PWD', '.') + '/' + arg('tag_database'))"/>
  </node>

  <include if="$(arg cameras)" file="$(find city_rescue)/launch/watchtower_cameras.launch">
    <arg name="map" value="$(arg map_path)"/>
    <arg name="watchtowers_file" value="$(arg watchtowers_path)"/>
    <arg name="towers" value="all"/>
    <arg name="fps" value="$(arg camera_fps)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include if="$(arg rviz)" file="$(find city_rescue)/launch/rviz.launch">
    <arg name="map" value="$(arg map_path)"/>
    <arg name="watchtowers" value="$(arg watchtowers_path)"/>
  </include>
</launch>
