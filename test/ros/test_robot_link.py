"""The robot link with real parts: the simulator node (ptys), the p2os-compatible driver node,
a real master, roslaunch; the test talks to them only through ROS topics."""
import math
import os
import signal
import time

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

from support import (DOMAINS, box_cells, closed_by_peer, kill_node, node_pid, robot_truth,
                     wait_until, yaw_of)

EXPERIMENT_2 = DOMAINS + "/experiment-2.pddl"


def start_robot(launch, tmp_path, robot="player_01", problem=EXPERIMENT_2, sim_args=(),
                driver_args=()):
    pty_dir = str(tmp_path / "pty")
    sim = launch("simulator.launch", "problem:=" + problem, "pty_dir:=" + pty_dir, *sim_args)
    driver = launch("p2os_driver.launch", "robot:=" + robot,
                    "port:=%s/%s" % (pty_dir, robot), *driver_args)
    return sim, driver


class Commander:
    """Publishes cmd_vel at 10 Hz from a background thread, as a teleop node would."""

    def __init__(self, rospy, robot):
        import threading
        self.pub = rospy.Publisher("/%s/cmd_vel" % robot, Twist, queue_size=1)
        self.twist = Twist()
        self.running = True
        self.thread = threading.Thread(target=self._loop, args=(rospy,), daemon=True)
        self.thread.start()

    def _loop(self, rospy):
        while self.running and not rospy.is_shutdown():
            self.pub.publish(self.twist)
            time.sleep(0.1)

    def drive(self, v, w=0.0):
        t = Twist()
        t.linear.x, t.angular.z = v, w
        self.twist = t

    def stop(self):
        self.drive(0.0)

    def close(self):
        self.running = False
        self.thread.join(2)
        self.pub.unregister()


def enable_motors(ros_node, robot, motor):
    from p3dx_sokoban.msg import MotorState
    pub = ros_node.Publisher("/%s/cmd_motor_state" % robot, MotorState, queue_size=1,
                             latch=True)
    pub.publish(MotorState(state=1))
    try:
        wait_until(lambda: motor.get() is not None and motor.get().state == 1, 10,
                   "motor_state 1 after cmd_motor_state 1")
    finally:
        pub.unregister()        # a latched message would reach the next test's driver too


def still(odom_listener, seconds=0.3):
    """True once the robot's reported velocity has been zero for a while."""
    recent = [m for t, m in odom_listener.history if t > time.monotonic() - seconds]
    return len(recent) >= 2 and all(abs(m.twist.twist.linear.x) < 1e-6 and
                                    abs(m.twist.twist.angular.z) < 1e-6 for m in recent)


@pytest.fixture
def topics(listen):
    from p3dx_sokoban.msg import GroundTruth, MotorState, SonarArray

    def make(robot="player_01"):
        return dict(pose=listen("/%s/pose" % robot, Odometry),
                    motor=listen("/%s/motor_state" % robot, MotorState),
                    sonar=listen("/%s/sonar" % robot, SonarArray),
                    truth=listen("/sim/ground_truth", GroundTruth),
                    truth_odom=listen("/%s/ground_truth" % robot, Odometry))
    return make


def test_sync_then_motors_enabled_through_cmd_motor_state(ros_node, launch, tmp_path, topics):
    t = topics()
    start_robot(launch, tmp_path)
    pose = wait_until(t["pose"].get, 30, "the driver's first pose")
    assert pose.header.frame_id == "player_01/odom"
    assert pose.child_frame_id == "player_01/base_link"
    assert pose.pose.covariance[0] == 1e-3 and pose.pose.covariance[35] == 1e3
    wait_until(t["motor"].get, 10, "motor_state")
    assert t["motor"].get().state == 0          # a P3-DX's motors are off after OPEN
    enable_motors(ros_node, "player_01", t["motor"])


