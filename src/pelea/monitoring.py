"""Monitoring's logic, pure (pelea.md 8.2 and 9): the three state comparisons with their
intended semantics, the preconditions they check, and the results file. (Which action runs
when is pelea.partial_order.Schedule.)
"""
import time
from dataclasses import dataclass, field
from typing import List, Optional

from lxml import etree

from .core import OUTCOME_NAMES
from .pddl.plan import ground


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
                   if self.mission_started and self.mission_ended else "")]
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
