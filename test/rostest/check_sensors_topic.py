#!/usr/bin/python3
"""rostest node for sensors_topic.test: reads one SensorsData from the relative topic
'sensors' (so it lands in the group's robot namespace) and checks its fields."""
import unittest

import rospy
import rostest
from p3dx_sokoban.msg import SensorsData
from p3dx_sokoban import tcpros_guard


class SensorsTopic(unittest.TestCase):
    def test_sensors_data_arrives_in_the_robot_namespace(self):
        msg = rospy.wait_for_message("sensors", SensorsData, timeout=30.0)
        self.assertEqual(rospy.resolve_name("sensors"), "/player_01/sensors")
        self.assertEqual(msg.motor.state, 1)
        self.assertAlmostEqual(msg.battery.voltage, 12.5, places=5)
        self.assertEqual(list(msg.sonar.ranges), [2.5])
        self.assertEqual(msg.odometry.header.frame_id, "player_01/odom")


if __name__ == "__main__":
    tcpros_guard.init_node("check_sensors_topic")
    rostest.rosrun("p3dx_sokoban", "sensors_topic", SensorsTopic)
