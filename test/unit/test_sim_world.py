"""The simulated floor: motion limits, walls, pushing stones and big boxes, sonar, odometry."""
import math

import pytest

from pelea.sokoban import cell_at, cell_centre, read_map
from p3dx_sokoban.sim.world import Faults, World

DT = 0.01


def run(world, seconds, commands=None):
    """Step the world; commands: {robot: (v, w)} applied at the start."""
    for name, (v, w) in (commands or {}).items():
        robot = world.robots[name]
        robot.motors_enabled = True
        robot.command_velocity(v, w, world.time)
    for _ in range(int(round(seconds / DT))):
        world.step(DT)


def test_frame_and_cells():
    assert cell_centre((1, 1)) == (0.0, 0.0)
    assert cell_centre((3, 2)) == (1.0, -0.5)
    assert cell_at(1.0, -0.5) == (3, 2) and cell_at(1.24, -0.74) == (3, 2)


def test_robot_accelerates_within_limits_and_drives_straight():
    world = World(read_map("##########\n#@       #\n##########"))
    robot = world.robots["player-01"]
    run(world, 0.04, {"player-01": (0.3, 0.0)})
    assert robot.v == 0.0                      # the command has not reached the motors yet
    run(world, 0.5)
    assert 0.1 < robot.v < 0.3 * 0.5 / 0.5     # ramping at 0.3 m/s^2
    run(world, 2.0)
    assert robot.v == pytest.approx(0.3)
    assert robot.y == pytest.approx(-0.5) and robot.th == pytest.approx(0.0)
    assert robot.odom_x == pytest.approx(robot.x - 0.5)     # odometry starts at 0 where it starts


def test_motors_disabled_means_no_motion():
    world = World(read_map("######\n#@   #\n######"))
    robot = world.robots["player-01"]
    robot.command_velocity(0.3, 0.0, 0.0)
    run(world, 1.0)
    assert robot.x == 0.5 and robot.v == 0.0


def test_wall_stalls_the_robot():
    world = World(read_map("#####\n#@  #\n#####"))
    robot = world.robots["player-01"]
    run(world, 6.0, {"player-01": (0.3, 0.0)})
    assert robot.left_stall and robot.right_stall
    assert robot.x == pytest.approx(1.75 - 0.22, abs=0.005)   # its disc at the wall cell's face
    assert cell_at(robot.x, robot.y) == (4, 2)


def test_turning_in_place():
    world = World(read_map("#####\n# @ #\n#####"))
    robot = world.robots["player-01"]
    run(world, 3.0, {"player-01": (0.0, math.radians(30))})
    assert robot.th == pytest.approx(math.radians(30) * 3 - math.radians(30) ** 2 / math.radians(100)
                                     / 2, abs=0.05)
    assert (robot.x, robot.y) == (1.0, -0.5)


def test_one_robot_pushes_a_stone():
    world = World(read_map("########\n#@$    #\n########"))
    robot, stone = world.robots["player-01"], world.boxes["stone-01"]
    run(world, 2.0, {"player-01": (0.25, 0.0)})
    run(world, 1.5, {"player-01": (0.0, 0.0)})
    assert world.box_cells()["stone-01"] == ((4, 2),)
    assert stone.x - robot.x == pytest.approx(0.5)       # riding a cell ahead: still in contact
    assert not robot.left_stall


def test_stone_against_a_wall_does_not_move():
    world = World(read_map("#####\n#@$##\n#####"))
    run(world, 2.0, {"player-01": (0.25, 0.0)})
    assert world.box_cells()["stone-01"] == ((3, 2),)
    assert world.robots["player-01"].left_stall


def test_big_box_needs_two_robots():
    grid = read_map("########\n#@B    #\n#@B    #\n########")
    alone = World(grid)
    run(alone, 3.0, {"player-01": (0.25, 0.0)})
    assert alone.box_cells()["big-01"] == ((3, 2), (3, 3))
    assert alone.robots["player-01"].left_stall
    together = World(grid)
    run(together, 2.0, {"player-01": (0.25, 0.0), "player-02": (0.25, 0.0)})
    run(together, 1.5, {"player-01": (0.0, 0.0), "player-02": (0.0, 0.0)})
    assert together.box_cells()["big-01"] == ((4, 2), (4, 3))
    assert not together.robots["player-02"].left_stall


def test_big_box_waits_for_the_late_robot():
    grid = read_map("########\n#@B    #\n#@B    #\n########")
    world = World(grid)
    run(world, 1.0, {"player-01": (0.25, 0.0)})
    assert world.robots["player-01"].left_stall          # alone: blocked
    run(world, 2.5, {"player-02": (0.25, 0.0)})
    run(world, 1.5, {"player-01": (0.0, 0.0), "player-02": (0.0, 0.0)})
    assert world.box_cells()["big-01"] == ((4, 2), (4, 3))


