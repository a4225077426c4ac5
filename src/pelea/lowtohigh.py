"""LowToHigh, pure: robot odometry -> the high-level PDDL state (thesis 3.2.2.2).

The grid model: cell 1,1 at x = 0, y = 0 of the map frame, cells of the configured size
(0.5 m), each robot's odometry frame at its start cell (from the problem) with its initial
heading along +x (dir-right). A robot's cell is where its report puts it: a pose in the map
frame (frame "map": a localised robot) as it is, odometry from its start cell; a box is assumed
pushed on to the next cell, in the direction the robot came from, when a robot enters its
cell (a big box moves as a whole), also when the robot stalled near the centre of the cell it
entered and then backed off. Static facts (IS-GOAL, IS-NONGOAL, MOVE-DIR) come from the
problem; clear, at, at-goal, big-at and big-at-goal from the model.

The sonar adds what the map does not know: echoes from a floor cell the model holds empty make
that cell an obstacle (not clear, so the planner goes around it) once two different readings
have placed one there (a single noisy echo is no obstacle: a false one can make the problem
unsolvable); a later ray through the cell, or a robot in it, removes the obstacle. Echoes from cells within two cells of
another robot are not judged: that robot may be moving, or pushing a box, there. When no plan
exists with its obstacles, Monitoring has them forgotten and placed again from fresh readings
alone (forget_obstacles): one the sonar does not see again was not there.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, Set, Tuple

from .pddl.model import Atom
from .sonar import echoes
from .sokoban import (SokobanGrid, cell_at, cell_centre, direction_between, location_name,
                      parse_location, step)

DYNAMIC = ("at", "clear", "at-goal", "big-at", "big-at-goal")
CONFIRMING_ECHOES = 2       # different readings (robot, sonar, range) that make an obstacle
# m: a push that stalled this near the centre of the cell the robot had entered put its box
# in the next cell (it overlaps the cell behind by 2-4 cm at most); one that stalled farther
# back left its box across two cells, and the model keeps it where it was (the replan pushes
# it again from behind, which puts it on its cell centre)
STALL_NEAR_CENTRE = 0.05
HEADING_OF_YAW = ("dir-right", "dir-up", "dir-left", "dir-down")   # yaw 0, 90, 180, 270 deg


def heading_of(yaw):
    """The direction a robot faces, from its yaw in the map frame."""
    return HEADING_OF_YAW[int(round(yaw / (math.pi / 2))) % 4]


@dataclass
class GridModel:
    grid: SokobanGrid
    cell: float = 0.5
    robots: Dict[str, Tuple[int, int]] = field(default_factory=dict)
    headings: Dict[str, str] = field(default_factory=dict)
    stones: Dict[str, Tuple[int, int]] = field(default_factory=dict)
    bigs: Dict[str, Tuple[Tuple[int, int], Tuple[int, int]]] = field(default_factory=dict)
    starts: Dict[str, Tuple[float, float]] = field(default_factory=dict)
    obstacles: Set[Tuple[int, int]] = field(default_factory=set)
    sightings: Dict[Tuple[int, int], Set[tuple]] = field(default_factory=dict)  # cell -> echoes

    @classmethod
    def from_grid(cls, grid, cell=0.5):
        model = cls(grid, cell)
        for name, c in grid.players:
            model.robots[name] = c
            model.headings[name] = "dir-right"
            model.starts[name] = cell_centre(c, cell)
        model.stones = dict(grid.stones)
        model.bigs = dict(grid.bigs)
        return model

    def in_map(self, name, x, y, frame=None):
        """(x, y) of the map frame: a reported position in frame "map" as it is, odometry
        (any other frame) from the robot's start cell."""
        if frame == "map":
            return x, y
        sx, sy = self.starts[name]
        return sx + x, sy + y

    def robot_cell(self, name, x, y, frame=None):
        """The cell that the reported position (x, y) puts the robot in."""
        return cell_at(*self.in_map(name, x, y, frame), self.cell)

    def observe(self, name, x, y, yaw, frame=None, stalled_at=None):
        """Move robot name to where its report says; push what it entered. A straight run of
        several cells (one advance across them) pushes cell by cell. stalled_at: (x, y) where
        its advance stalled before it backed off to (x, y): the box it pushed went as far as
        the robot got, when it had nearly reached a cell centre (STALL_NEAR_CENTRE: a push
        that stalls against the wall beyond its target cell has put the box there, although
        the robot's estimate was short of the target)."""
        if stalled_at is not None:
            sx, sy = self.in_map(name, stalled_at[0], stalled_at[1], frame)
            cx, cy = cell_centre(cell_at(sx, sy, self.cell), self.cell)
            if math.hypot(sx - cx, sy - cy) <= STALL_NEAR_CENTRE:
                self.observe(name, stalled_at[0], stalled_at[1], yaw, frame)
        new = self.robot_cell(name, x, y, frame)
        old = self.robots[name]
        self.headings[name] = heading_of(yaw)
        if new == old:
            return
        cells = abs(new[0] - old[0]) + abs(new[1] - old[1])
        if new[0] == old[0] or new[1] == old[1]:
            unit = ((new[0] - old[0]) // cells, (new[1] - old[1]) // cells)
            direction = direction_between((0, 0), unit)
            entered = old
            for _ in range(cells):
                entered = step(entered, direction)
                for stone, c in self.stones.items():
                    if c == entered:
                        self.stones[stone] = step(c, direction)
                for big, pair in self.bigs.items():
                    if entered in pair:
                        self.bigs[big] = tuple(sorted(step(c, direction) for c in pair))
        self.robots[name] = new
        self.obstacles.discard(new)
        self.sightings.pop(new, None)

    def occupied(self):
        cells = set(self.robots.values()) | set(self.stones.values())
        for pair in self.bigs.values():
            cells.update(pair)
        return cells

    def see(self, name, x, y, yaw, ranges, frame=None):
        """Robot name's sonar ranges at the reported pose (x, y, yaw): update the obstacles.
        Returns the cells that became obstacles."""
        mx, my = self.in_map(name, x, y, frame)
        occupied = self.occupied()
        others = [c for r, c in self.robots.items() if r != name]
        own = self.robots[name]
        known = lambda c: c != own and (c not in self.grid.floor or c in occupied)
        new = set()
        things = lambda c: c != own and c in occupied       # boxes and robots
        for hit, crossed, index, r in echoes(mx, my, yaw, ranges, self.cell, known=known,
                                             things=things):
            self.obstacles -= crossed
            for c in crossed:
                self.sightings.pop(c, None)
            if (hit is not None and hit in self.grid.floor and hit not in occupied and
                    all(abs(hit[0] - c[0]) + abs(hit[1] - c[1]) > 2 for c in others)):
                seen = self.sightings.setdefault(hit, set())
                seen.add((name, index, round(r, 3)))
                if len(seen) >= CONFIRMING_ECHOES and hit not in self.obstacles:
                    new.add(hit)
                    self.obstacles.add(hit)
        return new

    def forget_obstacles(self):
        """Forget every obstacle and echo the sonar placed (the next readings place them
        again, or not): Monitoring's second look when no plan exists with them. Returns the
        cells forgotten."""
        forgotten = set(self.obstacles)
        self.obstacles.clear()
        self.sightings.clear()
        return forgotten

    def facts(self, problem):
        """The whole high-level state: the problem's static facts and the model's dynamic ones."""
        atoms = {a for a in problem.init if a.predicate not in DYNAMIC}
        occupied = set()
        for name, c in self.robots.items():
            atoms.add(Atom("at", (name, location_name(c))))
            occupied.add(c)
        for name, c in self.stones.items():
            atoms.add(Atom("at", (name, location_name(c))))
            occupied.add(c)
            if c in self.grid.goals:
                atoms.add(Atom("at-goal", (name,)))
        for name, cells in self.bigs.items():
            for c in cells:
                atoms.add(Atom("big-at", (name, location_name(c))))
                occupied.add(c)
            if all(c in self.grid.goals for c in cells):
                atoms.add(Atom("big-at-goal", (name,)))
        for c in self.grid.floor:
            if c not in occupied and c not in self.obstacles:
                atoms.add(Atom("clear", (location_name(c),)))
        return frozenset(atoms)

    def sync_to_state(self, state):
        """Take the positions of a high-level state (e.g. the planner's expectation)."""
        stones, bigs = {}, {}
        for a in state:
            if a.predicate == "at" and a.args[0] in self.robots:
                self.robots[a.args[0]] = parse_location(a.args[1])
            elif a.predicate == "at" and a.args[0] in self.stones:
                stones[a.args[0]] = parse_location(a.args[1])
            elif a.predicate == "big-at":
                bigs.setdefault(a.args[0], []).append(parse_location(a.args[1]))
        self.stones.update(stones)
        self.bigs.update({n: tuple(sorted(cs)) for n, cs in bigs.items() if len(cs) == 2})
