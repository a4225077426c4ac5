<!-- A whole robot stack in the robot's namespace: p2os-compatible driver, Motion, Sensors and
     the Controller (the bridge server PELEA's Execution connects to).
       simulator:   roslaunch p3dx_sokoban robot.launch robot:=player_01 bridge_port:=9001
       real robot:  roslaunch p3dx_sokoban robot.launch robot:=player_01 port:=/dev/ttyUSB0
     robot: the ROS name of the PDDL player (player-01 -> player_01).
     key_file: the mission key (pelea-keys init DIR; docs/security.md): only an Execution that
     holds it may drive the robot. Without it the Controller listens on 127.0.0.1 only.
     bind_address: empty = every interface with a key_file, the loopback without.
     problem: the Sokoban PDDL problem; given, the localizer estimates the robot's pose on its
     map and publishes map -> ROBOT/odom (then leave the robot out of map_frames' static
     frames: rviz.launch localized:=...); empty, the robot runs on odometry alone.
     calibration_file: with problem, a YAML file of the robot's odometry calibration, the
     localizer's prior when it is there (docs/localization.md); save_calibration: write what
     this run learns back to it. -->
<launch>
  <arg name="robot" default="player_01"/>
  <arg name="port" default="/tmp/p3dx_sokoban/$(arg robot)"/>
  <arg name="bridge_port" default="9000"/>
  <arg name="key_file" default=""/>
  <arg name="bind_address" default=""/>
  <arg name="use_sonar" default="true"/>
  <!-- the robot's accelerations and decelerations, m/s^2 and rad/s^2 (p2os_driver.launch;
       0: the robot's own) -->
  <arg name="max_xaccel" default="0.0"/>
  <arg name="max_xdecel" default="0.0"/>
  <arg name="max_yawaccel" default="0.0"/>
  <arg name="max_yawdecel" default="0.0"/>
  <arg name="problem" default=""/>
  <arg name="domain" default=""/>
  <arg name="calibration_file" default=""/>
  <arg name="save_calibration" default="false"/>
  <!-- output: screen, or log (files in ROS_LOG_DIR); required: a node that dies ends the launch -->
  <arg name="output" default="screen"/>
  <arg name="required" default="false"/>
  <!-- respawn: the driver, Motion, Sensors, the Controller and the localizer are started
       again respawn_delay s after they die (not with required, which ends the launch
       instead). A respawned driver keeps the robot's odometry and a respawned localizer its
       map -> odom (docs/control.md); while the driver is gone, the robot's watchdog stops it -->
  <arg name="respawn" default="true"/>
  <arg name="respawn_delay" default="1.0"/>
  <arg name="respawns" value="$(eval arg('respawn') and not arg('required'))"/>
  <!-- driver_required: the driver's death ends the launch (default: as required) -->
  <arg name="driver_required" default="$(arg required)"/>
  <!-- clear_params: start each node with only the private parameters set here -->
  <arg name="clear_params" default="false"/>
  <include file="$(find p3dx_sokoban)/launch/p2os_driver.launch">
    <arg name="robot" value="$(arg robot)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="use_sonar" value="$(arg use_sonar)"/>
    <arg name="max_xaccel" value="$(arg max_xaccel)"/>
    <arg name="max_xdecel" value="$(arg max_xdecel)"/>
    <arg name="max_yawaccel" value="$(arg max_yawaccel)"/>
    <arg name="max_yawdecel" value="$(arg max_yawdecel)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="required" value="$(arg driver_required)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="respawn_delay" value="$(arg respawn_delay)"/>
    <arg name="clear_params" value="$(arg clear_params)"/>
  </include>
  <group ns="$(arg robot)">
    <node pkg="p3dx_sokoban" type="motion" name="motion" output="$(arg output)" required="$(arg required)" respawn="$(arg respawns)" respawn_delay="$(arg respawn_delay)" clear_params="$(arg clear_params)">
      <param name="rate" value="20.0"/>
      <param name="idle_rate" value="4.0"/>
      <!-- half a second without a movement from the Controller (20 Hz while it drives):
           stand still; a Controller that died leaves the robot at most this long moving -->
      <param name="move_timeout" value="0.5"/>
    </node>
    <node pkg="p3dx_sokoban" type="sensors" name="sensors" output="$(arg output)" required="$(arg required)" respawn="$(arg respawns)" respawn_delay="$(arg respawn_delay)" clear_params="$(arg clear_params)"/>
    <node pkg="p3dx_sokoban" type="controller" name="controller" output="$(arg output)" required="$(arg required)" respawn="$(arg respawns)" respawn_delay="$(arg respawn_delay)" clear_params="$(arg clear_params)">
      <param name="bridge_port" value="$(arg bridge_port)"/>
      <param name="bind_address" value="$(arg bind_address)"/>
      <param name="key_file" value="$(arg key_file)"/>
      <!-- the map's walls, so that the sonar guard of an advance ignores walls beside the way
           (set also when empty: a parameter an earlier launch left on the master would
           otherwise stay) -->
      <param name="problem" value="$(arg problem)"/>
      <param name="domain" value="$(arg domain)"/>
      <!-- with the localizer: a move waits while its map -> odom is older than this (s), so
           no move starts while a respawning localizer is down; 0 without one -->
      <param name="localizer_timeout" value="$(eval 1.0 if problem != '' else 0.0)"/>
    </node>
    <node if="$(eval problem != '')" pkg="p3dx_sokoban" type="localizer" name="localizer" output="$(arg output)" required="$(arg required)" respawn="$(arg respawns)" respawn_delay="$(arg respawn_delay)" clear_params="$(arg clear_params)">
      <param name="problem" value="$(arg problem)"/>
      <param name="domain" value="$(arg domain)"/>
      <!-- empty: this launch's first localizer starts at the start cell; it keeps its
           estimate here, and a respawned one goes on from it (roslaunch sets parameters
           once per launch, not per respawn) -->
      <rosparam param="saved_estimate">[]</rosparam>
      <param name="calibration_file" value="$(arg calibration_file)"/>
      <param name="save_calibration" value="$(arg save_calibration)"/>
    </node>
  </group>
</launch>
