"""Two PCs on one machine, for the two-host test and benchmark (RF-014, PU-006): two network
namespaces joined by a veth pair, host A at A_IP and host B at B_IP, each with its own ROS
master on its own loopback. Needs root (ip netns).

    with namespaces() as (ns_a, ns_b):
        a, b = Host(ns_a, folder), Host(ns_b, folder)
        a.start("ros", "roslaunch", "-p", "11311", "a.launch")
        ...
        a.stop(); b.stop()
"""
import contextlib
import os
import signal
import subprocess
import time

A_IP, B_IP = "10.123.45.1", "10.123.45.2"


def _sh(*args):
    subprocess.run(list(args), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@contextlib.contextmanager
def namespaces():
    """(namespace of A, namespace of B), removed again afterwards."""
    tag = str(os.getpid() % 10000)
    a, b = "p3dxA" + tag, "p3dxB" + tag
    _sh("ip", "netns", "add", a)
    _sh("ip", "netns", "add", b)
    try:
        _sh("ip", "link", "add", "va" + tag, "type", "veth", "peer", "name", "vb" + tag)
        _sh("ip", "link", "set", "va" + tag, "netns", a)
        _sh("ip", "link", "set", "vb" + tag, "netns", b)
        for ns, dev, ip in ((a, "va" + tag, A_IP), (b, "vb" + tag, B_IP)):
            _sh("ip", "-n", ns, "addr", "add", ip + "/24", "dev", dev)
            _sh("ip", "-n", ns, "link", "set", dev, "up")
            _sh("ip", "-n", ns, "link", "set", "lo", "up")
        yield a, b
    finally:
        subprocess.run(["ip", "netns", "del", a])
        subprocess.run(["ip", "netns", "del", b])


class Host:
    """Processes in one namespace, each with that host's own ROS master (on its loopback);
    their output goes to FOLDER/NAMESPACE-NAME.log."""

    def __init__(self, ns, folder):
        self.ns = ns
        self.folder = str(folder)
        self.env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:11311", ROS_IP="127.0.0.1",
                        ROS_HOME=os.path.join(self.folder, ns))
        self.env.pop("ROS_HOSTNAME", None)
        self.procs = []

    def _log_path(self, name):
        return os.path.join(self.folder, "%s-%s.log" % (self.ns, name))

    def start(self, name, *command):
        log = open(self._log_path(name), "w")
        p = subprocess.Popen(["ip", "netns", "exec", self.ns] + list(command), env=self.env,
                             stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def run(self, *command, timeout=60):
        return subprocess.run(["ip", "netns", "exec", self.ns] + list(command), env=self.env,
                              capture_output=True, text=True, timeout=timeout)

    def log(self, name):
        with open(self._log_path(name)) as f:
            return f.read()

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
    """Whether robot's Controller on host is listening for its Execution."""
    run = host.run("rostopic", "echo", "-n", "1", "/%s/bridge_state" % robot, timeout=20)
    return "listening" in run.stdout


HUB_PORT, SIM_TCP, BRIDGE_1, BRIDGE_2 = 5650, 18101, 19001, 19002


def wait_until(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError("%s: not within %.0f s" % (what, timeout))
        time.sleep(0.2)


def run_two_robots(a, b, problem, domain, folder, parallel=False):
    """A two-robot problem with robot 2 on host B: host A has its master, the simulator (robot
    2's serial line reaches B over TCP, as a serial-to-Ethernet adapter would), robot 1's
    stack, the PELEA hub, Decision Support, LowToHigh, the Low-level planner and robot 1's
    Execution; host B its own master, robot 2's stack and Execution, with A's address.
    Every part holds the mission key: the hub speaks CURVE over the veth link, robot 2's
    Controller listens on every interface of B and admits only its authenticated Execution.
    Returns {"main": A's pelea-launch (CompletedProcess), "remote": B's PELEA log,
    "truth": the last ground truth (rostopic echo text), "joint_pushes": [start skew s]}."""
    from pelea import keys
    from p3dx_sokoban.experiment import launch_file, pelea_config
    folder = str(folder)
    # the mission key, as copied to both PCs (here they share the file system)
    key_file = os.path.join(folder, keys.FILE_NAME)
    keys.create(key_file)
    with open(os.path.join(folder, "a.launch"), "w") as f:
        f.write(launch_file(problem, domain, ["player-01"], {"player-01": BRIDGE_1},
                            os.path.join(folder, "pty"),
                            sim_args={"tcp_base_port": SIM_TCP, "tcp_host": A_IP},
                            key_file=key_file))
    with open(os.path.join(folder, "b.launch"), "w") as f:
        f.write('<launch><include file="$(find p3dx_sokoban)/launch/robot.launch">'
                '<arg name="robot" value="player_02"/><arg name="port" value="socket://%s:%d"/>'
                '<arg name="bridge_port" value="%d"/><arg name="key_file" value="%s"/>'
                '</include></launch>' % (A_IP, SIM_TCP + 1, BRIDGE_2, key_file))
    # one configuration for both PCs, as in the thesis: the hub at A's address; each
    # Execution's Controller on its own host's loopback
    config = os.path.join(folder, "configuration.xml")
    with open(config, "w") as f:
        f.write(pelea_config(domain, problem, ["player-01", "player-02"], HUB_PORT,
                             {"player-01": BRIDGE_1, "player-02": BRIDGE_2}, folder,
                             hub_host=A_IP, parallel=parallel, key_file=key_file))
    a.start("ros", "roslaunch", "-p", "11311", os.path.join(folder, "a.launch"))
    b.start("ros", "roslaunch", "-p", "11311", os.path.join(folder, "b.launch"))
    wait_until(lambda: listening(a, "player_01"), 90, "robot 1's Controller on host A")
    wait_until(lambda: listening(b, "player_02"), 90, "robot 2's Controller on host B")
    pushes = a.start("pushes", "rostopic", "echo", "/sim/joint_pushes/start_skew")
    remote = b.start("pelea", "pelea-launch", "-c", config, "--only", "PLAYER-02")
    main = a.run("pelea-launch", "-c", config, "--only", "M1,DS1,LLP,L2H,PLAYER-01",
                 timeout=600)
    remote.wait(30)
    truth = a.run("rostopic", "echo", "-n", "1", "/sim/ground_truth", timeout=30).stdout
    os.killpg(pushes.pid, signal.SIGINT)
    pushes.wait(10)
    skews = [float(word) for word in a.log("pushes").split() if _is_number(word)]  # not "---"
    return {"main": main, "remote": b.log("pelea"), "truth": truth, "joint_pushes": skews}


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False
