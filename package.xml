<?xml version="1.0"?>
<package format="3">
  <name>p3dx_sokoban</name>
  <version>0.1.0</version>
  <description>
    Automated planning controls Pioneer 3-DX robots that solve multi-agent Sokoban together:
    a rospy rebuild of the rosjava + PELEA system of R. Garcia Jerez (UC3M, 2014), with a
    p2os-compatible serial driver, a built-in P3-DX simulator and a Python port of PELEA.
  </description>
  <maintainer email="dev@p3dx-sokoban.invalid">p3dx_sokoban developers</maintainer>
  <license>GPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>

  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>

  <exec_depend>message_runtime</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-lxml</exec_depend>
  <exec_depend>python3-zmq</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- not in rosdep: the Fast Downward planner (PyPI up-fast-downward), which tools/setup.sh
       installs into the venv; only the planning side (Decision Support) needs it -->

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
