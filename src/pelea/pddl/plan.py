"""Ground actions, apply them to states, read plans in the IPC text format and replay them.

A state is a frozenset of Atoms (closed world). This is the reference semantics for
everything that checks plans: tests, Monitoring's expected states, the demo.
"""
from dataclasses import dataclass
from typing import Tuple

from .model import Atom, Literal
from .sexpr import PddlError, SList, describe, parse_sexpr


@dataclass(frozen=True)
class Step:
    """One ground action of a plan: (name arg...)."""
    action: str
    args: Tuple[str, ...]

    def __str__(self):
        return "(%s)" % " ".join((self.action,) + self.args)


@dataclass(frozen=True)
class GroundAction:
    step: Step
    precondition: Tuple[Literal, ...]
    add: Tuple[Atom, ...]
    delete: Tuple[Atom, ...]
    cost: float

    def applicable(self, state):
        return all((lit.atom in state) == lit.positive for lit in self.precondition)

    def unsatisfied(self, state):
        return [lit for lit in self.precondition if (lit.atom in state) != lit.positive]

    def apply(self, state):
        """Deletes first, then adds (the PDDL rule when an atom is both)."""
        return frozenset((set(state) - set(self.delete)) | set(self.add))


class PlanError(Exception):
    """A plan step that does not fit the domain, or that cannot be applied."""


def ground(domain, problem, step):
    action = domain.action(step.action)
    if action is None:
        raise PlanError("unknown action '%s' in step %s" % (step.action, step))
    if len(step.args) != len(action.parameters):
        raise PlanError("action '%s' takes %d argument(s), step %s has %d"
                        % (action.name, len(action.parameters), step, len(step.args)))
    binding = {c.name: c.name for c in domain.constants}
    for param, arg in zip(action.parameters, step.args):
        arg_type = problem.object_type(arg)
        if arg_type is None:
            arg_type = next((c.type for c in domain.constants if c.name == arg), None)
        if arg_type is None:
            raise PlanError("unknown object '%s' in step %s" % (arg, step))
        if not domain.is_subtype(arg_type, param.type):
            raise PlanError("'%s' is a %s, but action '%s' expects a %s for %s (step %s)"
                            % (arg, arg_type, action.name, param.type, param.name, step))
        binding[param.name] = arg

    def bind(atom):
        return Atom(atom.predicate, tuple(binding[a] for a in atom.args))

    # An equality depends on the arguments only, not on the state: it is checked here, like
    # the types, and is not part of the ground action's precondition
    for lit in action.precondition:
        if lit.is_equality:
            first, second = bind(lit.atom).args
            if (first == second) != lit.positive:
                raise PlanError("step %s breaks action '%s''s precondition %s"
                                % (step, action.name, lit))
    cost = 0.0
    for inc in action.cost_effects:
        cost += inc.amount if isinstance(inc.amount, (int, float)) else 0.0
    return GroundAction(step,
                        tuple(Literal(bind(l.atom), l.positive) for l in action.precondition
                              if not l.is_equality),
                        tuple(bind(a) for a in action.add_effects),
                        tuple(bind(a) for a in action.delete_effects),
                        cost)


def parse_plan(text, filename="<plan>"):
    """Steps of a plan file: one '(action args...)' per line, ';' comments (FD's cost line).
    Also accepts FF's 'step N: ACTION ARGS' lines."""
    steps = []
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        if line.lower().startswith("step") or (":" in line and not line.startswith("(")):
            line = "(" + line.split(":", 1)[1].strip() + ")"
        try:
            node = parse_sexpr(line, filename)
        except PddlError as e:
            raise PddlError(e.message, filename, number, e.column) from None
        if not node or not all(not isinstance(x, SList) for x in node):
            raise PddlError("expected a step '(action args...)', found %s" % describe(node),
                            filename, number, 1)
        steps.append(Step(str(node[0]), tuple(str(x) for x in node[1:])))
    return steps


def initial_state(problem):
    return frozenset(problem.init)


def replay(domain, problem, steps, state=None):
    """Apply steps in order from the initial state (or state). Returns the list of states,
    first the start state; raises PlanError naming the first step that cannot be applied."""
    states = [initial_state(problem) if state is None else frozenset(state)]
    for index, step in enumerate(steps, 1):
        action = ground(domain, problem, step)
        missing = action.unsatisfied(states[-1])
        if missing:
            raise PlanError("step %d %s is not applicable: %s does not hold"
                            % (index, step, ", ".join(str(m) for m in missing)))
        states.append(action.apply(states[-1]))
    return states


def validate(domain, problem, steps):
    """Replay the plan and check the goals: returns the final state or raises PlanError."""
    final = replay(domain, problem, steps)[-1]
    unmet = [lit for lit in problem.goal if (lit.atom in final) != lit.positive]
    if unmet:
        raise PlanError("the plan ends without the goal: %s" % ", ".join(str(u) for u in unmet))
    return final
