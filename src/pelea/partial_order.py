"""A sequential plan turned into a partial order, and into parallel steps (the thesis's future
work: execute non-conflicting actions of different robots at once).

Computed on the PDDL model: action i must stay before a later action j when
  - i adds something j needs (a causal link), or deletes something j needs absent;
  - j deletes something i needs (a threat to i's precondition), or j adds something i needs
    absent;
  - their effects interfere (one adds what the other deletes), so the end state would differ;
  - they share a robot (each robot does one thing at a time).
Every linearisation of the result is a valid plan with the same final state. Steps: each
action goes one level after the last action it must follow; the actions of a level run
together.
"""
from typing import Dict, List, Set

from .pddl.plan import ground


def robots_of(domain, problem, step):
    """The plan step's arguments that are players."""
    action = domain.action(step.action)
    return {arg for param, arg in zip(action.parameters, step.args)
            if domain.is_subtype(param.type, "player")}


def _needs(g):
    """(atoms that must hold, atoms that must not hold) before a ground action."""
    return ({l.atom for l in g.precondition if l.positive},
            {l.atom for l in g.precondition if not l.positive})


def orderings(domain, problem, steps) -> Dict[int, Set[int]]:
    """{j: {i, ...}}: the earlier actions i that action j must follow."""
    grounded = [ground(domain, problem, s) for s in steps]
    robots = [robots_of(domain, problem, s) for s in steps]
    before: Dict[int, Set[int]] = {j: set() for j in range(len(steps))}
    for j, gj in enumerate(grounded):
        pos_j, neg_j = _needs(gj)
        add_j, del_j = set(gj.add), set(gj.delete)
        for i in range(j):
            gi = grounded[i]
            pos_i, neg_i = _needs(gi)
            add_i, del_i = set(gi.add), set(gi.delete)
            if (add_i & pos_j or del_i & neg_j or del_j & pos_i or add_j & neg_i
                    or add_i & del_j or del_i & add_j or robots[i] & robots[j]):
                before[j].add(i)
    return before


def parallel_steps(domain, problem, steps) -> List[list]:
    """The plan as groups of actions that can run together, in order."""
    return Schedule.partial(domain, problem, steps).levels()


class Schedule:
    """A plan being executed in its partial order: an action may start when every action it
    must follow has finished (orderings keep one action per robot at a time). The sequential
    mode is the chain in which every action follows the one before it."""

    def __init__(self, steps, before):
        self.steps = list(steps)
        self.before = before
        self.started: Set[int] = set()
        self.finished: Set[int] = set()

    @classmethod
    def partial(cls, domain, problem, steps):
        return cls(steps, orderings(domain, problem, steps))

    @classmethod
    def sequential(cls, steps):
        return cls(steps, {j: {j - 1} if j else set() for j in range(len(steps))})

    def levels(self) -> List[list]:
        """The actions as groups that can run together, in order: each action one level
        after the last action it must follow."""
        level: Dict[int, int] = {}
        for j in range(len(self.steps)):
            level[j] = 1 + max((level[i] for i in self.before[j]), default=-1)
        groups: List[list] = [[] for _ in range(1 + max(level.values(), default=-1))]
        for j, step in enumerate(self.steps):
            groups[level[j]].append(step)
        return groups

    def ready(self) -> List[int]:
        """The actions that may start now, in plan order."""
        return [j for j in range(len(self.steps))
                if j not in self.started and self.before[j] <= self.finished]

    def run_from(self, j, continues, limit) -> List[int]:
        """j and the actions that go on from it without a stop (at most limit in all): each
        continuing the one before (continues(a, b): pelea.lowlevel.continues), not started,
        with nothing else to wait for, and every other action that must follow the one
        before it following it too. Nothing in the schedule has to happen in between, so
        one advance may do them all."""
        run = [j]
        while len(run) < limit:
            last = run[-1]
            after = [k for k in range(len(self.steps)) if last in self.before[k]]
            going_on = [k for k in after if continues(self.steps[last], self.steps[k])]
            if not going_on:
                break
            k = going_on[0]
            if (k in self.started or not self.before[k] <= self.finished | set(run)
                    or not all(m == k or self.follows(m, k) for m in after)):
                break
            run.append(k)
        return run

    def follows(self, m, k) -> bool:
        """Whether action m must follow action k, directly or through others."""
        todo, seen = [m], set()
        while todo:
            for i in self.before[todo.pop()]:
                if i == k:
                    return True
                if i > k and i not in seen:        # k's followers come after it in the plan
                    seen.add(i)
                    todo.append(i)
        return False

    def start(self, j):
        self.started.add(j)

    def finish(self, j):
        self.finished.add(j)

    def in_flight(self) -> List[int]:
        return sorted(self.started - self.finished)

    def unfinished(self) -> List[list]:
        """The actions not finished yet, in plan order (a valid order from now on)."""
        return [s for j, s in enumerate(self.steps) if j not in self.finished]

    def successors(self, j) -> List[list]:
        return [s for k, s in enumerate(self.steps) if j in self.before[k]]

    @property
    def done(self):
        return len(self.finished) == len(self.steps)
