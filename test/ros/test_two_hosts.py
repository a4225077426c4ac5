"""Two hosts, as the thesis ran robot 2 on a second PC (RF-014, PU-006): two network
namespaces joined by a veth pair. Host A runs its ROS master, the simulator (robot 2's serial
line reaches B over TCP, as a serial-to-Ethernet adapter would), robot 1's stack, the PELEA hub,
Decision Support, LowToHigh, the Low-level planner and robot 1's Execution; host B runs its
own ROS master, robot 2's stack and robot 2's Execution, configured with A's address.
Experiment 2 (the big box) must be solved in the simulator's ground truth."""
import os
import re
import signal
import subprocess

import pytest

from support import DOMAINS, wait_until
from p3dx_sokoban.experiment import launch_file, pelea_config

A_IP, B_IP = "10.123.45.1", "10.123.45.2"
HUB_PORT, SIM_TCP, BRIDGE_1, BRIDGE_2 = 5650, 18101, 19001, 19002


def sh(*args):
    subprocess.run(list(args), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@pytest.fixture
def hosts():
    tag = str(os.getpid() % 10000)
    a, b = "p3dxA" + tag, "p3dxB" + tag
    sh("ip", "netns", "add", a)
    sh("ip", "netns", "add", b)
    try:
        sh("ip", "link", "add", "va" + tag, "type", "veth", "peer", "name", "vb" + tag)
        sh("ip", "link", "set", "va" + tag, "netns", a)
        sh("ip", "link", "set", "vb" + tag, "netns", b)
        for ns, dev, ip in ((a, "va" + tag, A_IP), (b, "vb" + tag, B_IP)):
            sh("ip", "-n", ns, "addr", "add", ip + "/24", "dev", dev)
            sh("ip", "-n", ns, "link", "set", dev, "up")
            sh("ip", "-n", ns, "link", "set", "lo", "up")
        yield a, b
    finally:
        subprocess.run(["ip", "netns", "del", a])
        subprocess.run(["ip", "netns", "del", b])


class Host:
    """Processes in one namespace, each with that host's own ROS master (on its loopback)."""

    def __init__(self, ns, tmp_path):
        self.ns = ns
        self.env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:11311", ROS_IP="127.0.0.1",
                        ROS_HOME=str(tmp_path / ns))
        self.env.pop("ROS_HOSTNAME", None)
        self.procs = []
        self.tmp = tmp_path

    def start(self, name, *command):
        log = open(self.tmp / ("%s-%s.log" % (self.ns, name)), "w")
        p = subprocess.Popen(["ip", "netns", "exec", self.ns] + list(command), env=self.env,
                             stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def run(self, *command, timeout=60):
        return subprocess.run(["ip", "netns", "exec", self.ns] + list(command), env=self.env,
                              capture_output=True, text=True, timeout=timeout)

    def log(self, name):
        return (self.tmp / ("%s-%s.log" % (self.ns, name))).read_text()

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
        for p in self.procs:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


def listening(host, robot):
    run = host.run("rostopic", "echo", "-n", "1", "/%s/bridge_state" % robot, timeout=20)
    return "listening" in run.stdout


def test_robot_2_on_a_second_host(hosts, tmp_path):
    ns_a, ns_b = hosts
    problem = os.path.join(DOMAINS, "experiment-2.pddl")
    domain = os.path.join(DOMAINS, "sokoban-twoplayer.pddl")
    a, b = Host(ns_a, tmp_path), Host(ns_b, tmp_path)
    (tmp_path / "a.launch").write_text(launch_file(
        problem, ["player-01"], {"player-01": BRIDGE_1}, str(tmp_path / "pty"),
        sim_args={"tcp_base_port": SIM_TCP, "tcp_host": A_IP}))
    (tmp_path / "b.launch").write_text(
        '<launch><include file="$(find p3dx_sokoban)/launch/robot.launch">'
        '<arg name="robot" value="player_02"/><arg name="port" value="socket://%s:%d"/>'
        '<arg name="bridge_port" value="%d"/><arg name="bind_address" value="127.0.0.1"/>'
        '</include></launch>' % (A_IP, SIM_TCP + 1, BRIDGE_2))
    # one configuration for both PCs, as in the thesis: the hub at A's address; each
    # Execution's Controller on its own host's loopback
    (tmp_path / "configuration.xml").write_text(pelea_config(
        domain, problem, ["player-01", "player-02"], HUB_PORT,
        {"player-01": BRIDGE_1, "player-02": BRIDGE_2}, str(tmp_path), hub_host=A_IP))
    config = str(tmp_path / "configuration.xml")
    try:
        a.start("ros", "roslaunch", "-p", "11311", str(tmp_path / "a.launch"))
        b.start("ros", "roslaunch", "-p", "11311", str(tmp_path / "b.launch"))
        wait_until(lambda: listening(a, "player_01"), 90, "robot 1's Controller on host A")
        wait_until(lambda: listening(b, "player_02"), 90, "robot 2's Controller on host B")
        remote = b.start("pelea", "pelea-launch", "-c", config, "--only", "PLAYER-02")
        main = a.run("pelea-launch", "-c", config, "--only", "M1,DS1,LLP,L2H,PLAYER-01",
                     timeout=600)
        assert main.returncode == 0, main.stdout[-3000:] + b.log("pelea")[-2000:]
        assert "[M1] registered PLAYER-02 (EXECUTION)" in main.stdout
        assert "[M1] result: SOLVED" in main.stdout
        remote.wait(30)
        remote_log = b.log("pelea")
        assert "[PLAYER-02] connected to the Controller at 127.0.0.1:%d" % BRIDGE_2 in remote_log
        assert "[PLAYER-02] STOP" in remote_log and "player-02 advance" in remote_log
        truth = a.run("rostopic", "echo", "-n", "1", "/sim/ground_truth", timeout=30).stdout
        big = re.search(r'name: "big-01"\n(?:.*\n)*?\s+columns: \[(.*)\]\n\s+rows: \[(.*)\]',
                        truth)
        assert big and big.group(1) == "4, 5" and big.group(2) == "6, 6", truth[-1500:]
    finally:
        b.stop()
        a.stop()
