# Used by catkin_python_setup(); do not run it by hand.
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=["p3dx_sokoban", "pelea", "pelea.pddl"],
    package_dir={"": "src"},
    scripts=["scripts/pelea-pddl"],
))
