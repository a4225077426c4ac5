<!-- The built-in P3-DX simulator: the world is a Sokoban PDDL problem.
     roslaunch p3dx_sokoban simulator.launch problem:=$(rospack find p3dx_sokoban)/domains/experiment-2.pddl
     Each robot's serial end appears at pty_dir/ROBOT (e.g. /tmp/p3dx_sokoban/player_01);
     tcp_base_port:=8101 also serves robot i on TCP port 8101+i, as MobileSim does. -->
<launch>
  <arg name="problem" default="$(find p3dx_sokoban)/domains/experiment-2.pddl"/>
  <arg name="domain" default=""/>  <!-- default: the domain file beside the problem -->
  <arg name="robots" default=""/>
  <arg name="pty_dir" default="/tmp/p3dx_sokoban"/>
  <arg name="tcp_base_port" default="0"/>
  <arg name="motors_start_enabled" default="false"/>
  <!-- how the robots move and report: ideal, maker-p3dx, slow-brake, p3dx, harsh (sim/profiles.py) -->
  <arg name="profile" default="ideal"/>
  <arg name="odom_noise" default="0.0"/>
  <arg name="wheel_slip" default="0.0"/>
  <arg name="serial_corrupt" default="0.0"/>
  <arg name="serial_drop" default="0.0"/>
  <!-- e.g. sync,first_sip,sonar,tcp_close,bad_checksums: protocol-breaking packets, once each (docs/robot-link.md) -->
  <arg name="malformed_packets" default=""/>
  <!-- the world unlike the problem (docs/localization.md): e.g. stone-01:0.05:0 (m, map
       frame), stone-01:2 (pushes it refuses), pos-5-4 (walls the map does not have) -->
  <arg name="box_offsets" default=""/>
  <arg name="stuck_boxes" default=""/>
  <arg name="extra_walls" default=""/>
  <node pkg="p3dx_sokoban" type="p3dx_sim" name="p3dx_sim" output="screen" required="true">
    <param name="problem" value="$(arg problem)"/>
    <param name="domain" value="$(arg domain)"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="pty_dir" value="$(arg pty_dir)"/>
    <param name="tcp_base_port" value="$(arg tcp_base_port)"/>
    <param name="motors_start_enabled" value="$(arg motors_start_enabled)"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="odom_noise" value="$(arg odom_noise)"/>
    <param name="wheel_slip" value="$(arg wheel_slip)"/>
    <param name="serial_corrupt" value="$(arg serial_corrupt)"/>
    <param name="serial_drop" value="$(arg serial_drop)"/>
    <param name="malformed_packets" value="$(arg malformed_packets)"/>
    <param name="box_offsets" value="$(arg box_offsets)"/>
    <param name="stuck_boxes" value="$(arg stuck_boxes)"/>
    <param name="extra_walls" value="$(arg extra_walls)"/>
  </node>
</launch>
