"""The p2os-compatible driver node: ROS parameters, topics and tf around DriverCore and Link.

Same interface as p2os_driver (fact sheet section 6): private parameters ~port, ~use_sonar,
~pulse, ~bumpstall, ~max_xspeed, ~max_yawspeed, ~max_xaccel, ~max_xdecel, ~max_yawaccel,
~max_yawdecel, the PID gains, ~odom_frame_id, ~base_link_frame_id; subscribes cmd_vel and
cmd_motor_state; publishes pose (nav_msgs/Odometry), tf odom->base_link, sonar,
battery_state and motor_state in the node's namespace. Differences are listed in docs/robot-link.md.
"""
import math
import threading
import time

import rospy
import serial
import tf2_ros
from geometry_msgs.msg import TransformStamped, Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import Empty, Header

from p3dx_sokoban.msg import BatteryState, MotorState, RobotConfig, SonarArray
from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.driver_core import DriverCore, DriverSettings, SipClock
from p3dx_sokoban.p2os.link import Link, LinkError
from p3dx_sokoban.p2os.params import P3DX_SH
from p3dx_sokoban import tcpros_guard

# How long one read waits for bytes: also the longest a new cmd_vel waits to be sent.
READ_TIMEOUT = 0.02
# A line that still delivers packets, all with bad checksums, is noisy, not lost: it is given
# up only after this many link timeouts without a valid packet. (At 1 % corrupted bytes about
# 40 % of the SIPs with sonar fail their checksum, and ten in a row - 1 s - happen a few
# times an hour: bench/link_noise.py.)
NOISY_LINK_TIMEOUTS = 5
# p2os_driver's fixed covariances: x, y, z, roll, pitch, yaw
COVARIANCE = (1e-3, 1e-3, 1e6, 1e6, 1e6, 1e3)


def yaw_quaternion(yaw):
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def odometry_message(reading, stamp, odom_frame, base_frame):
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = odom_frame
    msg.child_frame_id = base_frame
    msg.pose.pose.position.x = reading.x
    msg.pose.pose.position.y = reading.y
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = yaw_quaternion(reading.yaw)
    msg.twist.twist.linear.x = reading.linear
    msg.twist.twist.angular.z = reading.angular
    for i, value in enumerate(COVARIANCE):
        msg.pose.covariance[i * 7] = value
        msg.twist.covariance[i * 7] = value
    return msg


def config_message(config, stamp):
    """A RobotConfig message (SI units) from the codec's RobotConfig (robot units)."""
    mm, deg = 1e-3, math.radians(1.0)
    return RobotConfig(
        header=Header(stamp=stamp), name=config.name, robot_class=config.robot_class,
        subclass=config.subclass, firmware=config.firmware,
        trans_vel_top=config.trans_vel_top * mm, trans_accel_top=config.trans_accel_top * mm,
        rot_vel_top=config.rot_vel_top * deg, rot_accel_top=config.rot_accel_top * deg,
        trans_vel_max=config.trans_vel_max * mm, trans_accel=config.trans_accel * mm,
        trans_decel=config.trans_decel * mm, rot_vel_max=config.rot_vel_max * deg,
        rot_accel=config.rot_accel * deg, rot_decel=config.rot_decel * deg,
        sip_cycle=config.sip_cycle * 1e-3, watchdog=config.watchdog * 1e-3)


