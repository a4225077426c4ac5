"""pelea: the planning side of p3dx_sokoban, a Python port of the PELEA architecture.

It imports and runs without ROS: the planning PC need not have ROS installed.
"""