def test_the_robots_config_packet_is_published_latched_in_si_units(ros_node, launch, tmp_path,
                                                                   listen):
    from p3dx_sokoban.msg import RobotConfig
    start_robot(launch, tmp_path, sim_args=("robots:=player_01",))
    config = listen("/player_01/robot_config", RobotConfig)
    msg = wait_until(config.get, 30, "robot_config")
    assert (msg.name, msg.robot_class, msg.subclass) == ("player_01", "Pioneer", "p3dx-sh")
    # the simulator's defaults: 0.3 m/s^2 both ways, 0.75 m/s, 100 deg/s and deg/s^2
    assert (msg.trans_accel, msg.trans_decel, msg.trans_vel_max) == pytest.approx((0.3, 0.3, 0.75))
    assert msg.rot_vel_max == pytest.approx(math.radians(100))
    assert msg.rot_decel == pytest.approx(math.radians(100))
    assert (msg.sip_cycle, msg.watchdog) == pytest.approx((0.1, 2.0))
    late = listen("/player_01/robot_config", RobotConfig)       # a late subscriber gets it too
    assert wait_until(late.get, 5, "the latched robot_config").trans_decel == msg.trans_decel


def test_accelerations_set_at_launch_are_what_the_robot_uses_and_its_config_says(
        ros_node, launch, tmp_path, topics, listen):
    from p3dx_sokoban.msg import RobotConfig
    t = topics()
    # the yaw deceleration asked for is above the robot's RotAccelTop (300 deg/s^2 on the
    # simulator): the robot keeps it at its top, as ARCOS does
    start_robot(launch, tmp_path, driver_args=(
        "max_xaccel:=0.8", "max_xdecel:=0.9", "max_yawaccel:=%r" % math.radians(200),
        "max_yawdecel:=10.0"))
    config = listen("/player_01/robot_config", RobotConfig)
    wait_until(lambda: config.get() is not None and config.get().trans_accel != 0.3, 30,
               "robot_config with the accelerations set")
    msg = config.get()
    assert (msg.trans_accel, msg.trans_decel) == pytest.approx((0.8, 0.9), abs=1e-3)
    assert msg.rot_accel == pytest.approx(math.radians(200), abs=1e-3)
    assert msg.rot_decel == pytest.approx(msg.rot_accel_top) == math.radians(300)
    # and the robot speeds up at it: from rest to 0.4 m/s in about 0.5 s (at ARCOS's default
    # 0.3 m/s^2 it takes 1.3 s), timed on the driver's odometry
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.5)
        wait_until(lambda: t["pose"].get().twist.twist.linear.x >= 0.4, 10, "0.4 m/s")
        cmd.stop()
        wait_until(lambda: still(t["pose"]), 10, "the robot to stand still")
    finally:
        cmd.close()
    speeds = [(m.header.stamp.to_sec(), m.twist.twist.linear.x) for _, m in t["pose"].history]
    top = next(i for i, (_, v) in enumerate(speeds) if v >= 0.4)
    ramp = [(stamp, v) for stamp, v in speeds[:top + 1] if v >= 0.05]
    (t0, v0), (t1, v1) = ramp[0], ramp[-1]
    assert len(ramp) >= 3 and (v1 - v0) / (t1 - t0) == pytest.approx(0.8, abs=0.15)


def test_cmd_vel_drives_the_robot_and_pose_follows_the_ground_truth(ros_node, launch, tmp_path,
                                                                     topics):
    t = topics()
    start_robot(launch, tmp_path)
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    start = robot_truth(wait_until(t["truth"].get, 10, "ground truth"), "player-01").pose
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.25)
        wait_until(lambda: t["pose"].get().pose.pose.position.x > 0.6, 15, "0.6 m forward")
        cmd.drive(0.0, math.radians(30))
        wait_until(lambda: yaw_of(t["pose"].get()) > math.radians(60), 15, "a 60 degree turn")
        cmd.stop()
        wait_until(lambda: still(t["pose"]), 10, "the robot to stand still")
    finally:
        cmd.close()
    time.sleep(0.25)    # one more ground-truth period, so both describe the resting robot
    truth = robot_truth(t["truth"].get(), "player-01")
    pose = t["pose"].get()
    # no faults: the robot's odometry is its true motion from the start cell
    assert pose.pose.pose.position.x == pytest.approx(truth.pose.x - start.x, abs=0.002)
    assert pose.pose.pose.position.y == pytest.approx(truth.pose.y - start.y, abs=0.002)
    assert yaw_of(pose) == pytest.approx(truth.pose.theta, abs=0.003)
    assert truth.pose.x - start.x > 0.6


