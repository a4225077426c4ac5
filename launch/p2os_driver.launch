<!-- One robot's p2os-compatible driver, in the robot's namespace.
     roslaunch p3dx_sokoban p2os_driver.launch robot:=player_01 port:=/dev/ttyUSB0
     port: a device (/dev/ttyUSB0, the simulator's /tmp/p3dx_sokoban/ROBOT pty) or a pyserial
     URL such as socket://127.0.0.1:8101 (MobileSim, or this package's simulator over TCP). -->
<launch>
  <arg name="robot" default="player_01"/>
  <arg name="port" default="/tmp/p3dx_sokoban/$(arg robot)"/>
  <arg name="use_sonar" default="true"/>
  <!-- output: screen, or log (files in ROS_LOG_DIR); required: a node that dies ends the launch -->
  <arg name="output" default="screen"/>
  <arg name="required" default="false"/>
  <!-- respawn: start the driver again respawn_delay s after it dies (not with required). The
       new process keeps the robot's odometry (odometry_reset_at, below), so odom goes on
       where it was; while no driver runs, the robot's watchdog stops the robot -->
  <arg name="respawn" default="false"/>
  <arg name="respawn_delay" default="1.0"/>
  <!-- clear_params: start each node with only the private parameters set here -->
  <arg name="clear_params" default="false"/>
  <arg name="cmd_vel_timeout" default="0.5"/>
  <!-- the robot's accelerations and decelerations (m/s^2, rad/s^2; SETA, SETRA after
       connecting, as p2os_driver's ~max_xaccel...); 0: the robot's own (its FLASH, ARCOS's
       default 0.3 m/s^2 and 100 deg/s^2). The robot keeps each at most its CONFIG's *Top;
       robot_config then says what it uses -->
  <arg name="max_xaccel" default="0.0"/>
  <arg name="max_xdecel" default="0.0"/>
  <arg name="max_yawaccel" default="0.0"/>
  <arg name="max_yawdecel" default="0.0"/>
  <group ns="$(arg robot)">
    <node pkg="p3dx_sokoban" type="p2os_driver" name="p2os_driver" output="$(arg output)" required="$(arg required)" respawn="$(eval arg('respawn') and not arg('required'))" respawn_delay="$(arg respawn_delay)" clear_params="$(arg clear_params)">
      <param name="port" value="$(arg port)"/>
      <!-- 0: this launch's first driver process resets the robot's odometry (SETO) and sets
           the time it did; a respawned process finds that time here (roslaunch sets
           parameters once per launch, not per respawn) and keeps the odometry -->
      <param name="odometry_reset_at" value="0.0"/>
      <!-- likewise the motor state last asked for (-1: none), which a respawned driver asks
           the robot for again -->
      <param name="motor_state_wanted" value="-1"/>
      <param name="use_sonar" value="$(arg use_sonar)"/>
      <param name="cmd_vel_timeout" value="$(arg cmd_vel_timeout)"/>
      <param name="max_xaccel" value="$(arg max_xaccel)"/>
      <param name="max_xdecel" value="$(arg max_xdecel)"/>
      <param name="max_yawaccel" value="$(arg max_yawaccel)"/>
      <param name="max_yawdecel" value="$(arg max_yawdecel)"/>
      <param name="odom_frame_id" value="$(arg robot)/odom"/>
      <param name="base_link_frame_id" value="$(arg robot)/base_link"/>
    </node>
  </group>
</launch>
