"""The Controller node: the bridge server of one robot (docs/bridge-protocol.md).

It accepts one Execution at a time over TCP (~bridge_port, default 9000, on ~bind_address),
and only one that proves it holds the mission key (~key_file; docs/security.md): without a
key the Controller listens on the loopback only. It then
enables the motors if they are off, reports the sensors, then serves advance / turn /
stand_still / finish requests, running each move (p3dx_sokoban.control.moves) against the
`sensors` topic and publishing the movement on `move` at ~control_rate. Where tf has map ->
ROBOT/odom (the localizer's estimate, or map_frames' start cell), each move runs in the map
frame as that transform stands when the move starts, its distance and angle in the odometry
scales the localizer publishes on `odometry_scales` (OdometryScales; 1 without one), and
reports give the pose in map. A
finished move is judged once more in the newest estimate (and corrected); after an advance
that stalls, the robot backs off to the grid point behind it before it reports. Any protocol error,
a dropped connection or silence stops the robot at once. `bridge_state` (latched
std_msgs/String) says "listening", "connected CLIENT", "closed" or "error CODE";
`known_boxes` (latched geometry_msgs/PoseArray in map) the centres of the boxes that stand
still during the move under way, as the request's `landmarks` names them (the localizer's
landmarks).
"""
import dataclasses
import math
import select
import socket
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import Pose, PoseArray, Twist
from std_msgs.msg import Empty, String

from pelea import bridge, keys
from pelea.pddl.reader import load_problem_and_domain
from pelea.sokoban import SokobanGrid
from p3dx_sokoban.localization import yaw_of
from p3dx_sokoban.control.moves import (Advance, BrakingEstimates, MoveSettings, Odom,
                                        ReadingOrigins, ScaledOdometry, Turn, backoff,
                                        front_range, guard_knows, guarded_front, in_frame,
                                        refinement, snap_angle, wrap)
from p3dx_sokoban.msg import MotorState, OdometryScales, RobotConfig, SensorsData
from p3dx_sokoban import tcpros_guard


def sensors_dict(msg, map_to_odom=None):
    """The report's 'sensors' object from a SensorsData (units: docs/bridge-protocol.md): the
    pose in the odom frame, or in map given map_to_odom (x, y, yaw)."""
    o = msg.odometry
    odom = odom_of(msg)
    if map_to_odom is not None:
        odom = in_frame(odom, map_to_odom)
    return {"stamp": o.header.stamp.to_sec(),
            "frame": "map" if map_to_odom is not None else o.header.frame_id,
            "x": odom.x, "y": odom.y, "yaw": odom.yaw, "linear": o.twist.twist.linear.x,
            "angular": o.twist.twist.angular.z, "motors": msg.motor.state,
            "battery": round(msg.battery.voltage, 3), "sonar": list(msg.sonar.ranges)}


def odom_of(msg):
    o = msg.odometry
    return Odom(o.pose.pose.position.x, o.pose.pose.position.y, yaw_of(o.pose.pose.orientation),
                o.twist.twist.linear.x, o.twist.twist.angular.z, o.header.stamp.to_sec(),
                front_range(msg.sonar.ranges))


class SessionEnded(Exception):
    """The connection is over (closed by the client, taken over, or after an error)."""


class Session:
    """One Execution's connection."""

    def __init__(self, node, sock, address, max_line=bridge.MAX_LINE):
        self.node = node
        self.sock = sock
        self.address = address
        self.reader = bridge.LineReader(max_line)
        self.pending = []
        self.client = None
        self.taken_over = False

    def send(self, message):
        try:
            self.sock.sendall(bridge.encode(message))
        except OSError as e:
            raise SessionEnded("send failed: %s" % e) from e

    def poll(self, timeout):
        """Read what arrives within timeout into self.pending; raises on errors/close."""
        if self.taken_over:
            raise SessionEnded("taken over by a new connection of %s" % self.client)
        readable, _, _ = select.select([self.sock], [], [], max(0.0, timeout))
        if readable:
            try:
                data = self.sock.recv(65536)
            except OSError as e:
                raise SessionEnded("receive failed: %s" % e) from e
            if not data:
                raise SessionEnded("the client closed the connection")
            self.pending += self.reader.feed(data)
        if self.reader.partial_expired():
            raise bridge.BridgeError("incomplete", "half a message and then %.0f s of silence"
                                     % bridge.PARTIAL_TIMEOUT)

    def next_message(self, idle_timeout, code="idle"):
        deadline = time.monotonic() + idle_timeout
        while not self.pending:
            if time.monotonic() > deadline:
                raise bridge.BridgeError(code, "no message for %.1f s" % idle_timeout)
            self.poll(min(0.1, max(0.0, deadline - time.monotonic())))
        return self.pending.pop(0)


