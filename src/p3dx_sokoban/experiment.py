"""One command per experiment: the simulator from a problem, one robot stack per player, the
PELEA nodes, the bridges connected, no interaction (RF-002); exit 0 when the goals hold in the
simulator's ground truth, 3 when a robot's low battery stopped the run and the robot is on its
home cell in the ground truth, 1 with the reason otherwise.

  p3dx-experiment domains/experiment-3.pddl [--rviz] [--planner symk]

Everything a run leaves is in its work folder: pelea.log (PELEA's whole output: the plan,
every action, replans and their reasons), ros.log (roslaunch's output), ros-logs/ (every ROS
node's own log), results/ (PELEA's results XML and Monitoring's journal, journal.jsonl),
run.json (for --resume). When any ROS node dies the run stops at once and says which node
and its last log lines. roslaunch and PELEA write their logs themselves, in sessions of their
own, so they outlive a p3dx-experiment that is killed: --resume WORKDIR continues its run.

The pure parts (the PELEA configuration, the launch file, judging the ground truth, reading
roslaunch's output) are functions here; main() runs them.
"""
import argparse
import bisect
import fcntl
import itertools
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

from pelea import keys
from pelea.monitoring import read_results
from pelea.pddl import PddlError
from pelea.pddl.reader import load_problem_and_domain
from pelea.transport import free_port
from pelea.sokoban import GridError, SokobanGrid, cell_centre, location_name, parse_location
from p3dx_sokoban.names import pddl_name, ros_name
from p3dx_sokoban import recording, run_plots, tcpros_guard
from p3dx_sokoban.localization import compose, map_to_odom, yaw_of
from p3dx_sokoban.sim.profiles import DEFAULT_PROFILE, PROFILES, profile as sim_profile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Monitoring's last word when a robot was brought home with a low battery
BATTERY_STOP = re.compile(r"\[M1\] the battery of (\S+) is at .* its home cell (pos-\d+-\d+) "
                          r"and the run stopped")
# roslaunch's line for a node process that ended: "[player_01/controller-5] process has died
# [pid ...]" or, for a required node, "=... REQUIRED process [p3dx_sim-1] has died!"
PROCESS_DIED = re.compile(r"process \[([^\]]+)\] has died|\[([^\]]+)\] process has died")
ANSI_ESCAPE = re.compile(r"\x1b\[[0-9;]*m")
# the nodes of a robot stack that roslaunch starts again with --respawn (robot.launch)
RESPAWNING = re.compile(r"^[^/]+/(p2os_driver|motion|sensors|controller|localizer)-\d+$")
# and its line when it starts one again: "[player_01/controller-5] restarting process"
RESTARTING = re.compile(r"\[([^\]]+)\] restarting process")
# m/s and rad/s: a robot slower than both (in the ground truth) stands still
STILL_SPEED = 0.02
STILL_TURN = 0.05




def pelea_config(domain_file, problem_file, players, hub_port, bridge_ports, work,
                 planner="lama-first", controller_host="127.0.0.1", hub_host="127.0.0.1",
                 advance_speed=0.3, turn_speed=0.8, debug=False, parallel=False,
                 battery_min=11.0, homes=None, key_file=None, move_speed=None):
    """The configuration.xml for a run (one Execution per player; homes: player -> the
    home cell where a robot goes when its battery is low, by default its start cell;
    key_file: the mission key, for the hub's CURVE and the bridges' authentication;
    move_speed: m/s of moves without a box, by default advance_speed)."""
    homes = homes or {}
    executions = "".join(
        '  <node id="%s"><term name="TYPE" value="2"/><term name="IP" value="%s"/>'
        '<term name="PORT" value="%d"/>%s</node>\n' % (
            p.upper(), controller_host, bridge_ports[p],
            '<term name="HOME" value="%s"/>' % homes[p] if p in homes else "")
        for p in players)
    network = "1,%d,0,0,1,1,1,0" % len(players)
    return """<configuration>
  <term name="NAME" value="{name}"/>
  <term name="IP" value="{hub_host}"/>
  <term name="PORT" value="{hub_port}"/>
  <term name="DOMAIN" value="{domain}"/>
  <term name="PROBLEM" value="{problem}"/>
  <term name="TEMP_DIR" value="{work}/tmp/"/>
  <term name="OUTPUT_DIR" value="{work}/results/"/>
  <term name="DEBUG" value="{debug}"/>
  <term name="CELL_SIZE" value="0.5"/>
  <term name="ADVANCE_SPEED" value="{advance}"/>
  <term name="MOVE_SPEED" value="{move}"/>
  <term name="TURN_SPEED" value="{turn}"/>{key}
  <node id="M1"><term name="TYPE" value="7"/><term name="NETWORK" value="{network}"/>
    <term name="COMPARISON_CLASS" value="standard"/>
    <term name="EXECUTION_MODE" value="{mode}"/>
    <term name="BATTERY_MIN" value="{battery_min}"/></node>
  <node id="DS1"><term name="TYPE" value="1"/><term name="PLANNERS" value="PLANNER"/></node>
  <node id="PLANNER"><term name="PLANNER_CLASS" value="{planner}"/>
    <term name="PLANNER_MODE" value="1"/><term name="MAX_PLANNING_TIME" value="120"/></node>
  <node id="LLP"><term name="TYPE" value="5"/></node>
  <node id="L2H"><term name="TYPE" value="6"/></node>
{executions}</configuration>
""".format(name=os.path.basename(problem_file)[:-5], hub_host=hub_host, hub_port=hub_port,
           domain=domain_file, problem=problem_file, work=work, advance=advance_speed,
           move=advance_speed if move_speed is None else move_speed, turn=turn_speed, network=network, planner=planner, executions=executions,
           debug="true" if debug else "false", mode="parallel" if parallel else "sequential",
           battery_min=battery_min,
           key='\n  <term name="KEY_FILE" value="%s"/>' % key_file if key_file else "")


