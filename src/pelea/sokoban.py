"""The Sokoban grid view of a PDDL problem, and PDDL problems made from ASCII maps.

Conventions (IPC Sokoban, thesis): locations are named pos-C-R, column C to the right and
row R downwards, both from 1; dir-right is +C, dir-down is +R. A cell is floor when any
MOVE-DIR link, 'clear', 'at' or 'big-at' fact mentions it; every other location is a wall.

Map signs: '#' wall, ' ' floor, '.' goal, '@' player, '+' player on a goal, '$' stone,
'*' stone on a goal, 'B' a big box's cell, 'X' a big box's cell on a goal. Big boxes cover
two adjacent cells.
"""
import math
import re
import textwrap
from dataclasses import dataclass
from typing import Dict, FrozenSet, Tuple

from .pddl.model import Atom, Literal, Metric, Problem, TypedName

DIRECTIONS = {"dir-up": (0, -1), "dir-down": (0, 1), "dir-left": (-1, 0), "dir-right": (1, 0)}
DIRECTION_OF_DELTA = {delta: name for name, delta in DIRECTIONS.items()}

WALL, FLOOR, GOAL = "#", " ", "."
PLAYER, PLAYER_ON_GOAL = "@", "+"
STONE, STONE_ON_GOAL = "$", "*"
BIG, BIG_ON_GOAL = "B", "X"
MAP_SIGNS = (WALL, FLOOR, GOAL, PLAYER, PLAYER_ON_GOAL, STONE, STONE_ON_GOAL, BIG, BIG_ON_GOAL)
LEGEND = ("# wall, @ player (+ on goal), $ stone (* on goal), . goal, "
          "B big box cell (X on goal)")

_LOCATION = re.compile(r"^pos-(\d+)-(\d+)$")


class GridError(ValueError):
    """A problem that is not a consistent Sokoban grid, or a malformed map."""


def location_name(cell):
    return "pos-%d-%d" % cell


def parse_location(name):
    """'pos-C-R' -> (C, R)."""
    m = _LOCATION.match(name)
    if not m:
        raise GridError("location '%s' is not named pos-COLUMN-ROW" % name)
    return int(m.group(1)), int(m.group(2))


def cell_centre(cell, size=0.5):
    """The metric centre (x, y) of a cell in the map frame: cell 1,1 at the origin, columns
    along +x, rows (drawn downwards) along -y, so that z is up (REP 103)."""
    return (cell[0] - 1) * size, -(cell[1] - 1) * size


def cell_at(x, y, size=0.5):
    """The cell whose square holds the point (x, y) of the map frame."""
    return int(math.floor(x / size + 0.5)) + 1, int(math.floor(-y / size + 0.5)) + 1


def step(cell, direction):
    dc, dr = DIRECTIONS[direction]
    return cell[0] + dc, cell[1] + dr


def direction_between(a, b):
    """The direction name from cell a to the adjacent cell b."""
    try:
        return DIRECTION_OF_DELTA[(b[0] - a[0], b[1] - a[1])]
    except KeyError:
        raise GridError("cells %s and %s are not adjacent" % (location_name(a),
                                                              location_name(b))) from None


