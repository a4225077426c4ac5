"""Two hosts, as the thesis ran robot 2 on a second PC (RF-014, PU-006): two network
namespaces joined by a veth pair (p3dx_sokoban.two_hosts). Host A runs its ROS master, the
simulator, robot 1's stack and PELEA but robot 2's Execution; host B its own master, robot 2's
stack and robot 2's Execution, configured with A's address. Experiment 2 (the big box) must be
solved in the simulator's ground truth, the joint push (the big box's two pushes, one run)
starting the two robots together."""
import os
import re
import sys
import time

import pytest

from support import DOMAINS
from p3dx_sokoban.two_hosts import (A_IP, BRIDGE_2, HUB_PORT, Host, motion_around, namespaces,
                                    run_two_robots, set_network, wait_until)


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


def big_box_cells(truth):
    big = re.search(r'name: "big-01"\n(?:.*\n)*?\s+columns: \[(.*)\]\n\s+rows: \[(.*)\]', truth)
    return big and (big.group(1), big.group(2))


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
    assert big_box_cells(run["truth"]) == ("4, 5", "6, 6"), run["truth"][-1500:]
    # the plan's two joint pushes straight on, one run: one joint push, recorded by the
    # simulator with both robots' commands
    assert len(run["joint_pushes"]) == 1, run["joint_pushes"]


CUT = 5.0       # s the network is down
STOP = 1.0      # s from the cut until both robots stand still


def test_the_network_down_for_5_s_mid_push_stops_both_robots_and_the_mission_goes_on(hosts,
                                                                                      tmp_path):
    """The link between the hosts goes down half a second into the first joint push of the
    big box: robot 1's Execution (host A) and robot 2's (host B) can no longer reach each
    other's host. Both robots must stand still within STOP (an emergency stop: braking at
    the configured 0.3 m/s^2 would take a second on its own), neither may push on alone,
    and once the link is back the hub and robot 2's Execution find each other again and the
    mission is solved."""
    a, b = hosts
    cut = {}

    def cut_mid_push(a, b):
        # Monitoring sends the joint push's advances to both Executions
        joint = re.compile(r"low level: player-0\d advance [^,]*, player-0\d advance")
        wait_until(lambda: joint.search(a.log("main")), 400, "the first joint push")
        time.sleep(0.5)              # the robots pushing, well before the push's own stop
        cut["down"] = time.time()
        set_network(a.ns, False)
        time.sleep(CUT)
        set_network(a.ns, True)
        cut["up"] = time.time()
    run = run_two_robots(a, b, os.path.join(DOMAINS, "experiment-2.pddl"),
                         os.path.join(DOMAINS, "sokoban-twoplayer.pddl"), tmp_path,
                         parallel=True, during=cut_mid_push)
    main, remote = run["main"], run["remote"]
    assert "up" in cut, "the link was never cut: " + main.stdout[-2000:]
    assert main.returncode == 0, main.stdout[-4000:] + remote[-2000:]
    assert "[M1] result: SOLVED" in main.stdout
    assert big_box_cells(run["truth"]) == ("4, 5", "6, 6"), run["truth"][-1500:]
    # both sides saw the link go down and halted their robot; robot 2's Execution was never
    # restarted or registered again, it found the hub again
    assert "[M1] the link to PLAYER-02 is down" in main.stdout
    assert "halting PLAYER-01" in main.stdout
    assert "[PLAYER-01] halting the robot: Monitoring says halt" in main.stdout
    assert "[PLAYER-02] halting the robot: the link to Monitoring is down" in remote
    assert "[M1] the link to PLAYER-02 is back" in main.stdout
    assert main.stdout.count("[M1] registered PLAYER-02") == 1
    assert "onto the grid after the halt" in main.stdout
    # in the ground truth: both pushed the box when the link went down, both stood still
    # within STOP, short of the cell they pushed to (the halt, not the push's own stop), and
    # neither went on alone
    motion = motion_around(run["truth_bag"], cut["down"], cut["up"])
    print("motion after the cut:", motion)
    for robot in ("player-01", "player-02"):
        m = motion[robot]
        assert m["speed"] > 0.1, motion                     # pushing at the cut
        assert m["braking_s"] is not None and m["braking_s"] <= STOP, motion
        assert m["still_s"] is not None and m["still_s"] <= STOP, motion
        assert m["off_grid_m"] > 0.05, motion
    assert abs(motion["player-01"]["moved_m"] - motion["player-02"]["moved_m"]) < 0.05, motion
