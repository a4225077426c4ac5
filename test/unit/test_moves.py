"""The Controller's moves on a simulated robot (world physics + ARCOS + the driver's logic,
in simulated time): grid targets, braking margin, corrections, failures."""
import dataclasses
import math
import random

import pytest

from pelea.sokoban import read_map
from p3dx_sokoban.control.moves import (Advance, MoveSettings, Odom, ScaledOdometry, Turn,
                                        backoff, snap_angle, wrap)
from p3dx_sokoban.sim.loopback import LoopbackRobot
from p3dx_sokoban.sim.world import Faults

OPEN = "\n".join(["#" * 12] + ["#" + " " * 10 + "#"] * 4 + ["#    @     #"]
                 + ["#" + " " * 10 + "#"] * 4 + ["#" * 12])


def test_targets_snap_to_the_grid():
    a = Advance(Odom(0.48, 0.01, math.radians(3), 0, 0, 0.0), 0.5, 0.2)
    assert a.target == pytest.approx((1.0, 0.0))                    # the thesis's example
    a = Advance(Odom(0.02, 0.97, math.radians(88), 0, 0, 0.0), 0.5, 0.2)
    assert a.target == pytest.approx((0.0, 1.5))
    t = Turn(Odom(0, 0, math.radians(-87), 0, 0, 0.0), "right", 0.5)
    assert t.target == pytest.approx(-math.pi) or t.target == pytest.approx(math.pi)
    assert snap_angle(math.radians(136)) == pytest.approx(math.pi)


def test_random_moves_end_on_the_grid_without_growing_error():
    robot = LoopbackRobot(read_map(OPEN))
    rng = random.Random(11)
    cell = [6, 6]
    heading = 0                         # quarter turns, counter-clockwise from +x
    errors = []
    for i in range(40):
        dx, dy = [(1, 0), (0, -1), (-1, 0), (0, 1)][heading]        # +x is column +1
        ahead = (cell[0] + dx, cell[1] + dy)
        if rng.random() < 0.5 and 2 <= ahead[0] <= 11 and 2 <= ahead[1] <= 10:
            move = Advance(robot.odom(), 0.5, 0.3)
            cell = list(ahead)
        else:
            direction = rng.choice(["left", "right"])
            move = Turn(robot.odom(), direction, math.radians(45))
            heading = (heading + (1 if direction == "left" else 3)) % 4
        status, seconds = robot.perform(move)
        assert status == "done", (i, move.reason)
        robot.run(0.3)
        o = robot.odom()
        tx, ty = (cell[0] - 6) * 0.5, -(cell[1] - 6) * 0.5
        yaw_error = math.degrees(abs(math.atan2(math.sin(o.yaw - heading * math.pi / 2),
                                                math.cos(o.yaw - heading * math.pi / 2))))
        errors.append((math.hypot(o.x - tx, o.y - ty), yaw_error))
        assert errors[-1][0] < 0.01 and yaw_error < 1.0, (i, errors[-1])
    first = sum(e for e, _ in errors[:20]) / 20
    last = sum(e for e, _ in errors[20:]) / 20
    assert last < first + 0.003


def test_a_run_in_a_corridor_is_not_stopped_by_its_side_walls_but_by_what_is_in_it():
    # a corridor one cell wide: the front sonars' rays meet its walls about 1.3 m ahead
    corridor = "##########\n#@       #\n##########"
    robot = LoopbackRobot(read_map(corridor))
    robot.run(0.5)
    assert robot.odom().front < 1.5
    status, _ = robot.perform(move := Advance(robot.odom(), 1.5, 0.3, clear_ahead=True))
    robot.run(0.3)
    assert status == "done", move.reason
    assert robot.odom().x == pytest.approx(1.5, abs=0.01)
    # the same run with a box in its third cell: stopped before that cell
    robot = LoopbackRobot(read_map("##########\n#@  $    #\n##########"))
    robot.run(0.5)
    status, _ = robot.perform(move := Advance(robot.odom(), 1.5, 0.3, clear_ahead=True))
    assert status == "failed" and move.reason == "blocked"
    assert robot.odom().x < 1.25 - 0.2                 # out of the box's cell, with room
    assert robot.odom().x > 0.4                        # and not at the start: it drove


def test_a_move_too_short_for_its_speed_stops_on_target_without_creeping():
    """0.5 m at 0.45 and 0.6 m/s: at 0.3 m/s^2 the robot is still speeding up (it peaks at
    0.39 m/s) when the stop is due, and goes on speeding up through the braking lag. A stop
    timed as if it were at its commanded speed came 0.1 m short, then crept."""
    settings = MoveSettings(braking_lag=0.05)                     # the simulator's lag
    seconds = {}
    for speed in (0.3, 0.45, 0.6):
        robot = LoopbackRobot(read_map("##########\n#@       #\n##########"))
        robot.run(0.5)
        start = robot.now
        status, _ = robot.perform(move := Advance(robot.odom(), 0.5, speed, settings))
        seconds[speed] = robot.now - start
        assert status == "done" and move.corrections == 0, (speed, move.corrections)
        assert robot.odom().x == pytest.approx(0.5, abs=0.005)
    assert seconds[0.45] <= seconds[0.3] and seconds[0.6] <= seconds[0.3]