def launch_file(problem_file, domain_file, players, bridge_ports, pty_dir, rviz=False,
                sim_args=None, localize=True, key_file=None, respawn=False,
                calibration_dir=None, save_calibration=False, accel=None, rot_accel=None):
    """A roslaunch file with the simulator, one robot stack per player (with its localizer,
    unless localize is False; its odometry calibration in calibration_dir/PLAYER.yaml, learnt
    back there with save_calibration; with the mission key key_file; each robot set to
    accelerate and brake at accel m/s^2 and rot_accel rad/s^2 where given, else at its own)
    and the map frames.
    Every node is required (one that dies ends the launch; with respawn, a robot stack's
    driver, Motion, Sensors, Controller and localizer are started again instead), logs to its
    own file and starts with only the parameters given here (not those an earlier run left on
    the master)."""
    stack = ('<arg name="required" value="false"/><arg name="respawn" value="true"/>'
             if respawn else
             '<arg name="required" value="true"/>')
    sim_params = "".join('<param name="%s" value="%s"/>' % kv for kv in (sim_args or {}).items())
    limits = "".join('<arg name="%s" value="%r"/>' % arg
                     for arg in acceleration_args(accel, rot_accel))
    robots = "".join(
        '  <include file="$(find p3dx_sokoban)/launch/robot.launch">'
        '<arg name="robot" value="{r}"/><arg name="port" value="{pty}/{r}"/>'
        '<arg name="bridge_port" value="{port}"/><arg name="bind_address" value="127.0.0.1"/>'
        '<arg name="output" value="log"/>{stack}'
        '<arg name="clear_params" value="true"/>{limits}{key}{loc}</include>\n'.format(
            r=ros_name(p), pty=pty_dir, port=bridge_ports[p], stack=stack, limits=limits,
            key='<arg name="key_file" value="%s"/>' % key_file if key_file else "",
            loc=('<arg name="problem" value="%s"/><arg name="domain" value="%s"/>'
                 % (problem_file, domain_file) + (
                     '<arg name="calibration_file" value="%s"/>'
                     '<arg name="save_calibration" value="%s"/>'
                     % (calibration_file(calibration_dir, p),
                        "true" if save_calibration else "false")
                     if calibration_dir else "")) if localize else "") for p in players)
    return """<launch>
  <node pkg="p3dx_sokoban" type="p3dx_sim" name="p3dx_sim" output="log" required="true"
        clear_params="true">
    <param name="problem" value="{problem}"/><param name="domain" value="{domain}"/>
    <param name="pty_dir" value="{pty}"/>{sim}
  </node>
{robots}  <include file="$(find p3dx_sokoban)/launch/rviz.launch">
    <arg name="problem" value="{problem}"/><arg name="domain" value="{domain}"/>
    <arg name="rviz" value="{rviz}"/><arg name="output" value="log"/>
    <arg name="localized" value="{localized}"/>
    <arg name="required" value="true"/><arg name="clear_params" value="true"/>
  </include>
</launch>
""".format(problem=problem_file, domain=domain_file, pty=pty_dir, sim=sim_params,
           robots=robots, rviz="true" if rviz else "false",
           localized=" ".join(ros_name(p) for p in players) if localize else "")


def acceleration_args(accel=None, rot_accel=None):
    """robot.launch's [(arg, value)] that set a robot to accelerate and brake at accel m/s^2
    and rot_accel rad/s^2; none for one not given (the robot's own)."""
    return [(name, value) for names, value in ((("max_xaccel", "max_xdecel"), accel),
                                               (("max_yawaccel", "max_yawdecel"), rot_accel))
            if value for name in names]


def calibration_file(folder, player):
    """The odometry calibration file of a PDDL player in a calibration folder."""
    return os.path.join(folder, player + ".yaml")


def write_pictures(work, problem, grid, tracks, events, bound=None):
    """trajectories.png and timeline.png in the work folder, with what they are drawn from:
    tracks.json (the paths, map frame) and events.json (Monitoring's lines with their
    times); the timeline marks the schedule's physical limit (bound, s) where there is one."""
    with open(os.path.join(work, "events.json"), "w") as f:
        json.dump(events, f)
    with open(os.path.join(work, "tracks.json"), "w") as f:
        json.dump(tracks, f)
    trajectories = run_plots.plot_trajectories(os.path.join(work, "trajectories.png"), grid,
                                               cell_centre, tracks, problem.name)
    timeline = run_plots.plot_timeline(os.path.join(work, "timeline.png"),
                                       run_plots.timeline(events), problem.name, bound)
    return [trajectories.path, timeline]


def died_process(line):
    """(roslaunch process name, e.g. 'player_01/controller-5', and its exit code) of a line of
    roslaunch's output that says a process has died, or None; either may be None (for a
    required node roslaunch gives the name on one line and the exit code on the next)."""
    line = ANSI_ESCAPE.sub("", line)          # roslaunch colours a death red
    match = PROCESS_DIED.search(line)
    code = re.search(r"process has died \[pid \d+, exit code (-?\d+)", line)
    if not match and not code:
        return None
    return (match.group(1) or match.group(2)) if match else None, \
        int(code.group(1)) if code else None


def node_log_tail(log_dir, process, count=15):
    """The last lines of what a process wrote, as (file name, lines): its output file
    (NAME-stdout.log, where roslaunch puts a node's stdout with output="log"; node_main puts
    a crash's traceback there too), and its rospy log (NAME.log) only when the output file
    is empty or missing."""
    prefix = process.replace("/", "-")
    found = {}
    for folder, _, files in os.walk(log_dir):
        for name in files:
            if name in (prefix + "-stdout.log", prefix + ".log"):
                with open(os.path.join(folder, name), errors="replace") as f:
                    lines = f.read().splitlines()[-count:]
                if lines:
                    found[name] = lines
    output = prefix + "-stdout.log"
    if output in found:
        return [(output, found[output])]
    return sorted(found.items())


def follow(path, running, offset=0, poll=0.1):
    """The lines of a log file another process writes, from byte offset on, as they come,
    until running() is false and the file has nothing more."""
    with open(path, "rb") as f:
        f.seek(offset)
        pending = b""
        while True:
            pending += f.readline()
            if pending.endswith(b"\n"):
                yield pending.decode("utf-8", "replace")
                pending = b""
                continue
            if not running():
                rest = pending + f.read()
                for line in rest.splitlines(keepends=True):
                    yield line.decode("utf-8", "replace")
                return
            time.sleep(poll)


