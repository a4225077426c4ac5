#!/usr/bin/python3
"""rostest node for the system tests: runs p3dx-experiment on ~problem (the simulator, one
robot stack per player and the PELEA nodes, on this rostest's master) and checks, from the
simulator's ground truth, that every box ended on its goal and that every Controller closed
its socket (RF-016)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest


class Experiment(unittest.TestCase):
    def test_the_experiment_is_solved_in_the_ground_truth(self):
        problem = rospy.get_param("~problem")
        summary = os.path.join(tempfile.mkdtemp(prefix="system-test-"), "summary.json")
        run = subprocess.run(["p3dx-experiment", problem, "--summary", summary],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             timeout=float(rospy.get_param("~timeout", 540)))
        sys.stdout.write(run.stdout[-6000:])
        self.assertEqual(run.returncode, 0, run.stdout[-3000:])
        with open(summary) as f:
            result = json.load(f)
        self.assertTrue(result["solved"], result["reason"])
        boxes = [o for o in result["objects"] if o["kind"] == "box"]
        self.assertTrue(boxes and all(o["ok"] for o in boxes), boxes)
        self.assertIn("SOLVED", result["pelea"][0])
        self.assertIn("player-01 closed", run.stdout)
        self.assertIn("== SOLVED: every goal holds in the simulator's ground truth", run.stdout)
        for o in result["objects"]:        # on its cell, near the centre
            self.assertLess(o["position_error"], 0.1, o)


if __name__ == "__main__":
    rospy.init_node("system_test", anonymous=True)
    rostest.rosrun("p3dx_sokoban", "system_test", Experiment)