def test_a_joint_push_records_when_each_robot_was_told_to_advance():
    grid = read_map("########\n#@B    #\n#@B    #\n########")
    world = World(grid)
    run(world, 0.03, {"player-01": (0.25, 0.0)})
    run(world, 2.0, {"player-02": (0.25, 0.0)})
    run(world, 1.0, {"player-02": (0.25, 0.0)})          # still advancing: no new start
    (push,) = world.joint_pushes                          # one push, with when it began
    assert push["box"] == "big-01" and push["robots"] == ["player-01", "player-02"]
    assert push["times"] == [0.0, pytest.approx(0.03)]
    assert push["skew"] == pytest.approx(0.03)
    run(world, 1.0, {"player-01": (0.0, 0.0), "player-02": (0.0, 0.0)})
    run(world, 0.5, {"player-02": (0.04, 0.0)})          # player-02 creeps on: same push
    run(world, 1.0, {"player-02": (0.0, 0.0)})
    run(world, 0.5, {"player-01": (0.04, 0.0), "player-02": (0.04, 0.0)})
    run(world, 1.0, {"player-01": (0.0, 0.0), "player-02": (0.0, 0.0)})
    assert len(world.joint_pushes) == 1                  # both creeping a little: no push
    run(world, 3.0, {"player-01": (0.25, 0.0), "player-02": (0.25, 0.0)})    # a new push
    assert len(world.joint_pushes) == 2 and world.joint_pushes[1]["skew"] == 0.0


def test_stuck_box_fault_refuses_one_push():
    grid = read_map("########\n#@$    #\n########")
    world = World(grid, faults=Faults(stuck_boxes={"stone-01": 1}))
    run(world, 1.5, {"player-01": (0.25, 0.0)})
    assert world.box_cells()["stone-01"] == ((3, 2),)
    run(world, 1.0, {"player-01": (-0.1, 0.0)})          # back off: the push is over
    run(world, 0.5, {"player-01": (0.0, 0.0)})
    run(world, 2.0, {"player-01": (0.25, 0.0)})
    run(world, 1.5, {"player-01": (0.0, 0.0)})
    assert world.box_cells()["stone-01"] == ((4, 2),)


def test_a_touch_does_not_use_up_a_stuck_box_refusal():
    grid = read_map("########\n#@$    #\n########")
    world = World(grid, faults=Faults(stuck_boxes={"stone-01": 1}))
    run(world, 0.2, {"player-01": (0.05, 0.0)})          # a brief touch (a braking overshoot)
    run(world, 1.0, {"player-01": (-0.05, 0.0)})
    run(world, 1.0, {"player-01": (0.0, 0.0)})
    run(world, 1.5, {"player-01": (0.25, 0.0)})          # the real push: refused
    assert world.box_cells()["stone-01"] == ((3, 2),) and world.robots["player-01"].left_stall


def test_sonar_sees_walls_boxes_and_robots():
    world = World(read_map("#########\n#@   $  #\n#@      #\n#########"))
    robot = world.robots["player-01"]
    ahead = (0.0, 0.0, 0.0)
    # stone-01's centre is 2.0 m ahead of the robot's (columns 2 -> 6)
    assert world.sonar_range(robot, ahead) == pytest.approx(2.0 - 0.23)
    left = (0.0, 0.0, math.pi / 2)
    assert world.sonar_range(robot, left) == pytest.approx(0.25)      # the wall above
    right = (0.0, 0.0, -math.pi / 2)
    assert world.sonar_range(robot, right) == pytest.approx(0.5 - 0.22)  # player-02 below
    behind = (0.0, 0.0, math.pi)
    assert world.sonar_range(robot, behind) == pytest.approx(0.25)
    other = world.robots["player-02"]
    assert world.sonar_range(other, ahead) == pytest.approx(3.25)      # the east wall
    # 45 degrees to the right: the wall below is 0.25 m down, so 0.25 * sqrt(2) along the beam
    assert world.sonar_range(other, (0.0, 0.0, math.radians(-45))) == \
        pytest.approx(0.25 * math.sqrt(2), abs=1e-6)


