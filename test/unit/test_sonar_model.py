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


# The soak's map 27 (bench/soak.py --seed 1): a slot pos-8-3 between the wall pos-7-3 and the
# big box on pos-9-3 and pos-9-4, where a p3dx run placed a false obstacle.
SLOT = ("###########\n# @  #    #\n#  @  # B.#\n#   #   B.#\n#@       ##\n#  $     .#\n"
        "##  #.$   #\n###########")


def _observations(count, obstacle=None, seed=1):
    """count observations of player-02 on column 8 (rows 4-6, any heading) under the p3dx
    sonar model, its pose as the model believes it off by a localiser's error (1.5 cm, 1
    degree, Gaussian); yields (the model after seeing, the robot's true cell, its yaw)."""
    import random
    from pelea.sokoban import cell_centre, read_map
    from p3dx_sokoban.sim.build import make_world
    from p3dx_sokoban.sim.profiles import profile
    grid = read_map(SLOT)
    rng = random.Random(seed)
    for trial in range(count):
        row, yaw = rng.choice([4, 5, 6]), rng.choice([0.0, math.pi / 2, math.pi, -math.pi / 2])
        world = make_world(grid, profile("p3dx"), extra_walls=[obstacle] if obstacle else ())
        world.sonar_rng.seed(trial)
        robot = world.robots["player-02"]
        robot.x, robot.y = cell_centre((8, row))
        robot.th = yaw
        model = GridModel.from_grid(grid)
        model.robots["player-02"] = (8, row)
        believed = (robot.x + rng.gauss(0, 0.015), robot.y + rng.gauss(0, 0.015),
                    yaw + rng.gauss(0, math.radians(1)))
        model.see("player-02", *believed, ranges(world, "player-02"), frame="map")
        yield model, row, yaw


def test_cone_echoes_from_corners_and_past_boxes_are_explained_beside_a_big_box():
    # a cone edge meets the wall's corner through the face that a pose 2 cm off would not
    # (so the model's first echo came through the other, grazing one), and rays that graze a
    # box cell pass the smaller box itself: before both were explained, 37 sightings came of
    # these 1500 observations; now 2
    sightings = sum(len(seen) for model, _, _ in _observations(1500)
                    for seen in model.sightings.values())
    assert sightings <= 4


def test_an_obstacle_in_the_slot_beside_the_big_box_is_still_seen():
    # explaining more must not explain real things away: facing up the column from pos-8-5,
    # the front sonars see an obstacle in pos-8-3 nearly as often as before (59 %, was 64 %)
    looks = [model for model, row, yaw in _observations(600, obstacle=(8, 3), seed=2)
             if yaw == math.pi / 2 and row == 5]
    seen = sum((8, 3) in model.sightings for model in looks)
    assert len(looks) > 40 and seen >= 0.5 * len(looks)
