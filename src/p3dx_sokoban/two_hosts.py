"""Two PCs on one machine, for the two-host test and benchmark (RF-014, PU-006): two network
namespaces joined by a veth pair (the network: host A at A_IP and host B at B_IP), each with
its own ROS master on its own loopback, and by a second veth pair for robot 2's serial line
(the simulator runs on A; on real robots that line is a cable on robot 2's own PC, so a cut
of the network, set_network(ns_a, False), leaves it alone). Needs root (ip netns).

    with namespaces() as (ns_a, ns_b):
        a, b = Host(ns_a, folder), Host(ns_b, folder)
        a.start("ros", "roslaunch", "-p", "11311", "a.launch")
        ...
        a.stop(); b.stop()
"""
import contextlib
import math
import os
import signal
import subprocess
import threading
import time

A_IP, B_IP = "10.123.45.1", "10.123.45.2"
SERIAL_A_IP, SERIAL_B_IP = "10.123.46.1", "10.123.46.2"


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
        for end_a, end_b, ip_a, ip_b in (("va", "vb", A_IP, B_IP),
                                         ("sa", "sb", SERIAL_A_IP, SERIAL_B_IP)):
            _sh("ip", "link", "add", end_a + tag, "type", "veth", "peer", "name", end_b + tag)
            _sh("ip", "link", "set", end_a + tag, "netns", a)
            _sh("ip", "link", "set", end_b + tag, "netns", b)
            for ns, dev, ip in ((a, end_a + tag, ip_a), (b, end_b + tag, ip_b)):
                _sh("ip", "-n", ns, "addr", "add", ip + "/24", "dev", dev)
                _sh("ip", "-n", ns, "link", "set", dev, "up")
        for ns in (a, b):
            _sh("ip", "-n", ns, "link", "set", "lo", "up")
        yield a, b
    finally:
        subprocess.run(["ip", "netns", "del", a])
        subprocess.run(["ip", "netns", "del", b])


def set_network(ns_a, up):
    """The network between the hosts up or down (host A's end of its veth pair: B's end
    loses its carrier), as a Wi-Fi gap; the serial line's pair stays up."""
    _sh("ip", "-n", ns_a, "link", "set", "va" + ns_a[len("p3dxA"):], "up" if up else "down")


class Host:
    """Processes in one namespace, each with that host's own ROS master (on its loopback);
    their output goes to FOLDER/NAMESPACE-NAME.log."""

    def __init__(self, ns, folder):
        self.ns = ns
        self.folder = str(folder)
        self.env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:11311", ROS_IP="127.0.0.1",
                        ROS_HOME=os.path.join(self.folder, ns), PYTHONUNBUFFERED="1")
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


