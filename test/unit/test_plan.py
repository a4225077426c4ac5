"""Plan semantics: grounding, applicability, replay, and plan files."""
import os

import pytest

from support import DOMAINS
from pelea.pddl import Atom, PddlError, PlanError, Step, load_domain, load_problem, parse_plan
from pelea.pddl import replay, validate
from pelea.pddl.plan import ground


@pytest.fixture(scope="module")
def instance_1(ipc_dir):
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    return domain, load_problem(os.path.join(ipc_dir, "instance-1.pddl"), domain)


# The start of a plan for IPC instance 1 (microban 24), worked out by hand on its map:
# stone-01 goes down twice and then right, to stand above the goal at 5-6.
PLAN_1 = """
(move player-01 pos-6-3 pos-6-2 dir-up)
(move player-01 pos-6-2 pos-5-2 dir-left)
(move player-01 pos-5-2 pos-4-2 dir-left)
(push-to-nongoal player-01 stone-01 pos-4-2 pos-4-3 pos-4-4 dir-down)
(push-to-nongoal player-01 stone-01 pos-4-3 pos-4-4 pos-4-5 dir-down)
(move player-01 pos-4-4 pos-3-4 dir-left)
(move player-01 pos-3-4 pos-3-5 dir-down)
(push-to-nongoal player-01 stone-01 pos-3-5 pos-4-5 pos-5-5 dir-right)
"""


def test_plan_file_format():
    steps = parse_plan("(move p a b dir-up)\n; cost = 1 (unit cost)\n\n(push P S A B C DIR)\n")
    assert steps == [Step("move", ("p", "a", "b", "dir-up")),
                     Step("push", ("p", "s", "a", "b", "c", "dir"))]
    ff = parse_plan("step    0: MOVE P A B DIR-UP\n        1: PUSH P S A B C DIR\n")
    assert ff == steps
    with pytest.raises(PddlError) as info:
        parse_plan("(move a b)\n(move (a) b)\n", "p.plan")
    assert info.value.line == 2


def test_replay_follows_the_effects(instance_1):
    domain, problem = instance_1
    states = replay(domain, problem, parse_plan(PLAN_1))
    assert len(states) == 9
    final = states[-1]
    assert Atom("at", ("stone-01", "pos-5-5")) in final
    assert Atom("at", ("stone-02", "pos-5-3")) in final
    assert Atom("at", ("player-01", "pos-4-5")) in final
    assert Atom("clear", ("pos-4-3",)) in final and Atom("clear", ("pos-5-5",)) not in final
    assert Atom("at", ("stone-01", "pos-4-4")) in states[4]
    assert not problem.goal_holds(final)
    with pytest.raises(PlanError, match="ends without the goal: \\(at-goal stone-01\\)"):
        validate(domain, problem, parse_plan(PLAN_1))


def test_inapplicable_step_is_named(instance_1):
    domain, problem = instance_1
    steps = parse_plan("(move player-01 pos-6-3 pos-6-2 dir-up)\n"
                       "(move player-01 pos-6-2 pos-6-3 dir-up)\n")
    with pytest.raises(PlanError, match=r"step 2 .* not applicable: \(move-dir pos-6-2 pos-6-3 "
                                        r"dir-up\) does not hold"):
        replay(domain, problem, steps)


@pytest.mark.parametrize("text,words", [
    ("(fly player-01 pos-6-3)", "unknown action 'fly'"),
    ("(move player-01 pos-6-3)", "takes 4 argument"),
    ("(move player-01 pos-6-3 pos-9-9 dir-up)", "unknown object 'pos-9-9'"),
    ("(move stone-01 pos-4-3 pos-4-4 dir-down)", "'stone-01' is a stone, but action 'move' "
                                                 "expects a player"),
])
def test_bad_steps(instance_1, text, words):
    domain, problem = instance_1
    with pytest.raises(PlanError, match=words):
        replay(domain, problem, parse_plan(text))


def test_push_big_moves_both_cells():
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    problem = load_problem(os.path.join(DOMAINS, "experiment-2.pddl"), domain)
    walk = ["(move player-01 pos-2-2 pos-3-2 dir-right)", "(move player-01 pos-3-2 pos-4-2 dir-right)",
            "(move player-01 pos-4-2 pos-4-3 dir-down)", "(move player-02 pos-8-2 pos-7-2 dir-left)",
            "(move player-02 pos-7-2 pos-6-2 dir-left)", "(move player-02 pos-6-2 pos-5-2 dir-left)",
            "(move player-02 pos-5-2 pos-5-3 dir-down)"]
    push = ["(push-big-to-nongoal player-01 player-02 big-01 pos-4-3 pos-5-3 pos-4-4 pos-5-4 "
            "pos-4-5 pos-5-5 dir-down dir-right)",
            "(push-big-to-goal player-01 player-02 big-01 pos-4-4 pos-5-4 pos-4-5 pos-5-5 "
            "pos-4-6 pos-5-6 dir-down dir-right)"]
    final = validate(domain, problem, parse_plan("\n".join(walk + push)))
    assert {a for a in final if a.predicate == "big-at"} == {
        Atom("big-at", ("big-01", "pos-4-6")), Atom("big-at", ("big-01", "pos-5-6"))}
    # the pushers stand beside each other: a step with one behind the other breaks the
    # domain's equality, and the ground action has no equality left to look up in a state
    in_line = ("(push-big-to-nongoal player-01 player-02 big-01 pos-4-3 pos-4-4 pos-4-4 "
               "pos-4-5 pos-4-5 pos-4-6 dir-down dir-down)")
    with pytest.raises(PlanError, match=r"breaks action 'push-big-to-nongoal''s precondition "
                                        r"\(not \(= \?ppos2 \?from1\)\)"):
        replay(domain, problem, parse_plan(in_line))
    ground_push = ground(domain, problem, parse_plan(push[0])[0])
    assert not any(lit.is_equality for lit in ground_push.precondition)
    assert len(ground_push.precondition) == 13
    # one robot alone cannot push the big box: the joint action needs both
    with pytest.raises(PlanError, match="not applicable"):
        replay(domain, problem, parse_plan("\n".join(walk[:3] + push[:1])))
