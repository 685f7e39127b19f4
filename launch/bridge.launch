<launch>
  <!-- Acquisition bridge on a real Duckiebot: relays the allow-list of config/bridge.yaml
       between this bot's master and the lab server's master. Run with duckiebot.launch
       relay_fsm_mode:=false (the bridge carries fsm_node/mode to the lab's fsm_mode).
       Usage: LAB_ROS_MASTER_IP=192.168.1.10 roslaunch city_rescue bridge.launch veh:=autobot05
          or: roslaunch city_rescue bridge.launch veh:=autobot05 lab_master_uri:=http://lab:11311 -->
  <arg name="veh" doc="robot namespace, e.g. autobot05"/>
  <arg name="lab_master_uri" default="" doc="lab master URI; empty: http://$LAB_ROS_MASTER_IP:11311"/>
  <arg name="bot_msg_package" default="duckietown_msgs"
       doc="package of the Duckietown types on the bot: duckietown_msgs (dt-core) or city_rescue"/>

  <node ns="$(arg veh)" pkg="city_rescue" type="acquisition_bridge_node" name="acquisition_bridge_node"
        required="true">
    <rosparam command="load" file="$(find city_rescue)/config/bridge.yaml"/>
    <param name="config_file" value="$(find city_rescue)/config/bridge.yaml"/>
    <param name="lab_master_uri" value="$(arg lab_master_uri)"/>
    <param name="bot_msg_package" value="$(arg bot_msg_package)"/>
  </node>
</launch>
