"""Random Sokoban maps in the README's notation (pure: no planner, no I/O).

A map is made in reverse, the way Sokoban level generators usually work: the boxes start on
their goals and are *pulled* away at random (a pull is a push played backwards, so the cells
it needs are the ones the push needs), which makes a map whose boxes can at least each be
pushed home. Robots are then put on free cells. What reverse play does not guarantee (robots
walled off by boxes, boxes that block each other, two robots for a big box) the caller's
check decides: `generate` keeps the first candidate of the seed's sequence that the check
accepts, e.g. one a planner solves within a time limit (`pelea-pddl generate`).

Everything follows from the seed: the same spec and seed give the same candidates, in the
same order, on any machine.
"""
import random
from dataclasses import dataclass

from .sokoban import GridError, SokobanGrid, read_map

RIGHT, DOWN, LEFT, UP = (1, 0), (0, 1), (-1, 0), (0, -1)
DIRECTIONS = (RIGHT, DOWN, LEFT, UP)


class GeneratorError(GridError):
    """A spec no map can satisfy, or a seed whose candidates the check all refused."""


@dataclass(frozen=True)
class MapSpec:
    robots: int
    stones: int
    bigs: int
    columns: int                 # of the whole map, its outer walls included
    rows: int
    walls: float = 0.12          # the share of inner cells that become walls

    def check(self):
        """Raise GeneratorError naming what no map can satisfy."""
        if self.robots < 1:
            raise GeneratorError("a map needs at least 1 robot, not %d" % self.robots)
        if self.stones < 0 or self.bigs < 0 or self.stones + self.bigs < 1:
            raise GeneratorError("a map needs at least one box: %d stone(s), %d big box(es)"
                                 % (self.stones, self.bigs))
        if self.bigs and self.robots < 2:
            raise GeneratorError("a big box needs two robots to push it; %d robot(s) given"
                                 % self.robots)
        if self.columns < 5 or self.rows < 5:
            raise GeneratorError("size %dx%d: a map must be at least 5x5 (its outer walls "
                                 "included)" % (self.columns, self.rows))
        if not 0 <= self.walls < 0.5:
            raise GeneratorError("walls %.2f: the share of inner walls must be in [0, 0.5)"
                                 % self.walls)
        # every box needs its goal cells and room to be pulled off them; robots a cell each
        needed = self.robots + 3 * self.stones + 6 * self.bigs
        inner = self.inner_cells() - int(self.walls * self.inner_cells())
        if inner < needed:
            raise GeneratorError(
                "size %dx%d has %d inner floor cells (after %d %% walls); %d robot(s), %d "
                "stone(s) and %d big box(es) need at least %d"
                % (self.columns, self.rows, inner, round(100 * self.walls), self.robots,
                   self.stones, self.bigs, needed))

    def inner_cells(self):
        return (self.columns - 2) * (self.rows - 2)

    def describe(self):
        return "%d robot(s), %d stone(s), %d big box(es), %dx%d" % (
            self.robots, self.stones, self.bigs, self.columns, self.rows)


def add(cell, delta, times=1):
    return cell[0] + times * delta[0], cell[1] + times * delta[1]


def connected(cells):
    """Whether the cells are one 4-connected region."""
    cells = set(cells)
    if not cells:
        return True
    start = next(iter(cells))
    seen, todo = {start}, [start]
    while todo:
        cell = todo.pop()
        for d in DIRECTIONS:
            n = add(cell, d)
            if n in cells and n not in seen:
                seen.add(n)
                todo.append(n)
    return len(seen) == len(cells)


def room(spec, rng):
    """The floor: the inner cells less random walls, still one region."""
    floor = {(c, r) for c in range(2, spec.columns) for r in range(2, spec.rows)}
    wanted = int(spec.walls * len(floor))
    order = sorted(floor)
    rng.shuffle(order)
    for cell in order:
        if wanted == 0:
            break
        if connected(floor - {cell}):
            floor.discard(cell)
            wanted -= 1
    return floor


