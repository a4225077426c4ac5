"""PDDL for PELEA: a reader, a writer and plan semantics, pure Python (no planner, no ROS)."""
from .model import (OBJECT, Action, Atom, Domain, Function, Increase, Literal, Metric,
                    Predicate, Problem, TypedName)
from .plan import PlanError, Step, ground, parse_plan, replay, validate
from .reader import load_domain, load_problem, parse_domain, parse_problem
from .sexpr import PddlError
from .writer import domain_to_pddl, problem_to_pddl

__all__ = [
    "OBJECT", "Action", "Atom", "Domain", "Function", "Increase", "Literal", "Metric",
    "Predicate", "Problem", "TypedName", "PddlError", "PlanError", "Step", "ground",
    "parse_plan", "replay", "validate", "load_domain", "load_problem", "parse_domain",
    "parse_problem", "domain_to_pddl", "problem_to_pddl",
]
