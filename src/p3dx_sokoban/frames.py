"""tf transforms of planar poses (REP 105 frames: map -> ROBOT/odom -> ROBOT/base_link), and
the replay_frames node that rebuilds a recorded run's tf from its bag.

Why a replay rebuilds tf instead of recording it: every transform on /tf is in the bag
already, as a message of another topic with the same stamp. odom -> base_link is the
driver's odometry (ROBOT/pose), map -> odom is the localiser's estimate (ROBOT/map_pose)
composed with the inverse of that odometry, the formula the localiser itself uses
(localization.map_to_odom). Not recording /tf takes a quarter of the bag's messages off the
run's CPU (docs/experiments.md, "Looking at a run afterwards").
"""
import math
import threading
from collections import OrderedDict

from geometry_msgs.msg import TransformStamped

from p3dx_sokoban.localization import map_to_odom, yaw_of

# How many recent odometry stamps a robot's frames keep to pair with its map pose: the two
# messages of one stamp arrive within a reading of each other.
PAIRING_WINDOW = 20


def transform_message(stamp, parent, child, pose):
    """geometry_msgs/TransformStamped parent -> child of the planar pose (x, y, yaw)."""
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
    t.transform.rotation.z, t.transform.rotation.w = math.sin(pose[2] / 2), math.cos(pose[2] / 2)
    return t


def planar_pose(pose):
    """(x, y, yaw) of a geometry_msgs/Pose."""
    return pose.position.x, pose.position.y, yaw_of(pose.orientation)


class ReplayedFrames:
    """One robot's tf from its replayed odometry (nav_msgs/Odometry) and map pose
    (PoseWithCovarianceStamped): odom -> base_link with each odometry message, map -> odom
    with each map pose once the odometry of its stamp is there (either may come first).
    rospy calls the two from threads of their own, hence the lock."""

    def __init__(self, send):
        self.send = send
        self.lock = threading.Lock()
        self.odometry = OrderedDict()            # stamp (ns) -> (odom frame, pose)
        self.map_poses = OrderedDict()           # stamp (ns) -> (map frame, pose) unpaired

    def on_odometry(self, msg):
        pose = planar_pose(msg.pose.pose)
        self.send(transform_message(msg.header.stamp, msg.header.frame_id, msg.child_frame_id,
                                    pose))
        key = msg.header.stamp.to_nsec()
        with self.lock:
            self.odometry[key] = (msg.header.frame_id, pose)
            _bound(self.odometry)
            if key in self.map_poses:
                self._send_map_to_odom(msg.header.stamp, self.map_poses.pop(key))

    def on_map_pose(self, msg):
        key = msg.header.stamp.to_nsec()
        entry = (msg.header.frame_id, planar_pose(msg.pose.pose))
        with self.lock:
            if key in self.odometry:
                self._send_map_to_odom(msg.header.stamp, entry)
            else:
                self.map_poses[key] = entry
                _bound(self.map_poses)

    def _send_map_to_odom(self, stamp, entry):
        map_frame, estimate = entry
        odom_frame, odom = self.odometry[stamp.to_nsec()]
        self.send(transform_message(stamp, map_frame, odom_frame, map_to_odom(estimate, odom)))


def _bound(entries):
    while len(entries) > PAIRING_WINDOW:
        entries.popitem(last=False)


def replay_frames_main():
    """The replay_frames node (p3dx-replay): tf from the replayed ROBOT/pose and
    ROBOT/map_pose of every robot in ~robots (ROS names, space-separated)."""
    import rospy
    import tf2_ros
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from p3dx_sokoban.node_main import required_param
    from p3dx_sokoban import tcpros_guard

    tcpros_guard.init_node("replay_frames")
    robots = str(required_param("robots", "the ROS names of the bag's robots")).split()
    broadcaster = tf2_ros.TransformBroadcaster()
    for robot in robots:
        frames = ReplayedFrames(broadcaster.sendTransform)
        rospy.Subscriber("/%s/pose" % robot, Odometry, frames.on_odometry, queue_size=20)
        rospy.Subscriber("/%s/map_pose" % robot, PoseWithCovarianceStamped, frames.on_map_pose,
                         queue_size=20)
    rospy.spin()
