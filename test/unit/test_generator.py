"""The map generator (pelea.generator): reproducible from its seed, and every map it draws
is a well-formed, non-trivial Sokoban map of the asked size and contents."""
import pytest

from pelea.generator import GeneratorError, MapSpec, candidates, connected, generate
from pelea.sokoban import read_map

SPECS = [MapSpec(1, 2, 0, 8, 7), MapSpec(2, 1, 1, 9, 8), MapSpec(3, 2, 1, 10, 8),
         MapSpec(6, 3, 2, 12, 10), MapSpec(4, 0, 2, 10, 9, walls=0.0)]


def maps(spec, seed, count):
    found = []
    for _, grid in candidates(spec, seed):
        if grid is not None:
            found.append(grid)
        if len(found) == count:
            return found


@pytest.mark.parametrize("spec", SPECS, ids=MapSpec.describe)
def test_the_same_seed_draws_the_same_maps_and_another_seed_others(spec):
    first = [g.to_ascii() for g in maps(spec, 7, 5)]
    assert first == [g.to_ascii() for g in maps(spec, 7, 5)]
    assert first != [g.to_ascii() for g in maps(spec, 8, 5)]
    assert len(set(first)) == 5


@pytest.mark.parametrize("spec", SPECS, ids=MapSpec.describe)
def test_every_map_has_what_was_asked_and_every_box_must_move(spec):
    for seed in range(4):
        for grid in maps(spec, seed, 5):
            assert (grid.columns, grid.rows) == (spec.columns, spec.rows)
            assert (len(grid.players), len(grid.stones), len(grid.bigs)) == (
                spec.robots, spec.stones, spec.bigs)
            assert len(grid.goals) == spec.stones + 2 * spec.bigs
            border = {(c, r) for c in range(1, spec.columns + 1) for r in range(1, spec.rows + 1)
                      if c in (1, spec.columns) or r in (1, spec.rows)}
            assert border <= grid.walls
            assert connected(grid.floor)
            box_cells = [c for _, c in grid.stones] + [c for _, cs in grid.bigs for c in cs]
            assert not set(box_cells) & grid.goals          # nothing starts solved
            assert read_map(grid.to_ascii()) == grid        # the map reads back as drawn
            inner = (spec.columns - 2) * (spec.rows - 2)
            assert len(grid.floor) == inner - int(spec.walls * inner)


def test_generate_keeps_the_first_candidate_the_check_accepts():
    spec = SPECS[1]
    seen = []

    def third(grid):
        seen.append(grid.to_ascii())
        return len(seen) == 3, "refused %d" % len(seen)

    grid, draw, note = generate(spec, 2, third)
    assert grid.to_ascii() == seen[2] == maps(spec, 2, 3)[2].to_ascii()
    assert note == "refused 3" and draw >= 3


def test_a_seed_whose_candidates_are_all_refused_says_so():
    with pytest.raises(GeneratorError, match=r"from seed 4: 5 candidate\(s\) refused \(no plan\)"):
        generate(SPECS[0], 4, lambda grid: (False, "no plan"), tries=5)


@pytest.mark.parametrize("spec, message", [
    (MapSpec(0, 1, 0, 8, 7), "at least 1 robot"),
    (MapSpec(1, 0, 0, 8, 7), "at least one box"),
    (MapSpec(1, 0, 1, 8, 7), "a big box needs two robots"),
    (MapSpec(1, 1, 0, 4, 9), "at least 5x5"),
    (MapSpec(3, 2, 0, 5, 5), r"size 5x5 has 8 inner floor cells .* need at least 9"),
    (MapSpec(1, 1, 0, 8, 7, walls=0.6), r"walls 0.60"),
])
def test_a_spec_no_map_can_meet_is_refused_by_name(spec, message):
    with pytest.raises(GeneratorError, match=message):
        next(candidates(spec, 1))