def test_sonar_ranges_match_the_map(ros_node, launch, tmp_path, topics):
    """Experiment 2's player-01 stands at pos-2-2 facing +x; walls above (row 1) and left
    (column 1), floor down to row 6, player-02 five cells ahead. Ranges by hand from the
    P3-DX sonar poses (x, y, heading) of ARIA's p3dx-sh.p."""
    t = topics()
    start_robot(launch, tmp_path)
    wait_until(lambda: t["sonar"].get() and t["sonar"].get().ranges_count == 16, 30,
               "16 sonar readings")
    wait_until(lambda: len(t["sonar"].history) > 12, 10, "every sonar to have fired")
    sonar = t["sonar"].get()
    r = sonar.ranges
    expected = {
        0: 0.25 - 0.136,                                   # (69, 136, +90): the wall above
        7: (0.25 + 2.0) - 0.136,                           # (69, -136, -90): row 7's wall
        3: (0.25 - 0.027) / math.sin(math.radians(10)),    # (166, 27, +10): grazes row 1
        15: 0.25 - 0.136,                                  # (-157, 136, +90): above again
        # (-255, -27, -170): the west wall's face is 0.25 m behind the centre and the disc
        # sits 0.255 m behind it, already inside the wall: the minimum range, 0.1 m
        11: 0.1,
    }
    for index, value in expected.items():
        assert r[index] == pytest.approx(value, abs=0.003), "sonar %d" % index
    assert sonar.header.frame_id == "player_01/base_link"


OPEN_FLOOR = "\n".join(["#" * 14] + ["#@" + " " * 11 + "#"] + ["#" + " " * 12 + "#"] * 8
                       + ["#" * 14])


def test_one_percent_corrupted_bytes_never_produce_a_wrong_pose(ros_node, launch, tmp_path,
                                                                 topics, world_file):
    t = topics()
    start_robot(launch, tmp_path, problem=world_file(OPEN_FLOOR),
                sim_args=("serial_corrupt:=0.01",))
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.3, math.radians(-8))         # a wide curve to the right, into the open floor
        wait_until(lambda: t["truth_odom"].get() and t["pose"].get().pose.pose.position.x > 1.0,
                   20, lambda: "1 m of driving (pose %s, truth %s)" % (
                       t["pose"].get().pose.pose.position, t["truth_odom"].get().pose.pose))
        cmd.stop()
        wait_until(lambda: still(t["pose"]), 10, "the robot to stand still")
    finally:
        cmd.close()
    # every pose published on the way lies on the robot's true odometric path
    truth = [(s, m.odometry) for s, m in
             [(s, robot_truth(m, "player-01")) for s, m in t["truth"].history]]
    assert len(t["pose"].history) >= 15        # about 6 of 10 SIPs a second survive the noise
    worst = 0.0
    for stamp, pose in t["pose"].history:
        p = pose.pose.pose.position
        worst = max(worst, min(math.hypot(p.x - o.x, p.y - o.y) for _, o in truth))
    assert worst < 0.05        # 0.3 m/s x one ground-truth period; a wrong SIP would be metres
    time.sleep(0.25)
    final = robot_truth(t["truth"].get(), "player-01").odometry
    p = t["pose"].get().pose.pose.position
    assert (p.x, p.y) == (pytest.approx(final.x, abs=0.002), pytest.approx(final.y, abs=0.002))


def tcpros_port(node, topic):
    """(host, port) of a node's TCPROS server as a subscriber of topic learns it, or None
    while the node does not publish topic yet."""
    import xmlrpc.client
    import rosgraph
    try:
        uri = rosgraph.Master("/pytest").lookupNode(node)
        code, _, protocol = xmlrpc.client.ServerProxy(uri).requestTopic(
            "/pytest", topic, [["TCPROS"]])
    except (rosgraph.MasterError, OSError):
        return None
    return (protocol[1], protocol[2]) if code == 1 else None