def test_a_guarded_run_asked_too_fast_goes_at_the_speed_it_can_stop_from_within_sight():
    from p3dx_sokoban.control.moves import MoveSettings, guarded_speed_limit
    limit = guarded_speed_limit(MoveSettings())
    assert 0.35 < limit < 0.45                           # 0.3 m/s^2 braking, 0.06 s lag
    assert guarded_speed_limit(MoveSettings(braking_decel=0.2)) < limit
    assert guarded_speed_limit(MoveSettings(braking_decel=0.6, braking_lag=0.15)) > limit
    assert Advance(Odom(0, 0, 0, 0, 0, 0.0), 1.5, 0.8).speed == 0.8     # a push: as asked
    # the run with a box in its third cell, asked at 0.8 m/s (it would need 1.1 m to stop)
    robot = LoopbackRobot(read_map("##########\n#@  $    #\n##########"))
    robot.run(0.5)
    boxes = {name: (b.x, b.y) for name, b in robot.world.boxes.items()}
    move = Advance(robot.odom(), 1.5, 0.8, clear_ahead=True)
    assert move.speed == limit
    status, _ = robot.perform(move)
    assert status == "failed" and move.reason == "blocked"
    assert robot.odom().x < 1.25 - 0.22                # its front short of the box's face
    assert {name: (b.x, b.y) for name, b in robot.world.boxes.items()} == boxes   # untouched


# The soak's first map, where a run along row 5 from pos-4-5 passes the wall pos-6-4.
BESIDE_A_WALL = "########\n#     .#\n# #  $ #\n#    # #\n#  @   #\n# #    #\n########"


@pytest.mark.parametrize("obstacle, blocked", [(None, False), ((6, 5), True)])
def test_a_wide_sonar_cone_hears_a_wall_beside_the_way_which_the_map_explains(obstacle,
                                                                             blocked):
    from dataclasses import replace
    from pelea.sonar import P3DX_SONAR_POSES, explained
    from p3dx_sokoban.control.moves import front_range
    from p3dx_sokoban.sim.profiles import profile
    from p3dx_sokoban.sim.world import SonarModel, World
    grid = read_map(BESIDE_A_WALL)
    # the p3dx profile's cone, without its noise and lost readings
    model = replace(SonarModel(**profile("p3dx").sonar), noise=0.0, noise_rel=0.0, dropout=0.0)
    world = World(grid, extra_walls=[obstacle] if obstacle else (), sonar=model)
    robot = world.robots["player-01"]                        # on pos-4-5, facing right
    ranges = [world.sonar_range(robot, pose) for pose in P3DX_SONAR_POSES]
    run = Advance(Odom(robot.x, robot.y, 0.0, 0, 0, 0.0), 1.5, 0.3, clear_ahead=True)
    walls = lambda cell: cell not in grid.floor            # what the Controller knows
    known = lambda i, r: explained(walls, robot.x, robot.y, robot.th, P3DX_SONAR_POSES[i], r)
    # without the map the wall pos-6-4 in sonar 3's cone stops the run before it starts
    assert front_range(ranges) < run.free_ahead(1.5)
    # with it only a real obstacle in the way does (pos-6-5: not in the Controller's map)
    assert (front_range(ranges, known) < run.free_ahead(1.5)) == blocked


# The soak's map 6 (bench/soak.py --seed 1), where player-01 runs right along row 2 from
# pos-5-2, beside the big box on pos-7-3 and pos-8-3 (row 3). On the p3dx profile a front
# sonar's cone hears the box 0.65 m away, nearer than a run's guard looks (1 m), and the
# guard, knowing only the walls, failed every try.
BESIDE_A_BOX = "#########\n# # @   #\n#     BB#\n#     ..#\n#   ##  #\n#  #  @##\n#########"


