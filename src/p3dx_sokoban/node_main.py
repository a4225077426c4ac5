"""How each ROS node of the package starts (nodes/*): import its module and run its main(),
with a crash's traceback written to stdout.

Why stdout: with output="log" (as p3dx-experiment launches every node) roslaunch keeps a
node's stdout in its log file (NAME-stdout.log) but not its stderr, and that file is what
p3dx-experiment shows of a node that died. An import error counts too. Both streams are made
line-buffered: a node's stdout is a file or a pipe under roslaunch, where Python would hold
rospy's INFO lines back until the node ends.
"""
import importlib
import sys
import traceback


def run(module, function="main"):
    sys.stdout.reconfigure(line_buffering=True)
    sys.stderr.reconfigure(line_buffering=True)
    try:
        getattr(importlib.import_module(module), function)()
    except Exception:
        sys.stdout.write(traceback.format_exc())
        sys.stdout.flush()
        sys.exit(1)


def required_param(name, what):
    """A private parameter a node cannot start without: its value, or a one-line fatal error
    saying what to give and exit status 2 (after rospy.init_node)."""
    import rospy
    value = rospy.get_param("~" + name, "")
    if not value:
        rospy.logfatal("~%s is not set: give %s" % (name, what))
        raise SystemExit(2)
    return value
