"""The planners Decision Support can run, each through its own command line, by the names a
configuration gives (PLANNER_CLASS; PELEA's Java class names are understood too)."""
import dataclasses
import tempfile
import time

from . import fast_downward, metric_ff, portfolio
from .fast_downward import PlannerError, PlannerResult


def _lama(domain_file, problem_file, time_limit, cancel=None):
    return fast_downward.solve(domain_file, problem_file, fast_downward.LAMA_FIRST, time_limit,
                               fast_downward.FAST_DOWNWARD, cancel)


def _symk(domain_file, problem_file, time_limit, cancel=None):
    return fast_downward.solve(domain_file, problem_file, fast_downward.SYMK_BIDIRECTIONAL,
                               time_limit, fast_downward.SYMK, cancel)


def _metric_ff(domain_file, problem_file, time_limit):
    return metric_ff.solve(domain_file, problem_file, time_limit)


def _lama_and_symk(domain_file, problem_file, time_limit):
    """Both cores: LAMA-first's plan, or SymK's optimal one when it is ready in time. Fast
    Downward translates the problem once and both searches start from its SAS+ task (two
    translators at once, on two cores shared with the robots' nodes, made small problems up
    to 1.8x slower). SymK starts only when LAMA-first has not answered within
    portfolio.OTHER_DELAY, and runs at the lowest priority, so that on a busy machine it takes
    only what LAMA-first leaves."""
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="p3dx-portfolio-") as folder:
        ended, task = fast_downward.translate(domain_file, problem_file, folder, time_limit)
        spent = time.monotonic() - start
        if ended is not None:                 # unsolvable, or out of time, already
            return dataclasses.replace(ended, seconds=spent, planner="lama-first")
        lama = lambda d, p, t, cancel: fast_downward.solve(
            d, p, fast_downward.LAMA_FIRST, t, fast_downward.FAST_DOWNWARD, cancel, task=task)
        symk = lambda d, p, t, cancel: fast_downward.solve(
            d, p, fast_downward.SYMK_BIDIRECTIONAL, t, fast_downward.SYMK, cancel, nice=19,
            task=task)
        return portfolio.race(lama, symk, domain_file, problem_file, time_limit - spent,
                              names=("lama-first", "symk"), spent=spent,
                              delay=portfolio.OTHER_DELAY)


PLANNERS = {"lama-first": _lama, "symk": _symk, "metric-ff": _metric_ff,
            "lama-first+symk": _lama_and_symk}
ALIASES = {"portfolio": "lama-first+symk", "fd": "lama-first", "fastdownward": "lama-first", "lama": "lama-first",
           "org.pelea.planners.fd": "lama-first", "optimal": "symk", "ff": "metric-ff",
           "metricff": "metric-ff", "org.pelea.planners.metricff": "metric-ff"}


def planner(name):
    """The solve(domain_file, problem_file, time_limit) function of a planner name."""
    key = name.strip().lower()
    key = ALIASES.get(key, key)
    if key not in PLANNERS:
        raise PlannerError("unknown planner %r (known: %s)" % (name, ", ".join(PLANNERS)))
    return PLANNERS[key]


__all__ = ["PLANNERS", "PlannerError", "PlannerResult", "planner"]
