#!/usr/bin/env python3
"""Benchmark of the control module (not a test): a real simulator + robot.launch stack driven
over the bridge by PELEA's client. Prints per-move position and heading error against the
grid target (mean, max; in odometry and in the simulator's ground truth), time per move
against its physical limit (rest to rest at the commanded speed under the robot's own
accelerations, as its reports give them: pelea.bound), how many moves crept to their
target after the stop, and the CPU of one idle robot stack.

  source env.bash && python bench/control.py [--moves 30] [--speed 0.3] [--turn-speed 45]
      [--profile ideal|maker-p3dx|maker-sim|slow-brake]   the simulated robot (sim/profiles.py)
      [--accel M/S2] [--rot-accel DEG/S2]        set the robot's accelerations and
                                                 decelerations (robot.launch max_xaccel...)
      [--each]                                   also print every move as it ends
      [--robot socket://HOST:PORT]               another robot instead (e.g. MobileSim): no
                                                 simulator is started, no true pose known
"""
import argparse
import math
import random
import statistics
import tempfile
import threading
import time

from common import (cpu_seconds, free_port, node_pid, roslaunch, start_master, stop_launches,
                    write_world)

OPEN = "\n".join(["#" * 12] + ["#" + " " * 10 + "#"] * 4 + ["#    @     #"]
                 + ["#" + " " * 10 + "#"] * 4 + ["#" * 12])
