"""localizer node: one robot's pose on the known map (p3dx_sokoban.localization's EKF over its
odometry and sonar), in the robot's namespace, the way AMCL runs beside a ROS robot (REP 105).

Parameters: ~problem (the Sokoban PDDL problem: its walls are the map, the robot's start cell
the initial pose), ~domain, ~robot (the PDDL player; default: from the namespace), ~cell_size,
~odom_frame_id (default ROBOT/odom), and the filter's settings by their names in
LocalizerSettings (e.g. ~sonar_noise, ~box_inset). It keeps its estimate (map -> odom and the
odometry scales) in ~saved_estimate, where a respawned localizer finds it. Subscribes `sensors` (SensorsData:
odometry and sonar together) and `known_boxes` (geometry_msgs/PoseArray in map: the boxes that
stand still during the move under way, which the Controller gets from Monitoring's model;
until the first, the problem's boxes): the walls and those boxes are the map. Publishes the
transform map -> ROBOT/odom with every reading, so that odom stays continuous and
map -> base_link is the estimate; `map_pose`
(geometry_msgs/PoseWithCovarianceStamped in map, as AMCL's amcl_pose); and `localization`
(std_msgs/String, latched, every 5 s and when the boxes change: echoes used and dropped,
landmark boxes).
"""
import dataclasses
import math

import rospy
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
from std_msgs.msg import String

from pelea.sokoban import cell_at, cell_centre
from p3dx_sokoban.frames import transform_message
from p3dx_sokoban.localization import LocalizerSettings, PoseFilter, yaw_of
from p3dx_sokoban.msg import SensorsData
from p3dx_sokoban.node_main import required_param
from p3dx_sokoban.names import pddl_name, ros_name
from p3dx_sokoban.sim.build import load_grid
from p3dx_sokoban import tcpros_guard


# how often at most, and after how large a change (m, rad, scale), the estimate is kept on
# the parameter server for a respawned localizer (one XML-RPC call)
SAVE_PERIOD = 0.5
SAVE_CHANGE = 0.0005


def settings_from_params():
    defaults = LocalizerSettings()
    values = {}
    for f in dataclasses.fields(defaults):
        default = getattr(defaults, f.name)
        if isinstance(default, (int, float)):
            values[f.name] = type(default)(rospy.get_param("~" + f.name, default))
    return dataclasses.replace(defaults, **values)


def main():
    tcpros_guard.init_node("localizer")
    problem = required_param("problem", "the Sokoban PDDL problem whose map to use")
    robot = pddl_name(rospy.get_param("~robot", "") or rospy.get_namespace().strip("/"))
    cell = float(rospy.get_param("~cell_size", 0.5))
    grid = load_grid(problem, rospy.get_param("~domain", "") or None)
    starts = dict(grid.players)
    if robot not in starts:
        rospy.logfatal("robot '%s' is not a player of %s (players: %s)"
                       % (robot, problem, ", ".join(sorted(starts))))
        raise SystemExit(2)
    odom_frame = rospy.get_param("~odom_frame_id", "%s/odom" % ros_name(robot))
    start = cell_centre(starts[robot], cell) + (0.0,)
    boxes = [c for _, c in grid.stones] + [c for _, cells in grid.bigs for c in cells]
    # a localizer that roslaunch respawned goes on from the estimate the one that died left
    # (AMCL keeps its pose in ~initial_pose_* the same way); robot.launch empties it
    saved = rospy.get_param("~saved_estimate", [])
    if saved and (not isinstance(saved, list) or len(saved) != 5):
        rospy.logwarn("localizer %s: ~saved_estimate %r is not [x, y, yaw, rotation scale, "
                      "translation scale]: starting at the start cell" % (robot, saved))
        saved = []
    pose_filter = PoseFilter(lambda c: c not in grid.floor,
                             tuple(saved[:3]) if saved else start, cell,
                             settings_from_params(), boxes=boxes)
    if saved:
        pose_filter.rotation_scale, pose_filter.translation_scale = saved[3:]
        rospy.loginfo("localizer %s: going on from the estimate an earlier localizer process "
                      "left: map -> odom %.3f %.3f %.2f deg" % (robot, saved[0], saved[1],
                                                               math.degrees(saved[2])))
    last_saved = [tuple(saved), -math.inf]
    broadcaster = tf2_ros.TransformBroadcaster()
    pose_pub = rospy.Publisher("map_pose", PoseWithCovarianceStamped, queue_size=10)
    state_pub = rospy.Publisher("localization", String, queue_size=1, latch=True)
    last_state = [0.0]

    def on_sensors(msg):
        o = msg.odometry
        odom = (o.pose.pose.position.x, o.pose.pose.position.y, yaw_of(o.pose.pose.orientation))
        stamp = o.header.stamp
        pose_filter.update(odom, o.twist.twist.linear.x, o.twist.twist.angular.z,
                           stamp.to_sec(), list(msg.sonar.ranges))
        broadcaster.sendTransform(transform_message(stamp, "map", odom_frame,
                                                    pose_filter.map_to_odom()))
        pose = PoseWithCovarianceStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "map"
        px, py, pyaw = pose_filter.pose
        pose.pose.pose.position.x, pose.pose.pose.position.y = px, py
        pose.pose.pose.orientation.z = math.sin(pyaw / 2)
        pose.pose.pose.orientation.w = math.cos(pyaw / 2)
        cov = [0.0] * 36                     # x, y, z, roll, pitch, yaw, row-major
        for i, a in enumerate((0, 1, 5)):
            for j, b in enumerate((0, 1, 5)):
                cov[a * 6 + b] = pose_filter.cov[i][j]
        pose.pose.covariance = cov
        pose_pub.publish(pose)
        save_estimate(stamp.to_sec())
        if stamp.to_sec() - last_state[0] >= 5.0:
            last_state[0] = stamp.to_sec()
            publish_state()

    def save_estimate(now):
        """~saved_estimate, at most every SAVE_PERIOD and only when it changed."""
        values = tuple(pose_filter.map_to_odom()) + (pose_filter.rotation_scale,
                                                     pose_filter.translation_scale)
        previous, when = last_saved
        if now - when < SAVE_PERIOD or (previous and max(
                abs(a - b) for a, b in zip(values, previous)) < SAVE_CHANGE):
            return
        last_saved[:] = values, now
        rospy.set_param("~saved_estimate", [round(v, 6) for v in values])

    def publish_state():
        state_pub.publish(String(data="echoes used %d, dropped %d; landmark boxes %d" % (
            pose_filter.echoes_used, pose_filter.echoes_dropped, len(pose_filter.boxes))))

    def on_boxes(msg):
        if msg.header.frame_id not in ("map", "/map"):
            rospy.logerr("localizer %s: known_boxes in frame '%s', not map: ignored"
                         % (robot, msg.header.frame_id))
            return
        pose_filter.set_boxes(cell_at(p.position.x, p.position.y, cell) for p in msg.poses)
        rospy.loginfo("localizer %s: landmark boxes %s" % (robot, " ".join(
            "%d,%d" % c for c in sorted(pose_filter.boxes)) or "none"))
        publish_state()

    rospy.Subscriber("sensors", SensorsData, on_sensors, queue_size=10)
    rospy.Subscriber("known_boxes", PoseArray, on_boxes, queue_size=1)
    rospy.loginfo("localizer %s: on %s from %s, start %.2f %.2f" % (robot, problem, odom_frame,
                                                                    start[0], start[1]))
    rospy.spin()