def test_stray_connections_to_the_driver_do_not_cut_its_subscribers_off(
        ros_node, launch, tmp_path, topics):
    """rospy reads inbound handshakes one at a time with no timeout: one connection that sends
    no header (here an HTTP request, as rosmaster sends to the port of a node that died, and
    a silent one) would keep every later subscriber of the driver waiting for ever."""
    import socket
    _, driver = start_robot(launch, tmp_path)
    address = wait_until(lambda: tcpros_port("/player_01/p2os_driver", "/player_01/pose"), 30,
                         "the driver to publish its pose")
    http = socket.create_connection(address)
    http.sendall(b"POST /RPC2 HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 100\r\n\r\n")
    silent = socket.create_connection(address)
    try:
        t = topics()
        wait_until(t["pose"].get, 10, "the driver's first pose with two stray connections open")
        log = lambda: open(driver.log.name).read()
        wait_until(lambda: "inbound TCPROS connection from 127.0.0.1:%d closed: it is not "
                           "TCPROS" % http.getsockname()[1] in log(), 10,
                   lambda: "the driver's warning about the HTTP request:\n" + log())
        wait_until(lambda: "inbound TCPROS connection from 127.0.0.1:%d closed: it sent no "
                           "whole header within 5 s" % silent.getsockname()[1] in log(), 10,
                   lambda: "the driver's warning about the silent connection:\n" + log())
        assert closed_by_peer(http) and closed_by_peer(silent)
    finally:
        http.close()
        silent.close()


def test_driver_reconnects_after_the_simulator_restarts(ros_node, launch, tmp_path, topics):
    t = topics()
    sim, _ = start_robot(launch, tmp_path)
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    sim.stop()
    stopped = time.monotonic()
    wait_until(lambda: t["pose"].history[-1][0] < time.monotonic() - 1.0, 10,
               "poses to stop while the simulator is down")
    launch("simulator.launch", "problem:=" + EXPERIMENT_2, "pty_dir:=%s/pty" % tmp_path)
    wait_until(lambda: t["pose"].history[-1][0] > stopped + 1.0, 40,
               "poses again from the restarted simulator")
    # the new robot starts with its motors off; the driver asks again for what it was asked
    wait_until(lambda: t["motor"].history[-1][0] > stopped + 1.0 and t["motor"].get().state == 1,
               15, "motors on again after the reconnect")


def test_a_serial_line_closed_for_2_s_stops_the_robot_and_the_driver_goes_on_after_it(
        ros_node, launch, tmp_path, topics, world_file):
    """The simulator closes the robot's pty for 2 s (a USB-serial adapter that drops out)
    while the robot drives: the robot's watchdog stops it, the driver reopens the line by
    itself when it is back, odometry goes on from where the robot really is, and the motors
    are on again."""
    from std_msgs.msg import Duration
    wide = "#" * 30 + "\n#@" + " " * 27 + "#\n" + "#" * 30
    t = topics()
    start_robot(launch, tmp_path, problem=world_file(wide))
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    cut = ros_node.Publisher("/player_01/close_serial_line", Duration, queue_size=1)
    wait_until(lambda: cut.get_num_connections() > 0, 10, "the simulator on close_serial_line")
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.3)
        wait_until(lambda: t["truth_odom"].get().twist.twist.linear.x > 0.29, 15, "full speed")
        cut.publish(Duration(ros_node.Duration(2.0)))
        closed = time.monotonic()
        wait_until(lambda: t["pose"].history[-1][0] < time.monotonic() - 0.5, 5,
                   "poses to stop while the line is closed")
        wait_until(lambda: t["truth_odom"].get().twist.twist.linear.x == 0.0, 5,
                   "the robot to stop")
        stop_time = time.monotonic() - closed
        cmd.stop()
        wait_until(lambda: t["pose"].history[-1][0] > closed + 2.0, 20,
                   "poses again after the line is back")
        wait_until(lambda: t["motor"].history[-1][0] > closed + 2.0 and t["motor"].get().state == 1,
                   15, "motors on again after the reconnect")
        time.sleep(0.3)
        # the robot drove on alone until its watchdog stopped it: odometry says where it is
        p = t["pose"].get().pose.pose.position
        o = robot_truth(t["truth"].get(), "player-01").odometry
        assert (p.x, p.y) == (pytest.approx(o.x, abs=0.005), pytest.approx(o.y, abs=0.005))
        # and it obeys again
        cmd.drive(0.2)
        x0 = p.x
        wait_until(lambda: t["pose"].get().pose.pose.position.x > x0 + 0.1, 15,
                   "the robot to drive again")
    finally:
        cmd.close()
        cut.unregister()
    # watchdog 2 s after the last command that got through, then braking from 0.3 m/s
    assert 1.0 < stop_time < 2.0 + 1.0 + 0.3, stop_time


