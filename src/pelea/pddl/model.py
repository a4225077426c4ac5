"""The PDDL model: typed STRIPS with negative preconditions/effects, equality in
preconditions, and action costs.

Immutable values (frozen dataclasses of tuples), so two models compare equal exactly when
they say the same thing, a state can be a frozenset of atoms, and nothing is changed behind
a reader's back. All names are lower-case (PDDL is case-insensitive).
"""
from dataclasses import dataclass
from typing import Optional, Tuple, Union

OBJECT = "object"
EQUALITY = "="          # the predicate of '(= ?a ?b)' (requirement :equality)


@dataclass(frozen=True)
class Atom:
    predicate: str
    args: Tuple[str, ...] = ()

    def __str__(self):
        return "(%s)" % " ".join((self.predicate,) + self.args)


@dataclass(frozen=True)
class Literal:
    atom: Atom
    positive: bool = True

    @property
    def is_equality(self):
        return self.atom.predicate == EQUALITY

    def __str__(self):
        return str(self.atom) if self.positive else "(not %s)" % self.atom


@dataclass(frozen=True)
class TypedName:
    """A typed object, constant, parameter (name starts with '?') or type (type = its parent)."""
    name: str
    type: str = OBJECT


@dataclass(frozen=True)
class Predicate:
    name: str
    parameters: Tuple[TypedName, ...] = ()

    @property
    def arity(self):
        return len(self.parameters)


@dataclass(frozen=True)
class Function:
    """A numeric fluent declaration such as (total-cost) - number."""
    name: str
    parameters: Tuple[TypedName, ...] = ()
    type: str = "number"


@dataclass(frozen=True)
class Increase:
    """(increase FLUENT AMOUNT): AMOUNT is a number or a fluent term."""
    fluent: Atom
    amount: Union[int, float, Atom]

    def __str__(self):
        return "(increase %s %s)" % (self.fluent, format_number(self.amount))


@dataclass(frozen=True)
class Action:
    name: str
    parameters: Tuple[TypedName, ...]
    precondition: Tuple[Literal, ...]
    effect: Tuple[Literal, ...]
    cost_effects: Tuple[Increase, ...] = ()

    @property
    def add_effects(self):
        return tuple(lit.atom for lit in self.effect if lit.positive)

    @property
    def delete_effects(self):
        return tuple(lit.atom for lit in self.effect if not lit.positive)


@dataclass(frozen=True)
class Domain:
    name: str
    requirements: Tuple[str, ...] = ()
    types: Tuple[TypedName, ...] = ()
    constants: Tuple[TypedName, ...] = ()
    predicates: Tuple[Predicate, ...] = ()
    functions: Tuple[Function, ...] = ()
    actions: Tuple[Action, ...] = ()

    def predicate(self, name):
        for p in self.predicates:
            if p.name == name:
                return p
        return None

    def function(self, name):
        for f in self.functions:
            if f.name == name:
                return f
        return None

    def action(self, name):
        for a in self.actions:
            if a.name == name:
                return a
        return None

    def type_names(self):
        return {OBJECT} | {t.name for t in self.types}

    def supertypes(self, type_name):
        """type_name and all its ancestors up to 'object'."""
        parents = {t.name: t.type for t in self.types}
        chain = [type_name]
        while chain[-1] in parents and parents[chain[-1]] != chain[-1] and chain[-1] != OBJECT:
            if parents[chain[-1]] in chain:  # a cycle; the reader rejects these
                break
            chain.append(parents[chain[-1]])
        if OBJECT not in chain:
            chain.append(OBJECT)
        return chain

    def is_subtype(self, type_name, ancestor):
        return ancestor in self.supertypes(type_name)


@dataclass(frozen=True)
class Metric:
    direction: str          # "minimize" or "maximize"
    expression: Atom        # a fluent, e.g. (total-cost)


@dataclass(frozen=True)
class Problem:
    name: str
    domain_name: str
    objects: Tuple[TypedName, ...] = ()
    init: Tuple[Atom, ...] = ()
    goal: Tuple[Literal, ...] = ()
    numeric_init: Tuple[Tuple[Atom, Union[int, float]], ...] = ()
    metric: Optional[Metric] = None
    requirements: Tuple[str, ...] = ()

    def objects_of_type(self, domain, type_name):
        """Names of the objects (and domain constants) whose type is type_name or a subtype."""
        return [o.name for o in tuple(domain.constants) + tuple(self.objects)
                if domain.is_subtype(o.type, type_name)]

    def object_type(self, name):
        for o in self.objects:
            if o.name == name:
                return o.type
        return None

    def goal_holds(self, state):
        """True when every goal literal holds in the state (a set of atoms)."""
        return all((lit.atom in state) == lit.positive for lit in self.goal)


def format_number(value):
    if isinstance(value, Atom):
        return str(value)
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value)
