<!-- The simulated lab under simulated time: city_sim (/clock, ground truth, faults) and, for
     every bot, the real Duckiebot-side nodes of duckiebot.launch (bot numbers 1 to 12).
     roslaunch city_rescue sim_lab.launch [map:=...] [bots:=3 | bots:="2,5,7"] [seed:=0] [rtf:=1.0]
       rtf 1.0: real time (demo); 0: as fast as the CPU allows (tests, benchmarks).
       bot_side:=nodes       every bot's real fsm / car_cmd_switch / kinematics nodes (default);
       bot_side:=in_process  the same cores inside city_sim, with the same topics and services
                             for the lab (fast: no three processes per bot spinning on /clock);
       bot_side:=internal    city_sim's simplified FSM, no rescue interface (the node alone, benchmarks).
       tag_database:=FILE    the fleet: bot N's name and model (default config/sim_fleet.yaml, named
                             DB21 and DB19 bots; "" = autobotNN). With bot_side:=nodes and another
                             file, also pass names:="..." (the names of bots 1..12, in order). -->
<launch>
  <arg name="map" default="$(find city_rescue)/maps/ethz_amod_lab_k31.yaml"/>
  <!-- roslaunch starts nodes in ROS_HOME: relative paths are resolved here, against $PWD. -->
  <arg name="map_path" value="$(eval arg('map') if arg('map').startswith('/') else optenv('PWD', '.') + '/' + arg('map'))"/>
  <arg name="bots" default="3" doc="a count N (bots 1..N) or a list of bot numbers, e.g. '2,5'"/>
  <arg name="seed" default="0"/>
  <arg name="rtf" default="1.0" doc="sim s per wall s; 0 or negative: as fast as possible"/>
  <arg name="bot_side" default="nodes" doc="nodes | in_process | internal"/>
  <arg name="duration" default="0.0" doc="sim s after which city_sim exits (0: never)"/>
  <arg name="start_param" default="" doc="time stands still until this ROS parameter is true (empty: runs at once)"/>
  <arg name="fsm_config" default="$(find city_rescue)/config/fsm/indefinite_navigation_recovery.yaml"/>
  <arg name="output" default="log"/>
  <arg name="tag_database" default="$(find city_rescue)/config/sim_fleet.yaml"/>
  <arg name="tag_database_path" value="$(eval arg('tag_database') if not arg('tag_database') or arg('tag_database').startswith('/') else optenv('PWD', '.') + '/' + arg('tag_database'))"/>
  <!-- The names of bots 1..12 in config/sim_fleet.yaml (test_sim_fleet checks it), the bot nodes' namespaces. -->
  <arg name="names" default="$(eval 'bwstod duckie12 quackers mallard pekin teal wigeon gadwall eider scoter pintail smew' if arg('tag_database') else '')"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="city_rescue" type="city_sim_node" name="city_sim" output="$(arg output)" required="true">
    <rosparam command="load" file="$(find city_rescue)/config/sim.yaml"/>
    <param name="config_file" value="$(find city_rescue)/config/sim.yaml"/>
    <param name="map" value="$(arg map_path)"/>
    <param name="bots" value="$(arg bots)" type="str"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="rtf" value="$(arg rtf)"/>
    <param name="bot_side" value="$(arg bot_side)"/>
    <param name="fsm_config_file" value="$(arg fsm_config)"/>
    <param name="car_cmd_switch_file" value="$(find city_rescue)/config/car_cmd_switch.yaml"/>
    <param name="kinematics_file" value="$(find city_rescue)/config/kinematics.yaml"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="start_param" value="$(arg start_param)"/>
    <param name="tag_database" value="$(arg tag_database_path)"/>
  </node>

  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="1"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="2"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="3"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="4"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="5"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="6"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="7"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="8"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="9"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="10"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="11"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
  <include if="$(eval bot_side == 'nodes')" file="$(find city_rescue)/launch/sim_bot_slot.launch">
    <arg name="n" value="12"/><arg name="bots" value="$(arg bots)"/><arg name="names" value="$(arg names)"/><arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
</launch>
