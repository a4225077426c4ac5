"""The real planner (Fast Downward, installed by tools/setup.sh) on the thesis's experiments:
every plan is checked by replaying it on the PDDL model."""
import os

import pytest

from support import DOMAINS
from pelea.pddl import load_domain, load_problem, validate
from pelea.planners import fast_downward

EXPERIMENTS = [("experiment-1", "sokoban-sequential"), ("experiment-2", "sokoban-twoplayer"),
               ("experiment-3", "sokoban-twoplayer")]


@pytest.mark.parametrize("problem_name,domain_name", EXPERIMENTS)
def test_experiment_plans_reach_the_goal(problem_name, domain_name):
    domain_file = os.path.join(DOMAINS, domain_name + ".pddl")
    problem_file = os.path.join(DOMAINS, problem_name + ".pddl")
    result = fast_downward.solve(domain_file, problem_file, time_limit=120)
    assert result.solved, result.output[-2000:]
    domain = load_domain(domain_file)
    problem = load_problem(problem_file, domain)
    final = validate(domain, problem, result.steps)
    assert problem.goal_holds(final)
    if domain_name == "sokoban-twoplayer":
        assert any(s.action.startswith("push-big") for s in result.steps)


@pytest.mark.parametrize("name", ["lama-first", "portfolio"])
def test_unsolvable_problem_is_reported(tmp_path, name):
    from pelea.planners import planner
    # the stone sits in a corner: no push can move it to the goal
    from pelea.sokoban import grid_to_problem, read_map
    from pelea.pddl import problem_to_pddl
    problem = grid_to_problem(read_map("#####\n#$ .#\n# @ #\n#####"), "stuck",
                              "sokoban-sequential")
    path = tmp_path / "stuck.pddl"
    path.write_text(problem_to_pddl(problem))
    result = planner(name)(os.path.join(DOMAINS, "sokoban-sequential.pddl"), str(path), 60)
    assert result.status == "unsolvable" and result.steps is None


@pytest.mark.parametrize("name", ["lama-first", "portfolio"])
def test_planner_input_error_is_raised(tmp_path, name):
    from pelea.planners import planner
    path = tmp_path / "broken.pddl"
    path.write_text("(define (problem broken) (:domain sokoban-sequential) (:objects x - nothing)"
                    " (:init) (:goal (clear x)))")
    with pytest.raises(fast_downward.PlannerError, match="Fast Downward failed"):
        planner(name)(os.path.join(DOMAINS, "sokoban-sequential.pddl"), str(path), 60)


@pytest.mark.parametrize("problem_name,domain_name", EXPERIMENTS)
def test_symk_finds_optimal_plans_that_reach_the_goal(problem_name, domain_name):
    from pelea.planners import planner
    domain_file = os.path.join(DOMAINS, domain_name + ".pddl")
    problem_file = os.path.join(DOMAINS, problem_name + ".pddl")
    optimal = planner("symk")(domain_file, problem_file, 120)
    satisficing = planner("lama-first")(domain_file, problem_file, 120)
    assert optimal.solved, optimal.output[-2000:]
    domain = load_domain(domain_file)
    problem = load_problem(problem_file, domain)
    assert problem.goal_holds(validate(domain, problem, optimal.steps))
    assert len(optimal.steps) <= len(satisficing.steps)        # never longer than LAMA's


def test_metric_ff_without_a_binary_says_so(monkeypatch):
    from pelea.planners import PlannerError, planner
    monkeypatch.setenv("PATH", "/nonexistent")
    monkeypatch.delenv("P3DX_FF", raising=False)
    with pytest.raises(PlannerError, match="needs an 'ff' binary"):
        planner("org.pelea.planners.MetricFF")("d.pddl", "p.pddl", 10)


@pytest.mark.parametrize("problem_name", ["experiment-2.pddl", "experiment-3.pddl",
                                          "three-robots.pddl"])
def test_the_portfolio_plan_reaches_the_goal_and_is_no_longer_than_lama_firsts(problem_name):
    from pelea.planners import planner
    domain_path = os.path.join(DOMAINS, "sokoban-twoplayer.pddl")
    problem_path = os.path.join(DOMAINS, problem_name)
    lama = planner("lama-first")(domain_path, problem_path, 60)
    both = planner("portfolio")(domain_path, problem_path, 60)
    assert lama.solved and both.solved and both.planner in ("lama-first", "symk")
    assert len(both.steps) <= len(lama.steps)
    domain = load_domain(domain_path)
    validate(domain, load_problem(problem_path, domain), both.steps)


def test_the_portfolio_translates_once_and_both_searches_start_from_that_task(monkeypatch):
    from pelea.planners import planner
    translated, searched = [], []
    real_translate, real_solve = fast_downward.translate, fast_downward.solve

    def translate(*args, **kwargs):
        ended, task = real_translate(*args, **kwargs)
        translated.append(task)
        return ended, task

    def solve(*args, **kwargs):
        searched.append(kwargs.get("task"))
        return real_solve(*args, **kwargs)

    monkeypatch.setattr(fast_downward, "translate", translate)
    monkeypatch.setattr(fast_downward, "solve", solve)
    from pelea.planners import portfolio
    monkeypatch.setattr(portfolio, "OTHER_DELAY", 0.0)      # both searches at once
    domain_path = os.path.join(DOMAINS, "sokoban-twoplayer.pddl")
    problem_path = os.path.join(DOMAINS, "experiment-2.pddl")
    result = planner("portfolio")(domain_path, problem_path, 60)
    assert result.solved
    assert len(translated) == 1 and translated[0].endswith("output.sas")
    assert searched == [translated[0]] * 2
    domain = load_domain(domain_path)
    validate(domain, load_problem(problem_path, domain), result.steps)


def test_a_translated_task_is_solved_by_both_searches(tmp_path):
    domain_path = os.path.join(DOMAINS, "sokoban-twoplayer.pddl")
    problem_path = os.path.join(DOMAINS, "experiment-2.pddl")
    ended, task = fast_downward.translate(domain_path, problem_path, str(tmp_path), 60)
    assert ended is None and os.path.isfile(task)
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    for search, driver in ((fast_downward.LAMA_FIRST, fast_downward.FAST_DOWNWARD),
                           (fast_downward.SYMK_BIDIRECTIONAL, fast_downward.SYMK)):
        result = fast_downward.solve(None, None, search, 60, driver, task=task)
        assert result.solved
        validate(domain, problem, result.steps)


def test_a_problem_lama_first_solves_within_the_delay_never_starts_symk(monkeypatch):
    from pelea.planners import planner, portfolio
    monkeypatch.setattr(portfolio, "OTHER_DELAY", 5.0)      # far more than its search takes
    started = []
    real_solve = fast_downward.solve
    monkeypatch.setattr(fast_downward, "solve", lambda *a, **k: started.append(a[4]) or
                        real_solve(*a, **k))
    result = planner("portfolio")(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"),
                                  os.path.join(DOMAINS, "experiment-2.pddl"), 60)
    assert result.solved and result.planner == "lama-first"
    assert started == [fast_downward.FAST_DOWNWARD]         # SymK's search never ran
