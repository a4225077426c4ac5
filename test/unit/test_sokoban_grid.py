"""The Sokoban grid view: built from PDDL facts, printed as the IPC files print their maps."""
import glob
import os

import pytest

from support import DOMAINS
from pelea.pddl import Atom, load_domain, load_problem, parse_problem, problem_to_pddl
from pelea.sokoban import (GridError, SokobanGrid, grid_to_problem, location_name, map_comment,
                           parse_location, read_map)


def comment_lines(path):
    with open(path) as f:
        return [line[2:].rstrip()[1:] if line.startswith(";; ") else line[2:].rstrip()
                for line in f if line.startswith(";;")]


def contains_block(lines, block):
    block = block.splitlines()
    return any(lines[i:i + len(block)] == block for i in range(len(lines)))


def test_ipc_maps_are_rebuilt_from_the_facts(ipc_dir):
    """Each IPC instance's comment holds its map; the grid built from the facts alone prints it."""
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    for path in sorted(glob.glob(os.path.join(ipc_dir, "instance-*.pddl"))):
        grid = SokobanGrid.from_problem(load_problem(path, domain), domain)
        assert contains_block(comment_lines(path), grid.to_ascii()), path


def test_ipc_instance_1_grid(ipc_dir):
    domain = load_domain(os.path.join(ipc_dir, "domain.pddl"))
    grid = SokobanGrid.from_problem(load_problem(os.path.join(ipc_dir, "instance-1.pddl"),
                                                 domain), domain)
    assert (grid.columns, grid.rows) == (7, 7)
    assert grid.player_cells() == {"player-01": (6, 3)}
    assert grid.stone_cells() == {"stone-01": (4, 3), "stone-02": (5, 3)}
    assert grid.goals == {(3, 6), (5, 6)}
    assert (1, 1) in grid.walls and (2, 1) in grid.floor
    assert grid.occupant((4, 3)) == "stone-01" and grid.occupant((2, 2)) is None


@pytest.mark.parametrize("name", ["experiment-1", "experiment-2", "experiment-3"])
def test_experiment_files_carry_their_map(name):
    path = os.path.join(DOMAINS, name + ".pddl")
    problem = load_problem(path)
    domain = load_domain(os.path.join(DOMAINS, problem.domain_name + ".pddl"))
    grid = SokobanGrid.from_problem(load_problem(path, domain), domain)
    assert contains_block(comment_lines(path), grid.to_ascii())


def test_experiments_match_the_thesis_descriptions():
    twoplayer = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    sequential = load_domain(os.path.join(DOMAINS, "sokoban-sequential.pddl"))
    grid1 = SokobanGrid.from_problem(
        load_problem(os.path.join(DOMAINS, "experiment-1.pddl"), sequential), sequential)
    (start,) = grid1.player_cells().values()
    # one robot; the goals lie straight below its start cell, one per stone
    assert grid1.goals == {(start[0], start[1] + 1), (start[0], start[1] + 2)}
    assert len(grid1.stones) == 2 and not grid1.bigs
    grid2 = SokobanGrid.from_problem(
        load_problem(os.path.join(DOMAINS, "experiment-2.pddl"), twoplayer), twoplayer)
    assert len(grid2.players) == 2 and len(grid2.bigs) == 1 and not grid2.stones
    grid3 = SokobanGrid.from_problem(
        load_problem(os.path.join(DOMAINS, "experiment-3.pddl"), twoplayer), twoplayer)
    players = grid3.player_cells()
    locked = players["player-02"]
    free_neighbours = [c for c in ((locked[0] + 1, locked[1]), (locked[0] - 1, locked[1]),
                                   (locked[0], locked[1] + 1), (locked[0], locked[1] - 1))
                       if c in grid3.floor]
    # player-02's only way out is a stone's cell, and the cell beyond it is a wall
    assert len(free_neighbours) == 1 and grid3.occupant(free_neighbours[0]).startswith("stone")
    beyond = (2 * free_neighbours[0][0] - locked[0], 2 * free_neighbours[0][1] - locked[1])
    assert beyond in grid3.walls
    assert len(grid3.bigs) == 1 and len(grid3.stones) == 2
    assert len(grid3.goals) == 4  # two stones, two big-box cells


MAP = """\
########
#@ $ . #
#  BB  #
#@ ..  #
########"""


def test_map_to_problem_and_back():
    grid = read_map(MAP)
    assert grid.player_cells() == {"player-01": (2, 2), "player-02": (2, 4)}
    assert grid.big_cells() == {"big-01": ((4, 3), (5, 3))}
    problem = grid_to_problem(grid, "t", "sokoban-twoplayer")
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    reread = parse_problem(problem_to_pddl(problem, map_comment(grid, "t")), "t.pddl", domain)
    assert reread == problem
    assert SokobanGrid.from_problem(reread, domain) == grid
    assert SokobanGrid.from_problem(reread, domain).to_ascii() == MAP
    assert Atom("move-dir", ("pos-2-2", "pos-3-2", "dir-right")) in problem.init
    assert Atom("move-dir", ("pos-2-2", "pos-2-3", "dir-down")) in problem.init
    assert Atom("clear", ("pos-4-3",)) not in problem.init
    assert [str(g) for g in problem.goal] == ["(at-goal stone-01)", "(big-at-goal big-01)"]


def test_vertical_big_box_and_signs_on_goals():
    grid = read_map("#####\n#X+ #\n#X* #\n#####")
    assert grid.big_cells() == {"big-01": ((2, 2), (2, 3))}
    assert grid.goals == {(2, 2), (2, 3), (3, 2), (3, 3)}
    assert grid.to_ascii() == "#####\n#X+ #\n#X* #\n#####"


def test_location_names():
    assert parse_location("pos-12-3") == (12, 3)
    assert location_name((12, 3)) == "pos-12-3"
    with pytest.raises(GridError, match="not named pos-COLUMN-ROW"):
        parse_location("cell-1")


@pytest.mark.parametrize("text,words", [
    ("####\n#@?#\n####", "line 2 column 3: unknown sign '?'"),
    ("#####\n#@B #\n#####", "big box cell with no partner"),
    ("", "empty map"),
])
def test_bad_maps(text, words):
    with pytest.raises(GridError, match=words.replace("?", r"\?")):
        read_map(text)


def _grid_of(extra_init, drop=()):
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    problem = grid_to_problem(read_map("#####\n#@$ #\n#####"), "t", "sokoban-twoplayer")
    init = tuple(a for a in problem.init if str(a) not in drop) + tuple(extra_init)
    bad = parse_problem(problem_to_pddl(problem).replace(
        "(:init", "(:init\n    " + "\n    ".join(str(a) for a in extra_init)), "t", domain)
    assert set(bad.init) >= set(init)
    return SokobanGrid.from_problem(bad, domain)


@pytest.mark.parametrize("facts,words", [
    ([Atom("move-dir", ("pos-2-2", "pos-4-2", "dir-right"))], "contradicts the grid"),
    ([Atom("move-dir", ("pos-2-2", "pos-3-2", "dir-up"))], "contradicts the grid"),
    ([Atom("clear", ("pos-3-2",))], "is 'clear' but holds 'stone-01'"),
    ([Atom("at", ("stone-01", "pos-4-2"))], "'stone-01' is at two places"),
])
def test_inconsistent_facts_are_named(facts, words):
    with pytest.raises(GridError, match=words):
        _grid_of(facts)
