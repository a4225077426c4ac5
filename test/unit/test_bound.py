"""The physical limit of an executed schedule (pelea/bound.py)."""
import math

import pytest

from pelea import lowlevel
from pelea.bound import (BoundTracker, Limits, critical_path, groups_time, motion_time,
                         move_time)
from pelea.pddl import Step


def simulated_distance(seconds, speed, accel, decel, dt=1e-5):
    """Distance covered in `seconds` by a robot that accelerates to at most `speed` and brakes
    so as to be at rest exactly at the end (the fastest rest-to-rest motion), stepped."""
    x = v = t = 0.0
    while t < seconds:
        remaining = seconds - t
        if v >= decel * remaining:               # from here on it must brake to stop in time
            v = max(v - decel * dt, 0.0)
        else:
            v = min(v + accel * dt, speed)
        x += v * dt
        t += dt
    return x


@pytest.mark.parametrize("distance, speed, accel, decel", [
    (0.5, 0.3, 0.3, 0.3),        # reaches its speed (a trapezoid)
    (0.05, 0.3, 0.3, 0.3),       # too short for it (a triangle)
    (1.5, 0.5, 0.3, 0.6),        # brakes harder than it accelerates
    (math.pi / 2, 0.8, math.radians(100), math.radians(100)),
])
def test_motion_time_is_the_time_of_the_fastest_motion(distance, speed, accel, decel):
    seconds = motion_time(distance, speed, accel, decel)
    assert simulated_distance(seconds, speed, accel, decel) == pytest.approx(distance, rel=2e-3)


def test_motion_time_figures():
    assert motion_time(0.5, 0.3, 0.3, 0.3) == pytest.approx(0.5 / 0.3 + 1.0)
    assert motion_time(0.05, 0.3, 0.3, 0.3) == pytest.approx(2 * math.sqrt(0.05 / 0.3))
    # the two cases meet where the ramps exactly fill the distance
    edge = 0.3 * 0.3 / 0.3
    assert motion_time(edge, 0.3, 0.3, 0.3) == pytest.approx(motion_time(edge * (1 - 1e-9),
                                                                          0.3, 0.3, 0.3))
    assert motion_time(0.0, 0.3, 0.3, 0.3) == 0.0
    assert motion_time(-0.5, 0.3, 0.3, 0.3) == motion_time(0.5, 0.3, 0.3, 0.3)   # backwards


def test_moves_of_the_low_level_planner():
    limits = Limits()
    step = Step("push", ("player-01", "stone-01", "pos-2-2", "pos-3-2", "pos-4-2", "dir-right"))
    groups = lowlevel.expand(step, {"player-01": "dir-up"}, lowlevel.Speeds())
    turn, advance = (move_time(g[0], limits) for g in groups)
    assert turn == pytest.approx(motion_time(math.pi / 2, 0.8, limits.rot_accel,
                                             limits.rot_decel))
    assert advance == pytest.approx(motion_time(0.5, 0.3, 0.3, 0.3))
    assert groups_time(groups, {}) == pytest.approx(turn + advance)
    assert move_time({"robot": "player-01", "kind": "finish"}, limits) == 0.0
    half = lowlevel.expand(step, {"player-01": "dir-left"}, lowlevel.Speeds())[0][0]
    assert half["quarters"] == 2 and move_time(half, limits) == pytest.approx(
        motion_time(math.pi, 0.8, limits.rot_accel, limits.rot_decel))


def test_a_group_lasts_as_long_as_its_slowest_robot():
    advance = {"kind": "advance", "distance": 0.5, "speed": 0.3}
    group = [dict(advance, robot="PLAYER-01"), dict(advance, robot="player-02")]
    slow = Limits(accel=0.1, decel=0.1)
    assert groups_time([group], {"player-02": slow}) == pytest.approx(
        motion_time(0.5, 0.3, 0.1, 0.1))
    assert groups_time([group], {"player-01": slow}) == pytest.approx(
        motion_time(0.5, 0.3, 0.1, 0.1))
    assert groups_time([group, group], {}) == pytest.approx(2 * motion_time(0.5, 0.3, 0.3, 0.3))


def test_critical_path_of_a_partial_order():
    # 0 -> 2, 1 -> 2, 2 -> 3; 4 alone
    before = {0: set(), 1: set(), 2: {0, 1}, 3: {2}, 4: set()}
    durations = {0: 2.0, 1: 5.0, 2: 1.0, 3: 1.0, 4: 6.5}
    assert critical_path(durations, before) == 7.0
    assert critical_path({**durations, 4: 7.5}, before) == 7.5
    # an action that was never executed (a replan came first) is not counted
    assert critical_path({0: 2.0, 1: 5.0}, before) == 5.0
    assert critical_path({}, before) == 0.0
    sequential = {j: {j - 1} if j else set() for j in range(5)}
    assert critical_path(durations, sequential) == sum(durations.values())


def test_episodes_follow_each_other():
    advance = [{"robot": "player-01", "kind": "advance", "distance": 0.5, "speed": 0.3}]
    other = [{"robot": "player-02", "kind": "advance", "distance": 0.5, "speed": 0.3}]
    one = motion_time(0.5, 0.3, 0.3, 0.3)
    tracker = BoundTracker()
    tracker.new_episode({0: set(), 1: set()})
    tracker.dispatched([0], advance, {})
    tracker.dispatched([1], other, {})             # in parallel with action 0
    assert tracker.seconds() == pytest.approx(one)
    tracker.dispatched([0], advance, {})           # action 0's second group
    assert tracker.seconds() == pytest.approx(2 * one)
    tracker.new_episode({0: set()})              # the replan: after everything before it
    tracker.dispatched([0], other, {})
    assert tracker.seconds() == pytest.approx(3 * one)
    # a run of actions 0 and 1 in one advance of two cells, then action 2 after action 1
    two = motion_time(1.0, 0.3, 0.3, 0.3)
    tracker.new_episode({0: set(), 1: {0}, 2: {1}})
    tracker.dispatched([0, 1], [dict(advance[0], distance=1.0)], {})
    tracker.dispatched([2], advance, {})
    assert tracker.seconds() == pytest.approx(3 * one + two + one)


def test_limits_from_a_report():
    assert Limits.from_sensors({"x": 1.0}) == Limits()
    got = Limits.from_sensors({"accel": 0.5, "decel": 0.0, "rot_decel": 2.0})
    assert got == Limits(accel=0.5, rot_decel=2.0)