def pull(boxes, index, delta, floor):
    """Box `index` pulled one cell along -delta (the push along delta played backwards):
    the cells it moves into and the ones behind them (where the pulling robot steps) must
    be free floor. Returns the new boxes, or None when the pull is not possible."""
    cells = boxes[index]
    taken = {c for i, b in enumerate(boxes) if i != index for c in b}
    behind = [add(c, delta, -1) for c in cells]
    robot = [add(c, delta, -2) for c in cells]
    if any(c not in floor or c in taken for c in behind + robot):
        return None
    return boxes[:index] + (tuple(behind),) + boxes[index + 1:]


def pushes_of(cells):
    """The directions a box can be pushed in: any for a stone; across its long side for a
    big box (its two robots stand side by side behind it)."""
    if len(cells) == 1:
        return DIRECTIONS
    a, b = cells
    return (DOWN, UP) if a[1] == b[1] else (RIGHT, LEFT)


def candidate(spec, rng):
    """One random map for the spec (a SokobanGrid), or None when this draw did not work."""
    floor = room(spec, rng)
    free = sorted(floor)
    rng.shuffle(free)
    goals, boxes = set(), []
    for kind in ["big"] * spec.bigs + ["stone"] * spec.stones:
        for cell in free:
            cells = (cell,) if kind == "stone" else (cell, add(cell, rng.choice((RIGHT,
                                                                                DOWN))))
            if all(c in floor and c not in goals for c in cells):
                goals.update(cells)
                boxes.append(cells)
                break
        else:
            return None
    boxes = tuple(boxes)
    for _ in range(8 * len(boxes)):     # runs of pulls: a box, a direction, 1-3 cells
        index = rng.randrange(len(boxes))
        delta = rng.choice(pushes_of(boxes[index]))
        for _ in range(rng.randint(1, 3)):
            pulled = pull(boxes, index, delta, floor)
            if pulled is None:
                break
            boxes = pulled
    box_cells = {c for b in boxes for c in b}
    if box_cells & goals:               # not trivial: every box must move
        return None
    spare = [c for c in sorted(floor - box_cells) if c not in goals]
    if len(spare) < spec.robots:
        return None
    robots = rng.sample(spare, spec.robots)
    text = to_text(spec, floor, goals, boxes, robots)
    grid = read_map(text)
    # the map's reading must be what was drawn (two big boxes side by side could read as
    # two others)
    if sorted(cells for _, cells in grid.bigs) != sorted(tuple(sorted(b)) for b in boxes
                                                         if len(b) == 2):
        return None
    return grid


def to_text(spec, floor, goals, boxes, robots):
    signs = {}
    for cell in floor:
        signs[cell] = "." if cell in goals else " "
    for cells in boxes:
        for cell in cells:
            signs[cell] = ("$" if len(cells) == 1 else "B")
    for cell in robots:
        signs[cell] = "+" if cell in goals else "@"
    return "\n".join("".join(signs.get((c, r), "#") for c in range(1, spec.columns + 1))
                     for r in range(1, spec.rows + 1))


def candidates(spec, seed):
    """The seed's sequence of draws: (draw number from 1, SokobanGrid or None when the draw
    made no map)."""
    spec.check()
    rng = random.Random("%s/%d" % (spec.describe(), seed))
    draw = 0
    while True:
        draw += 1
        yield draw, candidate(spec, rng)


def generate(spec, seed, accept=lambda grid: (True, ""), tries=20, draws=2000):
    """The first of the seed's candidates that accept(grid) -> (ok, note) accepts; returns
    (grid, draw, note). At most `tries` candidates are checked and `draws` drawn."""
    refused = []
    for draw, grid in candidates(spec, seed):
        if draw > draws:
            break
        if grid is None:
            continue
        ok, note = accept(grid)
        if ok:
            return grid, draw, note
        refused.append(note)
        if len(refused) >= tries:
            break
    raise GeneratorError("no map for %s from seed %d: %s" % (
        spec.describe(), seed, "%d candidate(s) refused (%s)" % (len(refused), "; ".join(
            sorted(set(refused)))) if refused else "no candidate in %d draws" % draws))
