"""The Low-level planner, pure: one high-level action -> the robots' low-level moves
(thesis 3.2.2.2). A robot first turns from its heading to the action's direction (90 degrees,
or a half turn in one piece: the thesis made it two 90 degree turns that each stop), then
advances one cell. push-big moves both robots: each turns on its
own, then both advance together (one group, dispatched at once). After the plan, every robot
gets "finish".

A low-level action is a dict: robot, kind ("turn", "advance", "finish"), direction
("left"/"right") and quarters (1 or 2 right angles) or distance (m), speed, and for an advance
into a cell that should be empty (a move) clear_ahead. A plan is a list of groups: the actions of a
group are done at the same time, the groups one after another.
"""
from dataclasses import dataclass
from typing import Dict, List

ORDER = ("dir-right", "dir-up", "dir-left", "dir-down")     # counter-clockwise


@dataclass
class Speeds:
    advance: float = 0.3          # m/s
    turn: float = 0.8             # rad/s
    cell: float = 0.5             # m


def turn(heading, direction):
    """The turn (direction 'left'/'right', quarters) that takes a robot from heading to
    direction, or None."""
    delta = (ORDER.index(direction) - ORDER.index(heading)) % 4
    return {0: None, 1: ("left", 1), 2: ("left", 2), 3: ("right", 1)}[delta]


def actors(step):
    """(robot, direction) pairs of a Sokoban action: who moves, which way."""
    name, args = step.action, step.args
    if name.startswith("push-big"):
        return [(args[0], args[9]), (args[1], args[9])]
    return [(args[0], args[-1])]


def expand(step, headings: Dict[str, str], speeds=None) -> List[List[dict]]:
    """The groups for one high-level action; headings (robot -> direction) are updated."""
    speeds = speeds or Speeds()
    moving = actors(step)
    # the robots' turns go together, in one group before the advance
    turning = [(robot, turn(headings[robot], direction)) for robot, direction in moving]
    turn_group = [{"robot": robot, "kind": "turn", "direction": t[0], "quarters": t[1],
                   "speed": speeds.turn} for robot, t in turning if t]
    groups = [turn_group] if turn_group else []
    # a move goes into an empty cell (the Controller stops if its sonar sees otherwise); a
    # push has its box ahead
    advance = {"kind": "advance", "distance": speeds.cell, "speed": speeds.advance}
    if step.action == "move":
        advance["clear_ahead"] = True
    groups.append([dict(advance, robot=robot) for robot, _ in moving])
    for robot, direction in moving:
        headings[robot] = direction
    return groups


def merge(expansions) -> List[List[dict]]:
    """The expansions of actions done at the same time (different robots), merged group by
    group: every robot starts its own moves at once."""
    merged: List[List[dict]] = []
    for groups in expansions:
        for k, group in enumerate(groups):
            if k == len(merged):
                merged.append([])
            merged[k] += group
    return merged


def finish(robots) -> List[List[dict]]:
    return [[{"robot": r, "kind": "finish"} for r in robots]]
