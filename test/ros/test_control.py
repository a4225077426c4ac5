"""The control module with real parts: simulator + robot.launch (driver, Motion, Sensors,
Controller) on a private master; PELEA's bridge client over real TCP."""
import json
import math
import os
import random
import re
import socket
import subprocess
import time

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from pelea.bridge import BridgeClient, BridgeError
from pelea.transport import free_port
from p3dx_sokoban.msg import OdometryScales
from support import closed_by_peer, robot_truth, running_pid, wait_until, yaw_of

OPEN = "\n".join(["#" * 12] + ["#" + " " * 10 + "#"] * 4 + ["#    @     #"]
                 + ["#" + " " * 10 + "#"] * 4 + ["#" * 12])
START = (6, 6)


@pytest.fixture
def stack(launch, tmp_path, world_file, listen):
    return start_stack(launch, tmp_path, world_file(OPEN), listen)


def start_stack(launch, tmp_path, problem, listen, sim_args=(), stack_args=()):
    """Simulator on problem's floor and one whole robot stack (robot.launch with stack_args
    too); returns its topics, its bridge port and the robot stack's launch."""
    from p3dx_sokoban.msg import GroundTruth
    port = free_port()
    launch("simulator.launch", "problem:=" + problem, "pty_dir:=%s/pty" % tmp_path, *sim_args)
    stack_launch = launch("robot.launch", "robot:=player_01",
                          "port:=%s/pty/player_01" % tmp_path, "bridge_port:=%d" % port,
                          *stack_args)
    topics = {"truth": listen("/sim/ground_truth", GroundTruth),
              "truth_odom": listen("/player_01/ground_truth", Odometry),
              "state": listen("/player_01/bridge_state", String)}
    wait_until(lambda: topics["state"].get() and "listening" in topics["state"].get().data, 30,
               "the Controller to listen")
    topics["port"] = port
    topics["launch"] = stack_launch
    return topics


def connect(port, name="PLAYER-01"):
    return BridgeClient("127.0.0.1", port, name, connect_timeout=10, reply_timeout=60)


