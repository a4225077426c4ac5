"""package.xml declares, by its rosdep key, every package the code imports at run time (so
rosdep install and a binary install of the package bring what it needs)."""
import ast
import os
import sys
import xml.etree.ElementTree as ET

from support import ROOT

# imported module -> rosdep key (ROS packages are their own keys)
ROSDEP_KEYS = {
    "rospy": "rospy", "rosgraph": "rosgraph", "roslaunch": "roslaunch", "tf2_ros": "tf2_ros",
    "std_msgs": "std_msgs", "geometry_msgs": "geometry_msgs", "nav_msgs": "nav_msgs",
    "sensor_msgs": "sensor_msgs", "visualization_msgs": "visualization_msgs",
    "serial": "python3-serial", "lxml": "python3-lxml", "zmq": "python3-zmq",
    "rosbag": "rosbag", "roslib": "roslib", "matplotlib": "python3-matplotlib", "rospkg": "python3-rospkg",
    "yaml": "python3-yaml",
}
OWN = {"p3dx_sokoban", "pelea"}


def imported_modules():
    """Top-level module names imported by the package's code: src/, nodes/, scripts/."""
    found = {}
    for folder in ("src", "nodes", "scripts"):
        for base, _, files in os.walk(os.path.join(ROOT, folder)):
            for name in files:
                path = os.path.join(base, name)
                # Python sources: *.py, and the scripts of nodes/ and scripts/ (no suffix)
                if not (name.endswith(".py") or (folder != "src" and "." not in name)):
                    continue
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                for node in ast.walk(ast.parse(text, path)):
                    if isinstance(node, ast.Import):
                        names = [a.name for a in node.names]
                    elif isinstance(node, ast.ImportFrom) and node.level == 0:
                        names = [node.module]
                    else:
                        continue
                    for n in names:
                        found.setdefault(n.split(".")[0], os.path.relpath(path, ROOT))
    return found


def declared():
    root = ET.parse(os.path.join(ROOT, "package.xml")).getroot()
    return {e.text.strip() for e in root if e.tag in ("depend", "exec_depend")}


def test_every_third_party_import_is_a_declared_run_time_dependency():
    keys = declared()
    for module, where in sorted(imported_modules().items()):
        if module in sys.stdlib_module_names or module in OWN:
            continue
        assert module in ROSDEP_KEYS, "%s (imported in %s) has no rosdep key in this test" % (
            module, where)
        assert ROSDEP_KEYS[module] in keys, "package.xml does not declare %s (for %s, in %s)" % (
            ROSDEP_KEYS[module], module, where)
