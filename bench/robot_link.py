#!/usr/bin/env python3
"""Benchmark of the robot link (not a test): prints
  1. the driver node's CPU per robot at 10 Hz SIPs (N simulated robots, N driver nodes);
  2. SIP-to-pose latency: from the simulator writing a SIP to the pty, to the driver's pose
     message being received by a subscriber (and to the driver's header stamp);
  3. odometry error against ground truth after a 20 m drive, with and without noise
     (driver logic fed by the simulated robot's SIPs, in simulated time).

  source env.bash && python bench/robot_link.py [--robots 2] [--seconds 20]
"""
import argparse
import math
import os
import statistics
import tempfile
import threading
import time

from common import cpu_seconds, node_pid, roslaunch, start_master, stop_launches, write_world


def live_benchmark(robots, seconds):
    """Simulator in this process (so SIP write times are known), drivers as real nodes."""
    import rospy
    from nav_msgs.msg import Odometry
    from p3dx_sokoban.msg import MotorState
    from geometry_msgs.msg import Twist
    from p3dx_sokoban.p2os import codec
    from p3dx_sokoban.sim.build import SimConfig, build
    from p3dx_sokoban import tcpros_guard
    work = tempfile.mkdtemp(prefix="bench-link-")
    rows = ["#" * 24] + ["#@" + " " * 21 + "#"] * robots + ["#" + " " * 22 + "#"] + ["#" * 24]
    problem = write_world("\n".join(rows), work)
    server = build(SimConfig(problem=problem, pty_dir=os.path.join(work, "pty")),
                   log=lambda m: None)
    sip_times = {}                              # (robot, xpos) -> time the SIP was written

    def recording(name, port):
        write = port.write

        def record(data):
            if data:
                for p in codec.Deframer().feed(data):
                    if p.type in codec.SIP_TYPES:
                        sip_times[(name, codec.decode_sip(p).xpos)] = time.time()
            write(data)
        return record

    for name, port in server.ports.items():
        port.write = recording(name, port)
    stop = threading.Event()
    sim_thread = threading.Thread(target=server.run, kwargs={"should_stop": stop.is_set},
                                  daemon=True)
    sim_thread.start()

    tcpros_guard.init_node("bench", anonymous=True, disable_signals=True)
    launches = []
    names = list(server.ports)
    for name in names:
        ros = name.replace("-", "_")
        launches.append(roslaunch("p2os_driver.launch", "robot:=" + ros,
                                  "port:=%s/pty/%s" % (work, ros)))
    latencies, stamp_latencies = [], []

    def on_pose(msg, name):
        now = time.time()
        xpos = int(round(msg.pose.pose.position.x * 1000)) & 0x7FFF
        sent = sip_times.get((name, xpos))
        # only while moving is every SIP's x new, so that the match is unambiguous
        if sent is not None and moving.is_set() and msg.twist.twist.linear.x > 0.05:
            latencies.append(now - sent)
            stamp_latencies.append(msg.header.stamp.to_sec() - sent)

    moving = threading.Event()
    subs = [rospy.Subscriber("/%s/pose" % n.replace("-", "_"), Odometry, on_pose, n)
            for n in names]
    for n in names:
        rospy.wait_for_message("/%s/pose" % n.replace("-", "_"), Odometry, timeout=30)
    pubs = []
    for n in names:
        ros = n.replace("-", "_")
        m = rospy.Publisher("/%s/cmd_motor_state" % ros, MotorState, queue_size=1, latch=True)
        m.publish(MotorState(state=1))
        pubs.append(rospy.Publisher("/%s/cmd_vel" % ros, Twist, queue_size=1))
    time.sleep(1.5)
    driver_pids = [node_pid("/%s/p2os_driver" % n.replace("-", "_")) for n in names]
    cpu0 = [cpu_seconds(p) for p in driver_pids]
    t0 = time.monotonic()
    twist = Twist()
    twist.linear.x = 0.2          # 0.2 m/s: ~20 m of floor lasts the whole window
    moving.set()
    while time.monotonic() - t0 < seconds:
        for pub in pubs:
            pub.publish(twist)
        time.sleep(0.1)
    elapsed = time.monotonic() - t0
    cpu = [(cpu_seconds(p) - c) / elapsed * 100 for p, c in zip(driver_pids, cpu0)]
    moving.clear()
    stop_launches(launches)
    stop.set()
    sim_thread.join(5)
    server.close()
    for s in subs:
        s.unregister()
    return cpu, latencies, stamp_latencies


