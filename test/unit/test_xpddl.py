"""XPDDL: every domain and problem round-trips; states, plans, low-level documents, errors;
PDDL2XML's padded attributes read; hostile XML is refused."""
import glob
import os

import pytest

from pelea import xpddl
from pelea.pddl import Atom, Step, load_domain, load_problem
from support import DOMAINS


def cases(ipc_dir):
    yield os.path.join(ipc_dir, "domain.pddl"), sorted(glob.glob(os.path.join(ipc_dir,
                                                                             "instance-*.pddl")))
    yield os.path.join(DOMAINS, "sokoban-sequential.pddl"), [os.path.join(DOMAINS,
                                                                           "experiment-1.pddl")]
    yield os.path.join(DOMAINS, "sokoban-twoplayer.pddl"), [
        os.path.join(DOMAINS, "experiment-%d.pddl" % i) for i in (2, 3)]


def test_domains_and_problems_round_trip(ipc_dir):
    count = 0
    for domain_file, problem_files in cases(ipc_dir):
        domain = load_domain(domain_file)
        text = xpddl.document(xpddl.domain_to_xml(domain))
        assert xpddl.domain_from_xml(xpddl.item(text, "domain")) == domain
        for path in problem_files:
            problem = load_problem(path, domain)
            text = xpddl.document(xpddl.problem_to_xml(problem))
            assert xpddl.problem_from_xml(xpddl.item(text, "problem")) == problem, path
            count += 1
    assert count == 23


def test_high_level_state_keeps_objects_goals_and_facts():
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    problem = load_problem(os.path.join(DOMAINS, "experiment-3.pddl"), domain)
    facts = frozenset(problem.init) - {Atom("clear", ("pos-3-3",))}
    el = xpddl.item(xpddl.document(xpddl.state_to_xml(problem, facts)), "state")
    assert el.get("level") == "h"
    assert xpddl.state_from_xml(el) == facts
    assert xpddl.problem_from_xml(el).goal == problem.goal


def test_pddl2xml_padding_and_case_are_read():
    text = ('<define xmlns="http://www.pelea.org/xPddl"><problem name=" p1 " domain=" d ">'
            '<objects><term name=" PLAYER-01 " type=" player "/></objects><init>'
            '<atom predicate=" IS-GOAL "><term name=" POS-3-6 "/></atom></init><goals>'
            '<gd type=" and "><gd type=" predicate"><atom predicate=" at-goal ">'
            '<term name=" stone-01 "/></atom></gd><gd type=" not "><atom predicate=" clear ">'
            '<term name=" pos-1-1 "/></atom></gd></gd></goals></problem></define>')
    p = xpddl.problem_from_xml(xpddl.item(text, "problem"))
    assert p.name == "p1" and p.objects[0].name == "player-01"
    assert p.init == (Atom("is-goal", ("pos-3-6",)),)
    assert [str(g) for g in p.goal] == ["(at-goal stone-01)", "(not (clear pos-1-1))"]


