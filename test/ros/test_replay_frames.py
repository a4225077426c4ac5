"""A replay's tf (p3dx_sokoban/frames.py): rebuilt from the bag's odometry and map poses, it
is the tf the driver and the localiser published live."""
import math

import pytest

from p3dx_sokoban.localization import compose


def odometry(stamp, pose, robot="player_01"):
    from nav_msgs.msg import Odometry
    from p3dx_sokoban.frames import transform_message
    t = transform_message(stamp, "%s/odom" % robot, "%s/base_link" % robot, pose)
    msg = Odometry()
    msg.header, msg.child_frame_id = t.header, t.child_frame_id
    msg.pose.pose.position.x, msg.pose.pose.position.y = pose[:2]
    msg.pose.pose.orientation = t.transform.rotation
    return msg


def map_pose(stamp, pose):
    from geometry_msgs.msg import PoseWithCovarianceStamped
    msg = PoseWithCovarianceStamped()
    msg.header.stamp, msg.header.frame_id = stamp, "map"
    msg.pose.pose.position.x, msg.pose.pose.position.y = pose[:2]
    msg.pose.pose.orientation.z = math.sin(pose[2] / 2)
    msg.pose.pose.orientation.w = math.cos(pose[2] / 2)
    return msg


def planar(t):
    from p3dx_sokoban.localization import yaw_of
    return t.transform.translation.x, t.transform.translation.y, yaw_of(t.transform.rotation)


def frames():
    from p3dx_sokoban.frames import ReplayedFrames
    sent = []
    return ReplayedFrames(sent.append), sent


@pytest.mark.parametrize("map_pose_first", [False, True])
def test_map_to_odom_puts_the_odometry_of_the_same_stamp_on_the_estimate(map_pose_first):
    import rospy
    replayed, sent = frames()
    odom, estimate = (1.0, 0.5, 0.3), (2.2, 1.4, 1.9)
    stamp = rospy.Time(12, 500)
    calls = [lambda: replayed.on_odometry(odometry(stamp, odom)),
             lambda: replayed.on_map_pose(map_pose(stamp, estimate))]
    for call in (reversed(calls) if map_pose_first else calls):
        call()
    by_child = {t.child_frame_id: t for t in sent}
    assert sorted(by_child) == ["player_01/base_link", "player_01/odom"] and len(sent) == 2
    base = by_child["player_01/base_link"]
    assert base.header.frame_id == "player_01/odom" and base.header.stamp == stamp
    assert planar(base) == pytest.approx(odom)
    frame = by_child["player_01/odom"]
    assert frame.header.frame_id == "map" and frame.header.stamp == stamp
    # map -> odom -> base_link is the estimate
    assert compose(planar(frame), odom) == pytest.approx(estimate)


def test_a_map_pose_is_paired_only_with_the_odometry_of_its_own_stamp():
    import rospy
    replayed, sent = frames()
    replayed.on_odometry(odometry(rospy.Time(1), (0.0, 0.0, 0.0)))
    replayed.on_map_pose(map_pose(rospy.Time(2), (1.0, 0.0, 0.0)))
    assert [t.child_frame_id for t in sent] == ["player_01/base_link"]
    replayed.on_odometry(odometry(rospy.Time(2), (0.9, 0.0, 0.0)))
    assert sent[-1].child_frame_id == "player_01/odom"
    assert planar(sent[-1]) == pytest.approx((0.1, 0.0, 0.0))


def test_unpaired_messages_are_not_kept_without_bound():
    import rospy
    from p3dx_sokoban.frames import PAIRING_WINDOW
    replayed, _ = frames()
    for i in range(5 * PAIRING_WINDOW):
        replayed.on_map_pose(map_pose(rospy.Time(2 * i), (0.0, 0.0, 0.0)))
        replayed.on_odometry(odometry(rospy.Time(2 * i + 1), (0.0, 0.0, 0.0)))
    assert len(replayed.map_poses) == len(replayed.odometry) == PAIRING_WINDOW
