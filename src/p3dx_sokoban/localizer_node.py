"""localizer node: one robot's pose on the known map (p3dx_sokoban.localization's EKF over its
odometry and sonar), in the robot's namespace, the way AMCL runs beside a ROS robot (REP 105).

Parameters: ~problem (the Sokoban PDDL problem: its walls are the map, the robot's start cell
the initial pose), ~domain, ~robot (the PDDL player; default: from the namespace), ~cell_size,
~odom_frame_id (default ROBOT/odom), and the filter's settings by their names in
LocalizerSettings (e.g. ~sonar_noise, ~box_inset). It keeps its estimate (map -> odom and the
odometry scales) in ~saved_estimate, where a respawned localizer finds it.
~calibration_file: a YAML file of the robot's odometry calibration (OdometryCalibration: the
scales an earlier run on this floor learnt), its prior when the file is there; with
~save_calibration, what this run learns is written there (every CALIBRATION_PERIOD s,
and at shutdown), so each run starts where the last one left off. Subscribes `sensors` (SensorsData:
odometry and sonar together) and `known_boxes` (geometry_msgs/PoseArray in map: the boxes that
stand still during the move under way, which the Controller gets from Monitoring's model;
until the first, the problem's boxes): the walls and those boxes are the map. Publishes the
transform map -> ROBOT/odom with every reading, so that odom stays continuous and
map -> base_link is the estimate; `map_pose`
(geometry_msgs/PoseWithCovarianceStamped in map, as AMCL's amcl_pose); and `localization`
(std_msgs/String, latched, every 5 s and when the boxes change: echoes used and dropped,
landmark boxes, the odometry scales); and `odometry_scales` (OdometryScales, latched: the
scales and their std-devs, at the start and whenever they change by SCALES_CHANGE), in which
the Controller runs its moves.
"""
import dataclasses
import math
import os
import threading

import rospy
import yaml
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
from std_msgs.msg import String

from pelea.sokoban import cell_at, cell_centre
from p3dx_sokoban.frames import transform_message
from p3dx_sokoban.localization import (LocalizerSettings, PoseFilter, calibrated,
                                       calibration_of, parse_calibration, yaw_of)
from p3dx_sokoban.msg import OdometryScales, SensorsData
from p3dx_sokoban.node_main import required_param
from p3dx_sokoban.names import pddl_name, ros_name
from p3dx_sokoban.sim.build import load_grid
from p3dx_sokoban import tcpros_guard


# how often at most, and after how large a change (m, rad, scale), the estimate is kept on
# the parameter server for a respawned localizer (one XML-RPC call)
SAVE_PERIOD = 0.5
SAVE_CHANGE = 0.0005
CALIBRATION_PERIOD = 5.0
SCALES_CHANGE = 1e-4         # of a scale: 0.1 mm of a metre's move, 0.02 deg of a half turn


def read_calibration(path, robot):
    """The OdometryCalibration in the file at path, or None when there is no file (a robot
    not calibrated yet); a ValueError naming the file and what is wrong otherwise."""
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except FileNotFoundError:
        return None
    except (OSError, yaml.YAMLError) as e:
        raise ValueError("%s: %s" % (path, e)) from None
    if isinstance(data, dict) and data.get("robot") not in (None, robot):
        raise ValueError("%s: the calibration of %s, not of %s" % (path, data["robot"], robot))
    return parse_calibration(data, path)


