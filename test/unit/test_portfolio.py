"""The planner race (pelea.planners.portfolio) with stand-in planners whose finishing the test
controls: which answer wins, and that the loser is stopped."""
import os
import threading
import time

import pytest

from pelea.planners.fast_downward import PlannerError, PlannerResult
from pelea.planners.portfolio import race


class FakePlanner:
    """Answers `status` with a plan of `length` steps once `go` is set (or at once), or
    'cancelled' when the race cancels it first; records whether it was cancelled."""

    def __init__(self, status="solved", length=5, seconds=None, go=None, error=None):
        self.status, self.length, self.seconds, self.error = status, length, seconds, error
        self.go = go or threading.Event()
        if go is None:
            self.go.set()
        self.cancelled = threading.Event()
        self.started = False

    def __call__(self, domain_file, problem_file, time_limit, cancel):
        self.started = True
        start = time.monotonic()
        while not self.go.wait(0.01):
            if cancel.is_set():
                self.cancelled.set()
                return PlannerResult("cancelled", None, time.monotonic() - start, "")
        if self.error:
            raise PlannerError(self.error)
        steps = ["step-%d" % i for i in range(self.length)] if self.status == "solved" else None
        return PlannerResult(self.status, steps, self.seconds if self.seconds is not None
                             else time.monotonic() - start, "")


def run(fast, other, **kwargs):
    return race(fast, other, "d.pddl", "p.pddl", 60, names=("fast", "other"), **kwargs)


def test_the_fast_plan_is_the_answer_when_the_other_is_not_ready_and_the_other_is_stopped():
    fast, other = FakePlanner(length=9), FakePlanner(go=threading.Event())
    result = run(fast, other)
    assert result.planner == "fast" and len(result.steps) == 9
    assert other.cancelled.wait(5)


def test_an_optimal_plan_that_comes_first_ends_the_race_at_once():
    fast, other = FakePlanner(go=threading.Event()), FakePlanner(length=4)
    result = run(fast, other)
    assert result.planner == "other" and len(result.steps) == 4
    assert fast.cancelled.wait(5)


def test_a_shorter_plan_within_the_grace_is_taken_a_longer_one_is_not():
    # the fast planner says it took 10 s: the other has 10 s more with grace 1.0
    go = threading.Event()
    fast, other = FakePlanner(length=9, seconds=10.0, go=go), FakePlanner(length=6, go=go)
    go.set()
    assert run(fast, other, grace=1.0, other_optimal=False).planner == "other"
    fast, other = FakePlanner(length=9, seconds=10.0), FakePlanner(length=12)
    result = run(fast, other, grace=1.0, other_optimal=False)
    assert result.planner == "fast" and len(result.steps) == 9


def test_the_grace_and_the_answers_time_count_the_time_spent_before_the_race():
    # a shared translation took `spent` s: the fast planner's time is that plus its search,
    # so the other's window is 5 % of both (here 0.5 s: the other's plan, 0.2 s in, is
    # taken), and the answer's time includes it
    go = threading.Event()
    threading.Timer(0.2, go.set).start()
    fast, other = FakePlanner(length=9, seconds=0.0), FakePlanner(length=6, go=go)
    result = run(fast, other, other_optimal=False, spent=10.0)
    assert result.planner == "other" and 10.1 < result.seconds < 10.5
    go = threading.Event()
    threading.Timer(0.2, go.set).start()
    fast, other = FakePlanner(length=9, seconds=0.0), FakePlanner(length=6, go=go)
    result = run(fast, other, other_optimal=False)
    assert result.planner == "fast" and result.seconds < 0.2


def test_with_a_delay_a_fast_answer_comes_before_the_other_ever_starts():
    fast, other = FakePlanner(length=9), FakePlanner(length=4)
    result = run(fast, other, delay=5.0)
    assert result.planner == "fast" and result.seconds < 1.0 and not other.started


def test_with_a_delay_the_other_starts_when_the_fast_one_is_slow():
    go = threading.Event()
    fast, other = FakePlanner(length=9, go=go), FakePlanner(length=4)
    threading.Timer(2.0, go.set).start()
    result = run(fast, other, delay=0.2)
    assert result.planner == "other" and len(result.steps) == 4      # optimal, first
    assert 0.2 <= result.seconds < 1.5 and fast.cancelled.wait(5)


def test_when_the_fast_planner_finds_no_plan_the_others_plan_is_the_answer():
    go = threading.Event()
    fast, other = FakePlanner(status="timeout"), FakePlanner(length=7, go=go)
    threading.Timer(0.2, go.set).start()
    result = run(fast, other)
    assert result.planner == "other" and result.solved and len(result.steps) == 7


def test_a_proof_of_unsolvability_is_final():
    fast, other = FakePlanner(status="unsolvable"), FakePlanner(go=threading.Event())
    result = run(fast, other)
    assert result.status == "unsolvable" and result.planner == "fast"
    assert other.cancelled.wait(5)


def test_an_input_error_of_the_fast_planner_is_raised_and_the_other_stopped():
    fast, other = FakePlanner(error="bad input"), FakePlanner(go=threading.Event())
    with pytest.raises(PlannerError, match="bad input"):
        run(fast, other)
    assert other.cancelled.wait(5)


def test_an_input_error_of_the_other_planner_does_not_spoil_the_fast_answer():
    fast, other = FakePlanner(length=3), FakePlanner(error="cannot parse")
    result = run(fast, other, other_optimal=True)
    assert result.planner == "fast" and len(result.steps) == 3


@pytest.mark.parametrize("how", ["time limit", "cancel"])
def test_a_stopped_planner_run_leaves_no_process_of_its_group(how, tmp_path):
    from pelea.planners.fast_downward import run_group
    cancel = threading.Event()
    if how == "cancel":
        threading.Timer(0.3, cancel.set).start()
    # a driver with a child, like fast-downward.py and its search: both must go
    start = time.monotonic()
    code, out = run_group(["sh", "-c", "echo $$; sleep 30 & wait"], str(tmp_path),
                          0.3 if how == "time limit" else 60, cancel)
    assert code is None and time.monotonic() - start < 5
    group = int(out.split()[0])
    deadline = time.monotonic() + 5            # a killed process is gone once init reaps it
    while live_members(group) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert live_members(group) == []


def live_members(group):
    """The pids of the processes of a process group that are not zombies."""
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/stat" % pid) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != "Z":
            pids.append(int(pid))
    return pids


def test_a_nice_planner_run_runs_at_that_niceness(tmp_path):
    from pelea.planners.fast_downward import run_group
    code, out = run_group(["sh", "-c", "cat /proc/self/stat"], str(tmp_path), 10, nice=19)
    niceness = int(out.rsplit(")", 1)[1].split()[16])       # field 19 of stat
    assert code == 0 and niceness == min(19, os.nice(0) + 19)
