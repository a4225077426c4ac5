"""pelea-pddl generate: a map the planner solves, reproducible from its seed."""
from pelea.pddl import load_domain, validate
from pelea.pddl.reader import load_problem_and_domain
from pelea.planners import fast_downward
from pelea.sokoban import SokobanGrid
from support import DOMAINS, pelea_pddl

ARGS = ["generate", "--robots", "2", "--stones", "1", "--big", "1", "--size", "9x8"]


def test_a_generated_map_is_the_same_for_its_seed_and_the_planner_solves_it(tmp_path):
    first = pelea_pddl(*ARGS, "--seed", "11")
    assert first.returncode == 0, first.stderr
    assert first.stdout == pelea_pddl(*ARGS, "--seed", "11").stdout
    other = pelea_pddl(*ARGS, "--seed", "12")
    assert other.returncode == 0 and other.stdout != first.stdout
    assert first.stdout.startswith(";; Generated: 2 robot(s), 1 stone(s), 1 big box(es), 9x8, "
                                   "seed 11")
    # the file checks against the shipped domain, and its map comment is its grid
    path = tmp_path / "gen.pddl"
    path.write_text(first.stdout)
    (tmp_path / "sokoban-twoplayer.pddl").write_text(
        open("%s/sokoban-twoplayer.pddl" % DOMAINS).read())
    domain_path, domain, problem = load_problem_and_domain(str(path))
    grid = SokobanGrid.from_problem(problem, domain)
    assert grid.to_ascii() in "\n".join(l[3:] for l in first.stdout.splitlines()
                                        if l.startswith(";;"))
    assert (len(grid.players), len(grid.stones), len(grid.bigs)) == (2, 1, 1)
    result = fast_downward.solve(domain_path, str(path), time_limit=60)
    assert result.solved
    validate(load_domain(domain_path), problem, result.steps)
    assert "LAMA-first plan of %d actions" % len(result.steps) in first.stdout.replace(
        "\n;; ", " ")


def test_a_spec_no_map_can_meet_is_an_error_not_a_search():
    run = pelea_pddl("generate", "--robots", "1", "--big", "1")
    assert run.returncode == 1
    assert run.stderr.strip() == "error: a big box needs two robots to push it; 1 robot(s) given"
