"""map_frames node: the problem's floor on /map (nav_msgs/OccupancyGrid, latched) and a static
tf map -> ROBOT/odom at each robot's start cell, so rviz shows every robot's odometry in one
frame, and the view's legend on /map_legend (latched text markers). Works the same with the
simulator and with real robots (~problem: the PDDL problem).
Robots listed in ~localized (their localizer publishes map -> ROBOT/odom) get no static one."""

import rospy
import tf2_ros
from nav_msgs.msg import OccupancyGrid

from visualization_msgs.msg import Marker, MarkerArray

from p3dx_sokoban.frames import transform_message
from p3dx_sokoban.map_view import legend_lines, occupancy, odom_origins
from p3dx_sokoban.node_main import required_param
from p3dx_sokoban.names import ros_name
from p3dx_sokoban.sim.build import load_grid
from p3dx_sokoban import tcpros_guard


def text_marker(ns, marker_id, text, x, y, stamp, z=0.0, height=0.15):
    """White text in the map frame, facing the camera (rviz centres it on x, y)."""
    m = Marker(type=Marker.TEXT_VIEW_FACING, action=Marker.ADD, ns=ns, id=marker_id, text=text)
    m.header.stamp, m.header.frame_id = stamp, "map"
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    m.pose.orientation.w = 1.0
    m.scale.z = height
    m.color.r = m.color.g = m.color.b = m.color.a = 1.0
    return m


def legend_markers(grid, size, stamp):
    """The legend (map_view.LEGEND) as text markers under the map."""
    return MarkerArray(markers=[text_marker("legend", i, text, x, y, stamp, height=0.16)
                                for i, (x, y, text) in enumerate(legend_lines(grid, size))])


def main():
    tcpros_guard.init_node("map_frames")
    problem = required_param("problem", "the Sokoban PDDL problem")
    size = float(rospy.get_param("~cell_size", 0.5))
    grid = load_grid(problem, rospy.get_param("~domain", "") or None)
    stamp = rospy.Time.now()
    width, height, ox, oy, data = occupancy(grid, size)
    msg = OccupancyGrid()
    msg.header.stamp, msg.header.frame_id = stamp, "map"
    msg.info.map_load_time = stamp
    msg.info.resolution, msg.info.width, msg.info.height = size, width, height
    msg.info.origin.position.x, msg.info.origin.position.y = ox, oy
    msg.info.origin.orientation.w = 1.0
    msg.data = data
    pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    pub.publish(msg)
    legend_pub = rospy.Publisher("/map_legend", MarkerArray, queue_size=1, latch=True)
    legend_pub.publish(legend_markers(grid, size, stamp))
    localized = {ros_name(n) for n in str(rospy.get_param("~localized", "")).replace(",", " ").split()}
    transforms = []
    for name, (x, y, yaw) in odom_origins(grid, size).items():
        if ros_name(name) in localized:
            continue
        transforms.append(transform_message(stamp, "map", "%s/odom" % ros_name(name),
                                            (x, y, yaw)))
    if transforms:
        tf2_ros.StaticTransformBroadcaster().sendTransform(transforms)
    rospy.loginfo("map %dx%d cells; odom frames of %s" % (width, height,
                                                        ", ".join(t.child_frame_id for t in transforms)))
    rospy.spin()