def run_two_robots(a, b, problem, domain, folder, parallel=False, during=None):
    """A two-robot problem with robot 2 on host B: host A has its master, the simulator (robot
    2's serial line reaches B over TCP on its own veth pair, as a serial cable would), robot 1's
    stack, the PELEA hub, Decision Support, LowToHigh, the Low-level planner and robot 1's
    Execution; host B its own master, robot 2's stack and Execution, with A's address.
    Every part holds the mission key: the hub speaks CURVE over the veth link, robot 2's
    Controller listens on every interface of B and admits only its authenticated Execution.
    during(a, b): run in a thread of its own while the mission runs (a fault, say).
    Returns {"main": A's pelea-launch (CompletedProcess; its log is also A's "main"), "remote": B's PELEA log,
    "truth": the last ground truth (rostopic echo text), "joint_pushes": [start skew s],
    "truth_bag": a bag of the simulator's ground truth over the mission}."""
    from pelea import keys
    from p3dx_sokoban import recording
    from p3dx_sokoban.experiment import launch_file, pelea_config
    folder = str(folder)
    # the mission key, as copied to both PCs (here they share the file system)
    key_file = os.path.join(folder, keys.FILE_NAME)
    keys.create(key_file)
    with open(os.path.join(folder, "a.launch"), "w") as f:
        f.write(launch_file(problem, domain, ["player-01"], {"player-01": BRIDGE_1},
                            os.path.join(folder, "pty"),
                            sim_args={"tcp_base_port": SIM_TCP, "tcp_host": SERIAL_A_IP},
                            key_file=key_file))
    with open(os.path.join(folder, "b.launch"), "w") as f:
        f.write('<launch><include file="$(find p3dx_sokoban)/launch/robot.launch">'
                '<arg name="robot" value="player_02"/><arg name="port" value="socket://%s:%d"/>'
                '<arg name="bridge_port" value="%d"/><arg name="key_file" value="%s"/>'
                '</include></launch>' % (SERIAL_A_IP, SIM_TCP + 1, BRIDGE_2, key_file))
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
    truth_bag = os.path.join(folder, "truth.bag")
    # rosbag's C++ recorder itself: the `rosbag` command's Python wrapper in front of it
    # dies at Ctrl-C before the recorder has closed the bag
    recorder = a.start("truth", recording.recorder(), "--output-name", truth_bag,
                       "/sim/ground_truth")
    remote = b.start("pelea", "pelea-launch", "-c", config, "--only", "PLAYER-02")
    command = ["pelea-launch", "-c", config, "--only", "M1,DS1,LLP,L2H,PLAYER-01"]
    main = a.start("main", *command)
    if during is not None:
        threading.Thread(target=during, args=(a, b), daemon=True).start()
    try:
        main.wait(600)
    finally:
        main = subprocess.CompletedProcess(command, main.poll(), a.log("main"))
    remote.wait(30)
    truth = a.run("rostopic", "echo", "-n", "1", "/sim/ground_truth", timeout=30).stdout
    for proc in (pushes, recorder):
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(20)
    return {"main": main, "remote": b.log("pelea"), "truth": truth,
            "joint_pushes": joint_pushes(a), "truth_bag": truth_bag}


def joint_pushes(a):
    """The start skews (s) of the joint pushes so far, from host A's echo of them."""
    return [float(word) for word in a.log("pushes").split() if _is_number(word)]  # not "---"


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


STILL_STEP = 0.003      # m between two ground-truth samples (10 Hz): standing still


def motion_around(truth_bag, since, until, cell=0.5):
    """How each robot of the simulator's ground truth (a bag of /sim/ground_truth) moved
    from wall time since (a cut, say) to until: {robot: {"speed": m/s just before since,
    "braking_s": s from since until its speed peaked (None: it did not move), "still_s": s from
    since until it stood still for good (None: it never did before until), "moved_m": how
    far it went from since to until, "off_grid_m": how far from the nearest grid point (cell
    centre) it stood at until}}."""
    import rosbag
    tracks = {}
    with rosbag.Bag(truth_bag) as bag:
        for _, msg, stamp in bag.read_messages(topics=["/sim/ground_truth"]):
            for robot in msg.robots:
                tracks.setdefault(robot.name, []).append((stamp.to_sec(), robot.pose.x,
                                                          robot.pose.y))
    out = {}
    for name, track in sorted(tracks.items()):
        step = lambda i: math.hypot(track[i][1] - track[i - 1][1], track[i][2] - track[i - 1][2])
        speed = lambda i: step(i) / max(1e-6, track[i][0] - track[i - 1][0])
        first = next(i for i, s in enumerate(track) if s[0] >= since)
        last = max(i for i, s in enumerate(track) if s[0] <= until)
        cruise = speed(first) if first > 0 else 0.0
        # its braking began when its speed peaked (it may still have been speeding up)
        peak = max(range(max(first, 1), last + 1), key=speed)
        braking = track[peak][0] - since if speed(peak) > STILL_STEP * 10 else None
        still = None
        for i in range(last, first, -1):        # back from until, while it stands
            if step(i) > STILL_STEP:
                break
            still = track[i - 1][0] - since
        moved = sum(step(i) for i in range(first, last + 1))
        off = max(abs(v - round(v / cell) * cell) for v in track[last][1:])
        out[name] = {"speed": cruise, "braking_s": braking, "still_s": still, "moved_m": moved,
                     "off_grid_m": off}
    return out
