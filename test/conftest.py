"""Shared test fixtures: paths to the package's files, and a private ROS master per session."""
import os
import socket
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOMAINS = os.path.join(ROOT, "domains")
# shared/ sits beside the repository (a clone in another folder finds it through P3DX_SHARED).
SHARED = os.environ.get("P3DX_SHARED", os.path.join(os.path.dirname(ROOT), "shared"))
IPC = os.path.join(SHARED, "data", "sokoban-ipc")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def ipc_dir():
    if not os.path.isdir(IPC):
        pytest.fail("IPC benchmark data not found at %s (set P3DX_SHARED to the shared/ folder)"
                    % IPC)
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
    yield uri
    proc.terminate()
    proc.wait(10)


@pytest.fixture(scope="session")
def ros_node(rosmaster):
    """This test process as a ROS node (init_node works once per process, so session scope)."""
    import rospy
    rospy.init_node("pytest", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("tests done")