def test_noise_and_slip_separate_odometry_from_truth():
    grid = read_map("#" * 30 + "\n#@" + " " * 27 + "#\n" + "#" * 30)
    clean, slippy, noisy = (World(grid), World(grid, faults=Faults(wheel_slip=0.05)),
                            World(grid, faults=Faults(odom_noise=0.05, odom_drift=0.01, seed=5)))
    for w in (clean, slippy, noisy):
        run(w, 8.0, {"player-01": (0.3, 0.0)})
    c, s, n = (w.robots["player-01"] for w in (clean, slippy, noisy))
    assert c.odom_x == pytest.approx(c.x - 0.5, abs=1e-9)
    assert s.odom_x - (s.x - 0.5) == pytest.approx(0.05 * s.odom_x / 1.0, rel=0.05)
    assert abs(n.odom_y) > 0.001 and n.y == pytest.approx(-0.5)


def test_battery_drains_with_time_and_distance():
    world = World(read_map("########\n#@     #\n########"), battery=12.5, battery_drain=(0.01, 0.1))
    run(world, 5.0, {"player-01": (0.3, 0.0)})
    robot = world.robots["player-01"]
    assert robot.battery == pytest.approx(12.5 - 0.01 * 5 - 0.1 * robot.travelled, abs=1e-6)


def test_unknown_robot_name_is_an_error():
    with pytest.raises(ValueError, match="not a player"):
        World(read_map("####\n#@ #\n####"), robots=["player-07"])


# --- the sonar model and the profiles' error ---------------------------------------------------

def test_a_sonar_cone_hears_the_perpendicular_and_misses_grazing_walls():
    from pelea.sonar import P3DX_SONAR_POSES
    from p3dx_sokoban.sim.world import SonarModel
    text = "##########\n#       @#\n##########"
    exact = World(read_map(text))
    cone = World(read_map(text), sonar=SonarModel(half_width=math.radians(12), rays=7,
                                                  specular=math.radians(35)))
    for world in (exact, cone):
        world.robots["player-01"].th = math.pi     # facing the corridor's end, 3.75 m away
    sonar = P3DX_SONAR_POSES[3]
    ahead = lambda w: w.sonar_range(w.robots["player-01"], sonar)
    perpendicular = 3.5 - sonar[0] + 0.25               # to the wall face at x = 0.25
    # the exact ray strikes a side wall of the corridor at a grazing angle; the cone does not
    # hear it, and hears the wall ahead at (nearly) its perpendicular distance
    assert ahead(exact) < 1.5
    assert ahead(cone) == pytest.approx(perpendicular, abs=0.005)


def test_sonar_noise_and_lost_readings_are_seeded():
    from pelea.sonar import P3DX_SONAR_POSES
    from p3dx_sokoban.sim.world import SonarModel
    model = SonarModel(noise=0.01, noise_rel=0.01, dropout=0.2)
    readings = []
    for _ in range(2):
        world = World(read_map("#####\n#@  #\n#####"), faults=Faults(seed=5), sonar=model)
        robot = world.robots["player-01"]
        readings.append([world.sonar_range(robot, P3DX_SONAR_POSES[3]) for _ in range(200)])
    assert readings[0] == readings[1]
    lost = [r for r in readings[0] if r == 5.0]
    heard = [r for r in readings[0] if r < 5.0]
    assert 20 <= len(lost) <= 60
    mean = sum(heard) / len(heard)
    # the exact ray: from x = 0.5 + 0.166, 10 degrees left, to the wall face at x = 1.75
    assert mean == pytest.approx((1.75 - 0.5 - P3DX_SONAR_POSES[3][0])
                                 / math.cos(math.radians(10)), abs=0.005)
    assert max(heard) - min(heard) > 0.01          # noisy


def test_boxes_can_start_off_their_cell_centres():
    grid = read_map("######\n#@$ .#\n######")
    world = World(grid, faults=Faults(box_offsets={"stone-01": (-0.05, 0.01)}))
    box = world.boxes["stone-01"]
    assert (box.x, box.y) == pytest.approx((1.0 - 0.05, -0.5 + 0.01))
    with pytest.raises(ValueError, match="box_offsets: 'stone-09' is not a box"):
        World(grid, faults=Faults(box_offsets={"stone-09": (0.1, 0.0)}))


def test_a_profile_adds_its_odometry_error_to_the_faults_given():
    from p3dx_sokoban.sim.build import make_world
    from p3dx_sokoban.sim.profiles import profile
    world = make_world(read_map("####\n#@ #\n####"), profile("p3dx"),
                       faults=Faults(wheel_slip=0.01, seed=3))
    assert world.faults.wheel_slip == pytest.approx(0.02)
    assert world.faults.odom_drift == pytest.approx(0.005) and world.faults.seed == 3
    assert world.sonar.half_width == pytest.approx(math.radians(12))
    assert make_world(read_map("####\n#@ #\n####"), profile("ideal")).sonar.rays == 1
