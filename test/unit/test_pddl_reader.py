"""The PDDL reader and writer: every file the project ships or uses round-trips; the model says
what the files say; malformed input is rejected with file, line, column and what was expected."""
import glob
import os

import pytest

from support import DOMAINS
from pelea.pddl import (Atom, Literal, PddlError, TypedName, domain_to_pddl, load_domain,
                        load_problem, parse_domain, parse_problem, problem_to_pddl)

DOMAIN_FILES = ["sokoban-sequential.pddl", "sokoban-twoplayer.pddl"]
EXPERIMENTS = {"experiment-1.pddl": "sokoban-sequential.pddl",
               "experiment-2.pddl": "sokoban-twoplayer.pddl",
               "experiment-3.pddl": "sokoban-twoplayer.pddl",
               "three-robots.pddl": "sokoban-twoplayer.pddl"}


def test_domains_folder_holds_both_domains_the_experiments_and_the_three_robot_map():
    names = sorted(os.path.basename(p) for p in glob.glob(os.path.join(DOMAINS, "*.pddl")))
    assert names == sorted(DOMAIN_FILES + list(EXPERIMENTS))


@pytest.mark.parametrize("name", DOMAIN_FILES)
def test_domain_round_trips(name):
    domain = load_domain(os.path.join(DOMAINS, name))
    assert parse_domain(domain_to_pddl(domain)) == domain


@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_experiment_round_trips(name):
    domain = load_domain(os.path.join(DOMAINS, EXPERIMENTS[name]))
    problem = load_problem(os.path.join(DOMAINS, name), domain)
    assert parse_problem(problem_to_pddl(problem), domain=domain) == problem


def test_every_ipc_file_round_trips(ipc_dir):
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    assert parse_domain(domain_to_pddl(domain)) == domain
    instances = sorted(glob.glob(os.path.join(ipc_dir, "instance-*.pddl")))
    assert len(instances) == 20
    for path in instances:
        problem = load_problem(path, domain)
        assert parse_problem(problem_to_pddl(problem), path, domain) == problem, path


def test_ipc_domain_model(ipc_dir):
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    assert domain.name == "sokoban-sequential"
    assert domain.requirements == (":typing", ":action-costs")
    assert [a.name for a in domain.actions] == ["move", "push-to-nongoal", "push-to-goal"]
    assert domain.is_subtype("player", "thing") and not domain.is_subtype("location", "thing")
    push = domain.action("push-to-goal")
    assert [p.name for p in push.parameters] == ["?p", "?s", "?ppos", "?from", "?to", "?dir"]
    assert Literal(Atom("is-goal", ("?to",))) in push.precondition
    assert Atom("at-goal", ("?s",)) in push.add_effects
    assert Atom("at", ("?s", "?from")) in push.delete_effects
    assert push.cost_effects[0].amount == 1
    assert domain.action("move").cost_effects == ()


def test_ipc_instance_model(ipc_dir):
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    problem = load_problem(os.path.join(ipc_dir, "instance-1.pddl"), domain)
    assert problem.name == "p024-microban-sequential"
    assert Atom("at", ("player-01", "pos-6-3")) in problem.init
    assert Atom("move-dir", ("pos-1-2", "pos-2-2", "dir-right")) in problem.init
    assert problem.numeric_init == ((Atom("total-cost"), 0),)
    assert problem.goal == (Literal(Atom("at-goal", ("stone-01",))),
                            Literal(Atom("at-goal", ("stone-02",))))
    assert problem.metric.direction == "minimize"
    assert problem.objects_of_type(domain, "thing") == ["player-01", "stone-01", "stone-02"]


