#!/usr/bin/python3
"""rostest node for the system tests: runs p3dx-experiment on ~problem (the simulator, one
robot stack per player and the PELEA nodes, on this rostest's master) with ~args (more
p3dx-experiment options, e.g. simulator faults) and checks, from the simulator's ground truth:

  ~expect = goals (default): every box ended on its goal, every Controller closed its socket
            (RF-016), every object near its cell centre;
  ~expect = home:  the run stopped for a low battery with that robot on its home cell.

~max_error: how far (m) every box and robot may end from its cell centre (default 0.1).
~log_has: phrases ("|"-separated) that PELEA's output must contain, e.g. that a replan
happened and why; ~log_count: "PHRASE=N" entries ("|"-separated): the phrase occurs exactly N
times (e.g. an action tried twice and not a third time)."""
import json
import os
import shlex
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

from p3dx_sokoban import tcpros_guard


class Experiment(unittest.TestCase):
    def test_the_experiment_ends_as_expected_in_the_ground_truth(self):
        problem = rospy.get_param("~problem")
        expect = rospy.get_param("~expect", "goals")
        summary = os.path.join(tempfile.mkdtemp(prefix="system-test-"), "summary.json")
        run = subprocess.run(["p3dx-experiment", problem, "--summary", summary]
                             + shlex.split(rospy.get_param("~args", "")),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             timeout=float(rospy.get_param("~timeout", 540)))
        sys.stdout.write(run.stdout[-6000:])
        with open(summary) as f:
            result = json.load(f)
        for phrase in filter(None, rospy.get_param("~log_has", "").split("|")):
            self.assertIn(phrase, run.stdout)
        for entry in filter(None, rospy.get_param("~log_count", "").split("|")):
            phrase, count = entry.rsplit("=", 1)
            self.assertEqual(run.stdout.count(phrase), int(count), phrase)
        self.assertIn("player-01 closed", run.stdout)
        max_error = float(rospy.get_param("~max_error", 0.1))
        for o in result["objects"]:        # on its cell, near the centre
            self.assertLess(o["position_error"], max_error, o)
        if expect == "home":
            self.assertEqual(run.returncode, 3, run.stdout[-3000:])
            stop = result["battery_stop"]
            self.assertTrue(stop and stop["reached"], stop)
            robot = next(o for o in result["objects"] if o["name"] == stop["robot"])
            self.assertEqual(["pos-%d-%d" % tuple(c) for c in robot["cells"]], [stop["home"]])
            return
        self.assertEqual(run.returncode, 0, run.stdout[-3000:])
        self.assertTrue(result["solved"], result["reason"])
        boxes = [o for o in result["objects"] if o["kind"] == "box"]
        self.assertTrue(boxes and all(o["ok"] for o in boxes), boxes)
        self.assertIn("SOLVED", result["pelea"][0])
        self.assertIn("== SOLVED: every goal holds in the simulator's ground truth", run.stdout)


if __name__ == "__main__":
    tcpros_guard.init_node("system_test", anonymous=True)
    rostest.rosrun("p3dx_sokoban", "system_test", Experiment)