def write_calibration(path, robot, calibration):
    """The calibration file, replaced at once (written beside it, then renamed), so that a
    localizer stopped mid-write leaves the previous one."""
    record = dict(robot=robot, **{k: round(v, 6) for k, v in
                                  dataclasses.asdict(calibration).items()})
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    partial = "%s.%d.partial" % (path, os.getpid())
    with open(partial, "w") as f:
        f.write("# odometry calibration of %s, as its localizer learnt it (p3dx_sokoban "
                "localization.OdometryCalibration)\n" % robot)
        yaml.safe_dump(record, f, default_flow_style=False, sort_keys=False)
    os.replace(partial, path)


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
    settings = settings_from_params()
    calibration_file = rospy.get_param("~calibration_file", "")
    save_calibration = bool(rospy.get_param("~save_calibration", False)) and calibration_file
    if calibration_file:
        try:
            prior = read_calibration(calibration_file, robot)
        except ValueError as e:
            rospy.logerr("localizer %s: calibration not used: %s" % (robot, e))
            prior = None
        if prior:
            settings = calibrated(settings, prior)
            rospy.loginfo("localizer %s: odometry calibration from %s: rotation scale %.4f "
                          "(sd %.4f), translation scale %.4f (sd %.4f)" % (
                              robot, calibration_file, settings.rotation_scale,
                              settings.scale_sd, settings.translation_scale,
                              settings.translation_scale_sd))
        elif not os.path.exists(calibration_file):
            rospy.loginfo("localizer %s: no odometry calibration in %s yet: scales 1"
                          % (robot, calibration_file))
    pose_filter = PoseFilter(lambda c: c not in grid.floor,
                             tuple(saved[:3]) if saved else start, cell, settings,
                             boxes=boxes)
    if saved:
        pose_filter.rotation_scale, pose_filter.translation_scale = saved[3:]
        rospy.loginfo("localizer %s: going on from the estimate an earlier localizer process "
                      "left: map -> odom %.3f %.3f %.2f deg" % (robot, saved[0], saved[1],
                                                               math.degrees(saved[2])))
    last_saved = [tuple(saved), -math.inf]
    broadcaster = tf2_ros.TransformBroadcaster()
    pose_pub = rospy.Publisher("map_pose", PoseWithCovarianceStamped, queue_size=10)
    state_pub = rospy.Publisher("localization", String, queue_size=1, latch=True)
    scales_pub = rospy.Publisher("odometry_scales", OdometryScales, queue_size=1, latch=True)
    scales_published = [None]

    def publish_scales(stamp):
        scales = (pose_filter.rotation_scale, pose_filter.translation_scale)
        last = scales_published[0]
        if last is not None and max(abs(a - b) for a, b in zip(scales, last)) < SCALES_CHANGE:
            return
        scales_published[0] = scales
        c = calibration_of(pose_filter)
        msg = OdometryScales(rotation=c.rotation_scale, rotation_sd=c.rotation_scale_sd,
                             translation=c.translation_scale,
                             translation_sd=c.translation_scale_sd)
        msg.header.stamp = stamp
        scales_pub.publish(msg)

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
        publish_scales(stamp)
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

    calibration_lock = threading.Lock()

    def keep_calibration(event=None):
        """Writes what the filter has learnt to the calibration file (every
        CALIBRATION_PERIOD and at shutdown: one at a time)."""
        with calibration_lock:
            try:
                write_calibration(calibration_file, robot, calibration_of(pose_filter))
            except OSError as e:
                rospy.logerr_throttle(60, "localizer %s: calibration not saved: %s"
                                      % (robot, e))

    def publish_state():
        state_pub.publish(String(data="echoes used %d, dropped %d; landmark boxes %d; "
                                 "odometry scales: rotation %.4f, translation %.4f" % (
                                     pose_filter.echoes_used, pose_filter.echoes_dropped,
                                     len(pose_filter.boxes), pose_filter.rotation_scale,
                                     pose_filter.translation_scale)))

    def on_boxes(msg):
        if msg.header.frame_id not in ("map", "/map"):
            rospy.logerr("localizer %s: known_boxes in frame '%s', not map: ignored"
                         % (robot, msg.header.frame_id))
            return
        pose_filter.set_boxes(cell_at(p.position.x, p.position.y, cell) for p in msg.poses)
        rospy.loginfo("localizer %s: landmark boxes %s" % (robot, " ".join(
            "%d,%d" % c for c in sorted(pose_filter.boxes)) or "none"))
        publish_state()

    if save_calibration:
        rospy.Timer(rospy.Duration(CALIBRATION_PERIOD), keep_calibration)
        rospy.on_shutdown(keep_calibration)
    publish_scales(rospy.Time.now())
    rospy.Subscriber("sensors", SensorsData, on_sensors, queue_size=10)
    rospy.Subscriber("known_boxes", PoseArray, on_boxes, queue_size=1)
    rospy.loginfo("localizer %s: on %s from %s, start %.2f %.2f" % (robot, problem, odom_frame,
                                                                    start[0], start[1]))
    rospy.spin()