@pytest.mark.parametrize("stone_in_the_way", [False, True])
def test_a_wide_sonar_cone_hears_a_box_beside_the_way_which_the_advance_names(stone_in_the_way):
    from dataclasses import replace
    from p3dx_sokoban.control.moves import guard_knows
    from pelea.sokoban import cell_centre
    layout = BESIDE_A_BOX.replace("# # @   #", "# # @$  #") if stone_in_the_way else BESIDE_A_BOX
    grid = read_map(layout)
    walls = lambda cell: cell not in grid.floor            # what the Controller's map says
    box = [cell_centre(c) for c in grid.big_cells()["big-01"]]

    def advance(occupied):
        robot = LoopbackRobot(grid, "player-01", profile="p3dx")
        # the p3dx profile's cone, without its noise and lost readings; odom() in the map frame
        robot.world.sonar = replace(robot.world.sonar, noise=0.0, noise_rel=0.0, dropout=0.0)
        robot.frame = (robot.robot.x, robot.robot.y, robot.robot.th)
        robot.guard_knows = guard_knows(walls, occupied, 0.5)
        move = Advance(robot.odom(), 1.5, 0.3, clear_ahead=True)
        status, _ = robot.perform(move)
        return status, move.reason, robot.robot.x

    status, reason, _ = advance([])         # the walls alone: the box beside the way stops it
    assert (status, reason) == ("failed", "blocked")
    status, reason, x = advance(box)        # told where the box is
    if stone_in_the_way:                    # a stone the advance was not told of still does
        assert (status, reason) == ("failed", "blocked") and x < cell_centre((5, 2))[0] + 0.25
    else:
        assert status == "done" and x == pytest.approx(cell_centre((8, 2))[0], abs=0.02)


def test_the_guard_looks_two_cells_ahead_at_most():
    advance = Advance(Odom(0.0, 0.0, 0.0, 0, 0, 0.0), 2.0, 0.3, clear_ahead=True)
    single = Advance(Odom(0.0, 0.0, 0.0, 0, 0, 0.0), 0.5, 0.3, clear_ahead=True)
    # one cell: to the target cell's far side, as before runs existed
    assert single.free_ahead(0.5) == pytest.approx(0.75 - 0.166 - 0.08)
    assert advance.free_ahead(2.0) == pytest.approx(1.25 - 0.166 - 0.08)
    assert advance.free_ahead(1.6) == pytest.approx(0.85 - 0.166 - 0.08)   # 0.1 m to go to a grid point
    assert advance.free_ahead(0.4) == pytest.approx(0.65 - 0.166 - 0.08)   # the last cell


def test_blocked_advance_fails_as_stalled():
    robot = LoopbackRobot(read_map("#####\n#@ ##\n#####"))
    robot.perform(Advance(robot.odom(), 0.5, 0.2))
    status, _ = robot.perform(move := Advance(robot.odom(), 0.5, 0.2))   # into the wall
    assert status == "failed" and move.reason == "stalled"
    robot.run(1.0)
    assert robot.robot.v == 0.0 and robot.robot.v_set == 0.0          # told to stop


def test_an_advance_that_should_be_clear_stops_at_an_echo_in_the_way():
    # a wall two cells ahead: the first cell is free, the second is not
    grid = read_map("#######\n#@ ####\n#######")
    robot = LoopbackRobot(grid)
    robot.run(0.5)                                     # a whole sonar cycle
    # the front sonars look 10 degrees to either side
    assert robot.odom().front == pytest.approx((0.75 - 0.166) / math.cos(math.radians(10)),
                                               abs=0.002)
    status, _ = robot.perform(move := Advance(robot.odom(), 1.0, 0.3, clear_ahead=True))
    assert status == "failed" and move.reason == "blocked"
    assert robot.odom().x < 0.01                       # stopped before it went anywhere
    status, _ = robot.perform(move := Advance(robot.odom(), 0.5, 0.3, clear_ahead=True))
    assert status == "done"                            # into the free cell: no echo in it
    assert robot.odom().x == pytest.approx(0.5, abs=0.01)


def test_a_push_does_not_mind_its_box_ahead():
    robot = LoopbackRobot(read_map("#######\n#@$   #\n#######"))
    robot.run(0.5)
    assert robot.odom().front < 0.2                    # the stone, right ahead
    status, _ = robot.perform(Advance(robot.odom(), 0.5, 0.3))
    assert status == "done" and robot.world.box_cells()["stone-01"] == ((4, 2),)


def test_slow_robot_fails_with_timeout():
    robot = LoopbackRobot(read_map(OPEN))
    settings = MoveSettings(time_factor=0.2, time_slack=0.0)
    status, _ = robot.perform(move := Advance(robot.odom(), 0.5, 0.2, settings))
    assert status == "failed" and move.reason == "timeout"


def test_corrections_bring_a_badly_braked_robot_back():
    robot = LoopbackRobot(read_map(OPEN))
    # a wrong braking model: the stop comes far too late
    settings = MoveSettings(braking_decel=3.0, braking_lag=0.0)
    status, _ = robot.perform(move := Advance(robot.odom(), 0.5, 0.4, settings))
    assert status == "done" and move.corrections >= 1
    robot.run(0.3)
    assert abs(robot.odom().x - 0.5) < 0.006


