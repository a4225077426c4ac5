"""Monitoring's logic, pure (pelea.md 8.2 and 9): the three state comparisons with their
intended semantics, the preconditions they check, and the results file. (Which action runs
when is pelea.partial_order.Schedule.)
"""
import time
from dataclasses import dataclass, field
from typing import List, Optional

from lxml import etree

from . import lowlevel
from .core import OUTCOME_NAMES
from .pddl.plan import ground
from .sokoban import cell_centre, location_name, parse_location


# --- comparisons (the intended semantics, not the LPELEA snapshot's crash) -------------------

def standard(expected, observed, next_preconditions=()):
    """Observed is a subset of expected: nothing unexpected happened (a predicted fact may be
    missing)."""
    return set(observed) <= set(expected)


def strict(expected, observed, next_preconditions=()):
    """Observed equals expected."""
    return set(observed) == set(expected)


def effects(expected, observed, next_preconditions=()):
    """Observed satisfies the next action's preconditions (always true after the last)."""
    return all((lit.atom in observed) == lit.positive for lit in next_preconditions)


COMPARISONS = {"standard": standard, "strict": strict, "effects": effects}


def comparison(name):
    """By short name or by LPELEA's class name (...StandardPDDLComparison)."""
    key = name.rsplit(".", 1)[-1].lower().replace("pddlcomparison", "")
    if key not in COMPARISONS:
        raise ValueError("unknown comparison %r (standard, strict, effects)" % name)
    return COMPARISONS[key]


def preconditions(domain, problem, group):
    return tuple(lit for s in group for lit in ground(domain, problem, s).precondition)


@dataclass
class RunRecord:
    """One run's figures, written as LPELEA's results XML (pelea.md section 11)."""
    name: str
    domain: str
    problem: str
    started: float = field(default_factory=time.time)
    executed_actions: int = 0
    pushes: int = 0
    planning_episodes: List[dict] = field(default_factory=list)
    low_level_moves: int = 0
    result: Optional[int] = None
    message: str = ""
    # the mission proper: from START (every node up) to the goals (or the home cell) reached
    mission_started: Optional[float] = None
    mission_ended: Optional[float] = None
    mission_bound: Optional[float] = None     # s: the executed schedule's physical limit
    # s: the longest a robot's report took from the end of its move to Monitoring (issue 15's
    # "the nodes keep up"); None when no report said when its move ended
    report_lag_max: Optional[float] = None
    restarts: int = 0          # nodes restarted during the run (pelea-launch's supervision)

    def report_lag(self, seconds):
        self.report_lag_max = max(seconds, self.report_lag_max or 0.0)

    def to_xml(self):
        root = etree.Element("EXPERIMENTS")
        e = etree.SubElement(root, "EXPERIMENT")
        total = time.time() - self.started
        values = [("NAME", self.name), ("DATE", time.strftime("%Y-%m-%d %H:%M:%S",
                                                             time.localtime(self.started))),
                  ("DOMAIN", self.domain), ("PROBLEM", self.problem),
                  ("EXECUTEDACTIONS", self.executed_actions), ("PUSHES", self.pushes),
                  ("REPLANING", max(0, len(self.planning_episodes) - 1)),
                  ("LOWLEVELMOVES", self.low_level_moves),
                  ("RESULT", self.result), ("RESULTNAME", OUTCOME_NAMES.get(self.result, "")),
                  ("MESSAGE", self.message),
                  ("FIRSTPLANNINGTIME", self.planning_episodes[0]["time"]
                   if self.planning_episodes else ""),
                  ("TOTALTIME", "%.3f" % total),
                  ("MISSIONTIME", "%.3f" % (self.mission_ended - self.mission_started)
                   if self.mission_started and self.mission_ended else ""),
                  ("MISSIONBOUND", "%.3f" % self.mission_bound
                   if self.mission_bound is not None else ""),
                  ("REPORTLAGMAX", "%.3f" % self.report_lag_max
                   if self.report_lag_max is not None else ""),
                  ("RESTARTS", self.restarts)]
        for key, value in values:
            etree.SubElement(e, key).text = str(value)
        episodes = etree.SubElement(e, "EPISODES")
        for ep in self.planning_episodes:
            x = etree.SubElement(episodes, "EPISODE", TYPE=ep["type"])
            for k, v in ep.items():
                if k != "type":
                    etree.SubElement(x, k.upper()).text = str(v)
        etree.SubElement(e, "SEQUENCE").text = ";".join("%.3f" % ep["time"]
                                                         for ep in self.planning_episodes)
        return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def read_results(path):
    """{tag: text} of a results file's experiment (RunRecord.to_xml)."""
    e = etree.parse(str(path)).getroot().find("EXPERIMENT")
    return {child.tag: child.text for child in e if isinstance(child.tag, str)}


