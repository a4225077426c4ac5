"""Write the PDDL model back as text that the reader turns into an equal model."""
from .model import format_number


def _typed(items, indent):
    """One 'name - type' per line (objects, constants, types). The type is always written:
    an untyped name before a typed one would take that one's type."""
    return "".join("\n%s%s - %s" % (indent, t.name, t.type) for t in items)


def _params(params):
    return " ".join("%s - %s" % (p.name, p.type) for p in params)


def _conjunction(literals, indent):
    if not literals:
        return "()"
    body = "".join("\n%s  %s" % (indent, lit) for lit in literals)
    return "(and%s)" % body


def comment_block(text):
    """Text as ';; ' comment lines (the IPC files' map comment)."""
    return "".join((";; " + line).rstrip() + "\n" for line in text.splitlines())


def domain_to_pddl(domain):
    out = ["(define (domain %s)" % domain.name]
    if domain.requirements:
        out.append("  (:requirements %s)" % " ".join(domain.requirements))
    if domain.types:
        out.append("  (:types%s)" % _typed(domain.types, "    "))
    if domain.constants:
        out.append("  (:constants%s)" % _typed(domain.constants, "    "))
    if domain.predicates:
        preds = "".join("\n    (%s)" % " ".join([p.name] + ([_params(p.parameters)]
                                                          if p.parameters else []))
                        for p in domain.predicates)
        out.append("  (:predicates%s)" % preds)
    if domain.functions:
        funcs = "".join("\n    (%s) - %s" % (" ".join([f.name] + ([_params(f.parameters)]
                                                                 if f.parameters else [])),
                                             f.type)
                        for f in domain.functions)
        out.append("  (:functions%s)" % funcs)
    for action in domain.actions:
        effects = [str(lit) for lit in action.effect] + [str(c) for c in action.cost_effects]
        effect_text = "(and%s)" % "".join("\n      %s" % e for e in effects) if effects else "()"
        out.append("\n  (:action %s\n    :parameters (%s)\n    :precondition %s\n    :effect %s)"
                   % (action.name, _params(action.parameters),
                      _conjunction(action.precondition, "    "), effect_text))
    return "\n".join(out) + ")\n"


def problem_to_pddl(problem, comment=None):
    """The problem as PDDL; comment (e.g. the ASCII map) goes first as ';; ' lines."""
    out = [comment_block(comment) if comment else ""]
    out.append("(define (problem %s)\n  (:domain %s)" % (problem.name, problem.domain_name))
    if problem.requirements:
        out.append("\n  (:requirements %s)" % " ".join(problem.requirements))
    out.append("\n  (:objects%s)" % _typed(problem.objects, "    "))
    facts = [str(a) for a in problem.init]
    facts += ["(= %s %s)" % (f, format_number(v)) for f, v in problem.numeric_init]
    out.append("\n  (:init%s)" % "".join("\n    %s" % f for f in facts))
    out.append("\n  (:goal %s)" % _conjunction(problem.goal, "  "))
    if problem.metric is not None:
        out.append("\n  (:metric %s %s)" % (problem.metric.direction, problem.metric.expression))
    out.append(")\n")
    return "".join(out)