def test_wheel_slip_shows_in_truth_not_in_odometry():
    robot = LoopbackRobot(read_map(OPEN), faults=Faults(wheel_slip=0.05))
    x0 = robot.robot.x
    robot.perform(Advance(robot.odom(), 0.5, 0.3))
    robot.run(0.3)
    assert abs(robot.odom().x - 0.5) < 0.006
    assert robot.robot.x - x0 == pytest.approx(0.5 * 0.95, abs=0.01)


@pytest.mark.parametrize("believed_behind, arrives", [(0.045, True), (0.09, False)])
def test_an_advance_stalled_close_to_its_target_has_arrived(believed_behind, arrives):
    # a localised robot whose estimate is believed_behind its true position drives that much
    # too far: at the end of the corridor it meets the wall. 3 cm of clearance are left at the
    # cell centre, so the stall comes 1.5 cm short of the believed target (contact: arrived)
    # or 6 cm short of it (a real failure: the robot then backs off to the grid point behind)
    robot = LoopbackRobot(read_map("#####\n#@  #\n#####"))
    robot.perform(Advance(robot.odom(), 0.5, 0.3))
    robot.run(0.3)
    robot.frame = (-believed_behind, 0.0, 0.0)
    status, _ = robot.perform(move := Advance(robot.odom(), 0.5, 0.3))
    if arrives:
        assert status == "done" and move.reason == "contact"
        assert robot.robot.x == pytest.approx(1.75 - 0.22, abs=0.002)   # against the wall
    else:
        assert status == "failed" and move.reason == "stalled"
        assert robot.robot.x == pytest.approx(1.0 + believed_behind, abs=0.006)


def test_a_finished_move_is_corrected_when_a_fresher_estimate_puts_it_off_target():
    from p3dx_sokoban.control.moves import refinement
    settings = MoveSettings()
    advance = Advance(Odom(0.0, 0.0, 0.0, 0, 0, 0.0), 0.5, 0.3, settings)
    assert refinement(advance, Odom(0.496, 0.002, 0.0, 0, 0, 5.0), settings) is None
    again = refinement(advance, Odom(0.478, 0.0, 0.0, 0, 0, 5.0), settings)   # 22 mm short
    assert isinstance(again, Advance) and again.target == pytest.approx(advance.target)
    assert refinement(advance, Odom(0.5, 0.015, 0.0, 0, 0, 5.0), settings) is not None
    turn = Turn(Odom(0.0, 0.0, 0.0, 0, 0, 0.0), "left", 0.8, settings)
    assert refinement(turn, Odom(0, 0, math.radians(89.5), 0, 0, 5.0), settings) is None
    again = refinement(turn, Odom(0, 0, math.radians(88.5), 0, 0, 5.0), settings)
    assert isinstance(again, Turn) and again.target == pytest.approx(turn.target)
    assert again.direction == 1.0                      # the short way: left, 1.5 degrees


@pytest.mark.parametrize("direction, start_deg", [("left", 0.0), ("right", 0.0),
                                                   ("left", 178.0), ("right", -91.5)])
def test_a_half_turn_in_one_piece_ends_on_the_grid(direction, start_deg):
    robot = LoopbackRobot(read_map(OPEN))
    robot.frame = (0.0, 0.0, math.radians(start_deg))       # the odometry starts at it
    start = robot.odom()
    move = Turn(start, direction, 0.8, quarters=2)
    status, seconds = robot.perform(move)
    robot.run(0.3)
    end = robot.odom().yaw
    target = snap_angle(math.radians(start_deg)) + math.pi
    assert status == "done", move.reason
    assert abs(math.atan2(math.sin(end - target), math.cos(end - target))) <= math.radians(0.4)
    assert move.direction == (1.0 if direction == "left" else -1.0)   # the way it was told
    # without stopping half way: faster than two quarter turns, by a stop and a start
    other = LoopbackRobot(read_map(OPEN))
    other.frame = robot.frame
    quarters = sum(other.perform(Turn(other.odom(), direction, 0.8))[1] for _ in range(2))
    assert seconds < quarters - 0.5, (seconds, quarters)


def test_a_correcting_turn_ends_on_the_nearest_right_angle():
    robot = LoopbackRobot(read_map(OPEN))
    robot.frame = (0.0, 0.0, math.radians(-2.0))      # the estimate: 2 degrees right of +x
    status, _ = robot.perform(move := Turn(robot.odom(), None, 0.09))
    robot.run(0.3)
    assert status == "done" and abs(move.error(robot.odom())) <= math.radians(0.4)
    assert robot.robot.th == pytest.approx(math.radians(2.0), abs=math.radians(0.4))


