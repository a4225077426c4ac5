"""The Low-level planner, pure: one high-level action -> the robots' low-level moves
(thesis 3.2.2.2). A robot first turns from its heading to the action's direction (90 degrees,
or a half turn in one piece: the thesis made it two 90 degree turns that each stop), then
advances one cell. push-big moves both robots: each turns on its
own, then both stand still, then both advance together (one group, dispatched at once). The
stand_still has each robot's last move judged first (a Controller judges a move that left no
box behind while it waits for its next request, and before a push): when only one of the two
had a move to judge, it started its push a sonar ring after the other, which meanwhile pushed
the big box alone (experiment 2, sequential: 350 ms apart). After the plan, every robot gets
"finish".

A low-level action is a dict: robot, kind ("turn", "advance", "stand_still", "finish"),
direction ("left"/"right") and quarters (1 or 2 right angles) or distance (m), speed, and for
an advance into a cell that should be empty (a move) clear_ahead. A plan is a list of groups:
the actions of a group are done at the same time, the groups one after another.
"""
from dataclasses import dataclass
from typing import Dict, List

ORDER = ("dir-right", "dir-up", "dir-left", "dir-down")     # counter-clockwise


@dataclass
class Speeds:
    advance: float = 0.3          # m/s: a push's advance (and a robot's way onto the grid)
    turn: float = 0.8             # rad/s
    cell: float = 0.5             # m
    move: float = None            # m/s: a move's advance (no box); None: advance's

    def __post_init__(self):
        if self.move is None:
            self.move = self.advance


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
    if step.action.startswith("push-big"):
        groups.append([{"robot": robot, "kind": "stand_still"} for robot, _ in moving])
    # a move goes into an empty cell (the Controller stops if its sonar sees otherwise); a
    # push has its box ahead
    advance = {"kind": "advance", "distance": speeds.cell, "speed": speeds.advance}
    if step.action == "move":
        advance.update(clear_ahead=True, speed=speeds.move)
    groups.append([dict(advance, robot=robot) for robot, _ in moving])
    for robot, direction in moving:
        headings[robot] = direction
    return groups


def continues(a, b) -> bool:
    """Whether action b goes straight on from action a without a stop: the same robots, the
    same direction, from where a ends, and the same kind (two moves, two pushes of the same
    stone, or two pushes of the same big box by the same two robots). A move then a push
    cannot: the move's sonar guard would see the stone."""
    if a.action == "move" and b.action == "move":
        return a.args[0] == b.args[0] and a.args[3] == b.args[3] and b.args[1] == a.args[2]
    big_push = lambda s: s.action.startswith("push-big")
    single_push = lambda s: s.action.startswith("push") and not big_push(s)
    if single_push(a) and single_push(b):
        # (player stone player-cell stone-cell stone-target direction)
        return (a.args[:2] == b.args[:2] and a.args[5] == b.args[5] and b.args[2] == a.args[3]
                and b.args[3] == a.args[4])
    if big_push(a) and big_push(b):
        # (player1 player2 big player1-cell player2-cell from1 from2 to1 to2 direction
        # side-by-side direction): each pusher goes on from the box's cells before
        return (a.args[:3] == b.args[:3] and a.args[9:] == b.args[9:]
                and b.args[3:5] == a.args[5:7] and b.args[5:7] == a.args[7:9])
    return False


def expand_run(steps, headings: Dict[str, str], speeds=None) -> List[List[dict]]:
    """The groups of a run: actions of the same robots, each continuing the one before, done
    as the first action's turns and one advance of each robot across every cell (headings
    updated)."""
    groups = expand(steps[0], headings, speeds)
    for before, step in zip(steps, steps[1:]):
        if not continues(before, step):
            raise ValueError("%s does not continue %s in one advance" % (step, before))
        more = expand(step, headings, speeds)      # no turn: the same direction
        for advance, further in zip(groups[-1], more[-1]):
            advance["distance"] += further["distance"]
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


def onto_grid(robots, speeds=None):
    """One group that brings each robot onto the nearest grid point of its way (an advance
    of 0 m: ahead or behind, along its heading snapped to a right angle), as after a move
    that was halted mid-way; a robot on its grid point stays there."""
    speeds = speeds or Speeds()
    return [{"robot": robot, "kind": "advance", "distance": 0.0, "speed": speeds.advance}
            for robot in robots]


def describe(action):
    """'player-01 turn left', 'player-01 turn left 180', 'player-02 advance 0.50 m'."""
    detail = action.get("direction") or ("%.2f m" % action["distance"]
                                         if "distance" in action else "")
    if action.get("quarters", 1) != 1:
        detail += " %d" % (90 * action["quarters"])
    return " ".join(filter(None, (action["robot"], action["kind"], detail)))
