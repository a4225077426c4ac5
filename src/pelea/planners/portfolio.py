"""Two planners at once, one per core: the answer of the fast one, or the other's shorter
plan when that comes soon enough.

`race(fast, other, ...)` runs both on the same files. The fast planner (LAMA-first) decides
when to answer:
- it finds a plan after t s: the other has until (1 + grace) t to find a shorter one (its
  plan is taken only if it has fewer actions); then the race ends, and a planner still
  running is stopped;
- the other finds a plan first and is optimal (SymK): no plan can be shorter, so the race
  ends at once;
- it proves the problem unsolvable: that is final;
- it finds no plan (time, memory): the other's answer, within the same time limit.
So the race solves whatever the fast planner solves, in its time plus `grace` at most (plus
the cost of sharing the machine), and returns the shorter plan when both finish by then.
With a delay, the other starts only if the fast one has not answered by then.
"""
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

from .fast_downward import PlannerError, PlannerResult

# The bound is LAMA-first's time + 10 %: half of it is the grace, half is left for
# sharing the machine (two processes at once on two cores are each a little slower)
GRACE = 0.05
# s LAMA-first runs alone first: most problems here take it less (then SymK, which could
# not have been faster by much, never starts), and two planners starting at once fight over
# the cores at their dearest moment (the Python start, reading the task)
OTHER_DELAY = 0.5


def race(fast, other, domain_file, problem_file, time_limit, grace=GRACE, other_optimal=True,
         names=("fast", "other"), spent=0.0, delay=0.0):
    """fast, other: solve(domain_file, problem_file, time_limit, cancel) -> PlannerResult.
    spent: s already spent on the problem for both (a shared translation): the fast
    planner's time includes it, for the grace and in the answer. delay: s the fast planner
    runs alone before the other starts (a fast answer by then is the answer)."""
    start = time.monotonic() - spent
    cancel = {name: threading.Event() for name in names}
    pool = ThreadPoolExecutor(2)
    fast_f = pool.submit(fast, domain_file, problem_file, time_limit, cancel[names[0]])
    try:
        if delay > 0:
            done, _ = wait([fast_f], timeout=delay)
            if done and (fast_f.result().solved or fast_f.result().status == "unsolvable"):
                return _answer(fast_f.result(), names[0], start)
        other_f = pool.submit(other, domain_file, problem_file,
                              max(0.0, time_limit - (time.monotonic() - start - spent)),
                              cancel[names[1]])
        wait([fast_f, other_f], return_when=FIRST_COMPLETED)
        if not fast_f.done():                 # the other finished first
            result = _result(other_f)
            if result is not None and result.solved and other_optimal:
                return _answer(result, names[1], start)
        fast_result = fast_f.result()
        if fast_result.solved:
            taken = spent + fast_result.seconds
            wait([other_f], timeout=max(0.0, start + taken * (1 + grace)
                                        - time.monotonic()))
            result = _result(other_f) if other_f.done() else None
            if result is not None and result.solved and \
                    len(result.steps) < len(fast_result.steps):
                return _answer(result, names[1], start)
            return _answer(fast_result, names[0], start)
        if fast_result.status == "unsolvable":
            return _answer(fast_result, names[0], start)
        result = _result(other_f, wait_for_it=True)
        if result is not None and result.solved:
            return _answer(result, names[1], start)
        return _answer(fast_result, names[0], start)
    finally:
        for event in cancel.values():         # whatever still runs is stopped, in the
            event.set()                       # background: the answer does not wait
        pool.shutdown(wait=False)


def _result(future, wait_for_it=False):
    """The other planner's result, or None when it failed on its input (the fast planner's
    verdict on the input is the one that counts)."""
    if not (future.done() or wait_for_it):
        return None
    try:
        return future.result()
    except PlannerError:
        return None


def _answer(result, name, start):
    return PlannerResult(result.status, result.steps, time.monotonic() - start, result.output,
                         planner=name)
