"""Helpers shared by the tests (imported as 'support'; test/ is on sys.path)."""
import math
import os
import signal
import subprocess
import sys
import threading
import time

import pytest


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOMAINS = os.path.join(ROOT, "domains")


def pelea_pddl(*args):
    """The pelea-pddl command line, run from the source tree."""
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    return subprocess.run([sys.executable, "-m", "pelea.pddl_tool"] + list(args),
                          capture_output=True, text=True, env=env, timeout=120)
# IPC 2008 Sokoban instances, kept in the repository (test/data/sokoban-ipc/SOURCE.md).
IPC = os.path.join(ROOT, "test", "data", "sokoban-ipc")




def wait_until(condition, timeout, what):
    """Poll condition() until it is true; fail the test with what (a text, or a function
    that makes one) after timeout seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.02)
    pytest.fail("timed out after %.1f s waiting for %s" % (timeout, what() if callable(what)
                                                           else what))


class Launched:
    """A roslaunch subprocess; stop() ends it the way Ctrl-C would (or kills it)."""

    def __init__(self, args, log_path):
        self.log = open(log_path, "w")
        # stdin from /dev/null: a roslaunch in its own session must not touch the terminal
        self.proc = subprocess.Popen(["roslaunch"] + list(args), stdin=subprocess.DEVNULL,
                                     stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    def stop(self, sig=signal.SIGINT):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, sig)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        self.log.close()





class Latest:
    """The newest message on a topic, and a history of (receive time, message)."""

    def __init__(self, rospy, topic, msg_type):
        self.lock = threading.Lock()
        self.msg = None
        self.history = []
        self.sub = rospy.Subscriber(topic, msg_type, self._on, queue_size=50)

    def _on(self, msg):
        with self.lock:
            self.msg = msg
            self.history.append((time.monotonic(), msg))

    def get(self):
        with self.lock:
            return self.msg

    def close(self):
        self.sub.unregister()





def robot_truth(ground_truth, name):
    for r in ground_truth.robots:
        if r.name == name:
            return r
    raise KeyError(name)


def box_cells(ground_truth, name):
    for b in ground_truth.boxes:
        if b.name == name:
            return list(zip(b.columns, b.rows))
    raise KeyError(name)


def yaw_of(pose_msg):
    q = pose_msg.pose.pose.orientation
    return math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z)


def running_pid(node_name, master_uri=None):
    """A running ROS node's pid, from the node's own XML-RPC API, or None while it is not
    registered (e.g. respawning); master_uri: the node's master, by default
    ROS_MASTER_URI's."""
    import xmlrpc.client
    import rosgraph
    try:
        uri = rosgraph.Master("/pytest", master_uri=master_uri).lookupNode(node_name)
        return xmlrpc.client.ServerProxy(uri).getPid("/pytest")[2]
    except (rosgraph.MasterError, OSError):
        return None


def closed_by_peer(sock, timeout=10):
    """True when the other end closed sock (a reset too: it closed with our bytes unread)."""
    sock.settimeout(timeout)
    try:
        return sock.recv(1) == b""
    except ConnectionResetError:
        return True


def node_pid(node_name, master_uri=None):
    """A running ROS node's pid; the test fails when it is not running."""
    pid = running_pid(node_name, master_uri)
    if pid is None:
        pytest.fail("node %s is not running" % node_name)
    return pid


def kill_node(node_name, sig, master_uri=None):
    """Send sig to a running ROS node's process."""
    pid = node_pid(node_name, master_uri)
    os.kill(pid, sig)
    return pid
