"""The rviz node of rviz.launch: rviz with the package's view fitted to the problem
(map_view.view_config: the run's robots only, the camera on the map), written to a file of
its own and handed to rviz, which this process then becomes (so the node is rviz itself,
with roslaunch's name and remappings).

    rviz_view --problem FILE [--domain FILE] [ROS arguments...]
"""
import argparse
import os
import sys
import tempfile

import rospkg
import yaml

from p3dx_sokoban.map_view import view_config
from p3dx_sokoban.sim.build import load_grid


def main():
    ros_args = [a for a in sys.argv[1:] if ":=" in a]
    parser = argparse.ArgumentParser(prog="rviz_view", description=__doc__.split("\n")[0])
    parser.add_argument("--problem", required=True)
    parser.add_argument("--domain", default="")
    args = parser.parse_args([a for a in sys.argv[1:] if ":=" not in a])
    grid = load_grid(args.problem, args.domain or None)
    base_path = os.path.join(rospkg.RosPack().get_path("p3dx_sokoban"), "rviz",
                             "p3dx_sokoban.rviz")
    with open(base_path) as f:
        base = yaml.safe_load(f)
    config = view_config(base, [name for name, _ in grid.players], grid)
    fd, path = tempfile.mkstemp(prefix="p3dx_sokoban-", suffix=".rviz")
    with os.fdopen(fd, "w") as f:
        f.write("# made by rviz_view from %s for %s\n" % (base_path, args.problem))
        yaml.safe_dump(config, f, default_flow_style=False, sort_keys=False)
    os.execvp("rviz", ["rviz", "-d", path] + ros_args)
