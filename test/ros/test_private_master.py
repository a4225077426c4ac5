"""The node-level harness: a private rosmaster, this process as a node, real CLI tools."""
import subprocess

import rosgraph


def test_master_is_ours(rosmaster):
    assert rosgraph.is_master_online(rosmaster)
    assert rosmaster.startswith("http://127.0.0.1:") and not rosmaster.endswith(":11311")


def test_sensors_data_crosses_the_master(ros_node):
    """A SensorsData published by another process (rostopic pub) arrives here intact.
    (ROS names allow no '-': robot player-01 lives in namespace player_01.)"""
    from p3dx_sokoban.msg import SensorsData
    publisher = subprocess.Popen(
        ["rostopic", "pub", "-r", "10", "/player_01/sensors", "p3dx_sokoban/SensorsData",
         "{motor: {state: 1}, battery: {voltage: 12.25}, sonar: {ranges_count: 2, "
         "ranges: [0.5, 4.75]}, odometry: {header: {frame_id: player_01/odom}, "
         "pose: {pose: {position: {x: 1.5}, orientation: {w: 1.0}}}}}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        msg = ros_node.wait_for_message("/player_01/sensors", SensorsData, timeout=30)
    finally:
        publisher.terminate()
        publisher.wait(10)
    assert msg.motor.state == 1
    assert abs(msg.battery.voltage - 12.25) < 1e-6
    assert list(msg.sonar.ranges) == [0.5, 4.75]
    assert msg.odometry.header.frame_id == "player_01/odom"
    assert msg.odometry.pose.pose.position.x == 1.5
