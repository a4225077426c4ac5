"""The simulator as a ROS node: parameters -> SimConfig, and the ground truth published on
/sim/ground_truth (p3dx_sokoban/GroundTruth), per robot on ROBOT/ground_truth
(nav_msgs/Odometry in the map frame) and as /sim/markers (visualization_msgs/MarkerArray),
for tests and rviz. ROBOT/close_serial_line (std_msgs/Duration) closes a robot's serial line
(its pty) for that long, as a USB-serial adapter that drops out."""
import math

import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Duration
from visualization_msgs.msg import Marker, MarkerArray

from p3dx_sokoban.msg import GroundTruth, JointPush, SimObject
from p3dx_sokoban.map_node import text_marker
from p3dx_sokoban.names import ros_name
from p3dx_sokoban.node_main import required_param
from p3dx_sokoban.sim.build import (SimConfig, box_offsets, build, load_grid, param_list,
                                    stuck_boxes)
from p3dx_sokoban.sim.server import DEFAULT_PTY_DIR, SerialFaults
from pelea.sokoban import cell_at
from p3dx_sokoban.sim.world import STONE_HALF, Faults
from p3dx_sokoban import tcpros_guard


def config_from_params():
    p = lambda name, default: rospy.get_param("~" + name, default)
    stuck = stuck_boxes(p("stuck_boxes", ""))
    return SimConfig(
        problem=p("problem", ""), domain=p("domain", "") or None,
        robots=param_list(p("robots", "")), pty_dir=p("pty_dir", DEFAULT_PTY_DIR),
        tcp_base_port=int(p("tcp_base_port", 0)), tcp_host=p("tcp_host", "127.0.0.1"),
        motors_start_enabled=bool(p("motors_start_enabled", False)),
        watchdog=float(p("watchdog", 2.0)), battery=float(p("battery", 13.0)),
        battery_drain=(float(p("battery_drain_per_s", 1e-4)),
                       float(p("battery_drain_per_m", 0.002))),
        world_faults=Faults(float(p("odom_noise", 0.0)), float(p("odom_drift", 0.0)),
                            float(p("wheel_slip", 0.0)), stuck, int(p("seed", 1)),
                            box_offsets(p("box_offsets", ""))),
        serial_faults=SerialFaults(float(p("serial_corrupt", 0.0)), float(p("serial_drop", 0.0)),
                                   int(p("seed", 1)) + 1,
                                   tuple(param_list(p("malformed_packets", "")))),
        extra_walls=param_list(p("extra_walls", "")), profile=p("profile", "ideal"))


def _pose2d(target, x, y, th):
    target.x, target.y, target.theta = x, y, th


def ground_truth_message(world, stamp):
    msg = GroundTruth()
    msg.header.stamp = stamp
    msg.header.frame_id = "map"
    for name, r in world.robots.items():
        o = SimObject(name=name, kind="robot")
        _pose2d(o.pose, r.x, r.y, r.th)
        _pose2d(o.odometry, r.odom_x, r.odom_y, r.odom_th)
        c = cell_at(r.x, r.y, world.cell)
        o.columns, o.rows = [c[0]], [c[1]]
        msg.robots.append(o)
    cells = world.box_cells()
    for name, box in world.boxes.items():
        o = SimObject(name=name, kind=box.kind)
        _pose2d(o.pose, box.x, box.y, 0.0)
        o.columns = [c for c, _ in cells[name]]
        o.rows = [r for _, r in cells[name]]
        msg.boxes.append(o)
    return msg


def joint_push_message(push):
    msg = JointPush(box=push["box"], robots=push["robots"])
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = "map"
    msg.command_times = [t if t is not None else float("nan") for t in push["times"]]
    msg.start_skew = push["skew"] if push["skew"] is not None else float("nan")
    return msg