class AdoptedProcess:
    """A process an earlier p3dx-experiment started (not a child of this one: p3dx-experiment
    --resume), known by its pid, which is also its process group's: the part of Popen's
    interface a run uses."""

    def __init__(self, pid):
        self.pid = pid
        self.returncode = None

    def poll(self):
        if self.pid is None:                # none: a run whose PELEA had already ended
            self.returncode = -1
            return self.returncode
        try:
            # a killed process whose parent died may stay a zombie (state Z) until reaped
            with open("/proc/%d/stat" % self.pid) as f:
                alive = f.read().rsplit(")", 1)[1].split()[0] != "Z"
        except (OSError, IndexError):
            alive = False
        if not alive:
            self.returncode = -1            # its exit code went to its own parent
            return self.returncode
        return None

    def wait(self, timeout=None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll() is None:
            if deadline is not None and time.monotonic() > deadline:
                raise subprocess.TimeoutExpired("pid %d" % self.pid, timeout)
            time.sleep(0.1)
        return self.returncode


class RosSideWatch:
    """Follows roslaunch's output (ros.log, which roslaunch writes itself, so that the ROS
    side outlives this process) and notes the first node that dies (or roslaunch ending by
    itself); on_death() is called once, from the following thread."""

    def __init__(self, roslaunch, log_path, on_death, respawning=False):
        self.roslaunch = roslaunch
        self.log_path = log_path
        self.on_death = on_death
        self.respawning = respawning   # the stacks' respawning nodes may die: not an end
        self.respawned = []         # [(process name, exit code, wall time)] of those deaths
        self.restarted = []         # [(process name, wall time)]: roslaunch started it again
        self.died = None            # roslaunch process name, or "roslaunch"
        self.exit_code = None
        self.stopping = False       # set when we end roslaunch ourselves
        self.ended = threading.Event()   # set when a death is known in full
        self.thread = threading.Thread(target=self._follow, daemon=True)
        self.thread.start()

    def _died(self):
        self.ended.set()
        self.on_death()

    def _follow(self):
        pending = False         # a death seen whose exit code is on the next line
        for line in follow(self.log_path, lambda: self.roslaunch.poll() is None):
            died = died_process(line)
            restarting = RESTARTING.search(ANSI_ESCAPE.sub("", line))
            if restarting:
                self.restarted.append((restarting.group(1), time.time()))
            if pending:
                pending = False
                if died and died[0] is None:
                    self.exit_code = died[1]
                self._died()
            elif died and died[0] and self.respawning and RESPAWNING.match(died[0]):
                self.respawned.append((died[0], died[1], time.time()))
            elif died and died[0] and not self.stopping and self.died is None:
                self.died, self.exit_code = died
                pending = self.exit_code is None
                if not pending:
                    self._died()
        if pending:
            self._died()
        elif not self.stopping and self.died is None:
            self.died = "roslaunch"
            self._died()


def position_error(cells, pose, size=0.5):
    """How far an object's centre is from the centre of its cell(s), m."""
    if not cells or pose is None:
        return None
    xs, ys = zip(*(cell_centre(tuple(c), size) for c in cells))
    return math.hypot(pose[0] - sum(xs) / len(xs), pose[1] - sum(ys) / len(ys))


def judge(problem, grid, truth, poses=None):
    """Rows (kind, name, final cells, target, ok, position error) for every box and robot, and
    whether every goal of the problem holds in the ground truth (truth: name -> list of
    (column, row); poses: name -> (x, y) in the map frame)."""
    poses = poses or {}
    rows, ok = [], True
    goals = {lit.atom.args[0]: lit.atom.predicate for lit in problem.goal if lit.positive}
    for name, _ in grid.stones + grid.bigs:
        cells = truth.get(name, [])
        on_goal = bool(cells) and all(tuple(c) in grid.goals for c in cells)
        wanted = name in goals
        rows.append(("box", name, cells, "goal" if wanted else "-", on_goal or not wanted,
                     position_error(cells, poses.get(name))))
        ok = ok and (on_goal or not wanted)
    for name, _ in grid.players:
        cells = truth.get(name, [])
        rows.append(("robot", name, cells, "-", True, position_error(cells, poses.get(name))))
    return rows, ok


def stack_gaps(respawned, restarted, truth, still_speed=STILL_SPEED, still_turn=STILL_TURN,
               still_for=0.5):
    """What a robot did while a node of its stack was dead, in the ground truth: how long
    after the death it came to stand still (neither driving nor turning, for still_for s or
    until roslaunch started the node again, whichever comes first: a robot may go on once
    its stack is back, e.g. onto the grid) and how far it went and turned until then, and
    how far it moved after that until the node was started again (a robot that
    drives again without a complete stack). respawned: [(process, exit code, wall time of the
    death)]; restarted: [(process, wall time)]; truth: robot -> [(t, x, y, yaw)]. Returns
    one dict per death."""
    gaps = []
    for process, _, died in respawned:
        robot = pddl_name(process.split("/")[0])
        back = min((t for p, t in restarted if p == process and t >= died), default=None)
        samples = [s for s in sorted(truth.get(robot, [])) if s[0] >= died]
        steps = [(t0, t1, math.hypot(x1 - x0, y1 - y0),
                  abs(math.atan2(math.sin(a1 - a0), math.cos(a1 - a0))))
                 for (t0, x0, y0, a0), (t1, x1, y1, a1) in zip(samples, samples[1:])]
        moving = [t1 > t0 and (d / (t1 - t0) > still_speed or turn / (t1 - t0) > still_turn)
                  for t0, t1, d, turn in steps]
        # the robot stands still from the start of the first still_for s without motion
        stopped = None
        for k, (t0, _, _, _) in enumerate(steps):
            until = t0 + still_for if back is None else max(t0, min(t0 + still_for, back))
            later = itertools.islice(zip(steps, moving), k + 1, None)
            window = [moving[k]] + [m for _, m in itertools.takewhile(
                lambda step_moving: step_moving[0][0] < until, later)]
            if not any(window) and steps[-1][1] >= until:
                stopped = t0
                break
        end = stopped if stopped is not None else (samples[-1][0] if samples else died)
        gaps.append({
            "process": process, "robot": robot, "died": died, "restarted": back,
            "robot_stopped_s": round(end - died, 2) if stopped is not None else None,
            "robot_moved_m": round(sum(d for t0, _, d, _ in steps if t0 < end), 3),
            "robot_turned_deg": round(math.degrees(sum(a for t0, _, _, a in steps
                                                       if t0 < end)), 1),
            "moved_while_down_m": round(sum(d for t0, t1, d, _ in steps if t0 >= end and (
                back is None or t1 <= back)), 3)})
    return gaps


class PoseErrors:
    """Each robot's localisation error: every estimate (map_pose) against the ground truth
    interpolated at the estimate's stamp (both in the map frame)."""

    MAX_GAP = 0.25            # s: truth samples farther apart than this are not interpolated

    def __init__(self):
        self.truth = {}       # robot -> [(t, x, y, yaw)], in time order
        self.estimates = {}   # robot -> [(t, x, y, yaw)]

    def add_truth(self, robot, t, x, y, yaw):
        self.truth.setdefault(robot, []).append((t, x, y, yaw))

    def add_estimate(self, robot, t, x, y, yaw):
        self.estimates.setdefault(robot, []).append((t, x, y, yaw))

    def errors(self, robot):
        """[(position error m, heading error rad)] of every estimate the truth brackets."""
        truth = sorted(self.truth.get(robot, []))
        times = [t for t, _, _, _ in truth]
        out = []
        for t, x, y, yaw in self.estimates.get(robot, []):
            i = bisect.bisect_left(times, t)
            if i == 0 or i == len(times) or times[i] - times[i - 1] > self.MAX_GAP:
                continue
            (t0, x0, y0, a0), (t1, x1, y1, a1) = truth[i - 1], truth[i]
            f = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
            da = math.atan2(math.sin(a1 - a0), math.cos(a1 - a0))
            tx, ty, ta = x0 + f * (x1 - x0), y0 + f * (y1 - y0), a0 + f * da
            out.append((math.hypot(x - tx, y - ty),
                        abs(math.atan2(math.sin(yaw - ta), math.cos(yaw - ta)))))
        return out

    def summary(self):
        """{robot: {samples, mean_m, max_m, mean_rad, max_rad}} of the robots with errors."""
        out = {}
        for robot in sorted(self.estimates):
            e = self.errors(robot)
            if e:
                out[robot] = {"samples": len(e), "mean_m": sum(d for d, _ in e) / len(e),
                              "max_m": max(d for d, _ in e),
                              "mean_rad": sum(a for _, a in e) / len(e),
                              "max_rad": max(a for _, a in e)}
        return out


def _cells(cells):
    return "+".join(location_name(tuple(c)) for c in cells) or "?"


def _key_values(parser, values, option):
    bad = [v for v in values if "=" not in v or not v.split("=", 1)[0]]
    if bad:
        parser.error("%s takes NAME=VALUE, not %r" % (option, bad[0]))
    return dict(v.split("=", 1) for v in values)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="p3dx-experiment",
                                     description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("problem", nargs="?",
                        default=os.path.join(ROOT, "domains", "experiment-3.pddl"))
    parser.add_argument("--domain", help="default: found next to the problem")
    parser.add_argument("--rviz", action="store_true", help="open the rviz view")
    parser.add_argument("--planner", default="lama-first", help="lama-first, symk, metric-ff, lama-first+symk "
                        "(both at once: docs/pelea.md)")
    parser.add_argument("--timeout", type=float, default=900.0, help="s for the whole run")
    parser.add_argument("--sim", action="append", default=[], metavar="PARAM=VALUE",
                        help="a simulator parameter (e.g. odom_noise=0.01), repeatable")
    parser.add_argument("--sim-profile", metavar="NAME",
                        help="the simulated robots' profile: %s (default %s)" % (
                            ", ".join(sorted(PROFILES)), DEFAULT_PROFILE))
    parser.add_argument("--no-localize", action="store_true",
                        help="run the robots on odometry alone (no localizer on the map)")
    parser.add_argument("--calibration", metavar="DIR",
                        help="each robot's odometry calibration, DIR/PLAYER.yaml: its "
                        "localizer's prior where there is one (docs/localization.md)")
    parser.add_argument("--save-calibration", action="store_true",
                        help="write what each localizer learns of its robot's odometry to "
                        "--calibration's folder (created if need be), for the next run")
    parser.add_argument("--summary", help="also write the summary as JSON to this file")
    parser.add_argument("--record", action="store_true",
                        help="a bag of the run in its work folder (run.bag; p3dx-replay plays "
                        "it back)")
    parser.add_argument("--parallel", action="store_true",
                        help="run non-conflicting actions of different robots at once")
    parser.add_argument("--advance-speed", type=float, default=0.3, metavar="M/S",
                        help="a push's speed (PELEA's ADVANCE_SPEED; default 0.3)")
    parser.add_argument("--move-speed", type=float, metavar="M/S",
                        help="the speed of a move without a box (MOVE_SPEED; default: the "
                             "advance speed)")
    parser.add_argument("--turn-speed", type=float, default=0.8, metavar="RAD/S",
                        help="a turn's speed (TURN_SPEED; default 0.8)")
    parser.add_argument("--accel", type=float, metavar="M/S2",
                        help="set the robots to accelerate and brake at this (SETA; default: "
                             "their own, ARCOS's 0.3); a robot keeps it at most its "
                             "TransAccelTop")
    parser.add_argument("--rot-accel", type=float, metavar="RAD/S2",
                        help="likewise for turns (SETRA; default: their own, ARCOS's 100 "
                             "deg/s^2)")
    parser.add_argument("--battery-min", type=float, default=11.0, metavar="V",
                        help="below this battery voltage a robot goes home and the run stops "
                        "(default 11.0)")
    parser.add_argument("--home", action="append", default=[], metavar="PLAYER=CELL",
                        help="a robot's home cell, e.g. player-01=pos-2-2 (default: its start "
                        "cell), repeatable")
    parser.add_argument("--respawn", action="store_true",
                        help="a robot stack's driver, Motion, Sensors, Controller or localizer "
                        "that dies is started again (robot.launch respawn), instead of ending "
                        "the run; the simulator stays required")
    parser.add_argument("--debug", action="store_true",
                        help="PELEA prints its messages (the sensors and states in XML too)")
    parser.add_argument("--resume", metavar="WORKDIR",
                        help="continue the run of that work folder, whose p3dx-experiment or "
                        "whole PELEA side was killed (its ROS side, the simulator with it, "
                        "still runs): PELEA's Monitoring resumes the mission from its journal; "
                        "the run's own options are used")
    args = parser.parse_args(argv)
    resumed = None
    if args.resume:
        resumed = _resumable(parser, os.path.abspath(args.resume))
        args = argparse.Namespace(**dict(resumed["args"], resume=args.resume))
    sim_args = _key_values(parser, args.sim, "--sim")
    if args.sim_profile:
        sim_args["profile"] = args.sim_profile
    try:
        sim_profile(sim_args.get("profile"))
    except ValueError as e:
        parser.error(str(e))
    if not resumed:
        _check_calibration(parser, args)
        for option, value in (("--accel", args.accel), ("--rot-accel", args.rot_accel)):
            if value is not None and not value > 0:
                parser.error("%s %s: an acceleration is a positive number" % (option, value))
    started = time.monotonic()
    problem_file = os.path.abspath(args.problem)
    try:
        domain_file, domain, problem = load_problem_and_domain(problem_file, args.domain)
        grid = SokobanGrid.from_problem(problem, domain)
    except (OSError, PddlError, GridError) as e:
        parser.exit(2, "p3dx-experiment: %s\n" % e)
    domain_file = os.path.abspath(domain_file)
    players = [n for n, _ in grid.players]
    if resumed:
        work = resumed["work"]
        config_path = os.path.join(work, "configuration.xml")
    else:
        work = tempfile.mkdtemp(prefix="p3dx-experiment-")
        config_path = _write_run_files(parser, args, work, problem_file, domain_file, players,
                                       sim_args)
    print("[experiment] %s: %d robots (%s); work folder %s%s" % (
        problem.name, len(players), ", ".join(players), work,
        " (resumed)" if resumed else ""), flush=True)

    # SIGTERM (a CI's or a batch system's stop) ends the run as Ctrl-C does: nothing left
    signal.signal(signal.SIGTERM, _interrupt)
    pelea = []                                  # the PELEA launcher, once started
    recorder = []                               # rosbag record, once started (--record)

    def stop_pelea():
        for proc in pelea:
            _kill_group(proc, signal.SIGTERM, 3)

    if resumed:
        env, own_master = resumed["env"], resumed["own_master"]
        roslaunch = AdoptedProcess(resumed["roslaunch"])
        if resumed["pelea"]:
            pelea.append(AdoptedProcess(resumed["pelea"]))
    else:
        env, own_master = _ros_environment(work)
        # roslaunch writes ros.log itself: the ROS side outlives this process (--resume)
        with open(os.path.join(work, "ros.log"), "w") as ros_log:
            roslaunch = subprocess.Popen(
                ["roslaunch"] + (["-p", env["ROS_MASTER_URI"].rsplit(":", 1)[1]]
                                 if own_master else [])
                + [os.path.join(work, "experiment.launch")], stdin=subprocess.DEVNULL,
                stdout=ros_log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        _write_run_record(work, args=dict(vars(args), problem=problem_file),
                          master=env["ROS_MASTER_URI"], own_master=own_master,
                          roslaunch=roslaunch.pid, pelea=None)
    watch = RosSideWatch(roslaunch, os.path.join(work, "ros.log"), stop_pelea, args.respawn)
    timed_out = []
    timer = threading.Timer(args.timeout, lambda: (timed_out.append(1), stop_pelea()))
    timer.daemon = True
    timer.start()
    reason, battery_stop, summary = None, None, None
    try:
        summary, battery_stop, reason = _run(args, problem, grid, players, work, config_path,
                                             env, watch, pelea, timed_out, started, recorder)
    except KeyboardInterrupt:
        reason = "interrupted"
        print("[experiment] interrupted: stopping PELEA and the ROS side", flush=True)
    except RosSideDied as e:
        reason = str(e)
        print("[experiment] %s" % reason, flush=True)
        for name, lines in node_log_tail(os.path.join(work, "ros-logs"), watch.died):
            print("  --- last lines of %s" % name)
            for line in lines:
                print("  | " + line)
    finally:
        timer.cancel()
        stop_pelea()
        for proc in recorder:
            recording.stop(proc)
        watch.stopping = True
        # a ROS side that already lost a node is not waited for long
        _kill_group(roslaunch, signal.SIGINT, 3 if watch.died else 30)
        if not own_master:
            _clear_run_parameters(env["ROS_MASTER_URI"], players)
    wall = time.monotonic() - started
    # the summary as JSON: always in the work folder (p3dx-report reads it), and where asked
    for path in filter(None, (os.path.join(work, "summary.json"), args.summary)):
        with open(path, "w") as f:
            json.dump(dict(summary or {"problem": problem.name, "pelea": [], "results": [],
                                       "objects": [], "battery_stop": None},
                           solved=reason is None, reason=reason, wall_seconds=wall,
                           work=work, pelea_log=os.path.join(work, "pelea.log")), f, indent=1)
    print("  logs: %s (PELEA), %s (roslaunch), %s (each ROS node)" % tuple(
        os.path.join(work, n) for n in ("pelea.log", "ros.log", "ros-logs/")))
    if reason and battery_stop and battery_stop["reached"]:
        print("== STOPPED: %s went home with a low battery (in the ground truth)"
              % battery_stop["robot"])
        return 3
    if reason:
        print("== NOT SOLVED: %s" % reason)
        return 1
    print("== SOLVED: every goal holds in the simulator's ground truth")
    return 0


def _check_calibration(parser, args):
    """--calibration DIR as an absolute folder (created for --save-calibration); a parser
    error for a folder that is not there to read, or --save-calibration without it."""
    if args.save_calibration and not args.calibration:
        parser.error("--save-calibration needs --calibration DIR: the folder to write to")
    if not args.calibration:
        return
    args.calibration = os.path.abspath(os.path.expanduser(args.calibration))
    if args.no_localize:
        parser.error("--calibration: the localizers use it, and --no-localize leaves them out")
    if args.save_calibration:
        try:
            os.makedirs(args.calibration, exist_ok=True)
        except OSError as e:
            parser.error("--calibration %s: %s" % (args.calibration, e))
    elif not os.path.isdir(args.calibration):
        parser.error("--calibration %s: no such folder (--save-calibration creates it)"
                     % args.calibration)


class RosSideDied(RuntimeError):
    pass


RUN_RECORD = "run.json"     # in the work folder: what p3dx-experiment --resume needs


def _write_run_files(parser, args, work, problem_file, domain_file, players, sim_args):
    """The work folder's mission key, launch file and PELEA configuration; returns the
    configuration's path."""
    bridge_ports = {p: free_port() for p in players}
    hub_port = free_port()
    # every run has its own mission key, as a mission on real robots does (docs/security.md)
    key_file = os.path.join(work, keys.FILE_NAME)
    keys.create(key_file)
    with open(os.path.join(work, "experiment.launch"), "w") as f:
        f.write(launch_file(problem_file, domain_file, players, bridge_ports,
                            os.path.join(work, "pty"), args.rviz, sim_args,
                            localize=not args.no_localize, key_file=key_file,
                            respawn=args.respawn, calibration_dir=args.calibration,
                            save_calibration=args.save_calibration,
                            accel=args.accel, rot_accel=args.rot_accel))
    config_path = os.path.join(work, "configuration.xml")
    with open(config_path, "w") as f:
        f.write(pelea_config(domain_file, problem_file, players, hub_port,
                             bridge_ports, work, args.planner, debug=args.debug,
                             parallel=args.parallel, battery_min=args.battery_min,
                             homes=_key_values(parser, args.home, "--home"),
                             key_file=key_file, advance_speed=args.advance_speed,
                             move_speed=args.move_speed, turn_speed=args.turn_speed))
    return config_path


def _write_run_record(work, **fields):
    """Merge fields into the work folder's run record (written whole, then renamed)."""
    path = os.path.join(work, RUN_RECORD)
    record = {}
    if os.path.exists(path):
        with open(path) as f:
            record = json.load(f)
    record.update(fields)
    with open(path + ".tmp", "w") as f:
        json.dump(record, f, indent=1)
    os.replace(path + ".tmp", path)


def journal_ended(work):
    """The outcome of the work folder's mission (e.g. "SOLVED") when its journal has a result
    record at its end, else None."""
    from pelea import journal
    path = os.path.join(work, "results", journal.FILE_NAME)
    if not os.path.exists(path):
        return None
    records, _ = journal.read(path)
    return records[-1].get("outcome", "?") if records and records[-1]["event"] == "result" \
        else None


def _resumable(parser, work):
    """What p3dx-experiment --resume WORKDIR continues: the run record, with the work folder,
    the environment of its ROS side and whether PELEA still runs; exits with 2 and the
    reason when that run cannot be continued."""
    import rosgraph
    path = os.path.join(work, RUN_RECORD)
    try:
        with open(path) as f:
            record = json.load(f)
        missing = [k for k in ("args", "master", "roslaunch") if k not in record]
        if missing:
            raise ValueError("%s lacks %s" % (path, ", ".join(missing)))
    except (OSError, ValueError) as e:
        parser.exit(2, "p3dx-experiment: --resume %s: no run record there (%s): not the work "
                    "folder of a p3dx-experiment run\n" % (work, e))
    if AdoptedProcess(record["roslaunch"]).poll() is not None or not rosgraph.is_master_online(
            record["master"]):
        parser.exit(2, "p3dx-experiment: --resume %s: the run's ROS side (roslaunch pid %d, "
                    "master %s) is gone, and the simulated world with it: the run cannot be "
                    "continued\n" % (work, record["roslaunch"], record["master"]))
    pelea = record.get("pelea")
    record.update(work=work, pelea=pelea if pelea and AdoptedProcess(pelea).poll() is None
                  else None)
    record["env"] = dict(os.environ, ROS_LOG_DIR=os.path.join(work, "ros-logs"),
                         ROS_MASTER_URI=record["master"], PYTHONUNBUFFERED="1")
    record["env"].setdefault("ROS_IP", "127.0.0.1")
    os.environ["ROS_MASTER_URI"] = record["master"]
    os.environ.setdefault("ROS_IP", "127.0.0.1")
    return record


def _interrupt(*_):
    raise KeyboardInterrupt


_master_lock = None


def _kill_group(proc, sig, wait):
    """Send sig to a process's group; SIGKILL the group if it has not ended after wait s."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, sig)
            proc.wait(wait)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
        except ProcessLookupError:
            pass


def _experiment_on(master_uri):
    """Whether another experiment's simulator runs on a master: registered there, and
    answering as the simulator (publishing its ground truth). A node killed without
    unregistering leaves its name behind, and its port may since belong to another node,
    which would answer too."""
    import socket
    import xmlrpc.client
    import rosgraph
    try:
        uri = rosgraph.Master("/p3dx_experiment_check", master_uri=master_uri).lookupNode(
            "/p3dx_sim")
    except rosgraph.MasterError:
        return False
    old_timeout = socket.getdefaulttimeout()
    socket.setdefaulttimeout(2.0)
    try:
        code, _, topics = xmlrpc.client.ServerProxy(uri).getPublications(
            "/p3dx_experiment_check")
        return code == 1 and any(t == "/sim/ground_truth" for t, _ in topics)
    except (OSError, xmlrpc.client.Error):
        return False
    finally:
        socket.setdefaulttimeout(old_timeout)


def _claim_master(master_uri):
    """An open file holding an exclusive lock for this master on this machine, or None when
    another experiment here holds it (a lock, not a look at the master: two runs started
    together would both see a free master)."""
    folder = os.path.join(tempfile.gettempdir(), "p3dx_sokoban")
    os.makedirs(folder, exist_ok=True)
    lock = open(os.path.join(folder, "master-%s.lock" % re.sub(r"\W", "_", master_uri)), "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return lock
    except OSError:
        lock.close()
        return None


def _ros_environment(work):
    """(The environment for roslaunch and PELEA, whether roslaunch must start its own master):
    the running master if there is one and no other experiment uses it (its node names
    would clash), else a master of our own; every node's log in WORK/ros-logs. Sets
    ROS_MASTER_URI in this process too."""
    import rosgraph
    # PYTHONUNBUFFERED: roslaunch and PELEA write their logs line by line, as they go
    env = dict(os.environ, ROS_LOG_DIR=os.path.join(work, "ros-logs"), PYTHONUNBUFFERED="1")
    master_uri = os.environ.get("ROS_MASTER_URI", "")
    if master_uri and rosgraph.is_master_online(master_uri):
        global _master_lock             # held until this process ends
        _master_lock = _claim_master(master_uri)
        if _master_lock and not _experiment_on(master_uri):
            print("[experiment] ROS master %s (the one running)" % master_uri, flush=True)
            return env, False
        print("[experiment] another experiment runs on the master at %s: this one starts "
              "its own" % master_uri, flush=True)
    uri = "http://127.0.0.1:%d" % free_port()
    env["ROS_MASTER_URI"] = uri
    env.setdefault("ROS_IP", "127.0.0.1")
    os.environ["ROS_MASTER_URI"] = uri
    os.environ.setdefault("ROS_IP", "127.0.0.1")
    print("[experiment] ROS master %s (export ROS_MASTER_URI=%s to look in)" % (uri, uri),
          flush=True)
    return env, True


def _clear_run_parameters(master_uri, players):
    """Delete the parameters this run's nodes had on a master that outlives the run, so the
    next run or launch there does not start with them (a fault, a port)."""
    import rosgraph
    master = rosgraph.Master("/p3dx_experiment_cleanup", master_uri=master_uri)
    for namespace in ["/p3dx_sim", "/map_frames"] + ["/" + ros_name(p) for p in players]:
        try:
            if master.hasParam(namespace):
                master.deleteParam(namespace)
        except (rosgraph.MasterError, OSError):
            pass                    # the master is gone: nothing left to clean


def _stamped_pose(header, pose):
    """(t, x, y, yaw) of a stamped pose message's header and pose."""
    return header.stamp.to_sec(), pose.position.x, pose.position.y, yaw_of(pose.orientation)


def _check_ros_side(watch):
    if not watch.ended.is_set():
        return
    if watch.died == "roslaunch":
        raise RosSideDied("roslaunch ended by itself (see ros.log)")
    if watch.died:
        raise RosSideDied("the ROS node %s died%s" % (
            watch.died, "" if watch.exit_code is None else " (exit code %d)" % watch.exit_code))


def _run(args, problem, grid, players, work, config_path, env, watch, pelea, timed_out,
         started, recorder):
    """The run itself, once roslaunch is started: returns (summary dict, battery stop, reason
    or None). Raises RosSideDied when a ROS node died."""
    import rosgraph
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from p3dx_sokoban.msg import GroundTruth, JointPush
    from std_msgs.msg import String
    deadline = time.monotonic() + 60
    while not rosgraph.is_master_online(os.environ["ROS_MASTER_URI"]):
        _check_ros_side(watch)
        if time.monotonic() > deadline:
            raise RosSideDied("the ROS master did not start (see %s/ros.log)" % work)
        time.sleep(0.2)
    tcpros_guard.init_node("experiment", anonymous=True, disable_signals=True)
    if args.record:
        recorder.append(recording.start(work, players, env))
    truth, poses = {}, {}
    states = {}
    lock = threading.Lock()

    tracks = run_plots.Tracks()
    odom_origin = {}                 # robot -> map pose of its odometry's origin

    def on_truth(msg):
        with lock:
            for o in list(msg.robots) + list(msg.boxes):
                truth[o.name] = list(zip(o.columns, o.rows))
                poses[o.name] = (o.pose.x, o.pose.y)
            for o in msg.robots:
                true_pose, odometry = (o.pose.x, o.pose.y, o.pose.theta), (
                    o.odometry.x, o.odometry.y, o.odometry.theta)
                origin = odom_origin.setdefault(o.name, map_to_odom(true_pose, odometry))
                tracks.add_robot(o.name, "truth", o.pose.x, o.pose.y)
                tracks.add_robot(o.name, "odometry", *compose(origin, odometry)[:2])
            for o in msg.boxes:
                tracks.add_box(o.name, o.kind, o.pose.x, o.pose.y)

    rospy.Subscriber("/sim/ground_truth", GroundTruth, on_truth)
    pose_errors = PoseErrors()

    def on_estimate(player, msg):
        pose_errors.add_estimate(player, *_stamped_pose(msg.header, msg.pose.pose))
        with lock:
            tracks.add_robot(player, "estimate", msg.pose.pose.position.x,
                             msg.pose.pose.position.y)

    for p in players:
        rospy.Subscriber("/%s/ground_truth" % ros_name(p), Odometry, lambda m, p=p: (
            pose_errors.add_truth(p, *_stamped_pose(m.header, m.pose.pose))))
        rospy.Subscriber("/%s/map_pose" % ros_name(p), PoseWithCovarianceStamped,
                         lambda m, p=p: on_estimate(p, m))
    joint_pushes = []
    rospy.Subscriber("/sim/joint_pushes", JointPush, lambda m: joint_pushes.append(
        {"box": m.box, "robots": list(m.robots), "start_skew": m.start_skew}))
    for p in players:
        rospy.Subscriber("/%s/bridge_state" % ros_name(p), String,
                         lambda m, p=p: states.__setitem__(p, m.data))
    deadline = time.monotonic() + 90
    # resumed: a Controller whose Execution went with the killed PELEA says "closed" or
    # "error ...", and serves a new one all the same
    up = (lambda s: bool(s)) if args.resume else (lambda s: "listening" in s)
    while not (truth and all(up(states.get(p, "")) for p in players)):
        _check_ros_side(watch)
        if time.monotonic() > deadline:
            raise RosSideDied("the robot stacks did not come up: %s (see %s/ros.log)"
                              % (states, work))
        time.sleep(0.2)
    pelea_log = os.path.join(work, "pelea.log")
    offset = os.path.getsize(pelea_log) if os.path.exists(pelea_log) else 0
    if pelea:
        print("[experiment] simulator and %d robot stacks up; PELEA still runs (pid %d): "
              "following it" % (len(players), pelea[0].pid), flush=True)
    elif args.resume and journal_ended(work):
        print("[experiment] simulator and %d robot stacks up; the mission had ended: judging "
              "the world" % len(players), flush=True)
        pelea.append(AdoptedProcess(None))
    else:
        print("[experiment] simulator and %d robot stacks up; starting PELEA%s" % (
            len(players), " (its Monitoring resumes the mission from its journal)"
            if args.resume else ""), flush=True)
        # PELEA writes pelea.log itself, so that it outlives this process (--resume)
        with open(pelea_log, "a") as log:
            pelea.append(subprocess.Popen(
                [sys.executable, "-m", "pelea.launcher", "-c", config_path], stdout=log,
                stderr=subprocess.STDOUT, env=env, start_new_session=True))
        _write_run_record(work, pelea=pelea[0].pid)
    if watch.ended.is_set():             # died while PELEA was being started
        _kill_group(pelea[0], signal.SIGTERM, 3)
    summary_lines = []
    battery_stop = None
    events = []                      # (seconds since the start, line): for the timeline
    for line in follow(pelea_log, lambda: pelea[0].poll() is None, offset):
        events.append((round(time.monotonic() - started, 3), line.rstrip("\n")))
        sys.stdout.write(line)
        sys.stdout.flush()
        if line.startswith("[M1] result:"):
            summary_lines.append(line.strip())
        stopped = BATTERY_STOP.match(line)
        if stopped:
            battery_stop = {"robot": stopped.group(1), "home": stopped.group(2)}
    code = pelea[0].wait()
    if isinstance(pelea[0], AdoptedProcess):
        # not our child: its exit code went elsewhere; the journal says how the mission ended
        outcome = journal_ended(work)
        code = 0 if outcome == "SOLVED" else 1
        summary_lines = summary_lines or ["[M1] result: %s (from the journal)" % outcome]
    _check_ros_side(watch)
    if timed_out:
        return None, None, "timed out after %.0f s" % args.timeout
    # RF-016: every Controller reports its socket closed at the end
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not all(states.get(p) == "closed" for p in players):
        time.sleep(0.1)
    time.sleep(0.5)                                  # one more ground-truth message
    _check_ros_side(watch)
    for proc in recorder:
        recording.interrupt(proc)        # the run is over: the bag closes while we judge it
    with lock:
        final, final_poses = dict(truth), dict(poses)
    rows, ok = judge(problem, grid, final, final_poses)
    print("\n== summary: %s" % problem.name)
    for line in summary_lines:
        print("  PELEA: %s" % line.split("result: ", 1)[1])
    results_dir = os.path.join(work, "results")
    # PELEA's results XML; its journal (journal.jsonl) is beside it
    results = [os.path.join(results_dir, r) for r in sorted(os.listdir(results_dir))
               if r.startswith("results_") and r.endswith(".xml")] \
        if os.path.isdir(results_dir) else []
    record = read_results(results[-1]) if results else {}
    mission, bound, lag = (float(record[k]) if record.get(k) else None
                           for k in ("MISSIONTIME", "MISSIONBOUND", "REPORTLAGMAX"))
    if mission is not None and bound:
        print("  mission time %.1f s; the schedule's physical limit %.1f s; ratio %.2f"
              % (mission, bound, mission / bound))
    if lag is not None:
        print("  the latest report reached Monitoring %.0f ms after its move ended" % (1000 * lag))
    for kind, name, cells, target, good, error in rows:
        print("  %-5s %-10s %-22s %-5s %-16s %s" % (
            kind, name, _cells(cells), target, "ok" if good else "NOT ON ITS GOAL",
            "%.1f mm from the cell centre" % (1000 * error) if error is not None else ""))
    for push in joint_pushes:
        print("  joint push of %s by %s: the robots' advance commands reached them %.1f ms "
              "apart" % (push["box"], " and ".join(push["robots"]), 1000 * push["start_skew"]))
    localization = pose_errors.summary()
    for robot, e in localization.items():
        print("  localisation of %s against the ground truth: %.1f mm mean, %.1f mm max; "
              "%.2f deg mean, %.2f deg max (%d estimates)" % (
                  robot, 1000 * e["mean_m"], 1000 * e["max_m"], math.degrees(e["mean_rad"]),
                  math.degrees(e["max_rad"]), e["samples"]))
    if getattr(args, "calibration", None):
        print("  odometry calibration: %s/PLAYER.yaml%s" % (
            args.calibration, ", learnt back there as the localizers stop"
            if args.save_calibration else ""))
    print("  bridges: %s" % ", ".join("%s %s" % (p, states.get(p)) for p in players))
    gaps = stack_gaps(watch.respawned, watch.restarted, pose_errors.truth)
    for (name, exit_code, _), gap in zip(watch.respawned, gaps):
        print("  respawned: %s (it died%s; %s); its robot %s, %.2f m and %.0f deg on, and "
              "moved %.2f m more before the node was started again" % (
                  name, "" if exit_code is None else ", exit code %d" % exit_code,
                  "started again after %.1f s" % (gap["restarted"] - gap["died"])
                  if gap["restarted"] else "not started again",
                  "stood still %.1f s after the death" % gap["robot_stopped_s"]
                  if gap["robot_stopped_s"] is not None else "did not come to stand still",
                  gap["robot_moved_m"], gap["robot_turned_deg"], gap["moved_while_down_m"]))
    with lock:
        track_data = tracks.as_dict()
    pictures = write_pictures(work, problem, grid, track_data, events, bound)
    print("  pictures: %s" % ", ".join(pictures))
    bag = recorder_cpu = None
    if recorder:
        recorder_cpu = recording.stop(recorder.pop())
        bag = os.path.join(work, recording.BAG)
        print("  bag: %s (%s; play it back: p3dx-replay %s)" % (
            bag, "%.1f MB" % (os.path.getsize(bag) / 1e6) if os.path.exists(bag)
            else "NOT WRITTEN, see rosbag.log", work))
    print("  wall time %.1f s; results %s" % (time.monotonic() - started,
                                             ", ".join(results) or "none"))
    reason = None
    if battery_stop:
        home = parse_location(battery_stop["home"])
        battery_stop["reached"] = final.get(battery_stop["robot"]) == [home]
        print("  stopped: %s's battery was low; it is %s its home cell %s" % (
            battery_stop["robot"], "on" if battery_stop["reached"] else "NOT on",
            battery_stop["home"]))
        reason = "stopped for a low battery" + ("" if battery_stop["reached"] else
                                                ", and the robot is not home")
    elif code != 0:
        reason = "PELEA did not solve the problem (exit %d)" % code
    elif not ok:
        reason = "PELEA says solved, but the ground truth has boxes off their goals"
    elif not all(states.get(p) == "closed" for p in players):
        reason = "not every Controller closed its socket (RF-016): %s" % states
    summary = {"problem": problem.name, "pelea": summary_lines, "joint_pushes": joint_pushes,
               "battery_stop": battery_stop, "results": results, "localization": localization,
               "pictures": pictures, "bag": bag, "recorder_cpu_seconds": recorder_cpu,
               "mission_seconds": mission, "bound_seconds": bound, "report_lag_seconds": lag,
               "respawned": [dict(g, exit_code=c, time=t)
                             for (_, c, t), g in zip(watch.respawned, gaps)],
               "objects": [{"kind": k, "name": n, "cells": c, "ok": g, "position_error": e}
                           for k, n, c, _, g, e in rows]}
    return summary, battery_stop, reason
