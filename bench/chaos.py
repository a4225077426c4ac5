#!/usr/bin/env python3
"""Chaos benchmark (not a test): runs of experiments 2 and 3 in the parallel mode, each with
one fault at a random moment of the mission (a process of the run killed with SIGKILL, a
robot's serial line closed for 2 s, or the network between two hosts down for 5 s), judged
in the simulator's ground truth. The run has the supervision a user would switch on: pelea-launch
restarts a PELEA node that dies (a Monitoring resumes from its journal), and the robot
stacks respawn (p3dx-experiment --respawn). First one undisturbed run per problem gives the
mission time the faults are compared with. Prints, per fault kind: runs, solved, the mean
extra mission time, and every run that was not solved or left a box off its goal, with its
work folder.

  source env.bash && python bench/chaos.py [--runs 20] [--seed 1]
      [--kinds pelea-node stack-node driver serial link] [--problems experiment-2 experiment-3]

Fault kinds:
  pelea-node  any PELEA process of the run (Monitoring, Decision Support, the Low-level
              planner, LowToHigh, an Execution), from pelea-launch's "started" lines
  stack-node  a robot stack's Motion, Sensors, Controller or localizer, of a random robot
  driver      a random robot's p2os driver (it respawns, keeping the robot's odometry)
  serial      a random robot's serial line closed for 2 s by the simulator (not a kill: a
              USB-serial adapter that drops out; the driver reopens the line by itself)
  link        the two-host set-up (p3dx_sokoban.two_hosts: robot 2's stack and Execution on
              host B, the rest on host A; needs root), the network between them down for
              5 s (a Wi-Fi gap); both robots must stand still within LINK_STOP_BOUND
"""
import argparse
import json
import os
import random
import re
import signal
import statistics
import subprocess
import tempfile
import threading
import time

from common import ROOT

STARTED = re.compile(r"\[launch\] started (\S+) \(pid (\d+)\)")
WORK = re.compile(r"work folder (\S+)$")
MASTER = re.compile(r"\[experiment\] ROS master (\S+)")
STACK_NODES = ("motion", "sensors", "controller", "localizer")
# s: the longest a robot may go on after a node of its stack died: the robot's own watchdog
# (2 s without a command, when the driver died), its braking from 0.3 m/s at 0.3 m/s^2, and
# a ground-truth period or three
STOP_BOUND = 2.0 + 1.0 + 0.3
LINK_CUT = 5.0              # s the network between the hosts is down
# s: the longest a robot may go on after the network went down (the 1 s): the 0.5 s
# in which both ends notice it, the emergency stop from 0.3 m/s at the simulator's top
# deceleration of 1 m/s^2, and a ground-truth period or two
LINK_STOP_BOUND = 0.5 + 0.3 + 0.2
KINDS = ("pelea-node", "stack-node", "driver", "serial", "link")
MISSION = re.compile(r"\[M1\] mission time ([\d.]+) s")


def stack_pid(work, robot, node):
    """The pid of a robot stack's node in the run of work folder `work` (its log path names
    the run), or None."""
    found = subprocess.run(["pgrep", "-f", "__name:=%s __log:=%s/ros-logs/.*%s-%s" % (
        node, work, robot, node)], capture_output=True, text=True).stdout.split()
    return int(found[0]) if len(found) == 1 else None


