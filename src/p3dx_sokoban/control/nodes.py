"""Motion and Sensors, the two simple nodes of the control module (thesis 3.2.2.1).

Motion sends the current movement from `move` on to `cmd_vel`: a new movement at once, a
movement at least every 1/~rate s (default 20 Hz; the thesis: every 10 ms), "stand still" as a
keep-alive every 1/~idle_rate s (default 4 Hz, inside the driver's 0.5 s cmd_vel timeout). By
default, and when `move` has been silent for ~move_timeout (1 s; 0 = hold the last movement
forever, as the thesis did), and at once when nobody publishes on `move` any more (the
Controller died), the movement is "stand still" (command_rate.py).
Sensors gathers the driver's pose, sonar, battery_state and motor_state into one SensorsData
on `sensors`, published with every new pose (one per SIP, 10 Hz) once all four have arrived,
with the sonar of the pose's own SIP (sip_pairing.py; it waits at most ~sonar_wait, 0.05 s);
a part whose publisher is not connected for RESUBSCRIBE_AFTER while the pose arrives is
subscribed again.
"""
import threading
import time

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

from p3dx_sokoban.control.command_rate import CommandRate
from p3dx_sokoban.control.sip_pairing import SipPairing
from p3dx_sokoban.msg import BatteryState, MotorState, SensorsData, SonarArray
from p3dx_sokoban import tcpros_guard


def motion_main():
    tcpros_guard.init_node("motion")
    policy = CommandRate(rate=float(rospy.get_param("~rate", 20.0)),
                         idle_rate=float(rospy.get_param("~idle_rate", 4.0)),
                         move_timeout=float(rospy.get_param("~move_timeout", 1.0)))
    pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
    lock = threading.Lock()

    def send(movement):
        if movement is not None:
            twist = Twist()
            twist.linear.x, twist.angular.z = movement
            pub.publish(twist)

    def on_move(msg):
        with lock:
            movement = policy.on_move(msg.linear.x, msg.angular.z, rospy.get_time())
        send(movement)      # a new movement goes out at once, not at the next tick

    move = rospy.Subscriber("move", Twist, on_move, queue_size=1)
    rate = rospy.Rate(policy.rate)
    while not rospy.is_shutdown():
        with lock:
            if move.get_num_connections() == 0:
                policy.sender_gone()
            movement = policy.due(rospy.get_time())
        send(movement)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
    pub.publish(Twist())


RESUBSCRIBE_AFTER = 3.0     # s


def sensors_main():
    tcpros_guard.init_node("sensors")
    pub = rospy.Publisher("sensors", SensorsData, queue_size=10)
    lock = threading.Lock()
    latest = SensorsData()
    heard = set()

    # a pose goes with the sonar of its own SIP (sip_pairing.py)
    pairing = SipPairing(wait=float(rospy.get_param("~sonar_wait", 0.05)))

    def send(pairs):
        """Called with the lock held."""
        for pose, sonar in pairs:
            latest.odometry = pose
            if sonar is not None:
                latest.sonar = sonar
            # a report with a default battery of 0 V or motors "off" would mislead the
            # Controller: publish once every part has been heard from
            if len(heard) == 3:
                pub.publish(latest)
            else:
                rospy.loginfo_throttle(5, "sensors: waiting for %s" % ", ".join(
                    sorted({"sonar", "battery", "motor"} - heard)))

    def keep(field):
        def store(msg):
            with lock:
                heard.add(field)
                if field == "sonar":
                    send(pairing.on_sonar(msg, msg.header.stamp))
                else:
                    setattr(latest, field, msg)
        return store

    def send_due():
        with lock:
            send(pairing.due(time.monotonic()))

    def on_pose(msg):
        with lock:
            send(pairing.on_pose(msg, msg.header.stamp, time.monotonic()))
            waiting = pairing.pending is not None
        if waiting:
            timer = threading.Timer(pairing.wait, send_due)
            timer.daemon = True
            timer.start()

    parts = {"sonar": ("sonar", SonarArray), "battery": ("battery_state", BatteryState),
             "motor": ("motor_state", MotorState)}
    subscribers = {}

    def subscribe(field):
        topic, kind = parts[field]
        subscribers[field] = rospy.Subscriber(topic, kind, keep(field), queue_size=10)
    for field in parts:
        subscribe(field)
    pose = rospy.Subscriber("pose", Odometry, on_pose, queue_size=10)
    unconnected_since = {}
    rate = rospy.Rate(2)
    while not rospy.is_shutdown():
        # a part without a publisher connected while the driver's pose arrives: rospy missed
        # the master's word of the publisher (seen once in a chaos run under load, and the
        # robot had no sensors for the whole mission); subscribing again asks the master anew
        now = time.monotonic()
        for field, subscriber in list(subscribers.items()):
            if subscriber.get_num_connections() > 0 or pose.get_num_connections() == 0:
                unconnected_since.pop(field, None)
                continue
            if now - unconnected_since.setdefault(field, now) >= RESUBSCRIBE_AFTER:
                rospy.logwarn("sensors: no publisher of %s is connected while the pose arrives: "
                              "subscribing again" % parts[field][0])
                subscriber.unregister()
                subscribe(field)
                del unconnected_since[field]
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
