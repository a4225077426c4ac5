"""LowToHigh's sonar check: echoes from cells the model holds free become obstacles, and only
those. The ranges come from the simulator's ray caster (pure), the same one the sim robots'
sonar uses."""
import math
import os

import pytest

from pelea.lowtohigh import GridModel
from pelea.pddl import Atom, load_domain, load_problem
from pelea.sokoban import SokobanGrid
from pelea.sonar import P3DX_SONAR_POSES, echoes
from p3dx_sokoban.sim.world import World
from support import DOMAINS


def world_and_model(problem_name, extra_walls=()):
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    problem = load_problem(os.path.join(DOMAINS, problem_name), domain)
    grid = SokobanGrid.from_problem(problem, domain)
    return problem, World(grid, extra_walls=extra_walls), GridModel.from_grid(grid)


def ranges(world, name):
    robot = world.robots[name]
    return [world.sonar_range(robot, pose) for pose in P3DX_SONAR_POSES]


def test_a_ray_crosses_the_cells_before_its_echo():
    # robot at the origin facing +x, the front sonar 3 (10 deg left) echoing at 0.834 m
    r = [6.0] * 16
    r[3] = 0.834
    ((hit, crossed, index, _),) = echoes(0.0, 0.0, 0.0, r)
    assert index == 3
    assert hit == (3, 1) or hit == (3, 0)           # 1.0 m ahead: cell column 3
    assert (1, 1) in crossed and (2, 1) in crossed and hit not in crossed


def test_the_known_map_gives_no_obstacle():
    # experiment 2's walls, big box and the other robot all explain the echoes
    problem, world, model = world_and_model("experiment-2.pddl")
    for name in ("player-01", "player-02"):
        assert model.see(name, 0.0, 0.0, 0.0, ranges(world, name)) == set()
    assert model.obstacles == set()


def test_an_undeclared_wall_becomes_an_obstacle_and_is_not_clear():
    problem, world, model = world_and_model("experiment-2.pddl", extra_walls=[(4, 2)])
    assert model.see("player-01", 0.0, 0.0, 0.0, ranges(world, "player-01")) == {(4, 2)}
    facts = model.facts(problem)
    assert Atom("clear", ("pos-4-2",)) not in facts and Atom("clear", ("pos-3-2",)) in facts


def test_an_obstacle_seen_through_later_is_forgotten():
    problem, world, model = world_and_model("experiment-2.pddl", extra_walls=[(4, 2)])
    model.see("player-01", 0.0, 0.0, 0.0, ranges(world, "player-01"))
    clear = World(world.grid)                           # the obstacle was taken away
    model.see("player-01", 0.0, 0.0, 0.0, ranges(clear, "player-01"))
    assert model.obstacles == set()


def test_echoes_near_another_robot_are_not_judged():
    # player-02 may be moving into pos-7-2, or pushing something there
    problem, world, model = world_and_model("experiment-2.pddl", extra_walls=[(6, 2)])
    assert model.see("player-01", 0.0, 0.0, 0.0, ranges(world, "player-01")) == set()


@pytest.mark.parametrize("yaw", [math.pi / 2, math.pi, -math.pi / 2])
def test_a_neighbour_obstacle_ahead_or_beside_is_seen(yaw):
    # player-01 moved to pos-3-3, the obstacle in pos-2-3: ahead (yaw pi) or beside it. Right
    # behind it (yaw 0) it is not seen: the rear sonars sit on the cell border (the ring is
    # 0.51 m long), below their minimum range; it is seen once the robot has turned to it,
    # which Monitoring checks before the advance.
    problem, world, model = world_and_model("experiment-2.pddl", extra_walls=[(2, 3)])
    robot = world.robots["player-01"]
    robot.x, robot.y, robot.th = 1.0, -1.0, yaw
    model.observe("player-01", 0.5, -0.5, yaw)
    assert model.see("player-01", 0.5, -0.5, yaw, ranges(world, "player-01")) == {(2, 3)}


@pytest.mark.parametrize("problem_name", ["experiment-2.pddl", "experiment-3.pddl"])
def test_echoes_a_cone_hears_from_known_things_place_no_obstacle(problem_name):
    # a real sonar hears the first echo in its cone: at experiment 3's start player-01's
    # 50-degree sonar hears the wall above pos-7-2 from the cone's edge, nearer than along its
    # axis; placed on the axis, that echo fell in pos-7-2, which is free
    from p3dx_sokoban.sim.world import SonarModel
    problem, _, model = world_and_model(problem_name)
    world = World(model.grid, sonar=SonarModel(half_width=math.radians(12), rays=7,
                                               specular=math.radians(35)))
    for name in world.robots:
        assert model.see(name, 0.0, 0.0, 0.0, ranges(world, name)) == set()


def test_an_undeclared_wall_is_still_seen_by_a_cone():
    from p3dx_sokoban.sim.world import SonarModel
    problem, _, model = world_and_model("experiment-2.pddl")
    world = World(model.grid, extra_walls=[(4, 2)],
                  sonar=SonarModel(half_width=math.radians(12), rays=7,
                                   specular=math.radians(35)))
    assert model.see("player-01", 0.0, 0.0, 0.0, ranges(world, "player-01")) == {(4, 2)}


def test_one_echo_is_no_obstacle_two_different_readings_are():
    # a single noisy echo must not close a cell (a false obstacle can make the problem
    # unsolvable); the same cell echoed by two different readings is an obstacle
    problem, world, model = world_and_model("experiment-2.pddl", extra_walls=[(4, 2)])
    robot = world.robots["player-01"]
    index, r = next((i, r) for hit, _, i, r in echoes(robot.x, robot.y, robot.th,
                                                      ranges(world, "player-01"))
                    if hit == (4, 2))
    one = [5.0] * 16
    one[index] = r
    assert model.see("player-01", 0.0, 0.0, 0.0, one) == set()
    assert model.see("player-01", 0.0, 0.0, 0.0, one) == set()     # the same reading again
    one[index] = r + 0.004                                          # the sonar fired again
    assert model.see("player-01", 0.0, 0.0, 0.0, one) == {(4, 2)}