# --- the run's phases ------------------------------------------------------------------------

# Monitoring's run goes through these named phases (each record of the journal says in
# which it was written): sensing (the first reports), planning, dispatching (starting the
# actions that may start), judging (a robot's report against the expectation), replanning
# (from the observed state), homing (replanning to bring a robot with a low battery home),
# finishing (the goals hold: every robot gets "finish").
PHASES = ("sensing", "planning", "dispatching", "judging", "replanning", "homing", "finishing")


@dataclass
class Run:
    """What Monitoring's run carries from phase to phase."""
    state: frozenset = frozenset()       # the observed high-level state
    target: object = None                # the problem pursued (the mission, or going home)
    schedule: object = None              # the plan under way (partial_order.Schedule)
    plan_kind: object = None             # the next planning's message kind
    jobs: list = field(default_factory=list)     # Jobs under way
    why: Optional[str] = None            # the reason for the next replan
    replans: int = 0


# --- a job: what Monitoring dispatched and judges as one -----------------------------------

@dataclass
class Job:
    """One high-level action under way, or a run of them done in one advance
    (Schedule.run_from): its low-level groups, sent one after another."""
    indices: list               # the schedule's actions, in order
    steps: list
    actions: list               # the steps grounded: their preconditions and effects
    groups: list
    cursor: int = 0
    waiting: set = field(default_factory=set)       # Executions whose report is due
    requests: dict = field(default_factory=dict)    # Execution -> the request it answers
    reports: dict = field(default_factory=dict)
    halted: bool = False        # a link went down while it was under way: its robots stopped
    recentred: bool = False     # after the halt, its robots went onto the grid again

    @property
    def names(self):
        """'action 4' or 'actions 4-6' (numbered from 1, as the log does)."""
        first, last = self.indices[0] + 1, self.indices[-1] + 1
        return "action %d" % first if first == last else "actions %d-%d" % (first, last)

    def unfinished_turns(self, headings):
        """The robots of the group at the cursor whose turn did not end facing their
        action's way, given the headings observed now (robot -> direction). A turn cut off
        (its Controller or Execution restarted mid-turn, which then reports where the robot
        stands) is not a failure in its report, and headings are not in the PDDL state: this
        is the only place it shows."""
        ways = dict(lowlevel.actors(self.steps[0]))
        return [a["robot"] for a in self.groups[self.cursor]
                if a["kind"] == "turn" and headings.get(a["robot"]) != ways.get(a["robot"])]

    def applicable(self, state):
        """The facts the run needs and that do not hold, in order, from state ([]: it can
        run)."""
        for action in self.actions:
            if not action.applicable(state):
                return action.unsatisfied(state)
            state = action.apply(state)
        return []

    def expected(self, state):
        for action in self.actions:
            state = action.apply(state)
        return state

    def failed_action(self, state, observed):
        """Of a job that did not go as expected from state: its first action whose added
        facts are not all in the observed state (the robot got no further)."""
        for action in self.actions:
            after = action.apply(state)
            if not (set(after) - set(state)) <= set(observed):
                return action
            state = after
        return self.actions[-1]


# --- failed actions: never a third time the same way -----------------------------------------

@dataclass
class Hold:
    """A cell held blocked: an action that needed it clear failed twice the same way."""
    cell_fact: object            # the (clear CELL) atom withheld from the states
    action: str                  # the action that failed, as the plan wrote it
    reasons: tuple               # how it failed (Failures)
    movers: dict                 # object -> its (at ...) facts when the hold began

    @property
    def why(self):
        return "; ".join(map(str, self.reasons))


@dataclass(frozen=True, order=True)
class Failure:
    """Why an action failed: a robot's report (robot, and the Controller's reason code, e.g.
    "stalled": docs/bridge-protocol.md), or Monitoring's own finding (robot "", the text)."""
    robot: str
    code: str

    def __str__(self):
        return "%s %s" % (self.robot, self.code) if self.robot else self.code