@dataclass(frozen=True)
class SokobanGrid:
    columns: int
    rows: int
    floor: FrozenSet[Tuple[int, int]]
    goals: FrozenSet[Tuple[int, int]]
    players: Tuple[Tuple[str, Tuple[int, int]], ...]                     # (name, cell), in order
    stones: Tuple[Tuple[str, Tuple[int, int]], ...]
    bigs: Tuple[Tuple[str, Tuple[Tuple[int, int], Tuple[int, int]]], ...]  # (name, (cell, cell))

    @property
    def walls(self):
        return frozenset((c, r) for c in range(1, self.columns + 1)
                         for r in range(1, self.rows + 1)) - self.floor

    def player_cells(self) -> Dict[str, Tuple[int, int]]:
        return dict(self.players)

    def stone_cells(self) -> Dict[str, Tuple[int, int]]:
        return dict(self.stones)

    def big_cells(self):
        return dict(self.bigs)

    def occupant(self, cell):
        """The name of what stands on cell, or None."""
        for name, c in self.players + self.stones:
            if c == cell:
                return name
        for name, cells in self.bigs:
            if cell in cells:
                return name
        return None

    def sign(self, cell):
        on_goal = cell in self.goals
        if cell not in self.floor:
            return WALL
        if any(c == cell for _, c in self.players):
            return PLAYER_ON_GOAL if on_goal else PLAYER
        if any(c == cell for _, c in self.stones):
            return STONE_ON_GOAL if on_goal else STONE
        if any(cell in cells for _, cells in self.bigs):
            return BIG_ON_GOAL if on_goal else BIG
        return GOAL if on_goal else FLOOR

    def to_ascii(self):
        """The map, one line per row, trailing spaces removed (as in the IPC comments)."""
        return "\n".join("".join(self.sign((c, r)) for c in range(1, self.columns + 1)).rstrip()
                         for r in range(1, self.rows + 1))

    @classmethod
    def from_problem(cls, problem: Problem, domain=None):
        """Build the grid from the problem's facts, checking that they describe one."""
        locations = [o.name for o in problem.objects if o.type == "location"]
        if domain is not None:
            locations = problem.objects_of_type(domain, "location")
        if not locations:
            raise GridError("problem '%s' has no objects of type location" % problem.name)
        cells = {name: parse_location(name) for name in locations}
        floor, goals = set(), set()
        at, big_at, clear = {}, {}, set()
        for atom in problem.init:
            pred, args = atom.predicate, atom.args
            if pred == "move-dir":
                a, b = _cell(cells, args[0], atom), _cell(cells, args[1], atom)
                if args[2] not in DIRECTIONS:
                    raise GridError("unknown direction '%s' in %s" % (args[2], atom))
                if step(a, args[2]) != b:
                    raise GridError("%s contradicts the grid: %s lies %s of %s"
                                    % (atom, args[1], direction_between(a, b)
                                       if abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 else
                                       "not next to", args[0]))
                floor.update((a, b))
            elif pred == "is-goal":
                goals.add(_cell(cells, args[0], atom))
            elif pred == "clear":
                clear.add(_cell(cells, args[0], atom))
            elif pred == "at":
                if args[0] in at:
                    raise GridError("'%s' is at two places" % args[0])
                at[args[0]] = _cell(cells, args[1], atom)
            elif pred == "big-at":
                big_at.setdefault(args[0], []).append(_cell(cells, args[1], atom))
        kinds = {o.name: o.type for o in problem.objects}
        players, stones = [], []
        for name, cell in at.items():
            kind = kinds.get(name)
            if kind == "player":
                players.append((name, cell))
            elif kind == "stone":
                stones.append((name, cell))
            else:
                raise GridError("'%s' (a %s) is 'at' a cell; only players and stones are"
                                % (name, kind))
        bigs = []
        for name, big_cells in big_at.items():
            if len(big_cells) != 2:
                raise GridError("big box '%s' covers %d cell(s), not 2" % (name, len(big_cells)))
            a, b = sorted(big_cells)
            direction_between(a, b)  # raises unless adjacent
            bigs.append((name, (a, b)))
        occupied = {}
        for name, cell in players + stones + [(n, c) for n, cs in bigs for c in cs]:
            if cell in occupied:
                raise GridError("%s holds both '%s' and '%s'" % (location_name(cell),
                                                                 occupied[cell], name))
            if cell in clear:
                raise GridError("%s is 'clear' but holds '%s'" % (location_name(cell), name))
            occupied[cell] = name
        floor |= clear | set(occupied)
        columns = max(c for c, _ in cells.values())
        rows = max(r for _, r in cells.values())
        return cls(columns, rows, frozenset(floor), frozenset(goals), tuple(sorted(players)),
                   tuple(sorted(stones)), tuple(sorted(bigs)))


def _cell(cells, name, atom):
    try:
        return cells[name]
    except KeyError:
        raise GridError("%s names '%s', which is not a location" % (atom, name)) from None


def map_comment(grid, title=None):
    """The comment a problem file starts with: title, map, who is where, legend."""
    lines = (textwrap.wrap(title, 92) + [""] if title else []) + grid.to_ascii().splitlines()
    lines.append("")
    things = ["%s %s" % (name, location_name(cell)) for name, cell in grid.players + grid.stones]
    things += ["%s %s+%s" % (name, location_name(a), location_name(b))
               for name, (a, b) in grid.bigs]
    lines += textwrap.wrap("Start: " + ", ".join(things), 92, subsequent_indent="  ")
    lines += textwrap.wrap("Legend: " + LEGEND, 92, subsequent_indent="  ")
    return "\n".join(lines)