def test_killed_driver_leaves_a_robot_that_stops_within_the_watchdog_time(ros_node, launch,
                                                                           tmp_path, topics,
                                                                           world_file):
    wide = "#" * 30 + "\n#@" + " " * 27 + "#\n" + "#" * 30
    t = topics()
    start_robot(launch, tmp_path, problem=world_file(wide))
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.3)
        wait_until(lambda: t["truth_odom"].get().twist.twist.linear.x > 0.29, 15,
                   "full speed")
        kill_node("/player_01/p2os_driver", signal.SIGKILL)   # no STOP, no CLOSE
        killed = time.monotonic()
        wait_until(lambda: t["truth_odom"].get().twist.twist.linear.x == 0.0, 5,
                   "the robot to stop")
        stop_time = time.monotonic() - killed
    finally:
        cmd.close()
    # watchdog 2 s after the last command (sent at most 0.5 s before the kill), then 1 s of
    # braking from 0.3 m/s at 0.3 m/s^2
    assert stop_time < 2.0 + 1.0 + 0.3
    assert stop_time > 1.0                    # it was the watchdog, not something else


def push(ros_node, launch, tmp_path, topics, problem, robots, seconds):
    launch("simulator.launch", "problem:=" + problem, "pty_dir:=%s/pty" % tmp_path)
    listeners = {}
    for robot in robots:
        launch("p2os_driver.launch", "robot:=" + robot, "port:=%s/pty/%s" % (tmp_path, robot))
        listeners[robot] = topics(robot)
    for robot in robots:
        wait_until(listeners[robot]["pose"].get, 30, "%s's first pose" % robot)
        enable_motors(ros_node, robot, listeners[robot]["motor"])
    commanders = [Commander(ros_node, r) for r in robots]
    try:
        for c in commanders:
            c.drive(0.25)
        time.sleep(seconds)                   # the push itself: drive for a fixed time
        for c in commanders:
            c.stop()
        for robot in robots:
            wait_until(lambda: still(listeners[robot]["pose"]), 10, "%s to stop" % robot)
    finally:
        for c in commanders:
            c.close()
    return listeners[robots[0]]["truth"].get()


def test_a_stone_pushed_by_one_robot_moves(ros_node, launch, tmp_path, topics, world_file):
    truth = push(ros_node, launch, tmp_path, topics, world_file("########\n#@$    #\n########"),
                 ["player_01"], 2.5)
    assert box_cells(truth, "stone-01") == [(4, 2)]


BIG_BOX = "########\n#@B    #\n#@B    #\n########"


def test_a_big_box_pushed_by_one_robot_does_not_move(ros_node, launch, tmp_path, topics,
                                                     world_file):
    truth = push(ros_node, launch, tmp_path, topics, world_file(BIG_BOX), ["player_01"], 2.5)
    assert box_cells(truth, "big-01") == [(3, 2), (3, 3)]
    assert list(robot_truth(truth, "player-01").columns) == [2]      # stalled against it


def test_a_big_box_pushed_by_two_robots_moves(ros_node, launch, tmp_path, topics, world_file):
    truth = push(ros_node, launch, tmp_path, topics, world_file(BIG_BOX),
                 ["player_01", "player_02"], 2.5)
    assert box_cells(truth, "big-01") == [(4, 2), (4, 3)]


def test_driver_over_tcp_as_with_mobilesim(ros_node, launch, tmp_path, topics):
    """~port may be a pyserial URL: the driver reaches the simulator's TCP port directly
    (p2os_driver cannot: its ~use_tcp is ignored)."""
    from pelea.transport import free_port
    port = free_port()
    t = topics()
    launch("simulator.launch", "problem:=" + EXPERIMENT_2, "pty_dir:=%s/pty" % tmp_path,
           "tcp_base_port:=%d" % port)
    launch("p2os_driver.launch", "robot:=player_01", "port:=socket://127.0.0.1:%d" % port)
    wait_until(t["pose"].get, 30, "the first pose over TCP")
    enable_motors(ros_node, "player_01", t["motor"])
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.2)
        wait_until(lambda: t["pose"].get().pose.pose.position.x > 0.3, 15, "0.3 m over TCP")
    finally:
        cmd.close()