class FailureMemory:
    """What failed how. An action that fails a second time the same way (the same action, the
    same failure reasons, e.g. 'player-01 stalled': a push into a box that does not move) is
    not tried a third time unchanged: every cell it needed clear, e.g. the cell its box was to
    enter, is held blocked (its clear fact withheld from the observed states, so the planner
    goes another way), until one of the action's non-robot objects (its box) has moved, or
    something is seen in the cell (or Monitoring, finding no plan, takes a second look:
    release). A robot that failed for want of sensor readings or motors says nothing about
    the way, and those failures hold nothing (NOT_ABOUT_THE_WAY)."""

    REPEATS = 2
    # failure reasons that say nothing about the way (the robot had no sensor readings, or
    # its motors were off): however often they repeat, they hold no cell
    NOT_ABOUT_THE_WAY = ("no_sensors", "motors_off", "halted", "turn_unfinished")

    def __init__(self, robots=()):
        self.robots = set(robots)
        self.counts = {}
        self.holds: List[Hold] = []

    @staticmethod
    def _positions(state, objects):
        return {o: frozenset(a for a in state if a.predicate in ("at", "big-at") and
                             a.args[0] == o) for o in objects}

    def failed(self, action, reasons, state):
        """An action (GroundAction) failed for reasons (Failures) and the world is now state.
        Returns the holds this begins (a list, usually empty)."""
        if reasons and all(r.code in self.NOT_ABOUT_THE_WAY for r in reasons):
            return []
        key = (str(action.step), tuple(sorted(reasons)))
        self.counts[key] = self.counts.get(key, 0) + 1
        if self.counts[key] < self.REPEATS:
            return []
        movers = [o for o in action.step.args if o not in self.robots]
        positions = self._positions(state, movers)
        movers = {o: p for o, p in positions.items() if p}        # objects with a place: boxes
        new = []
        for lit in action.precondition:
            if lit.positive and lit.atom.predicate == "clear" and \
                    all(h.cell_fact != lit.atom for h in self.holds):
                hold = Hold(lit.atom, str(action.step), key[1], movers)
                self.holds.append(hold)
                new.append(hold)
        return new

    def release(self, which):
        """Drop the holds for which which(hold) is true; returns them."""
        released = [h for h in self.holds if which(h)]
        self.holds = [h for h in self.holds if h not in released]
        return released

    def apply(self, state):
        """state without the clear facts of the cells held, once the holds that no longer
        apply are dropped: (state, the holds dropped)."""
        dropped = []
        for hold in list(self.holds):
            moved = self._positions(state, hold.movers) != hold.movers
            cell = hold.cell_fact.args[0]
            seen = any(a.predicate in ("at", "big-at") and a.args[-1] == cell for a in state)
            if moved or seen:
                self.holds.remove(hold)
                dropped.append(hold)
        held = {h.cell_fact for h in self.holds}
        return frozenset(a for a in state if a not in held), dropped


# --- a state with no plan: what in it the model did not predict ------------------------------

def unexplained_obstacles(grid, state):
    """The floor cells that state holds not clear with nothing in them (names, sorted): what
    only the sonar, or a hold, put in an observed state."""
    taken = {a.args[-1] for a in state if a.predicate in ("at", "big-at")}
    clear = {a.args[0] for a in state if a.predicate == "clear"}
    return sorted(n for n in map(location_name, grid.floor) if n not in taken | clear)


def position_differences(predicted, observed):
    """[(object, observed cells, predicted cells)] for every robot or box that the observed
    state puts elsewhere than the prediction did (cells as sorted tuples of names)."""
    def places(state):
        out = {}
        for a in state:
            if a.predicate in ("at", "big-at"):
                out.setdefault(a.args[0], []).append(a.args[-1])
        return {o: tuple(sorted(cells)) for o, cells in out.items()}
    seen, wanted = places(observed), places(predicted)
    return [(o, seen.get(o, ()), wanted[o]) for o in sorted(wanted) if seen.get(o, ()) != wanted[o]]


def moved_boxes(jobs, boxes):
    """The boxes (of the names boxes) that the jobs' actions push."""
    return {o for job in jobs for step in job.steps for o in step.args if o in boxes}


def box_centres(state, boxes, cell=0.5):
    """The map-frame centres (m) of the cells that hold a box in state (its at / big-at
    facts); boxes: the names of the stones and big boxes. An advance's sonar guard leaves
    out their echoes: boxes beside the way are no obstacle in it."""
    return sorted(cell_centre(parse_location(a.args[1]), cell) for a in state
                  if a.predicate in ("at", "big-at") and a.args[0] in boxes)