def test_plans_action_plans_and_low_level_documents():
    steps = [[Step("move", ("player-01", "pos-2-2", "pos-3-2", "dir-right"))],
             [Step("move", ("player-01", "a", "b", "dir-up")),
              Step("move", ("player-02", "c", "d", "dir-up"))]]
    el = xpddl.item(xpddl.document(xpddl.plans_to_xml("sokoban-twoplayer", steps, time="0.3")),
                    "plans")
    assert xpddl.plans_from_xml(el) == steps and xpddl.plan_attributes(el)["time"] == "0.3"
    low = [[{"robot": "player-01", "kind": "turn", "direction": "left", "speed": 0.8,
             "landmarks": [(3.0, -1.0)]},
            {"robot": "player-02", "kind": "turn", "direction": "right", "quarters": 2,
             "speed": 0.8}],
           [{"robot": "player-01", "kind": "advance", "distance": 0.5, "speed": 0.3,
             "clear_ahead": True, "occupied": [(3.0, -1.0), (3.5, -1.0)],
             "landmarks": [(3.5, -1.0)]},
            {"robot": "player-02", "kind": "advance", "distance": 0.5, "speed": 0.3}],
           # no box stands still (this push moves the only one): an empty list, not none
           [{"robot": "player-01", "kind": "advance", "distance": 0.5, "speed": 0.3,
             "landmarks": []}]]
    assert xpddl.low_actions_from_xml(xpddl.low_actions_to_xml(low)) == low
    assert "landmarks" not in xpddl.low_actions_from_xml(xpddl.low_actions_to_xml(low))[1][1]
    wrong = xpddl.item('<define><action-plan><action name="turn" robot="p1" direction="left" '
                       'speed="0.8" landmarks="2">\n<landmark x="1.0" y="-0.5"/></action>'
                       '</action-plan></define>', "action-plan")
    with pytest.raises(xpddl.XpddlError, match=r'line 1: <action landmarks="2"> has 1 '):
        xpddl.low_actions_from_xml(wrong)
    reports = {"player-01": {"ok": False, "reason": "stalled", "sensors": {
        "x": 0.5, "y": -0.001, "yaw": 1.5707, "linear": 0.0, "angular": 0.0, "battery": 12.5,
        "stamp": 17.25, "motors": 1, "frame": "player_01/odom", "sonar": [0.114, 5.0],
        "stalled_x": 0.93, "stalled_y": -0.002}}}
    state = xpddl.item(xpddl.document(xpddl.low_state_to_xml(reports)), "state")
    assert state.get("level") == "l"
    assert xpddl.low_state_from_xml(state) == reports
    # when the move ended (wall clock), for Monitoring's report lag
    reports["player-01"]["ended"] = 1797065472.125
    state = xpddl.item(xpddl.document(xpddl.low_state_to_xml(reports)), "state")
    assert xpddl.low_state_from_xml(state) == reports


def test_a_number_attribute_that_is_not_a_number_is_named():
    state = xpddl.item('<define><state level="l"><robot name="p1" x="0.5" yaw="half"/>'
                       '</state></define>', "state")
    with pytest.raises(xpddl.XpddlError, match=r"line 1: <robot yaw='half'>: not a number"):
        xpddl.low_state_from_xml(state)


def test_an_occupied_cell_without_both_coordinates_is_named():
    plan = xpddl.item('<define><action-plan><action name="advance" robot="p1" distance="0.5" '
                      'speed="0.3" clear_ahead="true"><occupied x="1.0"/></action></action-plan>'
                      '</define>', "action-plan")
    with pytest.raises(xpddl.XpddlError, match=r"line 1: <occupied> needs x and y"):
        xpddl.low_actions_from_xml(plan)


def test_a_landmark_without_both_coordinates_is_named():
    plan = xpddl.item('<define><action-plan><action name="turn" robot="p1" direction="left" '
                      'speed="0.8">\n<landmark y="-1.0"/></action></action-plan></define>',
                      "action-plan")
    with pytest.raises(xpddl.XpddlError, match=r"line 2: <landmark> needs x and y"):
        xpddl.low_actions_from_xml(plan)


def test_errors_are_items_and_raise_when_expected():
    text = xpddl.document(xpddl.error_to_xml(1, "No solution founded"))
    assert xpddl.error_from_xml(xpddl.read(text)["error"]) == ("1", "No solution founded")
    with pytest.raises(xpddl.XpddlError, match="error 1: No solution"):
        xpddl.item(text, "plans")


@pytest.mark.parametrize("text,words", [
    ("<define><state", "malformed XML"),
    ('<?xml version="1.0"?><!DOCTYPE d [<!ENTITY e SYSTEM "file:///etc/passwd">]><d>&e;</d>',
     "DOCTYPE"),
    ("<define><plans/></define>", "expected a <state>"),
])
def test_bad_documents(text, words):
    with pytest.raises(xpddl.XpddlError, match=words):
        xpddl.item(text, "state")
