"""Test fixtures: IPC data, a private ROS master, this process as a node, roslaunch
subprocesses, topic listeners, world files. Plain helpers live in support.py."""
import os
import shutil
import subprocess
import time

import pytest

from pelea.transport import free_port
from support import DOMAINS, IPC, Latest, Launched


@pytest.fixture(scope="session")
def ipc_dir():
    return IPC


@pytest.fixture(scope="session")
def rosmaster(tmp_path_factory):
    """A rosmaster of our own on a free port; ROS_MASTER_URI points at it for this process
    and every node it starts. Returns the master's URI."""
    import rosgraph
    port = free_port()
    uri = "http://127.0.0.1:%d" % port
    os.environ.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1",
                      ROS_HOME=str(tmp_path_factory.mktemp("ros_home")))
    proc = subprocess.Popen(["rosmaster", "--core", "-p", str(port)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 15
    while not rosgraph.is_master_online(uri):
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            raise RuntimeError("rosmaster did not start on port %d" % port)
        time.sleep(0.05)
    # what roscore's own roslaunch would set: launches on this master find their run id here
    import uuid
    rosgraph.Master("/pytest").setParam("/run_id", str(uuid.uuid1()))
    yield uri
    proc.terminate()
    proc.wait(10)


@pytest.fixture(scope="session")
def ros_node(rosmaster):
    """This test process as a ROS node (init_node works once per process, so session scope)."""
    import rospy
    from p3dx_sokoban import tcpros_guard
    tcpros_guard.init_node("pytest", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("tests done")


@pytest.fixture
def launch(rosmaster, tmp_path):
    """launch('simulator.launch', 'problem:=...') -> Launched; all are stopped at the end."""
    started = []

    def start(launch_file, *args):
        log = tmp_path / ("launch-%d-%s.log" % (len(started), launch_file))
        item = Launched(["p3dx_sokoban", launch_file] + list(args), log)
        started.append(item)
        return item

    yield start
    for item in reversed(started):
        item.stop()


@pytest.fixture
def listen(ros_node):
    opened = []

    def make(topic, msg_type):
        item = Latest(ros_node, topic, msg_type)
        opened.append(item)
        return item

    yield make
    for item in opened:
        item.close()


@pytest.fixture
def world_file(tmp_path):
    """world_file(map_text, domain) -> a problem file (with its domain beside it)."""
    from pelea.pddl import problem_to_pddl
    from pelea.sokoban import grid_to_problem, read_map

    def make(map_text, domain="sokoban-twoplayer", name="test-world"):
        shutil.copy(os.path.join(DOMAINS, domain + ".pddl"), tmp_path / (domain + ".pddl"))
        path = tmp_path / (name + ".pddl")
        path.write_text(problem_to_pddl(grid_to_problem(read_map(map_text), name, domain)))
        return str(path)

    return make