@pytest.mark.parametrize("transport", ["pty", "tcp"])
def test_malformed_packets_at_every_phase_never_end_the_driver(ros_node, launch, tmp_path,
                                                               topics, transport):
    """A garbled SYNC2 reply, a short first SIP, the SIP the robot maker's simulator sends
    after SONAR 1, 2 s of SIPs with bad checksums (over the pty) and, over TCP, the simulator
    closing the connection: the driver drops and counts each bad packet, rides out the noisy
    stretch without reconnecting, reconnects after the close, and goes on publishing, all in
    one process."""
    from pelea.transport import free_port
    t = topics()
    port = free_port()
    faults = "sync,first_sip,sonar" + (",tcp_close" if transport == "tcp" else ",bad_checksums")
    launch("simulator.launch", "problem:=" + EXPERIMENT_2, "pty_dir:=%s/pty" % tmp_path,
           "tcp_base_port:=%d" % port, "malformed_packets:=" + faults)
    url = "socket://127.0.0.1:%d" % port if transport == "tcp" else "%s/pty/player_01" % tmp_path
    driver = launch("p2os_driver.launch", "robot:=player_01", "port:=" + url)
    wait_until(lambda: t["sonar"].get() is not None and t["sonar"].get().ranges_count == 16,
               30, "sonar ranges from the driver")
    pid = node_pid("/player_01/p2os_driver")
    log = lambda: open(driver.log.name).read()
    wait_until(lambda: "(3 malformed packets on this link so far)" in log(), 10,
               lambda: "the third malformed packet dropped; driver log:\n" + log())
    assert "SYNC2 reply dropped (1 malformed packets" in log()
    assert "malformed SIP dropped (2 malformed packets" in log()
    assert "16 sonar readings but holds 35 bytes" in log()
    if transport == "tcp":
        wait_until(lambda: log().count("connected to robot player_01") == 2, 15,
                   lambda: "a reconnect after the simulator closed the connection:\n" + log())
        assert "retrying in" in log()
    else:
        wait_until(lambda: "only ones with bad checksums" in log(), 10,
                   lambda: "the noisy line noticed:\n" + log())
        wait_until(lambda: len(t["pose"].history) > 0 and
                   time.monotonic() - t["pose"].history[-1][0] < 0.3, 5, "poses again")
        connected = log().split("connected to robot player_01", 1)[1]
        assert "retrying in" not in connected and "connected to robot" not in connected
    seen = len(t["pose"].history)
    wait_until(lambda: len(t["pose"].history) >= seen + 10, 5, "poses after the faults")
    assert node_pid("/player_01/p2os_driver") == pid       # the same process throughout


def test_a_driver_shut_down_cleanly_stops_the_robot_at_once(ros_node, launch, tmp_path, topics,
                                                            world_file):
    """Ctrl-C on the driver: it sends STOP and CLOSE, so the robot brakes at once rather than
    after the 2 s watchdog."""
    wide = "#" * 30 + "\n#@" + " " * 27 + "#\n" + "#" * 30
    t = topics()
    _, driver = start_robot(launch, tmp_path, problem=world_file(wide))
    wait_until(t["pose"].get, 30, "the driver's first pose")
    enable_motors(ros_node, "player_01", t["motor"])
    cmd = Commander(ros_node, "player_01")
    try:
        cmd.drive(0.3)
        wait_until(lambda: t["truth_odom"].get().twist.twist.linear.x > 0.29, 15, "full speed")
        asked = time.monotonic()
        # Ctrl-C, not waiting for roslaunch to end (on a busy host that alone can take
        # seconds): the robot must stop while the driver shuts down
        os.killpg(driver.proc.pid, signal.SIGINT)
        wait_until(lambda: t["truth_odom"].get().twist.twist.linear.x == 0.0, 5,
                   "the robot to stop")
        assert time.monotonic() - asked < 1.0 + 0.6    # braking from 0.3 m/s takes 1 s
        driver.stop()
    finally:
        cmd.close()
