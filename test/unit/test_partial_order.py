"""Sequential plans as parallel steps: fewer steps, and every step's actions can run together
(any order of a step gives the same valid result)."""
import itertools
import os

import pytest

from pelea.partial_order import Schedule, orderings, parallel_steps
from pelea.pddl import load_domain, load_problem, parse_plan, validate
from pelea.pddl.plan import replay
from support import DOMAINS

PLAN_2 = """(move player-02 pos-8-2 pos-7-2 dir-left)
(move player-02 pos-7-2 pos-6-2 dir-left)
(move player-01 pos-2-2 pos-3-2 dir-right)
(move player-02 pos-6-2 pos-6-3 dir-down)
(move player-01 pos-3-2 pos-4-2 dir-right)
(move player-02 pos-6-3 pos-5-3 dir-left)
(move player-01 pos-4-2 pos-4-3 dir-down)
(push-big-to-nongoal player-01 player-02 big-01 pos-4-3 pos-5-3 pos-4-4 pos-5-4 pos-4-5 pos-5-5 dir-down dir-right)
(push-big-to-goal player-01 player-02 big-01 pos-4-4 pos-5-4 pos-4-5 pos-5-5 pos-4-6 pos-5-6 dir-down dir-right)
"""


@pytest.fixture
def experiment_2():
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    return domain, load_problem(os.path.join(DOMAINS, "experiment-2.pddl"), domain)


def test_two_robots_walk_at_the_same_time_and_push_together(experiment_2):
    domain, problem = experiment_2
    steps = parse_plan(PLAN_2)
    groups = parallel_steps(domain, problem, steps)
    assert len(groups) == 6 < len(steps)           # the walks overlap; the pushes do not
    assert [len(g) for g in groups] == [2, 2, 2, 1, 1, 1]
    assert groups[-1][0].action == "push-big-to-goal"
    for g in groups:                                # one action per robot in a step
        robots = [a for s in g for a in s.args if a.startswith("player")]
        assert len(robots) == len(set(robots))


def test_every_linearisation_of_the_steps_is_a_valid_plan(experiment_2):
    domain, problem = experiment_2
    groups = parallel_steps(domain, problem, parse_plan(PLAN_2))
    finals = set()
    for order in itertools.product(*[list(itertools.permutations(g)) for g in groups]):
        plan = [s for g in order for s in g]
        finals.add(validate(domain, problem, plan))
    assert len(finals) == 1


def test_a_step_needs_what_an_earlier_one_gives(experiment_2):
    domain, problem = experiment_2
    steps = parse_plan(PLAN_2)
    before = orderings(domain, problem, steps)
    assert 0 in before[1]           # player-02's second move needs its first
    assert 6 in before[7] and 5 in before[7]        # the push needs both robots in place
    assert 2 not in before[1]       # the two robots' first moves are independent


def test_three_robots():
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    problem = load_problem(os.path.join(DOMAINS, "three-robots.pddl"), domain)
    from pelea.planners import planner
    result = planner("lama-first")(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"),
                                   os.path.join(DOMAINS, "three-robots.pddl"), 60)
    groups = parallel_steps(domain, problem, result.steps)
    assert len(groups) < len(result.steps)
    state = frozenset(problem.init)
    for g in groups:                # each step from the same state: no action needs another
        for s in g:
            replay(domain, problem, [s], state)
        state = replay(domain, problem, g, state)[-1]
    assert problem.goal_holds(state)


def test_a_schedule_starts_each_action_when_its_predecessors_finished(experiment_2):
    domain, problem = experiment_2
    steps = parse_plan(PLAN_2)
    schedule = Schedule.partial(domain, problem, steps)
    finished_order = []
    while not schedule.done:
        ready = schedule.ready()
        assert ready or schedule.in_flight(), "nothing runs although actions remain"
        for j in ready:
            assert schedule.before[j] <= set(finished_order)
            schedule.start(j)
        # finish the in-flight actions one by one, newest first (any order must do)
        j = schedule.in_flight()[-1]
        schedule.finish(j)
        finished_order.append(j)
    replay(domain, problem, [steps[j] for j in finished_order])     # a valid plan
    assert finished_order != sorted(finished_order)     # and not just the plan's own order


def test_the_sequential_schedule_is_one_action_at_a_time(experiment_2):
    domain, problem = experiment_2
    schedule = Schedule.sequential(parse_plan(PLAN_2))
    for j in range(len(schedule.steps)):
        assert schedule.ready() == [j]
        schedule.start(j)
        assert schedule.ready() == []
        schedule.finish(j)
    assert schedule.done


def test_a_robots_run_goes_on_only_while_nothing_has_to_happen_in_between(experiment_2):
    from pelea.lowlevel import continues
    domain, problem = experiment_2
    steps = parse_plan(PLAN_2)
    partial = Schedule.partial(domain, problem, steps)
    runs = [partial.run_from(j, continues, 4) for j in range(len(steps))]
    # player-02's two moves left, and player-01's two moves right (its action 3 in between
    # is player-02's and need not wait), each one advance
    assert runs[0] == [0, 1] and runs[2] == [2, 4]
    assert all(run == [j] for j, run in enumerate(runs) if j not in (0, 2))
    assert partial.run_from(0, continues, 1) == [0]                 # MAX_RUN 1: the thesis's
    sequential = Schedule.sequential(steps)
    # one action at a time: player-01's move 3 comes between its moves 2 and 4
    assert sequential.run_from(2, continues, 4) == [2]
    assert sequential.run_from(0, continues, 4) == [0, 1]
    # an action that waits for one of the run's actions (and not for the run's end) ends it
    cut = Schedule(steps, {**partial.before, 3: {0}})              # 3 after 0, not after 1
    assert cut.run_from(0, continues, 4) == [0]
    partial.start(4)
    assert partial.run_from(2, continues, 4) == [2]                 # already under way


def test_follows_is_transitive(experiment_2):
    domain, problem = experiment_2
    schedule = Schedule(parse_plan(PLAN_2)[:3], {0: set(), 1: {0}, 2: {1}})
    assert schedule.follows(2, 0) and schedule.follows(2, 1) and not schedule.follows(0, 2)