def run(problem, kind, rng, timeout, log_dir, mission=60.0):
    """One run of p3dx-experiment with (kind: a fault kind, or None) one process killed at a
    random moment of the mission (mission: its undisturbed length, s). Returns a dict of what
    happened."""
    summary_path = os.path.join(tempfile.mkdtemp(prefix="chaos-"), "summary.json")
    log_path = os.path.join(log_dir, "run-%d.log" % len(os.listdir(log_dir)))
    proc = subprocess.Popen(["p3dx-experiment", os.path.join(ROOT, "domains", problem + ".pddl"),
                             "--parallel", "--respawn", "--timeout", str(timeout),
                             "--summary", summary_path],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    pids, state = {}, {"work": None, "mission": None, "master": None}
    # the fault comes between 3 s into the mission and 80 % of its undisturbed length
    delay = rng.uniform(3.0, 0.8 * mission)
    fault = {"kind": kind, "victim": None, "at": None}

    def inject():
        time.sleep(delay)
        robot = rng.choice(["player_01", "player_02"])
        if kind == "serial":
            # the simulator closes the line; rostopic on the run's own master
            env = dict(os.environ, ROS_MASTER_URI=state["master"])
            done = subprocess.run(["rostopic", "pub", "-1", "/%s/close_serial_line" % robot,
                                   "std_msgs/Duration", "{data: {secs: 2}}"], env=env,
                                  capture_output=True, text=True, timeout=30)
            fault.update(victim="%s's serial line" % robot, at=round(delay, 1))
            if done.returncode:
                fault["victim"] += " (not closed: %s)" % done.stderr.strip()[-200:]
            return
        if kind == "pelea-node":
            name = rng.choice(sorted(pids))
            victim, pid = name, pids[name]
        else:
            node = "p2os_driver" if kind == "driver" else rng.choice(STACK_NODES)
            victim, pid = "%s/%s" % (robot, node), stack_pid(state["work"], robot, node)
        if pid is None:
            fault["victim"] = "%s (not found)" % victim
            return
        try:
            os.kill(pid, signal.SIGKILL)
            fault.update(victim=victim, at=round(delay, 1))
        except ProcessLookupError:
            fault["victim"] = "%s (already gone)" % victim

    with open(log_path, "w") as log:
        for line in proc.stdout:
            log.write(line)
            started, work, master = STARTED.search(line), WORK.search(line), MASTER.search(line)
            if master and state["master"] is None:
                state["master"] = master.group(1)
            if started:
                pids[started.group(1)] = int(started.group(2))
            if work and state["work"] is None:
                state["work"] = work.group(1)
            # the clients log START when Monitoring starts the mission
            if kind and state["mission"] is None and line.rstrip().endswith("] START"):
                state["mission"] = time.monotonic()
                threading.Thread(target=inject, daemon=True).start()
    proc.wait()
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else None
    boxes_off = [o["name"] for o in (summary or {}).get("objects", [])
                 if o["kind"] == "box" and not o["ok"]]
    return {"problem": problem, "kind": kind or "none", "fault": fault, "log": log_path,
            "solved": proc.returncode == 0 and summary is not None and not boxes_off,
            "boxes_off": boxes_off, "mission": (summary or {}).get("mission_seconds"),
            "work": state["work"], "code": proc.returncode,
            "respawned": [r["process"] for r in (summary or {}).get("respawned", [])],
            "gaps": (summary or {}).get("respawned", [])}


def link_run(problem, rng, log_dir, mission=60.0):
    """One run in the two-host set-up with the network down for LINK_CUT s at a random
    moment of the mission; the same dict as run()."""
    from p3dx_sokoban.two_hosts import Host, motion_around, namespaces, run_two_robots, \
        set_network
    folder = tempfile.mkdtemp(prefix="chaos-link-")
    delay = rng.uniform(3.0, 0.8 * mission)
    fault = {"kind": "link", "victim": "the network between the hosts", "at": round(delay, 1)}
    cut = {}

    def cut_link(a, b):
        # the mission starts with the clients' START
        while "] START" not in a.log("main"):
            time.sleep(0.1)
        time.sleep(delay)
        cut["down"] = time.time()
        set_network(a.ns, False)
        time.sleep(LINK_CUT)
        set_network(a.ns, True)
        cut["up"] = time.time()
    with namespaces() as (ns_a, ns_b):
        a, b = Host(ns_a, folder), Host(ns_b, folder)
        try:
            result = run_two_robots(a, b, os.path.join(ROOT, "domains", problem + ".pddl"),
                                    os.path.join(ROOT, "domains", "sokoban-twoplayer.pddl"),
                                    folder, parallel=True, during=cut_link)
        finally:
            b.stop()
            a.stop()
    main = result["main"]
    log_path = os.path.join(log_dir, "run-%d.log" % len(os.listdir(log_dir)))
    with open(log_path, "w") as f:
        f.write(main.stdout + "\n--- host B ---\n" + result["remote"])
    boxes_off = boxes_off_goal(problem, result["truth_bag"])
    mission_time = MISSION.search(main.stdout)
    gaps = []
    if "up" in cut:
        motion = motion_around(result["truth_bag"], cut["down"], cut["up"])
        gaps = [{"process": "%s (network down)" % robot, "robot_stopped_s": m["still_s"],
                 "robot_moved_m": m["moved_m"], "moved_while_down_m": 0.0}
                for robot, m in sorted(motion.items())]
    else:
        fault["victim"] += " (not cut: the mission ended first)"
    return {"problem": problem, "kind": "link", "fault": fault, "log": log_path,
            "solved": main.returncode == 0 and "[M1] result: SOLVED" in main.stdout
            and not boxes_off, "boxes_off": boxes_off,
            "mission": float(mission_time.group(1)) if mission_time else None,
            "work": folder, "code": main.returncode, "respawned": [], "gaps": gaps,
            "stop_bound": LINK_STOP_BOUND}


def boxes_off_goal(problem, truth_bag):
    """The boxes with a goal that do not stand on goal cells in the bag's last ground truth."""
    import rosbag
    from pelea.pddl.reader import load_problem_and_domain
    from pelea.sokoban import SokobanGrid
    from p3dx_sokoban.experiment import judge
    _, domain, world = load_problem_and_domain(
        os.path.join(ROOT, "domains", problem + ".pddl"),
        os.path.join(ROOT, "domains", "sokoban-twoplayer.pddl"))
    last = None
    with rosbag.Bag(truth_bag) as bag:
        for _, msg, _ in bag.read_messages(topics=["/sim/ground_truth"]):
            last = msg
    if last is None:
        return ["(no ground truth)"]
    truth = {o.name: list(zip(o.columns, o.rows)) for o in list(last.robots) + list(last.boxes)}
    rows, _ = judge(world, SokobanGrid.from_problem(world, domain), truth)
    return [name for kind, name, _, _, ok, _ in rows if kind == "box" and not ok]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kinds", nargs="+", default=list(KINDS), choices=KINDS)
    parser.add_argument("--problems", nargs="+", default=["experiment-2", "experiment-3"])
    parser.add_argument("--timeout", type=float, default=600.0, help="s per run")
    args = parser.parse_args()
    rng = random.Random("chaos/%d" % args.seed)
    log_dir = tempfile.mkdtemp(prefix="chaos-logs-")
    print("== chaos: %d runs (%s), seed %d; logs in %s" % (
        args.runs, ", ".join(args.kinds), args.seed, log_dir), flush=True)
    baseline = {}
    for problem in args.problems:
        r = run(problem, None, rng, args.timeout, log_dir)
        baseline[problem] = r["mission"]
        print("  undisturbed %s: %s, mission %s s" % (
            problem, "solved" if r["solved"] else "NOT SOLVED", r["mission"]), flush=True)
    runs = []
    for i in range(args.runs):
        problem = args.problems[i % len(args.problems)]
        kind = args.kinds[(i // len(args.problems)) % len(args.kinds)]
        if kind == "link":
            r = link_run(problem, rng, log_dir, baseline[problem] or 60.0)
        else:
            r = run(problem, kind, rng, args.timeout, log_dir, baseline[problem] or 60.0)
        runs.append(r)
        print("  run %2d %s %-10s fault: %s at %s s: %s%s" % (
            i + 1, problem, kind, r["fault"]["victim"], r["fault"]["at"],
            "solved" if r["solved"] else "NOT SOLVED (exit %s)" % r["code"],
            ", mission %.1f s" % r["mission"] if r["mission"] else ""), flush=True)
    print("%-11s %5s %7s %22s %26s" % ("fault", "runs", "solved", "extra mission s (mean)",
                                       "robot stood still s (max)"))
    for kind in args.kinds:
        group = [r for r in runs if r["kind"] == kind]
        extra = [r["mission"] - baseline[r["problem"]] for r in group
                 if r["solved"] and r["mission"] and baseline.get(r["problem"])]
        stops = [g["robot_stopped_s"] for r in group for g in r["gaps"]]
        print("%-11s %5d %4d/%-2d %22s %26s" % (
            kind, len(group), sum(r["solved"] for r in group), len(group),
            "%+.1f" % statistics.mean(extra) if extra else "-",
            "-" if not stops else "never" if None in stops else "%.1f" % max(stops)))
    # a robot that drove on too long after a node of its stack died, or again before it was
    # back (the serial kind kills no node: its robot's watchdog is the simulator's)
    unsafe = [(r, g) for r in runs for g in r["gaps"]
              if g["robot_stopped_s"] is None
              or g["robot_stopped_s"] > r.get("stop_bound", STOP_BOUND)
              or g["moved_while_down_m"] > 0.01]
    print("robot motion without a complete stack (stood still later than %.1f s after the "
          "death, %.1f s after the network went down, or moved again before the node or the "
          "network was back): %d" % (STOP_BOUND, LINK_STOP_BOUND, len(unsafe)))
    for r, g in unsafe:
        print("  %s, %s: stood still after %s s, %.2f m on, then %.2f m more; log %s" % (
            r["problem"], g["process"], g["robot_stopped_s"], g["robot_moved_m"],
            g["moved_while_down_m"], r["log"]))
    bad = [r for r in runs if not r["solved"]]
    print("not solved or a box off its goal: %d" % len(bad))
    for r in bad:
        print("  %s, fault %s at %s s: exit %s, boxes off %s; work folder %s, log %s" % (
            r["problem"], r["fault"]["victim"], r["fault"]["at"], r["code"],
            r["boxes_off"] or "none", r["work"], r["log"]))


if __name__ == "__main__":
    main()