def test_after_a_stall_the_robot_backs_off_to_the_grid_point_behind_it():
    from p3dx_sokoban.control.moves import backoff
    from p3dx_sokoban.sim.world import Faults
    # the stone refuses to move: the push stalls with the robot against it
    robot = LoopbackRobot(read_map("#######\n#@ $ .#\n#######"),
                          faults=Faults(stuck_boxes={"stone-01": 5}))
    robot.perform(Advance(robot.odom(), 0.5, 0.3))                  # next to the stone
    status, _ = robot.perform(push := Advance(robot.odom(), 0.5, 0.3))
    assert status == "failed" and push.reason == "stalled"
    # the robot stopped where its plate met the stone: its own cell centre (no way back to
    # take); from 4 cm further on it would back off
    assert backoff(push, robot.odom(), push.s) is None
    robot.frame = (0.04, 0.0, 0.0)
    back = backoff(push, robot.odom(), push.s)
    assert back is not None and back.target == pytest.approx((0.5, 0.0))
    status, _ = robot.perform(back)
    robot.run(0.3)
    assert status == "done" and robot.robot.x == pytest.approx(1.0 - 0.04, abs=0.006)
    assert robot.odom().front is not None and robot.odom().front < 0.2     # sees the stone


def _moves_on(profile_name, settings, learn, count=10, learn_decel=False):
    """count advances of one cell, each followed by a left turn, on a loopback robot of that
    profile: (the settings in the end, the corrections of each move)."""
    from p3dx_sokoban.control.moves import BrakingEstimates
    robot = LoopbackRobot(read_map(OPEN), profile=profile_name)
    corrections = []
    # as the Controller: the decelerations are learnt too, or kept as the CONFIG says
    estimates = BrakingEstimates(fixed=() if learn_decel else ("braking_decel",
                                                                "rot_braking_decel"))
    for _ in range(count):
        for make in (lambda s: Advance(robot.odom(), 0.5, 0.3, s),
                     lambda s: Turn(robot.odom(), "left", 0.8, s)):
            move = make(settings)
            status, _ = robot.perform(move)
            assert status == "done", move.reason
            robot.run(0.2)
            corrections.append(move.corrections)
            if learn:
                settings = estimates.learned(settings, move)
    return settings, corrections


@pytest.mark.parametrize("profile_name, decel, latency", [("maker-p3dx", 0.6, 0.15),
                                                          ("ideal", 0.3, 0.05)])
def test_the_braking_lag_is_learnt_from_the_robots_own_stops(profile_name, decel, latency):
    from p3dx_sokoban.sim.profiles import profile
    assert profile(profile_name).motion.get("latency", 0.05) == latency
    # starting from the default lag (0.06 s), with the deceleration the robot's CONFIG says
    start = MoveSettings(braking_decel=decel)
    settings, corrections = _moves_on(profile_name, start, learn=True)
    assert settings.braking_lag == pytest.approx(latency, abs=0.015)
    assert settings.rot_braking_lag == pytest.approx(latency, abs=0.015)
    # then its stops land on the target: at most one of the last ten moves creeps
    assert sum(c > 0 for c in corrections[-10:]) <= 1, corrections


def test_without_the_learnt_lag_a_robot_that_reacts_late_overshoots_and_creeps_back():
    _, corrections = _moves_on("maker-p3dx", MoveSettings(braking_decel=0.6), learn=False)
    assert sum(c > 0 for c in corrections[-10:]) >= 5, corrections


def test_a_correction_creeps_slower_on_a_robot_that_reacts_late():
    odom = Odom(0.0, 0.0, 0.0, 0, 0, 0.0)
    quick = Advance(odom, 0.5, 0.3, MoveSettings(braking_lag=0.05, braking_decel=0.3))
    late = Advance(odom, 0.5, 0.3, MoveSettings(braking_lag=0.15, braking_decel=0.6))
    assert quick.creep_for(0.02) == pytest.approx(0.04)           # the creep itself
    v = late.creep_for(0.006)                # rolls at most half the way after its stop
    assert 0.01 <= v < 0.04 and v * 0.15 + v * v / 1.2 == pytest.approx(0.003, abs=1e-6)
    assert late.creep_for(0.0001) == pytest.approx(0.01)          # a quarter of the creep


@pytest.mark.parametrize("profile,decel", [("ideal", 0.3), ("maker-p3dx", 0.6)])
def test_a_moves_start_shows_the_command_lag_and_its_stop_uses_it(profile, decel):
    # the launch's guess (0.06 s) against the robot's lag (maker-p3dx: 0.15 s): a move that
    # measures the lag at its start lands its stop; one that keeps the guess on maker-p3dx
    # rolls past the target and creeps back
    for make in (lambda o, s: Advance(o, 0.5, 0.3, s),
                 lambda o, s: Turn(o, "left", math.radians(45), s)):
        results = {}
        for from_start in (True, False):
            robot = LoopbackRobot(read_map(OPEN), profile=profile)
            robot.run(0.5)
            move = make(robot.odom(), MoveSettings(braking_decel=decel))
            move.lag_from_start = from_start
            assert robot.perform(move)[0] == "done"
            results[from_start] = move
        measured = results[True]
        # the start and the stop show the same lag (the stop's is exact: where it came to rest)
        assert measured.start_lag == pytest.approx(measured.lag_shown, abs=0.015)
        assert measured.corrections == 0
        if profile == "maker-p3dx":
            assert results[False].corrections > 0