class DriverNode:
    def __init__(self):
        p = lambda name, default: rospy.get_param("~" + name, default)
        self.port_name = p("port", "/dev/ttyUSB0")
        self.use_sonar = bool(p("use_sonar", False))
        self.odom_frame = p("odom_frame_id", "odom")
        self.base_frame = p("base_link_frame_id", "base_link")
        self.pulse = float(p("pulse", -1.0))
        self.bumpstall = int(p("bumpstall", -1))
        self.accels = [(codec.SETA, p("max_xaccel", 0.0), 1000.0, +1),
                       (codec.SETA, p("max_xdecel", 0.0), 1000.0, -1),
                       (codec.SETRA, p("max_yawaccel", 0.0), math.degrees(1.0), +1),
                       (codec.SETRA, p("max_yawdecel", 0.0), math.degrees(1.0), -1)]
        self.gains = [(number, int(p(name, -1))) for number, name in (
            (codec.ROTKP, "rot_kp"), (codec.ROTKV, "rot_kv"), (codec.ROTKI, "rot_ki"),
            (codec.TRANSKP, "trans_kp"), (codec.TRANSKV, "trans_kv"), (codec.TRANSKI, "trans_ki"))]
        self.link_timeout = float(p("link_timeout", 1.0))
        self.reconnect_interval = float(p("reconnect_interval", 1.0))
        settings = DriverSettings(
            max_xspeed=float(p("max_xspeed", 0.5)),
            max_yawspeed=float(p("max_yawspeed", math.radians(100))),
            cmd_vel_timeout=float(p("cmd_vel_timeout", 0.5)),
            # p2os's ~pulse: how often to feed the watchdog; here the VEL/RVEL refresh does it
            refresh_interval=min(0.5, self.pulse) if self.pulse > 0 else 0.5)
        self.core = DriverCore(P3DX_SH, settings)
        self.sip_clock = SipClock()
        self.lock = threading.Lock()
        self.write_lock = threading.Lock()
        self.serving = False             # set while serve() runs on an open link
        self.pose_pub = rospy.Publisher("pose", Odometry, queue_size=10)
        self.sonar_pub = rospy.Publisher("sonar", SonarArray, queue_size=10)
        self.battery_pub = rospy.Publisher("battery_state", BatteryState, queue_size=10)
        self.motor_pub = rospy.Publisher("motor_state", MotorState, queue_size=10)
        self.config_pub = rospy.Publisher("robot_config", RobotConfig, queue_size=1, latch=True)
        self.tf = tf2_ros.TransformBroadcaster()
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd_vel, queue_size=1)
        rospy.Subscriber("cmd_motor_state", MotorState, self.on_motor_state, queue_size=1)
        rospy.Subscriber("emergency_stop", Empty, self.on_emergency_stop, queue_size=1)
        self.link = None
        # odometry starts at 0 where the driver starts, once per launch: a driver process that
        # roslaunch respawned finds when the first one reset it (p2os_driver.launch sets 0)
        # and goes on from the robot's odometry, so odom stays continuous (REP 105)
        self.odometry_reset_at = float(p("odometry_reset_at", 0.0))
        self.odometry_reset = self.odometry_reset_at > 0
        # and the motor state last asked for (cmd_motor_state), which the robot forgets when
        # a new connection opens: the respawned driver asks for it again, as after a reconnect
        motors = int(p("motor_state_wanted", -1))
        if self.odometry_reset and motors in (0, 1):
            self.core.on_motor_state(motors)

    # callbacks run in rospy's threads: they hand data to the core; a new velocity is sent at
    # once (not at the read loop's next turn, up to READ_TIMEOUT later: two robots' joint push
    # starts closer together)
    def on_cmd_vel(self, msg):
        now = time.monotonic()
        with self.lock:
            self.core.on_cmd_vel(msg.linear.x, msg.angular.z, now)
            commands = self.core.due_commands(now) if self.serving else []
            link = self.link
        self.send_all(link, commands)

    def send_all(self, link, commands):
        """Packets to the robot, never interleaved with another thread's."""
        if not commands or link is None:
            return
        with self.write_lock:
            try:
                for packet in commands:
                    link.send(packet)
            except LinkError as e:
                rospy.logwarn("link to %s: %s" % (self.port_name, e))

    def on_emergency_stop(self, msg):
        now = time.monotonic()
        with self.lock:
            self.core.on_emergency_stop()
            commands = self.core.due_commands(now) if self.serving else []
            link = self.link
        rospy.logwarn("emergency stop")
        self.send_all(link, commands)

    def on_motor_state(self, msg):
        with self.lock:
            self.core.on_motor_state(msg.state)
        rospy.set_param("~motor_state_wanted", 1 if msg.state else 0)

    def open_port(self):
        baud = codec.BAUD_RATES[0]
        if "://" in self.port_name:
            return serial.serial_for_url(self.port_name, baudrate=baud, timeout=READ_TIMEOUT)
        return serial.Serial(self.port_name, baudrate=baud, timeout=READ_TIMEOUT, exclusive=True)

    def setup_robot(self):
        """What p2os sends after OPEN (PTZ left out: there is no camera), after asking for the
        robot's CONFIG packet (p2os does not; ARIA does)."""
        send = self.link.send
        send(codec.command(codec.SONAR, 0))
        for number, value, scale, sign in self.accels:
            value = float(value)
            # p2os sends decelerations only when given as negative numbers; any non-zero
            # magnitude counts here
            if value:
                send(codec.command(number, sign * int(round(abs(value) * scale))))
        # asked for after the accelerations, so that robot_config says what the robot uses
        # (ARCOS keeps each at most its *Top)
        config = self.link.request_config()
        if config is None:
            rospy.logwarn("the robot sent no CONFIG packet within 1 s: robot_config not "
                          "published")
        else:
            self.config_pub.publish(config_message(config, rospy.Time.now()))
        self.sip_clock.reset(config.sip_cycle * 1e-3 if config and config.sip_cycle else None)
        for number, gain in self.gains:
            if gain >= 0:
                send(codec.command(number, gain))
        if 0 <= self.bumpstall <= 3:
            send(codec.command(codec.BUMPSTALL, self.bumpstall))
        if self.use_sonar:
            send(codec.command(codec.SONAR, 1))
        # odometry starts at 0 where the driver starts (as p2os): SETO, then wait for the first
        # SIP that shows it, so no SIP from before the reset is taken for a jump. Only on the
        # first connection of the launch: after a reconnect, or in a respawned driver, the pose
        # goes on from the robot's odometry.
        if self.odometry_reset:
            if self.odometry_reset_at > 0:
                rospy.loginfo("keeping the robot's odometry: an earlier driver process reset "
                              "it %.1f s ago (~odometry_reset_at)"
                              % (time.time() - self.odometry_reset_at))
                self.odometry_reset_at = 0.0          # said once
            return self.resume()
        self.odometry_reset = True
        send(codec.command(codec.SETO))
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            sips = self.link.decode_sips(self.link.read_packets())
            if any(s.xpos == s.ypos == s.thpos == 0 for s in sips):
                break
        rospy.set_param("~odometry_reset_at", time.time())
        self.resume()

    def resume(self):
        with self.lock:
            self.core.reset_link(self.link.params)

    def run(self):
        while not rospy.is_shutdown():
            try:
                self.link = Link(self.open_port(), log=rospy.loginfo, warn=rospy.logwarn)
                for attempt, baud in enumerate(codec.BAUD_RATES):
                    if "://" not in self.port_name:
                        self.link.port.baudrate = baud
                    try:
                        identity = self.link.synchronise(attempts=2 if attempt else 3)
                        break
                    except LinkError:
                        if attempt == len(codec.BAUD_RATES) - 1 or "://" in self.port_name:
                            raise
                rospy.loginfo("connected to robot %s (%s %s) on %s"
                              % (identity + (self.port_name,)))
                self.setup_robot()
                self.serve()
            except (LinkError, codec.ProtocolError, serial.SerialException, OSError) as e:
                rospy.logwarn("link to %s: %s; retrying in %.1f s"
                              % (self.port_name, e, self.reconnect_interval))
                if self.link:
                    try:
                        self.link.port.close()
                    except Exception:
                        pass
                    self.link = None
                rospy.sleep(self.reconnect_interval)
        if self.link:
            rospy.loginfo("shutting down: STOP and CLOSE")
            self.link.close()

    def serve(self):
        last_packet = time.monotonic()
        with self.lock:
            self.serving = True
        try:
            self.serve_link(last_packet)
        finally:
            with self.lock:
                self.serving = False

    def serve_link(self, last_packet):
        last_heard = last_packet         # any framed packet, even one with a bad checksum
        bad_checksums = self.link.deframer.bad_checksums
        noisy_warned = False
        while not rospy.is_shutdown():
            packets = self.link.read_packets()
            now = time.monotonic()
            read = rospy.get_time()
            if packets:
                last_packet = last_heard = now
                noisy_warned = False
            if self.link.deframer.bad_checksums != bad_checksums:
                bad_checksums = self.link.deframer.bad_checksums
                last_heard = now
            for sip in self.link.decode_sips(packets):
                stamp = rospy.Time.from_sec(self.sip_clock.stamp(read))
                with self.lock:
                    reading = self.core.on_sip(sip, now)
                if reading is not None:
                    self.publish(reading, stamp)
            with self.lock:
                commands = self.core.due_commands(now)
                warnings = self.core.take_warnings()
            for w in warnings:
                rospy.logwarn(w)
            with self.write_lock:
                for packet in commands:
                    self.link.send(packet)
            if now - last_heard > self.link_timeout:
                raise LinkError("no packet from the robot for %.1f s" % self.link_timeout)
            if now - last_packet > self.link_timeout and not noisy_warned:
                noisy_warned = True
                rospy.logwarn("no valid packet from the robot for %.1f s, only ones with bad "
                              "checksums (%d so far): the line is noisy"
                              % (self.link_timeout, bad_checksums))
            if now - last_packet > NOISY_LINK_TIMEOUTS * self.link_timeout:
                raise LinkError("only packets with bad checksums from the robot for %.1f s"
                                % (NOISY_LINK_TIMEOUTS * self.link_timeout))

    def publish(self, reading, stamp):
        # the sonar first: the Sensors node sends a pose on with the sonar of its SIP, and
        # waits for it if it has not come yet
        sonar = SonarArray()
        sonar.header.stamp = stamp
        sonar.header.frame_id = self.base_frame
        sonar.ranges = reading.sonar_ranges
        sonar.ranges_count = len(reading.sonar_ranges)
        self.sonar_pub.publish(sonar)
        odom = odometry_message(reading, stamp, self.odom_frame, self.base_frame)
        self.pose_pub.publish(odom)
        t = TransformStamped()
        t.header = odom.header
        t.child_frame_id = self.base_frame
        t.transform.translation.x = reading.x
        t.transform.translation.y = reading.y
        t.transform.rotation = odom.pose.pose.orientation
        self.tf.sendTransform(t)
        battery = BatteryState()
        battery.header.stamp = stamp
        battery.voltage = reading.battery
        self.battery_pub.publish(battery)
        self.motor_pub.publish(MotorState(state=1 if reading.motors_enabled else 0))


def main():
    tcpros_guard.init_node("p2os_driver")
    DriverNode().run()
