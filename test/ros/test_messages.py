"""Our messages: MotorState, BatteryState and SonarArray are p2os_msgs' twins (same MD5 sums,
so a real p2os_driver can talk to our nodes); SensorsData has the thesis's four fields."""
import subprocess

import pytest

# p2os-protocol.md section 6.3 (p2os_msgs/msg/*.msg)
P2OS_MD5 = {"MotorState": "7a2f37ef2ba405f0c7a15cc72663d6f0",
            "BatteryState": "b72130f0e7ffec93b2b5f573eb2542cb",
            "SonarArray": "2984921c09aef26ad253c7629937a5bb"}


@pytest.mark.parametrize("name", sorted(P2OS_MD5))
def test_generated_class_has_the_p2os_md5(name):
    import p3dx_sokoban.msg as msgs
    assert getattr(msgs, name)._md5sum == P2OS_MD5[name]


@pytest.mark.parametrize("name", sorted(P2OS_MD5))
def test_rosmsg_md5_prints_the_p2os_sum(name):
    run = subprocess.run(["rosmsg", "md5", "p3dx_sokoban/" + name], capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == P2OS_MD5[name]


def test_sensors_data_fields():
    from p3dx_sokoban.msg import SensorsData
    assert SensorsData.__slots__ == ["sonar", "motor", "battery", "odometry"]
    assert SensorsData._slot_types == ["p3dx_sokoban/SonarArray", "p3dx_sokoban/MotorState",
                                       "p3dx_sokoban/BatteryState", "nav_msgs/Odometry"]


def test_sensors_data_serialisation_round_trip():
    from io import BytesIO
    from p3dx_sokoban.msg import SensorsData
    msg = SensorsData()
    msg.sonar.ranges = [0.5, 1.25, 5.0]
    msg.sonar.ranges_count = 3
    msg.motor.state = 1
    msg.battery.voltage = 12.5
    msg.odometry.header.frame_id = "player_01/odom"
    msg.odometry.pose.pose.position.x = 1.0
    msg.odometry.pose.pose.orientation.w = 1.0
    buffer = BytesIO()
    msg.serialize(buffer)
    copy = SensorsData()
    copy.deserialize(buffer.getvalue())
    assert copy == msg