def test_a_robot_that_brakes_harder_than_its_config_says_is_measured_while_it_brakes():
    # maker-sim: CONFIG says 0.3 m/s^2, the robot brakes at 0.6 (as the maker's simulator):
    # the lag alone cannot make up for it (it would have to be negative), every advance
    # stops short and creeps on; the deceleration measured from the braking SIPs can
    from p3dx_sokoban.sim.profiles import profile
    assert profile("maker-sim").config["trans_decel"] == 0.3
    config = MoveSettings(braking_decel=0.3)
    _, creeps = _moves_on("maker-sim", config, learn=True)
    assert sum(c > 0 for c in creeps[-10::2]) >= 4, creeps           # the advances creep
    settings, creeps = _moves_on("maker-sim", config, learn=True, learn_decel=True)
    assert settings.braking_decel == pytest.approx(0.6, rel=0.1)
    assert settings.rot_braking_decel == pytest.approx(math.radians(100), rel=0.1)
    assert settings.braking_lag == pytest.approx(0.15, abs=0.02)
    assert sum(c > 0 for c in creeps[-10:]) <= 1, creeps


def test_the_braking_estimate_ignores_a_stop_measured_wrong_and_follows_a_real_change():
    from types import SimpleNamespace
    from p3dx_sokoban.control.moves import BrakingEstimates
    stop = lambda lag, decel=None, start=None: SimpleNamespace(
        lag_field="rot_braking_lag", lag_shown=lag, start_lag=start,
        decel_field="rot_braking_decel", decel_shown=decel)
    estimates = BrakingEstimates()
    settings = MoveSettings()                       # the guess: 0.06 s
    # until a stop shows the lag, a move's start does
    settings = estimates.learned(settings, stop(None, start=0.14))
    assert settings.rot_braking_lag == 0.14 and not estimates.knows("rot_braking_lag")
    # a robot reacting in 0.144 s, whose stops now and then show a heading quantum off: one
    # such stop among five moves the estimate not at all, two the same way by 5 ms (a
    # running average moved 7 ms at each)
    for lag in (0.144, 0.144, 0.129, 0.144, 0.159, 0.144):
        settings = estimates.learned(settings, stop(lag))
        assert settings.rot_braking_lag == pytest.approx(0.144)
    settings = estimates.learned(settings, stop(0.129))
    assert settings.rot_braking_lag == pytest.approx(0.139, abs=0.001)
    # its lag really grows (a heavier load): followed, and reached at the fourth stop
    lags = []
    for _ in range(4):
        settings = estimates.learned(settings, stop(0.2))
        lags.append(settings.rot_braking_lag)
    assert lags == sorted(lags) and 0.144 <= lags[0] < lags[2] < 0.2
    assert lags[3] == pytest.approx(0.2)
    # a deceleration four times off what it was is not believed; one the launch fixed is kept
    decel = settings.rot_braking_decel
    assert estimates.learned(settings, stop(0.2, decel=5 * decel)).rot_braking_decel == decel
    assert estimates.learned(settings, stop(0.2, decel=1.2 * decel)).rot_braking_decel == \
        pytest.approx(1.2 * decel)
    fixed = BrakingEstimates(fixed=("rot_braking_decel",))
    assert fixed.learned(settings, stop(0.2, decel=1.2 * decel)).rot_braking_decel == decel


@pytest.mark.parametrize("profile_name, decel, latency", [("ideal", 0.3, 0.05),
                                                          ("maker-p3dx", 0.6, 0.15)])
def test_a_move_ends_at_the_first_sip_at_rest_once_its_braking_is_over(profile_name, decel,
                                                                      latency):
    # the robot's braking learnt from its own stops, as the Controller does: a move ends at
    # the first SIP that shows the robot at rest (SIPs come every 0.1 s: on average half a
    # period after it), not a SIP period later (then: 0.16 s on ideal, 0.12 s on maker-p3dx)
    from p3dx_sokoban.control.moves import BrakingEstimates
    estimates = BrakingEstimates()
    settings = MoveSettings(braking_decel=decel, braking_lag=latency, rot_braking_lag=latency)
    robot = LoopbackRobot(read_map(OPEN), profile=profile_name)
    robot.run(0.5)
    after_rest = []
    for k in range(8):
        move = (Advance(robot.odom(), 0.5, 0.3, settings) if k % 2 == 0 else
                Turn(robot.odom(), "left", math.radians(45), settings))
        at_rest = None                      # when the true robot stopped moving
        while True:
            v, w, status = move.step(robot.odom(), robot.now)
            robot.drive(v, w)
            if status != "running":
                break
            robot.run(0.01)
            truly_still = abs(robot.robot.v) < 1e-6 and abs(robot.robot.w) < 1e-6
            if move.phase == "settle" and truly_still and at_rest is None:
                at_rest = robot.now
            elif not truly_still:
                at_rest = None
        assert status == "done"
        settings = estimates.learned(settings, move)
        if k >= 2:                          # the first advance and turn learn the braking
            # (a turn on maker-p3dx that ends 0.45 deg off in whole degrees creeps back: a
            # correction's stop still waits for two SIPs at rest)
            assert move.corrections == 0 or (k % 2, profile_name) == (1, "maker-p3dx")
            if move.corrections == 0:
                after_rest.append(robot.now - at_rest)
        robot.run(0.3)
    assert len(after_rest) >= 4
    assert max(after_rest) <= 0.1 + 0.02
    assert sum(after_rest) / len(after_rest) <= 0.09, after_rest


