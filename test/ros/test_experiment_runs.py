"""p3dx-experiment as a user runs it: a problem kept outside domains/ (the domain given with
--domain), two runs at once on one machine, and a ROS node that dies in the middle of a run."""
import os
import re
import signal
import subprocess
import threading
import time

from pelea.pddl import problem_to_pddl
from pelea.sokoban import grid_to_problem, read_map
from support import DOMAINS, kill_node, wait_until

# one robot pushes one stone two cells onto its goal
CORRIDOR = "########\n#@ $  .#\n########"


def problem_without_domain(folder, name, map_text=CORRIDOR):
    """A problem file in a folder that holds no domain file (as a user's my-maps/ would)."""
    path = os.path.join(str(folder), name + ".pddl")
    with open(path, "w") as f:
        f.write(problem_to_pddl(grid_to_problem(read_map(map_text), name, "sokoban-twoplayer")))
    return path


class Run:
    """p3dx-experiment in the background; its output lines as they come, with their time."""

    def __init__(self, problem, *options):
        """problem None: options are the whole command line (--resume WORKDIR)."""
        self.lines = []
        self.proc = subprocess.Popen(
            ["p3dx-experiment"] + ([problem, "--domain",
                                    os.path.join(DOMAINS, "sokoban-twoplayer.pddl")]
                                   if problem else []) + list(options),
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append((time.monotonic(), line.rstrip("\n")))

    def text(self):
        return "\n".join(line for _, line in self.lines)

    def wait(self, timeout):
        code = self.proc.wait(timeout)
        self.reader.join(5)
        return code

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            self.proc.wait(30)


def test_two_runs_at_once_of_problems_outside_domains_both_solve(rosmaster, tmp_path):
    runs = [Run(problem_without_domain(tmp_path, "room-%d" % i)) for i in (1, 2)]
    try:
        codes = [r.wait(300) for r in runs]
    finally:
        for r in runs:
            r.stop()
    for r, code in zip(runs, codes):
        assert code == 0, r.text()[-3000:]
        assert "== SOLVED: every goal holds in the simulator's ground truth" in r.text()
    # each on a master of its own: one on the running master, the other on a new one
    masters = [re.search(r"\[experiment\] ROS master (\S+)", r.text()).group(1) for r in runs]
    assert masters[0] != masters[1] and rosmaster in masters
    # each run keeps PELEA's whole output in its work folder, and says where
    for r in runs:
        log = re.search(r"logs: (\S+/pelea\.log) \(PELEA\)", r.text()).group(1)
        with open(log) as f:
            kept = f.read()
        assert "[M1] plan (" in kept and "[M1] result: SOLVED" in kept


def test_a_node_that_dies_mid_run_ends_the_run_at_once_naming_it(rosmaster, tmp_path):
    run = Run(problem_without_domain(tmp_path, "room"))
    try:
        wait_until(lambda: "[M1] action 1 of" in run.text() or run.proc.poll() is not None,
                   120, "the run's first action")
        assert run.proc.poll() is None, run.text()[-3000:]
        master = re.search(r"\[experiment\] ROS master (\S+)", run.text()).group(1)
        kill_node("/player_01/p2os_driver", signal.SIGKILL, master)
        killed = time.monotonic()
        code = run.wait(30)
        ended = time.monotonic()
    finally:
        run.stop()
    out = run.text()
    assert code == 1, out[-3000:]
    assert ended - killed < 5.0, out[-3000:]
    assert re.search(r"the ROS node player_01/p2os_driver-\d+ died \(exit code -9\)", out), out
    # the node's last log lines are shown: the driver logged its connection to the robot
    tail = out[out.index("--- last lines of player_01-p2os_driver-"):]
    assert "| " in tail
    assert re.search(r"== NOT SOLVED: the ROS node player_01/p2os_driver-\d+ died", out)
    assert "SOLVED: every goal" not in out


def test_a_node_that_fails_at_start_ends_the_run_with_its_error(rosmaster, tmp_path):
    run = Run(problem_without_domain(tmp_path, "room"), "--sim", "extra_walls=pos-x-y")
    try:
        code = run.wait(60)
    finally:
        run.stop()
    out = run.text()
    assert code == 1, out[-3000:]
    # a bad parameter: the simulator says which in one line and exits with 2 (no traceback)
    assert re.search(r"the ROS node p3dx_sim-\d+ died \(exit code 2\)", out), out
    # the node's own last lines carry its error, and PELEA was never started
    tail = out[out.index("--- last lines of p3dx_sim-"):]
    assert "location 'pos-x-y' is not named pos-COLUMN-ROW" in tail, out
    assert "starting PELEA" not in out
    # the next run on the same master starts with its own parameters, not the ones the
    # failed run left there (the bad extra_walls)
    again = Run(problem_without_domain(tmp_path, "room"))
    try:
        assert again.wait(120) == 0, again.text()[-3000:]
    finally:
        again.stop()
    assert "ROS master %s (the one running)" % rosmaster in again.text()
    # and it leaves no parameters of its nodes behind for the launches that follow
    import rosgraph
    master = rosgraph.Master("/pytest")
    assert not any(master.hasParam(n) for n in ("/p3dx_sim", "/map_frames", "/player_01"))


# the robot goes down, then pushes the stone two cells right onto its goal
ROOM = "#######\n#@    #\n#  $ .#\n#######"


def test_a_run_whose_experiment_and_pelea_were_killed_goes_on_with_resume(rosmaster, tmp_path):
    """p3dx-experiment and its whole PELEA side killed (SIGKILL) after the first verified action,
    while the robot drives its next run of moves:
    the ROS side (the simulated world) goes on alone, and p3dx-experiment --resume WORKDIR
    starts PELEA again, whose Monitoring resumes the mission from its journal; the results
    count the actions before and after, and the goals hold in the ground truth."""
    import json
    run = Run(problem_without_domain(tmp_path, "room", ROOM))
    work = resumed = None
    try:
        wait_until(lambda: re.search(r"\[M1\]\s+action 1 done", run.text())
                   or run.proc.poll() is not None, 180, "the run's first verified action")
        assert run.proc.poll() is None, run.text()[-3000:]
        work = re.search(r"work folder (\S+)", run.text()).group(1)
        with open(os.path.join(work, "run.json")) as f:
            record = json.load(f)
        run.proc.kill()
        run.wait(10)
        os.killpg(record["pelea"], signal.SIGKILL)
        resumed = Run(None, "--resume", work)
        code = resumed.wait(300)
    finally:
        for r in (run, resumed):
            if r:
                r.stop()
        if work:                     # a resume that failed leaves the ROS side: end it
            try:
                os.killpg(record["roslaunch"], signal.SIGINT)
            except (ProcessLookupError, NameError):
                pass
    out = resumed.text()
    assert code == 0, out[-3000:]
    assert "work folder %s (resumed)" % work in out
    resuming = re.search(r"\[M1\] resuming the mission of \S+: (\d+) actions verified "
                         r"before", out)
    assert resuming, out[-3000:]
    before = int(resuming.group(1))
    assert before >= 1, out[-3000:]
    after = len(re.findall(r"\[M1\]\s+action \d+ done", out))
    total = int(re.search(r"\[M1\] result: SOLVED; (\d+) actions", out).group(1))
    assert total == before + after, (before, after, out[-3000:])
    assert "== SOLVED: every goal holds in the simulator's ground truth" in out
    # the world was gone with nothing: the ROS side was ended by the resumed run
    wait_until(lambda: subprocess.run(["pgrep", "-g", str(record["roslaunch"])],
                                      capture_output=True).returncode != 0, 30,
               "the ROS side to end")