def read_map(text):
    """An ASCII map -> SokobanGrid. Players, stones and big boxes are numbered in reading
    order (row by row, left to right): player-01, stone-01, big-01. A big box is a 'B'/'X'
    cell with the next one to its right, or else the one below it."""
    lines = text.split("\n")
    while lines and not lines[-1].strip():
        lines.pop()
    rows = len(lines)
    columns = max((len(l) for l in lines), default=0)
    if rows == 0 or columns == 0:
        raise GridError("empty map")
    floor, goals, players, stones, big_cells = set(), set(), [], [], []
    for r, line in enumerate(lines, 1):
        for c, ch in enumerate(line.ljust(columns), 1):
            if ch not in MAP_SIGNS:
                raise GridError("map line %d column %d: unknown sign %r (signs: %s)"
                                % (r, c, ch, LEGEND))
            if ch == WALL:
                continue
            floor.add((c, r))
            if ch in (GOAL, PLAYER_ON_GOAL, STONE_ON_GOAL, BIG_ON_GOAL):
                goals.add((c, r))
            if ch in (PLAYER, PLAYER_ON_GOAL):
                players.append((c, r))
            elif ch in (STONE, STONE_ON_GOAL):
                stones.append((c, r))
            elif ch in (BIG, BIG_ON_GOAL):
                big_cells.append((c, r))
    bigs = []
    pending = sorted(big_cells, key=lambda cell: (cell[1], cell[0]))
    while pending:
        first = pending.pop(0)
        for neighbour in ((first[0] + 1, first[1]), (first[0], first[1] + 1)):
            if neighbour in pending:
                pending.remove(neighbour)
                bigs.append((first, neighbour))
                break
        else:
            raise GridError("map line %d column %d: big box cell with no partner to its right "
                            "or below" % (first[1], first[0]))
    return SokobanGrid(columns, rows, frozenset(floor), frozenset(goals),
                       tuple(("player-%02d" % i, c) for i, c in enumerate(players, 1)),
                       tuple(("stone-%02d" % i, c) for i, c in enumerate(stones, 1)),
                       tuple(("big-%02d" % i, cells) for i, cells in enumerate(bigs, 1)))


def grid_to_problem(grid, name, domain_name, action_costs=False):
    """A PDDL problem in the IPC encoding: every cell an object, IS-GOAL/IS-NONGOAL for each,
    MOVE-DIR between adjacent floor cells, 'clear' for free floor; the goal puts every stone
    and big box on a goal."""
    cells = [(c, r) for c in range(1, grid.columns + 1) for r in range(1, grid.rows + 1)]
    objects = [TypedName(d, "direction") for d in sorted(DIRECTIONS)]
    objects += [TypedName(n, "player") for n, _ in grid.players]
    objects += [TypedName(location_name(c), "location") for c in cells]
    objects += [TypedName(n, "stone") for n, _ in grid.stones]
    objects += [TypedName(n, "big") for n, _ in grid.bigs]
    init = [Atom("is-goal", (location_name(c),)) for c in cells if c in grid.goals]
    init += [Atom("is-nongoal", (location_name(c),)) for c in cells if c not in grid.goals]
    for c in cells:
        if c not in grid.floor:
            continue
        for d in sorted(DIRECTIONS):
            n = step(c, d)
            if n in grid.floor:
                init.append(Atom("move-dir", (location_name(c), location_name(n), d)))
    init += [Atom("at", (n, location_name(c))) for n, c in grid.players + grid.stones]
    init += [Atom("big-at", (n, location_name(c))) for n, cs in grid.bigs for c in cs]
    init += [Atom("at-goal", (n,)) for n, c in grid.stones if c in grid.goals]
    init += [Atom("big-at-goal", (n,)) for n, cs in grid.bigs if all(c in grid.goals for c in cs)]
    occupied = {c for _, c in grid.players + grid.stones} | {c for _, cs in grid.bigs for c in cs}
    init += [Atom("clear", (location_name(c),)) for c in cells
             if c in grid.floor and c not in occupied]
    goal = [Literal(Atom("at-goal", (n,))) for n, _ in grid.stones]
    goal += [Literal(Atom("big-at-goal", (n,))) for n, _ in grid.bigs]
    numeric_init, metric = (), None
    if action_costs:
        numeric_init = ((Atom("total-cost"), 0),)
        metric = Metric("minimize", Atom("total-cost"))
    return Problem(name, domain_name, tuple(objects), tuple(init), tuple(goal),
                   numeric_init, metric)