def test_an_advance_steers_by_the_newest_estimate_and_stops_in_its_own_frame():
    # under way, the localiser finds the robot 2 degrees right of its heading and 1 cm off
    # its grid line (the estimate the move began in had it square): the advance turns back
    # by the newest estimate; its distance to go, and so its stop, stay in its own frame
    start = Odom(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    move = Advance(start, 0.5, 0.3)
    odom = Odom(0.2, 0.0, 0.0, 0.3, 0.0, 1.0)                    # in the move's frame
    newest = Odom(0.21, -0.01, math.radians(-2.0), 0.3, 0.0, 1.0)
    v, w, status = move.step(odom, 1.0, newest)
    assert status == "running" and v == 0.3 and w > 0.05         # back left, onto the line
    alone = Advance(start, 0.5, 0.3)
    assert alone.step(odom, 1.0)[1] == pytest.approx(0.0)        # square in its own frame
    assert move.error(odom) == pytest.approx(0.3) and move.stop_due == alone.stop_due


def test_right_after_a_turn_the_guard_waits_for_front_ranges_taken_since():
    # a front sonar fires once a ring: its range may be one taken mid-turn, facing the side
    # wall (0.49 m), where the way ahead is clear; the guard judges from front_fresh_at on
    odom = lambda t, front: Odom(0.01, 0.0, 0.0, 0.05, 0.0, t, front)
    move = Advance(Odom(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 1.0, 0.3, clear_ahead=True)
    move.front_fresh_at = 0.42
    assert move.step(odom(0.2, 0.49), 0.2)[2] == "running"
    assert move.step(odom(0.5, 0.49), 0.5)[2] == "failed" and move.reason == "blocked"
    unwarned = Advance(Odom(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 1.0, 0.3, clear_ahead=True)
    assert unwarned.step(odom(0.2, 0.49), 0.2)[2] == "failed"       # no turn before it


def test_scaled_odometry_runs_the_counted_steps_in_the_scales():
    start = Odom(1.0, 2.0, math.radians(170), 0.0, 0.0, 0.0)
    scaled = ScaledOdometry(start, rotation_scale=0.985, translation_scale=0.99)
    assert scaled(start) == start                           # the start is where it was
    # a left half turn the odometry counts as 182.7 deg (180 / 0.985), through +-180: 180 deg
    for i in range(1, 31):
        counted = Odom(1.0, 2.0, wrap(math.radians(170 + 180 / 0.985 * i / 30)), 0.0, 0.8,
                       i * 0.1)
        now = scaled(counted)
    assert math.degrees(wrap(now.yaw - math.radians(350))) == pytest.approx(0.0, abs=1e-6)
    assert now.angular == pytest.approx(0.8 * 0.985)
    assert scaled(counted) == now                           # the same reading, the same pose
    # then 1 m counted straight ahead (heading -10 deg in the odometry): 0.99 m made
    heading = counted.yaw
    ahead = Odom(1.0 + math.cos(heading), 2.0 + math.sin(heading), heading, 0.3, 0.0, 4.0)
    now = scaled(ahead)
    assert math.hypot(now.x - 1.0, now.y - 2.0) == pytest.approx(0.99, abs=1e-9)
    assert now.linear == pytest.approx(0.3 * 0.99)
    older = dataclasses.replace(counted, stamp=3.9)         # out of order: not stepped back
    assert (scaled(older).x, scaled(older).y) == (now.x, now.y)


@pytest.mark.parametrize("scales, near", [((1.0, 1.0), False), ((0.985, 0.985), True)])
def test_moves_in_the_odometry_scales_end_on_target_on_wheels_that_slip(scales, near):
    """Wheels that slip 1.5 %: a 1 m advance and a half turn run in the odometry as it counts
    end 19 mm and 2.7 deg short; run in its scales, on target (0.2 mm, 0.04 deg)."""
    robot = LoopbackRobot(read_map(OPEN), faults=Faults(wheel_slip=0.015))
    robot.odometry_scales = scales
    truth = robot.robot
    x0 = truth.x
    assert robot.perform(Advance(robot.odom(), 1.0, 0.3))[0] == "done"
    robot.run(0.5)
    short = 1.0 - (truth.x - x0)
    assert robot.perform(Turn(robot.odom(), "left", 0.8, quarters=2))[0] == "done"
    robot.run(0.5)
    off = abs(math.degrees(wrap(truth.th - math.pi)))
    if near:
        assert abs(short) < 0.005 and off < 0.4, (short, off)
    else:
        assert 0.012 < short < 0.025 and 2.0 < off < 3.5, (short, off)



@pytest.mark.parametrize("late", [0.0, 0.06])
def test_a_stop_called_after_it_was_due_says_how_late_it_came(late):
    # a robot at 0.3 m/s whose odometry comes at 10 Hz; the control loop wakes when the stop
    # is due, or `late` after that (a busy host)
    move = Advance(Odom(0.0, 0.0, 0.0, 0.3, 0.0, 0.0), 1.0, 0.3)
    for k in range(40):
        stamp = 0.1 * k
        odom = Odom(0.3 * stamp, 0.0, 0.0, 0.3, 0.0, stamp)
        move.step(odom, stamp)
        if move.stop_called is None and move.stop_due is not None and move.stop_due < 0.1:
            move.step(odom, stamp + move.stop_due + late)
        if move.stop_called is not None:
            break
    assert move.stop_called is not None
    assert move.stop_late == pytest.approx(late, abs=0.005)


def test_an_advance_the_guard_stopped_mid_cell_backs_onto_the_grid_point_behind():
    settings = MoveSettings()
    run = Advance(Odom(0.0, 0.0, 0.0, 0, 0, 0.0), 1.5, 0.3, settings, clear_ahead=True)
    run.reason = "blocked"                  # stopped 0.22 m past the first grid point
    back = backoff(run, Odom(0.72, 0.004, 0.0, 0, 0, 0.0), settings)
    assert back is not None and back.target == pytest.approx((0.5, 0.0))
    assert back.error(Odom(0.72, 0.004, 0.0, 0, 0, 0.0)) == pytest.approx(-0.22)
    # stopped within refine_position of a grid point: nothing to do; 16 mm past it (within
    # a stalled push's contact tolerance) it backs onto it
    assert backoff(run, Odom(0.505, 0.0, 0.0, 0, 0, 0.0), settings) is None
    assert backoff(run, Odom(0.516, 0.0, 0.0, 0, 0, 0.0), settings) is not None
    # a move that failed otherwise (timeout) stays where it is
    run.reason = "timeout"
    assert backoff(run, Odom(0.72, 0.0, 0.0, 0, 0, 0.0), settings) is None


# Experiment 3's corridor (row 3), player-02 on pos-4-3 running right, the big box on pos-7-3
# and pos-8-3, pos-5-4 below the way open and the wall pos-6-4 beside it.
EXPERIMENT_3 = ("#############\n#####   #####\n#.  $@BB  $.#\n####@#..#####\n"
                "#############")


def test_the_guard_explains_a_reading_from_where_the_robot_was_when_it_was_taken():
    # harsh, experiment 3, seed 5 (bench/localization.py): sonar 4's cone edge heard the
    # left face of the wall on pos-6-4 through the open pos-5-4, 0.551 m, with the robot at
    # x 1.597. The reading stays until the disc fires again; 9 cm on, from where the cone no
    # longer reaches that face, the guard took it for an obstacle in the way: blocked ten
    # times, no plan left
    from p3dx_sokoban.control.moves import ReadingOrigins, guard_knows, guarded_front
    grid = read_map(EXPERIMENT_3)
    big = [((c - 1) * 0.5, -(r - 1) * 0.5) for c, r in grid.big_cells()["big-01"]]
    known = guard_knows(lambda cell: cell not in grid.floor, big, 0.5)
    ranges = [5.0] * 16
    ranges[4] = 0.551
    taken = Odom(1.597, -1.010, 0.0, 0.3, 0.0, 0.0)
    now = Odom(1.685, -1.009, math.radians(0.4), 0.3, 0.0, 0.3)
    assert guarded_front(taken, ranges, known, 0.5).front == 5.0       # explained there
    assert guarded_front(now, ranges, known, 0.5).front == 0.551       # not from here
    origins = ReadingOrigins()
    guarded_front(taken, ranges, known, 0.5, origins)
    assert guarded_front(now, ranges, known, 0.5, origins).front == 5.0
    # a new reading of that sonar is explained from where it came in (here) only
    ranges[4] = 0.540
    assert guarded_front(now, ranges, known, 0.5, origins).front == 0.540