def test_pu001_rostopic_echo_sensors_shows_live_data(ros_node, stack):
    run = subprocess.run(["rostopic", "echo", "-n", "2", "/player_01/sensors"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert out.count("odometry:") == 2 and 'frame_id: "player_01/odom"' in out
    assert out.count("ranges_count: 16") == 2 and "voltage: 13" in out
    assert "state: 0" in out                         # motors off until the Controller is used
    seqs = [line.split()[1] for line in out.splitlines() if line.strip().startswith("seq:")]
    assert len(set(seqs)) > 1                        # two different, live messages


def rate_and_longest_gap(history):
    """Messages per second over a history of (receive time, message), and the longest gap."""
    times = [t for t, _ in history]
    gaps = [b - a for a, b in zip(times, times[1:])]
    return (len(times) - 1) / (times[-1] - times[0]), max(gaps)


def test_pu002_rostopic_pub_move_moves_the_robot(ros_node, stack, listen):
    """...and Motion sends cmd_vel at its full rate while moving, a slow keep-alive while not."""
    cmd_vel = listen("/player_01/cmd_vel", Twist)
    wait_until(lambda: len(cmd_vel.history) > 1
               and cmd_vel.history[-1][0] - cmd_vel.history[0][0] >= 2.0, 10,
               "2 s of cmd_vel while the robot stands still")
    idle = list(cmd_vel.history)
    assert all(m.linear.x == 0 and m.angular.z == 0 for _, m in idle)
    rate, gap = rate_and_longest_gap(idle)
    assert 2.5 < rate < 6 and gap < 0.5, (rate, gap)    # ~idle_rate 4 Hz, inside the 0.5 s timeout
    subprocess.run(["rostopic", "pub", "-1", "/player_01/cmd_motor_state",
                    "p3dx_sokoban/MotorState", "1"], check=True, timeout=60,
                   stdout=subprocess.DEVNULL)
    start = robot_truth(wait_until(stack["truth"].get, 10, "ground truth"), "player-01").pose
    pub = subprocess.Popen(["rostopic", "pub", "-r", "10", "/player_01/move",
                            "geometry_msgs/Twist", "{linear: {x: 0.2}}"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_until(lambda: robot_truth(stack["truth"].get(), "player-01").pose.x - start.x > 0.3,
                   20, "the robot to move 0.3 m")
    finally:
        pub.terminate()
        pub.wait(10)
    moving = [(t, m) for t, m in cmd_vel.history if m.linear.x == 0.2]
    rate, gap = rate_and_longest_gap(moving)
    assert rate > 12 and gap < 0.2, (rate, gap)         # ~rate 20 Hz
    # Motion falls back to "stand still" once move goes quiet
    wait_until(lambda: stack["truth_odom"].get().twist.twist.linear.x == 0.0, 5,
               "the robot to stop after move went quiet")


def test_forty_random_moves_end_on_their_grid_targets(ros_node, stack):
    client = connect(stack["port"])
    assert client.initial.ok and client.initial.sensors["motors"] == 1   # enabled on connect
    start = robot_truth(stack["truth"].get(), "player-01").pose
    rng = random.Random(5)
    cell, heading = list(START), 0
    errors = []
    for i in range(40):
        dx, dy = [(1, 0), (0, -1), (-1, 0), (0, 1)][heading]
        ahead = (cell[0] + dx, cell[1] + dy)
        if rng.random() < 0.5 and 2 <= ahead[0] <= 11 and 2 <= ahead[1] <= 10:
            report = client.advance(0.5, 0.3)
            cell = list(ahead)
        else:
            direction = rng.choice(["left", "right"])
            report = client.turn(direction, math.radians(45))
            heading = (heading + (1 if direction == "left" else 3)) % 4
        assert report.ok, (i, report.reason)
        s = report.sensors
        tx, ty = (cell[0] - START[0]) * 0.5, -(cell[1] - START[1]) * 0.5
        yaw = heading * math.pi / 2
        pos_error = math.hypot(s["x"] - tx, s["y"] - ty)
        yaw_error = abs(math.degrees(math.atan2(math.sin(s["yaw"] - yaw), math.cos(s["yaw"] - yaw))))
        errors.append(pos_error)
        assert pos_error < 0.01 and yaw_error < 1.0, (i, pos_error, yaw_error)
    time.sleep(0.25)
    truth = robot_truth(stack["truth"].get(), "player-01").pose
    # the odometry is the truth here (no faults): the robot is on its cell in the world too
    assert math.hypot(truth.x - start.x - tx, truth.y - start.y - ty) < 0.01
    assert sum(errors[20:]) / 20 < sum(errors[:20]) / 20 + 0.003        # no growth
    client.finish()


def test_the_stop_uses_the_robots_own_deceleration(ros_node, launch, tmp_path, world_file,
                                                    listen):
    """On a robot that brakes at 0.2 m/s^2 (profile slow-brake) the Controller takes the
    deceleration from the robot's CONFIG packet: an advance stops on its target without
    overshooting it (with the default 0.3 m/s^2 it would go 7 cm past and creep back)."""
    stack = start_stack(launch, tmp_path, world_file(OPEN), listen, ("profile:=slow-brake",))
    log = lambda: open(stack["launch"].log.name).read()
    wait_until(lambda: "braking as the robot's CONFIG says: 0.20 m/s^2" in log(), 15,
               lambda: "the Controller to take the CONFIG's deceleration:\n" + log()[-2000:])
    client = connect(stack["port"])
    start = robot_truth(stack["truth"].get(), "player-01").pose.x
    report = client.advance(0.5, 0.3)
    assert report.ok, report.reason
    travelled = [m.pose.pose.position.x - start for _, m in stack["truth_odom"].history
                 if m.header.stamp.to_sec() > 0]
    assert abs(travelled[-1] - 0.5) < 0.01, travelled[-1]
    assert max(travelled) < 0.5 + 0.01, max(travelled)          # no overshoot
    # and reports the robot's limits (for Monitoring's physical limit of the schedule)
    assert report.sensors["decel"] == pytest.approx(0.2, rel=0.05)     # then as it braked
    assert report.sensors["accel"] == pytest.approx(0.3)
    assert report.sensors["rot_decel"] == pytest.approx(math.radians(100), abs=0.01)
    client.finish()


def advance_in_truth(client, stack, heading):
    """An advance of one cell at 0.3 m/s: (its report, how far the robot went in the ground
    truth along heading (rad) when it ended, the furthest it went on the way)."""
    asked = time.monotonic()
    start = stack["truth_odom"].get().pose.pose.position
    report = client.advance(0.5, 0.3)
    gone = [(m.pose.pose.position.x - start.x) * math.cos(heading)
            + (m.pose.pose.position.y - start.y) * math.sin(heading)
            for t, m in stack["truth_odom"].history if t > asked]
    return report, gone[-1], max(gone)


def test_the_controller_learns_the_braking_lag_of_a_robot_that_reacts_late(
        ros_node, launch, tmp_path, world_file, listen):
    """On a robot whose commands act 0.15 s late (profile maker-p3dx; the default lag is
    0.06 s) the Controller learns the lag from its stops, for advances and turns, and then
    stops on its targets without rolling past them.

    What is asserted is the roll past the target in the ground truth, not that no move
    crept: with the launch's 0.06 s an advance rolls 27 mm past (0.09 s late at 0.3 m/s),
    while a stop that a busy host sends 20 ms late rolls 6 mm past, outside the 5 mm
    tolerance, and creeps back. Such a stop is the host's, not the lag's (runs: 1 first
    advance in 12 on a host with a core kept busy, 0 in 12 on a quiet one)."""
    stack = start_stack(launch, tmp_path, world_file(OPEN), listen, ("profile:=maker-p3dx",))
    log = lambda: open(stack["launch"].log.name).read()
    client = connect(stack["port"])
    # the first advance and the first turn: no stop has shown the lag yet, but each move's
    # start does (the robot speeds up from rest 0.15 s after the command), so even these
    # stop on their targets instead of rolling past them: with the launch's 0.06 s the
    # advance would roll 3 cm past and creep back, the turn 4 degrees. The turn may still
    # roll a degree past and creep back: this robot reports its heading in whole degrees
    # (its tolerance is 0.4), so the lag its start shows, 5 degrees on, is that coarse too
    # (runs: 89.7 to 91.1 degrees at most)
    report, ended, furthest = advance_in_truth(client, stack, 0.0)
    assert report.ok and abs(ended - 0.5) < 0.01 and furthest < 0.5 + 0.012, (
        report, ended, furthest)
    yaw = lambda m: math.degrees(yaw_of(m))
    asked = time.monotonic()
    start_yaw = yaw(stack["truth_odom"].get())
    assert client.turn("left", 0.8).ok
    turned = [yaw(m) - start_yaw for t, m in stack["truth_odom"].history if t > asked]
    assert max(turned) < 90 + 2.0 and abs(turned[-1] - 90) < 1.0, (max(turned), turned[-1])
    heading, rolls = math.pi / 2, []
    for _ in range(7):                           # twice round a square of one cell
        report, ended, furthest = advance_in_truth(client, stack, heading)
        assert report.ok and abs(ended - 0.5) < 0.01, (report, ended)
        rolls.append(furthest - 0.5)
        assert client.turn("left", 0.8).ok
        heading += math.pi / 2
    for kind in ("braking lag", "rot braking lag"):
        learnt = re.findall(r"bridge player_01: %s (\d+\.\d+) s" % kind, log())
        assert learnt and float(learnt[-1]) == pytest.approx(0.15, abs=0.02), (kind, learnt)
    # the advances after the first stop showed the lag land: none rolls 12 mm past its target
    report, ended, furthest = advance_in_truth(client, stack, heading)
    rolls.append(furthest - 0.5)
    assert report.ok and abs(ended - 0.5) < 0.01, (report, ended)
    assert max(rolls) < 0.012, rolls
    client.finish()


def raw(port):
    s = socket.create_connection(("127.0.0.1", port), timeout=15)
    return s


def read_reply(sock, timeout=15):
    sock.settimeout(timeout)
    data = b""
    while not data.endswith(b"\n"):
        chunk = sock.recv(65536)
        if not chunk:
            break
        data += chunk
    return [json.loads(line) for line in data.splitlines() if line.strip()]


HELLO = b'{"type": "hello", "version": 1, "client": "PLAYER-01"}\n'


@pytest.mark.parametrize("after_hello,payload,code", [
    (False, b"\x00\xff\x13garbage\n", "bad_json"),
    (False, b"x" * 70000, "oversized"),
    (False, b'{"type": "hello", "version": 7, "client": "PLAYER-01"}\n', "version"),
    (True, b'{"type": "teleport", "id": 1}\n', "unknown_type"),
    (True, b'{"type": "advance", "id": 1, "distance": 0.5}\n', "bad_request"),
    (True, b'{"type": "advance", "id": 1, "dist', "incomplete"),
])
def test_bad_input_gets_a_clear_error_and_the_server_keeps_serving(ros_node, stack,
                                                                    after_hello, payload, code):
    sock = raw(stack["port"])
    if after_hello:
        sock.sendall(HELLO)
        replies = read_reply(sock)
        while len(replies) < 2:
            replies += read_reply(sock)
        assert replies[0]["type"] == "hello" and replies[1]["type"] == "sensors"
    sock.sendall(payload)
    (error,) = read_reply(sock, timeout=15)
    assert error["type"] == "error" and error["code"] == code, error
    assert error["message"]
    assert closed_by_peer(sock)
    sock.close()
    wait_until(lambda: stack["state"].get().data == "error %s" % code, 10, "bridge_state error")
    client = connect(stack["port"])                     # and it serves the next Execution
    assert client.stand_still().ok
    client.finish()


def test_garbage_during_a_move_stops_the_robot(ros_node, stack):
    sock = raw(stack["port"])
    sock.sendall(HELLO)
    replies = []
    while len(replies) < 2:
        replies += read_reply(sock)
    sock.sendall(b'{"type": "advance", "id": 1, "distance": 2.0, "speed": 0.3}\n')
    wait_until(lambda: stack["truth_odom"].get().twist.twist.linear.x > 0.25, 10, "full speed")
    start = robot_truth(stack["truth"].get(), "player-01").pose.x
    sock.sendall(b"\xde\xad\xbe\xef\n")
    (error,) = read_reply(sock)
    assert error["code"] == "bad_json"
    wait_until(lambda: stack["truth_odom"].get().twist.twist.linear.x == 0.0, 3,
               "the robot to stop")
    stopped_at = robot_truth(stack["truth"].get(), "player-01").pose.x
    assert stopped_at - start < 1.0                    # it did not go on to the 2 m target
    sock.close()


def test_dropped_connection_stops_the_robot_and_a_reconnect_is_served(ros_node, stack):
    client = connect(stack["port"])
    client.send({"type": "advance", "id": 99, "distance": 2.0, "speed": 0.3})
    wait_until(lambda: stack["truth_odom"].get().twist.twist.linear.x > 0.25, 10, "full speed")
    client.close()                                      # Execution crashed mid-move
    wait_until(lambda: stack["truth_odom"].get().twist.twist.linear.x == 0.0, 3,
               "the robot to stop")
    again = connect(stack["port"])
    assert again.initial.ok
    again.finish()


def test_one_execution_at_a_time(ros_node, stack):
    first = connect(stack["port"], "PLAYER-01")
    with pytest.raises(BridgeError) as info:
        connect(stack["port"], "PLAYER-02")
    assert info.value.code == "busy"
    assert first.stand_still().ok                       # the first one is undisturbed
    takeover = connect(stack["port"], "PLAYER-01")      # the same Execution reconnecting
    assert takeover.stand_still().ok
    with pytest.raises(BridgeError):
        first.stand_still()
    takeover.finish()


def test_finish_closes_the_socket(ros_node, stack):
    client = connect(stack["port"])
    report = client.finish()
    assert report.ok and report.sensors["frame"] == "player_01/odom"
    wait_until(lambda: stack["state"].get().data == "closed", 10, "bridge_state closed")


def test_the_boxes_a_move_names_as_landmarks_reach_the_localizer(ros_node, launch, tmp_path,
                                                                  world_file, listen):
    from geometry_msgs.msg import PoseArray
    problem = world_file("#######\n#@  $.#\n#######")           # one stone, on pos-5-2
    topics = start_stack(launch, tmp_path, problem, listen, stack_args=("problem:=" + problem,))
    boxes = listen("/player_01/known_boxes", PoseArray)
    status = listen("/player_01/localization", String)
    wait_until(lambda: status.get() and "landmark boxes 1" in status.get().data, 30,
               "the localizer to start with the problem's stone")
    client = connect(topics["port"])
    try:
        # as if Monitoring had the stone on pos-5-2 and a big box on pos-6-2 and pos-7-2
        cells = [(2.0, -0.5), (2.5, -0.5), (3.0, -0.5)]
        assert client.turn("left", 0.8, landmarks=cells).ok
        msg = wait_until(boxes.get, 10, "known_boxes")
        assert msg.header.frame_id == "map"
        assert [(p.position.x, p.position.y) for p in msg.poses] == cells
        wait_until(lambda: "landmark boxes 3" in status.get().data, 10,
                   lambda: "the localizer to take them (%s)" % status.get().data)
        # a push of the only box: none stands still, and the localizer must drop them all
        # (keeping them, it would take the pushed box for a landmark that stays put)
        assert client.turn("right", 0.8, landmarks=[]).ok
        wait_until(lambda: "landmark boxes 0" in status.get().data, 10,
                   lambda: "the localizer to drop them (%s)" % status.get().data)
        assert boxes.get().poses == []
    finally:
        client.close()


def test_a_localizer_saves_what_it_learnt_of_the_odometry_and_the_next_starts_from_it(
        ros_node, launch, tmp_path, world_file, listen):
    """robot.launch calibration_file:= save_calibration:=true: the localizer writes the
    odometry scales it learnt (wheels that slip 1.5 %, a lap of a room whose walls the
    sonars see) to the file, and a stack started later with that file starts from them."""
    import yaml
    problem = world_file("#######\n#     #\n#@    #\n#     #\n#######")
    calibration = str(tmp_path / "calibration" / "player-01.yaml")
    topics = start_stack(launch, tmp_path, problem, listen, sim_args=("wheel_slip:=0.015",),
                         stack_args=("problem:=" + problem, "calibration_file:=" + calibration,
                                     "save_calibration:=true"))
    client = connect(topics["port"])
    try:
        # a lap of the room's middle row: 2 m east, a half turn, 2 m back, a half turn. A
        # turn's error shows in the heading, which the side sonars measure on the straight
        # after it (at rest the sonars measure it poorly: few discs face a wall squarely)
        for _ in range(2):
            assert client.advance(2.0, 0.3).ok
            assert client.turn("left", 0.8, quarters=2).ok
    finally:
        client.close()
    # written every 5 s, and once more as the localizer stops
    wait_until(lambda: os.path.exists(calibration), 10, "the calibration file")
    written = os.stat(calibration).st_mtime_ns
    topics["launch"].stop()
    assert os.stat(calibration).st_mtime_ns > written
    with open(calibration) as f:
        learnt = yaml.safe_load(f)
    assert learnt["robot"] == "player-01"
    # a lap, measured against the room's walls: both scales below 1, near the truth (0.985;
    # both 0.9852 when written), and known far better than the 3 % they started with
    # (0.8 %). The lap's ends face the wall 0.084 m away, below the sonar's minimum: were
    # those readings pulling the estimate towards the wall, the translation scale would
    # take it in (0.9904-0.9909 while they did)
    assert 0.980 < learnt["rotation_scale"] < 0.990, learnt
    assert 0.980 < learnt["translation_scale"] < 0.990, learnt
    assert learnt["rotation_scale_sd"] < 0.015 and learnt["translation_scale_sd"] < 0.015, learnt
    status = listen("/player_01/localization", String)
    scales = listen("/player_01/odometry_scales", OdometryScales)
    bridge_state = listen("/player_01/bridge_state", String)
    port = free_port()
    launch("robot.launch", "robot:=player_01", "port:=%s/pty/player_01" % tmp_path,
           "bridge_port:=%d" % port, "problem:=" + problem, "calibration_file:=" + calibration)
    said = wait_until(lambda: status.get() and "rotation" in status.get().data and
                      status.get().data, 30, "the second localizer's state")
    assert "odometry scales: rotation %.4f" % learnt["rotation_scale"] in said, said
    # ...and publishes them, and the Controller runs its moves in them
    published = wait_until(scales.get, 10, "odometry_scales")
    assert published.rotation == pytest.approx(learnt["rotation_scale"], abs=1e-3)
    assert published.translation == pytest.approx(learnt["translation_scale"], abs=1e-3)
    wait_until(lambda: bridge_state.get() and "listening" in bridge_state.get().data, 30,
               "the second Controller to listen")
    client = connect(port)
    try:
        near = lambda used: all(abs(used[k] - learnt[k]) < 1e-3
                                for k in ("rotation_scale", "translation_scale"))
        wait_until(lambda: near(client.stand_still().sensors), 10,
                   "the Controller to run its moves in the calibration's scales")
    finally:
        client.close()


def test_the_controller_runs_its_moves_in_the_odometry_scales_it_is_given(
        ros_node, launch, tmp_path, world_file, listen):
    """Wheels that slip 1.5 % and no localizer (so nothing judges a move again): in the
    odometry as it counts, a 2 m advance and a half turn end 30 mm and 2.7 deg short in the
    ground truth; with the true scales on odometry_scales (as a localizer publishes them, or
    rostopic pub), on target (within the moves' 5 mm and 0.4 deg)."""
    import rospy
    problem = world_file("#######\n#     #\n#@    #\n#     #\n#######")
    topics = start_stack(launch, tmp_path, problem, listen, sim_args=("wheel_slip:=0.015",))
    scales = rospy.Publisher("/player_01/odometry_scales", OdometryScales, queue_size=1,
                             latch=True)
    truth = topics["truth_odom"]
    client = connect(topics["port"])

    def lap_error():
        """How far short of 2 m (m) and of 180 deg (deg) the truth ends an advance and a
        half turn."""
        x0 = wait_until(truth.get, 10, "the ground truth").pose.pose.position.x
        assert client.advance(2.0, 0.3).ok
        x1 = truth.get().pose.pose.position.x
        yaw0 = yaw_of(truth.get())
        assert client.turn("left", 0.8, quarters=2).ok
        turned = math.degrees((yaw_of(truth.get()) - yaw0) % (2 * math.pi))
        return abs(x1 - x0) - 2.0, turned - 180.0

    def given(rotation, translation):
        scales.publish(OdometryScales(rotation=rotation, translation=translation))
        wait_until(lambda: (lambda s: (s["rotation_scale"], s["translation_scale"]) ==
                            (rotation, translation))(client.stand_still().sensors), 10,
                   "the Controller to take the scales")

    try:
        assert client.stand_still().sensors["rotation_scale"] == 1.0     # none yet
        short, turn = lap_error()
        assert -0.04 < short < -0.02 and -3.5 < turn < -2.0, (short, turn)
        given(0.985, 0.985)
        short, turn = lap_error()
        assert abs(short) < 0.008 and abs(turn) < 0.6, (short, turn)
    finally:
        client.close()
        scales.unregister()              # latched: the next tests' Controllers would take it


def test_a_stalled_advance_reports_where_it_stalled_before_it_backed_off(
        ros_node, launch, tmp_path, world_file, listen):
    # the stone stands 0.3 m further on than the problem says, and refuses to move: the push
    # meets it after 0.3 m of the 0.5, stalls, and backs off to the start
    problem = world_file("######\n#@$ .#\n######")
    topics = start_stack(launch, tmp_path, problem, listen,
                         sim_args=("box_offsets:=stone-01:0.3:0", "stuck_boxes:=stone-01:5"))
    client = connect(topics["port"])
    try:
        report = client.advance(0.5, 0.3)
        assert not report.ok and report.reason == "stalled", report
        assert report.sensors["stalled_x"] == pytest.approx(0.3, abs=0.015)
        assert abs(report.sensors["stalled_y"]) < 0.01
        assert abs(report.sensors["x"]) < 0.015                  # backed off to the start
        # a move that did not stall says nothing of it
        report = client.turn("left", 0.8)
        assert report.ok and "stalled_x" not in report.sensors
    finally:
        client.close()


def test_an_advance_into_a_cell_that_should_be_free_stops_at_what_is_there(
        ros_node, launch, tmp_path, world_file, listen):
    # player-01 faces one free cell, then a wall
    topics = start_stack(launch, tmp_path, world_file("#######\n#@ ####\n#######"), listen)
    client = connect(topics["port"])
    try:
        report = client.advance(1.0, 0.3, clear_ahead=True)      # the second cell: the wall
        assert not report.ok and report.reason == "blocked", report
        assert abs(report.sensors["x"]) < 0.02                   # it stopped before going
        report = client.advance(0.5, 0.3, clear_ahead=True)      # the free cell
        assert report.ok, report
        assert abs(report.sensors["x"] - 0.5) < 0.01
        truth = robot_truth(topics["truth"].get(), "player-01").pose
        assert abs(truth.x - 1.0) < 0.01                         # pos-3-2's centre
    finally:
        client.close()


def test_a_respawned_driver_and_localizer_go_on_from_where_the_robot_is(
        ros_node, launch, tmp_path, world_file, listen):
    """robot.launch respawns its nodes: a driver killed between moves keeps the robot's
    odometry (and motors), a localizer killed keeps its map -> odom, so the moves after each
    still end on their cells in the ground truth. The wheels slip 1.5 %, so map -> odom has
    moved centimetres from the start cell by then: starting afresh would put the robot off.
    Not 2 %: in this open room the sonars see the slip along the way only in the fourth cell,
    where the wall ahead is within 0.6 m, and what a first half turn lost of the heading only
    in the cell after it; 2 % of the first 1.5 m is the whole 3 cm a cell may be off, and
    runs ended 27-30 mm off there (1.5 %: 22.5 mm at most in 3 runs)."""
    import signal
    from geometry_msgs.msg import PoseWithCovarianceStamped
    problem = world_file(OPEN)
    topics = start_stack(launch, tmp_path, problem, listen, sim_args=("wheel_slip:=0.015",),
                         stack_args=("problem:=" + problem,))
    odom = listen("/player_01/pose", Odometry)
    estimate = listen("/player_01/map_pose", PoseWithCovarianceStamped)
    client = connect(topics["port"])
    start = robot_truth(wait_until(topics["truth"].get, 10, "ground truth"), "player-01").pose
    cell = [0, 0]                    # cells from the start, along x
    heading = [1]

    def advance_one_cell():
        report = client.advance(0.5, 0.3)
        assert report.ok, report
        cell[0] += heading[0]
        time.sleep(0.3)              # the ground truth of the robot standing still
        truth = robot_truth(topics["truth"].get(), "player-01").pose
        off = math.hypot(truth.x - start.x - 0.5 * cell[0], truth.y - start.y)
        assert off < 0.03, (cell, off)

    def respawn(node):
        old = running_pid(node)
        assert old is not None
        os.kill(old, signal.SIGKILL)
        wait_until(lambda: running_pid(node) not in (None, old), 30, node + " respawned")

    def jump_across_respawn(node, listener):
        """How far the pose on listener moved from its last message before node was killed
        to the first message from the respawned node (m)."""
        before = listener.get().pose.pose.position
        respawn(node)
        respawned = time.monotonic()
        after = wait_until(lambda: listener.history and listener.history[-1][0] > respawned
                           and listener.history[-1][1], 30,
                           "a message from the respawned " + node).pose.pose.position
        return math.hypot(after.x - before.x, after.y - before.y)

    try:
        for _ in range(4):
            advance_one_cell()
        # 1.5 % slip over 2 m, corrected where the wall ahead comes into the sonar's range:
        # map -> odom has moved centimetres from the start cell
        saved = ros_node.get_param("/player_01/localizer/saved_estimate")
        assert abs(saved[0] - start.x) > 0.015, (saved, start.x)

        # odom goes on where it was (a new driver would start it at 0 after SETO)
        assert jump_across_respawn("/player_01/p2os_driver", odom) < 0.01
        assert client.turn("left", 0.8, quarters=2).ok     # the new driver's motors are on
        heading[0] = -1
        advance_one_cell()

        # an advance asked for while the localizer is down (its map -> odom older than the
        # Controller's ~localizer_timeout, 1 s) waits for the respawned one: no move while
        # the stack is incomplete. The new estimate goes on where the old one was (a new
        # localizer would start at the start cell)
        before = estimate.get().pose.pose.position
        os.kill(running_pid("/player_01/localizer"), signal.SIGKILL)
        wait_until(lambda: time.monotonic() - estimate.history[-1][0] > 1.2, 10,
                   "the localizer's estimates to stop")
        killed = time.monotonic()
        advance_one_cell()
        first_t, first = next((t, m) for t, m in list(estimate.history) if t > killed)
        after = first.pose.pose.position
        assert math.hypot(after.x - before.x, after.y - before.y) < 0.01
        moving = [t for t, m in list(topics["truth_odom"].history)
                  if t > killed and abs(m.twist.twist.linear.x) > 0.02]
        assert moving and moving[0] > first_t, (moving[:1], first_t, killed)
        advance_one_cell()
    finally:
        client.close()


@pytest.mark.parametrize("then", ["wait", "finish"])
def test_a_move_that_pushes_nothing_is_reported_at_once_and_put_right_while_the_robot_waits(
        ros_node, launch, tmp_path, world_file, listen, then):
    """A guarded advance leaves no box behind, so its report does not wait for the
    localiser's ring at rest as a push's does (the next move starts from the newest estimate
    and snaps to the grid anyway); but a robot that then waits, or whose Execution finishes,
    is still put on its cell. The wheels slip 2 % down a corridor whose side walls show
    nothing along the way: the robot believes it is on its target, 4 cm short, until at rest
    its front sonars see the end wall 0.55 m ahead."""
    problem = world_file("########\n#@     #\n########")
    topics = start_stack(launch, tmp_path, problem, listen, sim_args=("wheel_slip:=0.02",),
                         stack_args=("problem:=" + problem,))
    client = connect(topics["port"])
    start = robot_truth(wait_until(topics["truth"].get, 10, "ground truth"), "player-01").pose

    def off_cell():
        truth = robot_truth(topics["truth"].get(), "player-01").pose
        return truth.x - start.x - 2.0, truth.y - start.y

    try:
        assert client.advance(2.0, 0.3, clear_ahead=True).ok
        # reported before the ring at rest showed the robot short (judged before its report,
        # as a push is, it would be on its cell by now)
        assert off_cell()[0] < -0.015, off_cell()
        on_cell = lambda: max(abs(e) for e in off_cell()) < 0.012
        if then == "wait":
            wait_until(on_cell, 10, lambda: "the robot to be put on its cell (%.3f %.3f m "
                       "off)" % off_cell())
        else:
            assert client.finish().ok
            assert on_cell(), off_cell()
    finally:
        client.close()


def test_a_turn_cut_off_stops_at_once_and_the_next_advance_first_turns_onto_the_grid(
        ros_node, stack):
    """The Execution goes away 20-40 degrees into a 90 degree turn (it was restarted, or it
    halts its robot): the Controller's emergency stop stands the robot still in about a
    third of the time its configured deceleration would take. The robot is left off its
    grid heading, nearer the one it started from; the next advance turns it onto that
    heading first and ends on the grid point ahead."""
    import threading
    client = connect(stack["port"])
    start = robot_truth(wait_until(stack["truth"].get, 10, "ground truth"), "player-01").pose
    outcome = {}

    def turn():
        try:
            outcome["report"] = client.turn("left", math.radians(45))
        except BridgeError as e:
            outcome["error"] = e
    turning = threading.Thread(target=turn)
    turning.start()
    yaw = lambda: yaw_of(stack["truth_odom"].get())
    wait_until(lambda: yaw() > math.radians(20), 10, "20 degrees of the turn")
    client.sock.shutdown(socket.SHUT_RDWR)
    cut = time.monotonic()
    turning.join(10)
    assert "error" in outcome, outcome                  # the turn never reported
    wait_until(lambda: time.monotonic() > cut + 1.0, 2, "a second after the cut")
    after = [(t, m) for t, m in stack["truth_odom"].history if t > cut]
    still = next(t for t, m in after if abs(m.twist.twist.angular.z) < 0.01) - cut
    # 45 deg/s braking at the top 300 deg/s^2 takes 0.15 s; at the configured 100 deg/s^2,
    # 0.45 s after a 0.05 s command lag
    assert still < 0.35, [(round(t - cut, 2), round(m.twist.twist.angular.z, 3))
                          for t, m in after]
    stopped_at = yaw()
    assert math.radians(21) < stopped_at < math.radians(42), math.degrees(stopped_at)
    client.close()
    client = connect(stack["port"])
    try:
        report = client.advance(0.5, 0.3)
        assert report.ok, report
        time.sleep(0.3)
        end = robot_truth(stack["truth"].get(), "player-01").pose
        assert (end.x - start.x, end.y - start.y) == (pytest.approx(0.5, abs=0.01),
                                                      pytest.approx(0.0, abs=0.01))
        assert abs(yaw()) < math.radians(1)
        assert "turning onto it before the advance" in open(stack["launch"].log.name).read()
    finally:
        client.close()


def killed_at_full_speed(topics, client, distance, node):
    """An advance of distance at 0.3 m/s, node killed (SIGKILL) once the robot is at full
    speed. Returns (the advance's report, the robot's start pose in the ground truth, the
    monotonic time of the kill)."""
    import signal
    import threading
    start = robot_truth(wait_until(topics["truth"].get, 10, "ground truth"), "player-01").pose
    result = {}
    mover = threading.Thread(target=lambda: result.update(
        report=client.advance(distance, 0.3)))
    mover.start()
    try:
        wait_until(lambda: topics["truth_odom"].get().twist.twist.linear.x > 0.29, 10,
                   "full speed")
        os.kill(running_pid(node), signal.SIGKILL)
        killed = time.monotonic()
    finally:
        mover.join(40)
    return result["report"], start, killed


def test_a_localizer_killed_mid_advance_stops_the_robot_and_it_goes_on_from_the_grid(
        ros_node, launch, tmp_path, world_file, listen):
    """The localizer dies at full speed in a 1.5 m advance: the Controller stops the robot
    once the localizer's map -> odom is older than ~localizer_timeout (1 s), waits for the
    respawned localizer, then takes the robot to the nearest grid point of its way (short
    of the advance's end), and the move reports no_sensors from there."""
    problem = world_file(OPEN)
    topics = start_stack(launch, tmp_path, problem, listen, stack_args=("problem:=" + problem,))
    client = connect(topics["port"])
    try:
        report, start, killed = killed_at_full_speed(topics, client, 1.5, "/player_01/localizer")
        assert not report.ok and report.reason == "no_sensors", report
        truth_odom = list(topics["truth_odom"].history)
        speeds = [(round(t - killed, 2), round(m.twist.twist.linear.x, 2))
                  for t, m in truth_odom if t > killed][::5]
        # braking once map -> odom is 1 s old (~localizer_timeout): below 0.2 m/s within
        # that and a third of a second of braking from 0.3 m/s at 0.3 m/s^2
        slowed = next(t for t, m in truth_odom if t > killed and m.twist.twist.linear.x < 0.2)
        assert slowed - killed < 1.0 + 0.6, speeds
        time.sleep(0.3)              # the ground truth of the robot standing still
        truth = robot_truth(topics["truth"].get(), "player-01").pose
        went = truth.x - start.x
        assert 0.3 < went < 1.4          # stopped short (not at 1.5 m), then onto the grid
        assert abs(went - 0.5 * round(went / 0.5)) < 0.02 and abs(truth.y - start.y) < 0.02
        assert client.advance(0.5, 0.3).ok
    finally:
        client.close()


def test_a_driver_killed_mid_advance_is_reported_where_the_robot_stopped(
        ros_node, launch, tmp_path, world_file, listen):
    """The driver dies 1 s into a 1 m advance: the robot drives on alone until its watchdog
    stops it, off the grid. Once the respawned driver delivers sensors again, the Controller
    takes the robot to the nearest grid point of its way and reports the move failed
    (no_sensors) with the pose where the robot then stands (ground truth), not where it was
    when the sensors stopped."""
    topics = start_stack(launch, tmp_path, world_file(OPEN), listen)
    client = connect(topics["port"])
    try:
        report, start, _ = killed_at_full_speed(topics, client, 1.0, "/player_01/p2os_driver")
        assert not report.ok and report.reason == "no_sensors", report
        time.sleep(0.3)              # the ground truth of the robot standing still
        truth = robot_truth(topics["truth"].get(), "player-01").pose
        went = truth.x - start.x
        assert went > 0.3                               # it drove on after the kill
        assert abs(went - 0.5 * round(went / 0.5)) < 0.01 and abs(truth.y - start.y) < 0.01
        assert math.hypot(report.sensors["x"] - went,
                          report.sensors["y"] - (truth.y - start.y)) < 0.02, (report, truth)
        # and the robot, with its new driver, obeys the next move
        assert client.advance(0.5, 0.3).ok
    finally:
        client.close()