def odometry_drive(faults, distance=20.0):
    """Drive 4 m x 4 m squares (90 degree turns on the spot) on an open floor until distance
    metres; return the distance and the position and heading error of the driver's odometry
    against the truth."""
    from pelea.sokoban import read_map
    from p3dx_sokoban.p2os import codec
    from p3dx_sokoban.p2os.driver_core import DriverCore
    from p3dx_sokoban.p2os.params import P3DX_SH
    from p3dx_sokoban.sim.arcos import ArcosRobot
    from p3dx_sokoban.sim.world import World
    rows = ["#" * 14, "#" + " " * 12 + "#", "#" + " " * 12 + "#", "#  @" + " " * 9 + "#"]
    rows += ["#" + " " * 12 + "#"] * 10 + ["#" * 14]
    world = World(read_map("\n".join(rows)), faults=faults)
    robot = world.robots["player-01"]
    motion = robot.motion
    arcos = ArcosRobot(robot, world, watchdog=0)
    core = DriverCore(P3DX_SH)
    deframer = codec.Deframer()
    clock = {"now": 0.0}
    reading = [None]

    def send(packet):
        arcos.receive(packet, clock["now"])

    def run(seconds):
        for _ in range(max(1, int(round(seconds / 0.01)))):
            world.step(0.01)
            clock["now"] += 0.01
            for p in deframer.feed(arcos.tick(clock["now"])):
                if p.type in codec.SIP_TYPES:
                    reading[0] = core.on_sip(codec.decode_sip(p), clock["now"]) or reading[0]

    for cmd in (codec.SYNC0, codec.SYNC1, codec.SYNC2, codec.OPEN):
        send(codec.command(cmd))
    send(codec.command(codec.ENABLE, 1))
    start_x, start_y = robot.x, robot.y
    v, w = 0.3, math.radians(30)
    # where to command the stop so that the braking (and the command latency) ends on target
    brake = v * v / (2 * motion.trans_decel) + v * motion.latency
    brake_turn = w * w / (2 * motion.rot_decel) + w * motion.latency
    heading = 0.0
    while robot.travelled < distance and clock["now"] < 600:
        begin = robot.travelled
        send(codec.command(codec.VEL, int(v * 1000)))
        leg_end = clock["now"] + 60
        while robot.travelled - begin < 4.0 - brake and clock["now"] < leg_end:
            run(0.01)
        send(codec.command(codec.VEL, 0))
        run(1.5)
        heading -= math.pi / 2                     # clockwise corner: east, south, west, north
        send(codec.command(codec.RVEL, -int(round(math.degrees(w)))))
        while abs(math.atan2(math.sin(heading - robot.th), math.cos(heading - robot.th))) > brake_turn:
            run(0.01)
        send(codec.command(codec.RVEL, 0))
        run(1.5)
    r = reading[0]
    true_x, true_y = robot.x - start_x, robot.y - start_y
    return (robot.travelled, math.hypot(r.x - true_x, r.y - true_y),
            abs(math.degrees(math.atan2(math.sin(r.yaw - robot.th), math.cos(r.yaw - robot.th)))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robots", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args()
    from p3dx_sokoban.sim.world import Faults

    print("== odometry after a 20 m drive (driver logic on the simulated robot's SIPs)")
    for label, faults in (("no noise", Faults()),
                          ("noise 2%, drift 0.005 rad/m, slip 1%",
                           Faults(odom_noise=0.02, odom_drift=0.005, wheel_slip=0.01, seed=3))):
        travelled, error, heading = odometry_drive(faults)
        print("  %-38s travelled %.1f m: position error %.3f m, heading error %.2f deg"
              % (label, travelled, error, heading))

    master = start_master()
    try:
        cpu, latencies, stamp_latencies = live_benchmark(args.robots, args.seconds)
    finally:
        master.terminate()
        master.wait(10)
    print("== %d robots, %d driver nodes, %.0f s of driving at 10 Hz SIPs"
          % (args.robots, args.robots, args.seconds))
    print("  driver CPU per robot: %s %% of one core (mean %.1f %%)"
          % (", ".join("%.1f" % c for c in cpu), statistics.mean(cpu)))
    ms = sorted(1000 * x for x in latencies)
    st = sorted(1000 * x for x in stamp_latencies)
    print("  SIP -> pose received: %d samples, mean %.2f ms, median %.2f ms, p95 %.2f ms, "
          "max %.2f ms" % (len(ms), statistics.mean(ms), statistics.median(ms),
                           ms[int(0.95 * (len(ms) - 1))], ms[-1]))
    print("  SIP -> driver's header stamp: mean %.2f ms, p95 %.2f ms"
          % (statistics.mean(st), st[int(0.95 * (len(st) - 1))]))


if __name__ == "__main__":
    main()
