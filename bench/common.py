"""Helpers shared by the benchmark scripts: a private master, free ports, node CPU time."""
import os
import resource
import subprocess
import tempfile
import time
import xmlrpc.client

from pelea.transport import free_port

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))




def children_cpu():
    """User + system CPU seconds of this process's children reaped so far (every process of
    a p3dx-experiment run, once it has ended)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def cpu_seconds(pid):
    """User + system CPU time of a process so far."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start_master():
    """A rosmaster of our own on a free port (ROS_MASTER_URI etc. set for our children)."""
    import rosgraph
    port = free_port()
    uri = "http://127.0.0.1:%d" % port
    os.environ.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1",
                      ROS_HOME=tempfile.mkdtemp(prefix="bench-ros-"))
    proc = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.STDOUT)
    while not rosgraph.is_master_online(uri):
        time.sleep(0.05)
    rosgraph.Master("/bench").setParam("/run_id", "bench")
    return proc


def roslaunch(*args):
    return subprocess.Popen(["roslaunch", "p3dx_sokoban"] + list(args), stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
                            start_new_session=True)


def node_pid(name):
    import rosgraph
    uri = rosgraph.Master("/bench").lookupNode(name)
    return xmlrpc.client.ServerProxy(uri).getPid("/bench")[2]


def write_world(map_text, folder, domain="sokoban-twoplayer", name="floor"):
    """A problem file for an ASCII map (with its domain beside it)."""
    import shutil
    from pelea.pddl import problem_to_pddl
    from pelea.sokoban import grid_to_problem, read_map
    shutil.copy(os.path.join(ROOT, "domains", domain + ".pddl"), folder)
    path = os.path.join(folder, name + ".pddl")
    with open(path, "w") as f:
        f.write(problem_to_pddl(grid_to_problem(read_map(map_text), name, domain)))
    return path


def stop_launches(launches):
    """Ctrl-C to each roslaunch's process group, then wait for them."""
    import signal
    for p in launches:
        os.killpg(p.pid, signal.SIGINT)
    for p in launches:
        p.wait(30)


def run_experiment(problem, *options, record=True):
    """p3dx-experiment PROBLEM OPTIONS... -> (its JSON summary or None, the results record's
    fields {tag: text} or {}, its exit code). Recorded (--record) unless record is False:
    each benchmark run leaves its bag and pictures in its work folder."""
    import json
    from pelea.monitoring import read_results
    summary = os.path.join(tempfile.mkdtemp(prefix="bench-run-"), "summary.json")
    run = subprocess.run(["p3dx-experiment", problem, "--summary", summary] + list(options)
                         + (["--record"] if record else []),
                         stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    if not os.path.exists(summary):
        return None, {}, run.returncode
    with open(summary) as f:
        s = json.load(f)
    record = read_results(s["results"][0]) if s["results"] else {}
    return s, record, run.returncode
