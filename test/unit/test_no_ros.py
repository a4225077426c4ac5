"""The planning side must run where ROS is not installed (PELEA ran on PCs without ROS)."""
import os
import subprocess
import sys

from support import DOMAINS, ROOT

# Run in a fresh interpreter without site-packages (-S: no rospy, genpy, lxml to be found),
# with an import hook that fails loudly if anything ROS is imported anyway.
PROGRAM = r"""
import sys
sys.path.insert(0, %(src)r)

class NoRos:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("rospy", "rosgraph", "genpy", "roslib", "std_msgs",
                                  "nav_msgs", "geometry_msgs", "p3dx_sokoban", "catkin_pkg"):
            raise ImportError("ROS module imported by the planning side: " + name)
        return None

sys.meta_path.insert(0, NoRos())
from pelea.pddl import load_domain, load_problem, validate
from pelea.sokoban import SokobanGrid
import pelea.pddl_tool, pelea.planners.fast_downward
domain = load_domain(%(domain)r)
problem = load_problem(%(problem)r, domain)
print(SokobanGrid.from_problem(problem, domain).to_ascii())
"""


def test_pelea_imports_and_runs_without_ros():
    program = PROGRAM % {"src": os.path.join(ROOT, "src"),
                         "domain": os.path.join(DOMAINS, "sokoban-twoplayer.pddl"),
                         "problem": os.path.join(DOMAINS, "experiment-3.pddl")}
    run = subprocess.run([sys.executable, "-S", "-c", program], capture_output=True, text=True,
                         env={"PATH": os.environ.get("PATH", "/usr/bin")}, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[2] == "#.  $@BB  $.#"
