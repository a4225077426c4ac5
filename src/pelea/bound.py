"""The physical limit of an executed schedule, pure: a lower bound of its mission time.

Each low-level move takes at least the time of the fastest rest-to-rest motion its robot can
make: up to the move's commanded speed at the robot's acceleration, at that speed, and down at
its deceleration (a triangle when the move is too short to reach the speed), with no command
lag and no settling. A group of moves made together takes as long as its slowest move, an
action as long as its groups one after another, and a plan's actions run in their partial
order, so an episode (one plan, until the replan) takes at least its critical path. Planning
takes no time here: the bound is the motion's.
"""
import math
from dataclasses import dataclass
from typing import Dict, Iterable, List, Mapping, Set

# the sensors fields in which a Controller reports its robot's limits (docs/bridge-protocol.md)
LIMIT_FIELDS = ("accel", "decel", "rot_accel", "rot_decel")


@dataclass(frozen=True)
class Limits:
    """A robot's acceleration limits (m/s^2, rad/s^2); the defaults are ARCOS's FLASH
    defaults, what a P3-DX uses unless it was configured otherwise."""
    accel: float = 0.3
    decel: float = 0.3
    rot_accel: float = math.radians(100)
    rot_decel: float = math.radians(100)

    @classmethod
    def from_sensors(cls, sensors: Mapping, default=None):
        """The limits a report's sensors carry; the default's (or the FLASH defaults) for any
        that it does not or that are not positive."""
        default = default or cls()
        return cls(**{f: float(sensors[f]) if (sensors.get(f) or 0) > 0 else getattr(default, f)
                      for f in LIMIT_FIELDS})


def motion_time(distance, speed, accel, decel):
    """The shortest time to cover distance from rest to rest at most at speed, s."""
    distance = abs(distance)
    if distance == 0 or speed <= 0:
        return 0.0
    ramps = speed * speed / (2 * accel) + speed * speed / (2 * decel)
    if distance >= ramps:
        return distance / speed + speed / (2 * accel) + speed / (2 * decel)
    peak = math.sqrt(2 * distance * accel * decel / (accel + decel))
    return peak / accel + peak / decel


def move_time(action: Mapping, limits: Limits):
    """The least time of one low-level action (pelea.lowlevel's dicts), s."""
    kind = action["kind"]
    if kind == "advance":
        return motion_time(action["distance"], action["speed"], limits.accel, limits.decel)
    if kind == "turn":
        return motion_time(action.get("quarters", 1) * math.pi / 2, action["speed"],
                           limits.rot_accel, limits.rot_decel)
    return 0.0                                      # finish, stand still


def groups_time(groups: Iterable[Iterable[Mapping]], limits_of: Mapping[str, Limits]):
    """The least time of groups done one after another, each as long as its slowest move."""
    return sum(max((move_time(a, limits_of.get(a["robot"].lower(), Limits())) for a in group),
                   default=0.0) for group in groups)


def critical_path(durations: Dict[int, float], before: Mapping[int, Set[int]]):
    """The length of the longest chain of actions (index -> duration, s) in which each must
    follow the ones before it (index -> the indices it follows); indices missing from
    durations (not executed) are left out."""
    finish: Dict[int, float] = {}
    for j in sorted(durations):
        start = max((finish[i] for i in before.get(j, ()) if i in finish), default=0.0)
        finish[j] = start + durations[j]
    return max(finish.values(), default=0.0)


class BoundTracker:
    """The bound of a mission as Monitoring executes it: every low-level group it dispatches,
    by action, over every plan episode; episodes follow each other (a replan waits until all
    robots have stopped)."""

    def __init__(self):
        self.finished_episodes = 0.0
        self.durations: Dict[int, float] = {}
        self.before: Mapping[int, Set[int]] = {}

    def new_episode(self, before: Mapping[int, Set[int]]):
        """A new plan, with its orderings (pelea.partial_order.Schedule.before)."""
        self.finished_episodes = self.seconds()
        self.durations, self.before = {}, before

    def dispatched(self, indices: List[int], group: List[Mapping],
                   limits_of: Mapping[str, Limits]):
        """A group of the actions `indices` (one, or a run done in one advance): its
        time counts for the last of them, which the run's successors follow."""
        for i in indices:
            self.durations.setdefault(i, 0.0)
        self.durations[indices[-1]] += groups_time([group], limits_of)

    def seconds(self):
        return self.finished_episodes + critical_path(self.durations, self.before)
