<launch>
  <!-- The Duckiebot side of City Rescue for one robot, all in the namespace /$(arg veh):
         fsm_node             events (BoolStamped) -> fsm_node/mode (FSMState, latched), <node>/switch
         car_cmd_switch_node  fsm_node/mode + the four car_cmd sources -> car_cmd_switch_node/cmd
         kinematics_node      car_cmd_switch_node/cmd -> wheels_driver_node/wheels_cmd
         fsm_mode_relay       fsm_node/mode -> fsm_mode (only on a single master, see relay_fsm_mode)
       Every node already uses the contract's topic names (docs/interfaces.md section 2), so no remap
       is needed; upstream's dt-car-interface used private names (~car_cmd, ~wheels_cmd) remapped
       to these same topics.
       Usage: roslaunch city_rescue duckiebot.launch veh:=autobot05 -->
  <arg name="veh" doc="robot namespace, e.g. autobot05"/>
  <arg name="fsm_config" default="$(find city_rescue)/config/fsm/indefinite_navigation_recovery.yaml"
       doc="FSM in dt-core's schema; lane_following_recovery.yaml for lane following only"/>
  <arg name="calibration_file" default="$(find city_rescue)/config/kinematics/default.yaml"
       doc="per-robot kinematics calibration (keys left out keep config/kinematics.yaml)"/>
  <arg name="relay_fsm_mode" default="true"
       doc="true on a single master (simulation, tests): republish fsm_node/mode as fsm_mode for the
            rescue center. false on a real bot, where the acquisition bridge (bridge.launch) does it."/>

  <group ns="$(arg veh)">
    <node pkg="city_rescue" type="fsm_node" name="fsm_node" required="true">
      <rosparam command="load" file="$(arg fsm_config)"/>
      <param name="config_file" value="$(arg fsm_config)"/>
    </node>

    <node pkg="city_rescue" type="car_cmd_switch_node" name="car_cmd_switch_node" required="true">
      <rosparam command="load" file="$(find city_rescue)/config/car_cmd_switch.yaml"/>
      <param name="config_file" value="$(find city_rescue)/config/car_cmd_switch.yaml"/>
    </node>

    <node pkg="city_rescue" type="kinematics_node" name="kinematics_node" required="true">
      <rosparam command="load" file="$(find city_rescue)/config/kinematics.yaml"/>
      <param name="config_file" value="$(find city_rescue)/config/kinematics.yaml"/>
      <param name="calibration_file" value="$(arg calibration_file)"/>
    </node>

    <node if="$(arg relay_fsm_mode)" pkg="city_rescue" type="topic_relay_node" name="fsm_mode_relay">
      <param name="input" value="fsm_node/mode"/>
      <param name="output" value="fsm_mode"/>
      <param name="latch" value="true"/>
    </node>
  </group>
</launch>
