"""The thesis's unit tests PU-003, PU-004, PU-005, PU-007 and PU-008 (4.2), checked on one
run of experiment 2 (two robots, one big box) on the simulator with PELEA's DEBUG output.
(PU-001/002 are in test_control.py, PU-009 is a rostest, PU-006 needs two hosts.)"""
import json
import os
import re
import subprocess

import pytest

from support import DOMAINS


@pytest.fixture(scope="module")
def run(rosmaster, tmp_path_factory):
    summary = tmp_path_factory.mktemp("pu") / "summary.json"
    out = subprocess.run(["p3dx-experiment", os.path.join(DOMAINS, "experiment-2.pddl"),
                          "--debug", "--summary", str(summary)], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:]
    with open(summary) as f:
        return out.stdout, json.load(f)


def test_pu003_sensors_in_xml_then_the_high_level_state(run):
    out, _ = run
    sensors = out.index("[M1] sensors (XPDDL, low level):")
    state = out.index("[M1] high-level state (XPDDL):")
    assert sensors < state
    # localised: the pose in the map frame, player-01 on its start cell pos-2-2 = (0.5, -0.5)
    robot = re.search(r'<robot name="player-01" status="ok" frame="map"[^>]* x="([-0-9.e]+)" '
                      r'y="([-0-9.e]+)"', out[sensors:state])
    assert robot, out[sensors:state]
    assert (float(robot.group(1)), float(robot.group(2))) == pytest.approx((0.5, -0.5), abs=0.02)
    assert '<state name="experiment-2" domain="sokoban-twoplayer" level="h">' in out[state:]
    # pretty-printed, one element per line (each prefixed by the launcher with the node name)
    assert re.search(r'<atom predicate="big-at">\s*\[M1\]\s*<term name="big-01"/>\s*\[M1\]\s*'
                     r'<term name="pos-4-4"/>', out[state:])


def test_pu004_the_high_level_plan_then_the_low_level_actions(run):
    out, _ = run
    plan = out.index("[M1] plan (")
    low = out.index("[M1]     low level:")
    assert plan < low
    assert "push-big-to-goal player-01 player-02 big-01" in out[plan:low]


def test_pu005_the_first_action_is_performed(run):
    out, _ = run
    first = out.index("[M1] action 1 of")
    robot = re.search(r"action 1 of \d+: \(move (player-0\d)", out).group(1).upper()
    # the robot of the first action reports its first low-level move, the other stands still
    assert re.search(r"\[%s\] player-0\d (turn|advance)" % robot, out[first:])


def test_pu007_simultaneous_moves_push_the_big_box(run):
    out, summary = run
    # both robots' advances in one group, of the same length (the two pushes straight on
    # are one run: 1 m each)
    assert re.search(r"low level: player-01 advance (\d\.\d\d) m, player-02 advance \1 m", out)
    big = next(o for o in summary["objects"] if o["name"] == "big-01")
    assert big["ok"] and big["cells"] == [[4, 6], [5, 6]]
    # and both start at once: player-02 turns just before, while player-01 has stood still
    # since its last move; both stand still first (their last moves judged), so the one
    # that turned does not start a sonar ring (0.35 s) after the other
    assert re.search(r"low level: player-02 turn \w+ \(action 8\)", out), out[-3000:]
    [push] = summary["joint_pushes"]
    assert push["start_skew"] < 0.1, push


def test_pu008_the_controllers_close_their_sockets_at_the_end(run):
    out, summary = run
    assert "bridges: player-01 closed, player-02 closed" in out
    assert summary["solved"]
