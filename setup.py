# Used by catkin_python_setup() in CMakeLists.txt. On a PC without ROS (the planning side
# alone, as PELEA ran), 'pip install .' installs the pelea package and its command line.
from setuptools import setup

PACKAGES = ["p3dx_sokoban", "p3dx_sokoban.control", "p3dx_sokoban.p2os", "p3dx_sokoban.sim",
            "pelea", "pelea.nodes", "pelea.pddl", "pelea.planners"]
SCRIPTS = ["scripts/pelea", "scripts/pelea-launch", "scripts/pelea-pddl", "scripts/pelea-keys",
           "scripts/p3dx-experiment", "scripts/p3dx-replay", "scripts/p3dx-report"]

try:
    from catkin_pkg.python_setup import generate_distutils_setup
except ImportError:  # no ROS here
    setup(name="p3dx_sokoban", version="0.1.0", license="GPL-3.0-or-later",
          packages=[p for p in PACKAGES if p.startswith("pelea")], package_dir={"": "src"},
          scripts=[s for s in SCRIPTS if "pelea" in s], python_requires=">=3.9",
          install_requires=["lxml", "pyzmq", "up-fast-downward"])
else:
    setup(**generate_distutils_setup(packages=PACKAGES, package_dir={"": "src"},
                                     scripts=SCRIPTS))