def test_twoplayer_domain_is_the_thesis_domain():
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    assert [a.name for a in domain.actions] == [
        "move", "push-to-nongoal", "push-to-goal", "push-big-to-nongoal", "push-big-to-goal"]
    assert {t.name: t.type for t in domain.types}["big"] == "thing"
    push_big = domain.action("push-big-to-goal")
    assert len(push_big.parameters) == 11  # 2 players, the box, 6 cells, 2 directions
    assert Literal(Atom("move-dir", ("?ppos1", "?ppos2", "?dir2"))) in push_big.precondition
    assert Atom("big-at-goal", ("?b",)) in push_big.add_effects
    # the one addition: pushers beside each other, not in line (see the domain's comment)
    assert Literal(Atom("=", ("?ppos2", "?from1")), False) in push_big.precondition
    assert Literal(Atom("=", ("?ppos1", "?from2")), False) in push_big.precondition
    nongoal = domain.action("push-to-nongoal")
    assert len(nongoal.precondition) == 6 and len(nongoal.effect) == 7


def test_case_is_folded_and_comments_ignored():
    text = """; comment
    (DEFINE (DOMAIN Tiny) (:REQUIREMENTS :STRIPS)
      (:predicates (P ?x))  ; trailing comment
      (:action A :parameters (?x) :precondition (P ?x) :effect (not (P ?x))))"""
    domain = parse_domain(text)
    assert domain.name == "tiny"
    action = domain.action("a")
    assert action.parameters == (TypedName("?x"),)
    assert action.precondition == (Literal(Atom("p", ("?x",))),)
    assert action.delete_effects == (Atom("p", ("?x",)),)


TINY_DOMAIN = """(define (domain tiny)
  (:requirements :typing)
  (:types block)
  (:predicates (on ?a ?b - block) (free ?a - block))
  (:action take :parameters (?a - block) :precondition (free ?a) :effect (not (free ?a))))
"""

MALFORMED_DOMAINS = [
    # (text, line, column, words the message must contain)
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
     "   :precondition (q ?x) :effect (p ?x)))", 4, 18, "unknown predicate 'q'"),
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
     "   :precondition (p ?x ?x) :effect (p ?x)))", 4, 18, "takes 1 argument(s), found 2"),
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
     "   :precondition (p ?y) :effect (p ?x)))", 4, 21, "unknown parameter '?y'"),
    ("(define (domain d)\n  (:predicates (p ?x)\n", 2, 3, "expected ')'"),
    ("(define (domain d)\n  (:predicates (p ?x)))\n)", 3, 1, "unexpected text"),
    ("(define (domain d)\n  (:requirements :adl))", 2, 18, "unsupported requirement ':adl'"),
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
     "   :precondition (or (p ?x)) :effect (p ?x)))", 4, 18, "conjunctions of literals"),
    ("(define (domain d)\n  (:types a - b))", 2, 15, "type 'b' of type 'a' is not declared"),
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
     "   :precondition (p ?x) :effekt (p ?x)))", 4, 25, "expected ':parameters', "
     "':precondition' or ':effect'"),
    ("(define (domain d)\n  (:predicates (p ?x - block)))", 2, 24,
     "type 'block' is not declared"),
    ("(define (problem d))", 1, 9, "expected '(domain NAME)'"),
    ("", 1, 1, "empty file"),
    ("(define (domain d)\n  (:predicates (p ?x) (p ?y)))", 2, 23, "declared twice"),
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x ?y)\n"
     "   :precondition (not (= ?x ?y)) :effect (p ?x)))", 4, 18, "needs the requirement "
     "':equality'"),
    ("(define (domain d) (:requirements :equality)\n  (:predicates (p ?x))\n"
     "  (:action a :parameters (?x)\n   :precondition (= ?x ?z) :effect (p ?x)))", 4, 24,
     "unknown parameter '?z'"),
    ("(define (domain d) (:requirements :equality)\n  (:predicates (p ?x))\n"
     "  (:action a :parameters (?x)\n   :precondition (= ?x) :effect (p ?x)))", 4, 18,
     "'(= a b)' with two arguments"),
    ("(define (domain d) (:requirements :equality)\n  (:predicates (p ?x))\n"
     "  (:action a :parameters (?x ?y)\n   :precondition (p ?x) :effect (not (= ?x ?y))))",
     4, 38, "allowed only in an action's precondition"),
    ("(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x)\n"
     "   :precondition (not (not (p ?x))) :effect (p ?x)))", 4, 18, "with one atom"),
]


