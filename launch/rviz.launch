<!-- rviz on a Sokoban problem: map_frames puts the floor on /map (and a legend on
     /map_legend) and each robot's odom frame at its start cell; rviz shows every robot's
     odometry and the simulator's ground truth, each robot and box labelled.
       roslaunch p3dx_sokoban rviz.launch problem:=$(rospack find p3dx_sokoban)/domains/experiment-2.pddl -->
<launch>
  <arg name="problem" default="$(find p3dx_sokoban)/domains/experiment-2.pddl"/>
  <arg name="domain" default=""/>  <!-- default: the domain file beside the problem -->
  <arg name="rviz" default="true"/>
  <!-- robots whose localizer publishes map -> ROBOT/odom (e.g. "player_01 player_02") -->
  <arg name="localized" default=""/>
  <arg name="output" default="screen"/>
  <arg name="required" default="false"/>
  <!-- clear_params: start each node with only the private parameters set here -->
  <arg name="clear_params" default="false"/>
  <node pkg="p3dx_sokoban" type="map_frames" name="map_frames" output="$(arg output)"
        required="$(arg required)" clear_params="$(arg clear_params)">
    <param name="problem" value="$(arg problem)"/>
    <param name="domain" value="$(arg domain)"/>
    <param name="localized" value="$(arg localized)"/>
  </node>
  <!-- rviz with the package's view (rviz/p3dx_sokoban.rviz) fitted to the problem: only its
       robots' displays, the camera on its map -->
  <node if="$(arg rviz)" pkg="p3dx_sokoban" type="rviz_view" name="rviz"
        args="--problem=$(arg problem) --domain=$(arg domain)"/>
</launch>
