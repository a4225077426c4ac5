"""Two hosts, as the thesis ran robot 2 on a second PC (RF-014, PU-006): two network
namespaces joined by a veth pair (p3dx_sokoban.two_hosts). Host A runs its ROS master, the
simulator, robot 1's stack and PELEA but robot 2's Execution; host B its own master, robot 2's
stack and robot 2's Execution, configured with A's address. Experiment 2 (the big box) must be
solved in the simulator's ground truth, both joint pushes starting the two robots together."""
import os
import re
import sys

import pytest

from support import DOMAINS
from p3dx_sokoban.two_hosts import A_IP, BRIDGE_2, HUB_PORT, Host, namespaces, run_two_robots


@pytest.fixture
def hosts(tmp_path):
    with namespaces() as (ns_a, ns_b):
        a, b = Host(ns_a, tmp_path), Host(ns_b, tmp_path)
        try:
            yield a, b
        finally:
            b.stop()
            a.stop()


STRANGER = """
import time
from pelea.core import Msg, NodeType
from pelea.transport import Client
stranger = Client("%s", %d, "PLAYER-02", NodeType.EXECUTION)     # no key
for _ in range(300):
    stranger.register()
    time.sleep(0.2)
stranger.close()
"""


def test_robot_2_on_a_second_host(hosts, tmp_path):
    a, b = hosts
    # a process on host B without the mission key tries to join A's hub as robot 2's Execution
    b.start("stranger", sys.executable, "-c", STRANGER % (A_IP, HUB_PORT))
    run = run_two_robots(a, b, os.path.join(DOMAINS, "experiment-2.pddl"),
                         os.path.join(DOMAINS, "sokoban-twoplayer.pddl"), tmp_path,
                         parallel=True)
    main = run["main"]
    assert main.returncode == 0, main.stdout[-3000:] + run["remote"][-2000:]
    assert "[M1] registered PLAYER-02 (EXECUTION)" in main.stdout
    assert "[M1] result: SOLVED" in main.stdout
    remote_log = run["remote"]
    assert ("[PLAYER-02] connected to the Controller at 127.0.0.1:%d (authenticated)" % BRIDGE_2
            in remote_log)
    # the hub spoke CURVE over the veth link and admitted only the mission's nodes
    assert "[M1] hub: CURVE, mission key" in main.stdout
    assert re.search(r"\[M1\] hub: refused \d+ connections? without the mission key",
                     main.stdout)
    assert main.stdout.count("[M1] registered PLAYER-02") == 1
    assert "[PLAYER-02] STOP" in remote_log and "player-02 advance" in remote_log
    big = re.search(r'name: "big-01"\n(?:.*\n)*?\s+columns: \[(.*)\]\n\s+rows: \[(.*)\]',
                    run["truth"])
    assert big and big.group(1) == "4, 5" and big.group(2) == "6, 6", run["truth"][-1500:]
    # the plan's two joint pushes, each recorded by the simulator with both robots' commands
    assert len(run["joint_pushes"]) == 2, run["joint_pushes"]