@pytest.mark.parametrize("text,line,column,words", MALFORMED_DOMAINS)
def test_malformed_domain_is_rejected_with_position(text, line, column, words):
    with pytest.raises(PddlError) as info:
        parse_domain(text, "bad.pddl")
    error = info.value
    assert (error.filename, error.line, error.column) == ("bad.pddl", line, column), str(error)
    assert words in error.message
    assert "\n" not in str(error)
    assert str(error).startswith("bad.pddl:%d:%d: " % (line, column))


def test_equality_in_a_precondition_round_trips():
    text = """(define (domain d) (:requirements :typing :equality) (:types cell)
      (:predicates (free ?c - cell))
      (:action hop :parameters (?a ?b - cell)
       :precondition (and (free ?b) (not (= ?a ?b)) (= ?a ?a)) :effect (not (free ?b))))"""
    domain = parse_domain(text)
    hop = domain.action("hop")
    assert [(str(l), l.is_equality) for l in hop.precondition] == [
        ("(free ?b)", False), ("(not (= ?a ?b))", True), ("(= ?a ?a)", True)]
    assert parse_domain(domain_to_pddl(domain)) == domain


MALFORMED_PROBLEMS = [
    ("(define (problem p) (:domain other)\n (:objects a - block) (:init) (:goal (free a)))",
     1, 30, "problem is for domain 'other'"),
    ("(define (problem p) (:domain tiny)\n (:objects a - brick)\n (:init) (:goal (free a)))",
     2, 16, "type 'brick' of object 'a' is not declared"),
    ("(define (problem p) (:domain tiny)\n (:objects a - block)\n (:init (free b))\n"
     " (:goal (free a)))", 3, 15, "unknown object 'b'"),
    ("(define (problem p) (:domain tiny)\n (:objects a - block)\n (:init (free a))\n"
     " (:goal (on a)))", 4, 9, "takes 2 argument(s), found 1"),
    ("(define (problem p) (:domain tiny)\n (:objects a - block)\n (:init (not (free a)))\n"
     " (:goal (free a)))", 3, 9, "initial state lists only what is true"),
    ("(define (problem p) (:domain tiny)\n (:objects a - block)\n (:init (free a))\n"
     " (:gaol (free a)))", 4, 2, "expected one of"),
    ("(define (problem p) (:domain tiny)\n (:objects a b - block)\n (:init (free a))\n"
     " (:goal (free a)) (:objects c - block))", 4, 19, "second ':objects' section"),
    ("(define (problem p) (:domain tiny)\n (:objects a b - block)\n (:init (free a))\n"
     " (:goal (and (free a) (not (= a b)))))", 4, 28, "allowed only in an action's "
     "precondition"),
]


@pytest.mark.parametrize("text,line,column,words", MALFORMED_PROBLEMS)
def test_malformed_problem_is_rejected_with_position(text, line, column, words):
    domain = parse_domain(TINY_DOMAIN)
    with pytest.raises(PddlError) as info:
        parse_problem(text, "bad-problem.pddl", domain)
    error = info.value
    assert (error.line, error.column) == (line, column), str(error)
    assert words in error.message


def test_problem_type_check_uses_subtypes(ipc_dir):
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    text = ("(define (problem p) (:domain sokoban-sequential)\n"
            " (:objects s - stone l - location)\n (:init (at-goal l))\n (:goal (at s l)))")
    with pytest.raises(PddlError) as info:
        parse_problem(text, "t.pddl", domain)
    assert info.value.line == 3
    assert "'l' is a location, but predicate 'at-goal' expects a stone" in info.value.message


def test_non_utf8_file_is_a_pddl_error(tmp_path):
    bad = tmp_path / "latin1.pddl"
    bad.write_bytes(b"(define (domain d)\n; caf\xe9\n)")
    with pytest.raises(PddlError) as info:
        load_domain(str(bad))
    assert info.value.line == 2 and "not UTF-8" in info.value.message
