<!-- One slot of sim_lab.launch: the Duckiebot side (duckiebot.launch) of bot number n when n
     is one of `bots` (a count N = bots 1..N, or a list of numbers "5,7"), in the namespace of
     the n-th of `names` (autobotNN when names has fewer). -->
<launch>
  <arg name="n"/>
  <arg name="bots"/>
  <arg name="names" default=""/>
  <arg name="fsm_config" default="$(find city_rescue)/config/fsm/indefinite_navigation_recovery.yaml"/>
  <arg name="enabled" value="$(eval (n &lt;= int(bots)) if str(bots).strip().isdigit() else (n in map(int, str(bots).replace(',', ' ').split())))"/>
  <include if="$(arg enabled)" file="$(find city_rescue)/launch/duckiebot.launch">
    <arg name="veh" value="$(eval names.split()[n - 1] if len(names.split()) >= n else 'autobot%02d' % n)"/>
    <arg name="fsm_config" value="$(arg fsm_config)"/>
  </include>
</launch>