def markers_message(truth, goals, cell=0.5):
    """The ground truth (a GroundTruth message) for rviz: robots (cylinders) and boxes (cubes
    over their cells; green when on their goal), each labelled with its name (a text marker
    above it). A view of the truth only, so that a replay draws the same from the bag."""
    out = MarkerArray()
    objects = list(truth.robots) + list(truth.boxes)
    for i, o in enumerate(objects):
        m = Marker()
        m.header.stamp, m.header.frame_id = truth.header.stamp, "map"
        m.ns, m.id, m.action = "sim", i, Marker.ADD
        m.pose.position.x, m.pose.position.y = o.pose.x, o.pose.y
        th = o.pose.theta
        m.pose.orientation.z, m.pose.orientation.w = math.sin(th / 2), math.cos(th / 2)
        if o.kind == "robot":
            m.type = Marker.CYLINDER
            m.scale.x = m.scale.y = 0.44
            m.scale.z = 0.25
            m.pose.position.z = 0.125
            m.color.r, m.color.g, m.color.b = 0.8, 0.1, 0.1
        else:
            m.type = Marker.CUBE
            # a big box is two cells long, along the axis its cells share a row or column
            # on (a box on its way covers one cell more)
            long_x = o.kind == "big" and len(set(o.rows)) == 1
            long_y = o.kind == "big" and not long_x
            m.scale.x = 2 * STONE_HALF + (cell if long_x else 0.0)
            m.scale.y = 2 * STONE_HALF + (cell if long_y else 0.0)
            m.scale.z = 0.3
            m.pose.position.z = 0.15
            on_goal = all(c in goals for c in zip(o.columns, o.rows))
            m.color.r, m.color.g, m.color.b = (0.1, 0.7, 0.1) if on_goal else (0.7, 0.5, 0.1)
        m.color.a = 0.9
        out.markers.append(m)
        out.markers.append(text_marker("labels", i, o.name, o.pose.x, o.pose.y,
                                       truth.header.stamp, z=0.55, height=0.15))
    return out



def truth_markers_main():
    """The truth_markers node (p3dx-replay): /sim/markers from a replayed /sim/ground_truth,
    the goals from ~problem."""
    tcpros_guard.init_node("truth_markers")
    grid = load_grid(required_param("problem", "the Sokoban PDDL problem of the bag's run"),
                     rospy.get_param("~domain", "") or None)
    pub = rospy.Publisher("/sim/markers", MarkerArray, queue_size=2)
    rospy.Subscriber("/sim/ground_truth", GroundTruth,
                     lambda truth: pub.publish(markers_message(truth, grid.goals)))
    rospy.spin()


def main():
    tcpros_guard.init_node("p3dx_sim")
    try:
        config = config_from_params()
        if not config.problem:
            raise ValueError("~problem is not set: give the Sokoban PDDL problem that is the "
                             "world")
        server = build(config, log=rospy.loginfo)
    except ValueError as e:            # a bad parameter: say which, and do not start
        rospy.logfatal("p3dx_sim: %s" % e)
        raise SystemExit(2)
    rate = float(rospy.get_param("~ground_truth_rate", 10.0))
    truth_pub = rospy.Publisher("/sim/ground_truth", GroundTruth, queue_size=10)
    marker_pub = rospy.Publisher("/sim/markers", MarkerArray, queue_size=2)
    odom_pubs = {name: rospy.Publisher("/%s/ground_truth" % ros_name(name), Odometry,
                                       queue_size=10) for name in server.world.robots}
    push_pub = rospy.Publisher("/sim/joint_pushes", JointPush, queue_size=10)

    def close_line(name, msg):
        try:
            server.close_serial_line(name, msg.data.to_sec())
        except ValueError as e:
            rospy.logerr("p3dx_sim: close_serial_line: %s" % e)

    for name in server.world.robots:
        rospy.Subscriber("/%s/close_serial_line" % ros_name(name), Duration,
                         lambda msg, name=name: close_line(name, msg), queue_size=1)
    period = 1.0 / rate if rate > 0 else math.inf
    next_publish = [0.0]
    pushes_published = [0]

    def on_step(world):
        for push in world.joint_pushes[pushes_published[0]:]:
            push_pub.publish(joint_push_message(push))
        pushes_published[0] = len(world.joint_pushes)
        if world.time + 1e-9 < next_publish[0]:
            return
        next_publish[0] = world.time + period
        stamp = rospy.Time.now()
        truth = ground_truth_message(world, stamp)
        truth_pub.publish(truth)
        marker_pub.publish(markers_message(truth, world.grid.goals, world.cell))
        for name, r in world.robots.items():
            odom = Odometry()
            odom.header.stamp = stamp
            odom.header.frame_id = "map"
            odom.child_frame_id = "%s/base_link_truth" % ros_name(name)
            odom.pose.pose.position.x, odom.pose.pose.position.y = r.x, r.y
            odom.pose.pose.orientation.z = math.sin(r.th / 2)
            odom.pose.pose.orientation.w = math.cos(r.th / 2)
            odom.twist.twist.linear.x, odom.twist.twist.angular.z = r.v, r.w
            odom_pubs[name].publish(odom)

    try:
        server.run(should_stop=rospy.is_shutdown, on_step=on_step)
    finally:
        server.close()
