"""rviz with the package's view fitted to the problem, under Xvfb: it loads and subscribes to
the run's robots' odometry (and no other robot's), the ground truth, the map and its legend;
map_frames places each odom frame at its start cell and publishes the legend."""
import os
import subprocess

import pytest
import rosgraph

from support import DOMAINS, wait_until


@pytest.fixture
def display():
    for number in range(90, 140):
        if not os.path.exists("/tmp/.X%d-lock" % number):
            break
    xvfb = subprocess.Popen(["Xvfb", ":%d" % number, "-screen", "0", "1280x800x24",
                             "-nolisten", "tcp"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    wait_until(lambda: os.path.exists("/tmp/.X11-unix/X%d" % number), 10, "Xvfb")
    old = os.environ.get("DISPLAY")
    os.environ.update(DISPLAY=":%d" % number, LIBGL_ALWAYS_SOFTWARE="1")
    yield number
    if old is None:
        os.environ.pop("DISPLAY", None)
    else:
        os.environ["DISPLAY"] = old
    xvfb.terminate()
    xvfb.wait(10)


def subscriptions(node):
    _, subscribers, _ = rosgraph.Master("/pytest").getSystemState()
    return {topic for topic, nodes in subscribers if node in nodes}


def test_rviz_view_of_every_robot(ros_node, launch, display):
    import tf2_ros
    problem = os.path.join(DOMAINS, "experiment-2.pddl")
    launch("rviz.launch", "problem:=" + problem)
    expected = {"/player_01/pose", "/player_02/pose", "/player_01/ground_truth",
                "/player_02/ground_truth", "/sim/markers", "/map", "/map_legend"}
    wait_until(lambda: expected <= subscriptions("/rviz"), 60, "rviz's subscriptions")
    # the view fits the run: experiment 2 has two robots, so nothing of a third
    assert not any(t.startswith("/player_03") for t in subscriptions("/rviz"))
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    t = buffer.lookup_transform("map", "player_02/odom", ros_node.Time(0), ros_node.Duration(10))
    # experiment 2: player-02 starts at pos-8-2
    assert (t.transform.translation.x, t.transform.translation.y) == (3.5, -0.5)