STOP_TIMING = 0.002     # s: how finely the loop can time a stop (a poll's resolution)
LATE_STOP = 0.02        # s: a stop called later than this after it was due is logged
TF_RESUBSCRIBE = 2.0    # s without map -> odom before /tf is subscribed to again (wait_for_localizer)


class ControllerNode:
    def __init__(self):
        p = lambda name, default: rospy.get_param("~" + name, default)
        self.port = int(p("bridge_port", 9000))
        key_file = str(p("key_file", ""))
        self.key = keys.load(key_file) if key_file else None
        self.bind = bridge.listen_address(self.key is not None, str(p("bind_address", "")))
        self.handshake_slots = threading.BoundedSemaphore(bridge.MAX_PENDING_HANDSHAKES)
        self.control_rate = float(p("control_rate", 50.0))
        self.idle_timeout = float(p("idle_timeout", 600.0))
        self.motor_timeout = float(p("motor_timeout", 5.0))
        self.sensors_timeout = float(p("sensors_timeout", 1.0))
        # how long a move whose sensors stopped waits for them before it reports (a
        # respawned driver is back in 3-4 s)
        self.sensors_back_timeout = float(p("sensors_back_timeout", 10.0))
        # s: with a localizer (robot.launch sets it then), a map -> odom older than this
        # means the localizer is down (respawning): a move waits for it, up to
        # sensors_back_timeout; 0: no localizer to wait for (map_frames' static transform)
        self.localizer_timeout = float(p("localizer_timeout", 0.0))
        # s of standing still before a finished move is judged in the localiser's estimate:
        # its sonar ring fires every disc once in 0.35 s, and the estimate from a ring at
        # rest is the one to judge by (the move itself ends after still_time)
        self.localizer_settle = float(p("localizer_settle", 0.35))
        defaults = MoveSettings()
        self.settings = MoveSettings(**{k: float(p(k, v)) if isinstance(v, float) else int(p(k, v))
                                        for k, v in vars(defaults).items()})
        # the loop wakes when a stop is due (moves' stop_due): timed to a few milliseconds
        self.settings = dataclasses.replace(self.settings, step_period=STOP_TIMING)
        # the robot's own accelerations and decelerations (its CONFIG packet, which the
        # driver publishes) are used for the stop prediction and reported, unless the launch
        # sets them
        self.limits_from_launch = {k for k in ("braking_decel", "rot_braking_decel", "accel",
                                                "rot_accel") if rospy.has_param("~" + k)}
        # the braking lag (s from the stop command to the brakes acting) starts at
        # ~braking_lag and is learnt from every stop, unless ~learn_braking is false
        self.learn = bool(p("learn_braking", True))
        self.braking = BrakingEstimates(fixed=self.limits_from_launch)
        self.robot = rospy.get_namespace().strip("/") or "robot"
        self.lock = threading.Lock()
        self.latest = None
        self.latest_time = None
        self.session = None
        self.move_pub = rospy.Publisher("move", Twist, queue_size=1)
        self.e_stop_pub = rospy.Publisher("emergency_stop", Empty, queue_size=1)
        self.capped_speed = None         # the guarded advances' speed limit, once logged
        self.turn_ended = None           # odometry time the last move ended, if a turn
        self.motor_pub = rospy.Publisher("cmd_motor_state", MotorState, queue_size=1)
        self.state_pub = rospy.Publisher("bridge_state", String, queue_size=1, latch=True)
        self.boxes_pub = rospy.Publisher("known_boxes", PoseArray, queue_size=1, latch=True)
        self.published_boxes = None
        self.deferred = None             # (the last move, the sensors it ended on): judge_deferred
        rospy.Subscriber("sensors", SensorsData, self.on_sensors, queue_size=1)
        rospy.Subscriber("robot_config", RobotConfig, self.on_robot_config, queue_size=1)
        # the localizer's odometry scales: each move runs in those it learnt by its start
        self.odometry_scales = (1.0, 1.0)
        rospy.Subscriber("odometry_scales", OdometryScales, self.on_odometry_scales,
                         queue_size=1)
        self.tf = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        # the known map's walls (~problem, ~domain), so that an advance's sonar guard is not
        # stopped by a wall beside the way that a sonar's cone hears
        self.walls = None
        problem = str(p("problem", ""))
        if problem:
            _, domain, world = load_problem_and_domain(problem, str(p("domain", "")) or None)
            floor = SokobanGrid.from_problem(world, domain).floor
            self.walls = lambda cell: cell not in floor

    def on_odometry_scales(self, msg):
        self.odometry_scales = (msg.rotation, msg.translation)

    def scaled_odometry(self, msg):
        """The odometry from msg on, in the localizer's odometry scales as they stand now."""
        return ScaledOdometry(odom_of(msg), *self.odometry_scales)

    def odom(self, msg, frame, scaled, known=None, origins=None):
        """The robot's odometry in the move's frame (scaled: its ScaledOdometry); with
        known (guard_knows), its front range leaves out the readings that the known cells
        explain, from here or from where the move's ReadingOrigins say they were taken."""
        odom = in_frame(scaled(odom_of(msg)), frame)
        if known is None:
            return odom
        return guarded_front(odom, msg.sonar.ranges, known, self.settings.cell, origins)

    def map_to_odom(self, msg):
        """(x, y, yaw) of the transform map -> the odometry's frame as tf has it now, or None."""
        if msg is None:
            return None
        try:
            t = self.tf.lookup_transform("map", msg.odometry.header.frame_id, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                tf2_ros.ExtrapolationException):
            return None
        return (t.transform.translation.x, t.transform.translation.y, yaw_of(t.transform.rotation))

    def localizer_stamp(self, msg):
        """The stamp of the localizer's newest map -> odom, s (None: there is none): that of
        the SIP it last took in."""
        try:
            return self.tf.lookup_transform("map", msg.odometry.header.frame_id,
                                            rospy.Time(0)).header.stamp.to_sec()
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                tf2_ros.ExtrapolationException):
            return None

    def localizer_age(self, msg):
        """s since the localizer's newest map -> odom (None: there is none)."""
        stamp = self.localizer_stamp(msg)
        return None if stamp is None else rospy.get_time() - stamp

    def estimate_at_rest(self, session, move, msg, interruptible=False):
        """Wait until the localizer's map -> odom comes from a SIP ~localizer_settle after
        the first one that showed the robot at rest at the end of move (msg: the one that
        ended it): the localizer uses every sonar at rest once a ring period has passed since
        the robot stopped, so that estimate is the one to judge the stop by. At most
        twice ~localizer_settle; interruptible: or until a request comes."""
        at_rest = move.still_since
        if at_rest is None:            # ended without standing still (against its box)
            at_rest = msg.odometry.header.stamp.to_sec() - self.settings.still_time
        # the session is read meanwhile: a request that comes ends an interruptible wait
        self.wait_for_localizer_stamp(msg, at_rest + self.localizer_settle,
                                      2 * self.localizer_settle, lambda: session.poll(0.01),
                                      (lambda: session.pending) if interruptible else None)

    def wait_for_localizer_stamp(self, msg, wanted, timeout, pause, interrupted=None):
        """Until the localizer's newest map -> odom has taken in the SIP of stamp wanted (s),
        at most timeout s, or until interrupted() says so; pause() between looks."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if interrupted is not None and interrupted():
                return
            stamp = self.localizer_stamp(msg)
            if stamp is not None and stamp >= wanted:
                return
            pause()

    def localizer_down(self, msg):
        """Whether the robot has a localizer (~localizer_timeout > 0) and it is down."""
        if self.localizer_timeout <= 0:
            return False
        age = self.localizer_age(msg)
        return age is None or age > self.localizer_timeout

    def wait_for_localizer(self, msg):
        """Until the localizer's map -> odom is fresh again (it is respawning), up to
        ~sensors_back_timeout: no move starts while the robot's stack is incomplete. After
        TF_RESUBSCRIBE s without it, /tf is subscribed to again, once: rospy can lose a
        publisher of a topic that many publish (two publisherUpdates at once connect twice
        to it, and each side drops a different one of the two), and a localizer that runs
        is then never heard (seen: one run in 80, at the start)."""
        start = time.monotonic()
        deadline = start + self.sensors_back_timeout
        resubscribed = False
        age = None
        while time.monotonic() < deadline and not rospy.is_shutdown():
            age = self.localizer_age(msg)
            if age is not None and age <= self.localizer_timeout:
                return
            if not resubscribed and time.monotonic() - start > TF_RESUBSCRIBE:
                resubscribed = True
                rospy.logwarn("bridge %s: no map -> odom from the localizer for %.0f s: "
                              "subscribing to /tf again" % (self.robot, TF_RESUBSCRIBE))
                self.tf_listener.unregister()
                self.tf_listener = tf2_ros.TransformListener(self.tf)
            time.sleep(0.05)
        rospy.logwarn("bridge %s: the localizer's map -> odom is %s: the move runs on the "
                      "transform as it is" % (self.robot, "missing" if age is None else
                                              "%.1f s old" % age))

    def wait_for_estimate_of(self, msg, timeout=0.2):
        """Until the localizer's map -> odom has taken in msg's SIP, at most timeout s. The
        Controller and the localizer get each SIP at the same moment, and the transform
        comes a filter update later: a move that took the frame at once would start from
        the SIP before, and right after a stop that is the estimate before the stop's sonar
        correction (seen: a half turn 2.3 degrees short, which the localizer had measured,
        driven on as if it were square, into the wall beside its row)."""
        self.wait_for_localizer_stamp(msg, msg.odometry.header.stamp.to_sec(), timeout,
                                      lambda: time.sleep(0.002))

    def on_robot_config(self, msg):
        reported = {"braking_decel": msg.trans_decel, "rot_braking_decel": msg.rot_decel,
                    "accel": msg.trans_accel, "rot_accel": msg.rot_accel}
        # a deceleration that stops have shown is kept: the CONFIG of a respawned driver
        # need not say how the robot brakes
        changes = {k: v for k, v in reported.items()
                   if v > 0 and k not in self.limits_from_launch and not self.braking.knows(k)}
        if changes:
            self.settings = dataclasses.replace(self.settings, **changes)
            rospy.loginfo("bridge %s: braking as the robot's CONFIG says: %.2f m/s^2, "
                          "%.0f deg/s^2 (accelerating at %.2f m/s^2, %.0f deg/s^2)" % (
                              self.robot, self.settings.braking_decel,
                              math.degrees(self.settings.rot_braking_decel),
                              self.settings.accel, math.degrees(self.settings.rot_accel)))

    def learn_braking(self, move):
        """The braking lag and deceleration as this move's stop showed them, with the latest
        stops' (moves.BrakingEstimates), for the next moves' stop predictions; unless the
        launch fixed them (~learn_braking false; a ~*decel param)."""
        if not self.learn:
            return
        before = self.settings
        self.settings = self.braking.learned(self.settings, move)
        old, new = getattr(before, move.decel_field), getattr(self.settings, move.decel_field)
        if abs(new - old) >= 0.05 * old:
            rospy.loginfo("bridge %s: %s %.3f (this stop braked at %.3f)" % (
                self.robot, move.decel_field.replace("_", " "), new, move.decel_shown))
        old, new = getattr(before, move.lag_field), getattr(self.settings, move.lag_field)
        if abs(new - old) >= 0.005:
            rospy.loginfo("bridge %s: %s %.3f s (%s)" % (
                self.robot, move.lag_field.replace("_", " "), new,
                "this stop showed %.3f s" % move.lag_shown if move.lag_shown is not None
                else "this move's start showed %.3f s" % move.start_lag))

    def on_sensors(self, msg):
        with self.lock:
            self.latest, self.latest_time = msg, time.monotonic()

    def fresh_sensors(self, wait=0.0):
        deadline = time.monotonic() + wait
        while True:
            with self.lock:
                msg, when = self.latest, self.latest_time
            if msg is not None and time.monotonic() - when <= self.sensors_timeout:
                return msg
            if time.monotonic() >= deadline or rospy.is_shutdown():
                return None
            time.sleep(0.02)

    def state(self, text):
        rospy.loginfo("bridge %s: %s" % (self.robot, text))
        self.state_pub.publish(String(data=text))

    def stop_robot(self):
        self.move_pub.publish(Twist())

    def halt_robot(self):
        """A move cut off (its Execution gone or halted, or it sent something mid-move):
        stop as fast as the robot can (the driver's E_STOP), not at its configured
        deceleration, so that a robot of a joint push does not push on alone for a
        second."""
        rospy.logwarn("bridge %s: the move was cut off: emergency stop" % self.robot)
        self.stop_robot()
        self.e_stop_pub.publish(Empty())

    # --- the server ---------------------------------------------------------------------
    def serve_forever(self):
        # a Controller that was restarted (roslaunch respawn) may find the robot still
        # moving on the last command of the one that died: stop it first
        self.stop_robot()
        listener = socket.create_server((self.bind, self.port), reuse_port=False)
        listener.settimeout(0.5)
        if self.key is None:
            self.state("listening on %s:%d (no key_file: local Executions only; for remote "
                       "ones give key_file:=FILE, made by pelea-keys init DIR)"
                       % (self.bind, self.port))
        else:
            self.state("listening on %s:%d (mission key %s)"
                       % (self.bind, self.port, keys.fingerprint(self.key)))
        while not rospy.is_shutdown():
            try:
                sock, address = listener.accept()
            except socket.timeout:
                continue
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            threading.Thread(target=self.handle, args=(sock, address), daemon=True).start()
        listener.close()

    def handshake(self, sock, address):
        """The hello exchange (bridge.ServerHandshake) within HANDSHAKE_TIMEOUT and with short
        lines: (the Session, None), or (the Session, the BridgeError) when it failed (logged
        with the peer's address; refuse() answers it), or (None, None) when the peer left."""
        session = Session(self, sock, address, max_line=bridge.HANDSHAKE_MAX_LINE)
        shake = bridge.ServerHandshake(self.key, self.robot)
        deadline = time.monotonic() + bridge.HANDSHAKE_TIMEOUT
        try:
            while not shake.done:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise bridge.BridgeError("handshake_timeout", "no verified hello within "
                                             "%.0f s" % bridge.HANDSHAKE_TIMEOUT)
                session.send(shake.receive(session.next_message(remaining,
                                                                "handshake_timeout")))
        except bridge.BridgeError as e:
            rospy.logwarn("bridge %s: refused %s:%d (client %r): %s"
                          % (self.robot, address[0], address[1], shake.client, e))
            return session, e
        except SessionEnded as e:
            rospy.logwarn("bridge %s: %s:%d left during the handshake: %s"
                          % (self.robot, address[0], address[1], e))
            return None, None
        session.client = shake.client
        session.reader.max_line = bridge.MAX_LINE
        return session, None

    def refuse(self, session, error):
        """A failed handshake's error to its peer. A stranger's failure neither stops the
        robot nor touches the connected Execution: nothing of it is kept."""
        try:
            session.send({"type": "error", "code": error.code, "message": error.message})
        except SessionEnded:
            pass
        with self.lock:
            idle = self.session is None
        if idle:
            self.state("error %s" % error.code)

    def handle(self, sock, address):
        try:
            if not self.handshake_slots.acquire(blocking=False):
                rospy.logwarn("bridge %s: %d handshakes pending: closed the connection from "
                              "%s:%d" % (self.robot, bridge.MAX_PENDING_HANDSHAKES, *address[:2]))
                return
            try:
                session, refused = self.handshake(sock, address)
            finally:
                # free before the peer hears the outcome, so that a client that connects
                # right after it finds the slot free
                self.handshake_slots.release()
            if refused is not None:
                self.refuse(session, refused)
            elif session is not None:
                self.run_session(session)
        finally:
            try:
                sock.close()
            except OSError:
                pass

    def run_session(self, session):
        """An authenticated Execution: take the robot (or take over its own earlier
        connection), report, serve."""
        address = session.address
        failed = False
        try:
            with self.lock:
                current = self.session
                if current is not None and current.client != session.client:
                    raise bridge.BridgeError("busy", "Execution '%s' is connected to this robot"
                                             % current.client)
                if current is not None:
                    # a reconnect of the same Execution (its old connection died silently)
                    current.taken_over = True
                    try:
                        current.sock.shutdown(socket.SHUT_RDWR)
                    except OSError:
                        pass
                self.session = session
            self.state("connected %s from %s:%d" % (session.client, address[0], address[1]))
            session.send(self.start_report())
            self.serve(session)
        except bridge.BridgeError as e:
            with self.lock:
                mine = self.session is session
            if mine:
                self.stop_robot()
            rospy.logwarn("bridge %s: %s from %s: %sclosing" % (
                self.robot, e, address[0], "stopping the robot and " if mine else ""))
            try:
                session.send({"type": "error", "code": e.code, "message": e.message})
            except SessionEnded:
                pass
            failed = True
            if mine:
                self.state("error %s" % e.code)
        except SessionEnded as e:
            self.stop_robot()
            rospy.logwarn("bridge %s: %s: robot stopped" % (self.robot, e))
        finally:
            with self.lock:
                if self.session is session:
                    self.session = None
            if not session.taken_over and not failed:
                self.state("closed")

    def ready_sensors(self, enable):
        """The newest sensors once the motors are on, each waited for up to ~motor_timeout:
        (msg, None), or (the newest msg or None, "no_sensors" or "motors_off"). enable: motors
        that are off are enabled (a session's start, thesis step 2); otherwise (before a move)
        they are only waited for: a driver that was respawned enables them again itself."""
        msg = self.fresh_sensors(wait=self.motor_timeout)
        if msg is None:
            return None, "no_sensors"
        if msg.motor.state == 0:
            if enable:
                self.motor_pub.publish(MotorState(state=1))
            deadline = time.monotonic() + self.motor_timeout
            while time.monotonic() < deadline:
                msg = self.fresh_sensors(wait=0.5) or msg
                if msg.motor.state == 1:
                    break
                time.sleep(0.05)
            else:
                return msg, "motors_off"
        return msg, None

    def start_report(self):
        """Thesis step 2: enable the motors if they are off, then the first report."""
        msg, reason = self.ready_sensors(enable=True)
        return self.report(None, msg if reason else self.still_sensors(msg), reason)

    def still_sensors(self, msg, wait=2.0):
        """The sensors once the robot stands still (within wait s; the newest otherwise):
        the first report of a session says where the robot stopped, also when the session
        follows one that broke off mid-move."""
        deadline = time.monotonic() + wait
        s = self.settings
        moving = lambda msg: (abs(msg.odometry.twist.twist.linear.x) >= s.still_linear or
                              abs(msg.odometry.twist.twist.angular.z) >= s.still_angular)
        while moving(msg) and time.monotonic() < deadline and not rospy.is_shutdown():
            self.stop_robot()
            time.sleep(0.05)
            msg = self.fresh_sensors(wait=0.5) or msg
        return msg

    def report(self, request_id, msg, reason, seconds=0.0, ended=None, corrections=0,
               stalled_at=None):
        """ended: the wall-clock time the move ended (default now): Monitoring measures how
        late the report reaches it (docs/bridge-protocol.md); corrections: how often the
        robot crept to its target after the stop; stalled_at: where an advance stalled
        before the robot backed off (as far as it pushed its box)."""
        sensors = {}
        if msg is not None:
            settings = self.settings
            sensors = dict(sensors_dict(msg, self.map_to_odom(msg)), accel=settings.accel,
                           decel=settings.braking_decel, rot_accel=settings.rot_accel,
                           rot_decel=settings.rot_braking_decel,
                           rotation_scale=self.odometry_scales[0],
                           translation_scale=self.odometry_scales[1])
            if stalled_at is not None:
                sensors.update(stalled_x=stalled_at.x, stalled_y=stalled_at.y)
        return {"type": "sensors", "id": request_id, "status": "failed" if reason else "ok",
                "reason": reason, "move_seconds": round(seconds, 3),
                "ended": round(time.time() if ended is None else ended, 3),
                "corrections": corrections, "sensors": sensors}

    def serve(self, session):
        self.deferred = None
        while not rospy.is_shutdown():
            if self.deferred is not None:
                self.judge_deferred(session)
            request = bridge.check_request(session.next_message(self.idle_timeout))
            kind = request["type"]
            if self.deferred is not None and (kind in ("stand_still", "finish") or
                                              not moves_no_box(request)):
                # the robot stays, or pushes a box next: a push starts from its estimate and
                # leaves the box where it ends, so the last move is judged first
                self.judge_deferred(session, until_done=True)
            if kind in ("stand_still", "finish"):
                self.stop_robot()
                session.send(self.report(request["id"], self.fresh_sensors(wait=1.0), None))
                if kind == "finish":
                    session.sock.shutdown(socket.SHUT_RDWR)
                    rospy.loginfo("bridge %s: execution finished: socket closed" % self.robot)
                    return
                continue
            try:
                report = self.perform(session, request)
            except (SessionEnded, bridge.BridgeError):
                self.halt_robot()
                raise
            session.send(report)

    def judge_deferred(self, session, until_done=False):
        """The last move, which left no box behind (perform), judged once the robot has
        stood still for ~localizer_settle, in the localiser's newest estimate, and corrected
        if that puts it off its target, unless a request comes first (until_done: whatever
        comes): a move then starts from the newest estimate, and a push, a stand_still or a
        finish has it judged first (serve)."""
        move, ended_on = self.deferred
        busy = lambda: session.pending and not until_done
        self.estimate_at_rest(session, move, ended_on, interruptible=not until_done)
        if busy():
            return              # kept for a push, stand_still or finish; a move drops it
        self.deferred = None
        msg = self.fresh_sensors()
        if msg is None or self.localizer_down(msg):
            return
        fresh = self.map_to_odom(msg)
        scaled = self.scaled_odometry(msg)
        odom = lambda msg: in_frame(scaled(odom_of(msg)), fresh)
        correction = fresh and refinement(move, odom(msg), self.settings)
        if not correction:
            return
        rospy.loginfo("bridge %s: at rest, the localiser's newest estimate puts the robot "
                      "off its last target: correcting" % self.robot)
        status = "running"
        while status == "running" and not busy() and not rospy.is_shutdown():
            msg = self.fresh_sensors()
            if msg is None:
                break
            v, w, status = correction.step(odom(msg), rospy.get_time())
            self.command_until_next_step(session, v, w, correction)
        self.stop_robot()
        if status == "running":       # a request came: it starts once the robot stands
            self.still_sensors(self.fresh_sensors(wait=0.5) or msg)

    def command_until_next_step(self, session, v, w, move):
        """Command (v, w), and read the session until the move's next control step: after
        a period, or when its stop is due if that is sooner (at 45 deg/s a 50 Hz step is
        0.9 deg, more than a turn's tolerance)."""
        twist = Twist()
        twist.linear.x, twist.angular.z = v, w
        self.move_pub.publish(twist)
        period = 1.0 / self.control_rate
        due = move.stop_due
        session.poll(period if due is None else min(period, max(STOP_TIMING, due)))

    def publish_boxes(self, cells):
        """The boxes that stand still during this move, for the localizer (and rviz); only
        when they differ from the last ones (the topic is latched, so a localizer that
        starts later gets those)."""
        cells = [tuple(c) for c in cells]
        if cells == self.published_boxes:
            return
        self.published_boxes = cells
        boxes = PoseArray()
        boxes.header.stamp, boxes.header.frame_id = rospy.Time.now(), "map"
        for x, y in cells:
            pose = Pose()
            pose.position.x, pose.position.y, pose.orientation.w = x, y, 1.0
            boxes.poses.append(pose)
        self.boxes_pub.publish(boxes)

    def perform(self, session, request):
        start = time.monotonic()
        self.deferred = None
        if "landmarks" in request:
            self.publish_boxes(request["landmarks"])
        msg, reason = self.ready_sensors(enable=False)
        if reason:
            return self.report(request["id"], msg, reason)
        if self.localizer_timeout > 0:
            self.wait_for_localizer(msg)
            msg = self.fresh_sensors() or msg
            self.wait_for_estimate_of(msg)
        # the move's frame, for its distance to go and its stop; it steers by the newest
        # estimate (Move.step)
        in_map = self.map_to_odom(msg)
        frame = in_map or (0.0, 0.0, 0.0)
        # and its distance and angle in the odometry scales the localiser has learnt
        scaled = self.scaled_odometry(msg)
        # a guarded advance in the map frame leaves out the echoes of the map's walls and of
        # the boxes the request names (occupied)
        guarded = request["type"] == "advance" and request.get("clear_ahead", False)
        known = (guard_knows(self.walls, request.get("occupied", ()), self.settings.cell)
                 if guarded and in_map is not None else None)
        origins = ReadingOrigins() if known is not None else None
        odom = lambda msg: self.odom(msg, frame, scaled, known, origins)
        yaw = odom(msg).yaw
        off = wrap(yaw - snap_angle(yaw))
        if (request["type"] == "advance" and abs(off) > self.settings.square_yaw
                and not request.get("squared")):
            # a turn cut off (its Controller or Execution restarted mid-turn) left the robot
            # off its way: an advance from there would drive off the grid line, or the
            # wrong way
            rospy.logwarn("bridge %s: the robot stands %.1f deg off its grid heading: "
                          "turning onto it before the advance" % (self.robot, math.degrees(off)))
            squared = self.perform(session, {"type": "turn", "id": request["id"],
                                             "direction": None,
                                             "speed": self.settings.square_speed})
            if squared["status"] != "ok":
                return squared
            return self.perform(session, dict(request, squared=True))
        if request["type"] == "advance":
            move = Advance(odom(msg), request["distance"], request["speed"],
                           self.settings, request.get("clear_ahead", False))
            if move.speed < request["speed"] and move.speed != self.capped_speed:
                self.capped_speed = move.speed
                rospy.loginfo("bridge %s: a move without a box goes at %.2f m/s, not %.2f: "
                              "the fastest from which this robot stops within its sonar "
                              "guard's sight" % (self.robot, move.speed, request["speed"]))
        else:
            move = Turn(odom(msg), request["direction"], request["speed"],
                        self.settings, request.get("quarters", 1))
        # until a stop has shown this robot's braking lag, the start of each move measures
        # its command lag, and the move's stop uses that instead of the launch's guess
        move.lag_from_start = self.learn and not self.braking.knows(move.lag_field)
        if request["type"] == "advance" and self.turn_ended is not None:
            move.front_fresh_at = self.turn_ended + self.settings.front_ring
        first = move
        status = "running"
        refined = False
        failed_move = None               # the move that stalled or was blocked (backing off)
        stalled_at = None                # and where it stalled
        interrupted = False              # the sensors stopped: the move fails no_sensors
        while status == "running":
            msg = self.fresh_sensors()
            if msg is None or self.localizer_down(msg):
                # the sensors stopped mid-move (a driver that died and respawns, a serial
                # line that dropped out), and the robot drove on alone until its watchdog
                # stopped it; or the localizer died (and respawns), and the robot stops now.
                # Once they are back, the robot goes to the nearest grid point of its way
                # (the cell Monitoring then judges it in; otherwise the next moves would
                # start off the grid), and the report says it is there
                self.stop_robot()
                if msg is not None:
                    rospy.logwarn("bridge %s: the localizer is down mid-move: robot stopped "
                                  "until it is back" % self.robot)
                back = self.fresh_sensors(wait=self.sensors_back_timeout)
                if back is not None and self.localizer_down(back):
                    self.wait_for_localizer(back)
                    back = self.fresh_sensors(wait=self.sensors_back_timeout)
                if back is None or interrupted:
                    return self.report(request["id"], self.still_sensors(back) if back
                                       else self.latest, "no_sensors", time.monotonic() - start)
                interrupted, refined = True, True
                back = self.still_sensors(back)
                onto_grid = refinement(move, odom(back), self.settings)
                if onto_grid is None:
                    return self.report(request["id"], back, "no_sensors",
                                       time.monotonic() - start)
                rospy.loginfo("bridge %s: the sensors are back: onto the nearest grid point"
                              % self.robot)
                move, msg = onto_grid, back
            # steered by the newest estimate, stopped in the move's own frame (Move.step)
            newest = self.map_to_odom(msg) if in_map is not None else None
            v, w, status = move.step(odom(msg), rospy.get_time(),
                                     in_frame(odom_of(msg), newest) if newest else None)
            if status == "done" and not refined:
                # once the localiser has seen the robot stand still (a ring of its sonars):
                # judge the move once more in its newest estimate, and correct it if that
                # puts it off its target. A move that leaves no box behind (a turn, a
                # guarded advance) is judged later, while the robot waits for its next
                # request (serve): a move that comes first starts from the newest estimate
                # and snaps to the grid anyway; a push, or a robot that stays, has it judged
                refined = True
                if self.localizer_timeout > 0 and moves_no_box(request):
                    self.deferred = (move, msg)
                elif self.localizer_timeout > 0:
                    self.estimate_at_rest(session, move, msg)
                    msg = self.fresh_sensors() or msg
                    fresh = self.map_to_odom(msg)
                    follow = fresh and refinement(move, in_frame(odom_of(msg), fresh),
                                                  self.settings)
                    if follow:
                        rospy.loginfo("bridge %s: the localiser's newest estimate puts the "
                                      "robot off its target: correcting" % self.robot)
                        move, frame, status = follow, fresh, "running"
                        scaled = self.scaled_odometry(msg)
                elif self.map_to_odom(msg) is not None:
                    # map_frames' static map -> odom: judged in the move's own frame and
                    # odometry scales, it is only off its target if it ended short (contact)
                    follow = refinement(move, odom(msg), self.settings)
                    if follow:
                        move, status = follow, "running"
            if (status == "failed" and failed_move is None
                    and move.reason in ("stalled", "blocked")):
                # stalled: stop pushing, back to the grid point behind, where the sonar sees
                # what stopped the robot and the localiser has a stop; blocked mid-cell: back
                # onto the grid (backoff). The report keeps the reason
                back = backoff(move, odom(msg), self.settings)
                if back:
                    rospy.loginfo("bridge %s: %s; backing off to the grid point behind"
                                  % (self.robot, move.reason))
                    failed_move, move, status = move, back, "running"
                    if failed_move.reason == "stalled":
                        stalled_at = odom(msg)
            # the client must stay quiet during a move: anything it sends (or its going away)
            # is handled now, stopping the robot if it is an error
            self.command_until_next_step(session, v, w, move)
            if rospy.is_shutdown():
                raise SessionEnded("shutting down")
        self.stop_robot()
        ended = time.time()
        # a turn's end: the guard of an advance right after it waits for fresh front ranges
        self.turn_ended = (msg.odometry.header.stamp.to_sec()
                           if request["type"] == "turn" and msg is not None else None)
        if not interrupted:              # a stop the sensors missed shows no braking lag
            self.learn_braking(first)
        if first.stop_late is not None and first.stop_late > LATE_STOP:
            rospy.logwarn("bridge %s: the %s's stop was called %.0f ms after it was due (the "
                          "control loop ran late: a busy host?); the robot went on for that "
                          "long at %.2f %s" % (
                              self.robot, request["type"], 1000 * first.stop_late,
                              first.stop_called[1], "m/s" if request["type"] == "advance"
                              else "rad/s"))
        reason = "no_sensors" if interrupted else failed_move.reason if failed_move else (
            move.reason if status == "failed" else None)
        return self.report(request["id"], self.fresh_sensors(wait=0.5) or msg, reason,
                           time.monotonic() - start, ended,
                           first.corrections + (move.corrections if move is not first else 0),
                           stalled_at)


def moves_no_box(request):
    """Whether a request's move pushes nothing: a turn, or an advance into a cell that
    should be empty (clear_ahead)."""
    return request["type"] == "turn" or bool(request.get("clear_ahead"))


def main():
    tcpros_guard.init_node("controller")
    try:
        node = ControllerNode()
    except ValueError as e:            # keys.KeyFileError too
        rospy.logfatal("controller: %s" % e)
        raise SystemExit(2)
    node.serve_forever()