START = (6, 6)
STACK = ("p2os_driver", "motion", "sensors", "controller")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--moves", type=int, default=30)
    parser.add_argument("--speed", type=float, default=0.3, help="m/s")
    parser.add_argument("--turn-speed", type=float, default=45.0, help="deg/s")
    parser.add_argument("--idle-seconds", type=float, default=20.0)
    parser.add_argument("--accel", type=float, help="m/s^2 (default: the robot's own)")
    parser.add_argument("--rot-accel", type=float, help="deg/s^2 (default: the robot's own)")
    parser.add_argument("--profile", default="ideal", help="the simulator's robot profile")
    parser.add_argument("--each", action="store_true", help="also print every move")
    parser.add_argument("--robot", help="the robot's port instead of the simulator's pty, e.g. "
                        "socket://127.0.0.1:8101 (MobileSim)")
    args = parser.parse_args()
    import rospy
    from p3dx_sokoban.msg import GroundTruth
    from pelea import bound
    from pelea.bridge import BridgeClient
    from p3dx_sokoban import tcpros_guard
    from p3dx_sokoban.experiment import acceleration_args

    master = start_master()
    work = tempfile.mkdtemp(prefix="bench-control-")
    port = free_port()
    limits = ["%s:=%r" % arg for arg in acceleration_args(
        args.accel, args.rot_accel and math.radians(args.rot_accel))]
    launches = [] if args.robot else [
        roslaunch("simulator.launch", "problem:=" + write_world(OPEN, work),
                  "pty_dir:=%s/pty" % work, "profile:=" + args.profile)]
    launches.append(roslaunch("robot.launch", "robot:=player_01",
                              "port:=" + (args.robot or "%s/pty/player_01" % work),
                              "bridge_port:=%d" % port, *limits))
    try:
        tcpros_guard.init_node("bench", anonymous=True, disable_signals=True)
        truth = {}
        lock = threading.Lock()

        def on_truth(msg):
            with lock:
                truth["pose"] = next(r.pose for r in msg.robots if r.name == "player-01")
        rospy.Subscriber("/sim/ground_truth", GroundTruth, on_truth)
        deadline = time.monotonic() + 60
        while True:
            try:
                client = BridgeClient("127.0.0.1", port, "BENCH", connect_timeout=5)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        time.sleep(0.5)
        with lock:
            start = truth.get("pose")          # None on another robot: no ground truth
        # idle stack CPU: connected, motors on, nothing to do
        pids = {n: node_pid("/player_01/%s" % n) for n in STACK}
        cpu0 = {n: cpu_seconds(p) for n, p in pids.items()}
        t0 = time.monotonic()
        time.sleep(args.idle_seconds)
        elapsed = time.monotonic() - t0
        idle = {n: (cpu_seconds(p) - cpu0[n]) / elapsed * 100 for n, p in pids.items()}

        rng = random.Random(1)
        cell, heading = list(START), 0
        rows = {"advance": [], "turn": []}
        w = math.radians(args.turn_speed)
        for _ in range(args.moves):
            dx, dy = [(1, 0), (0, -1), (-1, 0), (0, 1)][heading]
            ahead = (cell[0] + dx, cell[1] + dy)
            if rng.random() < 0.5 and 2 <= ahead[0] <= 11 and 2 <= ahead[1] <= 10:
                report, kind, ideal = client.advance(0.5, args.speed), "advance", 0.5 / args.speed
                cell = list(ahead)
            else:
                direction = rng.choice(["left", "right"])
                report, kind, ideal = client.turn(direction, w), "turn", (math.pi / 2) / w
                heading = (heading + (1 if direction == "left" else 3)) % 4
            time.sleep(0.2)                    # one more ground-truth message
            with lock:
                p = truth.get("pose")
            s = report.sensors
            move = ({"kind": "advance", "distance": 0.5, "speed": args.speed} if kind == "advance"
                    else {"kind": "turn", "speed": w})
            limit = bound.move_time(move, bound.Limits.from_sensors(s))
            tx, ty = (cell[0] - START[0]) * 0.5, -(cell[1] - START[1]) * 0.5
            yaw = heading * math.pi / 2
            rows[kind].append({
                "odom_pos": math.hypot(s["x"] - tx, s["y"] - ty),
                "true_pos": math.hypot(p.x - start.x - tx, p.y - start.y - ty) if start else None,
                "odom_yaw": abs(math.degrees(math.atan2(math.sin(s["yaw"] - yaw),
                                                        math.cos(s["yaw"] - yaw)))),
                "true_yaw": abs(math.degrees(math.atan2(math.sin(p.theta - start.theta - yaw),
                                                        math.cos(p.theta - start.theta - yaw))))
                if start else None,
                "seconds": report.move_seconds, "ideal": ideal, "limit": limit,
                "crept": report.corrections > 0, "ok": report.ok})
            if args.each:
                r = rows[kind][-1]
                print("  move %2d %-7s %.2f s, limit %.2f s (x%.2f)%s%s" % (
                    sum(map(len, rows.values())), kind, r["seconds"], limit,
                    r["seconds"] / limit, ", crept %d times" % report.corrections
                    if r["crept"] else "", "" if report.ok else ", FAILED"), flush=True)
        client.finish()
    finally:
        stop_launches(launches)
        master.terminate()
        master.wait(10)

    print("== %d moves over the bridge (advance 0.5 m at %.2f m/s, turn 90 deg at %.0f deg/s) "
          "on %s%s" % (args.moves, args.speed, args.turn_speed,
                       args.robot or "the simulator, profile " + args.profile,
                       "".join(" " + a for a in limits)))
    for kind, items in rows.items():
        if not items:
            continue
        f = lambda key: (statistics.mean(i[key] for i in items), max(i[key] for i in items))
        ok = sum(i["ok"] for i in items)
        print("  %-7s %2d moves (%d ok)" % (kind, len(items), ok))
        print("    position error, odometry:    mean %.1f mm, max %.1f mm" % tuple(1000 * v for v in f("odom_pos")))
        if items[0]["true_pos"] is not None:
            print("    position error, true:        mean %.1f mm, max %.1f mm" % tuple(1000 * v for v in f("true_pos")))
        print("    heading error, odometry:     mean %.2f deg, max %.2f deg" % f("odom_yaw"))
        if items[0]["true_yaw"] is not None:
            print("    heading error, true:         mean %.2f deg, max %.2f deg" % f("true_yaw"))
        print("    time per move: mean %.2f s (max %.2f s) against its physical limit %.2f s "
              "(x%.2f; %.2f s at the commanded speed alone)" % (
                  f("seconds") + (f("limit")[0], f("seconds")[0] / f("limit")[0],
                                  items[0]["ideal"])))
        print("    moves that crept to the target after the stop: %d of %d"
              % (sum(i["crept"] for i in items), len(items)))
    print("== one idle robot stack, %.0f s, CPU %% of one core: %s; total %.1f %%"
          % (args.idle_seconds, ", ".join("%s %.1f" % (n, v) for n, v in idle.items()),
             sum(idle.values())))


if __name__ == "__main__":
    main()
