"""A bag of a run, and playing it back (docs/experiments.md, "Looking at a run afterwards").

`p3dx-experiment --record` runs rosbag's recorder beside the run: every robot's pose
(odometry), its localised pose, its sensors, cmd_vel, its bridge state, the simulator's
ground truth, the joint pushes, the map and the static tf. The bag is the work folder's
run.bag.

    p3dx-replay WORKDIR [--rate 2] [--no-rviz]

plays it back on the ROS master of ROS_MASTER_URI (roslaunch starts one if none runs), with
simulated time from the bag (/clock, use_sim_time), tf rebuilt from its odometry and map poses (replay_frames), the
markers drawn from its ground truth (truth_markers) and the rviz view; the launch ends when
the bag does.
"""
import argparse
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from xml.sax.saxutils import quoteattr

from pelea.config import ConfigError, load
from pelea.pddl import PddlError
from pelea.sokoban import GridError
from p3dx_sokoban.names import ros_name
from p3dx_sokoban.sim.build import load_grid

BAG = "run.bag"
GLOBAL_TOPICS = ("/sim/ground_truth", "/sim/joint_pushes", "/map", "/map_legend", "/tf_static")
# The bag's cost is per message, so nothing that another recorded topic holds: not Motion's
# input `move` (cmd_vel is what reached the driver), nor ROBOT/ground_truth and /sim/markers
# (/sim/ground_truth holds every true pose, and a replay draws the markers from it), nor /tf
# (pose and map_pose hold every transform on it, and a replay rebuilds it: frames.py).
ROBOT_TOPICS = ("pose", "map_pose", "sensors", "cmd_vel", "bridge_state", "localization")


def topics(players):
    return list(GLOBAL_TOPICS) + ["/%s/%s" % (ros_name(p), t) for p in players
                                  for t in ROBOT_TOPICS]


def recorder():
    """The path of rosbag's C++ recorder. Started directly: the `rosbag` command is a Python
    process in front of it, and `rosrun` looks it up with two more (catkin_find); together
    they cost a run about as much CPU as the recorder itself."""
    import roslib.packages
    found = roslib.packages.find_node("rosbag", "record")
    if not found:
        raise RuntimeError("rosbag's recorder is not installed (apt install ros-rosbag: "
                           "tools/setup.sh)")
    return found[0]


def start(work, players, env):
    """rosbag's recorder on the run's topics into WORK/run.bag (its output in
    WORK/rosbag.log)."""
    log = open(os.path.join(work, "rosbag.log"), "w")
    return subprocess.Popen([recorder(), "--output-name",
                             os.path.join(work, BAG)] + topics(players), env=env,
                            stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


def interrupt(proc):
    """Ctrl-C to the recorder, which then closes the bag (run.bag.active -> run.bag) while
    the caller goes on; stop() waits for it. (Not proc.poll(): that would reap the recorder
    and lose its CPU figure.)"""
    if proc.returncode is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass


def stop(proc, timeout=30):
    """Ctrl-C to the recorder (unless interrupt() sent it) and wait until the bag is closed.
    Returns the recorder's own CPU seconds (user + system, from the kernel when it is
    reaped), or None if it was reaped before."""
    interrupt(proc)
    deadline = time.monotonic() + timeout
    while proc.returncode is None:
        try:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        except ChildProcessError:               # reaped elsewhere (Popen.poll)
            return None
        if pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return usage.ru_utime + usage.ru_stime
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            deadline = math.inf
        time.sleep(0.05)
    return None


def replay_launch(bag, rate, rviz, problem, domain, players):
    """The launch file of a replay: the bag on /clock, its tf, and the rviz view of its
    problem."""
    return """<launch>
  <param name="use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="replay" required="true" output="screen"
        args={play}/>
  <node pkg="p3dx_sokoban" type="replay_frames" name="replay_frames">
    <param name="robots" value={robots}/>
  </node>
  <node pkg="p3dx_sokoban" type="truth_markers" name="truth_markers">
    <param name="problem" value={problem}/><param name="domain" value={domain}/>
  </node>
  <node if="{rviz}" pkg="p3dx_sokoban" type="rviz_view" name="rviz" args={view}/>
</launch>
""".format(play=quoteattr("--clock --rate %g %s" % (rate, bag)),
           rviz="true" if rviz else "false", problem=quoteattr(problem),
           domain=quoteattr(domain),
           view=quoteattr("--problem=%s --domain=%s" % (problem, domain)),
           robots=quoteattr(" ".join(ros_name(p) for p in players)))


def replay_main(argv=None):
    parser = argparse.ArgumentParser(prog="p3dx-replay",
                                     description="play a run's bag back, with the rviz view")
    parser.add_argument("work", help="the run's work folder (p3dx-experiment --record)")
    parser.add_argument("--rate", type=float, default=1.0, help="playback speed (1: as run)")
    parser.add_argument("--no-rviz", action="store_true", help="publish only, no rviz")
    args = parser.parse_args(argv)
    bag = os.path.join(os.path.abspath(args.work), BAG)
    if not os.path.isfile(bag):
        parser.exit(2, "p3dx-replay: %s has no %s (record the run with p3dx-experiment "
                       "--record)\n" % (args.work, BAG))
    if not args.rate > 0:
        parser.exit(2, "p3dx-replay: --rate must be above 0\n")
    try:
        config = load(os.path.join(os.path.abspath(args.work), "configuration.xml"))
    except ConfigError as e:
        parser.exit(2, "p3dx-replay: %s\n" % e)
    problem, domain = (config.path_value("GENERAL", k) for k in ("PROBLEM", "DOMAIN"))
    try:
        players = [name for name, _ in load_grid(problem, domain).players]
    except (OSError, PddlError, GridError) as e:
        parser.exit(2, "p3dx-replay: the run's problem %s: %s\n" % (problem, e))
    folder = tempfile.mkdtemp(prefix="p3dx-replay-")
    launch = os.path.join(folder, "replay.launch")
    with open(launch, "w") as f:
        f.write(replay_launch(bag, args.rate, not args.no_rviz, problem, domain, players))
    return subprocess.call(["roslaunch", launch])


if __name__ == "__main__":
    sys.exit(replay_main())
